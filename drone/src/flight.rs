//! The flight loop's logic (fig. 2), free of I/O so it can be tested and benchmarked:
//! sensor events in, a tick at 50 Hz out.
//!
//! Each tick: the IMU samples received since the last tick go through the estimator
//! (low-pass, TRIAD + complementary filter, eqs. 43-46). The lidar gives
//! `z_est = e3^T R_hat h e3`, fused with the accelerometer for `v_z`. Then the geometric
//! attitude and altitude control runs (eqs. 27, 33), then the allocation (eqs. 13-17), and
//! finally thrust becomes ESC pulse through the calibration table and tilt becomes servo
//! position through offset and sign.
//!
//! Safety: disarmed at start. Arming happens only on command (the pilot's switch, or an
//! explicit auto-arm time), and only with fresh sensors, a heartbeat, a finite estimate and
//! a near-level attitude. Failsafes latch and stop the motors: IMU, lidar or heartbeat
//! older than `stale_ms`, tilt beyond `max_tilt_deg`, or a non-finite estimate.

use crate::board::Message;
use crate::config::Config;
use crate::tfmini;
use controller::control::{self, AttitudeLaw, Measured};
use controller::estimation::filter::{Estimator, EstimatorConfig, ImuSample};
use controller::estimation::vertical::VerticalFilter;
use controller::reference::Trajectory;
use controller::so3::{Euler, Mat3, Vec3};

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
}

impl Mode {
    /// Numeric code for logs: 0 disarmed, 1 armed, 2 failsafe.
    pub fn code(self) -> u8 {
        match self {
            Mode::Disarmed => 0,
            Mode::Armed => 1,
            Mode::Failsafe(_) => 2,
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
}

/// The flight logic's state.
pub struct FlightCore {
    cfg: Config,
    est: Estimator,
    vert: VerticalFilter,
    pending: Vec<([f64; 3], [f64; 3], [f64; 3])>,
    last_imu: f64,
    last_lidar: f64,
    last_hb: f64,
    last_update: Option<f64>,
    last_tick: Option<f64>,
    lidar_h: Option<f64>,
    lidar_fresh: bool,
    last_acc: Vec3,
    last_gyro: Vec3,
    mode: Mode,
    arm_request: bool,
    heartbeat_seq: u32,
    /// Invalid lidar readings seen.
    pub lidar_invalid: u64,
}

impl FlightCore {
    /// A disarmed vehicle.
    pub fn new(cfg: Config) -> Self {
        let e = &cfg.estimator;
        let cut = |x: f64| (x > 0.0).then_some(x);
        let est = Estimator::new(EstimatorConfig {
            k_p: e.k_p,
            k_b: e.k_b,
            acc_cutoff_hz: cut(e.lowpass_hz[0]),
            gyro_cutoff_hz: cut(e.lowpass_hz[1]),
            mag_cutoff_hz: cut(e.lowpass_hz[2]),
            ..Default::default()
        });
        Self {
            vert: VerticalFilter::new(e.vertical_omega, 1.0),
            est,
            cfg,
            pending: Vec::with_capacity(64),
            last_imu: f64::NEG_INFINITY,
            last_lidar: f64::NEG_INFINITY,
            last_hb: f64::NEG_INFINITY,
            last_update: None,
            last_tick: None,
            lidar_h: None,
            lidar_fresh: false,
            last_acc: Vec3::new(0.0, 0.0, 9.8),
            last_gyro: Vec3::zeros(),
            mode: Mode::Disarmed,
            arm_request: false,
            heartbeat_seq: 0,
            lidar_invalid: 0,
        }
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// An IMU sample (specific force, rate, field; body axes) arrived at `t`.
    pub fn on_imu(&mut self, acc: [f64; 3], gyro: [f64; 3], mag: [f64; 3], t: f64) {
        if self.pending.len() < 256 {
            self.pending.push((acc, gyro, mag));
        }
        self.last_imu = t;
    }

    /// A lidar frame arrived at `t`; invalid readings are counted, not used.
    pub fn on_lidar(&mut self, f: &tfmini::Frame, t: f64) {
        match f.distance() {
            Ok(h) => {
                self.lidar_h = Some((h - self.cfg.lidar.ground_offset_m).max(0.0));
                self.lidar_fresh = true;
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

    /// One tick (at `control_rate_hz`) at time `t`.
    pub fn tick(&mut self, t: f64) -> Tick {
        // the time since the previous tick (one control period before the first)
        let dt_tick = t - self
            .last_tick
            .unwrap_or(t - self.cfg.vehicle.control_period());
        self.last_tick = Some(t);
        // estimator over the samples since the last tick, spread evenly in time
        let n = self.pending.len();
        if n > 0 {
            let t_prev = self.last_update.unwrap_or(t - dt_tick);
            let dt = (t - t_prev) / n as f64;
            for (k, (acc, gyro, mag)) in self.pending.drain(..).enumerate() {
                let ts = t_prev + dt * (k + 1) as f64;
                let s = ImuSample {
                    t: ts,
                    acc: Vec3::from(acc),
                    gyro: Vec3::from(gyro),
                    mag: Vec3::from(mag),
                };
                let _ = self.est.update(&s); // a rejected sample (no attitude yet) keeps the state
                self.last_acc = s.acc;
                self.last_gyro = s.gyro;
            }
            self.last_update = Some(t);
        }
        let (r_hat, b_hat) = self
            .est
            .filter()
            .map_or((Mat3::identity(), Vec3::zeros()), |f| (f.r_hat, f.b_hat));
        let initialised = self.est.filter().is_some();
        let z_m = if self.lidar_fresh {
            self.lidar_h
                .map(|h| controller::estimation::lidar::altitude(&r_hat, h))
        } else {
            None
        };
        self.lidar_fresh = false;
        self.vert
            .update(&r_hat, &self.last_acc, self.cfg.vehicle.g, z_m, dt_tick);
        let euler = Euler::from_rotation(&r_hat);
        let ages = [t - self.last_imu, t - self.last_lidar, t - self.last_hb];
        let stale = self.cfg.failsafe.stale_ms / 1000.0;
        let finite = r_hat.iter().all(|x| x.is_finite())
            && self.vert.z.is_finite()
            && self.vert.v_z.is_finite();
        let tilt = euler.phi.abs().max(euler.theta.abs()).to_degrees();
        let before = self.mode;
        self.mode = match self.mode {
            Mode::Disarmed => {
                let healthy = initialised
                    && finite
                    && ages.iter().all(|a| *a <= stale)
                    && self.vert.is_initialised();
                if self.arm_request && healthy && tilt <= self.cfg.failsafe.arm_max_tilt_deg {
                    Mode::Armed
                } else {
                    Mode::Disarmed
                }
            }
            Mode::Armed => {
                if !self.arm_request {
                    Mode::Disarmed
                } else if !finite {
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
        };
        let mut actuators = [0.0; 4];
        let command = if self.mode == Mode::Armed {
            let gyro = self.last_gyro_corrected(b_hat);
            let m = Measured {
                r: r_hat,
                omega: gyro,
                z: self.vert.z,
                v_z: self.vert.v_z,
            };
            let desired = Trajectory::Hover {
                z_d: self.cfg.mission.z_d,
                psi_d: euler.psi,
            }
            .at(t);
            match control::step(&self.cfg.vehicle, AttitudeLaw::Geometric, &m, &desired) {
                Ok(out) => {
                    let a = out.allocation.actuators;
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
        } else {
            self.stop_command()
        };
        Tick {
            t,
            mode: self.mode,
            event: (before != self.mode).then_some((before, self.mode)),
            command,
            euler: [euler.phi, euler.theta, euler.psi],
            z: self.vert.z,
            v_z: self.vert.v_z,
            actuators,
            ages,
            lidar_h: self.lidar_h.unwrap_or(-1.0),
        }
    }

    fn last_gyro_corrected(&self, b_hat: Vec3) -> Vec3 {
        // the body rate the law needs: the latest gyro reading less the bias estimate
        self.last_gyro - b_hat
    }

    /// The next heartbeat to send.
    pub fn heartbeat(&mut self) -> Message {
        self.heartbeat_seq = self.heartbeat_seq.wrapping_add(1);
        Message::Heartbeat {
            seq: self.heartbeat_seq,
        }
    }
}
