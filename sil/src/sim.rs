//! The simulated vehicle's side of the SIL: the plant and its sensors, sampled on the 1 ms
//! grid and released after their latencies, as bytes of the flight's wire formats.

use crate::{SilFaults, SilRun};
use anyhow::Result;
use controller::allocation::Actuators;
use controller::so3::{rot_x, Vec3};
use drone::board::Message;
use drone::config::{Config, PositionSource};
use drone::mocap::{encode_pose, MocapPose, MocapSource};
use drone::tfmini;
use vehicle::dynamics::{Input, Plant, RigidBodyState};
use vehicle::flow::{FlowSensor, FlowTruth};
use vehicle::mocap::{MocapModel, MocapSample};
use vehicle::profile::{DelayLine, Unit};
use vehicle::sensors::{MagneticModel, Readings, SensorModel, Truth};

/// The plant, the unit's sensors and their delay lines.
pub(crate) struct SimVehicle {
    pub plant: Plant,
    pub sensors: SensorModel,
    unit: Unit,
    rng: vehicle::rng::Rng,
    flow: Option<FlowSensor>,
    flow_mount: f64,
    mocap: Option<MocapModel>,
    mocap_out: Vec<MocapSample>,
    imu_line: DelayLine<Readings, 256>,
    lidar_line: DelayLine<tfmini::Frame, 256>,
    rock: Option<(f64, f64)>,
}

impl SimVehicle {
    /// The vehicle of a run: `unit` on the ground, its sensors seeded from the run's seed.
    pub fn new(r: &SilRun, cfg: &Config, unit: Unit) -> Result<Self> {
        let mut plant = Plant::new(cfg.vehicle, RigidBodyState::default());
        plant.ground = Some(0.0);
        plant.actuator_model = unit.actuators;
        plant.disturbance.drag = unit.drag;
        plant.settle();
        let sensors = SensorModel::new(
            cfg.vehicle.g,
            Vec3::zeros(),
            unit.noise,
            MagneticModel::default(),
            r.seed,
        );
        let flow = match &r.position {
            Some(p) if p.source == PositionSource::Flow => Some(
                FlowSensor::new(p.flow, r.seed ^ 0xF10F)
                    .map_err(|e| anyhow::anyhow!("flow model: {e}"))?,
            ),
            _ => None,
        };
        let mocap = match &r.position {
            Some(p) if p.source == PositionSource::Mocap => Some(
                MocapModel::new(p.mocap, r.seed ^ 0x30CA)
                    .map_err(|e| anyhow::anyhow!("mocap model: {e}"))?,
            ),
            _ => None,
        };
        Ok(Self {
            plant,
            sensors,
            unit,
            rng: vehicle::rng::Rng::new(r.seed ^ 0xA5A5),
            flow,
            flow_mount: r.position.as_ref().map_or(0.0, |p| p.flow_mount_m),
            mocap,
            mocap_out: Vec::new(),
            imu_line: DelayLine::default(),
            lidar_line: DelayLine::default(),
            rock: r.faults.rock,
        })
    }

    /// Takes an IMU sample at `t` (200 Hz), to arrive after the latency plus jitter. With the
    /// `rock` fault someone rocks the vehicle on the ground (+/-6 deg at 1 Hz about x).
    pub fn sample_imu(&mut self, t: f64) {
        let Truth {
            r,
            mut omega,
            mut omega_dot,
            accel,
        } = self.plant.imu_truth();
        let mut rr = r;
        if let Some((a, b)) = self.rock {
            if t >= a && t < b {
                let wn = 2.0 * std::f64::consts::PI;
                let amp = 6f64.to_radians();
                rr = r * rot_x(amp * (wn * t).sin());
                omega += Vec3::new(amp * wn * (wn * t).cos(), 0.0, 0.0);
                omega_dot += Vec3::new(-amp * wn * wn * (wn * t).sin(), 0.0, 0.0);
            }
        }
        let truth = Truth {
            r: rr,
            omega,
            omega_dot,
            accel,
        };
        let rd = self.sensors.sample(&truth, 5e-3);
        let jitter = self.unit.imu_jitter_s * self.rng.uniform();
        self.imu_line.push(t + self.unit.imu_latency_s + jitter, rd);
    }

    /// The IMU samples arriving by `t`, as the SIL's stream frames.
    pub fn imu_due(&mut self, t: f64, out: &mut Vec<u8>) {
        while let Some(rd) = self.imu_line.pop_due(t) {
            let f = |v: Vec3| [v.x as f32, v.y as f32, v.z as f32];
            let m = Message::Imu {
                acc: f(rd.acc),
                gyro: f(rd.gyro),
                mag: f(rd.mag),
            };
            out.extend_from_slice(&m.encode());
        }
    }

    /// Takes a TFmini-S reading at `t` (100 Hz: whole cm, 5 mm noise; invalid when tilted
    /// past 60 deg or when `invalid`), to arrive after the lidar's latency.
    pub fn sample_lidar(&mut self, t: f64, invalid: bool) {
        let s = self.plant.state;
        let c = s.r[(2, 2)];
        let frame = if invalid || c < 0.5 {
            tfmini::Frame {
                dist_cm: 0xFFFF,
                strength: 40,
                temp_raw: 2248,
            }
        } else {
            let hcm = ((s.xi.z.max(0.0) / c + 0.005 * self.rng.normal()) * 100.0)
                .round()
                .clamp(0.0, 1200.0);
            tfmini::Frame {
                dist_cm: hcm as u16,
                strength: 900,
                temp_raw: 2248,
            }
        };
        self.lidar_line.push(t + self.unit.lidar_latency_s, frame);
    }

    /// The lidar frames arriving by `t`.
    pub fn lidar_due(&mut self, t: f64, out: &mut Vec<u8>) {
        while let Some(frame) = self.lidar_line.pop_due(t) {
            out.extend_from_slice(&frame.encode());
        }
    }

    /// The flow module's frames at `t` (MSP v2), if it samples now.
    pub fn flow(&mut self, t: f64) -> Option<Vec<u8>> {
        let s = self.plant.state;
        let truth = FlowTruth {
            r: s.r,
            omega: s.omega,
            v_world: s.v,
            height_m: s.xi.z.max(0.0) + self.flow_mount,
        };
        let reading = self
            .flow
            .as_mut()?
            .sample((t * 1e6).round() as u64, &truth)?;
        Some(crate::msp_frames(&reading))
    }

    /// The motion-capture poses delivered at `t`.
    pub fn mocap(&mut self, t: f64) -> impl Iterator<Item = MocapPose> + '_ {
        let s = self.plant.state;
        if let Some(m) = self.mocap.as_mut() {
            m.step(t, s.xi, s.r, &mut self.mocap_out);
        }
        self.mocap_out.drain(..).map(|smp| MocapPose {
            t_usec: (smp.t_capture * 1e6).round() as u64,
            position: smp.position,
            attitude: Some(smp.r),
            source: MocapSource::AttPosMocap,
        })
    }

    /// Whether the run has a motion-capture source.
    pub fn has_mocap(&self) -> bool {
        self.mocap.is_some()
    }

    /// One plant step of `h` under the actuator targets.
    pub fn step(&mut self, act: Actuators, h: f64) {
        self.plant.step(&Input::Actuators(act), h);
    }
}

/// A pose as its ATT_POS_MOCAP datagram (system 1, component 197: MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY).
pub(crate) fn mocap_datagram(pose: &MocapPose, seq: u8) -> Vec<u8> {
    let header = mavlink::MavHeader {
        system_id: 1,
        component_id: 197,
        sequence: seq,
    };
    encode_pose(pose, header)
}

/// Whether a fault of `faults` (or the position cut) is active at `t`.
pub(crate) fn past(x: Option<f64>, t: f64) -> bool {
    x.is_some_and(|ft| t >= ft)
}

/// The first injected fault's time.
pub(crate) fn first_fault(faults: &SilFaults, cut_at: Option<f64>) -> Option<f64> {
    [
        faults.imu_stop_at,
        faults.lidar_stop_at,
        faults.heartbeat_stop_at,
        faults.lidar_invalid_at,
        cut_at,
    ]
    .into_iter()
    .flatten()
    .reduce(f64::min)
}
