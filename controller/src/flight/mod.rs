//! The flight core: fig. 2 of the paper and the position stack as one event-driven object.
//! Every host (the flight binary on the drone, the controller FMU, the native simulator's
//! realistic loop, the campaign engine, the software-in-the-loop runs) only moves sensor
//! readings and time into a [`FlightCore`] and its [`Command`] out; what is simulated is what
//! flies.
//!
//! Events: [`FlightCore::on_imu`], [`FlightCore::on_lidar`], [`FlightCore::on_flow`],
//! [`FlightCore::on_mocap`], [`FlightCore::on_board`] hand in what arrived; then
//! [`FlightCore::tick`] at the control rate takes it, dated as the flight binary can date it
//! (at the tick; the IMU samples evenly over the tick's interval: `inbox`), and returns the
//! command and what is worth logging ([`Tick`], [`Note`]). Because the core dates the
//! readings, not the host, a simulator that knows the exact arrival instants feeds the
//! flight logic exactly what the drone's once-per-tick port reading feeds it.
//!
//! Inside: the pre-arm calibration at rest and the attitude estimator
//! ([`crate::estimation::state::StateEstimator`]: low-pass, TRIAD, eqs. 43-46, the lidar
//! altitude and the vertical filter); the position filter and its fix gating (the optical
//! flow's quality hysteresis, the gyro averaged over the flow interval, motion-capture
//! latency); arming checks; failsafes; the reference (the hover of the paper's experiments,
//! or a mission relative to the take-off point); the laws (eqs. 27 and 33, or the position
//! law) and the allocation (eqs. 13-17).
//!
//! Safety: disarmed at start. Arming happens only on request (the pilot's switch, or a
//! host's auto-arm), and only after an accepted calibration at rest, with fresh sensors, a
//! heartbeat, a finite estimate, a near-level attitude and, with position control, a healthy
//! source. A refused request stays refused until it is withdrawn. Hover holds the heading of
//! the arming instant. Failsafes latch and stop the motors: IMU, lidar or heartbeat older
//! than `stale_s`, or a non-finite estimate. The position source's loss, and a tilt beyond
//! `max_tilt_deg`, start a level descent to a landing with the motors on; a tilt that stays
//! beyond the limit for 1 s or passes 90 deg stops them ([`tilt`]). No heap, no I/O.
//!
//! The paper's ideal loop is this core with estimation off ([`FlightCore::ideal`]): the
//! host hands in the true state ([`FlightCore::on_state`]) and the same reference, laws,
//! position control and allocation run on it.

pub mod board;
mod config;
pub mod flow;
mod inbox;
mod landed;
mod mission;
mod position;
mod state;
mod take;
pub mod tilt;
mod types;

pub use config::{CoreConfig, HealthConfig, PositionConfig, Source};
pub use inbox::{imu_time, ImuReading, BOARD_CAP, FLOW_CAP, IMU_CAP, LIDAR_CAP};
pub use landed::{LandedDetector, LandedState, DOWN_BELOW_M, IN_AIR_ABOVE_M};
#[cfg(feature = "std")]
pub use mission::file as mission_file;
pub use mission::Mission;
pub use state::{CORE_INBOX_AT, CORE_POSITION_AT, CORE_STATE_LEN};
pub use types::{
    Cause, Command, LawOutput, Mode, Note, PositionCounters, PositionLawOutput, PositionPhase,
    PositionTick, Tick,
};

use crate::allocation::Actuators;
use crate::control::{self, Measured};
use crate::estimation::filter::ConfigError;
use crate::estimation::lidar::LidarInvalid;
use crate::estimation::position::{PositionConfigError, PositionFilter, ZeroVelocity};
use crate::estimation::state::StateEstimator;
use crate::flat::FlatOutput;
use crate::params::ParamError;
use crate::position::FullState;
use crate::reference::{Desired, Trajectory};
use crate::so3::{Euler, Mat3, Vec3};
use core::fmt;
use flow::{OpticalFlow, Rangefinder};
use position::PositionControl;
use tilt::{TiltGuard, TiltVerdict};

/// One reading of the optical-flow + range module (what its MSP v2 frames carry).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlowMessage {
    /// MSP2_SENSOR_RANGEFINDER.
    Rangefinder(Rangefinder),
    /// MSP2_SENSOR_OPTIC_FLOW.
    OpticalFlow(OpticalFlow),
}

/// What the board (ESCs, servos, the pilot's switch) tells the core.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoardEvent {
    /// The board is alive.
    Heartbeat,
    /// The pilot's arm switch (also a sign of life).
    ArmSwitch(bool),
}

/// One input of the core as a host feeds it, in order: what a recorded sensor stream holds
/// (replayed with [`FlightCore::apply`] through any host, it gives the same ticks). The
/// readings carry no time: the tick that takes them dates them (`inbox`'s rule).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    /// [`FlightCore::on_imu`].
    Imu(ImuReading),
    /// [`FlightCore::on_lidar`].
    Lidar(Result<f64, LidarInvalid>),
    /// [`FlightCore::on_flow`].
    Flow(FlowMessage),
    /// [`FlightCore::on_mocap`].
    Mocap(Vec3),
    /// [`FlightCore::on_board`].
    Board(BoardEvent),
    /// [`FlightCore::request_arm`].
    RequestArm(bool),
    /// [`FlightCore::set_auto_arm`].
    AutoArm(bool),
    /// [`FlightCore::tick`] at `t`.
    Tick(f64),
}

/// Why a core could not be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CoreError {
    /// A vehicle, health or position setting.
    Param(ParamError),
    /// An estimator setting.
    Estimator(ConfigError),
    /// A position-filter setting.
    Filter(PositionConfigError),
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CoreError::Param(e) => e.fmt(f),
            CoreError::Estimator(e) => e.fmt(f),
            CoreError::Filter(e) => write!(f, "position filter {e}"),
        }
    }
}

impl core::error::Error for CoreError {}

/// The flight logic's state.
#[derive(Clone, Debug)]
pub struct FlightCore {
    cfg: CoreConfig,
    est: StateEstimator,
    last_imu: f64,
    last_lidar: f64,
    last_hb: f64,
    lidar_h: Option<f64>,
    mode: Mode,
    arm_request: bool,
    refused_request: bool,
    psi_hold: f64,
    /// When the vehicle armed (the reference's clock starts there).
    t_arm: Option<f64>,
    /// The host's attitude reference in place of the configured one.
    external_desired: Option<Desired>,
    notes: [Option<Note>; 2],
    lidar_invalid: u64,
    position: Option<PositionControl>,
    /// What arrived since the last tick.
    inbox: inbox::Inbox,
    /// The last tick's time.
    last_tick: Option<f64>,
    /// Whether the host's auto-arm is on ([`FlightCore::set_auto_arm`]).
    auto_arm: bool,
    /// Estimation off ([`FlightCore::ideal`]).
    ideal: bool,
    /// An ideal core: the true state for the next tick.
    truth: Option<FullState>,
    /// The tilt limit: its level descent.
    tilt: TiltGuard,
}

impl FlightCore {
    /// A disarmed vehicle, from settings that must pass [`CoreConfig::validate`] and the
    /// estimator's and the position filter's own checks.
    pub fn new(cfg: CoreConfig) -> Result<Self, CoreError> {
        cfg.validate().map_err(CoreError::Param)?;
        Self::build(cfg, false)
    }

    /// The paper's ideal loop: this core with estimation off. Before each tick the host
    /// hands in the true state ([`FlightCore::on_state`]); the laws take it in place of the
    /// estimate, the position law its position and velocity too. The vehicle arms at the
    /// first tick with a state and flies the reference as given: its clock from that tick,
    /// a hover at its own `psi_d` (no heading hold), a mission from the world's origin at
    /// heading 0. Without sensors there is no calibration, no arming or health check and no
    /// source failsafe, so `cfg.health` and the position source are not read (each setting
    /// is checked against its range only); a law that fails (a non-finite state) latches
    /// the failsafe, motors off.
    pub fn ideal(cfg: CoreConfig) -> Result<Self, CoreError> {
        cfg.validate_ranges().map_err(CoreError::Param)?;
        Self::build(cfg, true)
    }

    /// Whether estimation is off ([`FlightCore::ideal`]).
    pub fn is_ideal(&self) -> bool {
        self.ideal
    }

    /// An ideal core: the true state for the next tick (ignored otherwise).
    pub fn on_state(&mut self, s: &FullState) {
        if self.ideal {
            self.truth = Some(*s);
        }
    }

    /// The state the law takes: the estimate once usable, or an ideal core's true state.
    pub fn measured(&self) -> Option<Measured> {
        if !self.ideal {
            return self.est.measured();
        }
        self.truth.map(|s| Measured {
            r: s.r,
            omega: s.omega,
            z: s.xi.z,
            v_z: s.v.z,
        })
    }

    fn build(cfg: CoreConfig, ideal: bool) -> Result<Self, CoreError> {
        // the tilt limit's descent: the position failsafe's rate and landed altitude
        let tilt = TiltGuard::new(
            cfg.position
                .as_ref()
                .map_or_else(Default::default, |p| p.failsafe),
        );
        let est =
            StateEstimator::new(cfg.estimator, cfg.vehicle.g).map_err(CoreError::Estimator)?;
        let position = match &cfg.position {
            None => None,
            Some(p) => {
                let pf = PositionFilter::new(p.filter).map_err(CoreError::Filter)?;
                Some(PositionControl::new(p.clone(), pf))
            }
        };
        Ok(Self {
            est,
            cfg,
            last_imu: f64::NEG_INFINITY,
            last_lidar: f64::NEG_INFINITY,
            last_hb: f64::NEG_INFINITY,
            lidar_h: None,
            mode: Mode::Disarmed,
            arm_request: false,
            refused_request: false,
            psi_hold: 0.0,
            t_arm: None,
            external_desired: None,
            notes: [None; 2],
            lidar_invalid: 0,
            position,
            inbox: inbox::Inbox::default(),
            last_tick: None,
            auto_arm: false,
            ideal,
            truth: None,
            tilt,
        })
    }

    /// The settings.
    pub fn config(&self) -> &CoreConfig {
        &self.cfg
    }

    /// Position-source counters (`None` without position control).
    pub fn position_counters(&self) -> Option<PositionCounters> {
        self.position.as_ref().map(|p| p.counters)
    }

    /// A reference for the next ticks in place of the configured one (a host that computes
    /// it, like an FMU with its reference inputs): an attitude and altitude reference
    /// without position control, and nothing with it. `None` returns to the configured one.
    pub fn set_external_reference(&mut self, d: Option<Desired>) {
        self.external_desired = d;
    }

    /// A position reference (absolute, world) for the next ticks in place of the mission;
    /// nothing without position control. `None` returns to the mission.
    pub fn set_external_position_reference(&mut self, f: Option<FlatOutput>) {
        if let Some(pc) = self.position.as_mut() {
            pc.external = f;
        }
    }

    /// The position law's integral `int e_x dt` (m s; `None` without position control).
    pub fn position_integral(&self) -> Option<Vec3> {
        self.position.as_ref().map(|p| p.law.integral())
    }

    /// The position filter's horizontal estimate (`None` without position control).
    pub fn position_xy(&self) -> Option<[f64; 2]> {
        self.position.as_ref().map(|p| p.pf.xy())
    }

    /// The estimator.
    pub fn estimator(&self) -> &StateEstimator {
        &self.est
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Invalid lidar readings seen.
    pub fn lidar_invalid(&self) -> u64 {
        self.lidar_invalid
    }

    fn note(&mut self, n: Note) {
        // at most two per tick are kept (a calibration verdict and an arming refusal)
        if let Some(slot) = self.notes.iter_mut().find(|s| s.is_none()) {
            *slot = Some(n);
        }
    }

    /// An IMU reading arrived (specific force, rate, field; body axes); the next tick takes
    /// it, dated evenly over its interval.
    pub fn on_imu(&mut self, s: &ImuReading) {
        let d = self.inbox.imu.push(*s);
        self.inbox.count_drop(d);
    }

    /// A lidar reading arrived (the range along body z, m, or why it is invalid); the next
    /// tick takes it.
    pub fn on_lidar(&mut self, reading: Result<f64, LidarInvalid>) {
        let d = self.inbox.lidar.push(reading);
        self.inbox.count_drop(d);
    }

    /// A reading of the flow module arrived; the next tick takes it.
    pub fn on_flow(&mut self, msg: FlowMessage) {
        let d = self.inbox.flow.push(msg);
        self.inbox.count_drop(d);
    }

    /// A motion-capture position arrived (m, world NWU); the next tick takes the newest.
    pub fn on_mocap(&mut self, position: Vec3) {
        let d = self.inbox.mocap.replace(position).is_some();
        self.inbox.count_drop(d);
    }

    /// A board event arrived; the next tick takes it.
    pub fn on_board(&mut self, e: BoardEvent) {
        let d = self.inbox.board.push(e);
        self.inbox.count_drop(d);
    }

    /// Readings dropped because more arrived in one tick than the inbox holds
    /// ([`IMU_CAP`], [`LIDAR_CAP`], [`FLOW_CAP`], [`BOARD_CAP`]; motion-capture poses but
    /// the newest).
    pub fn inbox_dropped(&self) -> u64 {
        self.inbox.dropped
    }

    /// An arm (or disarm) request from elsewhere (a host's auto-arm, the command line).
    pub fn request_arm(&mut self, arm: bool) {
        self.arm_request = arm;
    }

    /// Whether the current arm request was refused (it stays refused until withdrawn).
    pub fn arm_refused(&self) -> bool {
        self.refused_request
    }

    /// Whether an arm request stands (the pilot's switch, or a host's request).
    pub fn arm_requested(&self) -> bool {
        self.arm_request
    }

    /// A core that replaces one whose arm request was `requested` (its settings changed
    /// while disarmed): the request stands, refused until it is withdrawn, so that the
    /// motors never start on a switch that was already on.
    pub fn take_over_arm_request(&mut self, requested: bool) {
        self.arm_request = requested;
        self.refused_request = requested;
    }

    /// Whether the estimator would let an arm request through now (calibrated, with an
    /// altitude): what a host's auto-arm waits for.
    pub fn ready_to_arm(&self) -> bool {
        self.est.measured().is_some()
    }

    /// The pre-arm state: 0 ready, otherwise the refusal code (`Refusal::code`).
    pub fn prearm_status(&self) -> u8 {
        self.est.not_ready().map_or(0, |r| r.code())
    }

    /// Feeds one event; a [`Event::Tick`] returns the tick.
    pub fn apply(&mut self, e: &Event) -> Option<Tick> {
        match *e {
            Event::Imu(s) => self.on_imu(&s),
            Event::Lidar(r) => self.on_lidar(r),
            Event::Flow(m) => self.on_flow(m),
            Event::Mocap(p) => self.on_mocap(p),
            Event::Board(b) => self.on_board(b),
            Event::RequestArm(a) => self.request_arm(a),
            Event::AutoArm(on) => self.set_auto_arm(on),
            Event::Tick(t) => return Some(self.tick(t)),
        }
        None
    }

    /// The host's auto-arm (a simulator's, or the flight binary's `--auto-arm-after` once
    /// its delay is over), on or off: while on, each tick, after taking its sensor readings
    /// and while disarmed, asks to arm once the estimate is usable; a refused request is
    /// withdrawn for a tick and then asked again. A pilot's switch taken in the same tick has
    /// the last word: switched off, the vehicle does not arm (nor re-arm after a failsafe).
    pub fn set_auto_arm(&mut self, on: bool) {
        self.auto_arm = on;
    }

    /// Whether the host's auto-arm is on.
    pub fn auto_arm(&self) -> bool {
        self.auto_arm
    }

    fn auto_arm_request(&mut self) {
        if !self.auto_arm || self.mode != Mode::Disarmed {
            return;
        }
        if self.refused_request {
            self.request_arm(false);
        } else if self.ready_to_arm() {
            self.request_arm(true);
        }
    }

    /// The host is shutting down (SIGINT, SIGTERM): disarm now, latched.
    pub fn shutdown(&mut self) {
        self.mode = Mode::Failsafe(Cause::Signal);
        self.arm_request = false;
    }

    /// The position filter's upkeep before a tick, and why arming would be refused by the
    /// position source (`None`: no position control, or healthy).
    fn position_upkeep(&mut self, t: f64, ready: bool) -> Option<Note> {
        let pc = self.position.as_mut()?;
        // the flow filter starts on the ground once the attitude is known; at rest
        // (disarmed, landed) the velocity is zero
        if pc.is_flow() && !pc.pf.is_started() && ready {
            pc.pf.start(t, pc.config.start_xy, 0.01);
        }
        if matches!(self.mode, Mode::Disarmed | Mode::Landed) && pc.pf.is_started() {
            let _ = pc.pf.correct(&ZeroVelocity { t });
        }
        pc.arm_check(t)
    }

    /// The mode after this tick's checks, before the law runs.
    fn next_mode(&mut self, t: f64, h: &Health, position_unready: Option<Note>) -> Mode {
        if self.ideal {
            return self.next_ideal_mode(t, h);
        }
        let stale = self.cfg.health.stale_s;
        match self.mode {
            Mode::Disarmed => {
                // a refused request stays refused until it is withdrawn: the motors never
                // start by themselves when a check passes later
                let unhealthy = if let Some(r) = self.est.not_ready() {
                    Some(Note::ArmRefused(r))
                } else if !h.measured {
                    Some(Note::ArmRefusedUnhealthy("no lidar altitude yet"))
                } else if !h.finite {
                    Some(Note::ArmRefusedUnhealthy("estimate not finite"))
                } else if h.ages.iter().any(|a| *a > stale) {
                    Some(Note::ArmRefusedUnhealthy(
                        "a sensor or the heartbeat is stale",
                    ))
                } else if h.tilt_deg > self.cfg.health.arm_max_tilt_deg {
                    Some(Note::ArmRefusedUnhealthy("tilted beyond arm_max_tilt_deg"))
                } else {
                    position_unready
                };
                match (self.arm_request && !self.refused_request, unhealthy) {
                    (true, None) => {
                        self.psi_hold = h.psi;
                        self.t_arm = Some(t);
                        self.tilt.reset();
                        if let Some(pc) = self.position.as_mut() {
                            pc.take_off(t, h.psi);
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
                } else if !h.finite || !h.measured {
                    Mode::Failsafe(Cause::NonFiniteEstimate)
                } else if h.ages[0] > stale {
                    Mode::Failsafe(Cause::ImuStale)
                } else if h.ages[1] > stale {
                    Mode::Failsafe(Cause::LidarStale)
                } else if h.ages[2] > stale {
                    Mode::Failsafe(Cause::HeartbeatLost)
                } else {
                    let max = self.cfg.health.max_tilt_deg;
                    match self.tilt.check(t, h.tilt_deg, max, h.z, h.psi) {
                        TiltVerdict::Hard => Mode::Failsafe(Cause::TiltLimit),
                        TiltVerdict::DescentStarted => {
                            self.note(Note::TiltLimit {
                                tilt_deg: h.tilt_deg,
                                z: h.z,
                            });
                            Mode::Armed
                        }
                        TiltVerdict::Fly => Mode::Armed,
                    }
                }
            }
            Mode::Failsafe(c) if !self.arm_request && c != Cause::Signal => Mode::Disarmed,
            Mode::Landed if !self.arm_request => Mode::Disarmed,
            m => m,
        }
    }

    /// An ideal core's mode: armed at the first tick with a state, at the reference's own
    /// heading and (with position control) from the world's origin; the failsafe only for
    /// a state that is not finite.
    fn next_ideal_mode(&mut self, t: f64, h: &Health) -> Mode {
        match self.mode {
            Mode::Disarmed if h.measured => {
                self.psi_hold = match self.cfg.reference {
                    Trajectory::Hover { psi_d, .. } => psi_d,
                    _ => 0.0,
                };
                self.t_arm = Some(t);
                if let Some(pc) = self.position.as_mut() {
                    pc.take_off_at(t, [0.0, 0.0], 0.0);
                }
                Mode::Armed
            }
            Mode::Armed if !h.finite => Mode::Failsafe(Cause::NonFiniteEstimate),
            m => m,
        }
    }

    /// The armed law on `m`: the attitude reference, or position control. `Ok(None)`:
    /// landed, motors off.
    fn armed_law(&mut self, t: f64, m: &Measured, psi: f64) -> Result<Option<LawOutput>, ()> {
        let law = self.cfg.law;
        if self.tilt.descending() {
            return self.tilt_descent(t, m, psi);
        }
        let Some(pc) = self.position.as_mut() else {
            let t_ref = t - self.t_arm.unwrap_or(t);
            let desired = match (self.external_desired, self.cfg.reference) {
                (Some(d), _) => d,
                (None, r) => match r {
                    Trajectory::Hover { z_d, .. } => Trajectory::Hover {
                        z_d,
                        psi_d: self.psi_hold,
                    },
                    r => r,
                }
                .at(t_ref),
            };
            return control::step(&self.cfg.vehicle, law, m, &desired)
                .map(|control| {
                    Some(LawOutput {
                        desired,
                        control,
                        position: None,
                    })
                })
                .map_err(|_| ());
        };
        let step = pc.step(&self.cfg.vehicle, law, t, m, psi, self.truth.as_ref());
        if pc.config.acc_compensation {
            self.est.set_linear_acceleration(pc.linear_acc);
        }
        if let Some(n) = step.note {
            self.note(n);
        }
        step.law
    }

    /// The tilt limit's level descent (eqs. 27 and 33 on the failsafe's reference, in place
    /// of position control), and its landing: motors off (`Ok(None)`).
    fn tilt_descent(&mut self, t: f64, m: &Measured, psi: f64) -> Result<Option<LawOutput>, ()> {
        self.est.set_linear_acceleration(None);
        let landed = matches!(
            self.tilt.fs.update(t, None, m.z, psi),
            crate::position::FailsafeState::Landed { .. }
        );
        if let Some(pc) = self.position.as_mut() {
            pc.phase = if landed {
                PositionPhase::FailsafeLanded
            } else {
                PositionPhase::Descending
            };
        }
        if landed {
            self.note(Note::Landed { failsafe: true });
            return Ok(None);
        }
        let d = self.tilt.fs.descent_reference(t).ok_or(())?;
        control::step(&self.cfg.vehicle, self.cfg.law, m, &d)
            .map(|control| {
                Some(LawOutput {
                    desired: d,
                    control,
                    position: None,
                })
            })
            .map_err(|_| ())
    }

    /// One tick (at the control rate) at time `t`: takes what arrived since the last tick
    /// (dated as the module's documentation says), the host's auto-arm, the checks, the law.
    pub fn tick(&mut self, t: f64) -> Tick {
        self.take_inbox(t);
        self.last_tick = Some(t);
        let measured = self.measured();
        let (r_hat, not_ready, (vz, vvz), ages) = match (self.ideal, measured) {
            (true, m) => (
                m.map_or_else(Mat3::identity, |m| m.r),
                None,
                m.map_or((0.0, 0.0), |m| (m.z, m.v_z)),
                [0.0; 3],
            ),
            (false, _) => (
                self.est.r_hat(),
                self.est.not_ready(),
                (self.est.vertical().z, self.est.vertical().v_z),
                [t - self.last_imu, t - self.last_lidar, t - self.last_hb],
            ),
        };
        let euler = Euler::from_rotation(&r_hat);
        let health = Health {
            ages,
            finite: r_hat.iter().all(|x| x.is_finite()) && vz.is_finite() && vvz.is_finite(),
            measured: measured.is_some(),
            tilt_deg: euler.phi.abs().max(euler.theta.abs()).to_degrees(),
            psi: euler.psi,
            z: vz,
        };
        let before = self.mode;
        if !self.arm_request {
            self.refused_request = false;
        }
        let position_unready = self.position_upkeep(t, measured.is_some());
        self.mode = self.next_mode(t, &health, position_unready);
        if self.mode == Mode::Disarmed {
            self.t_arm = None;
            if let Some(pc) = self.position.as_mut() {
                pc.takeoff = None;
                pc.phase = PositionPhase::Ground;
            }
        }
        let mut command = Command {
            armed: false,
            actuators: Actuators::default(),
        };
        let mut law = None;
        if let (Mode::Armed, Some(m)) = (self.mode, measured) {
            match self.armed_law(t, &m, euler.psi) {
                Ok(None) => self.mode = Mode::Landed,
                Ok(Some(out)) => {
                    command = Command {
                        armed: true,
                        actuators: out.control.allocation.actuators,
                    };
                    law = Some(out);
                }
                Err(()) => self.mode = Mode::Failsafe(Cause::NonFiniteEstimate),
            }
        }
        let reference = law.and_then(|l| l.position).map(|p| (p.x_d, p.e_x));
        if self.mode != Mode::Armed {
            self.est.set_linear_acceleration(None);
        }
        let note = self.notes[0].take();
        self.notes = [self.notes[1].take(), None];
        let b = self.est.b_hat();
        let a = command.actuators;
        // only an ideal core has a true state (`on_state`)
        let truth = self.truth;
        let position = self.position.as_ref().map(|pc| PositionTick {
            xy: truth.map_or_else(|| pc.pf.xy(), |s| [s.xi.x, s.xi.y]),
            v_xy: truth.map_or_else(|| pc.pf.v_xy(), |s| [s.v.x, s.v.y]),
            reference: reference.map(|(x, _)| x.into()),
            error: reference.map(|(_, e)| e.into()),
            phase: pc.phase,
            fix_age: pc.pf.fix_age(t),
            hover_ratio: pc.hover_ratio(),
            landing: pc.landing(t),
        });
        Tick {
            t,
            mode: self.mode,
            event: (before != self.mode).then_some((before, self.mode)),
            command,
            euler: [euler.phi, euler.theta, euler.psi],
            rates: measured.map_or([0.0; 3], |m| m.omega.into()),
            z: vz,
            v_z: vvz,
            actuators: [a.f_l, a.f_r, a.beta_l, a.beta_r],
            ages: health.ages,
            lidar_h: self.lidar_h.unwrap_or(-1.0),
            b_hat: [b.x, b.y, b.z],
            prearm: not_ready.map_or(0, |r| r.code()),
            note,
            position,
            law,
            t_armed: self.t_arm.map(|t0| t - t0),
        }
    }
}

/// What a tick's checks read off the estimate.
struct Health {
    /// Ages of the IMU sample, valid lidar reading and heartbeat (s).
    ages: [f64; 3],
    finite: bool,
    measured: bool,
    tilt_deg: f64,
    psi: f64,
    z: f64,
}
