//! A down-looking optical-flow + range module (MTF-01 / Matek 3901-L0X class) as the drone's
//! MSP v2 link sees it: at a fixed rate, the raw flow counts accumulated over the interval,
//! a flow quality, and the range along the sensor axis in millimetres.
//!
//! Flow model (docs/position-sensors.md). The sensor looks along body `-z`. For flat ground
//! at height `h` below the sensor and attitude `R` (body to NWU world), the axis meets the
//! ground at range `r = h / R[2][2]` (tilt `acos R[2][2]`). The point there moves in the
//! image at the angular rate (body FLU, rad/s)
//!
//! `flow = (Omega_x + v_y / r, Omega_y - v_x / r)`, `v = R^T v_world`,
//!
//! the rate of a rotation that would move the image the same way: a pure rotation gives the
//! gyro's `(Omega_x, Omega_y)` (so the flight side subtracts it), a translation `v/r`. Then
//! white noise, the flow is accumulated over the sample interval `dt` and quantised to
//! counts: `motion = round(deg(flow) * dt * counts_per_deg)` with INAV's sign convention
//! (`motion_x = -count_x`, `motion_y = count_y`, undone by INAV's default `CW0_DEG_FLIP`
//! alignment). Quality is 255 up to `quality_full_m`, falls linearly to `quality_at_max`
//! at `range_max_m`, and is 0 beyond the range limits, when the field of view reaches the
//! horizon (`tilt + fov/2 >= 90 deg`) or when the flow exceeds `max_flow_rad_s`.

use crate::profile::{check_range, FieldError};
use crate::rng::Rng;
use controller::flight::flow::{flow_counts, flow_rates_body, OpticalFlow};
use controller::so3::{Mat3, Vec3};

/// Configuration of the flow + range module.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default)
)]
pub struct FlowConfig {
    /// Output rate (Hz), in [1, 400]. Default 100 (the MTF-01 class' flow output rate).
    pub rate_hz: f64,
    /// Raw counts per degree of flow, in [0.1, 1000]. Default 10.5, INAV's default
    /// `opflow_scale`.
    pub counts_per_deg: f64,
    /// Flow white noise (rad/s, per sample), in [0, 2]. Default 0.15, PX4's EKF2_OF_N_MIN
    /// (the noise PX4 assumes for a good-quality flow sensor).
    pub flow_sigma_rad_s: f64,
    /// Range white noise (m), in [0, 0.5]. Default 0.01.
    pub range_sigma_m: f64,
    /// Shortest valid range (m), in [0, 1]. Default 0.08 (PMW3901-class flow sensors need
    /// 80 mm).
    pub range_min_m: f64,
    /// Longest valid range (m), in [0.1, 100]. Default 8 (MTF-01 class lidar).
    pub range_max_m: f64,
    /// Range up to which quality is 255 (m), in [0, 100]. Default 2.
    pub quality_full_m: f64,
    /// Quality at `range_max_m`, in [0, 255]. Default 60 (INAV's 35 % threshold is 90).
    pub quality_at_max: f64,
    /// Full field of view (deg), in [1, 170]. Default 42 (PMW3901).
    pub fov_deg: f64,
    /// Largest flow the sensor tracks (rad/s), in [0.1, 100]. Default 7.4 (PMW3901-class,
    /// ARK Flow's published figure).
    pub max_flow_rad_s: f64,
}

impl Default for FlowConfig {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            counts_per_deg: 10.5,
            flow_sigma_rad_s: 0.15,
            range_sigma_m: 0.01,
            range_min_m: 0.08,
            range_max_m: 8.0,
            quality_full_m: 2.0,
            quality_at_max: 60.0,
            fov_deg: 42.0,
            max_flow_rad_s: 7.4,
        }
    }
}

impl FlowConfig {
    /// No noise, otherwise the defaults.
    pub fn ideal() -> Self {
        Self {
            flow_sigma_rad_s: 0.0,
            range_sigma_m: 0.0,
            ..Self::default()
        }
    }

    /// Checks every field finite and in its documented range (and `range_min_m <
    /// range_max_m`).
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("rate_hz", self.rate_hz, 1.0, 400.0)?;
        check_range("counts_per_deg", self.counts_per_deg, 0.1, 1000.0)?;
        check_range("flow_sigma_rad_s", self.flow_sigma_rad_s, 0.0, 2.0)?;
        check_range("range_sigma_m", self.range_sigma_m, 0.0, 0.5)?;
        check_range("range_min_m", self.range_min_m, 0.0, 1.0)?;
        check_range("range_max_m", self.range_max_m, 0.1, 100.0)?;
        check_range(
            "range_max_m",
            self.range_max_m,
            self.range_min_m + 1e-3,
            100.0,
        )?;
        check_range("quality_full_m", self.quality_full_m, 0.0, 100.0)?;
        check_range("quality_at_max", self.quality_at_max, 0.0, 255.0)?;
        check_range("fov_deg", self.fov_deg, 1.0, 170.0)?;
        check_range("max_flow_rad_s", self.max_flow_rad_s, 0.1, 100.0)?;
        Ok(())
    }
}

impl FlowReading {
    /// The flow rates (rad/s, body FLU x and y) the counts stand for, at `counts_per_deg`:
    /// the inverse of the quantisation in [`FlowSensor::reading`] (`controller::flight::flow::flow_rates_body`, the flight core's own conversion). `None` when the flow is
    /// invalid (quality 0) or the interval is zero.
    pub fn rates_rad_s(&self, counts_per_deg: f64) -> Option<[f64; 2]> {
        if self.flow_quality == 0 || self.dt_us == 0 {
            return None;
        }
        let frame = OpticalFlow {
            quality: self.flow_quality,
            motion_x: self.motion_x,
            motion_y: self.motion_y,
        };
        flow_rates_body(&frame, self.dt_us as f64 * 1e-6, counts_per_deg).ok()
    }

    /// The range along the sensor axis (m), `None` when invalid.
    pub fn range_m(&self) -> Option<f64> {
        (self.range_quality > 0 && self.distance_mm > 0).then_some(self.distance_mm as f64 * 1e-3)
    }
}

/// The true state the sensor sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowTruth {
    /// Attitude (body FLU to world NWU).
    pub r: Mat3,
    /// Body angular velocity (rad/s).
    pub omega: Vec3,
    /// World velocity (m/s, NWU).
    pub v_world: Vec3,
    /// Height of the sensor above flat ground (m, vertical).
    pub height_m: f64,
}

/// One output of the module: what its two MSP frames carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FlowReading {
    /// Sample time (us since the start).
    pub t_us: u64,
    /// Interval the flow was accumulated over (us).
    pub dt_us: u32,
    /// Flow quality, 0..=255.
    pub flow_quality: u8,
    /// Raw motion x (counts, INAV sign convention).
    pub motion_x: i32,
    /// Raw motion y (counts).
    pub motion_y: i32,
    /// Range quality: 255 valid, 0 invalid.
    pub range_quality: u8,
    /// Range along the sensor axis (mm); -1 when out of range.
    pub distance_mm: i32,
}

/// Range along the sensor axis to flat ground and the tilt (rad), or `None` when the axis
/// does not meet the ground (`R[2][2] <= 0`) or the height is not positive.
pub fn axis_range(r: &Mat3, height_m: f64) -> Option<(f64, f64)> {
    let c = r[(2, 2)];
    if !(c > 1e-9 && height_m > 0.0 && height_m.is_finite()) {
        return None;
    }
    Some((height_m / c, c.clamp(-1.0, 1.0).acos()))
}

/// The noiseless body flow rates (rad/s, FLU x and y) and the axis range (m), or `None`
/// when the axis does not meet the ground.
pub fn true_flow(t: &FlowTruth) -> Option<([f64; 2], f64)> {
    let (range, _) = axis_range(&t.r, t.height_m)?;
    let v = t.r.transpose() * t.v_world;
    Some((
        [t.omega[0] + v[1] / range, t.omega[1] - v[0] / range],
        range,
    ))
}

/// The seeded sensor.
#[derive(Clone, Debug)]
pub struct FlowSensor {
    cfg: FlowConfig,
    rng: Rng,
    period_us: u64,
    next_us: u64,
    last_us: Option<u64>,
}

impl FlowSensor {
    /// A sensor from a validated configuration and a seed.
    pub fn new(cfg: FlowConfig, seed: u64) -> Result<Self, FieldError> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            rng: Rng::new(seed),
            period_us: (1e6 / cfg.rate_hz).round() as u64,
            next_us: 0,
            last_us: None,
        })
    }

    /// Its configuration.
    pub fn config(&self) -> &FlowConfig {
        &self.cfg
    }

    /// The noise stream (for a saved simulation state, as `SensorModel::rng`).
    pub fn rng(&self) -> &Rng {
        &self.rng
    }

    /// The schedule: the next due time (us) and the last sample's time (`None` before the
    /// first).
    pub fn schedule(&self) -> (u64, Option<u64>) {
        (self.next_us, self.last_us)
    }

    /// Restores a saved noise stream and schedule ([`Self::rng`], [`Self::schedule`]): the
    /// sensor continues bit-identically.
    pub fn restore(&mut self, rng: Rng, next_us: u64, last_us: Option<u64>) {
        self.rng = rng;
        self.next_us = next_us;
        self.last_us = last_us;
    }

    /// Samples at time `t_us` if a sample is due (the first at 0, then every period);
    /// otherwise `None`. The first sample's interval is one period.
    pub fn sample(&mut self, t_us: u64, truth: &FlowTruth) -> Option<FlowReading> {
        if t_us < self.next_us {
            return None;
        }
        let dt_us = match self.last_us {
            Some(l) => t_us.saturating_sub(l).max(1),
            None => self.period_us,
        };
        self.last_us = Some(t_us);
        self.next_us = t_us - (t_us % self.period_us) + self.period_us;
        Some(self.reading(t_us, dt_us.min(u32::MAX as u64) as u32, truth))
    }

    /// One reading over an interval `dt_us`, whatever the schedule.
    pub fn reading(&mut self, t_us: u64, dt_us: u32, truth: &FlowTruth) -> FlowReading {
        let c = self.cfg;
        let n_flow = [self.rng.normal(), self.rng.normal()];
        let n_range = self.rng.normal();
        let mut out = FlowReading {
            t_us,
            dt_us,
            flow_quality: 0,
            motion_x: 0,
            motion_y: 0,
            range_quality: 0,
            distance_mm: -1,
        };
        let Some((flow, range)) = true_flow(truth) else {
            return out;
        };
        let tilt = truth.r[(2, 2)].clamp(-1.0, 1.0).acos();
        let in_range = range >= c.range_min_m && range <= c.range_max_m;
        if in_range {
            let measured = (range + c.range_sigma_m * n_range).max(0.001);
            out.distance_mm = (measured * 1000.0).round() as i32;
            out.range_quality = 255;
        }
        let sees_ground = tilt + 0.5 * c.fov_deg.to_radians() < core::f64::consts::FRAC_PI_2;
        let fast = flow[0].hypot(flow[1]) > c.max_flow_rad_s;
        if !in_range || !sees_ground || fast {
            return out;
        }
        let q = if range <= c.quality_full_m || c.range_max_m <= c.quality_full_m {
            255.0
        } else {
            let s = (range - c.quality_full_m) / (c.range_max_m - c.quality_full_m);
            255.0 + s * (c.quality_at_max - 255.0)
        };
        out.flow_quality = q.round().clamp(1.0, 255.0) as u8;
        let dt = dt_us as f64 * 1e-6;
        let noisy = [
            flow[0] + c.flow_sigma_rad_s * n_flow[0],
            flow[1] + c.flow_sigma_rad_s * n_flow[1],
        ];
        [out.motion_x, out.motion_y] = flow_counts(noisy, dt, c.counts_per_deg);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use controller::so3::{rot_x, rot_y};

    fn level(v: Vec3, omega: Vec3, h: f64) -> FlowTruth {
        FlowTruth {
            r: Mat3::identity(),
            omega,
            v_world: v,
            height_m: h,
        }
    }

    #[test]
    fn translation_and_rotation_components() {
        // forward 1 m/s at 2 m: flow_y = -0.5 rad/s; left 1 m/s: flow_x = +0.5
        let (f, r) = true_flow(&level(Vec3::new(1.0, 0.0, 0.0), Vec3::zeros(), 2.0)).unwrap();
        assert_eq!((f, r), ([0.0, -0.5], 2.0));
        let (f, _) = true_flow(&level(Vec3::new(0.0, 1.0, 0.0), Vec3::zeros(), 2.0)).unwrap();
        assert_eq!(f, [0.5, 0.0]);
        let (f, _) = true_flow(&level(Vec3::zeros(), Vec3::new(0.2, -0.3, 0.9), 2.0)).unwrap();
        assert_eq!(f, [0.2, -0.3]);
        // 60 deg roll: range doubles
        let t = FlowTruth {
            r: rot_x(60f64.to_radians()),
            ..level(Vec3::zeros(), Vec3::zeros(), 1.0)
        };
        assert!((true_flow(&t).unwrap().1 - 2.0).abs() < 1e-12);
        // upside down: no ground
        let t = FlowTruth {
            r: rot_y(std::f64::consts::PI),
            ..t
        };
        assert!(true_flow(&t).is_none());
    }

    #[test]
    fn quantisation_quality_and_validity() {
        let mut s = FlowSensor::new(FlowConfig::ideal(), 1).unwrap();
        // 100 deg/s on y over 20 ms at 10.5 counts/deg = 21 counts
        let rate = 100f64.to_radians();
        let t = level(Vec3::new(-rate * 1.0, 0.0, 0.0), Vec3::zeros(), 1.0);
        let r = s.reading(0, 20_000, &t);
        assert_eq!((r.motion_x, r.motion_y), (0, 21));
        assert_eq!(
            (r.flow_quality, r.range_quality, r.distance_mm),
            (255, 255, 1000)
        );
        // quality falls with range
        let q5 = s.reading(0, 10_000, &level(Vec3::zeros(), Vec3::zeros(), 5.0));
        assert!(q5.flow_quality < 255 && q5.flow_quality > 60, "{q5:?}");
        let q8 = s.reading(0, 10_000, &level(Vec3::zeros(), Vec3::zeros(), 8.0));
        assert_eq!(q8.flow_quality, 60);
        // beyond max range / below min range: invalid
        for h in [8.5, 0.05] {
            let r = s.reading(0, 10_000, &level(Vec3::zeros(), Vec3::zeros(), h));
            assert_eq!((r.flow_quality, r.range_quality, r.distance_mm), (0, 0, -1));
        }
        // 75 deg tilt: the 42 deg field of view reaches the horizon, range still valid
        let t = FlowTruth {
            r: rot_x(75f64.to_radians()),
            ..level(Vec3::zeros(), Vec3::zeros(), 1.0)
        };
        let r = s.reading(0, 10_000, &t);
        assert_eq!(r.flow_quality, 0);
        assert_eq!(r.range_quality, 255);
        // too fast
        let r = s.reading(
            0,
            10_000,
            &level(Vec3::new(10.0, 0.0, 0.0), Vec3::zeros(), 1.0),
        );
        assert_eq!(r.flow_quality, 0);
    }

    #[test]
    fn a_restored_sensor_continues_bit_identically() {
        let t = level(Vec3::new(0.3, -0.2, 0.0), Vec3::zeros(), 1.0);
        let mut a = FlowSensor::new(FlowConfig::default(), 11).unwrap();
        for k in 0..7u64 {
            a.sample(k * 5000, &t);
        }
        let (next, last) = a.schedule();
        let mut b = FlowSensor::new(FlowConfig::default(), 99).unwrap();
        b.restore(
            Rng::from_state(a.rng().state(), a.rng().spare()),
            next,
            last,
        );
        for k in 7..40u64 {
            assert_eq!(a.sample(k * 5000, &t), b.sample(k * 5000, &t));
        }
    }

    #[test]
    fn schedule_noise_and_config_checks() {
        let mut s = FlowSensor::new(FlowConfig::default(), 7).unwrap();
        let t = level(Vec3::zeros(), Vec3::zeros(), 1.0);
        let mut n = 0;
        let mut sum2 = 0.0;
        for k in 0..100_000u64 {
            if let Some(r) = s.sample(k * 1000, &t) {
                n += 1;
                assert_eq!(r.dt_us, 10_000);
                let rate = r.motion_y as f64 / 10.5 / 0.01;
                sum2 += rate.to_radians().powi(2);
            }
        }
        assert_eq!(n, 10_000);
        let sigma = (sum2 / n as f64).sqrt();
        // 0.15 rad/s noise plus quantisation (step 0.166 rad/s, variance step^2 / 12)
        let want = (0.15f64.powi(2) + (1.0f64 / 10.5 / 0.01).to_radians().powi(2) / 12.0).sqrt();
        assert!((sigma - want).abs() < 0.01, "{sigma} vs {want}");
        let bad = FlowConfig {
            fov_deg: f64::NAN,
            ..FlowConfig::default()
        };
        assert_eq!(FlowSensor::new(bad, 0).unwrap_err().field, "fov_deg");
        let bad = FlowConfig {
            range_min_m: 0.5,
            range_max_m: 0.2,
            ..FlowConfig::default()
        };
        assert_eq!(bad.validate().unwrap_err().field, "range_max_m");
    }
}
