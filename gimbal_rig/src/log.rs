//! Gimbal logs: CSV with a header row (docs/conventions.md, logs), the run's settings as a
//! JSON header comment (so a report can be made from the log alone) and as a readable TOML
//! sidecar `LOG.csv.settings.toml`. The reader names the file and line of any problem.
//!
//! The reader (csv crate, serde [`Record`]) finds columns by name, in any order, and
//! ignores extra ones, so a log from another logger can be replayed and tuned. The
//! minimum column set is [`REQUIRED_COLUMNS`]: `t`, `freq_hz`, `roll_true`, `pitch_true`,
//! `acc_x..z`, `gyro_x..z`, `mag_x..z`; the other [`COLUMNS`] are optional and read as NaN
//! when absent. Every required value must be finite and `t` strictly increasing; see
//! [`crate::limits`] for the ranges. Without a settings comment or sidecar the reader falls
//! back to [`RunSettings::fallback`] (the paper's gains, the estimator's default low-pass
//! cut-offs, the default gimbal, the log's frequencies) and says so in [`Log::warnings`].

use crate::error::{bad_log, refuse, Result, RigError};
use crate::gimbal::Gimbal;
use crate::limits::{self, closed, open_closed};
use crate::simrig::SimConfig;
use controller::estimation::filter::{EstimatorConfig, ImuSample};
use controller::estimation::magcal::MagCalibration;
use controller::so3::Vec3;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};

/// The log's columns, in order. Angles in radians unless the name says `_deg`.
pub const COLUMNS: [&str; 25] = [
    "t",
    "freq_hz",
    "servo1_goal_deg",
    "servo2_goal_deg",
    "servo1_present_deg",
    "servo2_present_deg",
    "roll_true",
    "pitch_true",
    "acc_x",
    "acc_y",
    "acc_z",
    "gyro_x",
    "gyro_y",
    "gyro_z",
    "mag_x",
    "mag_y",
    "mag_z",
    "roll_est",
    "pitch_est",
    "yaw_est",
    "bias_x",
    "bias_y",
    "bias_z",
    "loop_period",
    "overrun",
];

/// Everything about a run that a report needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// Sinusoid amplitude (deg) at the servos.
    pub amplitude_deg: f64,
    /// Frequencies (Hz), one segment each.
    pub frequencies_hz: Vec<f64>,
    /// Duration of each segment (s).
    pub duration_s: f64,
    /// Which servos move: "both", "outer" or "inner".
    pub axes: String,
    /// Loop rate (Hz).
    pub rate_hz: f64,
    /// Estimator gains used live.
    pub k_p: f64,
    /// See `k_p`.
    pub k_b: f64,
    /// Accelerometer low-pass cut-off (Hz; absent: none), as the estimator's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acc_cutoff_hz: Option<f64>,
    /// Gyroscope low-pass cut-off (Hz; absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro_cutoff_hz: Option<f64>,
    /// Magnetometer low-pass cut-off (Hz; absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mag_cutoff_hz: Option<f64>,
    /// The gimbal geometry.
    pub gimbal: Gimbal,
    /// "sim", "sim-fast" or "hardware".
    pub backend: String,
    /// Servo port (hardware, or the simulator's pty).
    pub port: String,
    /// I2C bus device (hardware) or "sim".
    pub i2c: String,
    /// The simulator's settings (sim backends).
    pub sim: Option<SimConfig>,
    /// Magnetometer calibration applied before the estimator (logged mag is raw).
    pub mag_calibration: Option<MagCalibration>,
    /// Start time (UTC, RFC 3339-like).
    pub started: String,
}

/// The columns a log must have to be replayed, tuned and reported on.
pub const REQUIRED_COLUMNS: [&str; 13] = [
    "t",
    "freq_hz",
    "roll_true",
    "pitch_true",
    "acc_x",
    "acc_y",
    "acc_z",
    "gyro_x",
    "gyro_y",
    "gyro_z",
    "mag_x",
    "mag_y",
    "mag_z",
];

/// Walks a TOML value and fails on the first non-finite float, naming its path.
fn all_finite(path: &str, v: &toml::Value) -> Result<()> {
    match v {
        toml::Value::Float(x) if !x.is_finite() => {
            refuse!("{path} = {x} is out of range: must be finite")
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                all_finite(&format!("{path}[{i}]"), x)?;
            }
            Ok(())
        }
        toml::Value::Table(t) => {
            for (k, x) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                all_finite(&p, x)?;
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

impl RunSettings {
    /// Settings for a log that carries none: amplitude 20 deg, the log's frequencies,
    /// `k_p = 1.6 pi`, `k_b = 0.05` (the paper's), the estimator's default low-pass
    /// cut-offs, the default gimbal, no magnetometer calibration, backend "unknown".
    pub fn fallback(frequencies_hz: Vec<f64>, duration_s: f64, rate_hz: f64) -> Self {
        let d = EstimatorConfig::default();
        Self {
            amplitude_deg: 20.0,
            frequencies_hz,
            duration_s,
            axes: "both".into(),
            rate_hz,
            k_p: d.k_p,
            k_b: d.k_b,
            acc_cutoff_hz: d.acc_cutoff_hz,
            gyro_cutoff_hz: d.gyro_cutoff_hz,
            mag_cutoff_hz: d.mag_cutoff_hz,
            gimbal: Gimbal::default(),
            backend: "unknown".into(),
            port: "unknown".into(),
            i2c: "unknown".into(),
            sim: None,
            mag_calibration: None,
            started: "unknown".into(),
        }
    }

    /// Checks every numeric field: finite and in the range of [`crate::limits`]. The error
    /// names the field and the range.
    pub fn validate(&self) -> Result<()> {
        if let Ok(v) = toml::Value::try_from(self) {
            all_finite("", &v)?;
        }
        open_closed("amplitude_deg", self.amplitude_deg, limits::AMPLITUDE_DEG)?;
        limits::frequencies("frequencies_hz", &self.frequencies_hz)?;
        open_closed("duration_s", self.duration_s, limits::DURATION_S)?;
        closed("rate_hz", self.rate_hz, limits::RATE_HZ)?;
        // the estimator's own rows: k_p, k_b and the cut-offs
        self.estimator_config(self.k_p, self.k_b)
            .validate()
            .map_err(|e| RigError::Setting(e.to_string()))?;
        let cycles = self.duration_s * self.frequencies_hz.len() as f64 * self.rate_hz;
        if cycles > limits::MAX_ROWS as f64 {
            refuse!(
                "duration_s x {} frequencies x rate_hz = {cycles} cycles: at most {} (the most a log may hold)",
                self.frequencies_hz.len(),
                limits::MAX_ROWS
            );
        }
        if !matches!(self.axes.as_str(), "both" | "outer" | "inner") {
            refuse!("axes = {:?}: must be both, outer or inner", self.axes);
        }
        self.gimbal.validate().map_err(RigError::Setting)?;
        if let Some(s) = &self.sim {
            s.validate()?;
        }
        if let Some(c) = &self.mag_calibration {
            closed(
                "mag_calibration.field_strength",
                c.field_strength,
                (1e-6, 1e6),
            )?;
            for k in 0..3 {
                closed(
                    &format!("mag_calibration.offset[{k}]"),
                    c.offset[k],
                    (-1e6, 1e6),
                )?;
                for j in 0..3 {
                    closed(
                        &format!("mag_calibration.soft_iron[{k}][{j}]"),
                        c.soft_iron[k][j],
                        (-1e6, 1e6),
                    )?;
                }
            }
        }
        Ok(())
    }

    /// The estimator configuration of this run with gains `(k_p, k_b)`: the run's
    /// low-pass cut-offs, eq. (46) as written.
    pub fn estimator_config(&self, k_p: f64, k_b: f64) -> EstimatorConfig {
        EstimatorConfig {
            k_p,
            k_b,
            acc_cutoff_hz: self.acc_cutoff_hz,
            gyro_cutoff_hz: self.gyro_cutoff_hz,
            mag_cutoff_hz: self.mag_cutoff_hz,
            ..Default::default()
        }
    }
}

/// One log row.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Row {
    /// Values in [`COLUMNS`] order.
    pub v: [f64; 25],
}

impl Row {
    /// The value of a column.
    pub fn get(&self, col: &str) -> f64 {
        self.v[COLUMNS
            .iter()
            .position(|c| *c == col)
            .expect("known column")]
    }

    /// The IMU sample of this row, with `cal` applied to the magnetometer.
    pub fn sample(&self, cal: Option<&MagCalibration>) -> ImuSample {
        let v = &self.v;
        let mag = Vec3::new(v[14], v[15], v[16]);
        ImuSample {
            t: v[0],
            acc: Vec3::new(v[8], v[9], v[10]),
            gyro: Vec3::new(v[11], v[12], v[13]),
            mag: cal.map_or(mag, |c| c.apply(&mag)),
        }
    }
}

/// A log being written (csv crate), flushed every second and on drop, so an interrupted
/// run keeps every sample written so far. The two comment lines (format, settings as JSON)
/// come first, then the header row of [`COLUMNS`] and one record per cycle.
pub struct LogWriter {
    w: csv::Writer<std::fs::File>,
    path: PathBuf,
    rows: usize,
}

impl LogWriter {
    /// Creates the log and its sidecar, writing the header.
    pub fn create(path: &Path, settings: &RunSettings) -> Result<Self> {
        settings.validate().map_err(|e| e.within("run settings"))?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| RigError::file(format!("cannot create {}", dir.display()), e))?;
        }
        let mut f = std::fs::File::create(path)
            .map_err(|e| RigError::file(format!("cannot create log {}", path.display()), e))?;
        let comments = format!(
            "# gimbal_rig log v2\n# settings: {}\n",
            serde_json::to_string(settings).map_err(|e| RigError::file("settings as JSON", e))?
        );
        f.write_all(comments.as_bytes())
            .map_err(|e| RigError::file(format!("cannot write {}", path.display()), e))?;
        let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(f);
        w.write_record(COLUMNS)
            .and_then(|_| w.flush().map_err(csv::Error::from))
            .map_err(|e| RigError::file(format!("cannot write {}", path.display()), e))?;
        let sidecar = sidecar_path(path);
        write_atomic(
            &sidecar,
            toml::to_string(settings)
                .map_err(|e| RigError::file("settings as TOML", e))?
                .as_bytes(),
        )?;
        Ok(Self {
            w,
            path: path.to_path_buf(),
            rows: 0,
        })
    }

    /// Appends a row (shortest round-trip decimal of each value).
    pub fn push(&mut self, row: &Row) -> Result<()> {
        self.w
            .write_record(row.v.iter().map(|x| x.to_string()))
            .map_err(|e| RigError::file(format!("cannot write {}", self.path.display()), e))?;
        self.rows += 1;
        Ok(())
    }

    /// Flushes buffered rows to the file.
    pub fn flush(&mut self) -> Result<()> {
        self.w
            .flush()
            .map_err(|e| RigError::file(format!("cannot write {}", self.path.display()), e))
    }

    /// Rows written.
    pub fn rows(&self) -> usize {
        self.rows
    }
}

impl Drop for LogWriter {
    fn drop(&mut self) {
        let _ = self.w.flush();
    }
}

/// Writes `bytes` to a temporary file in `path`'s folder and renames it to `path`, so a
/// reader never sees a partial file and a failure leaves any previous file intact.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| RigError::Setting(format!("{}: not a file name", path.display())))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let res = (|| -> Result<()> {
        let mut f = std::fs::File::create(&tmp)
            .map_err(|e| RigError::file(format!("cannot create {}", tmp.display()), e))?;
        f.write_all(bytes)
            .and_then(|_| f.sync_all())
            .map_err(|e| RigError::file(format!("cannot write {}", tmp.display()), e))?;
        std::fs::rename(&tmp, path).map_err(|e| {
            RigError::file(
                format!("cannot rename {} to {}", tmp.display(), path.display()),
                e,
            )
        })
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

/// `LOG.csv.settings.toml` beside `LOG.csv`.
pub fn sidecar_path(log: &Path) -> PathBuf {
    let mut s = log.as_os_str().to_owned();
    s.push(".settings.toml");
    PathBuf::from(s)
}

/// A log read back.
#[derive(Clone, Debug)]
pub struct Log {
    /// Where it came from.
    pub path: PathBuf,
    /// The run's settings.
    pub settings: RunSettings,
    /// The rows.
    pub rows: Vec<Row>,
    /// What the reader had to assume (e.g. missing settings); callers print these.
    pub warnings: Vec<String>,
}

/// One CSV record, by column name (serde): the required columns of [`REQUIRED_COLUMNS`]
/// and the optional rest of [`COLUMNS`]. Extra columns are ignored.
#[derive(Debug, Deserialize)]
pub struct Record {
    t: f64,
    freq_hz: f64,
    servo1_goal_deg: Option<f64>,
    servo2_goal_deg: Option<f64>,
    servo1_present_deg: Option<f64>,
    servo2_present_deg: Option<f64>,
    roll_true: f64,
    pitch_true: f64,
    acc_x: f64,
    acc_y: f64,
    acc_z: f64,
    gyro_x: f64,
    gyro_y: f64,
    gyro_z: f64,
    mag_x: f64,
    mag_y: f64,
    mag_z: f64,
    roll_est: Option<f64>,
    pitch_est: Option<f64>,
    yaw_est: Option<f64>,
    bias_x: Option<f64>,
    bias_y: Option<f64>,
    bias_z: Option<f64>,
    loop_period: Option<f64>,
    overrun: Option<f64>,
}

impl Record {
    /// The row in [`COLUMNS`] order (absent optional columns are NaN).
    pub fn row(&self) -> Row {
        let o = |x: Option<f64>| x.unwrap_or(f64::NAN);
        Row {
            v: [
                self.t,
                self.freq_hz,
                o(self.servo1_goal_deg),
                o(self.servo2_goal_deg),
                o(self.servo1_present_deg),
                o(self.servo2_present_deg),
                self.roll_true,
                self.pitch_true,
                self.acc_x,
                self.acc_y,
                self.acc_z,
                self.gyro_x,
                self.gyro_y,
                self.gyro_z,
                self.mag_x,
                self.mag_y,
                self.mag_z,
                o(self.roll_est),
                o(self.pitch_est),
                o(self.yaw_est),
                o(self.bias_x),
                o(self.bias_y),
                o(self.bias_z),
                o(self.loop_period),
                o(self.overrun),
            ],
        }
    }
}

/// Run settings from a log's settings comment or sidecar. A version 1 log spelled the
/// cut-offs `lowpass_hz = [acc, gyro, mag]`; they are read as the estimator's three names.
fn settings_from(mut v: serde_json::Value) -> serde_json::Result<RunSettings> {
    if let Some(o) = v.as_object_mut() {
        if let Some(serde_json::Value::Array(c)) = o.get("lowpass_hz").cloned() {
            if c.len() == 3 {
                o.remove("lowpass_hz");
                for (name, x) in ["acc_cutoff_hz", "gyro_cutoff_hz", "mag_cutoff_hz"]
                    .iter()
                    .zip(c)
                {
                    if !x.is_null() {
                        o.insert(name.to_string(), x);
                    }
                }
            }
        }
    }
    serde_json::from_value(v)
}

/// Reads a log from a file; any problem is reported as `FILE:LINE: what`.
pub fn read(path: &Path) -> Result<Log> {
    let f = std::fs::File::open(path)
        .map_err(|e| RigError::file(format!("cannot open log {}", path.display()), e))?;
    let name = path.display().to_string();
    let mut log = read_from(BufReader::new(f), &name, || {
        let side = sidecar_path(path);
        match std::fs::read_to_string(&side) {
            Ok(text) => Ok(Some((
                toml::from_str(&text)
                    .map_err(|e| RigError::file(format!("{}: invalid settings", side.display()), e))
                    .and_then(|v| {
                        settings_from(v).map_err(|e| {
                            RigError::file(format!("{}: invalid settings", side.display()), e)
                        })
                    })?,
                side.display().to_string(),
            ))),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(RigError::file(format!("cannot read {}", side.display()), e)),
        }
    })?;
    log.path = path.to_path_buf();
    Ok(log)
}

/// Reads a log from bytes (no sidecar: without a settings comment the defaults apply).
/// The fuzz target and tests use this.
pub fn read_bytes(bytes: &[u8], name: &str) -> Result<Log> {
    read_from(bytes, name, || Ok(None))
}

/// The leading comment lines of a log (the settings comment among them) up to the header
/// row: the settings and where they were, the header line and its number.
#[allow(clippy::type_complexity)]
fn read_preamble<R: BufRead>(
    mut input: R,
    name: &str,
) -> Result<(Option<(RunSettings, String)>, String, usize)> {
    let mut settings: Option<(RunSettings, String)> = None;
    let mut line_no = 0usize;
    let header = loop {
        let mut line = String::new();
        // 1 MiB bounds what a line of a garbage file makes us buffer
        let got = (&mut input)
            .take(1 << 20)
            .read_line(&mut line)
            .map_err(|e| {
                RigError::file(
                    format!("{name}:{}: cannot read (not UTF-8?)", line_no + 1),
                    e,
                )
            })?;
        if got == 0 {
            bad_log!("{name}: no header row: not a gimbal_rig log");
        }
        line_no += 1;
        if !line.ends_with('\n') && got >= 1 << 20 {
            bad_log!("{name}:{line_no}: line longer than 1 MiB: not a gimbal_rig log");
        }
        let l = line.trim_end_matches(['\n', '\r']);
        if let Some(rest) = l.strip_prefix("# settings: ") {
            settings = Some((
                serde_json::from_str(rest)
                    .and_then(settings_from)
                    .map_err(|e| {
                        RigError::file(
                            format!("{name}:{line_no}: settings comment is not valid"),
                            e,
                        )
                    })?,
                format!("{name}:{line_no}"),
            ));
            continue;
        }
        if l.starts_with('#') || l.trim().is_empty() {
            continue;
        }
        break line;
    };
    Ok((settings, header, line_no))
}

/// Settings for a log that has none: the rate and segment length from its rows, the
/// defaults otherwise.
fn fallback_settings(rows: &[Row], freqs: &[f64]) -> RunSettings {
    let span = rows[rows.len() - 1].v[0] - rows[0].v[0];
    let rate = if span > 0.0 {
        ((rows.len() - 1) as f64 / span).clamp(limits::RATE_HZ.0, limits::RATE_HZ.1)
    } else {
        100.0
    };
    let seg: Vec<f64> = freqs.iter().copied().filter(|f| *f > 0.0).collect();
    let seg = if seg.is_empty() { vec![1.0] } else { seg };
    let dur = (span / seg.len() as f64).clamp(1e-3, limits::DURATION_S.1);
    RunSettings::fallback(seg, dur, rate)
}

fn read_from<R: BufRead>(
    mut input: R,
    name: &str,
    sidecar: impl Fn() -> Result<Option<(RunSettings, String)>>,
) -> Result<Log> {
    let (settings, header, header_line) = read_preamble(&mut input, name)?;
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(std::io::Cursor::new(header.into_bytes()).chain(input));
    let headers = rdr
        .headers()
        .map_err(|e| {
            RigError::file(
                format!("{name}:{header_line}: cannot read the header row"),
                e,
            )
        })?
        .clone();
    let missing: Vec<&str> = REQUIRED_COLUMNS
        .iter()
        .filter(|c| !headers.iter().any(|h| h == **c))
        .copied()
        .collect();
    if !missing.is_empty() {
        bad_log!(
            "{name}:{header_line}: not a gimbal_rig log header (missing columns: {}; a log needs at least {})",
            missing.join(", "),
            REQUIRED_COLUMNS.join(", ")
        );
    }
    let mut rows: Vec<Row> = Vec::new();
    let mut rec = csv::StringRecord::new();
    loop {
        let more = rdr.read_record(&mut rec).map_err(|e| {
            let n = e.position().map_or(0, |p| p.line() as usize) + header_line - 1;
            RigError::Log(format!("{name}:{n}: {e}"))
        })?;
        if !more {
            break;
        }
        let n = rec.position().map_or(0, |p| p.line() as usize) + header_line - 1;
        if rec.len() != headers.len() {
            bad_log!(
                "{name}:{n}: {} fields, expected {} (truncated or malformed line)",
                rec.len(),
                headers.len()
            );
        }
        if rows.len() >= limits::MAX_ROWS {
            bad_log!(
                "{name}:{n}: more than {} rows (the most a log may hold)",
                limits::MAX_ROWS
            );
        }
        let r: Record = rec.deserialize(Some(&headers)).map_err(|e| {
            let col = match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => err
                    .field()
                    .and_then(|i| headers.get(i as usize))
                    .map(|c| format!("column `{c}`: "))
                    .unwrap_or_default(),
                _ => String::new(),
            };
            RigError::Log(format!("{name}:{n}: {col}not a number ({e})"))
        })?;
        let row = r.row();
        for c in REQUIRED_COLUMNS {
            let x = row.get(c);
            if !x.is_finite() {
                bad_log!("{name}:{n}: column `{c}` = {x} is out of range: must be finite");
            }
        }
        closed(
            &format!("{name}:{n}: column `freq_hz`"),
            row.v[1],
            limits::LOG_FREQ_HZ,
        )?;
        if let Some(prev) = rows.last() {
            if row.v[0] <= prev.v[0] {
                bad_log!(
                    "{name}:{n}: time {} does not increase (previous {})",
                    row.v[0],
                    prev.v[0]
                );
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        bad_log!("{name}: the log has no samples");
    }
    let mut freqs: Vec<f64> = Vec::new();
    for r in &rows {
        if !freqs.contains(&r.v[1]) {
            if freqs.len() == limits::MAX_FREQUENCIES {
                bad_log!(
                    "{name}: more than {} distinct freq_hz values",
                    limits::MAX_FREQUENCIES
                );
            }
            freqs.push(r.v[1]);
        }
    }
    let mut warnings = Vec::new();
    let (settings, from) = match settings {
        Some(s) => s,
        None => match sidecar()? {
            Some(s) => s,
            None => {
                warnings.push(format!(
                    "{name}: no settings comment and no sidecar: using the defaults (k_p = 1.6 pi, k_b = 0.05, default low-pass and gimbal, no magnetometer calibration)"
                ));
                (fallback_settings(&rows, &freqs), "defaults".to_string())
            }
        },
    };
    settings
        .validate()
        .map_err(|e| e.within(format!("{from}: invalid settings")))?;
    Ok(Log {
        path: PathBuf::from(name),
        settings,
        rows,
        warnings,
    })
}
