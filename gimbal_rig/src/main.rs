//! `gimbal_rig`: drive a two-axis AX-12A gimbal with +/-20 deg sinusoids, log servo ground
//! truth against the complementary filter, tune k_p and k_b, and report. Without
//! `--port`/`--i2c` everything runs on the simulated rig (servos on a pseudo-terminal
//! speaking Dynamixel Protocol 1.0, a register-level simulated LSM9DS1).
//!
//! Every numeric flag is checked finite and in the range documented in
//! `gimbal_rig::limits` before anything runs or any file is touched.

#![forbid(unsafe_code)]

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use controller::estimation::filter::{replay, Estimate, EstimatorConfig, FilterGains};
use controller::estimation::magcal::{fit, MagCalibration};
use controller::so3::{Euler, Vec3};
use gimbal_rig::backend::{open_rig, BackendOptions};
use gimbal_rig::gimbal::Gimbal;
use gimbal_rig::limits::{self, closed, open_closed};
use gimbal_rig::log::{self as rlog, write_atomic, RunSettings};
use gimbal_rig::runner::{self, Clock, Ending};
use gimbal_rig::simservo;
use gimbal_rig::tune::{self, Grid};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Gimbal rig for the bicopter's attitude estimator (Vundela & Muralidharan 2024, sec. 6.2.3).
#[derive(Parser, Debug)]
#[command(
    version,
    after_help = "EXAMPLES (simulated rig):\n  gimbal_rig run --out out/rig/run.csv\n  gimbal_rig tune out/rig/run.csv --out out/rig/gains.toml\n  gimbal_rig report out/rig/run.csv --gains out/rig/gains.toml --out out/rig/report/\n  gimbal_rig calibrate-mag --out out/rig/mag.toml\n  gimbal_rig serve-sim\n\nHARDWARE:\n  gimbal_rig run --port /dev/ttyUSB0 --i2c /dev/i2c-1 --out run.csv"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Drive the sinusoids, log ground truth, IMU and live estimate (CSV + settings sidecar).
    Run(RunArgs),
    /// Replay a log through the filter with given gains; write the estimates.
    Filter(FilterArgs),
    /// Search k_p, k_b on one or more logs (grid, then local refinement); write TOML.
    Tune(TuneArgs),
    /// HTML report with SVG plots from a log (and tuned gains).
    Report(ReportArgs),
    /// Fit the magnetometer ellipsoid from a rotation sweep (or a log); write TOML.
    CalibrateMag(CalArgs),
    /// Expose simulated AX-12A servos on a pseudo-terminal until Ctrl-C.
    ServeSim(ServeArgs),
}

#[derive(Args, Debug, Clone)]
struct Backend {
    /// Servo bus serial port (hardware); without it the simulated rig is used.
    #[arg(long)]
    port: Option<String>,
    /// Servo bus baud rate.
    #[arg(long, default_value_t = 1_000_000)]
    baud: u32,
    /// I2C bus of the LSM9DS1 (hardware), e.g. /dev/i2c-1.
    #[arg(long)]
    i2c: Option<String>,
    /// The host's TX and RX are joined (half-duplex adapter without direction control).
    #[arg(long)]
    echo: bool,
    /// Simulated rig in simulated time: as fast as the CPU allows (no pty, no sleeping).
    #[arg(long)]
    fast: bool,
    /// Gimbal geometry file (TOML: outer/inner joints, lever arm); default: servo 1 rolls, 2 pitches.
    #[arg(long)]
    gimbal: Option<PathBuf>,
    /// Simulator settings file (TOML: noise, gyro bias, magnetic field, seed).
    #[arg(long)]
    sim: Option<PathBuf>,
    /// Gyro bias of the simulated IMU, rad/s (overrides --sim), e.g. 0.01,-0.02,0.015.
    #[arg(long, value_name = "BX,BY,BZ", allow_hyphen_values = true)]
    sim_gyro_bias: Option<String>,
    /// Simulated faults: silent:ID@T, garbage:ID@T, overload:ID@T, noise:ID/N (repeatable).
    #[arg(long)]
    fault: Vec<String>,
    /// Magnetometer axes in accelerometer axes (signed permutation), e.g. "-x,y,z".
    #[arg(long, default_value = "-x,y,z", allow_hyphen_values = true)]
    mag_axes: String,
    /// IMU mounting: body axes from IMU axes, e.g. "x,y,z".
    #[arg(long, default_value = "x,y,z", allow_hyphen_values = true)]
    imu_axes: String,
}

#[derive(Args, Debug)]
struct RunArgs {
    /// Output log (CSV); a LOG.settings.toml sidecar is written beside it.
    #[arg(long)]
    out: PathBuf,
    /// Sinusoid amplitude at each servo (deg).
    #[arg(long, default_value_t = 20.0)]
    amplitude_deg: f64,
    /// Frequencies (Hz), one segment each, comma separated.
    #[arg(long, default_value = "0.5,1,2", value_delimiter = ',')]
    freq: Vec<f64>,
    /// Duration of each frequency segment (s).
    #[arg(long, default_value_t = 20.0)]
    duration: f64,
    /// Which servos move: both, outer or inner.
    #[arg(long, default_value = "both")]
    axes: String,
    /// Loop rate (Hz): servos and IMU are read every cycle.
    #[arg(long, default_value_t = 100.0)]
    rate: f64,
    /// Live filter gain k_p (rad/s); paper: 1.6 pi.
    #[arg(long, default_value_t = FilterGains::PAPER.k_p)]
    kp: f64,
    /// Live filter gain k_b; paper: 0.05.
    #[arg(long, default_value_t = FilterGains::PAPER.k_b)]
    kb: f64,
    /// Magnetometer calibration (from calibrate-mag) applied before the filter.
    #[arg(long)]
    mag_cal: Option<PathBuf>,
    #[command(flatten)]
    backend: Backend,
}

#[derive(Args, Debug)]
struct FilterArgs {
    /// Log to replay.
    log: PathBuf,
    /// k_p (rad/s).
    #[arg(long)]
    kp: f64,
    /// k_b.
    #[arg(long)]
    kb: f64,
    /// Output CSV with the estimates and their errors.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args, Debug)]
struct TuneArgs {
    /// Logs to tune on (scores are averaged).
    #[arg(required = true)]
    logs: Vec<PathBuf>,
    /// Output gains (TOML).
    #[arg(long)]
    out: PathBuf,
    /// Grid points per axis.
    #[arg(long, default_value_t = 25)]
    grid: usize,
    /// k_p range (rad/s), log-spaced.
    #[arg(long, default_value = "0.3,30", value_delimiter = ',')]
    kp_range: Vec<f64>,
    /// k_b range, log-spaced.
    #[arg(long, default_value = "0.002,2", value_delimiter = ',')]
    kb_range: Vec<f64>,
    /// Seconds at the start of each log left out of the scores.
    #[arg(long, default_value_t = 5.0)]
    warmup: f64,
}

#[derive(Args, Debug)]
struct ReportArgs {
    /// Log to report on.
    log: PathBuf,
    /// Tuned gains (TOML from `tune`); default: tune a 20 x 20 grid here.
    #[arg(long)]
    gains: Option<PathBuf>,
    /// Output directory (index.html, summary.json).
    #[arg(long)]
    out: PathBuf,
    /// Grid points per axis for the heat map.
    #[arg(long, default_value_t = 20)]
    grid: usize,
    /// Seconds left out of the scores.
    #[arg(long, default_value_t = 5.0)]
    warmup: f64,
}

#[derive(Args, Debug)]
struct CalArgs {
    /// A log to fit (its mag columns); without it, a rotation sweep is run on the rig.
    log: Option<PathBuf>,
    /// Output calibration (TOML).
    #[arg(long)]
    out: PathBuf,
    /// Scale calibrated vectors to this magnitude (gauss); default: keep the sensor's scale.
    #[arg(long)]
    field_strength: Option<f64>,
    /// Sweep range at each servo (deg).
    #[arg(long, default_value_t = 120.0)]
    sweep_deg: f64,
    /// Sweep step (deg).
    #[arg(long, default_value_t = 30.0)]
    step_deg: f64,
    #[command(flatten)]
    backend: Backend,
}

#[derive(Args, Debug)]
struct ServeArgs {
    /// Number of servos (IDs 1..=N).
    #[arg(long, default_value_t = 2)]
    servos: u8,
    /// Simulated faults: silent:ID@T, garbage:ID@T, overload:ID@T, noise:ID/N.
    #[arg(long)]
    fault: Vec<String>,
}

fn gimbal_of(b: &Backend) -> Result<Gimbal> {
    Ok(gimbal_rig::backend::load_gimbal(b.gimbal.as_ref())?)
}

impl Backend {
    fn options(&self) -> Result<BackendOptions> {
        let sim_gyro_bias = match &self.sim_gyro_bias {
            None => None,
            Some(s) => {
                let v: Vec<f64> = s
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .with_context(|| format!("--sim-gyro-bias {s:?}"))?;
                if v.len() != 3 {
                    bail!("--sim-gyro-bias {s:?}: expected three numbers");
                }
                for (k, x) in v.iter().enumerate() {
                    closed(&format!("--sim-gyro-bias[{k}]"), *x, limits::GYRO_BIAS)?;
                }
                Some([v[0], v[1], v[2]])
            }
        };
        if self.baud == 0 || self.baud > 4_500_000 {
            bail!("--baud = {}: must be in [1, 4500000]", self.baud);
        }
        if self.fault.len() > 64 {
            bail!("--fault: at most 64 faults");
        }
        for f in &self.fault {
            let _validated = gimbal_rig::backend::parse_fault(f)?;
        }
        Ok(BackendOptions {
            port: self.port.clone(),
            baud: self.baud,
            i2c: self.i2c.clone(),
            echo: self.echo,
            fast: self.fast,
            sim: self.sim.clone(),
            sim_gyro_bias,
            faults: self.fault.clone(),
            mag_axes: self.mag_axes.clone(),
            imu_axes: self.imu_axes.clone(),
        })
    }
}

fn now_string() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    // civil date from days since 1970-01-01 (Howard Hinnant's algorithm)
    let (days, rem) = ((secs / 86400) as i64, secs % 86400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

fn bar(len: u64, msg: &str) -> ProgressBar {
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} ({elapsed}, eta {eta})")
            .expect("template")
            .progress_chars("=> "),
    );
    b.set_message(msg.to_string());
    b
}

fn stop_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let _ = ctrlc::set_handler(move || s.store(true, Ordering::Relaxed));
    stop
}

fn log_warnings(log: &rlog::Log) {
    for w in &log.warnings {
        eprintln!("warning: {w}");
    }
}

fn cmd_run(a: RunArgs) -> Result<ExitCode> {
    // every flag first: nothing is opened, no servo moves, no file is touched before this
    limits::frequencies("--freq", &a.freq)?;
    open_closed("--duration", a.duration, limits::DURATION_S)?;
    closed("--rate", a.rate, limits::RATE_HZ)?;
    open_closed("--amplitude-deg", a.amplitude_deg, limits::AMPLITUDE_DEG)?;
    open_closed("--kp", a.kp, limits::K_P)?;
    closed("--kb", a.kb, limits::K_B)?;
    if !matches!(a.axes.as_str(), "both" | "outer" | "inner") {
        bail!("--axes {:?}: use both, outer or inner", a.axes);
    }
    let gimbal = gimbal_of(&a.backend)?;
    let cal: Option<MagCalibration> = match &a.mag_cal {
        Some(p) => Some(
            MagCalibration::from_toml_str(
                &std::fs::read_to_string(p)
                    .with_context(|| format!("cannot read {}", p.display()))?,
            )
            .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?,
        ),
        None => None,
    };
    let options = a.backend.options()?;
    let defaults = EstimatorConfig::default();
    let mut settings = RunSettings {
        amplitude_deg: a.amplitude_deg,
        frequencies_hz: a.freq.clone(),
        duration_s: a.duration,
        axes: a.axes.clone(),
        rate_hz: a.rate,
        k_p: a.kp,
        k_b: a.kb,
        acc_cutoff_hz: defaults.acc_cutoff_hz,
        gyro_cutoff_hz: defaults.gyro_cutoff_hz,
        mag_cutoff_hz: defaults.mag_cutoff_hz,
        gimbal,
        backend: String::new(),
        port: String::new(),
        i2c: String::new(),
        sim: None,
        mag_calibration: cal,
        started: now_string(),
    };
    settings.validate().context("--mag-cal and the run flags")?;
    // opening the rig sends no servo command
    let mut rig = open_rig(&options, &gimbal)?;
    settings.backend = rig.backend.clone();
    settings.port = rig.port.clone();
    settings.i2c = rig.i2c.clone();
    settings.sim = rig.sim_cfg.clone();
    // the log before the first actuator command; torque off on any start-up failure
    let mut log = runner::start(&mut rig.bus, &settings, &a.out)?;
    let stop = stop_flag();
    eprintln!(
        "gimbal_rig run: {} backend, servos on {}, IMU on {}; Ctrl-C stops safely",
        rig.backend, rig.port, rig.i2c
    );
    let total = a.duration * a.freq.len() as f64;
    let pb = bar((total * 10.0) as u64, "run");
    let sim_bus = rig.sim.as_ref().map(|s| s.bus.clone());
    let set_time = move |t: f64| {
        if let Some(b) = &sim_bus {
            b.lock().unwrap_or_else(|e| e.into_inner()).advance_to(t);
        }
    };
    let clock = if a.backend.fast {
        Clock::Simulated(&set_time)
    } else {
        Clock::Real
    };
    let gimbal_rig::backend::Rig { bus, imu, .. } = &mut rig;
    let summary = runner::run(
        bus,
        imu,
        &settings,
        settings.mag_calibration.as_ref(),
        &mut log,
        &stop,
        clock,
        |t, _| pb.set_position((t * 10.0) as u64),
    );
    pb.finish_and_clear();
    let ms = |x: f64| x * 1e3;
    eprintln!(
        "{} samples -> {} | loop period p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms, {} overruns | bus: {} sent, {} received, {} timeouts, {} checksum errors, {} retries, {} bytes resynced",
        summary.samples, a.out.display(), ms(summary.period[0]), ms(summary.period[1]), ms(summary.period[2]), summary.overruns,
        summary.bus.sent, summary.bus.received, summary.bus.timeouts, summary.bus.checksum_errors, summary.bus.retries, summary.bus.skipped_bytes
    );
    let rms = match summary.rms_error {
        Some([r, p]) => format!(
            "RMS roll error {:.3} deg, pitch {:.3} deg",
            r.to_degrees(),
            p.to_degrees()
        ),
        None => format!(
            "RMS error not computed: no sample after the {} s warm-up",
            runner::WARMUP_S
        ),
    };
    eprintln!(
        "live estimate: {rms}; bias estimate ({:.4}, {:.4}, {:.4}) rad/s; servo torque {}",
        summary.bias[0],
        summary.bias[1],
        summary.bias[2],
        if summary.torque_off {
            "disabled"
        } else {
            "NOT confirmed off: check the servos"
        }
    );
    Ok(match summary.ending {
        Ending::Completed => ExitCode::SUCCESS,
        Ending::Interrupted => {
            eprintln!("stopped by Ctrl-C; the log holds every sample up to the stop");
            ExitCode::from(130)
        }
        Ending::Fault(msg) => {
            eprintln!("error: run ended by a fault: {msg}; the log holds every sample up to it");
            ExitCode::from(2)
        }
    })
}

fn cmd_filter(a: FilterArgs) -> Result<ExitCode> {
    open_closed("--kp", a.kp, limits::K_P)?;
    closed("--kb", a.kb, limits::K_B)?;
    let log = rlog::read(&a.log)?;
    log_warnings(&log);
    let s = &log.settings;
    let cfg = s.estimator_config(a.kp, a.kb);
    let samples: Vec<_> = log
        .rows
        .iter()
        .map(|r| r.sample(s.mag_calibration.as_ref()))
        .collect();
    let mut est = vec![Estimate::default(); samples.len()];
    replay(&cfg, &samples, &mut est)
        .map_err(|(i, e)| anyhow::anyhow!("{}: sample {}: {e}", a.log.display(), i + 1))?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "t",
        "roll_est",
        "pitch_est",
        "yaw_est",
        "bias_x",
        "bias_y",
        "bias_z",
        "roll_true",
        "pitch_true",
        "roll_err",
        "pitch_err",
    ])?;
    let (mut sr, mut sp) = (0.0, 0.0);
    for (r, e) in log.rows.iter().zip(&est) {
        let eu = Euler::from_rotation(&e.r_hat);
        let (er, ep) = (eu.phi - r.get("roll_true"), eu.theta - r.get("pitch_true"));
        sr += er * er;
        sp += ep * ep;
        w.write_record(
            [
                r.v[0],
                eu.phi,
                eu.theta,
                eu.psi,
                e.b_hat.x,
                e.b_hat.y,
                e.b_hat.z,
                r.get("roll_true"),
                r.get("pitch_true"),
                er,
                ep,
            ]
            .map(|x| x.to_string()),
        )?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
    write_atomic(&a.out, &bytes)?;
    let n = est.len().max(1) as f64;
    eprintln!(
        "{} samples -> {} | RMS roll error {:.3} deg, pitch {:.3} deg",
        est.len(),
        a.out.display(),
        (sr / n).sqrt().to_degrees(),
        (sp / n).sqrt().to_degrees()
    );
    Ok(ExitCode::SUCCESS)
}

fn cmd_tune(a: TuneArgs) -> Result<ExitCode> {
    let grid = Grid {
        k_p: limits::search_range("--kp-range", &a.kp_range, limits::K_P.1)?,
        k_b: limits::search_range("--kb-range", &a.kb_range, limits::K_B.1)?,
        n: limits::grid("--grid", a.grid)?,
    };
    closed("--warmup", a.warmup, limits::WARMUP_S)?;
    let logs: Vec<rlog::Log> = a
        .logs
        .iter()
        .map(|p| rlog::read(p))
        .collect::<gimbal_rig::error::Result<_>>()?;
    logs.iter().for_each(log_warnings);
    let prepared: Vec<_> = logs
        .iter()
        .map(tune::prepare)
        .collect::<gimbal_rig::error::Result<_>>()?;
    let pb = bar((a.grid * a.grid) as u64, "tune");
    let t0 = std::time::Instant::now();
    let t = tune::tune(&prepared, grid, a.warmup, &|done, _| {
        pb.set_position(done as u64)
    });
    pb.finish_and_clear();
    let t = t?;
    let names: Vec<String> = a.logs.iter().map(|p| p.display().to_string()).collect();
    let text = tune::gains_toml(&t, &names)?;
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    write_atomic(&a.out, text.as_bytes())?;
    eprintln!(
        "{} evaluations in {:.2} s on {} threads -> {}\n  tuned    k_p = {:.4} (f_p = {:.3} Hz), k_b = {:.5}: RMS roll {:.3} deg, pitch {:.3} deg\n  recorded k_p = {:.4}, k_b = {:.5}: RMS roll {:.3} deg, pitch {:.3} deg",
        t.evaluations, t0.elapsed().as_secs_f64(), rayon::current_num_threads(), a.out.display(),
        t.best.k_p, t.best.k_p / (2.0 * std::f64::consts::PI), t.best.k_b, t.best.rms_roll.to_degrees(), t.best.rms_pitch.to_degrees(),
        t.baseline.k_p, t.baseline.k_b, t.baseline.rms_roll.to_degrees(), t.baseline.rms_pitch.to_degrees()
    );
    Ok(ExitCode::SUCCESS)
}

fn cmd_report(a: ReportArgs) -> Result<ExitCode> {
    let n = limits::grid("--grid", a.grid)?;
    closed("--warmup", a.warmup, limits::WARMUP_S)?;
    let log = rlog::read(&a.log)?;
    log_warnings(&log);
    let gains = match &a.gains {
        None => None,
        Some(p) => {
            #[derive(serde::Deserialize)]
            struct G {
                k_p: f64,
                k_b: f64,
            }
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            let g: toml::Table =
                toml::from_str(&text).with_context(|| format!("{}: not TOML", p.display()))?;
            let g: G = g
                .try_into()
                .with_context(|| format!("{}: needs k_p and k_b", p.display()))?;
            open_closed(&format!("{}: k_p", p.display()), g.k_p, limits::K_P)?;
            closed(&format!("{}: k_b", p.display()), g.k_b, limits::K_B)?;
            Some((g.k_p, g.k_b))
        }
    };
    let grid = Grid {
        n,
        ..Grid::default()
    };
    let t = gimbal_rig::report::write(&log, gains, &a.out, grid, a.warmup)?;
    eprintln!(
        "report -> {} (recorded gains RMS {:.3} deg)",
        a.out.join("index.html").display(),
        t.baseline.objective().to_degrees()
    );
    Ok(ExitCode::SUCCESS)
}

fn cmd_calibrate(a: CalArgs) -> Result<ExitCode> {
    if let Some(f) = a.field_strength {
        open_closed("--field-strength", f, (0.0, 1e6))?;
    }
    // the sweep visits (2 sweep / step + 1)^2 <= 261^2 poses
    open_closed("--sweep-deg", a.sweep_deg, (0.0, 130.0))?;
    closed("--step-deg", a.step_deg, (1.0, 2.0 * a.sweep_deg))?;
    let points: Vec<Vec3> = match &a.log {
        Some(p) => rlog::read(p)?
            .rows
            .iter()
            .map(|r| Vec3::new(r.get("mag_x"), r.get("mag_y"), r.get("mag_z")))
            .collect(),
        None => {
            let gimbal = gimbal_of(&a.backend)?;
            let mut rig = open_rig(&a.backend.options()?, &gimbal)?;
            let margin = a.sweep_deg + 10.0;
            // the output's folder exists before the first servo command
            if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
            }
            let n = (2.0 * a.sweep_deg / a.step_deg).floor() as i32 + 1;
            let pb = bar((n * n) as u64, "sweep");
            let mut pts = Vec::new();
            let sim_bus = rig.sim.as_ref().map(|s| s.bus.clone());
            let mut t_sim = 0.0;
            let stop = stop_flag();
            // every exit of the sweep, error or not, ends with torque off
            let mut sweep = || -> Result<()> {
                runner::prepare(&mut rig.bus, &gimbal, margin.min(140.0) - 10.0)
                    .map_err(|e| anyhow::anyhow!("preparing the servos: {e}"))?;
                'outer: for i in 0..n {
                    for j in 0..n {
                        if stop.load(Ordering::Relaxed) {
                            break 'outer;
                        }
                        let (a1, a2) = (
                            (-a.sweep_deg + i as f64 * a.step_deg).to_radians(),
                            (-a.sweep_deg + j as f64 * a.step_deg).to_radians(),
                        );
                        let goals = [
                            (gimbal.outer.id, gimbal.outer.units(a1).round() as u16),
                            (gimbal.inner.id, gimbal.inner.units(a2).round() as u16),
                        ];
                        gimbal_rig::ax12::Ax12::sync_goals(&mut rig.bus, &goals)?;
                        // settle, then average a few readings
                        if a.backend.fast {
                            t_sim += 0.6;
                            if let Some(b) = &sim_bus {
                                b.lock()
                                    .unwrap_or_else(|e| e.into_inner())
                                    .advance_to(t_sim);
                            }
                        } else {
                            std::thread::sleep(Duration::from_millis(600));
                        }
                        for _ in 0..5 {
                            let r = rig.imu.read()?;
                            pts.push(Vec3::from(r.mag));
                        }
                        pb.inc(1);
                    }
                }
                Ok(())
            };
            let res = sweep();
            pb.finish_and_clear();
            runner::torque_off(&mut rig.bus);
            res?;
            pts
        }
    };
    let cal = fit(&points, a.field_strength).map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    write_atomic(&a.out, cal.to_toml_string().as_bytes())?;
    eprintln!(
        "{} points -> {} | hard iron ({:.4}, {:.4}, {:.4}) gauss, field {:.4} gauss, RMS relative residual {:.2} %",
        cal.points, a.out.display(), cal.offset[0], cal.offset[1], cal.offset[2], cal.field_strength, 100.0 * cal.rms_relative_residual
    );
    Ok(ExitCode::SUCCESS)
}

fn cmd_serve(a: ServeArgs) -> Result<ExitCode> {
    if a.servos == 0 || a.servos > 253 {
        bail!("--servos must be 1..=253");
    }
    let bus = Arc::new(std::sync::Mutex::new(simservo::SimBus::new(a.servos)));
    {
        let mut b = bus.lock().unwrap_or_else(|e| e.into_inner());
        for f in &a.fault {
            let (id, apply) = gimbal_rig::backend::parse_fault(f)?;
            apply(
                &mut b
                    .servo_mut(id)
                    .with_context(|| format!("--fault {f:?}: no servo {id}"))?
                    .faults,
            );
        }
    }
    let (path, _slave, stop_srv, handle) =
        simservo::spawn_pty(bus.clone()).context("cannot create a pseudo-terminal")?;
    println!("{path}");
    eprintln!(
        "simulated AX-12A servos 1..={} (Protocol 1.0, 1 Mbps) on {path}; Ctrl-C to stop",
        a.servos
    );
    let stop = stop_flag();
    while !stop.load(Ordering::Relaxed) && !handle.is_finished() {
        std::thread::sleep(Duration::from_millis(50));
    }
    stop_srv.store(true, Ordering::Relaxed);
    let b = bus.lock().unwrap_or_else(|e| e.into_inner());
    for s in &b.servos {
        eprintln!(
            "servo {}: position {:.0}, torque {}",
            s.id(),
            s.pos,
            if s.torque_enabled() { "on" } else { "off" }
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Run(a) => cmd_run(a),
        Cmd::Filter(a) => cmd_filter(a),
        Cmd::Tune(a) => cmd_tune(a),
        Cmd::Report(a) => cmd_report(a),
        Cmd::CalibrateMag(a) => cmd_calibrate(a),
        Cmd::ServeSim(a) => cmd_serve(a),
    };
    match r {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
