//! The sinusoid run: both servos follow `A sin(2 pi f t)` per frequency segment at a fixed
//! loop rate on absolute deadlines; each cycle writes the goals (SYNC WRITE), reads both
//! present positions and the IMU, runs the estimator live and logs a row.
//!
//! Every exit path (completion, Ctrl-C, a servo or IMU fault, a write error) disables the
//! servo torque and flushes the log, so the log is complete up to the last cycle.

use crate::ax12::{self, Ax12};
use crate::bus::{Bus, BusStats, DxlError, Port};
use crate::error::{Result, RigError};
use crate::gimbal::Gimbal;
use crate::log::{LogWriter, Row, RunSettings};
use controller::estimation::filter::{ConfigError, Estimate, EstimatorError, ImuSample};
use controller::estimation::state::StateEstimator;
use controller::so3::Euler;
use imu::{I2c, Lsm9ds1};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How time passes.
pub enum Clock<'a> {
    /// Wall clock: sleep to each deadline.
    Real,
    /// Simulated time: each cycle sets the simulator's clock (no sleeping).
    Simulated(&'a dyn Fn(f64)),
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// All segments done.
    Completed,
    /// Stopped by Ctrl-C (or the stop flag).
    Interrupted,
    /// A device fault; the message says which.
    Fault(String),
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct Summary {
    /// How it ended.
    pub ending: Ending,
    /// Cycles logged.
    pub samples: usize,
    /// Deadlines missed.
    pub overruns: usize,
    /// Loop period percentiles (s): p50, p99, max.
    pub period: [f64; 3],
    /// Bus counters.
    pub bus: BusStats,
    /// Final bias estimate (rad/s).
    pub bias: [f64; 3],
    /// RMS roll and pitch error of the live estimate after the first [`WARMUP_S`] s (rad);
    /// `None` when no sample passed the warm-up (a run of 5 s or less).
    pub rms_error: Option<[f64; 2]>,
    /// Whether torque was switched off at the end.
    pub torque_off: bool,
}

/// The live RMS error leaves out the first `WARMUP_S` seconds (bias settling).
pub const WARMUP_S: f64 = 5.0;

/// Starts a run safely: creates the log (and its sidecar) first, so no actuator moves if
/// an output cannot be opened; then prepares the servos (torque on, move to level). On any
/// failure after the first servo command, torque is switched off before the error is
/// returned.
pub fn start<P: Port>(
    bus: &mut Bus<P>,
    settings: &RunSettings,
    out: &std::path::Path,
) -> Result<LogWriter> {
    settings.validate()?;
    let log = LogWriter::create(out, settings)?;
    if let Err(error) = prepare(bus, &settings.gimbal, settings.amplitude_deg) {
        let torque_off = torque_off(bus);
        return Err(RigError::Prepare { error, torque_off });
    }
    Ok(log)
}

fn goal_units(g: &Gimbal, settings: &RunSettings, t_seg: f64, f: f64) -> (u16, u16, f64, f64) {
    let a = settings.amplitude_deg.to_radians() * (2.0 * PI * f * t_seg).sin();
    let (a1, a2) = match settings.axes.as_str() {
        "outer" => (a, 0.0),
        "inner" => (0.0, a),
        _ => (a, a),
    };
    let (u1, u2) = (g.outer.units(a1), g.inner.units(a2));
    (
        u1.round().clamp(0.0, 1023.0) as u16,
        u2.round().clamp(0.0, 1023.0) as u16,
        u1,
        u2,
    )
}

/// Prepares the servos: checks both, sets the angle limits around the zero, the return
/// delay, maximum speed, torque on, and moves to level.
pub fn prepare<P: Port>(bus: &mut Bus<P>, g: &Gimbal, amplitude_deg: f64) -> Result<(), DxlError> {
    let margin = (amplitude_deg + 10.0).to_radians();
    for j in [g.outer, g.inner] {
        Ax12::check(bus, j.id)?;
        let lo = j.units(-margin).round().clamp(0.0, 1023.0) as u16;
        let hi = j.units(margin).round().clamp(0.0, 1023.0) as u16;
        Ax12::set_angle_limits(bus, j.id, lo.min(hi), lo.max(hi))?;
        if bus.read(j.id, ax12::RETURN_DELAY, 1)?[0] != 0 {
            bus.write(j.id, ax12::RETURN_DELAY, &[0])?; // fastest replies; EEPROM, so only when needed
        }
        Ax12::set_speed(bus, j.id, 0)?;
        Ax12::torque(bus, j.id, true)?;
    }
    Ax12::sync_goals(
        bus,
        &[
            (g.outer.id, g.outer.units(0.0).round() as u16),
            (g.inner.id, g.inner.units(0.0).round() as u16),
        ],
    )
}

/// Torque off on every servo (broadcast, so a silent servo does not stop the others).
pub fn torque_off<P: Port>(bus: &mut Bus<P>) -> bool {
    bus.write(crate::dynamixel::BROADCAST, ax12::TORQUE_ENABLE, &[0])
        .is_ok()
}

/// Sleeps to `deadline` (s from `start`) in real time, or sets the simulated clock to it;
/// returns the time now.
fn wait_until(clock: &Clock<'_>, start: Instant, deadline: f64) -> f64 {
    match clock {
        Clock::Real => {
            let el = start.elapsed().as_secs_f64();
            if el < deadline {
                std::thread::sleep(Duration::from_secs_f64(deadline - el));
            }
            start.elapsed().as_secs_f64()
        }
        Clock::Simulated(set) => {
            set(deadline);
            deadline
        }
    }
}

/// One IMU sample into the estimator; its estimate, or why there is none.
fn estimate(
    est: &mut Result<StateEstimator, ConfigError>,
    sample: &ImuSample,
) -> Result<Estimate, EstimatorError> {
    match est {
        Ok(est) => est.imu(sample).and_then(|_| {
            est.last_estimate().ok_or_else(|| {
                EstimatorError::NotInitialised(
                    est.last_triad_error()
                        .unwrap_or(controller::estimation::TriadError::NonFinite),
                )
            })
        }),
        Err(e) => Err(EstimatorError::Config(*e)),
    }
}

/// The median, 99th percentile and largest of the measured periods.
fn period_percentiles(mut periods: Vec<f64>) -> [f64; 3] {
    periods.sort_by(f64::total_cmp);
    let pct = |q: f64| {
        periods
            .get(((periods.len() as f64 - 1.0) * q).round() as usize)
            .copied()
            .unwrap_or(0.0)
    };
    [pct(0.5), pct(0.99), periods.last().copied().unwrap_or(0.0)]
}

/// Runs the sinusoid segments. `progress(t, total)` is called every cycle.
#[allow(clippy::too_many_arguments)]
pub fn run<P: Port, B: I2c<Error = imu::BusError>>(
    bus: &mut Bus<P>,
    imu: &mut Lsm9ds1<B>,
    settings: &RunSettings,
    cal: Option<&controller::estimation::magcal::MagCalibration>,
    log: &mut LogWriter,
    stop: &AtomicBool,
    clock: Clock<'_>,
    mut progress: impl FnMut(f64, f64),
) -> Summary {
    let g = settings.gimbal;
    let period = 1.0 / settings.rate_hz;
    let total = settings.duration_s * settings.frequencies_hz.len() as f64;
    // the flight binary's estimation block, without the pre-arm calibration (the gimbal
    // moves from the first sample) and without a lidar
    let mut cfg = settings.estimator_config(settings.k_p, settings.k_b);
    cfg.calibration.enabled = false;
    let mut est = StateEstimator::new(cfg, 9.8);
    let mut periods = Vec::new();
    let mut overruns = 0;
    let mut sq = [0.0f64; 2];
    let mut n_sq = 0usize;
    let mut bias = [0.0; 3];
    let start = Instant::now();
    let mut last_start: Option<f64> = None;
    let mut ending = Ending::Completed;
    let mut k: u64 = 0;
    let mut last_flush = 0.0;
    loop {
        let deadline = k as f64 * period;
        if deadline > total + 1e-9 {
            break;
        }
        let now = wait_until(&clock, start, deadline);
        if stop.load(Ordering::Relaxed) {
            ending = Ending::Interrupted;
            break;
        }
        let overrun = now - deadline > period;
        if overrun {
            overruns += 1;
        }
        let measured_period = last_start.map_or(period, |p| now - p);
        last_start = Some(now);
        periods.push(measured_period);
        let seg = ((deadline / settings.duration_s).floor() as usize)
            .min(settings.frequencies_hz.len() - 1);
        let f = settings.frequencies_hz[seg];
        let t_seg = deadline - seg as f64 * settings.duration_s;
        let (g1, g2, g1f, g2f) = goal_units(&g, settings, t_seg, f);
        let mut step = || -> Result<(f64, f64, imu::Reading), String> {
            Ax12::sync_goals(bus, &[(g.outer.id, g1), (g.inner.id, g2)])
                .map_err(|e| e.to_string())?;
            let p1 = Ax12::present_position(bus, g.outer.id).map_err(|e| e.to_string())? as f64;
            let p2 = Ax12::present_position(bus, g.inner.id).map_err(|e| e.to_string())? as f64;
            let r = imu.read().map_err(|e| e.to_string())?;
            Ok((p1, p2, r))
        };
        let (p1, p2, reading) = match step() {
            Ok(x) => x,
            Err(e) => {
                ending = Ending::Fault(e);
                break;
            }
        };
        let t_imu = match clock {
            Clock::Real => start.elapsed().as_secs_f64(),
            Clock::Simulated(_) => deadline,
        };
        let (roll_t, pitch_t) = g.roll_pitch(p1, p2);
        let mut v = [0.0; 25];
        v[0] = t_imu;
        v[1] = f;
        v[2] = g.outer.angle(g1f).to_degrees();
        v[3] = g.inner.angle(g2f).to_degrees();
        v[4] = g.outer.angle(p1).to_degrees();
        v[5] = g.inner.angle(p2).to_degrees();
        v[6] = roll_t;
        v[7] = pitch_t;
        v[8..11].copy_from_slice(&reading.acc);
        v[11..14].copy_from_slice(&reading.gyro);
        v[14..17].copy_from_slice(&reading.mag);
        let sample = Row { v }.sample(cal);
        match estimate(&mut est, &sample) {
            Ok(e) => {
                let eu = Euler::from_rotation(&e.r_hat);
                v[17] = eu.phi;
                v[18] = eu.theta;
                v[19] = eu.psi;
                v[20..23].copy_from_slice(e.b_hat.as_slice());
                bias = [e.b_hat.x, e.b_hat.y, e.b_hat.z];
                if t_imu > WARMUP_S {
                    sq[0] += (eu.phi - roll_t).powi(2);
                    sq[1] += (eu.theta - pitch_t).powi(2);
                    n_sq += 1;
                }
            }
            Err(e) => {
                ending = Ending::Fault(format!("estimator: {e}"));
                break;
            }
        }
        v[23] = measured_period;
        v[24] = overrun as u8 as f64;
        if let Err(e) = log.push(&Row { v }) {
            ending = Ending::Fault(format!("{e:#}"));
            break;
        }
        if now - last_flush >= 1.0 {
            if let Err(e) = log.flush() {
                ending = Ending::Fault(format!("{e:#}"));
                break;
            }
            last_flush = now;
        }
        progress(deadline, total);
        k += 1;
    }
    let torque_off = torque_off(bus);
    let _ = log.flush();
    Summary {
        ending,
        samples: log.rows(),
        overruns,
        period: period_percentiles(periods),
        bus: bus.stats,
        bias,
        rms_error: (n_sq > 0).then(|| [(sq[0] / n_sq as f64).sqrt(), (sq[1] / n_sq as f64).sqrt()]),
        torque_off,
    }
}
