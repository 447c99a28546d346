//! The simulated vehicle's side of the SIL: the one vehicle assembly (`vehicle::assembly`,
//! the native realistic loop's and the plant FMU's), stepped on the IMU's 5 ms grid, and
//! what reaches the flight computer as bytes of the flight's wire formats.

use crate::Result;
use crate::{SilFaults, SilRun};
use controller::allocation::Actuators;
use drone::board::Message;
use drone::config::{Config, PositionSource};
use drone::mocap::{encode_pose, MocapPose, MocapSource};
use drone::tfmini;
use vehicle::assembly::{Arrivals, Setup, Vehicle};
use vehicle::profile::Unit;

/// The vehicle and what arrived during its last step.
pub(crate) struct SimVehicle {
    pub vehicle: Vehicle,
    arrived: Arrivals,
}

impl SimVehicle {
    /// The vehicle of a run: `unit` on the ground, its streams seeded from the run's seed,
    /// the run's position source; with the `rock` fault someone rocks it on the ground.
    pub fn new(r: &SilRun, cfg: &Config, unit: Unit) -> Result<Self> {
        let position = r.position.as_ref();
        let fitted = |s| position.filter(|p| p.source == s);
        let setup = Setup {
            flow: fitted(PositionSource::Flow).map(|p| p.flow),
            flow_mount_m: position.map_or(0.0, |p| p.flow_mount_m),
            mocap: fitted(PositionSource::Mocap).map(|p| p.mocap),
            wind: r.wind,
            ..Setup::on_ground(cfg.vehicle, unit, r.seed)
        };
        let mut vehicle = Vehicle::new(&setup)?;
        vehicle.rock = r.faults.rock;
        Ok(Self {
            vehicle,
            arrived: Arrivals::default(),
        })
    }

    /// One step of `dt` from `t` under the board's actuator targets `act` (the tilts go
    /// out on the servo bus at `t`).
    pub fn step(&mut self, t: f64, dt: f64, act: Actuators) -> Result<()> {
        self.vehicle.command(t, act)?;
        self.vehicle.step(t, dt, &mut self.arrived)?;
        Ok(())
    }

    /// The IMU sample that arrived in the last step, as the SIL's stream frame.
    pub fn imu(&self, out: &mut Vec<u8>) {
        if let Some(rd) = self.arrived.imu {
            let f = |v: controller::so3::Vec3| [v.x as f32, v.y as f32, v.z as f32];
            let m = Message::Imu {
                acc: f(rd.acc),
                gyro: f(rd.gyro),
                mag: f(rd.mag),
            };
            out.extend_from_slice(&m.encode());
        }
    }

    /// The TFmini-S frames of the lidar readings that arrived in the last step (whole cm;
    /// with `invalid` the weak-signal frame in their place).
    pub fn lidar(&self, invalid: bool, out: &mut Vec<u8>) {
        for &h in &self.arrived.lidar {
            let frame = if invalid {
                tfmini::Frame {
                    dist_cm: 0xFFFF,
                    strength: 40,
                    temp_raw: 2248,
                }
            } else {
                tfmini::Frame {
                    dist_cm: (h * 100.0).round() as u16,
                    strength: 900,
                    temp_raw: 2248,
                }
            };
            out.extend_from_slice(&frame.encode());
        }
    }

    /// The flow module's reading of the last step, if it sent one (its MSP v2 frames:
    /// `msp_frames`).
    pub fn flow_reading(&self) -> Option<vehicle::flow::FlowReading> {
        self.arrived.flow
    }

    /// The motion-capture poses delivered in the last step.
    pub fn mocap(&self) -> impl Iterator<Item = MocapPose> + '_ {
        self.arrived.mocap.iter().map(|smp| MocapPose {
            t_usec: (smp.t_capture * 1e6).round() as u64,
            position: smp.position,
            attitude: Some(smp.r),
            source: MocapSource::AttPosMocap,
        })
    }

    /// Whether the run has a motion-capture source.
    pub fn has_mocap(&self) -> bool {
        self.vehicle.mocap.is_some()
    }
}

/// A pose as its ATT_POS_MOCAP datagram from `system_id` (the motion capture is system 1;
/// component 197: MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY).
pub(crate) fn mocap_datagram(pose: &MocapPose, system_id: u8, seq: u8) -> Vec<u8> {
    let header = mavlink::MavHeader {
        system_id,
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
        faults.kill_flight_at,
        cut_at,
    ]
    .into_iter()
    .flatten()
    .reduce(f64::min)
}
