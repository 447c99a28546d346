//! The plant FMU's model: its state, `initialize` (the parameters into the vehicle
//! assembly), the outputs and `fmi2DoStep` (the vehicle advanced under the held inputs).
use crate::model::{Model, Var};
use crate::vars::{put3, put9};
use controller::allocation::Actuators;
use controller::flight::board::BoardMap;
use controller::params::Params;
use controller::so3::{Euler, Mat3, Vec3};
use vehicle::assembly::{Arrivals, Setup, Vehicle};
use vehicle::dynamics::{ActuatorModel, Input, RigidBodyState};
use vehicle::flow::{FlowConfig, FlowReading, FlowTruth};
use vehicle::profile::Unit;
use vehicle::sensors::{MagneticModel, SensorNoise};

use super::variables::{realistic_from, table, vr, F_EXT_MAX, TAU_EXT_MAX};

/// Range of the parameter `h_max` (s): the largest internal RKMK4 step (the vehicle's).
pub use vehicle::assembly::H_MAX_RANGE;
/// Most RKMK4 sub-steps of one communication step (`ceil(h / h_max)`): a step that needs
/// more is refused with an error naming this limit, so `fmi2DoStep` always returns (one
/// million sub-steps take about 0.3 s).
pub const MAX_SUBSTEPS: f64 = 1e6;

/// Numbers in the plant's saved state before the flow block (see `save`).
const BASE_LEN: usize = 3 + 3 + 9 + 3 + 4 + 5 + 3 + 9 + 6 + 1;
/// Numbers of the flow block: `t0`, the held output (rates, quality, range, valid, time),
/// the sensor flag, its noise stream (4 words, spare flag, spare word) and its schedule
/// (next due, last-sample flag, last sample), times in us.
const FLOW_LEN: usize = 1 + 6 + 1 + 6 + 3;
/// Numbers of the links block: the profile-1 flag, what arrived (IMU time, 9 readings,
/// count, lidar time, lidar_h), then the links (`vehicle::link::SAVED_LEN`; zeros in
/// profile 0).
const LINK_LEN: usize = 1 + 13 + vehicle::link::SAVED_LEN;
/// Numbers in the plant's saved state before the sensor history.
pub(super) const STATE_LEN: usize = BASE_LEN + FLOW_LEN + LINK_LEN;
/// Largest time (us) of the flow schedule in a restored state: exact in an f64.
pub(super) const MAX_FLOW_US: f64 = 9.0e15;

/// What the flow outputs hold: the last sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FlowOut {
    rate: [f64; 2],
    quality: u8,
    range: f64,
    valid: bool,
    time: f64,
}

impl FlowOut {
    const INVALID: FlowOut = FlowOut {
        rate: [0.0; 2],
        quality: 0,
        range: -1.0,
        valid: false,
        time: -1.0,
    };
}

/// The plant FMU's internal state.
#[derive(Clone, Debug)]
pub struct BicopterPlant {
    /// Whether `initialize` ran (Initialization Mode has been left): before, outputs are
    /// computed from a trial initialisation with the parameters set so far.
    pub(super) initialized: bool,
    /// The vehicle (`vehicle::assembly`): in profile 0 its plant and IMU only, stepped
    /// here; in profile 1 the whole realistic unit, stepped by itself.
    pub(super) vehicle: Vehicle,
    /// Profile 1.
    pub(super) realistic: bool,
    pub(super) held: Actuators,
    pub(super) h_max: f64,
    pub(super) lidar_sigma: f64,
    pub(super) lidar_h: f64,
    pub(super) readings: [Vec3; 3],
    /// Past sensor samples for the latencies: `[t, acc, gyro, mag, lidar_h]`, oldest first,
    /// at most [`HISTORY`] (older ones are dropped; a latency longer than the history uses
    /// the oldest sample).
    pub(super) history: std::collections::VecDeque<[f64; 11]>,
    pub(super) t_now: f64,
    pub(super) latency: (f64, f64),
    pub(super) flow_out: FlowOut,
    /// Start time: the flow module's clock counts from it.
    pub(super) flow_t0: f64,
    /// Profile 1: what arrived through the unit's links.
    pub(super) arrived: Arrived,
}

/// What the sensor outputs show in profile 1: the newest IMU sample and lidar reading that
/// arrived through the links, with their arrival times, and how many IMU samples arrived
/// at the last communication point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Arrived {
    imu_time: f64,
    imu: [Vec3; 3],
    imu_count: u32,
    lidar_time: f64,
    lidar_h: f64,
}

impl Arrived {
    /// Nothing yet at start time `t0`: the readings at the start, times `t0 - 1`.
    fn none(t0: f64, readings: [Vec3; 3]) -> Self {
        Self {
            imu_time: t0 - 1.0,
            imu: readings,
            imu_count: 0,
            lidar_time: t0 - 1.0,
            lidar_h: -1.0,
        }
    }
}

/// Sensor samples kept for the latencies (one per communication step).
pub const HISTORY: usize = 128;

/// The 64-bit seed of the noise and the unit: `(seed_hi mod 2^32) * 2^32 + (seed mod 2^32)`.
fn full_seed(v: &[f64]) -> u64 {
    let (hi, lo) = (v[vr::SEED_HI] as i64 as u32, v[vr::SEED] as i64 as u32);
    (u64::from(hi) << 32) | u64::from(lo)
}

fn p3(v: &[f64], at: usize) -> [f64; 3] {
    [v[at], v[at + 1], v[at + 2]]
}

impl BicopterPlant {
    /// The sample a latency `lat` shows at `t_now`: the newest at least `lat` old.
    fn delayed(&self, lat: f64) -> Option<&[f64; 11]> {
        if lat <= 0.0 {
            return None;
        }
        self.history
            .iter()
            .rev()
            .find(|e| e[0] <= self.t_now - lat + 1e-12)
            .or(self.history.front())
    }

    fn record(&mut self, t: f64) {
        self.t_now = t;
        let [a, g, m] = self.readings;
        let e = [t, a.x, a.y, a.z, g.x, g.y, g.z, m.x, m.y, m.z, self.lidar_h];
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        self.history.push_back(e);
    }

    fn sense(&mut self, dt: f64) {
        let truth = self.vehicle.plant.imu_truth();
        let r = self.vehicle.sensors.sample(&truth, dt);
        self.readings = [r.acc, r.gyro, r.mag];
        let s = &self.vehicle.plant.state;
        let c = s.r[(2, 2)];
        self.lidar_h = if c > 0.05 && s.xi.z >= 0.0 {
            (s.xi.z / c
                + self.lidar_sigma * vehicle::rng::Rng::new(self.sensors_seed_mix(s.xi.z)).normal())
            .max(0.0)
        } else {
            -1.0
        };
    }

    /// The flow outputs at communication point `t`: profile 0 the noiseless truth; profile 1
    /// the reading the module took at `t` (`reading`), else the last one held.
    fn sense_flow(&mut self, t: f64, reading: Option<FlowReading>) {
        if self.realistic {
            if let (Some(rd), Some(sensor)) = (reading, &self.vehicle.flow) {
                let rates = rd.rates_rad_s(sensor.config().counts_per_deg);
                let range = rd.range_m();
                self.flow_out = FlowOut {
                    rate: rates.unwrap_or([0.0; 2]),
                    quality: rd.flow_quality,
                    range: range.unwrap_or(-1.0),
                    valid: rates.is_some() && range.is_some(),
                    time: t,
                };
            }
            return;
        }
        let s = &self.vehicle.plant.state;
        let truth = FlowTruth {
            r: s.r,
            omega: s.omega,
            v_world: s.v,
            height_m: s.xi.z.max(0.0),
        };
        self.flow_out = match vehicle::flow::true_flow(&truth) {
            Some((rate, range)) => FlowOut {
                rate,
                quality: 255,
                range,
                valid: true,
                time: t,
            },
            None => FlowOut {
                time: t,
                ..FlowOut::INVALID
            },
        };
    }

    /// A reproducible noise source for the lidar that does not disturb the IMU stream.
    fn sensors_seed_mix(&self, z: f64) -> u64 {
        z.to_bits() ^ 0x9E37_79B9_7F4A_7C15
    }
}

impl Model for BicopterPlant {
    const IDENTIFIER: &'static str = "BicopterPlant";
    const DESCRIPTION: &'static str = "Rigid-body dynamics of a tilt-rotor bicopter on SE(3) (eqs. 6-7), RKMK4 Lie-group integrator, with sensor outputs";
    const NOTES: &'static str = "Inputs f_l, f_r, beta_l and beta_r are held over each communication step. The step is integrated in ceil(h / h_max) equal RKMK4 sub-steps, the same rule as the native simulator, so that controller + plant reproduce it.

Outputs depend on the state only, not directly on the inputs. acc is the specific force at the IMU (lever_arm from the centre of mass) at the end of the last step, under the input held during it. Sensor noise is seeded (seed) and off by default. With ground = false (default) there is no ground and the vehicle falls freely without thrust; with ground = true it rests on z = 0 until the thrust lifts it. Position is not controlled, so XY drifts (paper fig. 12). profile = 1 switches on the realistic vehicle (docs/realistic-profile.md), a unit drawn from the 64-bit seed ((seed_hi mod 2^32) * 2^32 + (seed mod 2^32)) with the settings realistic.*, and its links (vehicle::link, the native realistic loop's): an IMU sample is taken at the end of every communication step and arrives imu_latency_s + U(0, imu_jitter_s) later, the lidar (TFmini-S: whole cm, 5 mm noise, R[3,3] > 0.5) is read at every second step and arrives lidar_latency_s later, and the tilt inputs reach the servos at the first communication point at least servo_bus_delay_s after they are set; acc, gyro, mag and lidar_h show the newest arrival, imu_time and lidar_time its arrival time, imu_count the IMU samples that arrived at this point (of samples arriving together the newest is shown and read, the others overwritten, as in the native loop). Stepped at 5 ms with BicopterController (use_estimator, sensor_times, reference_at_ready) this is bicopter-sim --profile realistic. In profile 0, imu_latency and lidar_latency delay the sensor outputs on the communication grid (the newest sample at least that old). The flow outputs (flow_rate, flow_quality, flow_range, flow_valid, flow_time) are the optical-flow + range module of vehicle::flow: in profile 1 sampled at 100 Hz on the communication grid (seeded, held between samples), in profile 0 the noiseless truth at every communication point.";

    fn variables() -> &'static [Var] {
        table()
    }

    fn new() -> Self {
        let setup = Setup {
            ground: None,
            ..Setup::on_ground(Params::PAPER, Unit::ideal(), 1)
        };
        Self {
            initialized: false,
            vehicle: Vehicle::new(&setup).expect("no flow module, no motion capture"),
            realistic: false,
            held: Actuators::default(),
            h_max: 1e-3,
            lidar_sigma: 0.0,
            lidar_h: -1.0,
            readings: [Vec3::zeros(); 3],
            history: std::collections::VecDeque::with_capacity(HISTORY),
            t_now: 0.0,
            latency: (0.0, 0.0),
            flow_out: FlowOut::INVALID,
            flow_t0: 0.0,
            arrived: Arrived::none(0.0, [Vec3::zeros(); 3]),
        }
    }

    fn initialize(&mut self, t0: f64, v: &mut [f64]) -> Result<(), String> {
        let Checked {
            p,
            h_max,
            latency,
            realistic,
        } = checked(v)?;
        let seed = full_seed(v);
        // profile 0: the parameters' vehicle, its latencies on the communication grid;
        // profile 1: a unit drawn from the seed, on the ground, its latencies in its links
        let unit = if realistic {
            realistic_from(v)?.unit(p.g, seed)
        } else {
            Unit {
                noise: SensorNoise {
                    acc_sigma: v[vr::ACC_SIGMA],
                    gyro_sigma: v[vr::GYRO_SIGMA],
                    mag_sigma: v[vr::MAG_SIGMA],
                    gyro_bias: p3(v, vr::GYRO_BIAS),
                    gyro_bias_walk: v[vr::GYRO_BIAS_WALK],
                    acc_offset: [0.0; 3],
                    acc_scale_error: [0.0; 3],
                },
                actuators: ActuatorModel {
                    servo_tau: v[vr::SERVO_TAU],
                    servo_rate_max: v[vr::SERVO_RATE_MAX],
                    motor_tau: v[vr::MOTOR_TAU],
                },
                drag: p3(v, vr::DRAG),
                ..Unit::ideal()
            }
        };
        self.held = Actuators {
            f_l: v[vr::F_L],
            f_r: v[vr::F_L + 1],
            beta_l: v[vr::F_L + 2],
            beta_r: v[vr::F_L + 3],
        };
        let setup = Setup {
            initial: RigidBodyState {
                xi: Vec3::from(p3(v, vr::XI0)),
                v: Vec3::from(p3(v, vr::V0)),
                r: Euler::new(v[vr::EULER0], v[vr::EULER0 + 1], v[vr::EULER0 + 2]).to_rotation(),
                omega: Vec3::from(p3(v, vr::OMEGA0)),
            },
            actuators: if unit.actuators.is_active() {
                Actuators::default()
            } else {
                self.held
            },
            ground: (realistic || v[vr::GROUND] != 0.0).then_some(0.0),
            h_max,
            lever_arm: Vec3::from(p3(v, vr::LEVER_ARM)),
            magnetic: MagneticModel {
                field_nwu: p3(v, vr::FIELD),
                hard_iron: p3(v, vr::HARD_IRON),
                ..MagneticModel::default()
            },
            flow: realistic.then(FlowConfig::default),
            t0,
            // the realistic vehicle's commands pass through its flight board, as the
            // drone's do
            board: realistic.then(BoardMap::default),
            ..Setup::on_ground(p, unit, seed)
        };
        self.vehicle = Vehicle::new(&setup).map_err(|e| e.to_string())?;
        self.realistic = realistic;
        self.h_max = h_max;
        self.lidar_sigma = v[vr::LIDAR_SIGMA];
        self.latency = if realistic { (0.0, 0.0) } else { latency };
        if realistic {
            // profile 1 takes its first sample at the end of the first step (as the
            // native realistic loop): the readings shown before it come from a copy of
            // the sensor model, so that the unit's noise stream is not drawn at t0
            let sensors = self.vehicle.sensors.clone();
            self.sense(0.0);
            self.vehicle.sensors = sensors;
        } else {
            self.sense(0.0);
        }
        self.arrived = Arrived::none(t0, self.readings);
        self.history.clear();
        self.record(t0);
        self.flow_t0 = t0;
        self.flow_out = FlowOut::INVALID;
        self.sense_flow(t0, None);
        self.initialized = true;
        Ok(())
    }

    fn calculate(&mut self, t: f64, v: &mut [f64]) -> Result<(), String> {
        if !self.initialized {
            // Initialization Mode (a master such as libcosim reads outputs there): the
            // outputs of the initial state the parameters set so far define
            let mut trial = self.clone();
            trial.initialize(t, &mut v.to_vec())?;
            trial.initialized = true;
            return trial.calculate(t, v);
        }
        let s = self.vehicle.plant.state;
        put3(v, vr::XI, &s.xi);
        put3(v, vr::V, &s.v);
        v[vr::Z] = s.xi.z;
        v[vr::V_Z] = s.v.z;
        put9(v, vr::R, &s.r);
        put3(v, vr::OMEGA, &s.omega);
        let e = Euler::from_rotation(&s.r);
        v[vr::EULER] = e.phi;
        v[vr::EULER + 1] = e.theta;
        v[vr::EULER + 2] = e.psi;
        if self.realistic {
            let a = &self.arrived;
            put3(v, vr::ACC, &a.imu[0]);
            put3(v, vr::GYRO, &a.imu[1]);
            put3(v, vr::MAG, &a.imu[2]);
            v[vr::IMU_TIME] = a.imu_time;
            v[vr::IMU_COUNT] = f64::from(a.imu_count);
            v[vr::LIDAR_H] = a.lidar_h;
            v[vr::LIDAR_TIME] = a.lidar_time;
        } else {
            let (mut acc, mut gyro, mut mag) =
                (self.readings[0], self.readings[1], self.readings[2]);
            let mut imu_time = self.t_now;
            if let Some(e) = self.delayed(self.latency.0) {
                acc = Vec3::new(e[1], e[2], e[3]);
                gyro = Vec3::new(e[4], e[5], e[6]);
                mag = Vec3::new(e[7], e[8], e[9]);
                imu_time = e[0];
            }
            put3(v, vr::ACC, &acc);
            put3(v, vr::GYRO, &gyro);
            put3(v, vr::MAG, &mag);
            v[vr::IMU_TIME] = imu_time;
            v[vr::IMU_COUNT] = 1.0;
            let lidar = self.delayed(self.latency.1);
            v[vr::LIDAR_H] = lidar.map_or(self.lidar_h, |e| e[10]);
            v[vr::LIDAR_TIME] = lidar.map_or(self.t_now, |e| e[0]);
        }
        let f = self.flow_out;
        v[vr::FLOW_RATE] = f.rate[0];
        v[vr::FLOW_RATE + 1] = f.rate[1];
        v[vr::FLOW_QUALITY] = f64::from(f.quality);
        v[vr::FLOW_RANGE] = f.range;
        v[vr::FLOW_VALID] = f.valid as u8 as f64;
        v[vr::FLOW_TIME] = f.time;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, v: &mut [f64]) -> Result<(), String> {
        // every check before anything changes: a refused step leaves the state at t
        let substeps = (h / self.h_max).ceil();
        if !(substeps.is_finite() && substeps <= MAX_SUBSTEPS) {
            return Err(format!(
                "communication step {h} s needs {substeps} RKMK4 sub-steps of h_max = {} s: at most {MAX_SUBSTEPS} (step at most {} s, or raise h_max)",
                self.h_max,
                MAX_SUBSTEPS * self.h_max
            ));
        }
        let (f_ext, tau_ext) = (p3(v, vr::F_EXT), p3(v, vr::TAU_EXT));
        for (name, x, hi) in (0..3)
            .map(|k| ("f_ext", k, f_ext[k], F_EXT_MAX))
            .chain((0..3).map(|k| ("tau_ext", k, tau_ext[k], TAU_EXT_MAX)))
            .map(|(n, k, x, hi)| (format!("{n}[{}]", k + 1), x, hi))
        {
            if !(x.is_finite() && x.abs() <= hi) {
                return Err(format!(
                    "input `{name}` = {x:?} must be finite and within +/-{hi}"
                ));
            }
        }
        self.vehicle.plant.disturbance.force_inertial = Vec3::from(f_ext);
        self.vehicle.plant.disturbance.torque_body = Vec3::from(tau_ext);
        let goal = (v[vr::F_L + 2], v[vr::F_L + 3]);
        if self.realistic {
            // the board would make something of any number; a non-finite one is the master's
            // error, refused before anything moves
            let inputs = ["f_l", "f_r", "beta_l", "beta_r"];
            if let Some((name, x)) = inputs
                .iter()
                .zip(&v[vr::F_L..vr::F_L + 4])
                .find(|(_, x)| !x.is_finite())
            {
                return Err(format!("input `{name}` = {x:?} is not finite"));
            }
            self.vehicle.room().map_err(|e| e.to_string())?;
            let mut arrived = Arrivals::default();
            let command = Actuators {
                f_l: v[vr::F_L],
                f_r: v[vr::F_L + 1],
                beta_l: goal.0,
                beta_r: goal.1,
            };
            // the tilt inputs go out on the servo bus at t (held values are sent again: the
            // servos take the newest command sent at least a bus delay before the step)
            self.vehicle
                .command(t, command)
                .and_then(|()| self.vehicle.step(t, h, &mut arrived))
                .map_err(|e| e.to_string())?;
            self.held = self.vehicle.held();
            let r = self.vehicle.readings;
            self.readings = [r.acc, r.gyro, r.mag];
            let te = t + h;
            if let Some(&h) = arrived.lidar.last() {
                self.arrived.lidar_h = h;
                self.arrived.lidar_time = te;
            }
            if let Some(r) = arrived.imu {
                self.arrived.imu = [r.acc, r.gyro, r.mag];
                self.arrived.imu_time = te;
            }
            self.arrived.imu_count = arrived.imu_count;
            self.record(te);
            self.sense_flow(te, arrived.flow);
        } else {
            let now = self.vehicle.plant.actuators;
            let servo = self.vehicle.unit.servo;
            self.held = Actuators {
                f_l: v[vr::F_L],
                f_r: v[vr::F_L + 1],
                beta_l: servo.target(goal.0, now.beta_l),
                beta_r: servo.target(goal.1, now.beta_r),
            };
            self.vehicle
                .plant
                .advance(&Input::Actuators(self.held), h, self.h_max);
            self.sense(h);
            self.record(t + h);
            self.sense_flow(t + h, None);
        }
        if !self.vehicle.plant.state.is_finite() {
            return Err("the state became non-finite (inputs too large?)".into());
        }
        Ok(())
    }

    fn save(&self, out: &mut Vec<f64>) {
        let s = &self.vehicle.plant.state;
        out.extend(
            s.xi.iter()
                .chain(s.v.iter())
                .chain(s.r.transpose().iter())
                .chain(s.omega.iter()),
        );
        let a = self.vehicle.plant.actuators;
        out.extend_from_slice(&[a.f_l, a.f_r, a.beta_l, a.beta_r]);
        let h = self.held;
        out.extend_from_slice(&[h.f_l, h.f_r, h.beta_l, h.beta_r, self.lidar_h]);
        out.extend(self.vehicle.sensors.gyro_bias().iter());
        for r in &self.readings {
            out.extend(r.iter());
        }
        // the noise stream, bit for bit
        let rng = self.vehicle.sensors.rng();
        out.extend(rng.state().iter().map(|w| f64::from_bits(*w)));
        out.push(rng.spare().is_some() as u8 as f64);
        out.push(f64::from_bits(rng.spare().unwrap_or(0)));
        // saved in Initialization Mode: restored outputs follow the restored parameters
        out.push(self.initialized as u8 as f64);
        // the flow module: its held output, noise stream and schedule
        let f = self.flow_out;
        out.extend_from_slice(&[
            self.flow_t0,
            f.rate[0],
            f.rate[1],
            f64::from(f.quality),
            f.range,
            f.valid as u8 as f64,
            f.time,
        ]);
        match &self.vehicle.flow {
            None => out.extend_from_slice(&[0.0; 10]),
            Some(sensor) => {
                out.push(1.0);
                let rng = sensor.rng();
                out.extend(rng.state().iter().map(|w| f64::from_bits(*w)));
                out.push(rng.spare().is_some() as u8 as f64);
                out.push(f64::from_bits(rng.spare().unwrap_or(0)));
                let (next, last) = sensor.schedule();
                out.push(next as f64);
                out.push(last.is_some() as u8 as f64);
                out.push(last.unwrap_or(0) as f64);
            }
        }
        // profile 1: what arrived and the links
        out.push(self.realistic as u8 as f64);
        let a = &self.arrived;
        out.push(a.imu_time);
        for r in &a.imu {
            out.extend(r.iter());
        }
        out.extend_from_slice(&[f64::from(a.imu_count), a.lidar_time, a.lidar_h]);
        if self.realistic {
            self.vehicle.links.save(out);
        } else {
            out.resize(out.len() + vehicle::link::SAVED_LEN, 0.0);
        }
        // the sensor history for the latencies: time now, count, then the samples
        out.push(self.t_now);
        out.push(self.history.len() as f64);
        for e in &self.history {
            out.extend_from_slice(e);
        }
    }

    /// The default checks of the variable values, then the plant's data: 46 numbers, the
    /// flow block of 17 (`validate_flow`), the links block of `LINK_LEN`
    /// (`validate_links`), then the time, a count n <= HISTORY and n
    /// sensor samples of 11 (all finite);
    /// xi, v, R, Omega, actuators, held inputs, lidar_h, gyro bias and readings finite
    /// (entries 0..39); `R` a rotation to 1e-9 (`|R^T R - I| + |det R - 1|`); `lidar_h`
    /// -1 (invalid) or >= 0; the spare flag 0 or 1, and with it set the cached normal (44)
    /// finite. The noise-stream words (39..43) are raw bit patterns and may be anything.
    fn validate_state(values: &[f64], d: &[f64]) -> Result<(), String> {
        let vars = Self::variables();
        if let Some((v, x)) = vars.iter().zip(values).find(|(_, x)| !x.is_finite()) {
            return Err(format!("state: variable `{}` = {x} is not finite", v.name));
        }
        let n = d.get(STATE_LEN + 1).copied().unwrap_or(-1.0);
        if !(n >= 0.0 && n <= HISTORY as f64 && n.fract() == 0.0)
            || d.len() != STATE_LEN + 2 + 11 * n as usize
        {
            return Err(format!(
                "plant state: {} numbers, expected {STATE_LEN} + 2 + 11 per sensor sample (at most {HISTORY})",
                d.len()
            ));
        }
        let hist = &d[STATE_LEN..];
        if let Some((i, x)) = hist.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(format!(
                "plant state: sensor history entry {i} = {x} is not finite"
            ));
        }
        if let Some((i, x)) = d[..39].iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(format!("plant state: entry {i} = {x} is not finite"));
        }
        let r = Mat3::from_row_slice(&d[6..15]);
        let err = controller::so3::orthogonality_error(&r);
        if err.is_nan() || err > 1e-9 {
            return Err(format!(
                "plant state: R is not a rotation (|R^T R - I| + |det R - 1| = {err:e}, tolerance 1e-9)"
            ));
        }
        if !(d[26] == -1.0 || d[26] >= 0.0) {
            return Err(format!(
                "plant state: lidar_h = {} must be -1 (invalid) or >= 0",
                d[26]
            ));
        }
        if !(d[43] == 0.0 || d[43] == 1.0) {
            return Err(format!(
                "plant state: noise flag = {} must be 0 or 1",
                d[43]
            ));
        }
        if d[43] == 1.0 && !d[44].is_finite() {
            return Err(format!(
                "plant state: the noise stream's cached normal {} is not finite",
                d[44]
            ));
        }
        if !(d[45] == 0.0 || d[45] == 1.0) {
            return Err(format!(
                "plant state: initialised flag = {} must be 0 or 1",
                d[45]
            ));
        }
        Self::validate_flow(values, &d[BASE_LEN..BASE_LEN + FLOW_LEN])?;
        Self::validate_links(values, &d[BASE_LEN + FLOW_LEN..STATE_LEN])
    }

    fn load(&mut self, values: &[f64], d: &[f64]) -> Result<(), String> {
        self.load_base(values, d)?;
        let k = &d[BASE_LEN + FLOW_LEN..STATE_LEN];
        self.arrived = Arrived {
            imu_time: k[1],
            imu: [
                Vec3::new(k[2], k[3], k[4]),
                Vec3::new(k[5], k[6], k[7]),
                Vec3::new(k[8], k[9], k[10]),
            ],
            imu_count: k[11] as u32,
            lidar_time: k[12],
            lidar_h: k[13],
        };
        match (self.realistic, k[0] != 0.0) {
            (false, false) => {}
            (true, true) => self.vehicle.links.load(&k[14..])?,
            _ => return Err("plant state: the links flag does not match `profile`".into()),
        }
        let f = &d[BASE_LEN..BASE_LEN + FLOW_LEN];
        self.flow_t0 = f[0];
        self.flow_out = FlowOut {
            rate: [f[1], f[2]],
            quality: f[3] as u8,
            range: f[4],
            valid: f[5] != 0.0,
            time: f[6],
        };
        match (&mut self.vehicle.flow, f[7] != 0.0) {
            (None, false) => {}
            (Some(sensor), true) => {
                let words = [
                    f[8].to_bits(),
                    f[9].to_bits(),
                    f[10].to_bits(),
                    f[11].to_bits(),
                ];
                let spare = (f[12] != 0.0).then(|| f[13].to_bits());
                let last = (f[15] != 0.0).then_some(f[16] as u64);
                sensor.restore(
                    vehicle::rng::Rng::from_state(words, spare),
                    f[14] as u64,
                    last,
                );
            }
            _ => return Err("plant state: the flow module's flag does not match `profile`".into()),
        }
        Ok(())
    }
}

/// The plant's parameters, checked before `initialize` builds anything.
struct Checked {
    /// The vehicle.
    p: Params,
    /// The largest RKMK4 step (s).
    h_max: f64,
    /// The IMU's and the lidar's latencies of profile 0 (s).
    latency: (f64, f64),
    /// Profile 1 (a realistic unit drawn from the seed).
    realistic: bool,
}

/// Checks the parameters `v`: each finite and in its range, the profile 0 or 1.
fn checked(v: &[f64]) -> Result<Checked, String> {
    let mut p = Params::PAPER;
    p.m = v[vr::M];
    p.g = v[vr::G];
    p.inertia = p3(v, vr::J);
    p.l_m = v[vr::L_M];
    p.l_p = v[vr::L_P];
    for (name, x) in [
        ("m", p.m),
        ("g", p.g),
        ("J[1]", p.inertia[0]),
        ("J[2]", p.inertia[1]),
        ("J[3]", p.inertia[2]),
        ("l_m", p.l_m),
        ("l_p", p.l_p),
    ] {
        if !(x.is_finite() && x > 0.0) {
            return Err(format!("parameter `{name}` = {x} must be positive"));
        }
    }
    let h_max = v[vr::H_MAX];
    if !(h_max.is_finite() && (H_MAX_RANGE.0..=H_MAX_RANGE.1).contains(&h_max)) {
        return Err(format!(
            "parameter `h_max` = {h_max} s is out of range: must be finite in [{}, {}] s",
            H_MAX_RANGE.0, H_MAX_RANGE.1
        ));
    }
    for (name, at) in [
        ("servo_tau", vr::SERVO_TAU),
        ("servo_rate_max", vr::SERVO_RATE_MAX),
        ("motor_tau", vr::MOTOR_TAU),
        ("acc_sigma", vr::ACC_SIGMA),
        ("gyro_sigma", vr::GYRO_SIGMA),
        ("mag_sigma", vr::MAG_SIGMA),
        ("gyro_bias_walk", vr::GYRO_BIAS_WALK),
        ("lidar_sigma", vr::LIDAR_SIGMA),
    ] {
        if v[at] < 0.0 {
            return Err(format!("parameter `{name}` = {} must be >= 0", v[at]));
        }
    }
    for (k, d) in p3(v, vr::DRAG).into_iter().enumerate() {
        if !(d.is_finite() && (0.0..=5.0).contains(&d)) {
            return Err(format!(
                "parameter `drag[{}]` = {d} must be finite and in [0, 5] 1/s",
                k + 1
            ));
        }
    }
    let latency = (v[vr::IMU_LATENCY], v[vr::LIDAR_LATENCY]);
    for (name, x, hi) in [
        ("imu_latency", latency.0, 0.1),
        ("lidar_latency", latency.1, 0.2),
    ] {
        if !(x.is_finite() && (0.0..=hi).contains(&x)) {
            return Err(format!(
                "parameter `{name}` = {x} must be finite and in [0, {hi}] s"
            ));
        }
    }
    let realistic = match v[vr::PROFILE] as i32 {
        0 => false,
        1 => true,
        k => {
            return Err(format!(
                "parameter `profile` = {k}: use 0 (ideal) or 1 (realistic)"
            ))
        }
    };
    Ok(Checked {
        p,
        h_max,
        latency,
        realistic,
    })
}
