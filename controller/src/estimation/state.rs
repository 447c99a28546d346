//! The estimation block of the paper's fig. 2, in one place: what the FMU's estimator mode,
//! the flight binary, the rig's replay and tuner and `bicopter-estimate` all run.
//!
//! IMU samples go through the low-pass filters, TRIAD (eqs. 43-44) and the complementary
//! filter with bias (eq. 46), after the pre-arm calibration at rest
//! ([`super::calibration`]). A lidar range `h` along body z becomes the altitude
//! `z = e3^T R_hat h e3` (section 6.2.3), which corrects the vertical filter
//! ([`super::vertical`]); the filter predicts with the accelerometer at every IMU sample.
//! The result is the [`Measured`] state the control law takes, with `Omega = gyro - b_hat`.
//!
//! A lidar range is stored and used by the IMU samples that follow it, for at most
//! `lidar_hold_s`; within one instant the order matters, and the flight binary and the FMU
//! both feed the lidar first, then the IMU. No heap allocation.

use super::calibration::{Calibration, Calibrator, Refusal, CALIBRATOR_STATE_LEN};
use super::filter::{ConfigError, Estimate, Estimator, EstimatorConfig, EstimatorError, ImuSample};
use super::lidar::altitude;
use super::triad::TriadError;
use super::vertical::VerticalFilter;
use crate::control::Measured;
use crate::so3::{Mat3, Vec3};

/// Where the estimator is in its life.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// Accumulating the calibration window; the last refusal, if a window was refused.
    Calibrating(Option<Refusal>),
    /// Estimating (after an accepted calibration, or from the first TRIAD when disabled).
    Running,
}

/// Fig. 2's estimation block: low-pass, TRIAD, eq. (46) with bias, lidar tilt correction and
/// the vertical filter, behind the pre-arm calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateEstimator {
    config: EstimatorConfig,
    g: f64,
    attitude: Estimator,
    vertical: VerticalFilter,
    calibrator: Calibrator,
    phase: Phase,
    calibration: Option<Calibration>,
    last_gyro: Vec3,
    last_t: Option<f64>,
    lidar: Option<(f64, f64)>, // (time, range along body z)
    last: Option<Estimate>,
    last_triad_error: Option<TriadError>,
    linear_acc: Option<Vec3>,
}

/// Length of [`StateEstimator::state`].
pub const STATE_LEN: usize = Estimator::STATE_LEN + 4 + CALIBRATOR_STATE_LEN + 17;

impl StateEstimator {
    /// A validated estimator for gravity `g`.
    pub fn new(config: EstimatorConfig, g: f64) -> Result<Self, ConfigError> {
        config.validate()?;
        crate::field::row(&crate::params::Params::FIELDS, "g").check(g)?;
        Ok(Self {
            config,
            g,
            attitude: Estimator::new(config),
            vertical: VerticalFilter::new(config.vertical_omega, config.vertical_zeta),
            calibrator: Calibrator::default(),
            phase: if config.calibration.enabled {
                Phase::Calibrating(None)
            } else {
                Phase::Running
            },
            calibration: None,
            last_gyro: Vec3::zeros(),
            last_t: None,
            lidar: None,
            last: None,
            last_triad_error: None,
            linear_acc: None,
        })
    }

    /// The settings.
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The accepted calibration, once there is one.
    pub fn calibration(&self) -> Option<&Calibration> {
        self.calibration.as_ref()
    }

    /// Why the vehicle may not arm yet (`None`: the estimate is usable).
    pub fn not_ready(&self) -> Option<Refusal> {
        match self.phase {
            Phase::Calibrating(r) => Some(r.unwrap_or(Refusal::Calibrating)),
            Phase::Running if self.attitude.filter().is_none() => Some(Refusal::Calibrating),
            Phase::Running => None,
        }
    }

    /// Starts a new calibration window (e.g. the pilot asks for one on the ground).
    pub fn recalibrate(&mut self) {
        if self.config.calibration.enabled {
            self.phase = Phase::Calibrating(None);
            self.calibrator = Calibrator::default();
        }
    }

    /// A lidar range (m, along body z, already validated and offset-corrected) at `t`.
    pub fn lidar(&mut self, t: f64, h: f64) {
        if t.is_finite() && h.is_finite() && h >= 0.0 {
            self.lidar = Some((t, h));
        }
    }

    /// One IMU sample. During calibration it feeds the window (and returns the verdict when
    /// a window closes); afterwards it advances eq. (46) and the vertical filter.
    pub fn imu(
        &mut self,
        s: &ImuSample,
    ) -> Result<Option<Result<Calibration, Refusal>>, EstimatorError> {
        if let Some(t0) = self.last_t {
            let dt = s.t - t0;
            if !(dt.is_finite() && dt > 0.0) {
                return Err(EstimatorError::BadTimeStep { t: s.t, dt });
            }
        } else if !s.t.is_finite() {
            return Err(EstimatorError::BadTimeStep {
                t: s.t,
                dt: f64::NAN,
            });
        }
        if !s.gyro.iter().all(|x| x.is_finite()) {
            return Err(EstimatorError::NonFiniteGyro);
        }
        let dt = self.last_t.map_or(0.0, |t0| s.t - t0);
        let mut verdict = None;
        match self.phase {
            Phase::Calibrating(_) => {
                if let Some(v) = self.calibrator.add(&self.config.calibration, self.g, s) {
                    match v {
                        Ok(c) => {
                            self.attitude = Estimator::new(self.config);
                            self.attitude.initialise(c.r, c.gyro_bias, s.t);
                            // at rest the specific force is g: the excess is the
                            // accelerometer's vertical error, the same in hover
                            self.vertical.acc_bias = c.acc_mean.norm() - self.g;
                            self.calibration = Some(c);
                            self.phase = Phase::Running;
                        }
                        Err(r) => self.phase = Phase::Calibrating(Some(r)),
                    }
                    verdict = Some(v);
                }
            }
            Phase::Running => match self.attitude.update(&match self.linear_acc {
                // the attitude filter takes gravity's direction from the accelerometer:
                // remove the known linear acceleration first (R_hat^T a in the body)
                Some(a) => ImuSample {
                    acc: s.acc - self.r_hat().transpose() * a,
                    ..*s
                },
                None => *s,
            }) {
                Ok(e) => self.last = Some(e),
                Err(EstimatorError::NotInitialised(e)) => {
                    // no attitude yet: an error for a replay, a wait for the flight
                    self.last = None;
                    self.last_triad_error = Some(e);
                }
                Err(e) => return Err(e),
            },
        }
        self.last_t = Some(s.t);
        self.last_gyro = s.gyro;
        // the vertical channel: lidar altitude through the current attitude, accelerometer
        let r_hat = self.r_hat();
        let z_m = self.lidar.and_then(|(tl, h)| {
            (s.t - tl <= self.config.lidar_hold_s).then(|| altitude(&r_hat, h))
        });
        if s.acc.iter().all(|x| x.is_finite()) {
            self.vertical.update(&r_hat, &s.acc, self.g, z_m, dt);
        }
        Ok(verdict)
    }

    /// The vehicle's linear acceleration in the world (m/s^2), or `None` (the default:
    /// hover, the paper's laws). The position loop passes the change of its estimated
    /// velocity over the control period while the fix is fresh, else the reference's
    /// acceleration `a_d`; never the commanded `A / m - g e3`, with which the estimate
    /// would report the commanded tilt. The attitude filter (TRIAD and eq. 46)
    /// reads gravity's direction from the accelerometer, which in thrust-driven flight
    /// measures `R^T (a + g e3)`: without this, a sustained horizontal acceleration tilts the
    /// estimate toward the thrust axis and the vehicle over-tilts (docs/position-control.md,
    /// E7). The vertical filter and the position filter
    /// keep the raw specific force. Not part of [`Self::state`]: the caller sets it at every
    /// control step. A non-finite value clears it.
    pub fn set_linear_acceleration(&mut self, a: Option<Vec3>) {
        self.linear_acc = a.filter(|v| v.iter().all(|c| c.is_finite()));
    }

    /// The linear acceleration set by [`Self::set_linear_acceleration`] (a caller that saves
    /// the estimator's state saves this too).
    pub fn linear_acceleration(&self) -> Option<Vec3> {
        self.linear_acc
    }

    /// The attitude part of the last sample's estimate (`None` before the filter runs, or
    /// when that sample could not initialise it).
    pub fn last_estimate(&self) -> Option<Estimate> {
        self.last
    }

    /// Why the last sample could not initialise the attitude (see [`Self::last_estimate`]).
    pub fn last_triad_error(&self) -> Option<TriadError> {
        self.last_triad_error
    }

    /// The attitude estimate (identity before the filter has one).
    pub fn r_hat(&self) -> Mat3 {
        self.attitude.filter().map_or(Mat3::identity(), |f| f.r_hat)
    }

    /// The gyro-bias estimate (zero before the filter has one).
    pub fn b_hat(&self) -> Vec3 {
        self.attitude.filter().map_or(Vec3::zeros(), |f| f.b_hat)
    }

    /// The vertical filter.
    pub fn vertical(&self) -> &VerticalFilter {
        &self.vertical
    }

    /// The state the control law takes, once the attitude and the altitude are known.
    pub fn measured(&self) -> Option<Measured> {
        let f = self.attitude.filter()?;
        if self.not_ready().is_some() || !self.vertical.is_initialised() {
            return None;
        }
        Some(Measured {
            r: f.r_hat,
            omega: self.last_gyro - f.b_hat,
            z: self.vertical.z,
            v_z: self.vertical.v_z,
        })
    }

    /// The complete state as numbers (FMU state save); [`StateEstimator::set_state`]
    /// continues bit-identically: the same estimates and `measured()` from the next sample
    /// on (the last sample's `last_estimate()` and the calibration's `acc_mean` are not
    /// kept).
    pub fn state(&self) -> [f64; STATE_LEN] {
        let mut s = [0.0; STATE_LEN];
        let a = Estimator::STATE_LEN;
        s[..a].copy_from_slice(&self.attitude.state());
        s[a..a + 4].copy_from_slice(&self.vertical.state());
        let c = a + 4;
        s[c..c + CALIBRATOR_STATE_LEN].copy_from_slice(&self.calibrator.state());
        let mut k = c + CALIBRATOR_STATE_LEN;
        let (phase, refusal) = match self.phase {
            Phase::Running => (0.0, 0.0),
            Phase::Calibrating(r) => (1.0, r.map_or(0.0, |r| r.code() as f64)),
        };
        s[k] = phase;
        s[k + 1] = refusal;
        k += 2;
        s[k..k + 3].copy_from_slice(self.last_gyro.as_slice());
        k += 3;
        if let Some(t) = self.last_t {
            s[k] = 1.0;
            s[k + 1] = t;
        }
        k += 2;
        if let Some((t, h)) = self.lidar {
            s[k] = 1.0;
            s[k + 1] = t;
            s[k + 2] = h;
        }
        k += 3;
        if let Some(cal) = &self.calibration {
            s[k] = 1.0;
            s[k + 1..k + 4].copy_from_slice(cal.gyro_bias.as_slice());
            s[k + 4] = cal.mag_norm;
            s[k + 5] = cal.gyro_std;
            s[k + 6] = cal.samples as f64;
        }
        s
    }

    /// Checks numbers before [`StateEstimator::set_state`] accepts them (an FMU state
    /// deserialised from a file): every entry finite, every flag 0 or 1, counts whole and
    /// non-negative, `R_hat` a rotation (to 1e-6), `|b_hat|` at most 10 rad/s, the refusal
    /// code a known one.
    pub fn validate_state(s: &[f64; STATE_LEN]) -> Result<(), &'static str> {
        if s.iter().any(|x| !x.is_finite()) {
            return Err("estimator state: a value is not finite");
        }
        let flag = |x: f64| x == 0.0 || x == 1.0;
        let count = |x: f64| x >= 0.0 && libm::trunc(x) == x && x <= 1e9;
        // times: within about 30 years of simulated time
        let time = |x: f64| x.abs() <= 1e9;
        // the attitude estimator: 3 low-pass states of 4 (flag + vector), filter, time
        if !(0..3).all(|k| flag(s[4 * k])) || !flag(s[12]) || !flag(s[26]) || !count(s[25]) {
            return Err("estimator state: a flag of the attitude filter is not 0 or 1");
        }
        if s[25] > 1000.0 || !time(s[27]) {
            return Err("estimator state: projection count above 1000 or time out of range");
        }
        if s[12] == 1.0 {
            let r = Mat3::from_row_slice(&s[13..22]);
            let e = crate::so3::orthogonality_error(&r);
            if e.is_nan() || e > 1e-6 {
                return Err("estimator state: R_hat is not a rotation");
            }
            if Vec3::new(s[22], s[23], s[24]).norm() > 10.0 {
                return Err("estimator state: |b_hat| is above 10 rad/s");
            }
        }
        let a = Estimator::STATE_LEN;
        if !flag(s[a + 2]) {
            return Err("estimator state: the vertical filter's flag is not 0 or 1");
        }
        let c = a + 4;
        if !flag(s[c]) || !count(s[c + 2]) || !flag(s[c + 3]) || !time(s[c + 1]) {
            return Err("estimator state: a calibration window flag, count or time is malformed");
        }
        let k = c + CALIBRATOR_STATE_LEN;
        if !(flag(s[k]) && count(s[k + 1]) && s[k + 1] <= 7.0) {
            return Err("estimator state: the phase or refusal code is malformed");
        }
        if !flag(s[k + 5]) || !flag(s[k + 7]) || !flag(s[k + 10]) || !count(s[k + 16]) {
            return Err("estimator state: a flag is not 0 or 1");
        }
        if !time(s[k + 6]) || !time(s[k + 8]) {
            return Err("estimator state: a sample time is out of range");
        }
        Ok(())
    }

    /// Restores what [`StateEstimator::state`] returned (the configuration stays this one's).
    /// The refusal detail of a refused window is restored as its reason only.
    pub fn set_state(&mut self, s: &[f64; STATE_LEN]) {
        let a = Estimator::STATE_LEN;
        self.attitude
            .set_state(s[..a].try_into().expect("fixed length"));
        self.vertical
            .set_state(s[a..a + 4].try_into().expect("fixed length"));
        let c = a + 4;
        self.calibrator.set_state(
            s[c..c + CALIBRATOR_STATE_LEN]
                .try_into()
                .expect("fixed length"),
        );
        let mut k = c + CALIBRATOR_STATE_LEN;
        self.phase = if s[k] == 0.0 {
            Phase::Running
        } else {
            Phase::Calibrating(match s[k + 1] as u8 {
                2 => Some(Refusal::Moving {
                    gyro_std: f64::NAN,
                    acc_std: f64::NAN,
                }),
                3 => Some(Refusal::BiasOutOfRange { bias_dps: f64::NAN }),
                4 => Some(Refusal::AccNorm { norm: f64::NAN }),
                5 => Some(Refusal::MagAnomalous { norm: f64::NAN }),
                6 => Some(Refusal::Degenerate),
                7 => Some(Refusal::NonFinite),
                _ => None,
            })
        };
        k += 2;
        self.last_gyro = Vec3::new(s[k], s[k + 1], s[k + 2]);
        k += 3;
        self.last_t = (s[k] != 0.0).then_some(s[k + 1]);
        k += 2;
        self.lidar = (s[k] != 0.0).then_some((s[k + 1], s[k + 2]));
        k += 3;
        self.calibration = (s[k] != 0.0).then(|| Calibration {
            gyro_bias: Vec3::new(s[k + 1], s[k + 2], s[k + 3]),
            r: self.r_hat(),
            acc_mean: Vec3::zeros(),
            mag_norm: s[k + 4],
            gyro_std: s[k + 5],
            samples: s[k + 6] as u32,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, gyro: Vec3) -> ImuSample {
        ImuSample {
            t,
            acc: Vec3::new(0.0, 0.0, 9.8),
            gyro,
            mag: Vec3::new(0.4, 0.0, -0.1),
        }
    }

    #[test]
    fn calibrates_then_runs_and_removes_the_bias() {
        let b = Vec3::new(0.2, -0.4, 0.3); // about 11-23 dps
        let mut e = StateEstimator::new(EstimatorConfig::default(), 9.8).unwrap();
        assert!(e.measured().is_none());
        let mut verdict = None;
        for k in 0..1000 {
            let t = k as f64 * 0.005;
            e.lidar(t, 0.0);
            if let Some(v) = e.imu(&sample(t, b)).unwrap() {
                verdict = Some(v);
            }
        }
        let cal = verdict.unwrap().unwrap();
        assert!((cal.gyro_bias - b).norm() < 1e-12);
        let m = e.measured().unwrap();
        assert!(m.omega.norm() < 1e-9, "{}", m.omega);
        assert!((m.r - Mat3::identity()).norm() < 1e-9);
        assert!(m.z.abs() < 1e-9);
    }

    #[test]
    fn without_calibration_the_bias_stays_in_the_rate() {
        let b = Vec3::new(0.2, -0.4, 0.3);
        let mut cfg = EstimatorConfig::default();
        cfg.calibration.enabled = false;
        let mut e = StateEstimator::new(cfg, 9.8).unwrap();
        for k in 0..100 {
            let t = k as f64 * 0.005;
            e.lidar(t, 0.0);
            e.imu(&sample(t, b)).unwrap();
        }
        assert!((e.measured().unwrap().omega - b).norm() < 0.05);
    }

    #[test]
    fn state_round_trips_bit_identically() {
        let mut a = StateEstimator::new(EstimatorConfig::default(), 9.8).unwrap();
        for k in 0..300 {
            let t = k as f64 * 0.005;
            a.lidar(t, 0.1);
            a.imu(&sample(t, Vec3::new(0.01, 0.02, -0.01))).unwrap();
        }
        let mut b = StateEstimator::new(EstimatorConfig::default(), 9.8).unwrap();
        b.set_state(&a.state());
        for k in 300..900 {
            let t = k as f64 * 0.005;
            let s = sample(t, Vec3::new(0.01, 0.02, -0.01 + 0.001 * t));
            a.lidar(t, 0.1 + t * 0.01);
            b.lidar(t, 0.1 + t * 0.01);
            a.imu(&s).unwrap();
            b.imu(&s).unwrap();
        }
        assert_eq!(a.state(), b.state());
        assert_eq!(a.measured(), b.measured());
    }

    #[test]
    fn saved_states_validate_and_corrupted_ones_do_not() {
        let mut a = StateEstimator::new(EstimatorConfig::default(), 9.8).unwrap();
        StateEstimator::validate_state(&a.state()).unwrap();
        for k in 0..600 {
            let t = k as f64 * 0.005;
            a.lidar(t, 0.2);
            a.imu(&sample(t, Vec3::new(0.01, 0.0, 0.0))).unwrap();
        }
        let good = a.state();
        StateEstimator::validate_state(&good).unwrap();
        let mut bad = good;
        bad[13] = 1e18; // R_hat[1,1]
        assert!(StateEstimator::validate_state(&bad).is_err());
        let mut bad = good;
        bad[40] = f64::NAN;
        assert!(StateEstimator::validate_state(&bad).is_err());
        let mut bad = good;
        bad[12] = 0.5;
        assert!(StateEstimator::validate_state(&bad).is_err());
    }

    #[test]
    fn bad_configuration_is_refused_with_the_field() {
        let e = StateEstimator::new(
            EstimatorConfig {
                vertical_omega: -4.0,
                ..Default::default()
            },
            9.8,
        )
        .unwrap_err();
        assert_eq!(e.field, "vertical_omega");
    }
}
