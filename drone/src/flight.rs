//! The flight loop's logic (fig. 2), free of I/O so it can be tested and benchmarked:
//! sensor events in, a tick at 50 Hz out.
//!
//! Sensor events go straight into the control crate's `StateEstimator` (the block of fig. 2
//! that the FMU's estimator mode runs too): the pre-arm calibration at rest, then low-pass,
//! TRIAD + complementary filter (eqs. 43-46), the lidar altitude `z_est = e3^T R_hat h e3`
//! and the vertical filter. Each tick the geometric attitude and altitude control runs
//! (eqs. 27, 33), then the allocation (eqs. 13-17), and finally thrust becomes ESC pulse
//! through the calibration table and tilt becomes servo position through offset and sign.
//!
//! Safety: disarmed at start. Arming happens only on command (the pilot's switch, or an
//! explicit auto-arm time), and only after an accepted calibration at rest (refused, with
//! the reason logged and sent to the board, when the vehicle moved, the gyro bias is outside
//! the datasheet range, the accelerometer norm is not g or the field is anomalous), with
//! fresh sensors, a heartbeat, a finite estimate and a near-level attitude. Hover holds the
//! heading of the arming instant. Failsafes latch and stop the motors: IMU, lidar or
//! heartbeat older than `stale_ms`, tilt beyond `max_tilt_deg`, or a non-finite estimate.

use crate::board::Message;
use crate::config::{Config, PositionSource};
use crate::mission::Mission;
use crate::msp;
use crate::tfmini;
use anyhow::{bail, Result};
use controller::control::{self, AttitudeLaw};
use controller::estimation::calibration::{Calibration, Refusal};
use controller::estimation::filter::ImuSample;
use controller::estimation::position::{
    flow_body_velocity, FlowFix, MocapFix, PositionFilter, ZeroVelocity,
};
use controller::estimation::state::StateEstimator;
use controller::position::{Failsafe as SourceFailsafe, PositionLaw};
use controller::reference::Trajectory;
use controller::so3::{Euler, Vec3};

mod position;
use position::{FlowRateMeter, PositionControl};
pub use position::{FLOW_RATE_TOLERANCE, FLOW_RATE_WINDOW_S};

/// Why the vehicle is in failsafe (or was disarmed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cause {
    /// No IMU sample for longer than `stale_ms`.
    ImuStale = 1,
    /// No valid lidar reading for longer than `stale_ms` (stopped, or only invalid readings).
    LidarStale = 2,
    /// No board heartbeat for longer than `stale_ms`.
    HeartbeatLost = 3,
    /// Roll or pitch beyond `max_tilt_deg`.
    TiltLimit = 4,
    /// The attitude or altitude estimate is not finite.
    NonFiniteEstimate = 5,
    /// SIGINT or SIGTERM.
    Signal = 6,
}

impl Cause {
    /// A readable name.
    pub fn name(self) -> &'static str {
        match self {
            Cause::ImuStale => "IMU stale",
            Cause::LidarStale => "lidar stale (no valid reading)",
            Cause::HeartbeatLost => "board heartbeat lost",
            Cause::TiltLimit => "tilt limit",
            Cause::NonFiniteEstimate => "non-finite estimate",
            Cause::Signal => "signal (SIGINT/SIGTERM)",
        }
    }
}

/// The vehicle's mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Motors stopped, waiting for an arm command.
    Disarmed,
    /// Flying.
    Armed,
    /// Motors stopped, latched until disarmed.
    Failsafe(Cause),
    /// Position control only: on the ground after the mission's landing or the position
    /// failsafe's descent; motors stopped, latched until disarmed.
    Landed,
}

impl Mode {
    /// Numeric code for logs: 0 disarmed, 1 armed, 2 failsafe, 3 landed.
    pub fn code(self) -> u8 {
        match self {
            Mode::Disarmed => 0,
            Mode::Armed => 1,
            Mode::Failsafe(_) => 2,
            Mode::Landed => 3,
        }
    }
}

/// Something worth a line in the log and on stderr.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Note {
    /// A calibration window was accepted.
    Calibrated(Calibration),
    /// A calibration window was refused (a new one starts).
    CalibrationRefused(Refusal),
    /// The pilot asked to arm while the estimate was not ready; the switch must be cycled.
    ArmRefused(Refusal),
    /// The pilot asked to arm with a stale sensor, a non-finite estimate or a tilt beyond
    /// `arm_max_tilt_deg`; the switch must be cycled.
    ArmRefusedUnhealthy(&'static str),
    /// Position control: the source gave no accepted fix for longer than the failsafe's
    /// timeout; a level descent starts.
    PositionLost {
        /// Age of the last accepted fix (s), `None` if there was none.
        fix_age: Option<f64>,
        /// Altitude estimate at the start of the descent (m).
        z: f64,
    },
    /// Position control with optical flow: the pilot asked to arm while the module's frames
    /// arrive at a rate off `[position] flow_rate_hz` by more than
    /// [`FLOW_RATE_TOLERANCE`]; the flow's velocity would be scaled by their ratio.
    FlowRateMismatch {
        /// The rate the frames arrive at (Hz, over the last window).
        measured_hz: f64,
        /// `[position] flow_rate_hz`.
        configured_hz: f64,
    },
    /// Position control: landed, motors stopped (after the mission's landing, or after the
    /// failsafe's descent).
    Landed {
        /// Whether the landing was the failsafe's.
        failsafe: bool,
    },
}

impl std::fmt::Display for Note {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Note::Calibrated(c) => write!(
                f,
                "calibrated: gyro bias ({:.5}, {:.5}, {:.5}) rad/s, |acc| {:.3} m/s^2, |mag| {:.3} gauss, gyro std {:.4} rad/s, {} samples",
                c.gyro_bias.x, c.gyro_bias.y, c.gyro_bias.z, c.acc_mean.norm(), c.mag_norm, c.gyro_std, c.samples
            ),
            Note::CalibrationRefused(r) => write!(f, "calibration refused: {r}; recalibrating"),
            Note::ArmRefused(r) => write!(f, "ARMING REFUSED: {r}; switch off and on again once ready"),
            Note::ArmRefusedUnhealthy(r) => write!(f, "ARMING REFUSED: {r}; switch off and on again"),
            Note::FlowRateMismatch { measured_hz, configured_hz } => write!(
                f,
                "ARMING REFUSED: the flow module's frames arrive at {measured_hz:.1} Hz but [position] flow_rate_hz = {configured_hz} (the flow velocity would be off by x{:.2}); set flow_rate_hz to the module's rate, then switch off and on again",
                configured_hz / measured_hz
            ),
            Note::PositionLost { fix_age, z } => match fix_age {
                Some(a) => write!(f, "POSITION FAILSAFE: no position fix for {a:.2} s; level descent from z = {z:.2} m"),
                None => write!(f, "POSITION FAILSAFE: no position fix; level descent from z = {z:.2} m"),
            },
            Note::Landed { failsafe: true } => write!(f, "LANDED after the position failsafe's descent; motors stopped"),
            Note::Landed { failsafe: false } => write!(f, "LANDED: mission complete; motors stopped"),
        }
    }
}

/// One tick's outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tick {
    /// Time (s).
    pub t: f64,
    /// Mode after the tick.
    pub mode: Mode,
    /// A mode change this tick (for the event log).
    pub event: Option<(Mode, Mode)>,
    /// The command to send.
    pub command: Message,
    /// Estimated roll, pitch, yaw (rad).
    pub euler: [f64; 3],
    /// Estimated altitude and vertical velocity.
    pub z: f64,
    /// See `z`.
    pub v_z: f64,
    /// Commanded thrusts and tilts (zero when not armed).
    pub actuators: [f64; 4],
    /// Ages of the IMU sample, valid lidar reading and heartbeat (s).
    pub ages: [f64; 3],
    /// Last lidar range (m).
    pub lidar_h: f64,
    /// Gyro-bias estimate (rad/s).
    pub b_hat: [f64; 3],
    /// Pre-arm state: 0 ready, otherwise the refusal code (`Refusal::code`).
    pub prearm: u8,
    /// A calibration or arming event of this tick.
    pub note: Option<Note>,
    /// Position control's state (`None` without a position source).
    pub position: Option<PositionTick>,
}

/// Where position control is, for the log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PositionPhase {
    /// Not flying (disarmed, before take-off).
    Ground = 0,
    /// Flying the mission.
    Tracking = 1,
    /// The failsafe's level descent.
    Descending = 2,
    /// Landed by the failsafe: motors stopped.
    FailsafeLanded = 3,
    /// Landed at the mission's end: motors stopped.
    MissionLanded = 4,
}

/// Position control's state of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionTick {
    /// Horizontal position estimate (m, world).
    pub xy: [f64; 2],
    /// Horizontal velocity estimate (m/s).
    pub v_xy: [f64; 2],
    /// The reference position (m, world), when tracking.
    pub reference: Option<[f64; 3]>,
    /// The position error `e_x = x - x_d` (m), when tracking.
    pub error: Option<[f64; 3]>,
    /// The phase.
    pub phase: PositionPhase,
    /// Age of the last accepted fix (s).
    pub fix_age: Option<f64>,
}

/// Position-source counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PositionCounters {
    /// Flow frames received.
    pub flow_frames: u64,
    /// Flow frames below the quality gate.
    pub flow_low_quality: u64,
    /// Range readings out of range or of zero quality.
    pub range_invalid: u64,
    /// Motion-capture poses refused by the core (non-finite).
    pub mocap_invalid: u64,
    /// Fixes the filter accepted.
    pub fixes: u64,
    /// Fixes the filter rejected (outlier, too old, invalid).
    pub fixes_rejected: u64,
}

/// The flight logic's state.
pub struct FlightCore {
    cfg: Config,
    est: StateEstimator,
    last_imu: f64,
    last_lidar: f64,
    last_hb: f64,
    last_tick: Option<f64>,
    lidar_h: Option<f64>,
    mode: Mode,
    arm_request: bool,
    refused_request: bool,
    psi_hold: f64,
    notes: [Option<Note>; 2],
    heartbeat_seq: u32,
    /// Invalid lidar readings seen.
    pub lidar_invalid: u64,
    position: Option<PositionControl>,
}

impl FlightCore {
    /// A disarmed vehicle. The configuration must have passed `Config::validate`.
    pub fn new(cfg: Config) -> Self {
        let est = StateEstimator::new(cfg.estimator.config(cfg.calibration), cfg.vehicle.g)
            .expect("Config::validate checks the estimator configuration");
        Self {
            est,
            cfg,
            last_imu: f64::NEG_INFINITY,
            last_lidar: f64::NEG_INFINITY,
            last_hb: f64::NEG_INFINITY,
            last_tick: None,
            lidar_h: None,
            mode: Mode::Disarmed,
            arm_request: false,
            refused_request: false,
            psi_hold: 0.0,
            notes: [None; 2],
            heartbeat_seq: 0,
            lidar_invalid: 0,
            position: None,
        }
    }

    /// A disarmed vehicle with position control from `cfg.position` flying `mission`
    /// (checked with [`Mission::load`]); `cfg.position.source` must not be `none`.
    pub fn with_position(cfg: Config, mission: Mission) -> Result<Self> {
        let p = &cfg.position;
        if p.source == PositionSource::None {
            bail!("[position] source = \"none\": no position control to set up");
        }
        let pc = PositionControl {
            source: p.source,
            mission,
            pf: PositionFilter::new(p.filter)
                .map_err(|e| anyhow::anyhow!("[position.filter] {e}"))?,
            law: PositionLaw::new(p.gains),
            fs: SourceFailsafe::new(p.failsafe),
            takeoff: None,
            phase: PositionPhase::Ground,
            gate: msp::FlowQualityGate::default(),
            pending_flow: None,
            gyro_sum: Vec3::zeros(),
            gyro_n: 0,
            last_frame: None,
            flow_rate: FlowRateMeter::default(),
            counters: PositionCounters::default(),
            linear_acc: None,
        };
        let mut core = Self::new(cfg);
        core.position = Some(pc);
        Ok(core)
    }

    /// Position-source counters (`None` without position control).
    pub fn position_counters(&self) -> Option<PositionCounters> {
        self.position.as_ref().map(|p| p.counters)
    }

    /// The position filter's horizontal estimate (`None` without position control).
    pub fn position_xy(&self) -> Option<[f64; 2]> {
        self.position.as_ref().map(|p| p.pf.xy())
    }

    /// One MSP v2 frame from the flow module, received at `t`: the optical flow is kept
    /// until the rangefinder frame that follows it; the pair, compensated for the
    /// bias-corrected body rates averaged since the previous pair (E5) and through the
    /// quality gate, corrects the position filter (E6) once the vehicle is armed.
    pub fn on_flow_frame(&mut self, f: &msp::Frame, t: f64) {
        let armed = self.mode == Mode::Armed;
        let r_hat = self.est.r_hat();
        let v_z = self.est.vertical().v_z;
        let last_omega = self.est.measured().map(|m| m.omega);
        let rate_hz = self.cfg.position.flow_rate_hz;
        let counts = self.cfg.position.flow_counts_per_deg;
        let Some(pc) = self.position.as_mut() else {
            return;
        };
        if pc.source != PositionSource::Flow {
            return;
        }
        let decoded = f.decode();
        if decoded.is_ok() {
            pc.last_frame = Some(t);
        }
        match decoded {
            Ok(msp::Message::OpticalFlow(of)) => {
                pc.counters.flow_frames += 1;
                pc.pending_flow = Some(of);
                pc.flow_rate.count(t, pc.fs.config.timeout_s);
            }
            Ok(msp::Message::Rangefinder(rf)) => {
                let Some(of) = pc.pending_flow.take() else {
                    return;
                };
                let good = pc.gate.update(&of);
                let range = match rf.distance_m() {
                    Ok(d) => d,
                    Err(_) => {
                        pc.counters.range_invalid += 1;
                        return;
                    }
                };
                if !good {
                    pc.counters.flow_low_quality += 1;
                    return;
                }
                let omega = if pc.gyro_n > 0 {
                    pc.gyro_sum / pc.gyro_n as f64
                } else {
                    last_omega.unwrap_or_else(Vec3::zeros)
                };
                pc.gyro_sum = Vec3::zeros();
                pc.gyro_n = 0;
                let Ok(rate) = msp::flow_rates_body(&of, 1.0 / rate_hz, counts) else {
                    return;
                };
                if !armed || !pc.pf.is_started() {
                    return;
                }
                let fix = FlowFix {
                    t,
                    v_body: flow_body_velocity(rate, &omega, range),
                    range,
                    r_hat,
                    v_z,
                };
                match pc.pf.correct(&fix) {
                    Ok(()) => pc.counters.fixes += 1,
                    Err(_) => pc.counters.fixes_rejected += 1,
                }
            }
            Err(_) => {}
        }
    }

    /// A motion-capture position (m, world NWU) received at `t`: dated `mocap_latency_s`
    /// earlier (E4); the first one starts the filter there.
    pub fn on_mocap(&mut self, position: Vec3, t: f64) {
        let latency = self.cfg.position.mocap_latency_s;
        let Some(pc) = self.position.as_mut() else {
            return;
        };
        if pc.source != PositionSource::Mocap {
            return;
        }
        if !(position.iter().all(|c| c.is_finite()) && t.is_finite()) {
            pc.counters.mocap_invalid += 1;
            return;
        }
        if !pc.pf.is_started() {
            pc.pf.start(t, [position.x, position.y], 0.01);
            return;
        }
        match pc.pf.correct(&MocapFix {
            t_meas: t - latency,
            position,
        }) {
            Ok(()) => pc.counters.fixes += 1,
            Err(_) => pc.counters.fixes_rejected += 1,
        }
    }

    /// The estimator (for tests and logs).
    pub fn estimator(&self) -> &StateEstimator {
        &self.est
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    fn note(&mut self, n: Note) {
        // at most two per tick are kept (a calibration verdict and an arming refusal)
        if let Some(slot) = self.notes.iter_mut().find(|s| s.is_none()) {
            *slot = Some(n);
        }
    }

    /// An IMU sample (specific force, rate, field; body axes) taken at `s.t`. A sample the
    /// estimator rejects (time not advancing, non-finite gyro) is dropped and does not count
    /// as fresh.
    pub fn on_imu(&mut self, s: &ImuSample) {
        if let Ok(verdict) = self.est.imu(s) {
            self.last_imu = s.t;
            if let Some(pc) = self.position.as_mut() {
                if self.est.not_ready().is_none() {
                    let r_hat = self.est.r_hat();
                    pc.pf.predict(s.t, &r_hat, &s.acc, self.cfg.vehicle.g);
                    if pc.source == PositionSource::Flow {
                        pc.gyro_sum += s.gyro - self.est.b_hat();
                        pc.gyro_n += 1;
                    }
                }
            }
            match verdict {
                Some(Ok(c)) => self.note(Note::Calibrated(c)),
                Some(Err(r)) => self.note(Note::CalibrationRefused(r)),
                None => {}
            }
        }
    }

    /// [`FlightCore::on_imu`] from arrays (body axes), taken at `t`.
    pub fn on_imu_arrays(&mut self, acc: [f64; 3], gyro: [f64; 3], mag: [f64; 3], t: f64) {
        self.on_imu(&ImuSample {
            t,
            acc: acc.into(),
            gyro: gyro.into(),
            mag: mag.into(),
        });
    }

    /// A lidar frame arrived at `t`; invalid readings are counted, not used.
    pub fn on_lidar(&mut self, f: &tfmini::Frame, t: f64) {
        match f.distance() {
            Ok(h) => {
                let h = (h - self.cfg.lidar.ground_offset_m).max(0.0);
                self.lidar_h = Some(h);
                self.est.lidar(t, h);
                self.last_lidar = t;
            }
            Err(_) => self.lidar_invalid += 1,
        }
    }

    /// A board message arrived at `t`.
    pub fn on_board(&mut self, m: &Message, t: f64) {
        match *m {
            Message::Heartbeat { .. } => self.last_hb = t,
            Message::ArmSwitch { arm } => {
                self.last_hb = t;
                self.arm_request = arm;
            }
            Message::Status { .. } => self.last_hb = t,
            _ => {}
        }
    }

    /// An arm (or disarm) command from elsewhere (auto-arm for the SIL, the command line).
    pub fn request_arm(&mut self, arm: bool) {
        self.arm_request = arm;
    }

    /// Whether the current arm request was refused (it stays refused until cycled).
    pub fn arm_refused(&self) -> bool {
        self.refused_request
    }

    /// Whether an arm request now would be accepted by the estimator (calibrated, with an
    /// altitude): what `--auto-arm-after` waits for.
    pub fn ready_to_arm(&self) -> bool {
        self.est.measured().is_some()
    }

    /// SIGINT/SIGTERM: disarm now.
    pub fn shutdown(&mut self) {
        self.mode = Mode::Failsafe(Cause::Signal);
        self.arm_request = false;
    }

    fn stop_command(&self) -> Message {
        let s = &self.cfg.servos;
        Message::Actuators {
            esc_us: [self.cfg.esc.stop_us; 2],
            servo: [s.units(0, 0.0), s.units(1, 0.0)],
            armed: false,
        }
    }

    /// One tick (at `control_rate_hz`) at time `t`, after the sensor events up to `t`.
    pub fn tick(&mut self, t: f64) -> Tick {
        self.last_tick = Some(t);
        let r_hat = self.est.r_hat();
        let measured = self.est.measured();
        let not_ready = self.est.not_ready();
        let euler = Euler::from_rotation(&r_hat);
        let ages = [t - self.last_imu, t - self.last_lidar, t - self.last_hb];
        let stale = self.cfg.failsafe.stale_ms / 1000.0;
        let (vz, vvz) = (self.est.vertical().z, self.est.vertical().v_z);
        let finite = r_hat.iter().all(|x| x.is_finite()) && vz.is_finite() && vvz.is_finite();
        let tilt = euler.phi.abs().max(euler.theta.abs()).to_degrees();
        let before = self.mode;
        if !self.arm_request {
            self.refused_request = false;
        }
        // position: the flow filter starts on the ground once the attitude is known; at
        // rest (disarmed, landed) the velocity is zero
        let mut position_unready = None;
        if let Some(pc) = self.position.as_mut() {
            if pc.source == PositionSource::Flow && !pc.pf.is_started() && measured.is_some() {
                pc.pf.start(t, [0.0, 0.0], 0.01);
            }
            if matches!(self.mode, Mode::Disarmed | Mode::Landed) && pc.pf.is_started() {
                let _ = pc.pf.correct(&ZeroVelocity { t });
            }
            // the source's health: for motion capture its last accepted pose; for the flow
            // module its link (on the ground the flow may be below its range: its fixes start
            // in the air, and the failsafe gives it timeout_s from take-off). The zero-velocity
            // fixes at rest do not count (PositionFix::is_source).
            let age = match pc.source {
                PositionSource::Flow => pc.last_frame.map(|f| t - f),
                _ => pc.pf.fix_age(t),
            };
            position_unready = if !pc.pf.is_started() {
                Some(Note::ArmRefusedUnhealthy("no position fix yet"))
            } else if age.is_none_or(|a| a.is_nan() || a > pc.fs.config.timeout_s) {
                Some(Note::ArmRefusedUnhealthy("the position source is stale"))
            } else if pc.source == PositionSource::Flow {
                pc.flow_rate.arm_check(self.cfg.position.flow_rate_hz)
            } else {
                None
            };
        }
        self.mode = match self.mode {
            Mode::Disarmed => {
                // a refused request stays refused until the switch is cycled: the motors never
                // start by themselves when a check passes later
                let unhealthy = if let Some(r) = not_ready {
                    Some(Note::ArmRefused(r))
                } else if measured.is_none() {
                    Some(Note::ArmRefusedUnhealthy("no lidar altitude yet"))
                } else if !finite {
                    Some(Note::ArmRefusedUnhealthy("estimate not finite"))
                } else if ages.iter().any(|a| *a > stale) {
                    Some(Note::ArmRefusedUnhealthy(
                        "a sensor or the heartbeat is stale",
                    ))
                } else if tilt > self.cfg.failsafe.arm_max_tilt_deg {
                    Some(Note::ArmRefusedUnhealthy("tilted beyond arm_max_tilt_deg"))
                } else {
                    position_unready
                };
                match (self.arm_request && !self.refused_request, unhealthy) {
                    (true, None) => {
                        self.psi_hold = euler.psi;
                        if let Some(pc) = self.position.as_mut() {
                            pc.takeoff = Some((t, pc.pf.xy(), euler.psi));
                            pc.law.reset();
                            pc.fs = SourceFailsafe::new(self.cfg.position.failsafe);
                            pc.phase = PositionPhase::Tracking;
                        }
                        Mode::Armed
                    }
                    (true, Some(n)) => {
                        self.refused_request = true;
                        self.note(n);
                        Mode::Disarmed
                    }
                    (false, _) => Mode::Disarmed,
                }
            }
            Mode::Armed => {
                if !self.arm_request {
                    Mode::Disarmed
                } else if !finite || measured.is_none() {
                    Mode::Failsafe(Cause::NonFiniteEstimate)
                } else if ages[0] > stale {
                    Mode::Failsafe(Cause::ImuStale)
                } else if ages[1] > stale {
                    Mode::Failsafe(Cause::LidarStale)
                } else if ages[2] > stale {
                    Mode::Failsafe(Cause::HeartbeatLost)
                } else if tilt > self.cfg.failsafe.max_tilt_deg {
                    Mode::Failsafe(Cause::TiltLimit)
                } else {
                    Mode::Armed
                }
            }
            Mode::Failsafe(c) => {
                if !self.arm_request && c != Cause::Signal {
                    Mode::Disarmed
                } else {
                    Mode::Failsafe(c)
                }
            }
            Mode::Landed => {
                if !self.arm_request {
                    Mode::Disarmed
                } else {
                    Mode::Landed
                }
            }
        };
        if self.mode == Mode::Disarmed {
            if let Some(pc) = self.position.as_mut() {
                pc.takeoff = None;
                pc.phase = PositionPhase::Ground;
            }
        }
        let mut actuators = [0.0; 4];
        let mut reference = None;
        let mut pos_note = None;
        let command = match (self.mode, measured) {
            (Mode::Armed, Some(m)) => {
                let result = match self.position.as_mut() {
                    None => {
                        let desired = Trajectory::Hover {
                            z_d: self.cfg.mission.z_d,
                            psi_d: self.psi_hold,
                        }
                        .at(t);
                        control::step(&self.cfg.vehicle, AttitudeLaw::Geometric, &m, &desired)
                            .map(|out| Some(out.allocation.actuators))
                            .map_err(|_| ())
                    }
                    Some(pc) => {
                        let period = self.cfg.vehicle.control_period();
                        let (r, note, x_d_e) = pc.step(&self.cfg, t, &m, euler.psi, period);
                        reference = x_d_e;
                        pos_note = note;
                        if self.cfg.position.acc_compensation {
                            self.est.set_linear_acceleration(pc.linear_acc);
                        }
                        r
                    }
                };
                if let Some(n) = pos_note {
                    self.note(n);
                }
                match result {
                    Ok(None) => {
                        self.mode = Mode::Landed;
                        self.stop_command()
                    }
                    Ok(Some(a)) => {
                        actuators = [a.f_l, a.f_r, a.beta_l, a.beta_r];
                        let s = &self.cfg.servos;
                        Message::Actuators {
                            esc_us: [self.cfg.esc.pulse(a.f_l), self.cfg.esc.pulse(a.f_r)],
                            servo: [s.units(0, a.beta_l), s.units(1, a.beta_r)],
                            armed: true,
                        }
                    }
                    Err(_) => {
                        self.mode = Mode::Failsafe(Cause::NonFiniteEstimate);
                        self.stop_command()
                    }
                }
            }
            _ => self.stop_command(),
        };
        if self.mode != Mode::Armed {
            self.est.set_linear_acceleration(None);
        }
        let note = self.notes[0].take();
        self.notes = [self.notes[1].take(), None];
        let b = self.est.b_hat();
        let position = self.position.as_ref().map(|pc| PositionTick {
            xy: pc.pf.xy(),
            v_xy: pc.pf.v_xy(),
            reference: reference.map(|(x, _)| x),
            error: reference.map(|(_, e)| e),
            phase: pc.phase,
            fix_age: pc.pf.fix_age(t),
        });
        Tick {
            t,
            mode: self.mode,
            event: (before != self.mode).then_some((before, self.mode)),
            command,
            euler: [euler.phi, euler.theta, euler.psi],
            z: vz,
            v_z: vvz,
            actuators,
            ages,
            lidar_h: self.lidar_h.unwrap_or(-1.0),
            b_hat: [b.x, b.y, b.z],
            prearm: not_ready.map_or(0, |r| r.code()),
            note,
            position,
        }
    }

    /// The pre-arm message for the board (the state of the last tick).
    pub fn prearm_message(&self) -> Message {
        Message::PreArm {
            status: self.est.not_ready().map_or(0, |r| r.code()),
        }
    }

    /// The next heartbeat to send.
    pub fn heartbeat(&mut self) -> Message {
        self.heartbeat_seq = self.heartbeat_seq.wrapping_add(1);
        Message::Heartbeat {
            seq: self.heartbeat_seq,
        }
    }
}
