//! The flight binary's side of the flight core (`controller::flight::FlightCore`, which owns
//! all of fig. 2 and the position stack): this adapter turns the drone's wire formats into
//! the core's events and its SI command into the board's message.
//!
//! - TFmini-S frames become lidar readings, MSP v2 frames flow readings, board messages
//!   heartbeats and the arm switch;
//! - the command's thrust becomes ESC pulse through the calibration table of `[esc]`, and
//!   its tilt a servo position through the offset and sign of `[servos]`; a disarmed command
//!   is the ESCs' stop pulse with the servos centred;
//! - the heartbeat and pre-arm messages the board expects.
//!
//! No flight decision is made here; `docs/flight-core.md` says what the core decides.

use crate::board::Message;
use crate::config::{Config, PositionSource};
use crate::error::{refuse, Error, Result};
use crate::msp;
use crate::tfmini;
use controller::estimation::state::StateEstimator;
use controller::flight::board::BoardMap;
use controller::flight::ImuReading;
use controller::flight::{self, BoardEvent, CoreConfig, Mission, PositionConfig};
use controller::so3::Vec3;

pub use controller::flight::flow::{FLOW_RATE_TOLERANCE, FLOW_RATE_WINDOW_S};
pub use controller::flight::{
    Cause, Command, LandedDetector, LandedState, Mode, Note, PositionCounters, PositionPhase,
    PositionTick, Tick,
};

/// The core's settings, checked together ([`CoreConfig::validate`]: every range, and the
/// settings that must agree with one another and with the mission, so that none stops the
/// motors in the air); an error names the setting's section of the flight configuration.
/// The flight binary calls it before any port opens.
pub fn checked_core_config(cfg: &Config, mission: Option<Mission>) -> Result<CoreConfig> {
    let c = core_config(cfg, mission)?;
    c.validate().map_err(|e| Error::Field {
        section: section(e.field),
        error: e,
    })?;
    Ok(c)
}

/// Where the flight configuration keeps the setting the core calls `field`.
fn section(field: &str) -> &'static str {
    // the position law's vector gains carry an axis (`k_v[1]`); the vehicle's `k_v` is the
    // altitude law's
    if field == "k_v" {
        return "[vehicle]";
    }
    let name = field.split('[').next().unwrap_or(field);
    match name {
        "stale_s" | "max_tilt_deg" | "arm_max_tilt_deg" => "[failsafe]",
        "timeout_s" | "descent_rate" | "landed_z" | "shortfall_s" => "[position.failsafe]",
        "margin" | "tilt_rate_max" | "servo_rate_max" | "psi_rate_max" | "psi_accel_max" => {
            "[position.shaping]"
        }
        "mocap_latency_s" | "flow_rate_hz" | "flow_counts_per_deg" | "start_x" | "start_y" => {
            "[position]"
        }
        "k_x"
        | "k_v"
        | "k_i"
        | "i_max"
        | "i_zone"
        | "tilt_max"
        | "min_thrust_to_weight"
        | "max_thrust_to_weight"
        | "drag"
        | "hover_noise"
        | "hover_acc_noise"
        | "xy_error_max" => "[position.gains]",
        "z_d" => "[mission]",
        "lidar_offset_m" => "[lidar]",
        _ => "flight settings:",
    }
}

/// The mission of a configuration with a position source (read and checked against its
/// gains), `None` without one.
pub fn mission_of(cfg: &Config) -> Result<Option<Mission>> {
    match (cfg.position.source, &cfg.position.mission) {
        (PositionSource::None, _) => Ok(None),
        (_, Some(p)) => crate::mission::load(p, cfg.vehicle.g, &cfg.position.gains)
            .map(Some)
            .map_err(|e| Error::Setting(format!("mission {}: {e}", p.display()))),
        (s, None) => refuse!("[position] source = {:?} needs a mission file", s.name()),
    }
}

/// The core's settings from the flight configuration (validated with `Config::validate`)
/// and, with a position source, the mission.
pub fn core_config(cfg: &Config, mission: Option<Mission>) -> Result<CoreConfig> {
    let p = &cfg.position;
    let position = match (p.source, mission) {
        (PositionSource::None, _) => None,
        (_, None) => refuse!(
            "[position] source = \"{}\" needs a mission ([position] mission)",
            p.source.name()
        ),
        (source, Some(mission)) => Some(PositionConfig {
            source: match source {
                PositionSource::Flow => flight::Source::Flow {
                    rate_hz: p.flow_rate_hz,
                    counts_per_deg: p.flow_counts_per_deg,
                },
                _ => flight::Source::Mocap {
                    latency_s: p.mocap_latency_s,
                },
            },
            mission,
            filter: p.filter,
            gains: p.gains,
            failsafe: p.failsafe,
            shaping: p.shaping,
            acc_compensation: p.acc_compensation,
            start_xy: [0.0, 0.0],
        }),
    };
    Ok(CoreConfig {
        vehicle: cfg.vehicle,
        estimator: cfg.estimator.config(cfg.calibration),
        health: cfg.failsafe,
        law: controller::control::AttitudeLaw::Geometric,
        reference: controller::reference::Trajectory::Hover {
            z_d: cfg.mission.z_d,
            psi_d: 0.0,
        },
        lidar_offset_m: cfg.lidar.lidar_offset_m,
        position,
    })
}

/// The flight core behind the drone's wire formats.
pub struct FlightCore {
    core: flight::FlightCore,
    board: BoardMap,
    heartbeat_seq: u32,
}

impl FlightCore {
    /// A disarmed vehicle flying the hover of `[mission]` (the paper's experiments).
    pub fn new(cfg: Config) -> Result<Self> {
        Self::build(&cfg, None)
    }

    /// A disarmed vehicle with position control from `cfg.position` flying `mission`
    /// (checked with [`crate::mission::load`]); `cfg.position.source` must not be `none`.
    pub fn with_position(cfg: Config, mission: Mission) -> Result<Self> {
        if cfg.position.source == PositionSource::None {
            refuse!("[position] source = \"none\": no position control to set up");
        }
        Self::build(&cfg, Some(mission))
    }

    fn build(cfg: &Config, mission: Option<Mission>) -> Result<Self> {
        let core =
            flight::FlightCore::new(checked_core_config(cfg, mission)?).map_err(Error::Core)?;
        Ok(Self {
            core,
            board: cfg.board()?,
            heartbeat_seq: 0,
        })
    }

    /// The core itself (its estimator, filter and counters).
    pub fn core(&self) -> &flight::FlightCore {
        &self.core
    }

    /// Position-source counters (`None` without position control).
    pub fn position_counters(&self) -> Option<PositionCounters> {
        self.core.position_counters()
    }

    /// The position filter's horizontal estimate (`None` without position control).
    pub fn position_xy(&self) -> Option<[f64; 2]> {
        self.core.position_xy()
    }

    /// Invalid lidar readings seen.
    pub fn lidar_invalid(&self) -> u64 {
        self.core.lidar_invalid()
    }

    /// Readings the core's inbox dropped: more arrived in one tick than it holds.
    pub fn inbox_dropped(&self) -> u64 {
        self.core.inbox_dropped()
    }

    /// One MSP v2 frame from the flow module arrived (frames that do not decode are
    /// ignored; the parser has counted them).
    pub fn on_msp_frame(&mut self, f: &msp::Frame) {
        if let Ok(m) = f.decode() {
            self.core.on_flow(m);
        }
    }

    /// A motion-capture position (m, world NWU) arrived.
    pub fn on_mocap(&mut self, position: Vec3) {
        self.core.on_mocap(position);
    }

    /// The estimator.
    pub fn estimator(&self) -> &StateEstimator {
        self.core.estimator()
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.core.mode()
    }

    /// An IMU sample arrived (specific force, rate, field; body axes).
    pub fn on_imu(&mut self, s: &ImuReading) {
        self.core.on_imu(s);
    }

    /// [`FlightCore::on_imu`] from arrays (body axes).
    pub fn on_imu_arrays(&mut self, acc: [f64; 3], gyro: [f64; 3], mag: [f64; 3]) {
        self.on_imu(&ImuReading {
            acc: acc.into(),
            gyro: gyro.into(),
            mag: mag.into(),
        });
    }

    /// A lidar frame arrived; invalid readings are counted, not used.
    pub fn on_lidar(&mut self, f: &tfmini::Frame) {
        self.core.on_lidar(tfmini::distance(f));
    }

    /// A board message arrived.
    pub fn on_board(&mut self, m: &Message) {
        match *m {
            Message::Heartbeat { .. } | Message::Status { .. } => {
                self.core.on_board(BoardEvent::Heartbeat)
            }
            Message::ArmSwitch { arm } => self.core.on_board(BoardEvent::ArmSwitch(arm)),
            _ => {}
        }
    }

    /// An arm (or disarm) command from elsewhere (the command line).
    pub fn request_arm(&mut self, arm: bool) {
        self.core.request_arm(arm);
    }

    /// The harness's auto-arm on or off (`--auto-arm-after`, the SIL and bench tests):
    /// [`flight::FlightCore::set_auto_arm`].
    pub fn set_auto_arm(&mut self, on: bool) {
        self.core.set_auto_arm(on);
    }

    /// Whether the current arm request was refused (it stays refused until cycled).
    pub fn arm_refused(&self) -> bool {
        self.core.arm_refused()
    }

    /// This core in place of `old` (its settings changed while disarmed): `old`'s arm
    /// request stands, refused until the switch is cycled
    /// ([`flight::FlightCore::take_over_arm_request`]).
    pub fn replacing(mut self, old: &FlightCore) -> Self {
        self.core.take_over_arm_request(old.core.arm_requested());
        self
    }

    /// Whether an arm request now would be accepted by the estimator (calibrated, with an
    /// altitude): what `--auto-arm-after` waits for.
    pub fn ready_to_arm(&self) -> bool {
        self.core.ready_to_arm()
    }

    /// SIGINT/SIGTERM: disarm now.
    pub fn shutdown(&mut self) {
        self.core.shutdown();
    }

    /// One tick (at `control_rate_hz`) at time `t`, after the sensor events up to `t`.
    pub fn tick(&mut self, t: f64) -> Tick {
        self.core.tick(t)
    }

    /// The board message for a command: ESC pulses and servo positions, or the stop.
    pub fn message(&self, c: &Command) -> Message {
        let (esc_us, servo) = self.board.encode(c);
        Message::Actuators {
            esc_us,
            servo,
            armed: c.armed,
        }
    }

    /// The pre-arm message for the board (the state of the last tick).
    pub fn prearm_message(&self) -> Message {
        Message::PreArm {
            status: self.core.prearm_status(),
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
