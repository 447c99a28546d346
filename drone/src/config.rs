//! The flight configuration (TOML). Every section has defaults (the paper's vehicle), so
//! an empty file is a valid configuration; unknown keys are errors.

use crate::error::{refuse, Error, Result};
use controller::estimation::calibration::CalibrationConfig;
use controller::estimation::filter::{EstimatorConfig, FilterGains};
use controller::estimation::position::PositionFilterConfig;
use controller::field;
use controller::flat::ShapingConfig;
use controller::flight::board::{self, BoardMap, EscMap, ServoMap};
use controller::flight::{CoreConfig, HealthConfig};
use controller::params::Params;
use controller::position::{FailsafeConfig, PositionGains};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The whole configuration.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Vehicle parameters, gains and limits (paper names: m, J, k_R, ...).
    pub vehicle: Params,
    /// Attitude estimator (k_p, k_b from `gimbal_rig tune`).
    pub estimator: Estimator,
    /// Thrust -> ESC pulse calibration.
    pub esc: Esc,
    /// Tilt -> servo position mapping.
    pub servos: Servos,
    /// Failsafe thresholds (the core's names: `stale_s`, `max_tilt_deg`, `arm_max_tilt_deg`).
    pub failsafe: HealthConfig,
    /// What to fly.
    pub mission: Mission,
    /// Lidar mounting.
    pub lidar: Lidar,
    /// Pre-arm calibration at rest (gyro bias, initial attitude, sanity checks).
    pub calibration: CalibrationConfig,
    /// Position control: the source and the mission. `source = "none"` (the
    /// default) keeps the paper's attitude + altitude hover of `[mission]`.
    pub position: Position,
    /// MAVLink telemetry and parameters for a ground station (off by default).
    pub telemetry: crate::telemetry::TelemetryConfig,
}

/// Where the horizontal position comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PositionSource {
    /// No position control: attitude and altitude only (the paper's hover).
    #[default]
    None,
    /// A down-looking optical-flow + range module on a UART, MSP v2 (MTF-01, 3901-L0X).
    Flow,
    /// Motion capture over UDP, MAVLink ATT_POS_MOCAP / VISION_POSITION_ESTIMATE.
    Mocap,
}

impl PositionSource {
    /// `none`, `flow` or `mocap`.
    pub fn name(self) -> &'static str {
        match self {
            PositionSource::None => "none",
            PositionSource::Flow => "flow",
            PositionSource::Mocap => "mocap",
        }
    }
}

/// The `[position]` section (docs/position-flight.md lists every key and its range).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Position {
    /// `none` (default), `flow` or `mocap`.
    pub source: PositionSource,
    /// Mission file (take-off, hold, waypoints, land; [`crate::mission`]); required with a
    /// source. A relative path is taken relative to the configuration file.
    pub mission: Option<PathBuf>,
    /// Flow module serial port.
    pub flow_port: String,
    /// Its baud rate, in [9600, 3000000].
    pub flow_baud: u32,
    /// Its output rate (Hz), in [1, 400]: the interval the raw motion is accumulated over.
    pub flow_rate_hz: f64,
    /// Raw motion counts per degree of flow (INAV's `opflow_scale`), in [0.1, 1000].
    pub flow_counts_per_deg: f64,
    /// Motion-capture UDP address to bind (`host:port`).
    pub mocap_bind: String,
    /// Motion-capture latency, capture to arrival (s), in [0, 0.5]: subtracted from the
    /// arrival time to date the fix (latency compensation, E4).
    pub mocap_latency_s: f64,
    /// The motion-capture sender to trust: an IP address or `ip:port` (empty: the sender of
    /// the first valid pose, latched for the flight). Poses from any other sender are
    /// rejected and counted.
    pub mocap_sender: String,
    /// The sender's MAVLink system id, 1..=255 (0: the first valid pose's, latched).
    pub mocap_sysid: u8,
    /// The sender's MAVLink component id, 1..=255 (0: the first valid pose's, latched).
    pub mocap_compid: u8,
    /// MAVLink 2 message signing: a file holding the 32-byte secret key shared with the
    /// sender, as 64 hexadecimal digits (relative to the configuration file). With it only
    /// frames signed with the key are taken, each once; unsigned, wrongly signed and
    /// replayed frames are dropped and counted. Absent: unsigned frames are taken.
    pub mocap_signing_key: Option<PathBuf>,
    /// The position law's gains and limits (`tilt_max` in rad).
    pub gains: PositionGains,
    /// The position filter's noise figures.
    pub filter: PositionFilterConfig,
    /// Source-loss failsafe: timeout, descent rate, landed altitude; the thrust
    /// shortfall's time.
    pub failsafe: FailsafeConfig,
    /// Setpoint shaping (`[position.shaping]`).
    pub shaping: ShapingConfig,
    /// Tell the attitude estimator the vehicle's acceleration while tracking (E7,
    /// `StateEstimator::set_linear_acceleration`): the estimated velocity's change while the
    /// fix is fresh, else the reference's. Without it a sustained horizontal acceleration
    /// tilts the estimate toward the thrust axis.
    pub acc_compensation: bool,
}

impl Default for Position {
    fn default() -> Self {
        Self {
            source: PositionSource::None,
            mission: None,
            flow_port: "/dev/ttyAMA2".into(),
            flow_baud: 115_200,
            flow_rate_hz: 100.0,
            flow_counts_per_deg: crate::msp::INAV_DEFAULT_OPFLOW_SCALE,
            mocap_bind: "0.0.0.0:14550".into(),
            mocap_latency_s: 0.01,
            mocap_sender: String::new(),
            mocap_sysid: 0,
            mocap_compid: 0,
            mocap_signing_key: None,
            gains: PositionGains::default(),
            filter: PositionFilterConfig::default(),
            failsafe: FailsafeConfig::default(),
            shaping: ShapingConfig::default(),
            acc_compensation: true,
        }
    }
}

impl Position {
    /// Checks every number of the section (whatever the source, so that a file is either
    /// valid or not).
    pub fn validate(&self, p: &Params) -> Result<()> {
        if !(9600..=3_000_000).contains(&self.flow_baud) {
            refuse!(
                "[position] flow_baud = {} must be in [9600, 3000000]",
                self.flow_baud
            );
        }
        core_row("[position]", "flow_rate_hz", self.flow_rate_hz)?;
        core_row(
            "[position]",
            "flow_counts_per_deg",
            self.flow_counts_per_deg,
        )?;
        core_row("[position]", "mocap_latency_s", self.mocap_latency_s)?;
        self.gains
            .validate(p)
            .map_err(Error::field("[position.gains]"))?;
        self.filter
            .validate()
            .map_err(Error::field("[position.filter]"))?;
        self.failsafe
            .validate()
            .map_err(Error::field("[position.failsafe]"))?;
        self.shaping
            .validate()
            .map_err(Error::field("[position.shaping]"))?;
        if self.source != PositionSource::None && self.mission.is_none() {
            refuse!(
                "[position] source = \"{}\" needs a mission file (mission = \"PATH\")",
                self.source.name()
            );
        }
        if self.source == PositionSource::Mocap {
            self.mocap_bind
                .parse::<std::net::SocketAddr>()
                .map_err(|_| {
                    Error::Setting(format!(
                        "[position] mocap_bind = {:?}: expected host:port, e.g. 0.0.0.0:14550",
                        self.mocap_bind
                    ))
                })?;
        }
        self.mocap_pin()?;
        Ok(())
    }

    /// The motion-capture senders trusted: `mocap_sender`, `mocap_sysid`, `mocap_compid`.
    pub fn mocap_pin(&self) -> Result<crate::mocap::SourcePin> {
        let s = self.mocap_sender.trim();
        let (ip, port) = if s.is_empty() {
            (None, None)
        } else if let Ok(a) = s.parse::<std::net::SocketAddr>() {
            (Some(a.ip()), Some(a.port()))
        } else if let Ok(ip) = s.parse::<std::net::IpAddr>() {
            (Some(ip), None)
        } else {
            refuse!(
                "[position] mocap_sender = {:?}: expected an IP address or ip:port, e.g. 192.168.1.10 or 192.168.1.10:14551 (empty: the first sender)",
                self.mocap_sender
            );
        };
        let id = |x: u8| (x != 0).then_some(x);
        Ok(crate::mocap::SourcePin {
            ip,
            port,
            system_id: id(self.mocap_sysid),
            component_id: id(self.mocap_compid),
        })
    }
}

/// Estimator settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Estimator {
    /// k_p (rad/s).
    pub k_p: f64,
    /// k_b.
    pub k_b: f64,
    /// Accelerometer low-pass cut-off (Hz, 0 = none).
    pub acc_cutoff_hz: f64,
    /// Gyroscope low-pass cut-off (Hz, 0 = none).
    pub gyro_cutoff_hz: f64,
    /// Magnetometer low-pass cut-off (Hz, 0 = none).
    pub mag_cutoff_hz: f64,
    /// Vertical filter crossover (rad/s), in (0, 50].
    pub vertical_omega: f64,
}

impl Estimator {
    /// The control crate's estimator configuration (with the `[calibration]` section).
    pub fn config(&self, calibration: CalibrationConfig) -> EstimatorConfig {
        let cut = |x: f64| (x > 0.0).then_some(x);
        EstimatorConfig {
            k_p: self.k_p,
            k_b: self.k_b,
            acc_cutoff_hz: cut(self.acc_cutoff_hz),
            gyro_cutoff_hz: cut(self.gyro_cutoff_hz),
            mag_cutoff_hz: cut(self.mag_cutoff_hz),
            vertical_omega: self.vertical_omega,
            calibration,
            ..Default::default()
        }
    }
}

impl Default for Estimator {
    /// The paper's gains; the core's cut-offs and crossover.
    fn default() -> Self {
        let d = EstimatorConfig::default();
        let hz = |c: Option<f64>| c.unwrap_or(0.0);
        Self {
            k_p: FilterGains::PAPER.k_p,
            k_b: FilterGains::PAPER.k_b,
            acc_cutoff_hz: hz(d.acc_cutoff_hz),
            gyro_cutoff_hz: hz(d.gyro_cutoff_hz),
            mag_cutoff_hz: hz(d.mag_cutoff_hz),
            vertical_omega: d.vertical_omega,
        }
    }
}

/// ESC calibration: pairs (thrust N, pulse us), thrust increasing; linear in between
/// (`controller::flight::board::EscMap`, where the checks and the mapping live).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Esc {
    /// The table.
    pub table: Vec<[f64; 2]>,
    /// Pulse that stops the motor (us).
    pub stop_us: u16,
}

impl Default for Esc {
    /// The paper's motor and propeller (`board::PAPER_ESC_TABLE`).
    fn default() -> Self {
        Self {
            table: board::PAPER_ESC_TABLE.to_vec(),
            stop_us: board::PAPER_ESC_STOP_US,
        }
    }
}

impl Esc {
    /// The checked table (`EscMap::new`: 2 to 64 rows, thrust in [0, 1000] N and pulse in
    /// [500, 2500] us, both strictly increasing; `stop_us` in [500, 2500] and not above
    /// the first pulse); the error names `[esc]` and the row.
    pub fn map(&self) -> Result<EscMap> {
        EscMap::new(&self.table, self.stop_us).map_err(Error::Esc)
    }
}

/// Tilt servos (AX-12A).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Servos {
    /// Position (units) at zero tilt: left, right.
    pub offset: [f64; 2],
    /// +1 / -1: whether a positive tilt is a higher position (the two are mirrored).
    pub sign: [f64; 2],
}

impl Default for Servos {
    fn default() -> Self {
        let m = ServoMap::default();
        Self {
            offset: m.offset,
            sign: m.sign,
        }
    }
}

impl Servos {
    /// The mapping (`controller::flight::board::ServoMap`).
    pub fn map(&self) -> ServoMap {
        ServoMap {
            offset: self.offset,
            sign: self.sign,
        }
    }
}

/// The mission: hover at an altitude holding `R_d = I` (the paper's experiments).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Mission {
    /// Desired altitude (m). Paper case 1: 0.6, case 2: 0.4.
    pub z_d: f64,
}

impl Default for Mission {
    fn default() -> Self {
        Self { z_d: 0.6 }
    }
}

/// Lidar mounting.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Lidar {
    /// Range the lidar reads with the vehicle on the ground, subtracted (m).
    pub lidar_offset_m: f64,
}

impl Default for Lidar {
    fn default() -> Self {
        Self {
            lidar_offset_m: 0.0,
        }
    }
}

/// `Ok` when `v` is finite and in `[lo, hi]`; the error names the field and the range.
/// Checks `v` finite and in `[lo, hi]`; the error names `field` (a value as short as it
/// reads: 1e-300, not 300 digits).
/// Checks `v` against the flight core's table row `name` ([`CoreConfig::FIELDS`]); the
/// error names the row in `section`.
fn core_row(section: &'static str, name: &str, v: f64) -> Result<()> {
    field::row(&CoreConfig::FIELDS, name)
        .check(v)
        .map_err(Error::field(section))
}

pub(crate) fn range(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        refuse!("{field} = {v:?} must be finite and in [{lo}, {hi}] {unit}")
    }
}

/// Settings the flight configuration once spelled otherwise: (section, old key, the hint).
const RENAMED: [(&str, &str, &str); 3] = [
    (
        "failsafe",
        "stale_ms",
        "`stale_s`, in seconds (stale_ms = 100 is stale_s = 0.1)",
    ),
    (
        "estimator",
        "lowpass_hz",
        "`acc_cutoff_hz`, `gyro_cutoff_hz` and `mag_cutoff_hz` (Hz, 0 = none)",
    ),
    ("lidar", "ground_offset_m", "`lidar_offset_m`"),
];

/// What an unknown key of `text` is now called, if it is one of [`RENAMED`].
fn renamed_hint(text: &str) -> String {
    let Ok(t) = text.parse::<toml::Table>() else {
        return String::new();
    };
    RENAMED
        .iter()
        .filter(|(sect, key, _)| {
            t.get(*sect)
                .and_then(|v| v.as_table())
                .is_some_and(|s| s.contains_key(*key))
        })
        .map(|(sect, key, now)| format!("\n[{sect}] `{key}` is now {now}"))
        .collect()
}

impl Config {
    /// The board's maps of `[esc]` and `[servos]` (the ESC table checked).
    pub fn board(&self) -> Result<BoardMap> {
        Ok(BoardMap {
            esc: self.esc.map()?,
            servos: self.servos.map(),
        })
    }

    /// Checks every section: every number finite and in its documented range.
    pub fn validate(&self) -> Result<()> {
        self.vehicle.validate().map_err(Error::field("[vehicle]"))?;
        self.esc.map()?;
        for (i, s) in self.servos.sign.iter().enumerate() {
            if s.abs() != 1.0 {
                refuse!("[servos] sign[{i}] = {s}: must be 1 or -1");
            }
        }
        for (i, o) in self.servos.offset.iter().enumerate() {
            range(
                &format!("[servos] offset[{}]", i + 1),
                *o,
                0.0,
                1023.0,
                "units",
            )?;
        }
        for (name, hz) in [
            ("acc_cutoff_hz", self.estimator.acc_cutoff_hz),
            ("gyro_cutoff_hz", self.estimator.gyro_cutoff_hz),
            ("mag_cutoff_hz", self.estimator.mag_cutoff_hz),
        ] {
            // 0 is none; the core's row checks the rest
            if hz.is_nan() || hz < 0.0 {
                refuse!("[estimator] `{name}` = {hz:?} must be 0 (none) or in (0, 10000] Hz");
            }
        }
        self.estimator
            .config(self.calibration)
            .validate()
            .map_err(|e| {
                let sect = if e.field.starts_with("calibration.") {
                    ""
                } else {
                    "[estimator] "
                };
                Error::Setting(format!(
                    "{sect}{}",
                    e.to_string().replace("calibration.", "[calibration] ")
                ))
            })?;
        let f = &self.failsafe;
        core_row("[failsafe]", "stale_s", f.stale_s)?;
        core_row("[failsafe]", "max_tilt_deg", f.max_tilt_deg)?;
        core_row("[failsafe]", "arm_max_tilt_deg", f.arm_max_tilt_deg)?;
        core_row("[lidar]", "lidar_offset_m", self.lidar.lidar_offset_m)?;
        range(
            "[vehicle] control_rate_hz",
            self.vehicle.control_rate_hz,
            10.0,
            1000.0,
            "Hz",
        )?;
        core_row("[mission]", "z_d", self.mission.z_d)?;
        self.position.validate(&self.vehicle)?;
        self.telemetry.validate(self.vehicle.control_rate_hz)?;
        Ok(())
    }

    /// Reads and validates a file, with the ground station's parameter changes of its
    /// overlay (`crate::params::overlay_path`) over it if there is one.
    pub fn load(path: &Path) -> Result<Config> {
        let text = read("config", path)?;
        let mut table: toml::Table = toml::from_str(&text).map_err(|e| {
            Error::Setting(format!("{e}{}", renamed_hint(&text))).in_file("config", path)
        })?;
        let overlay = crate::params::overlay_path(path);
        if overlay.exists() {
            let over: toml::Table =
                toml::from_str(&read("parameter overlay", &overlay)?).map_err(|e| {
                    Error::Setting(e.to_string()).in_file("parameter overlay", &overlay)
                })?;
            crate::params::merge(&mut table, &over);
        }
        let mut c: Config = toml::Value::Table(table).try_into().map_err(|e| {
            Error::Setting(format!("{e}{}", renamed_hint(&text))).in_file("config", path)
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        for p in [&mut c.position.mission, &mut c.position.mocap_signing_key] {
            if let Some(m) = p.as_mut().filter(|m| m.is_relative()) {
                *m = dir.join(&*m);
            }
        }
        let what = if overlay.exists() {
            "config (with its parameter overlay)"
        } else {
            "config"
        };
        c.validate().map_err(|e| e.in_file(what, path))?;
        Ok(c)
    }

    /// Takes `k_p` and `k_b` from the output of `gimbal_rig tune` (top-level keys).
    pub fn apply_gains(&mut self, path: &Path) -> Result<()> {
        let text = read("gains", path)?;
        let t: toml::Table = toml::from_str(&text)
            .map_err(|e| Error::Setting(e.to_string()).in_file("gains", path))?;
        let get = |k: &str| {
            t.get(k).and_then(|v| v.as_float()).ok_or_else(|| {
                Error::Setting(format!(
                    "{}: no number `{k}` (expected the output of gimbal_rig tune)",
                    path.display()
                ))
            })
        };
        self.estimator.k_p = get("k_p")?;
        self.estimator.k_b = get("k_b")?;
        self.validate().map_err(|e| e.in_file("gains", path))
    }
}

/// The text of the `what` file `path`.
fn read(what: &'static str, path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|error| Error::Read {
        what,
        path: path.to_path_buf(),
        error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn esc_table_round_trips_and_servo_mapping_mirrors() {
        let e = Esc::default().map().unwrap();
        for f in [0.0, 1.0, 11.5, 23.03, 34.3] {
            assert!((e.thrust(e.pulse(f)) - f).abs() < 0.1, "{f}");
        }
        assert_eq!(e.pulse(100.0), 1900);
        let s = Servos::default().map();
        assert_eq!(s.units(0, 0.0), 512);
        assert!(s.units(0, 0.2) > 512 && s.units(1, 0.2) < 512);
        assert!((s.beta(1, s.units(1, 0.2)) - 0.2).abs() < 0.005);
    }

    /// The shipped configuration's board is the one the simulators put between their
    /// commands and the vehicle (`BoardMap::default`).
    #[test]
    fn the_shipped_board_is_the_simulators_board() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("flight.toml");
        let c = Config::load(&path).unwrap();
        assert_eq!(c.board().unwrap(), BoardMap::default());
    }

    #[test]
    fn gains_from_the_rig_tuner_apply() {
        let dir = std::env::temp_dir().join(format!("gains-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("gains.toml");
        std::fs::write(&p, "# gimbal_rig tune\nk_p = 0.52\nk_b = 0.0153\nf_p_hz = 0.083\n\n[[per_frequency]]\nfreq_hz = 1\n").unwrap();
        let mut c = Config::default();
        c.apply_gains(&p).unwrap();
        assert_eq!((c.estimator.k_p, c.estimator.k_b), (0.52, 0.0153));
        std::fs::write(&p, "k_p = 0.5\n").unwrap();
        assert!(c.apply_gains(&p).unwrap_err().to_string().contains("k_b"));
    }

    #[test]
    fn bad_configs_name_the_section() {
        let e = toml::from_str::<Config>("[esc]\ntable = [[0.0, 1500.0], [10.0, 1400.0]]")
            .unwrap()
            .validate()
            .unwrap_err();
        assert!(e.to_string().contains("[esc] table row 2"), "{e}");
        let e = toml::from_str::<Config>("[vehicle]\nm = -2.0")
            .unwrap()
            .validate()
            .unwrap_err();
        assert!(
            e.to_string().contains("[vehicle]") && e.to_string().contains("`m`"),
            "{e}"
        );
        assert!(toml::from_str::<Config>("[mission]\naltitude = 3").is_err());
    }

    #[test]
    fn position_defaults_to_none_and_a_source_needs_a_mission() {
        let c = Config::default();
        assert_eq!(c.position.source, PositionSource::None);
        c.validate().unwrap();
        let c: Config = toml::from_str("[position]\nsource = \"flow\"").unwrap();
        assert!(c.validate().unwrap_err().to_string().contains("mission"));
        let c: Config = toml::from_str(
            "[position]\nsource = \"mocap\"\nmission = \"m.toml\"\nmocap_bind = \"nowhere\"",
        )
        .unwrap();
        assert!(c.validate().unwrap_err().to_string().contains("mocap_bind"));
        assert!(toml::from_str::<Config>("[position]\nsource = \"gps\"").is_err());
        // round trip through the file the SIL writes
        let c: Config = toml::from_str(
            "[position]\nsource = \"flow\"\nmission = \"/m.toml\"\n[position.gains]\nk_x = [3.5, 3.5, 2.5]",
        )
        .unwrap();
        c.validate().unwrap();
        let back: Config = toml::from_str(&toml::to_string(&c).unwrap()).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn the_signing_key_is_found_beside_the_configuration() {
        let dir = std::env::temp_dir().join(format!("signing-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("flight.toml");
        std::fs::write(&p, "[position]\nmocap_signing_key = \"mocap.key\"\n").unwrap();
        let c = Config::load(&p).unwrap();
        let key = c.position.mocap_signing_key.unwrap();
        assert_eq!(key, dir.join("mocap.key"));
        // not there yet: the error names the file
        let e = crate::mocap::SigningKey::load(&key)
            .unwrap_err()
            .to_string();
        assert!(e.contains("mocap.key"), "{e}");
        std::fs::write(&key, "00".repeat(32)).unwrap();
        crate::mocap::SigningKey::load(&key).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_refused_file_is_a_typed_error_that_names_the_file_the_section_and_the_setting() {
        use crate::error::Error;
        let dir = std::env::temp_dir().join(format!("typed-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("flight.toml");
        std::fs::write(&p, "[vehicle]\nm = -2.0\n").unwrap();
        let e = Config::load(&p).unwrap_err();
        let Error::In { what, path, error } = &e else {
            panic!("{e:?}")
        };
        assert_eq!((*what, path.as_path()), ("config", p.as_path()));
        assert!(
            matches!(**error, Error::Field { section: "[vehicle]", error: ref f } if f.field == "m" && f.value == -2.0),
            "{error:?}"
        );
        // the message is whole, and anyhow's chain does not print it twice
        let chained = format!("{:#}", anyhow::Error::from(e));
        assert!(
            chained.contains("flight.toml") && chained.contains("`m`"),
            "{chained}"
        );
        assert_eq!(chained.matches("`m`").count(), 1, "{chained}");
        let e = Config::load(&dir.join("absent.toml")).unwrap_err();
        assert!(matches!(e, Error::Read { what: "config", .. }), "{e:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_renamed_setting_is_named_with_its_new_name() {
        let dir = std::env::temp_dir().join(format!("renamed-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("flight.toml");
        std::fs::write(&p, "[failsafe]\nstale_ms = 100.0\n").unwrap();
        let e = format!("{:#}", Config::load(&p).unwrap_err());
        assert!(e.contains("stale_s = 0.1"), "{e}");
        std::fs::write(&p, "[estimator]\nlowpass_hz = [10.0, 40.0, 10.0]\n").unwrap();
        let e = format!("{:#}", Config::load(&p).unwrap_err());
        assert!(e.contains("gyro_cutoff_hz"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn every_unsafe_value_is_refused_with_its_field_and_range() {
        for (text, field) in [
            ("[lidar]\nlidar_offset_m = 5", "[lidar] `lidar_offset_m`"),
            (
                "[estimator]\nvertical_omega = -4",
                "[estimator] `vertical_omega`",
            ),
            ("[failsafe]\nstale_s = inf", "[failsafe] `stale_s`"),
            ("[servos]\noffset = [1100.0, 512.0]", "[servos] offset[1]"),
            ("[estimator]\nk_p = nan", "[estimator] `k_p`"),
            (
                "[estimator]\nacc_cutoff_hz = -5.0",
                "[estimator] `acc_cutoff_hz`",
            ),
            (
                "[estimator]\ngyro_cutoff_hz = 1e308",
                "[estimator] `gyro_cutoff_hz`",
            ),
            (
                "[calibration]\nduration_s = 0.0",
                "[calibration] duration_s",
            ),
            (
                "[calibration]\nmax_bias_dps = 1e9",
                "[calibration] max_bias_dps",
            ),
            ("[vehicle]\ncontrol_rate_hz = 1e-300", "control_rate_hz"),
            ("[esc]\nstop_us = 0", "[esc] stop_us"),
            ("[position]\nflow_baud = 0", "[position] flow_baud"),
            (
                "[position]\nflow_rate_hz = inf",
                "[position] `flow_rate_hz`",
            ),
            (
                "[position]\nflow_counts_per_deg = 0",
                "[position] `flow_counts_per_deg`",
            ),
            (
                "[position]\nmocap_latency_s = 2",
                "[position] `mocap_latency_s`",
            ),
            (
                "[position]\nmocap_sender = \"the lab\"",
                "[position] mocap_sender",
            ),
            (
                "[position.gains]\nk_x = [4.0, nan, 2.5]",
                "[position.gains]",
            ),
            ("[position.gains]\ntilt_max = 2.0", "tilt_max"),
            (
                "[position.filter]\nacc_sigma = -1",
                "[position.filter] `acc_sigma`",
            ),
            (
                "[position.failsafe]\ndescent_rate = 9",
                "[position.failsafe]",
            ),
        ] {
            let c: Config = toml::from_str(text).unwrap();
            let e = c.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{text}: {e}");
            assert!(
                e.contains('[') && e.contains(']'),
                "{text}: no range in {e}"
            );
        }
    }
}
