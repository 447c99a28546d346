//! One FMU instance, its logging, call-sequence checks and output recomputation; the
//! resource-location parser.

use super::*;

/// One FMU instance: everything lives here, nothing in globals but the live-handle set.
#[derive(Clone)]
pub struct Instance<M: Model> {
    /// The instance name given at instantiate.
    pub name: CString,
    pub(crate) logger: Option<Logger>,
    pub(crate) env: *mut c_void,
    pub(crate) logging_on: bool,
    pub(crate) enabled: [bool; LOG_CATEGORIES.len()],
    /// Current state flag.
    pub state: u32,
    /// The model.
    pub model: M,
    /// Variable values by value reference.
    pub values: Vec<f64>,
    pub(crate) start_values: Vec<f64>,
    pub(crate) start_model: M,
    /// Start time.
    pub t0: f64,
    /// Current communication point.
    pub t: f64,
    /// Stop time, if defined.
    pub stop_time: Option<f64>,
    /// Steps completed (`t = t0 + sum of h`, kept exactly as the master stepped).
    pub last_successful_time: f64,
    pub(crate) dirty: bool,
    /// The resources directory (parsed from the resource location).
    pub resources: Option<PathBuf>,
}

/// Parses an FMI 2.0 resource location: `file:///abs/path`, `file:/abs/path`,
/// `file://localhost/abs/path`, with percent escapes decoded.
pub fn parse_file_uri(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let path = if let Some(r) = rest.strip_prefix("//") {
        // authority: empty or localhost
        let (auth, p) = r.split_at(r.find('/')?);
        if !(auth.is_empty() || auth.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        p
    } else {
        rest
    };
    if !path.starts_with('/') {
        return None;
    }
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(PathBuf::from(String::from_utf8(out).ok()?))
}

impl<M: Model> Instance<M> {
    pub(crate) fn category_index(cat: &str) -> Option<usize> {
        LOG_CATEGORIES.iter().position(|(c, _)| *c == cat)
    }

    /// Sends `msg` to the importer's logger under `category` (errors always, others if
    /// enabled), passing it as the argument of a `"%s"` format.
    pub fn log(&self, status: Status, category: &str, msg: &str) {
        let Some(logger) = self.logger else { return };
        let enabled = status >= ERROR
            || (self.logging_on && Self::category_index(category).is_some_and(|i| self.enabled[i]));
        if !enabled {
            return;
        }
        let cat = CString::new(category).unwrap_or_default();
        let text = CString::new(msg.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the logger was provided by the importer for this instance; every pointer
        // passed is a valid NUL-terminated string that outlives the call, and the format
        // "%s" consumes exactly the one string argument given.
        unsafe {
            logger(
                self.env,
                self.name.as_ptr(),
                status,
                cat.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            )
        };
    }

    /// Logs an error and moves to the error state.
    pub fn error(&mut self, msg: &str) -> Status {
        self.log(ERROR, "logStatusError", msg);
        self.state = ST_ERROR;
        ERROR
    }

    pub(crate) fn check(&mut self, call: &str, allowed: u32) -> Result<(), Status> {
        self.log(OK, "logCalls", call);
        if self.state & allowed == 0 {
            let from = state_name(self.state);
            return Err(self.error(&format!(
                "{call}: Illegal call sequence (instance is {from})"
            )));
        }
        Ok(())
    }

    pub(crate) fn recompute(&mut self) -> Result<(), Status> {
        if self.dirty && self.state & (INIT | STEP_COMPLETE | STEP_FAILED | ST_TERMINATED) != 0 {
            let t = self.t;
            if let Err(e) = self.model.calculate(t, &mut self.values) {
                return Err(self.error(&format!("computing outputs at t = {t}: {e}")));
            }
            self.dirty = false;
        }
        Ok(())
    }
}

/// A readable name for a state flag.
pub fn state_name(s: u32) -> &'static str {
    match s {
        INSTANTIATED => "Instantiated",
        INIT => "InitializationMode",
        STEP_COMPLETE => "StepComplete",
        STEP_FAILED => "StepFailed",
        ST_TERMINATED => "Terminated",
        ST_ERROR => "Error",
        ST_FATAL => "Fatal",
        _ => "unknown",
    }
}

/// The GUID of model `M`: derived from the content of its variable table. Rendering the
/// description costs more than a call, so it is computed once per model and kept.
pub fn guid<M: Model>() -> String {
    static CACHE: Mutex<Vec<(&'static str, String)>> = Mutex::new(Vec::new());
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, g)) = cache.iter().find(|(id, _)| *id == M::IDENTIFIER) {
        return g.clone();
    }
    let g = crate::xml::guid_of::<M>();
    cache.push((M::IDENTIFIER, g.clone()));
    g
}
