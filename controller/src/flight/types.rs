//! What the flight core reports: its mode, the failsafe causes, the notes worth a log line,
//! and one tick's outcome.

use crate::allocation::Actuators;
use crate::control::ControlOutput;
use crate::estimation::calibration::{Calibration, Refusal};
use crate::reference::Desired;
use crate::so3::Vec3;
use core::fmt;

/// Why the vehicle is in failsafe (or was disarmed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cause {
    /// No IMU sample for longer than `stale_s`.
    ImuStale = 1,
    /// No valid lidar reading for longer than `stale_s` (stopped, or only invalid readings).
    LidarStale = 2,
    /// No board heartbeat for longer than `stale_s`.
    HeartbeatLost = 3,
    /// Roll or pitch beyond `max_tilt_deg` for 1 s, or beyond 90 deg (the tilt limit's hard
    /// fault, `flight::tilt`).
    TiltLimit = 4,
    /// The attitude or altitude estimate is not finite.
    NonFiniteEstimate = 5,
    /// SIGINT or SIGTERM (the host's shutdown).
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
    /// On the ground after a mission's landing, or after the descent of the position
    /// failsafe or of the tilt limit; motors stopped, latched until disarmed.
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
    /// arrive at a rate off the configured `flow_rate_hz` by more than
    /// [`FLOW_RATE_TOLERANCE`](super::flow::FLOW_RATE_TOLERANCE); the flow's velocity would be scaled by their ratio.
    FlowRateMismatch {
        /// The rate the frames arrive at (Hz, over the last window).
        measured_hz: f64,
        /// The configured rate.
        configured_hz: f64,
    },
    /// Roll or pitch beyond `max_tilt_deg`: the tilt failsafe's level descent starts (the
    /// motors stop only if the tilt stays beyond the limit for
    /// [`TILT_HARD_S`](super::tilt::TILT_HARD_S) or passes
    /// [`TILT_HARD_DEG`](super::tilt::TILT_HARD_DEG)).
    TiltLimit {
        /// The tilt (deg).
        tilt_deg: f64,
        /// Altitude estimate at the start of the descent (m).
        z: f64,
    },
    /// Position control with optical flow: the module repeats its motion while the gyro
    /// says its view turns; its fixes are dropped until the motion changes.
    FlowStuck {
        /// Identical frames so far.
        frames: u32,
        /// How far the rotation the gyro predicted spread over them (raw counts).
        spread_counts: f64,
    },
    /// Position control: the law asked for more thrust than its cap for longer than the
    /// failsafe's `shortfall_s` (the vehicle is heavier than its cap can carry, or the
    /// mission asks too much); the failsafe's descent starts, flown with the estimated
    /// hover thrust.
    ThrustShortfall {
        /// The thrust `|A|` asked for (N).
        demand_n: f64,
        /// The cap, `max_thrust_to_weight m g` (N).
        cap_n: f64,
        /// The estimated hover thrust as a ratio of the model's weight.
        hover_ratio: f64,
        /// Altitude estimate at the start of the descent (m).
        z: f64,
    },
    /// Position control: landed, motors stopped (after the mission's landing, or after the
    /// failsafe's descent).
    Landed {
        /// Whether the landing was the failsafe's.
        failsafe: bool,
    },
}

impl fmt::Display for Note {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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
            Note::FlowStuck { frames, spread_counts } => write!(
                f,
                "FLOW MODULE STUCK: the same motion for {frames} frames while the gyro saw its view turn by {spread_counts:.1} counts; its fixes are dropped (the position failsafe follows if it stays stuck)"
            ),
            Note::ThrustShortfall { demand_n, cap_n, hover_ratio, z } => write!(
                f,
                "THRUST SHORTFALL: the position law asks {demand_n:.1} N of thrust, beyond its cap of {cap_n:.1} N (max_thrust_to_weight; hover needs {hover_ratio:.2} x the model's weight); level descent from z = {z:.2} m"
            ),
            Note::TiltLimit { tilt_deg, z } => write!(f, "TILT FAILSAFE: tilt {tilt_deg:.1} deg beyond max_tilt_deg; level descent from z = {z:.2} m (motors off if it stays beyond for 1 s)"),
            Note::Landed { failsafe: true } => write!(f, "LANDED after the failsafe's descent; motors stopped"),
            Note::Landed { failsafe: false } => write!(f, "LANDED: mission complete; motors stopped"),
        }
    }
}

/// The actuator command of one tick, in SI units: the host turns it into ESC pulses and servo
/// positions (the flight binary), plant inputs (the simulator) or FMU outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Whether the motors may run. `false`: motors stopped and tilts centred, whatever
    /// `actuators` holds (they are then zero).
    pub armed: bool,
    /// Thrusts (N) and tilts (rad), zero when not armed.
    pub actuators: Actuators,
}

/// What the law computed in an armed tick: the reference it followed and its output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawOutput {
    /// The attitude and altitude reference (from the position law's force when tracking a
    /// position reference, the level descent's in the source failsafe).
    pub desired: Desired,
    /// Torque, thrust, allocation, errors, power, faults.
    pub control: ControlOutput,
    /// The position law's view, when it ran.
    pub position: Option<PositionLawOutput>,
}

/// The position law's view of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionLawOutput {
    /// The reference position `x_d` (m, world).
    pub x_d: Vec3,
    /// Position error `e_x = xi - x_d` (m).
    pub e_x: Vec3,
    /// Velocity error `e_v = v - v_d` (m/s).
    pub e_v: Vec3,
    /// The integral `int e_x dt` after this tick's update (m s).
    pub integral: Vec3,
    /// Limits of (P12) that acted (`ForceLimit` bits).
    pub force_limit: u8,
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

impl PositionPhase {
    /// The source failsafe's code, as the logs and the FMU output `failsafe` give it:
    /// 0 on the ground or tracking, 1 descending, 2 landed (by the failsafe or the mission).
    pub fn failsafe_code(self) -> u8 {
        match self {
            PositionPhase::Ground | PositionPhase::Tracking => 0,
            PositionPhase::Descending => 1,
            PositionPhase::FailsafeLanded | PositionPhase::MissionLanded => 2,
        }
    }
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
    /// The hover thrust as a ratio of the model's weight that the laws use (P16; 1 with
    /// the estimator off).
    pub hover_ratio: f64,
    /// Tracking the landing mission's descent to the ground (its last leg).
    pub landing: bool,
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
    /// Flow fixes dropped because their range disagreed with the lidar's or was below the
    /// rangefinder's shortest ([`crate::flight::flow::range_plausible`]).
    pub range_implausible: u64,
    /// Motion-capture poses refused by the core (non-finite).
    pub mocap_invalid: u64,
    /// Flow fixes dropped because the module repeated its motion while the gyro said its
    /// view turned ([`crate::flight::flow::FlowStuckDetector`]).
    pub flow_stuck: u64,
    /// Fixes the filter accepted.
    pub fixes: u64,
    /// Fixes the filter rejected (outlier, too old, invalid).
    pub fixes_rejected: u64,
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
    pub command: Command,
    /// Estimated roll, pitch, yaw (rad).
    pub euler: [f64; 3],
    /// The body rates the law takes (rad/s, body FLU; zero before the estimate is usable).
    pub rates: [f64; 3],
    /// Estimated altitude and vertical velocity.
    pub z: f64,
    /// See `z`.
    pub v_z: f64,
    /// Commanded thrusts and tilts `[f_l, f_r, beta_l, beta_r]` (zero when not armed).
    pub actuators: [f64; 4],
    /// Ages of the IMU sample, valid lidar reading and heartbeat (s).
    pub ages: [f64; 3],
    /// Last lidar range (m), -1 before the first valid one.
    pub lidar_h: f64,
    /// Gyro-bias estimate (rad/s).
    pub b_hat: [f64; 3],
    /// Pre-arm state: 0 ready, otherwise the refusal code (`Refusal::code`).
    pub prearm: u8,
    /// A calibration or arming event of this tick.
    pub note: Option<Note>,
    /// Position control's state (`None` without a position source).
    pub position: Option<PositionTick>,
    /// What the law computed (`None` when it did not run: not armed, or landed).
    pub law: Option<LawOutput>,
    /// Seconds since arming, the reference's clock (`None` when not armed).
    pub t_armed: Option<f64>,
}
