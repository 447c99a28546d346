//! The simulated vehicle, assembled once: the plant, the unit's IMU, its links (IMU latency
//! and jitter, the lidar, the servo bus), the optical-flow + range module and the motion
//! capture, each seeded from the run's seed. The native realistic loop, the plant FMU
//! (`profile = 1`) and the SIL's simulated side are hosts of this one assembly: they hand it
//! the actuator command and the step, and take what arrived at the flight computer.
//!
//! One step of `dt` (the IMU period, 5 ms, on every host):
//! 1. the servos take the newest tilt goal that crossed the bus by the step's start,
//!    quantised with their deadband; the thrusts are held;
//! 2. the plant advances `dt` in `ceil(dt / h_max)` RKMK4 sub-steps;
//! 3. at the step's end `te` the IMU is sampled (the lidar at every second sample) and
//!    both enter their links; what has arrived by `te` is returned, with the flow
//!    module's reading if it sampled and the motion-capture poses delivered by `te`.
//!
//! The seed streams: the IMU `seed`, the links `seed ^ 0xA5A5`, the flow module
//! `seed ^ 0xF10F`, the motion capture `seed ^ 0x30CA`.

use crate::dynamics::{Disturbance, Input, Plant, RigidBodyState};
use crate::flow::{FlowConfig, FlowReading, FlowSensor, FlowTruth};
use crate::link::{LinkFull, Links};
use crate::mocap::{MocapConfig, MocapModel, MocapSample};
use crate::profile::{FieldError, Unit};
use crate::sensors::{MagneticModel, Readings, SensorModel, Truth};
use crate::wind::{Wind, WindConfig, WindError};
use controller::allocation::Actuators;
use controller::flight::board::BoardMap;
use controller::flight::Command;
use controller::params::Params;
use controller::so3::{rot_x, Vec3};

/// What a vehicle is made of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setup {
    /// The physical parameters (mass, inertia, arms, g).
    pub params: Params,
    /// The state at the start.
    pub initial: RigidBodyState,
    /// The actuators' state at the start (what the thrusts and tilts are before the first
    /// command; the thrusts are held until then).
    pub actuators: Actuators,
    /// The unit: its IMU errors, actuator dynamics, servos, drag and link delays.
    pub unit: Unit,
    /// External force and torque (the drag is the unit's, the wind is `wind`'s).
    pub disturbance: Disturbance,
    /// The wind: steady and Dryden turbulence, through the unit's rotor drag (calm by
    /// default).
    pub wind: WindConfig,
    /// Ground contact at this height (m), or none (free flight).
    pub ground: Option<f64>,
    /// Largest RKMK4 sub-step (s), in [`H_MAX_RANGE`].
    pub h_max: f64,
    /// The IMU's position from the centre of mass (m, body axes).
    pub lever_arm: Vec3,
    /// The magnetic field and its distortion.
    pub magnetic: MagneticModel,
    /// The optical-flow + range module, if fitted.
    pub flow: Option<FlowConfig>,
    /// Height of the flow module above the ground with the vehicle standing on it (m), in
    /// [0, 1].
    pub flow_mount_m: f64,
    /// The motion capture, if there is one.
    pub mocap: Option<MocapConfig>,
    /// The seed of every stream.
    pub seed: u64,
    /// The start time (s): the flow module's clock counts from it.
    pub t0: f64,
    /// The flight board between a host's commands and the actuators (thrust as whole-us ESC
    /// pulses through its table, tilt as whole AX-12A units), or none: the SIL's board does
    /// that on its side of the wire, from the flight binary's frames.
    pub board: Option<BoardMap>,
}

/// Height of the flow module above the ground with the vehicle standing on its legs (m):
/// the range it reads on the ground, above the module's minimum, so that a slow take-off
/// has fixes from the start (every host's vehicle: the native loop, the plant FMU, the SIL).
pub const FLOW_MOUNT_M: f64 = 0.10;

impl Setup {
    /// `unit` with `params` at rest on the ground at the origin, no position sensor (a flow
    /// module fitted later sits [`FLOW_MOUNT_M`] up), the IMU at the centre of mass, the
    /// default field, 1 ms sub-steps, starting at 0.
    pub fn on_ground(params: Params, unit: Unit, seed: u64) -> Self {
        Self {
            params,
            initial: RigidBodyState::default(),
            actuators: Actuators::default(),
            unit,
            disturbance: Disturbance::default(),
            wind: WindConfig::default(),
            ground: Some(0.0),
            h_max: 1e-3,
            lever_arm: Vec3::zeros(),
            magnetic: MagneticModel::default(),
            flow: None,
            flow_mount_m: FLOW_MOUNT_M,
            mocap: None,
            seed,
            t0: 0.0,
            board: None,
        }
    }
}

/// The range of [`Setup::h_max`] (s): a step of the IMU period then takes at most 5000
/// sub-steps.
pub const H_MAX_RANGE: (f64, f64) = (1e-6, 0.1);

/// A setting of the vehicle was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum SetupError {
    /// `h_max` or `flow_mount_m`.
    Setting(FieldError),
    /// The flow module's.
    Flow(FieldError),
    /// The motion capture's.
    Mocap(FieldError),
    /// The wind's.
    Wind(WindError),
}

impl core::fmt::Display for SetupError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Setting(e) => write!(f, "vehicle: {e}"),
            Self::Flow(e) => write!(f, "flow module: {e}"),
            Self::Mocap(e) => write!(f, "motion capture: {e}"),
            Self::Wind(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for SetupError {}

/// What reached the flight computer during one step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Arrivals {
    /// The newest IMU sample arrived (samples arriving together overwrite one another, as
    /// in the IMU's output registers).
    pub imu: Option<Readings>,
    /// How many IMU samples arrived.
    pub imu_count: u32,
    /// The lidar readings arrived (m, whole centimetres), oldest first.
    pub lidar: Vec<f64>,
    /// The flow module's reading, if it sampled at the step's end.
    pub flow: Option<FlowReading>,
    /// The motion-capture poses delivered, in arrival order.
    pub mocap: Vec<MocapSample>,
}

impl Arrivals {
    fn clear(&mut self) {
        self.imu = None;
        self.imu_count = 0;
        self.lidar.clear();
        self.flow = None;
        self.mocap.clear();
    }
}

/// The simulated vehicle (see the module documentation).
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// The rigid body, its actuators and the ground.
    pub plant: Plant,
    /// The unit's IMU.
    pub sensors: SensorModel,
    /// The unit drawn from the seed.
    pub unit: Unit,
    /// IMU, lidar and servo-bus links.
    pub links: Links,
    /// The wind field, unless calm.
    pub wind: Option<Wind>,
    /// The flow module, if fitted.
    pub flow: Option<FlowSensor>,
    /// The motion capture, if any.
    pub mocap: Option<MocapModel>,
    /// The IMU sample taken last (before its link).
    pub readings: Readings,
    /// Someone rocks the vehicle about x, +/-6 deg at 1 Hz, over this window (s): what the
    /// IMU senses, not the plant (the SIL's ground-handling fault).
    pub rock: Option<(f64, f64)>,
    held: Actuators,
    h_max: f64,
    flow_mount_m: f64,
    t0: f64,
    board: Option<BoardMap>,
}

impl Vehicle {
    /// The vehicle of `s`, settled on its ground.
    pub fn new(s: &Setup) -> Result<Self, SetupError> {
        FieldError::closed("h_max", s.h_max, H_MAX_RANGE.0, H_MAX_RANGE.1)
            .and_then(|()| FieldError::closed("flow_mount_m", s.flow_mount_m, 0.0, 1.0))
            .map_err(SetupError::Setting)?;
        let mut plant = Plant::new(s.params, s.initial);
        plant.actuators = s.actuators;
        plant.actuator_model = s.unit.actuators;
        plant.disturbance = Disturbance {
            drag: s.unit.drag,
            ..s.disturbance
        };
        plant.ground = s.ground;
        plant.settle();
        let flow = s
            .flow
            .map(|c| FlowSensor::new(c, s.seed ^ 0xF10F))
            .transpose()
            .map_err(SetupError::Flow)?;
        let mocap = s
            .mocap
            .map(|c| MocapModel::new(c, s.seed ^ 0x30CA))
            .transpose()
            .map_err(SetupError::Mocap)?;
        s.wind.validate().map_err(SetupError::Wind)?;
        let wind = (!s.wind.is_calm()).then(|| Wind::new(s.wind, s.seed ^ 0x5749_4E44));
        let zero = Vec3::zeros();
        Ok(Self {
            plant,
            sensors: SensorModel::new(s.params.g, s.lever_arm, s.unit.noise, s.magnetic, s.seed),
            unit: s.unit,
            links: Links::new(&s.unit, s.seed),
            wind,
            flow,
            mocap,
            readings: Readings {
                acc: zero,
                gyro: zero,
                mag: zero,
            },
            rock: None,
            held: s.actuators,
            h_max: s.h_max,
            flow_mount_m: s.flow_mount_m,
            t0: s.t0,
            board: s.board,
        })
    }

    /// The true state.
    pub fn truth(&self) -> &RigidBodyState {
        &self.plant.state
    }

    /// The actuator targets held over the last step (thrusts as commanded, tilts as the
    /// servos were told).
    pub fn held(&self) -> Actuators {
        self.held
    }

    /// Whether a command and a step can be taken without a link overflowing: checked first,
    /// so that a host whose step may be refused refuses it before anything changes.
    pub fn room(&self) -> Result<(), LinkFull> {
        self.links.room()
    }

    /// The command `a` given at `t` (through the board, if there is one): the thrusts are
    /// held from now, the tilts go out on the servo bus.
    pub fn command(&mut self, t: f64, a: Actuators) -> Result<(), LinkFull> {
        let a = self.board.map_or(a, |b| {
            b.through(&Command {
                armed: true,
                actuators: a,
            })
        });
        self.links.send_tilt(t, (a.beta_l, a.beta_r))?;
        self.held.f_l = a.f_l;
        self.held.f_r = a.f_r;
        Ok(())
    }

    /// One step of `dt` from `t`: `out` is overwritten with what arrived by `t + dt`.
    pub fn step(&mut self, t: f64, dt: f64, out: &mut Arrivals) -> Result<(), LinkFull> {
        out.clear();
        let goal = self.links.tilt_goal(t);
        let now = self.plant.actuators;
        self.held.beta_l = self.unit.servo.target(goal.0, now.beta_l);
        self.held.beta_r = self.unit.servo.target(goal.1, now.beta_r);
        if let Some(w) = self.wind.as_mut() {
            // the air over the step, at the vehicle's altitude
            self.plant.disturbance.wind = w.step(dt, self.plant.state.xi.z);
        }
        self.plant
            .advance(&Input::Actuators(self.held), dt, self.h_max);
        self.sense(t + dt, dt, out)
    }

    /// The samples taken at `te` and what arrived by then.
    fn sense(&mut self, te: f64, dt: f64, out: &mut Arrivals) -> Result<(), LinkFull> {
        let st = self.plant.state;
        let truth = self.rocked(te, self.plant.imu_truth());
        self.readings = self.sensors.sample(&truth, dt);
        self.links.sample(te, self.readings, &st)?;
        while let Some(h) = self.links.lidar_due(te) {
            out.lidar.push(h);
        }
        let (imu, count) = self.links.imu_arrived(te);
        // the readings reach the flight code as f32 (the board's stream carries them so; the
        // Pi's driver reads 16-bit registers)
        let f32 = |v: Vec3| v.map(|x| x as f32 as f64);
        out.imu = imu.map(|r| Readings {
            acc: f32(r.acc),
            gyro: f32(r.gyro),
            mag: f32(r.mag),
        });
        out.imu_count = count;
        if let Some(flow) = self.flow.as_mut() {
            let truth = FlowTruth {
                r: st.r,
                omega: st.omega,
                v_world: st.v,
                height_m: st.xi.z.max(0.0) + self.flow_mount_m,
            };
            let t_us = ((te - self.t0).max(0.0) * 1e6).round() as u64;
            out.flow = flow.sample(t_us, &truth);
        }
        if let Some(m) = self.mocap.as_mut() {
            m.step(te, st.xi, st.r, &mut out.mocap);
        }
        Ok(())
    }

    /// What the IMU senses at `t` of the motion `truth` while the vehicle is rocked.
    fn rocked(&self, t: f64, truth: Truth) -> Truth {
        match self.rock {
            Some((a, b)) if t >= a && t < b => {
                let wn = 2.0 * core::f64::consts::PI;
                let amp = 6f64.to_radians();
                let (s, c) = (wn * t).sin_cos();
                Truth {
                    r: truth.r * rot_x(amp * s),
                    omega: truth.omega + Vec3::new(amp * wn * c, 0.0, 0.0),
                    omega_dot: truth.omega_dot + Vec3::new(-amp * wn * wn * s, 0.0, 0.0),
                    accel: truth.accel,
                }
            }
            _ => truth,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::Realistic;

    fn hover(p: &Params) -> Actuators {
        let f = p.m * p.g / 2.0;
        Actuators {
            f_l: f * 1.02,
            f_r: f * 1.02,
            beta_l: 0.05,
            beta_r: -0.03,
        }
    }

    fn setup(seed: u64) -> Setup {
        let p = Params::PAPER;
        let mut s = Setup::on_ground(p, Realistic::default().unit(p.g, seed), seed);
        s.flow = Some(FlowConfig::default());
        s.mocap = Some(MocapConfig::default());
        s
    }

    #[test]
    fn a_vehicle_is_its_seed_and_its_commands() {
        let run = |seed| {
            let mut v = Vehicle::new(&setup(seed)).unwrap();
            let mut out = Arrivals::default();
            let mut log = Vec::new();
            for k in 0..400 {
                let t = k as f64 * 0.005;
                if k % 4 == 0 {
                    v.command(t, hover(&Params::PAPER)).unwrap();
                }
                v.step(t, 0.005, &mut out).unwrap();
                log.push((v.truth().xi, out.clone()));
            }
            log
        };
        let (a, b, c) = (run(3), run(3), run(4));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // it took off, and the sensors arrived at their rates
        assert!(a.last().unwrap().0.z > 0.1, "{:?}", a.last().unwrap().0);
        let count = |f: &dyn Fn(&Arrivals) -> usize| a.iter().map(|(_, o)| f(o)).sum::<usize>();
        assert_eq!(count(&|o| o.imu_count as usize), 399);
        assert!((195..=200).contains(&count(&|o| o.lidar.len())));
        assert!((195..=201).contains(&count(&|o| o.flow.is_some() as usize)));
        // 100 Hz, 10 ms late, a few dropped
        assert!((170..=199).contains(&count(&|o| o.mocap.len())));
    }

    #[test]
    fn a_step_size_or_mount_out_of_range_is_refused_by_name() {
        for (h_max, mount, name) in [
            (0.0, 0.0, "h_max"),
            (f64::NAN, 0.0, "h_max"),
            (1e-3, -0.1, "flow_mount_m"),
            (1e-3, f64::INFINITY, "flow_mount_m"),
        ] {
            let s = Setup {
                h_max,
                flow_mount_m: mount,
                ..setup(1)
            };
            let e = Vehicle::new(&s).unwrap_err().to_string();
            assert!(e.starts_with("vehicle:") && e.contains(name), "{e}");
        }
        let s = Setup {
            flow: Some(FlowConfig {
                rate_hz: 0.0,
                ..FlowConfig::default()
            }),
            ..setup(1)
        };
        let e = Vehicle::new(&s).unwrap_err().to_string();
        assert!(
            e.starts_with("flow module:") && e.contains("rate_hz"),
            "{e}"
        );
    }

    #[test]
    fn the_tilt_reaches_the_servos_after_the_bus_delay_at_the_next_step() {
        let p = Params::PAPER;
        let mut unit = Realistic::default().unit(p.g, 1);
        unit.servo = crate::profile::ServoModel::ideal();
        let mut v = Vehicle::new(&Setup::on_ground(p, unit, 1)).unwrap();
        let mut out = Arrivals::default();
        v.command(0.0, hover(&p)).unwrap();
        v.step(0.0, 0.005, &mut out).unwrap();
        assert_eq!(
            v.held().beta_l,
            0.0,
            "2 ms bus delay: not yet at the first step"
        );
        v.step(0.005, 0.005, &mut out).unwrap();
        assert_eq!(v.held().beta_l, 0.05);
        assert_eq!(v.held().f_l, hover(&p).f_l);
    }

    #[test]
    fn rocking_moves_what_the_imu_senses_not_the_vehicle() {
        let p = Params::PAPER;
        let unit = Unit::ideal();
        let (mut a, mut b) = (
            Vehicle::new(&Setup::on_ground(p, unit, 2)).unwrap(),
            Vehicle::new(&Setup::on_ground(p, unit, 2)).unwrap(),
        );
        b.rock = Some((0.0, 1.0));
        let mut out = Arrivals::default();
        for k in 0..50 {
            let t = k as f64 * 0.005;
            a.step(t, 0.005, &mut out).unwrap();
            b.step(t, 0.005, &mut out).unwrap();
        }
        assert_eq!(a.truth(), b.truth());
        let tilt = (b.readings.acc.y / b.readings.acc.z).atan().to_degrees();
        assert!(tilt.abs() > 1.0, "{tilt}");
        assert!(a.readings.acc.y.abs() < 1e-9);
    }
}
