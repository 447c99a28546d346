//! The flight configuration as MAVLink parameters (the parameter protocol's table): every
//! number and flag of [`Config`], under a name of at most 16 characters, and the overlay file
//! where a ground station's changes are kept.
//!
//! - **Names.** A section's prefix, then the key in capitals: `EST_K_P` is `[estimator] k_p`,
//!   `PG_K_X_1` is `[position.gains] k_x[1]` (arrays count from 1, a table's rows and
//!   columns as `ESC_TABLE_3_2`), and `[vehicle]`'s keys are bare (`M`, `K_R_2`), as the
//!   paper names them. Keys longer than their room are shortened by [`SHORT`]. A test
//!   checks every name's length and that no two are equal.
//! - **Types.** Floats are `MAV_PARAM_TYPE_REAL32`, integers `INT32`, flags `UINT8` (0 or 1),
//!   carried in the float field as MAVLink 1 does (PX4 and ArduPilot do the same).
//! - **Not parameters.** Text settings (ports, addresses, file paths, the position source)
//!   have no MAVLink type: they stay in the file.
//! - **Setting.** [`Params::set`] puts the value into a copy of the configuration, which must
//!   then pass [`Config::validate`] and the flight core's cross-checks
//!   ([`crate::flight::checked_core_config`]), so that no accepted value stops the motors in
//!   the air. A float sent as `f32` is taken as the shortest decimal that reads back as that
//!   `f32` (0.1, not 0.100000001).
//! - **Overlay.** Accepted changes go to `<config>.params.toml` next to the configuration
//!   file, written to a temporary file and renamed; [`Config::load`] reads it over the file.

use crate::config::Config;
use crate::error::{refuse, Error, Result};
use crate::mission::Mission;
use std::path::{Path, PathBuf};

/// A parameter name's longest length (MAVLink's `param_id`).
pub const MAX_NAME: usize = 16;

/// Section prefixes; `vehicle`'s keys are bare.
const SECTIONS: [(&str, &str); 14] = [
    ("vehicle", ""),
    ("estimator", "EST_"),
    ("esc", "ESC_"),
    ("servos", "SRV_"),
    ("failsafe", "FS_"),
    ("mission", "MIS_"),
    ("lidar", "LID_"),
    ("calibration", "CAL_"),
    ("position", "POS_"),
    ("position.gains", "PG_"),
    ("position.filter", "PF_"),
    ("position.failsafe", "PFS_"),
    ("position.shaping", "PSH_"),
    ("telemetry", "TEL_"),
];

/// Keys shortened to fit [`MAX_NAME`] with their prefix and index.
const SHORT: [(&str, &str); 21] = [
    ("acc_cutoff_hz", "ACC_CUT_HZ"),
    ("gyro_cutoff_hz", "GYRO_CUT_HZ"),
    ("mag_cutoff_hz", "MAG_CUT_HZ"),
    ("flow_sigma_rad_s", "FLOW_SIGMA"),
    ("fx_feedforward", "FX_FF"),
    ("flow_counts_per_deg", "FLOW_CPD"),
    ("mocap_latency_s", "MOCAP_LAT"),
    ("acc_compensation", "ACC_COMP"),
    ("min_thrust_to_weight", "MIN_TW"),
    ("max_thrust_to_weight", "MAX_TW"),
    ("hover_acc_noise", "HOV_ACC_N"),
    ("hover_estimator", "HOV_EST"),
    ("hover_noise", "HOV_NOISE"),
    ("arm_max_tilt_deg", "ARM_TILT"),
    ("vertical_omega", "VERT_OMEGA"),
    ("control_rate_hz", "CTRL_RATE_HZ"),
    ("servo_rate_max", "SRV_RATE_MX"),
    ("tilt_rate_max", "TILT_RATE_MX"),
    ("psi_accel_max", "PSI_ACC_MX"),
    ("psi_rate_max", "PSI_RATE_MX"),
    ("lidar_offset_m", "OFFSET_M"),
];

/// A parameter's MAVLink type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `MAV_PARAM_TYPE_REAL32`.
    Real,
    /// `MAV_PARAM_TYPE_INT32`.
    Int,
    /// `MAV_PARAM_TYPE_UINT8`, 0 or 1.
    Flag,
}

/// One step of a parameter's path in the configuration's TOML tree.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Step {
    /// A table's key.
    Key(String),
    /// An array's element (from 0).
    Index(usize),
}

/// One parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// Its MAVLink name.
    pub name: String,
    /// Where it is in the configuration.
    pub path: Vec<Step>,
    /// Its type.
    pub kind: Kind,
    /// Its value.
    pub value: f64,
}

impl Param {
    /// The setting as the configuration file spells it: `[estimator] k_p`, `J[2]`.
    pub fn setting(&self) -> String {
        let mut keys = Vec::new();
        let mut idx = String::new();
        for s in &self.path {
            match s {
                Step::Key(k) => keys.push(k.as_str()),
                Step::Index(i) => idx.push_str(&format!("[{}]", i + 1)),
            }
        }
        let (key, sect) = keys.split_last().map_or(("", &[][..]), |(k, s)| (*k, s));
        if sect.is_empty() {
            format!("{key}{idx}")
        } else {
            format!("[{}] {key}{idx}", sect.join("."))
        }
    }
}

/// The parameter table of a configuration, with the file it came from.
#[derive(Clone, Debug)]
pub struct Params {
    config: Config,
    running: Config,
    params: Vec<Param>,
    /// The overlay file (`None`: changes are not persisted, e.g. without `--config`).
    overlay: Option<PathBuf>,
}

fn name_of(section: &str, key: &str, idx: &[usize]) -> String {
    let prefix = SECTIONS
        .iter()
        .find(|(s, _)| *s == section)
        .map_or("", |(_, p)| *p);
    let key = SHORT
        .iter()
        .find(|(k, _)| *k == key)
        .map_or_else(|| key.to_uppercase(), |(_, s)| (*s).to_string());
    let mut n = format!("{prefix}{key}");
    for i in idx {
        n.push_str(&format!("_{}", i + 1));
    }
    n
}

fn walk(v: &toml::Value, path: &mut Vec<Step>, out: &mut Vec<Param>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                path.push(Step::Key(k.clone()));
                walk(x, path, out);
                path.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(Step::Index(i));
                walk(x, path, out);
                path.pop();
            }
        }
        leaf => {
            let (kind, value) = match leaf {
                toml::Value::Float(f) => (Kind::Real, *f),
                toml::Value::Integer(i) => (Kind::Int, *i as f64),
                toml::Value::Boolean(b) => (Kind::Flag, *b as u8 as f64),
                _ => return, // text: not a parameter
            };
            let keys: Vec<&str> = path
                .iter()
                .filter_map(|s| match s {
                    Step::Key(k) => Some(k.as_str()),
                    Step::Index(_) => None,
                })
                .collect();
            let idx: Vec<usize> = path
                .iter()
                .filter_map(|s| match s {
                    Step::Index(i) => Some(*i),
                    Step::Key(_) => None,
                })
                .collect();
            let Some((key, sect)) = keys.split_last() else {
                return;
            };
            out.push(Param {
                name: name_of(&sect.join("."), key, &idx),
                path: path.clone(),
                kind,
                value,
            });
        }
    }
}

fn table_of(cfg: &Config) -> Result<toml::Value> {
    toml::Value::try_from(cfg)
        .map_err(|e| Error::Setting(format!("the configuration as parameters: {e}")))
}

fn leaf_mut<'a>(v: &'a mut toml::Value, path: &[Step]) -> Option<&'a mut toml::Value> {
    path.iter().try_fold(v, |v, s| match s {
        Step::Key(k) => v.get_mut(k.as_str()),
        Step::Index(i) => v.get_mut(*i),
    })
}

/// The overlay file of the configuration file `config`: `flight.toml` ->
/// `flight.params.toml`, beside it.
pub fn overlay_path(config: &Path) -> PathBuf {
    let stem = config
        .file_stem()
        .map_or_else(|| "flight".into(), |s| s.to_string_lossy().into_owned());
    config.with_file_name(format!("{stem}.params.toml"))
}

/// Merges the overlay table `over` into `base` (tables key by key, the rest replaced).
pub fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Parameters read only when the flight program starts: the loop's period, the ports,
/// the telemetry link, the motion-capture pin. A set of one is persisted and takes effect
/// at the next start; the running core keeps the value it started with.
pub const AT_RESTART: [&str; 7] = [
    "CTRL_RATE_HZ",
    "TEL_",
    "POS_FLOW_BAUD",
    "POS_FLOW_RATE_HZ",
    "POS_FLOW_CPD",
    "POS_MOCAP_SYSID",
    "POS_MOCAP_COMPID",
];

/// Whether the parameter `name` takes effect only at the next start ([`AT_RESTART`]).
pub fn at_restart(name: &str) -> bool {
    AT_RESTART.iter().any(|r| {
        if r.ends_with('_') {
            name.starts_with(r)
        } else {
            name == *r
        }
    })
}

/// What an accepted set does.
#[derive(Clone, Debug)]
pub enum Applied {
    /// In force now: the configuration and mission to run the core with.
    Now(Box<(Config, Option<Mission>)>),
    /// Persisted; in force at the next start.
    AtRestart,
}

/// `cfg` with `value` at `at`, and its TOML tree.
fn with_value(cfg: &Config, at: &[Step], value: &toml::Value) -> Result<(Config, toml::Value)> {
    let mut tree = table_of(cfg)?;
    let slot = leaf_mut(&mut tree, at)
        .ok_or_else(|| Error::Setting("the parameter is not in the configuration".into()))?;
    *slot = value.clone();
    let c = tree
        .clone()
        .try_into()
        .map_err(|e: toml::de::Error| Error::Setting(e.to_string()))?;
    Ok((c, tree))
}

/// Every check of a configuration: its own, and the flight core's against its mission
/// (which is returned).
fn checked(cfg: &Config) -> Result<Option<Mission>> {
    cfg.validate()?;
    let mission = crate::flight::mission_of(cfg)?;
    crate::flight::checked_core_config(cfg, mission.clone())?;
    Ok(mission)
}

impl Params {
    /// The table of `config` (validated); changes persisted to `overlay` if given.
    pub fn new(config: Config, overlay: Option<PathBuf>) -> Result<Self> {
        let mut params = Vec::new();
        walk(&table_of(&config)?, &mut Vec::new(), &mut params);
        Ok(Self {
            running: config.clone(),
            config,
            params,
            overlay,
        })
    }

    /// Every parameter, in a fixed order (the index of the protocol).
    pub fn all(&self) -> &[Param] {
        &self.params
    }

    /// The parameter named `name`, and its index.
    pub fn find(&self, name: &str) -> Option<(usize, &Param)> {
        self.params.iter().enumerate().find(|(_, p)| p.name == name)
    }

    /// The configuration the table holds (with the changes that await a restart).
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The configuration the flight core runs with.
    pub fn running(&self) -> &Config {
        &self.running
    }

    /// Sets `name` to `value` (as a ground station sends it): the value is checked for its
    /// type, the configuration with it for every range and cross-check (the stored one, and
    /// for a parameter in force now the running one); on success it is persisted to the
    /// overlay and the table updated. Returns what the set does, or an error that names the
    /// parameter, its setting and why.
    pub fn set(&mut self, name: &str, value: f32) -> Result<Applied> {
        let Some((i, p)) = self.find(name) else {
            refuse!("parameter {name} refused: no such parameter");
        };
        let p = p.clone();
        let v = decimal(value);
        let new = match p.kind {
            Kind::Real => toml::Value::Float(v),
            Kind::Int if v.fract() == 0.0 && v.abs() < 2f64.powi(31) => {
                toml::Value::Integer(v as i64)
            }
            Kind::Flag if v == 0.0 || v == 1.0 => toml::Value::Boolean(v == 1.0),
            _ => refuse!(
                "parameter {name} ({}) = {v} refused: must be {}",
                p.setting(),
                if p.kind == Kind::Flag {
                    "0 or 1"
                } else {
                    "a whole number"
                }
            ),
        };
        let refused = |e: Error| {
            Error::Setting(format!(
                "parameter {name} ({}) = {v} refused: {e}",
                p.setting()
            ))
        };
        let (stored, tree) = with_value(&self.config, &p.path, &new).map_err(refused)?;
        checked(&stored).map_err(refused)?;
        let now = !at_restart(name);
        let running = if now {
            let (r, _) = with_value(&self.running, &p.path, &new).map_err(refused)?;
            let mission = checked(&r).map_err(refused)?;
            Some((r, mission))
        } else {
            None
        };
        if let Some(path) = &self.overlay {
            persist(path, &p.path, &tree)?;
        }
        self.params[i].value = v;
        self.config = stored;
        Ok(match running {
            Some((r, mission)) => {
                self.running = r.clone();
                Applied::Now(Box::new((r, mission)))
            }
            None => Applied::AtRestart,
        })
    }
}

/// The shortest decimal that reads back as `x` (an `f32` from a ground station), as `f64`.
pub fn decimal(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(x as f64)
}

/// Writes the setting at `at` into the overlay file (created if missing), atomically: the
/// value of `tree` (the new configuration) at the first array on the path, or the leaf (an
/// overlay holds arrays whole).
fn persist(path: &Path, at: &[Step], tree: &toml::Value) -> Result<()> {
    let mut over: toml::Table = match std::fs::read_to_string(path) {
        Ok(text) => text
            .parse()
            .map_err(|e| Error::Setting(format!("parameter overlay {}: {e}", path.display())))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => toml::Table::new(),
        // an overlay that cannot be read is not replaced (its changes would be lost)
        Err(e) => refuse!("cannot read the parameter overlay {}: {e}", path.display()),
    };
    let keys: Vec<&str> = at
        .iter()
        .map_while(|s| match s {
            Step::Key(k) => Some(k.as_str()),
            Step::Index(_) => None,
        })
        .collect();
    let steps: Vec<Step> = keys.iter().map(|k| Step::Key((*k).to_string())).collect();
    let mut tree = tree.clone();
    let value = leaf_mut(&mut tree, &steps).cloned().ok_or_else(|| {
        Error::Setting(format!("parameter path {at:?}: not in the configuration"))
    })?;
    let Some((last, sections)) = keys.split_last() else {
        refuse!("parameter path {at:?}: empty");
    };
    let mut cur = &mut over;
    for k in sections {
        cur = cur
            .entry((*k).to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| {
                Error::Setting(format!(
                    "parameter overlay {}: {k} is not a table",
                    path.display()
                ))
            })?;
    }
    cur.insert((*last).to_string(), value);
    let text =
        toml::to_string(&over).map_err(|e| Error::Setting(format!("parameter overlay: {e}")))?;
    write_durably(path, text.as_bytes())
}

/// `bytes` to `path` through a temporary file beside it: written, synced, renamed, and the
/// directory synced, so that a power cut leaves the old file or the new one (the temporary
/// file is removed if anything fails).
fn write_durably(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write as _;
    let tmp = path.with_extension(format!("toml.tmp{}", std::process::id()));
    let r = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r.map_err(Error::port(format!(
        "cannot write the parameter overlay {}",
        path.display()
    )))?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        // the rename itself made durable; a directory that cannot be opened for it (some
        // file systems) still has the file
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
