//! The FMI 2.0 Co-Simulation C interface, shared by every model (after the Reference FMUs'
//! `fmi2Functions.c` / `cosimulation.c`): per-call state masks, NULL and value-reference
//! checks, a registry of live instances (so a freed or foreign pointer is an error, not a
//! crash), `catch_unwind` at every entry point, logging through the callback with `"%s"`.
//!
//! [`export_fmu!`](crate::export_fmu) turns a [`Model`] into the exported `fmi2*` symbols.

use crate::model::{Causality, Model, VarType, Variability};
use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::Mutex;

/// `fmi2Status`.
pub type Status = c_int;
/// `fmi2OK`.
pub const OK: Status = 0;
/// `fmi2Warning`.
pub const WARNING: Status = 1;
/// `fmi2Discard`.
pub const DISCARD: Status = 2;
/// `fmi2Error`.
pub const ERROR: Status = 3;
/// `fmi2Fatal`.
pub const FATAL: Status = 4;

/// `fmi2CoSimulation`.
pub const CO_SIMULATION: c_int = 1;

/// `fmi2StatusKind` values.
pub const DO_STEP_STATUS: c_int = 0;
/// See [`DO_STEP_STATUS`].
pub const PENDING_STATUS: c_int = 1;
/// See [`DO_STEP_STATUS`].
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
/// See [`DO_STEP_STATUS`].
pub const TERMINATED: c_int = 3;

/// The logger callback: `(env, instanceName, status, category, message, ...)`.
pub type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    /// Logger.
    pub logger: Option<Logger>,
    /// `calloc`-like allocator (unused: Rust allocates its own memory).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `free`-like deallocator (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Asynchronous step callback (unused: steps are synchronous).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    /// Passed back to the logger.
    pub component_environment: *mut c_void,
}

/// Log categories declared in the XML.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logEvents",
        "Initialisation, steps, resets, state save and restore",
    ),
    ("logStatusWarning", "Warnings"),
    ("logStatusError", "Errors (always logged)"),
    ("logCalls", "Every FMI call"),
];

/// Instance states (bit flags, one per FMI 2.0 CS state).
pub mod state {
    /// After instantiate.
    pub const INSTANTIATED: u32 = 1 << 0;
    /// Between enter and exit initialisation mode.
    pub const INIT: u32 = 1 << 1;
    /// Ready for the next step.
    pub const STEP_COMPLETE: u32 = 1 << 2;
    /// A step failed (Discard).
    pub const STEP_FAILED: u32 = 1 << 3;
    /// After terminate.
    pub const ST_TERMINATED: u32 = 1 << 4;
    /// After an error.
    pub const ST_ERROR: u32 = 1 << 5;
    /// After a fatal error.
    pub const ST_FATAL: u32 = 1 << 6;
    /// Every state but ST_FATAL.
    pub const ANY: u32 =
        INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | ST_TERMINATED | ST_ERROR;
}

use state::*;

/// Which states each call is legal in.
pub mod mask {
    use super::state::*;
    /// `fmi2SetDebugLogging`.
    pub const SET_DEBUG_LOGGING: u32 = ANY;
    /// `fmi2SetupExperiment`.
    pub const SETUP_EXPERIMENT: u32 = INSTANTIATED;
    /// `fmi2EnterInitializationMode`.
    pub const ENTER_INIT: u32 = INSTANTIATED;
    /// `fmi2ExitInitializationMode`.
    pub const EXIT_INIT: u32 = INIT;
    /// `fmi2Terminate`.
    pub const TERMINATE: u32 = STEP_COMPLETE | STEP_FAILED;
    /// `fmi2Reset`.
    pub const RESET: u32 = ANY;
    /// `fmi2Get*`.
    pub const GET: u32 = INIT | STEP_COMPLETE | STEP_FAILED | ST_TERMINATED | ST_ERROR;
    /// `fmi2Set*`.
    pub const SET: u32 = INSTANTIATED | INIT | STEP_COMPLETE;
    /// FMU state functions.
    pub const FMU_STATE: u32 =
        INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | ST_TERMINATED | ST_ERROR;
    /// `fmi2DoStep`.
    pub const DO_STEP: u32 = STEP_COMPLETE;
    /// `fmi2Get*Status`.
    pub const GET_STATUS: u32 = STEP_COMPLETE | STEP_FAILED | ST_TERMINATED;
}

/// Relative tolerance for comparing communication points (FMPy's grid jitters by 1e-17).
pub const TIME_TOLERANCE: f64 = 1e-9;

/// One FMU instance: everything lives here, nothing in globals but the live-handle set.
#[derive(Clone)]
pub struct Instance<M: Model> {
    /// The instance name given at instantiate.
    pub name: CString,
    logger: Option<Logger>,
    env: *mut c_void,
    logging_on: bool,
    enabled: [bool; LOG_CATEGORIES.len()],
    /// Current state flag.
    pub state: u32,
    /// The model.
    pub model: M,
    /// Variable values by value reference.
    pub values: Vec<f64>,
    start_values: Vec<f64>,
    start_model: M,
    /// Start time.
    pub t0: f64,
    /// Current communication point.
    pub t: f64,
    /// Stop time, if defined.
    pub stop_time: Option<f64>,
    /// Steps completed (`t = t0 + sum of h`, kept exactly as the master stepped).
    pub last_successful_time: f64,
    dirty: bool,
    /// The resources directory (parsed from the resource location).
    pub resources: Option<PathBuf>,
}

/// A handle registry: handle -> the leaked `Box` it stands for.
///
/// A handle given to the master (an `fmi2Component` or an `fmi2FMUstate`) is not the
/// address of the object but of a small cell (a `u64` serial number) that is allocated for
/// it and **never freed**, so its address is never handed out again. A freed handle is
/// removed from the map and stays rejected for the life of the process, even after the
/// allocator reuses the object's memory for a new instance (before, the handle was the
/// object's address: after free + instantiate it usually equalled the new one and a
/// `fmi2DoStep` through the stale handle returned OK). The cost is bounded: 8 bytes per
/// instantiate or saved state (1 million instantiations leak 8 MB).
type Registry = Mutex<Option<HashMap<usize, usize>>>;

static LIVE: Registry = Mutex::new(None);
static STATES: Registry = Mutex::new(None);
static SERIAL: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

/// Registers `target` and returns a fresh, never reused handle for it.
fn registry_add(set: &Registry, target: usize) -> *mut c_void {
    let cell: &'static mut u64 = Box::leak(Box::new(
        SERIAL.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
    ));
    let handle = cell as *mut u64 as usize;
    set.lock()
        .unwrap_or_else(|e| e.into_inner())
        .get_or_insert_with(HashMap::new)
        .insert(handle, target);
    handle as *mut c_void
}
/// The object behind a live handle.
fn registry_get(set: &Registry, handle: *mut c_void) -> Option<usize> {
    if handle.is_null() {
        return None;
    }
    set.lock()
        .unwrap_or_else(|e| e.into_inner())
        .as_ref()
        .and_then(|s| s.get(&(handle as usize)).copied())
}
/// Unregisters a handle; returns the object it stood for.
fn registry_remove(set: &Registry, handle: *mut c_void) -> Option<usize> {
    if handle.is_null() {
        return None;
    }
    set.lock()
        .unwrap_or_else(|e| e.into_inner())
        .as_mut()
        .and_then(|s| s.remove(&(handle as usize)))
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
    fn category_index(cat: &str) -> Option<usize> {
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

    fn check(&mut self, call: &str, allowed: u32) -> Result<(), Status> {
        self.log(OK, "logCalls", call);
        if self.state & allowed == 0 {
            let from = state_name(self.state);
            return Err(self.error(&format!(
                "{call}: Illegal call sequence (instance is {from})"
            )));
        }
        Ok(())
    }

    fn recompute(&mut self) -> Result<(), Status> {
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

/// The GUID of model `M`: derived from the content of its variable table.
pub fn guid<M: Model>() -> String {
    crate::xml::guid_of::<M>()
}

/// Runs `f` on the live instance behind `c`; NULL, unknown or freed handles, panics and
/// fatal instances all become an error status without touching memory.
fn with<M: Model>(
    c: *mut c_void,
    call: &str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    let Some(p) = registry_get(&LIVE, c) else {
        eprintln!(
            "{}: {call}: instance handle is NULL or not a live instance",
            M::IDENTIFIER
        );
        return ERROR;
    };
    // SAFETY: `c` is a live handle, so `p` is the `Box<Instance<M>>` leaked by
    // `instantiate` and not yet freed; FMI gives one caller at a time per instance.
    let inst = unsafe { &mut *(p as *mut Instance<M>) };
    if inst.state == ST_FATAL {
        return FATAL;
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            inst.log(
                FATAL,
                "logStatusError",
                &format!("{call}: internal error (panic): {what}"),
            );
            inst.state = ST_FATAL;
            FATAL
        }
    }
}

/// Guards a call that has no instance (panics become a NULL / error result).
fn guarded<T>(fallback: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(fallback)
}

/// # Safety
/// The pointers must be NULL or valid NUL-terminated strings / a valid callbacks struct,
/// as FMI 2.0 requires of the importer.
pub unsafe fn instantiate<M: Model>(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    guarded(std::ptr::null_mut(), || {
        if functions.is_null() {
            eprintln!(
                "{}: fmi2Instantiate: callback functions are NULL",
                M::IDENTIFIER
            );
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL and, per the caller's contract, a valid callbacks struct.
        let cb = unsafe { &*functions };
        let cstr = |p: *const c_char| -> Option<String> {
            if p.is_null() {
                None
            } else {
                // SAFETY: non-NULL and NUL-terminated per the caller's contract.
                Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
            }
        };
        let name = cstr(instance_name).unwrap_or_default();
        let mut inst = Instance::<M> {
            name: CString::new(name.clone()).unwrap_or_default(),
            logger: cb.logger,
            env: cb.component_environment,
            logging_on: logging_on != 0,
            enabled: [true; LOG_CATEGORIES.len()],
            state: INSTANTIATED,
            model: M::new(),
            values: M::variables()
                .iter()
                .map(|v| v.start.unwrap_or(0.0))
                .collect(),
            start_values: Vec::new(),
            start_model: M::new(),
            t0: 0.0,
            t: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            dirty: true,
            resources: None,
        };
        inst.start_values = inst.values.clone();
        if cb.logger.is_none() {
            eprintln!(
                "{}: fmi2Instantiate: no logger callback; messages go nowhere",
                M::IDENTIFIER
            );
        }
        if name.is_empty() {
            inst.log(
                ERROR,
                "logStatusError",
                "fmi2Instantiate: instance name is empty",
            );
            return std::ptr::null_mut();
        }
        if fmu_type != CO_SIMULATION {
            inst.log(
                ERROR,
                "logStatusError",
                &format!(
                    "fmi2Instantiate: {} supports Co-Simulation only (fmuType = {fmu_type})",
                    M::IDENTIFIER
                ),
            );
            return std::ptr::null_mut();
        }
        let want = guid::<M>();
        match cstr(fmu_guid) {
            Some(g) if g == want => {}
            got => {
                inst.log(
                    ERROR,
                    "logStatusError",
                    &format!("fmi2Instantiate: Wrong GUID {got:?}, this binary is {want}"),
                );
                return std::ptr::null_mut();
            }
        }
        match cstr(resource_location) {
            Some(uri) => match parse_file_uri(&uri) {
                Some(p) => inst.resources = Some(p),
                None => inst.log(
                    WARNING,
                    "logStatusWarning",
                    &format!("fmi2Instantiate: cannot parse resource location {uri:?}"),
                ),
            },
            None => inst.log(OK, "logEvents", "fmi2Instantiate: no resource location"),
        }
        inst.log(
            OK,
            "logEvents",
            &format!("fmi2Instantiate: {} {want}", M::IDENTIFIER),
        );
        let p = Box::into_raw(Box::new(inst)) as usize;
        registry_add(&LIVE, p)
    })
}

/// `fmi2FreeInstance`: NULL, unknown and already freed handles are ignored.
pub fn free_instance<M: Model>(c: *mut c_void) {
    guarded((), || {
        let Some(p) = registry_remove(&LIVE, c) else {
            return;
        };
        // SAFETY: the handle was live (just removed from the registry), so `p` is the
        // leaked `Box<Instance<M>>` from `instantiate`, freed exactly once here.
        let inst = unsafe { Box::from_raw(p as *mut Instance<M>) };
        inst.log(OK, "logEvents", "fmi2FreeInstance");
        drop(inst);
    })
}

/// # Safety
/// `categories` must point to `n` valid strings when `n > 0`.
pub unsafe fn set_debug_logging<M: Model>(
    c: *mut c_void,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    with::<M>(c, "fmi2SetDebugLogging", |inst| {
        if let Err(s) = inst.check("fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING) {
            return s;
        }
        inst.logging_on = on != 0;
        if n == 0 {
            inst.enabled = [true; LOG_CATEGORIES.len()];
            return OK;
        }
        if categories.is_null() {
            return inst.error("fmi2SetDebugLogging: categories is NULL");
        }
        inst.enabled = [false; LOG_CATEGORIES.len()];
        for k in 0..n {
            // SAFETY: `categories` has `n` entries per the caller's contract.
            let p = unsafe { *categories.add(k) };
            if p.is_null() {
                return inst.error("fmi2SetDebugLogging: a category is NULL");
            }
            // SAFETY: non-NULL, NUL-terminated per the caller's contract.
            let cat = unsafe { CStr::from_ptr(p) }.to_string_lossy();
            match Instance::<M>::category_index(&cat) {
                Some(i) => inst.enabled[i] = true,
                None => {
                    return inst.error(&format!(
                        "fmi2SetDebugLogging: unknown log category {cat:?}"
                    ))
                }
            }
        }
        OK
    })
}

/// `fmi2SetupExperiment`.
pub fn setup_experiment<M: Model>(
    c: *mut c_void,
    _tol_defined: c_int,
    _tol: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> Status {
    with::<M>(c, "fmi2SetupExperiment", |inst| {
        if let Err(s) = inst.check("fmi2SetupExperiment", mask::SETUP_EXPERIMENT) {
            return s;
        }
        if !start.is_finite() {
            return inst.error(&format!(
                "fmi2SetupExperiment: start time {start} is not finite"
            ));
        }
        if stop_defined != 0 && !(stop.is_finite() && stop >= start) {
            return inst.error(&format!(
                "fmi2SetupExperiment: stop time {stop} is before start {start} or not finite"
            ));
        }
        inst.t0 = start;
        inst.t = start;
        inst.last_successful_time = start;
        inst.stop_time = (stop_defined != 0).then_some(stop);
        OK
    })
}

/// `fmi2EnterInitializationMode`.
pub fn enter_initialization_mode<M: Model>(c: *mut c_void) -> Status {
    with::<M>(c, "fmi2EnterInitializationMode", |inst| {
        if let Err(s) = inst.check("fmi2EnterInitializationMode", mask::ENTER_INIT) {
            return s;
        }
        inst.state = INIT;
        inst.dirty = true;
        OK
    })
}

/// `fmi2ExitInitializationMode`: validates the parameters, initialises the model and
/// computes the outputs at the start time.
pub fn exit_initialization_mode<M: Model>(c: *mut c_void) -> Status {
    with::<M>(c, "fmi2ExitInitializationMode", |inst| {
        if let Err(s) = inst.check("fmi2ExitInitializationMode", mask::EXIT_INIT) {
            return s;
        }
        let t0 = inst.t0;
        if let Err(e) = inst.model.initialize(t0, &mut inst.values) {
            return inst.error(&format!("fmi2ExitInitializationMode: {e}"));
        }
        inst.state = STEP_COMPLETE;
        inst.dirty = true;
        if let Err(s) = inst.recompute() {
            return s;
        }
        inst.log(OK, "logEvents", &format!("initialised at t = {t0}"));
        OK
    })
}

/// `fmi2Terminate`.
pub fn terminate<M: Model>(c: *mut c_void) -> Status {
    with::<M>(c, "fmi2Terminate", |inst| {
        if let Err(s) = inst.check("fmi2Terminate", mask::TERMINATE) {
            return s;
        }
        inst.state = ST_TERMINATED;
        OK
    })
}

/// `fmi2Reset`: back to `Instantiated` with the start values.
pub fn reset<M: Model>(c: *mut c_void) -> Status {
    with::<M>(c, "fmi2Reset", |inst| {
        if let Err(s) = inst.check("fmi2Reset", mask::RESET) {
            return s;
        }
        inst.values = inst.start_values.clone();
        inst.model = inst.start_model.clone();
        inst.state = INSTANTIATED;
        inst.t0 = 0.0;
        inst.t = 0.0;
        inst.last_successful_time = 0.0;
        inst.stop_time = None;
        inst.dirty = true;
        inst.log(OK, "logEvents", "fmi2Reset: start values restored");
        OK
    })
}

fn expected(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
    }
}

/// Generic `fmi2Get*`: `read(index, value)` stores one value.
fn get<M: Model>(
    c: *mut c_void,
    call: &str,
    ty: VarType,
    vr: *const c_uint,
    n: usize,
    null_out: bool,
    mut write: impl FnMut(usize, f64),
) -> Status {
    with::<M>(c, call, |inst| {
        if let Err(s) = inst.check(call, mask::GET) {
            return s;
        }
        if n == 0 {
            return OK;
        }
        if vr.is_null() || null_out {
            return inst.error(&format!("{call}: vr or value array is NULL (nvr = {n})"));
        }
        if let Err(s) = inst.recompute() {
            return s;
        }
        let vars = M::variables();
        for k in 0..n {
            // SAFETY: `vr` has `n` entries per FMI; checked non-NULL above.
            let r = unsafe { *vr.add(k) } as usize;
            match vars.get(r) {
                Some(v) if v.ty == ty => write(k, inst.values[r]),
                Some(v) => {
                    return inst.error(&format!(
                        "{call}: value reference {r} is `{}`, a {} variable",
                        v.name,
                        expected(v.ty)
                    ))
                }
                None => return inst.error(&format!("{call}: unknown value reference {r}")),
            }
        }
        OK
    })
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn get_real<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut f64,
) -> Status {
    // SAFETY: `value` has `n` elements per the caller's contract; `get` checks NULL first.
    get::<M>(
        c,
        "fmi2GetReal",
        VarType::Real,
        vr,
        n,
        value.is_null(),
        |k, x| unsafe { *value.add(k) = x },
    )
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn get_integer<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut c_int,
) -> Status {
    // SAFETY: as for `get_real`.
    get::<M>(
        c,
        "fmi2GetInteger",
        VarType::Integer,
        vr,
        n,
        value.is_null(),
        |k, x| unsafe { *value.add(k) = x as c_int },
    )
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn get_boolean<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut c_int,
) -> Status {
    // SAFETY: as for `get_real`.
    get::<M>(
        c,
        "fmi2GetBoolean",
        VarType::Boolean,
        vr,
        n,
        value.is_null(),
        |k, x| unsafe { *value.add(k) = (x != 0.0) as c_int },
    )
}

/// Generic `fmi2Set*`.
fn set<M: Model>(
    c: *mut c_void,
    call: &str,
    ty: VarType,
    vr: *const c_uint,
    n: usize,
    null_in: bool,
    read: impl Fn(usize) -> f64,
) -> Status {
    with::<M>(c, call, |inst| {
        if let Err(s) = inst.check(call, mask::SET) {
            return s;
        }
        if n == 0 {
            return OK;
        }
        if vr.is_null() || null_in {
            return inst.error(&format!("{call}: vr or value array is NULL (nvr = {n})"));
        }
        let vars = M::variables();
        // validate everything first: a rejected call changes nothing
        let mut updates = Vec::with_capacity(n);
        for k in 0..n {
            // SAFETY: `vr` has `n` entries per FMI; checked non-NULL above.
            let r = unsafe { *vr.add(k) } as usize;
            let x = read(k);
            let Some(v) = vars.get(r) else {
                return inst.error(&format!("{call}: unknown value reference {r}"));
            };
            if v.ty != ty {
                return inst.error(&format!(
                    "{call}: value reference {r} is `{}`, a {} variable",
                    v.name,
                    expected(v.ty)
                ));
            }
            match v.causality {
                Causality::Output => return inst.error(&format!("{call}: `{}` is an output and cannot be set", v.name)),
                Causality::Parameter if v.variability == Variability::Fixed && inst.state == STEP_COMPLETE => {
                    return inst.error(&format!("{call}: `{}` is a fixed parameter; set it before fmi2ExitInitializationMode", v.name))
                }
                _ => {}
            }
            if !x.is_finite() {
                return inst.error(&format!("{call}: `{}` = {x} is not finite", v.name));
            }
            updates.push((r, x));
        }
        for (r, x) in updates {
            inst.values[r] = x;
        }
        inst.dirty = true;
        OK
    })
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn set_real<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const f64,
) -> Status {
    // SAFETY: `value` has `n` elements per the caller's contract; `set` checks NULL first.
    set::<M>(
        c,
        "fmi2SetReal",
        VarType::Real,
        vr,
        n,
        value.is_null(),
        |k| unsafe { *value.add(k) },
    )
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn set_integer<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const c_int,
) -> Status {
    // SAFETY: as for `set_real`.
    set::<M>(
        c,
        "fmi2SetInteger",
        VarType::Integer,
        vr,
        n,
        value.is_null(),
        |k| unsafe { *value.add(k) as f64 },
    )
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn set_boolean<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const c_int,
) -> Status {
    // SAFETY: as for `set_real`.
    set::<M>(
        c,
        "fmi2SetBoolean",
        VarType::Boolean,
        vr,
        n,
        value.is_null(),
        |k| unsafe { (*value.add(k) != 0) as u8 as f64 },
    )
}

/// `fmi2GetString` / `fmi2SetString`: these models have no String variables.
pub fn no_strings<M: Model>(c: *mut c_void, call: &str, vr: *const c_uint, n: usize) -> Status {
    with::<M>(c, call, |inst| {
        let allowed = if call.contains("Get") {
            mask::GET
        } else {
            mask::SET
        };
        if let Err(s) = inst.check(call, allowed) {
            return s;
        }
        if n == 0 {
            return OK;
        }
        let _ = vr;
        inst.error(&format!(
            "{call}: {} has no String variables ({n} value references given)",
            M::IDENTIFIER
        ))
    })
}

/// `fmi2DoStep`: advances from `t` to `t + h`.
pub fn do_step<M: Model>(c: *mut c_void, t: f64, h: f64, _no_set_prior: c_int) -> Status {
    with::<M>(c, "fmi2DoStep", |inst| {
        if let Err(s) = inst.check("fmi2DoStep", mask::DO_STEP) {
            return s;
        }
        if !(h.is_finite() && h > 0.0) {
            return inst.error(&format!(
                "fmi2DoStep: communication step size {h} must be positive and finite"
            ));
        }
        if !t.is_finite() {
            return inst.error(&format!(
                "fmi2DoStep: communication point {t} is not finite"
            ));
        }
        let scale = 1.0f64.max(inst.t.abs()).max(h);
        if (t - inst.t).abs() > TIME_TOLERANCE * scale {
            let now = inst.t;
            return inst.error(&format!(
                "fmi2DoStep: communication point {t} does not match the FMU's time {now}"
            ));
        }
        if let Some(stop) = inst.stop_time {
            if t + h > stop + TIME_TOLERANCE * scale {
                return inst.error(&format!(
                    "fmi2DoStep: step to {} would pass the stop time {stop}",
                    t + h
                ));
            }
        }
        // outputs at t must reflect the inputs set at t before the state advances
        if let Err(s) = inst.recompute() {
            return s;
        }
        let t_now = inst.t;
        if let Err(e) = inst.model.do_step(t_now, h, &mut inst.values) {
            inst.log(
                WARNING,
                "logStatusWarning",
                &format!("fmi2DoStep at t = {t_now}: {e}"),
            );
            inst.state = STEP_FAILED;
            return DISCARD;
        }
        inst.t = t_now + h;
        inst.last_successful_time = inst.t;
        inst.dirty = true;
        if let Err(s) = inst.recompute() {
            return s;
        }
        OK
    })
}

/// # Safety
/// `value` must be a valid pointer (FMI 2.0).
pub unsafe fn get_real_status<M: Model>(c: *mut c_void, kind: c_int, value: *mut f64) -> Status {
    with::<M>(c, "fmi2GetRealStatus", |inst| {
        if let Err(s) = inst.check("fmi2GetRealStatus", mask::GET_STATUS) {
            return s;
        }
        if value.is_null() {
            return inst.error("fmi2GetRealStatus: value is NULL");
        }
        if kind != LAST_SUCCESSFUL_TIME {
            return inst.error(&format!(
                "fmi2GetRealStatus: status kind {kind} is not fmi2LastSuccessfulTime"
            ));
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *value = inst.last_successful_time };
        OK
    })
}

/// # Safety
/// `value` must be a valid pointer (FMI 2.0).
pub unsafe fn get_boolean_status<M: Model>(
    c: *mut c_void,
    kind: c_int,
    value: *mut c_int,
) -> Status {
    with::<M>(c, "fmi2GetBooleanStatus", |inst| {
        if let Err(s) = inst.check("fmi2GetBooleanStatus", mask::GET_STATUS) {
            return s;
        }
        if value.is_null() {
            return inst.error("fmi2GetBooleanStatus: value is NULL");
        }
        if kind != TERMINATED {
            return inst.error(&format!(
                "fmi2GetBooleanStatus: status kind {kind} is not fmi2Terminated"
            ));
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *value = (inst.state == ST_TERMINATED) as c_int };
        OK
    })
}

/// Status queries these synchronous models do not support (`fmi2GetStatus`,
/// `fmi2GetIntegerStatus`, `fmi2GetStringStatus`), and other unsupported calls.
pub fn unsupported<M: Model>(c: *mut c_void, call: &str, why: &str) -> Status {
    with::<M>(c, call, |inst| {
        inst.error(&format!("{call}: not supported: {why}"))
    })
}

/// `fmi2GetFMUstate`.
///
/// # Safety
/// `out` must be a valid pointer (FMI 2.0).
pub unsafe fn get_fmu_state<M: Model>(c: *mut c_void, out: *mut *mut c_void) -> Status {
    with::<M>(c, "fmi2GetFMUstate", |inst| {
        if let Err(s) = inst.check("fmi2GetFMUstate", mask::FMU_STATE) {
            return s;
        }
        if out.is_null() {
            return inst.error("fmi2GetFMUstate: FMUstate pointer is NULL");
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        let existing = unsafe { *out };
        let snapshot = Box::new(inst.clone());
        if let Some(p) = registry_get(&STATES, existing) {
            // overwrite a state the importer passes back in
            // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
            unsafe { *(p as *mut Instance<M>) = *snapshot };
            return OK;
        }
        let h = registry_add(&STATES, Box::into_raw(snapshot) as usize);
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *out = h };
        OK
    })
}

/// `fmi2SetFMUstate`.
pub fn set_fmu_state<M: Model>(c: *mut c_void, s: *mut c_void) -> Status {
    with::<M>(c, "fmi2SetFMUstate", |inst| {
        if let Err(st) = inst.check("fmi2SetFMUstate", mask::FMU_STATE) {
            return st;
        }
        let Some(p) = registry_get(&STATES, s) else {
            return inst.error("fmi2SetFMUstate: not a live FMU state of this FMU");
        };
        // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
        let saved = unsafe { &*(p as *const Instance<M>) };
        restore(inst, saved);
        OK
    })
}

fn restore<M: Model>(inst: &mut Instance<M>, saved: &Instance<M>) {
    // keep this instance's identity and logging, take the simulation state
    inst.state = saved.state;
    inst.model = saved.model.clone();
    inst.values = saved.values.clone();
    inst.t0 = saved.t0;
    inst.t = saved.t;
    inst.stop_time = saved.stop_time;
    inst.last_successful_time = saved.last_successful_time;
    inst.dirty = true;
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `s` must be NULL or a valid pointer (FMI 2.0).
pub unsafe fn free_fmu_state<M: Model>(c: *mut c_void, s: *mut *mut c_void) -> Status {
    with::<M>(c, "fmi2FreeFMUstate", |inst| {
        if s.is_null() {
            return OK;
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        let p = unsafe { *s };
        if p.is_null() {
            return OK;
        }
        let Some(obj) = registry_remove(&STATES, p) else {
            return inst.error("fmi2FreeFMUstate: not a live FMU state (already freed?)");
        };
        // SAFETY: it was live, so `obj` is a leaked `Box<Instance<M>>`, freed once here.
        drop(unsafe { Box::from_raw(obj as *mut Instance<M>) });
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *s = std::ptr::null_mut() };
        OK
    })
}

const MAGIC: &[u8; 8] = b"BICOFMU\0";
/// Version of the serialized state format.
pub const STATE_FORMAT_VERSION: u32 = 1;

fn serialize_state<M: Model>(s: &Instance<M>) -> Vec<u8> {
    let mut nums = vec![
        s.state as f64,
        s.t0,
        s.t,
        s.stop_time.unwrap_or(f64::NAN),
        s.last_successful_time,
        s.values.len() as f64,
    ];
    nums.extend_from_slice(&s.values);
    let mut model = Vec::new();
    s.model.save(&mut model);
    nums.push(model.len() as f64);
    nums.extend(model);
    let guid = guid::<M>();
    let mut out = Vec::with_capacity(16 + guid.len() + nums.len() * 8);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&STATE_FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    for x in nums {
        out.extend_from_slice(&x.to_le_bytes());
    }
    out
}

fn deserialize_state<M: Model>(bytes: &[u8], into: &mut Instance<M>) -> Result<(), String> {
    let take = |b: &[u8], at: usize, n: usize| {
        b.get(at..at + n)
            .ok_or_else(|| "truncated".to_string())
            .map(|s| s.to_vec())
    };
    if take(bytes, 0, 8)? != MAGIC {
        return Err("not a serialized state of this FMU (bad magic)".into());
    }
    let version = u32::from_le_bytes(take(bytes, 8, 4)?.try_into().expect("4 bytes"));
    if version != STATE_FORMAT_VERSION {
        return Err(format!(
            "state format version {version}, this binary reads {STATE_FORMAT_VERSION}"
        ));
    }
    let glen = u32::from_le_bytes(take(bytes, 12, 4)?.try_into().expect("4 bytes")) as usize;
    let g = String::from_utf8(take(bytes, 16, glen)?).map_err(|_| "bad GUID")?;
    if g != guid::<M>() {
        return Err(format!("state is from another model or version (GUID {g})"));
    }
    let body = &bytes[16 + glen..];
    if body.len() % 8 != 0 {
        return Err("truncated".into());
    }
    let nums: Vec<f64> = body
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    let at = |i: usize| nums.get(i).copied().ok_or_else(|| "truncated".to_string());
    let vars = M::variables();
    if at(5)? != vars.len() as f64 {
        return Err(format!(
            "variable count {} differs from this model's {}",
            at(5)?,
            vars.len()
        ));
    }
    let nvals = vars.len();
    let values = nums.get(6..6 + nvals).ok_or("truncated")?.to_vec();
    let mlen_f = at(6 + nvals)?;
    if mlen_f != nums.len() as f64 - (7 + nvals) as f64 {
        return Err(format!(
            "model data length {mlen_f} does not match the {} numbers present",
            nums.len() - (7 + nvals)
        ));
    }
    let model_data = &nums[7 + nvals..];
    for (name, x) in [
        ("t0", at(1)?),
        ("t", at(2)?),
        ("last successful time", at(4)?),
    ] {
        if !x.is_finite() {
            return Err(format!("state: {name} = {x} is not finite"));
        }
    }
    let stop = at(3)?;
    if stop.is_infinite() {
        return Err(format!("state: stop time = {stop} is not finite"));
    }
    for (v, x) in vars.iter().zip(&values) {
        let ok = match v.ty {
            VarType::Real => true,
            VarType::Integer => {
                x.fract() == 0.0 && (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(x)
            }
            VarType::Boolean => *x == 0.0 || *x == 1.0,
        };
        if !ok {
            return Err(format!(
                "state: `{}` = {x} is not a valid {}",
                v.name,
                expected(v.ty)
            ));
        }
    }
    M::validate_state(&values, model_data)?;
    let mut model = into.model.clone();
    model.load(&values, model_data)?;
    let state_f = at(0)?;
    let state = state_f as u32;
    if state_f != f64::from(state)
        || ![
            INSTANTIATED,
            INIT,
            STEP_COMPLETE,
            STEP_FAILED,
            ST_TERMINATED,
            ST_ERROR,
        ]
        .contains(&state)
    {
        return Err(format!("bad instance state {state}"));
    }
    into.state = state;
    into.t0 = at(1)?;
    into.t = at(2)?;
    let stop = at(3)?;
    into.stop_time = (!stop.is_nan()).then_some(stop);
    into.last_successful_time = at(4)?;
    into.values = values;
    into.model = model;
    into.dirty = true;
    Ok(())
}

/// # Safety
/// `s` must be a state from `fmi2GetFMUstate`; `size` a valid pointer.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: *mut c_void,
    s: *mut c_void,
    size: *mut usize,
) -> Status {
    with::<M>(c, "fmi2SerializedFMUstateSize", |inst| {
        let Some(p) = registry_get(&STATES, s).filter(|_| !size.is_null()) else {
            return inst.error("fmi2SerializedFMUstateSize: not a live FMU state, or size is NULL");
        };
        // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
        let st = unsafe { &*(p as *const Instance<M>) };
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *size = serialize_state(st).len() };
        OK
    })
}

/// # Safety
/// `bytes` must have room for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: *mut c_void,
    s: *mut c_void,
    bytes: *mut c_char,
    size: usize,
) -> Status {
    with::<M>(c, "fmi2SerializeFMUstate", |inst| {
        let Some(p) = registry_get(&STATES, s).filter(|_| !bytes.is_null()) else {
            return inst.error("fmi2SerializeFMUstate: not a live FMU state, or buffer is NULL");
        };
        // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
        let data = serialize_state(unsafe { &*(p as *const Instance<M>) });
        if data.len() > size {
            return inst.error(&format!(
                "fmi2SerializeFMUstate: buffer of {size} bytes is smaller than {}",
                data.len()
            ));
        }
        // SAFETY: `bytes` has room for `size >= data.len()` bytes per the caller's contract.
        unsafe { std::ptr::copy_nonoverlapping(data.as_ptr(), bytes as *mut u8, data.len()) };
        OK
    })
}

/// # Safety
/// `bytes` must hold `size` bytes; `out` must be a valid pointer.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: *mut c_void,
    bytes: *const c_char,
    size: usize,
    out: *mut *mut c_void,
) -> Status {
    with::<M>(c, "fmi2DeSerializeFMUstate", |inst| {
        if bytes.is_null() || out.is_null() {
            return inst.error("fmi2DeSerializeFMUstate: buffer or state pointer is NULL");
        }
        // SAFETY: `bytes` holds `size` bytes per the caller's contract.
        let data = unsafe { std::slice::from_raw_parts(bytes as *const u8, size) };
        let mut snapshot = inst.clone();
        if let Err(e) = deserialize_state(data, &mut snapshot) {
            return inst.error(&format!("fmi2DeSerializeFMUstate: {e}"));
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        let existing = unsafe { *out };
        if let Some(p) = registry_get(&STATES, existing) {
            // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
            unsafe { *(p as *mut Instance<M>) = snapshot };
        } else {
            let h = registry_add(&STATES, Box::into_raw(Box::new(snapshot)) as usize);
            // SAFETY: non-NULL, valid per the caller's contract.
            unsafe { *out = h };
        }
        OK
    })
}

/// Exports the FMI 2.0 common and Co-Simulation functions for model type `$m`.
#[macro_export]
macro_rules! export_fmu {
    ($m:ty) => {
        use std::ffi::{c_char, c_int, c_uint, c_void};
        use $crate::fmi2 as api;

        /// `fmi2GetTypesPlatform`.
        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
            c"default".as_ptr()
        }
        /// `fmi2GetVersion`.
        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const c_char {
            c"2.0".as_ptr()
        }
        /// `fmi2SetDebugLogging`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: *mut c_void,
            on: c_int,
            n: usize,
            cats: *const *const c_char,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::set_debug_logging::<$m>(c, on, n, cats) }
        }
        /// `fmi2Instantiate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Instantiate(
            name: *const c_char,
            ty: c_int,
            guid: *const c_char,
            resources: *const c_char,
            functions: *const api::CallbackFunctions,
            visible: c_int,
            logging_on: c_int,
        ) -> *mut c_void {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe {
                api::instantiate::<$m>(name, ty, guid, resources, functions, visible, logging_on)
            }
        }
        /// `fmi2FreeInstance`.
        #[no_mangle]
        pub extern "C" fn fmi2FreeInstance(c: *mut c_void) {
            api::free_instance::<$m>(c)
        }
        /// `fmi2SetupExperiment`.
        #[no_mangle]
        pub extern "C" fn fmi2SetupExperiment(
            c: *mut c_void,
            tol_defined: c_int,
            tol: f64,
            start: f64,
            stop_defined: c_int,
            stop: f64,
        ) -> c_int {
            api::setup_experiment::<$m>(c, tol_defined, tol, start, stop_defined, stop)
        }
        /// `fmi2EnterInitializationMode`.
        #[no_mangle]
        pub extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> c_int {
            api::enter_initialization_mode::<$m>(c)
        }
        /// `fmi2ExitInitializationMode`.
        #[no_mangle]
        pub extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> c_int {
            api::exit_initialization_mode::<$m>(c)
        }
        /// `fmi2Terminate`.
        #[no_mangle]
        pub extern "C" fn fmi2Terminate(c: *mut c_void) -> c_int {
            api::terminate::<$m>(c)
        }
        /// `fmi2Reset`.
        #[no_mangle]
        pub extern "C" fn fmi2Reset(c: *mut c_void) -> c_int {
            api::reset::<$m>(c)
        }
        /// `fmi2GetReal`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetReal(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *mut f64,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_real::<$m>(c, vr, n, v) }
        }
        /// `fmi2GetInteger`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *mut c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_integer::<$m>(c, vr, n, v) }
        }
        /// `fmi2GetBoolean`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *mut c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_boolean::<$m>(c, vr, n, v) }
        }
        /// `fmi2GetString`.
        #[no_mangle]
        pub extern "C" fn fmi2GetString(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            _v: *mut *const c_char,
        ) -> c_int {
            api::no_strings::<$m>(c, "fmi2GetString", vr, n)
        }
        /// `fmi2SetReal`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetReal(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *const f64,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::set_real::<$m>(c, vr, n, v) }
        }
        /// `fmi2SetInteger`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *const c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::set_integer::<$m>(c, vr, n, v) }
        }
        /// `fmi2SetBoolean`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *const c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::set_boolean::<$m>(c, vr, n, v) }
        }
        /// `fmi2SetString`.
        #[no_mangle]
        pub extern "C" fn fmi2SetString(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            _v: *const *const c_char,
        ) -> c_int {
            api::no_strings::<$m>(c, "fmi2SetString", vr, n)
        }
        /// `fmi2GetFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_fmu_state::<$m>(c, s) }
        }
        /// `fmi2SetFMUstate`.
        #[no_mangle]
        pub extern "C" fn fmi2SetFMUstate(c: *mut c_void, s: *mut c_void) -> c_int {
            api::set_fmu_state::<$m>(c, s)
        }
        /// `fmi2FreeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::free_fmu_state::<$m>(c, s) }
        }
        /// `fmi2SerializedFMUstateSize`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: *mut c_void,
            s: *mut c_void,
            size: *mut usize,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::serialized_fmu_state_size::<$m>(c, s, size) }
        }
        /// `fmi2SerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: *mut c_void,
            s: *mut c_void,
            b: *mut c_char,
            size: usize,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::serialize_fmu_state::<$m>(c, s, b, size) }
        }
        /// `fmi2DeSerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: *mut c_void,
            b: *const c_char,
            size: usize,
            s: *mut *mut c_void,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::deserialize_fmu_state::<$m>(c, b, size, s) }
        }
        /// `fmi2GetDirectionalDerivative` (not provided).
        #[no_mangle]
        pub extern "C" fn fmi2GetDirectionalDerivative(
            c: *mut c_void,
            _u: *const c_uint,
            _nu: usize,
            _z: *const c_uint,
            _nz: usize,
            _dv: *const f64,
            _df: *mut f64,
        ) -> c_int {
            api::unsupported::<$m>(
                c,
                "fmi2GetDirectionalDerivative",
                "providesDirectionalDerivative=\"false\"",
            )
        }
        /// `fmi2SetRealInputDerivatives` (not provided).
        #[no_mangle]
        pub extern "C" fn fmi2SetRealInputDerivatives(
            c: *mut c_void,
            _vr: *const c_uint,
            _n: usize,
            _o: *const c_int,
            _v: *const f64,
        ) -> c_int {
            api::unsupported::<$m>(
                c,
                "fmi2SetRealInputDerivatives",
                "canInterpolateInputs=\"false\"",
            )
        }
        /// `fmi2GetRealOutputDerivatives` (not provided).
        #[no_mangle]
        pub extern "C" fn fmi2GetRealOutputDerivatives(
            c: *mut c_void,
            _vr: *const c_uint,
            _n: usize,
            _o: *const c_int,
            _v: *mut f64,
        ) -> c_int {
            api::unsupported::<$m>(
                c,
                "fmi2GetRealOutputDerivatives",
                "maxOutputDerivativeOrder=\"0\"",
            )
        }
        /// `fmi2DoStep`.
        #[no_mangle]
        pub extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, no_set_prior: c_int) -> c_int {
            api::do_step::<$m>(c, t, h, no_set_prior)
        }
        /// `fmi2CancelStep` (steps are synchronous).
        #[no_mangle]
        pub extern "C" fn fmi2CancelStep(c: *mut c_void) -> c_int {
            api::unsupported::<$m>(
                c,
                "fmi2CancelStep",
                "steps are synchronous, nothing to cancel",
            )
        }
        /// `fmi2GetStatus` (steps are synchronous).
        #[no_mangle]
        pub extern "C" fn fmi2GetStatus(c: *mut c_void, _k: c_int, _v: *mut c_int) -> c_int {
            api::unsupported::<$m>(c, "fmi2GetStatus", "steps are synchronous")
        }
        /// `fmi2GetRealStatus` (fmi2LastSuccessfulTime).
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, k: c_int, v: *mut f64) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_real_status::<$m>(c, k, v) }
        }
        /// `fmi2GetIntegerStatus` (none defined).
        #[no_mangle]
        pub extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _k: c_int, _v: *mut c_int) -> c_int {
            api::unsupported::<$m>(c, "fmi2GetIntegerStatus", "no integer status is defined")
        }
        /// `fmi2GetBooleanStatus` (fmi2Terminated).
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: *mut c_void,
            k: c_int,
            v: *mut c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_boolean_status::<$m>(c, k, v) }
        }
        /// `fmi2GetStringStatus` (none defined).
        #[no_mangle]
        pub extern "C" fn fmi2GetStringStatus(
            c: *mut c_void,
            _k: c_int,
            _v: *mut *const c_char,
        ) -> c_int {
            api::unsupported::<$m>(c, "fmi2GetStringStatus", "no string status is defined")
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Var;
    use std::path::PathBuf;

    /// A model whose step panics, to show the panic stays inside the FMU.
    #[derive(Clone)]
    struct Panicky;

    impl Model for Panicky {
        const IDENTIFIER: &'static str = "Panicky";
        const DESCRIPTION: &'static str = "test";
        const NOTES: &'static str = "";
        fn variables() -> &'static [Var] {
            static V: std::sync::OnceLock<Vec<Var>> = std::sync::OnceLock::new();
            V.get_or_init(|| vec![Var::output("y", None, false, "output")])
        }
        fn new() -> Self {
            Panicky
        }
        fn initialize(&mut self, _: f64, _: &mut [f64]) -> Result<(), String> {
            Ok(())
        }
        fn calculate(&mut self, _: f64, _: &mut [f64]) -> Result<(), String> {
            Ok(())
        }
        fn do_step(&mut self, _: f64, _: f64, _: &mut [f64]) -> Result<(), String> {
            panic!("deliberate test panic")
        }
        fn save(&self, _: &mut Vec<f64>) {}
        fn load(&mut self, _: &[f64], _: &[f64]) -> Result<(), String> {
            Ok(())
        }
    }

    #[test]
    fn a_panic_in_the_model_becomes_fatal_not_an_abort() {
        let cb = CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        let guid = CString::new(guid::<Panicky>()).unwrap();
        // SAFETY: valid strings and callbacks, as an importer passes them.
        let c = unsafe {
            instantiate::<Panicky>(
                c"p".as_ptr(),
                CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        assert_eq!(setup_experiment::<Panicky>(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(enter_initialization_mode::<Panicky>(c), OK);
        assert_eq!(exit_initialization_mode::<Panicky>(c), OK);
        assert_eq!(do_step::<Panicky>(c, 0.0, 0.1, 0), FATAL);
        // a fatal instance stays fatal; freeing it is still safe
        assert_eq!(do_step::<Panicky>(c, 0.0, 0.1, 0), FATAL);
        free_instance::<Panicky>(c);
        assert_eq!(do_step::<Panicky>(c, 0.0, 0.1, 0), ERROR);
    }

    #[test]
    fn resource_uris() {
        assert_eq!(
            parse_file_uri("file:///tmp/a%20b/resources"),
            Some(PathBuf::from("/tmp/a b/resources"))
        );
        assert_eq!(parse_file_uri("file:/tmp/x"), Some(PathBuf::from("/tmp/x")));
        assert_eq!(
            parse_file_uri("file://localhost/tmp/x"),
            Some(PathBuf::from("/tmp/x"))
        );
        assert_eq!(parse_file_uri("file://server/tmp/x"), None);
        assert_eq!(parse_file_uri("http://x/y"), None);
        assert_eq!(parse_file_uri("file:///bad%zz"), None);
    }
}
