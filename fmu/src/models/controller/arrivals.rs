//! Estimator mode's sensor samples at a communication point: which are new (every one, or
//! with `sensor_times` those whose arrival time advanced, checked), and recording them as
//! taken in `fmi2DoStep`.

use super::{vr, BicopterController};
use crate::vars::get3;
use controller::flight::ImuReading;

/// With `sensor_times`, the first IMU sample must arrive within this time of the start (s):
/// the realistic latencies are at most 0.15 s.
pub const FIRST_ARRIVAL_S: f64 = 1.0;

impl BicopterController {
    /// The IMU sample of the inputs at `t`.
    pub(super) fn sample(&self, v: &[f64]) -> ImuReading {
        ImuReading {
            acc: get3(v, vr::ACC),
            gyro: get3(v, vr::GYRO),
            mag: get3(v, vr::MAG),
        }
    }

    /// Which sensor inputs of communication point `t` are new: (lidar, IMU). Without
    /// `sensor_times` both are; with it, a sample whose arrival time is at or after the
    /// start and later than the last one taken, after checking the arrival times.
    pub(super) fn new_samples(&self, t: f64, v: &[f64]) -> Result<(bool, bool), String> {
        if !self.sensor_times {
            return Ok((true, true));
        }
        let (lidar, imu) = self.arrived(v);
        self.check_arrivals(t, v, imu)?;
        Ok((lidar, imu))
    }

    fn arrived(&self, v: &[f64]) -> (bool, bool) {
        let new = |t: f64, last: f64| t >= self.t0 && t > last;
        (
            new(v[vr::LIDAR_TIME], self.last_lidar_t),
            new(v[vr::IMU_TIME], self.last_imu_t),
        )
    }

    /// With `sensor_times`: the arrival times at communication point `t` are not later than
    /// it, and an IMU sample has arrived within [`FIRST_ARRIVAL_S`] of the start (else the
    /// inputs are likely not connected, and the estimator would wait for ever); `imu`: a new
    /// IMU sample is at the inputs.
    fn check_arrivals(&self, t: f64, v: &[f64], imu: bool) -> Result<(), String> {
        let tol = 1e-9 * t.abs().max(1.0);
        for (name, at) in [("imu_time", vr::IMU_TIME), ("lidar_time", vr::LIDAR_TIME)] {
            if v[at] > t + tol {
                return Err(format!(
                    "input `{name}` = {} s is later than the communication point {t} s: with sensor_times it must be an arrival time at or before it (before the start time: none yet)",
                    v[at]
                ));
            }
        }
        if !imu && self.last_imu_t == f64::NEG_INFINITY && t - self.t0 > FIRST_ARRIVAL_S {
            return Err(format!(
                "sensor_times is on but no IMU sample has arrived in the first {FIRST_ARRIVAL_S} s (imu_time = {} s): connect the plant's imu_time and lidar_time outputs to these inputs, or turn sensor_times off",
                v[vr::IMU_TIME]
            ));
        }
        Ok(())
    }

    /// Records the sensor samples of `v` as taken (`sensor_times`), once per communication
    /// point `t` (`fmi2DoStep`, before `last_sensor_t` becomes `t`).
    pub(super) fn commit_samples(&mut self, t: f64, v: &[f64]) {
        if !(self.sensor_times && t > self.last_sensor_t) {
            return;
        }
        let (lidar, imu) = self.arrived(v);
        if lidar {
            self.last_lidar_t = v[vr::LIDAR_TIME];
        }
        if imu {
            self.last_imu_t = v[vr::IMU_TIME];
        }
    }
}
