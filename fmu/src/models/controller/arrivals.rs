//! Estimator mode's sensor samples at a communication point: which are new (every one, or
//! with `sensor_times` those whose arrival time advanced), feeding them to the estimator
//! (lidar, then IMU, as the flight binary and the realistic loop do), and recording them as
//! taken in `fmi2DoStep`.

use super::{lay, BicopterController};
use crate::model::get3;
use controller::estimation::filter::ImuSample;
use controller::estimation::state::StateEstimator;

/// With `sensor_times`, the first IMU sample must arrive within this time of the start (s):
/// the realistic latencies are at most 0.15 s.
pub const FIRST_ARRIVAL_S: f64 = 1.0;

impl BicopterController {
    /// The IMU sample of the inputs at `t`.
    pub(super) fn sample(&self, t: f64, v: &[f64]) -> ImuSample {
        let l = lay();
        ImuSample {
            t,
            acc: get3(v, l.acc),
            gyro: get3(v, l.gyro),
            mag: get3(v, l.mag),
        }
    }

    /// Which sensor inputs of this communication point are new: (lidar, IMU). Without
    /// `sensor_times` both are; with it, a sample whose arrival time is at or after the
    /// start and later than the last one taken.
    fn new_samples(&self, v: &[f64]) -> (bool, bool) {
        if !self.sensor_times {
            return (true, true);
        }
        let l = lay();
        let new = |t: f64, last: f64| t >= self.t0 && t > last;
        (
            new(v[l.lidar_time], self.last_lidar_t),
            new(v[l.imu_time], self.last_imu_t),
        )
    }

    /// Feeds the new sensor samples of communication point `t` to `est`: the lidar reading
    /// (when valid), then the IMU sample, which it returns (`None`: no new IMU sample).
    pub(super) fn ingest(
        &self,
        est: &mut StateEstimator,
        t: f64,
        v: &[f64],
    ) -> Result<Option<ImuSample>, String> {
        let (lidar, imu) = self.new_samples(v);
        if self.sensor_times {
            self.check_arrivals(t, v, imu)?;
        }
        let h = v[lay().lidar_h];
        if lidar && h >= 0.0 {
            est.lidar(t, h);
        }
        if !imu {
            return Ok(None);
        }
        let s = self.sample(t, v);
        est.imu(&s).map_err(|e| format!("estimator: {e}"))?;
        Ok(Some(s))
    }

    /// With `sensor_times`: the arrival times at communication point `t` are not later than
    /// it, and an IMU sample has arrived within [`FIRST_ARRIVAL_S`] of the start (else the
    /// inputs are likely not connected, and the estimator would wait for ever); `imu`: a new
    /// IMU sample is at the inputs.
    fn check_arrivals(&self, t: f64, v: &[f64], imu: bool) -> Result<(), String> {
        let l = lay();
        let tol = 1e-9 * t.abs().max(1.0);
        for (name, at) in [("imu_time", l.imu_time), ("lidar_time", l.lidar_time)] {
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
                v[l.imu_time]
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
        let l = lay();
        let (lidar, imu) = self.new_samples(v);
        if lidar {
            self.last_lidar_t = v[l.lidar_time];
        }
        if imu {
            self.last_imu_t = v[l.imu_time];
        }
    }
}
