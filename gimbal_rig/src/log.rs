//! Gimbal logs: CSV with a header row (DESIGN.md section 4), the run's settings as a JSON
//! header comment (so a report can be made from the log alone) and as a readable TOML
//! sidecar `LOG.csv.settings.toml`. The reader names the file and line of any problem.

use crate::gimbal::Gimbal;
use crate::simrig::SimConfig;
use anyhow::{bail, Context, Result};
use controller::estimation::filter::ImuSample;
use controller::estimation::magcal::MagCalibration;
use controller::so3::Vec3;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, BufReader, BufWriter, Write};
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
    /// Estimator low-pass cut-offs (Hz; None = off): accelerometer, gyroscope, magnetometer.
    pub lowpass_hz: [Option<f64>; 3],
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

impl RunSettings {
    /// The estimator configuration of this run with gains `(k_p, k_b)`: the run's
    /// low-pass cut-offs, eq. (46) as written.
    pub fn estimator_config(
        &self,
        k_p: f64,
        k_b: f64,
    ) -> controller::estimation::filter::EstimatorConfig {
        controller::estimation::filter::EstimatorConfig {
            k_p,
            k_b,
            acc_cutoff_hz: self.lowpass_hz[0],
            gyro_cutoff_hz: self.lowpass_hz[1],
            mag_cutoff_hz: self.lowpass_hz[2],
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

/// A log being written; flushed every second and on drop, so an interrupted run keeps
/// every sample written so far.
pub struct LogWriter {
    w: BufWriter<std::fs::File>,
    path: PathBuf,
    rows: usize,
}

impl LogWriter {
    /// Creates the log and its sidecar, writing the header.
    pub fn create(path: &Path, settings: &RunSettings) -> Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        let f = std::fs::File::create(path)
            .with_context(|| format!("cannot create log {}", path.display()))?;
        let mut w = BufWriter::new(f);
        writeln!(w, "# gimbal_rig log v1")?;
        writeln!(w, "# settings: {}", serde_json::to_string(settings)?)?;
        writeln!(w, "{}", COLUMNS.join(","))?;
        w.flush()?;
        let sidecar = sidecar_path(path);
        std::fs::write(
            &sidecar,
            toml::to_string(settings).context("settings as TOML")?,
        )
        .with_context(|| format!("cannot write {}", sidecar.display()))?;
        Ok(Self {
            w,
            path: path.to_path_buf(),
            rows: 0,
        })
    }

    /// Appends a row.
    pub fn push(&mut self, row: &Row) -> Result<()> {
        let mut line = String::with_capacity(400);
        for (i, x) in row.v.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            line.push_str(&x.to_string());
        }
        line.push('\n');
        self.w
            .write_all(line.as_bytes())
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        self.rows += 1;
        Ok(())
    }

    /// Flushes buffered rows to the file.
    pub fn flush(&mut self) -> Result<()> {
        self.w
            .flush()
            .with_context(|| format!("cannot write {}", self.path.display()))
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
}

/// Reads a log; any problem is reported as `FILE:LINE: what`.
pub fn read(path: &Path) -> Result<Log> {
    let f =
        std::fs::File::open(path).with_context(|| format!("cannot open log {}", path.display()))?;
    let name = path.display().to_string();
    let mut settings: Option<RunSettings> = None;
    let mut rows = Vec::new();
    let mut header_seen = false;
    for (i, line) in BufReader::new(f).lines().enumerate() {
        let n = i + 1;
        let line = line.with_context(|| format!("{name}:{n}: cannot read (not UTF-8?)"))?;
        if let Some(rest) = line.strip_prefix("# settings: ") {
            settings = Some(
                serde_json::from_str(rest)
                    .with_context(|| format!("{name}:{n}: settings comment is not valid"))?,
            );
            continue;
        }
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        if !header_seen {
            let cols: Vec<&str> = line.split(',').map(str::trim).collect();
            if cols != COLUMNS {
                let missing: Vec<&str> = COLUMNS
                    .iter()
                    .filter(|c| !cols.contains(c))
                    .copied()
                    .collect();
                bail!(
                    "{name}:{n}: not a gimbal_rig log header (missing or misplaced columns: {})",
                    if missing.is_empty() {
                        "order differs".to_string()
                    } else {
                        missing.join(", ")
                    }
                );
            }
            header_seen = true;
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != COLUMNS.len() {
            bail!(
                "{name}:{n}: {} fields, expected {} (truncated or malformed line)",
                fields.len(),
                COLUMNS.len()
            );
        }
        let mut row = Row::default();
        for (k, f) in fields.iter().enumerate() {
            row.v[k] = f.trim().parse::<f64>().with_context(|| {
                format!("{name}:{n}: column `{}`: not a number: {f:?}", COLUMNS[k])
            })?;
        }
        if let Some(prev) = rows.last() {
            let prev: &Row = prev;
            if row.v[0].is_nan() || row.v[0] <= prev.v[0] {
                bail!(
                    "{name}:{n}: time {} does not increase (previous {})",
                    row.v[0],
                    prev.v[0]
                );
            }
        }
        rows.push(row);
    }
    if !header_seen {
        bail!("{name}: no header row: not a gimbal_rig log");
    }
    let settings = match settings {
        Some(s) => s,
        None => {
            let side = sidecar_path(path);
            let text = std::fs::read_to_string(&side).with_context(|| {
                format!(
                    "{name}: no settings comment and no sidecar {}",
                    side.display()
                )
            })?;
            toml::from_str(&text)
                .with_context(|| format!("{}: invalid settings", side.display()))?
        }
    };
    if rows.is_empty() {
        bail!("{name}: the log has no samples");
    }
    Ok(Log {
        path: path.to_path_buf(),
        settings,
        rows,
    })
}
