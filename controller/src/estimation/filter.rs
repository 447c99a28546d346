//! Mahony's passive complementary filter with online gyro-bias estimation (eqs. 45-46),
//! and the estimator pipeline of section 6.2.2: low-pass, TRIAD, filter.
//!
//! Eq. (46), the exact exponential update used here:
//! `R_hat = R_hat_p exp{[(Omega - b_hat)^ + k_p (R_hat_p^T R_1 - R_1^T R_hat_p)] dt}`,
//! `b_hat = b_hat_p - k_b (R_hat_p^T R_1 - R_1^T R_hat_p)^vee dt`.
//!
//! Note on timing: eq. (46) compares the *previous* estimate `R_hat_p` with the *current*
//! primary estimate `R_1`, so at equilibrium `R_hat_p = R_1(t_k)`: the estimate leads the
//! truth by one sample, an error of `|Omega| dt` (2.2e-2 rad at 1 Hz, +/-20 deg, 100 Hz).
//! The low-pass filters' lag on `R_1` partly cancels it. [`Discretisation::PredictCorrect`]
//! propagates with the gyro first and then compares (a Lie-Trotter split of the same
//! eq. 45), which removes the lead; [`Discretisation::Paper`] (eq. 46 as written) is the
//! default.
//!
//! Note on the gain: `(R~ - R~^T)^vee` is twice Mahony's `vex(P_a(R~))`, so for a small
//! error angle the correction rate is `2 k_p`, and the attitude loop's crossover is
//! `f = k_p / pi` rather than the `k_p / (2 pi)` the paper quotes (with `k_p = 1.6 pi`, 1.6 Hz
//! instead of 0.8 Hz). The code follows eq. (46) as written.

use super::lowpass::LowPass3;
use super::triad::{triad, TriadError};
use crate::field::{Field, FieldError};
use crate::so3::{exp, hat, project, vee_antisym, Mat3, Vec3};
use core::fmt;

/// Filter gains `k_p` (rad/s) and `k_b` of eq. (45).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FilterGains {
    /// Attitude gain `k_p`. Paper: 1.6 pi.
    pub k_p: f64,
    /// Bias gain `k_b`. Paper: 0.05.
    pub k_b: f64,
}

impl FilterGains {
    /// The paper's gains (section 6.2.1): `k_p = 1.6 pi`, `k_b = 0.05`; the default. The
    /// gains tuned for flight are the flight configuration's (`drone/flight.toml`), which the
    /// simulators' realistic defaults and the tests read.
    pub const PAPER: FilterGains = FilterGains {
        k_p: 1.6 * core::f64::consts::PI,
        k_b: 0.05,
    };
}

impl Default for FilterGains {
    fn default() -> Self {
        Self::PAPER
    }
}

/// How eq. (45) is discretised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Discretisation {
    /// Eq. (46) as written: innovation from the previous estimate and the current `R_1`.
    #[default]
    Paper,
    /// Propagate with the gyro over `dt`, then correct with the innovation of the
    /// propagated estimate against the current `R_1`.
    PredictCorrect,
}

/// The passive complementary filter state: `R_hat` and `b_hat`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComplementaryFilter {
    /// Gains.
    pub gains: FilterGains,
    /// Discretisation of eq. (45).
    pub discretisation: Discretisation,
    /// Attitude estimate `R_hat` (body to inertial).
    pub r_hat: Mat3,
    /// Gyro-bias estimate `b_hat` (rad/s).
    pub b_hat: Vec3,
    steps_since_projection: u32,
}

impl ComplementaryFilter {
    /// A filter starting at `r_hat` with zero bias.
    pub fn new(gains: FilterGains, r_hat: Mat3) -> Self {
        Self {
            gains,
            discretisation: Discretisation::Paper,
            r_hat,
            b_hat: Vec3::zeros(),
            steps_since_projection: 0,
        }
    }

    /// One step of eq. (46) with gyro reading `gyro`, primary estimate `r_1` and period `dt`.
    pub fn update(&mut self, gyro: &Vec3, r_1: &Mat3, dt: f64) {
        match self.discretisation {
            Discretisation::Paper => {
                let innovation = vee_antisym(&(self.r_hat.transpose() * r_1)); // (R~ - R~^T)^vee
                let w = gyro - self.b_hat + innovation * self.gains.k_p;
                self.r_hat *= exp(&(w * dt));
                self.b_hat -= innovation * (self.gains.k_b * dt);
            }
            Discretisation::PredictCorrect => {
                let predicted = self.r_hat * exp(&((gyro - self.b_hat) * dt));
                let innovation = vee_antisym(&(predicted.transpose() * r_1));
                self.r_hat = predicted * exp(&(innovation * (self.gains.k_p * dt)));
                self.b_hat -= innovation * (self.gains.k_b * dt);
            }
        }
        // exp keeps R_hat on SO(3); re-project now and then against accumulated rounding
        self.steps_since_projection += 1;
        if self.steps_since_projection >= 1000 {
            self.r_hat = project(&self.r_hat);
            self.steps_since_projection = 0;
        }
    }

    /// Gyro-only propagation (no primary estimate available this sample).
    pub fn predict(&mut self, gyro: &Vec3, dt: f64) {
        self.r_hat *= exp(&((gyro - self.b_hat) * dt));
    }

    /// `R_hat_dot` of eq. (45) (for tests and analysis).
    pub fn derivative(&self, gyro: &Vec3, r_1: &Mat3) -> (Mat3, Vec3) {
        let rt = self.r_hat.transpose() * r_1;
        let skew = rt - rt.transpose();
        (
            self.r_hat * (hat(&(gyro - self.b_hat)) + skew * self.gains.k_p),
            -vee_antisym(&rt) * self.gains.k_b,
        )
    }
}

/// One IMU sample: time stamp (s), specific force (m/s^2), angular rate (rad/s),
/// magnetic field (any unit, body axes after calibration).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuSample {
    /// Time stamp (s); strictly increasing.
    pub t: f64,
    /// Specific force (m/s^2).
    pub acc: Vec3,
    /// Angular rate (rad/s).
    pub gyro: Vec3,
    /// Magnetic field.
    pub mag: Vec3,
}

/// Largest complementary-filter gain `k_p` (rad/s); it must be positive.
pub const K_P_MAX: f64 = 1000.0;
/// Largest bias gain `k_b`; it may be 0 (no bias estimate).
pub const K_B_MAX: f64 = 100.0;

/// The estimator's settings, validated once by [`EstimatorConfig::validate`]: the filter
/// gains (the only home of `k_p` and `k_b`), the low-pass cut-offs (`None` = no low-pass),
/// the discretisation of eq. (45), the vertical filter and the pre-arm calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default)
)]
pub struct EstimatorConfig {
    /// `k_p` (rad/s), in (0, 1000]. Paper: 1.6 pi.
    pub k_p: f64,
    /// `k_b`, in [0, 100]. Paper: 0.05.
    pub k_b: f64,
    /// Accelerometer low-pass cut-off (Hz), in (0, 10000].
    pub acc_cutoff_hz: Option<f64>,
    /// Gyroscope low-pass cut-off (Hz), in (0, 10000].
    pub gyro_cutoff_hz: Option<f64>,
    /// Magnetometer low-pass cut-off (Hz), in (0, 10000].
    pub mag_cutoff_hz: Option<f64>,
    /// Discretisation of eq. (45) (default: eq. 46 as written).
    pub discretisation: Discretisation,
    /// Vertical filter crossover `w` (rad/s), in (0, 50].
    pub vertical_omega: f64,
    /// Vertical filter damping `zeta`, in [0.1, 5].
    pub vertical_zeta: f64,
    /// A lidar altitude corrects the vertical filter for this long after it arrived (s),
    /// in (0, 1]; after that the filter predicts from the accelerometer alone.
    pub lidar_hold_s: f64,
    /// Pre-arm calibration at rest.
    pub calibration: super::calibration::CalibrationConfig,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        let g = FilterGains::default();
        Self {
            k_p: g.k_p,
            k_b: g.k_b,
            acc_cutoff_hz: Some(10.0),
            gyro_cutoff_hz: Some(40.0),
            mag_cutoff_hz: Some(10.0),
            discretisation: Discretisation::Paper,
            vertical_omega: 4.0,
            vertical_zeta: 1.0,
            lidar_hold_s: 0.1,
            calibration: super::calibration::CalibrationConfig::default(),
        }
    }
}

/// A configuration value outside its documented range: the crate's [`FieldError`].
pub type ConfigError = FieldError;

impl EstimatorConfig {
    /// No low-pass filtering, the given gains.
    pub fn unfiltered(gains: FilterGains) -> Self {
        Self {
            k_p: gains.k_p,
            k_b: gains.k_b,
            acc_cutoff_hz: None,
            gyro_cutoff_hz: None,
            mag_cutoff_hz: None,
            ..Default::default()
        }
    }

    /// The schema: name as in files, range, unit and meaning of every number, in
    /// [`EstimatorConfig::values`] order (a cut-off only when set).
    #[rustfmt::skip]
    pub const FIELDS: [Field; 8] = [
        Field::above("k_p", 0.0, K_P_MAX, "rad/s", "Complementary-filter attitude gain of eq. 46 (paper: 1.6 pi)"),
        Field::closed("k_b", 0.0, K_B_MAX, "", "Complementary-filter bias gain of eq. 46; 0: no bias estimate (paper: 0.05)"),
        Field::above("acc_cutoff_hz", 0.0, 10_000.0, "Hz", "Accelerometer low-pass cut-off (absent: none)"),
        Field::above("gyro_cutoff_hz", 0.0, 10_000.0, "Hz", "Gyroscope low-pass cut-off (absent: none)"),
        Field::above("mag_cutoff_hz", 0.0, 10_000.0, "Hz", "Magnetometer low-pass cut-off (absent: none)"),
        Field::above("vertical_omega", 0.0, 50.0, "rad/s", "Vertical filter crossover"),
        // the bias state (k3 = 0.1 w^3) needs k1 k2 > k3, i.e. zeta > 0.05
        Field::closed("vertical_zeta", 0.1, 5.0, "", "Vertical filter damping"),
        Field::above("lidar_hold_s", 0.0, 1.0, "s", "A lidar altitude corrects the vertical filter this long after it arrived"),
    ];

    /// The values in [`EstimatorConfig::FIELDS`] order; an absent cut-off is `None`.
    pub fn values(&self) -> [Option<f64>; 8] {
        [
            Some(self.k_p),
            Some(self.k_b),
            self.acc_cutoff_hz,
            self.gyro_cutoff_hz,
            self.mag_cutoff_hz,
            Some(self.vertical_omega),
            Some(self.vertical_zeta),
            Some(self.lidar_hold_s),
        ]
    }

    /// Checks every field against [`EstimatorConfig::FIELDS`] and the calibration's; the
    /// error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (f, v) in Self::FIELDS.iter().zip(self.values()) {
            if let Some(v) = v {
                f.check(v)?;
            }
        }
        self.calibration.validate()
    }

    fn filter(&self, r_hat: Mat3) -> ComplementaryFilter {
        let mut f = ComplementaryFilter::new(self.gains(), r_hat);
        f.discretisation = self.discretisation;
        f
    }

    /// The filter gains.
    pub fn gains(&self) -> FilterGains {
        FilterGains {
            k_p: self.k_p,
            k_b: self.k_b,
        }
    }
}

/// What the estimator knows after a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Time stamp of the sample (s).
    pub t: f64,
    /// Attitude estimate `R_hat`.
    pub r_hat: Mat3,
    /// Gyro-bias estimate `b_hat` (rad/s).
    pub b_hat: Vec3,
    /// The TRIAD estimate of this sample, if the vectors allowed one.
    pub r_1: Option<Mat3>,
}

impl Default for Estimate {
    fn default() -> Self {
        Self {
            t: 0.0,
            r_hat: Mat3::identity(),
            b_hat: Vec3::zeros(),
            r_1: None,
        }
    }
}

/// A sample the estimator cannot use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EstimatorError {
    /// Time did not advance (`dt <= 0`) or is not finite.
    BadTimeStep {
        /// The offending time stamp.
        t: f64,
        /// Its difference from the previous one.
        dt: f64,
    },
    /// A gyro component is not finite.
    NonFiniteGyro,
    /// No attitude yet and TRIAD failed on this sample.
    NotInitialised(TriadError),
    /// The configuration is out of its documented range.
    Config(ConfigError),
}

impl fmt::Display for EstimatorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EstimatorError::BadTimeStep { t, dt } => {
                write!(
                    f,
                    "sample at t = {t} s: time step {dt} s is not positive and finite"
                )
            }
            EstimatorError::NonFiniteGyro => f.write_str("gyro reading is not finite"),
            EstimatorError::NotInitialised(e) => write!(f, "cannot initialise the attitude: {e}"),
            EstimatorError::Config(e) => write!(f, "estimator configuration: {e}"),
        }
    }
}

impl core::error::Error for EstimatorError {}

/// The estimator of section 6.2.2: low-pass each vector, TRIAD, complementary filter.
/// Initialises from the first usable TRIAD estimate (`R_hat = R_1`, `b_hat = 0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimator {
    config: EstimatorConfig,
    lp_acc: LowPass3,
    lp_gyro: LowPass3,
    lp_mag: LowPass3,
    filter: Option<ComplementaryFilter>,
    t_last: Option<f64>,
}

impl Estimator {
    /// A fresh estimator.
    pub fn new(config: EstimatorConfig) -> Self {
        Self {
            config,
            lp_acc: LowPass3::new(config.acc_cutoff_hz),
            lp_gyro: LowPass3::new(config.gyro_cutoff_hz),
            lp_mag: LowPass3::new(config.mag_cutoff_hz),
            filter: None,
            t_last: None,
        }
    }

    /// The settings.
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// The filter, once initialised.
    pub fn filter(&self) -> Option<&ComplementaryFilter> {
        self.filter.as_ref()
    }

    /// Length of [`Estimator::state`].
    pub const STATE_LEN: usize = 30;

    /// The complete internal state as numbers (for FMU state serialisation); restoring
    /// it with [`Estimator::set_state`] continues bit-identically.
    pub fn state(&self) -> [f64; Self::STATE_LEN] {
        let mut s = [0.0; Self::STATE_LEN];
        s[0..4].copy_from_slice(&self.lp_acc.state());
        s[4..8].copy_from_slice(&self.lp_gyro.state());
        s[8..12].copy_from_slice(&self.lp_mag.state());
        if let Some(f) = &self.filter {
            s[12] = 1.0;
            for i in 0..3 {
                for j in 0..3 {
                    s[13 + 3 * i + j] = f.r_hat[(i, j)];
                }
            }
            s[22..25].copy_from_slice(f.b_hat.as_slice());
            s[25] = f.steps_since_projection as f64;
        }
        if let Some(t) = self.t_last {
            s[26] = 1.0;
            s[27] = t;
        }
        s
    }

    /// Restores a state from [`Estimator::state`] (the configuration stays this one's).
    pub fn set_state(&mut self, s: &[f64; Self::STATE_LEN]) {
        let four = |a: usize| [s[a], s[a + 1], s[a + 2], s[a + 3]];
        self.lp_acc.set_state(&four(0));
        self.lp_gyro.set_state(&four(4));
        self.lp_mag.set_state(&four(8));
        self.filter = (s[12] != 0.0).then(|| {
            let mut f = self.config.filter(Mat3::from_row_slice(&s[13..22]));
            f.b_hat = Vec3::new(s[22], s[23], s[24]);
            f.steps_since_projection = s[25] as u32;
            f
        });
        self.t_last = (s[26] != 0.0).then_some(s[27]);
    }

    /// Forgets everything; the next sample initialises again from TRIAD.
    pub fn reset(&mut self) {
        *self = Self::new(self.config);
    }

    /// Starts from a known attitude and bias (e.g. a previous run).
    pub fn initialise(&mut self, r_hat: Mat3, b_hat: Vec3, t: f64) {
        let mut f = self.config.filter(r_hat);
        f.b_hat = b_hat;
        self.filter = Some(f);
        self.t_last = Some(t);
    }

    /// Processes one sample. A sample whose vectors defeat TRIAD is used for gyro-only
    /// propagation (`r_1 = None` in the estimate); before initialisation it is an error.
    pub fn update(&mut self, s: &ImuSample) -> Result<Estimate, EstimatorError> {
        let dt = match self.t_last {
            Some(t0) => {
                let dt = s.t - t0;
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(EstimatorError::BadTimeStep { t: s.t, dt });
                }
                dt
            }
            None => {
                if !s.t.is_finite() {
                    return Err(EstimatorError::BadTimeStep {
                        t: s.t,
                        dt: f64::NAN,
                    });
                }
                0.0
            }
        };
        if !s.gyro.iter().all(|x| x.is_finite()) {
            return Err(EstimatorError::NonFiniteGyro);
        }
        let (acc, mag) = if s.acc.iter().chain(s.mag.iter()).all(|x| x.is_finite()) {
            (
                self.lp_acc.update(&s.acc, dt),
                self.lp_mag.update(&s.mag, dt),
            )
        } else {
            (s.acc, s.mag) // TRIAD will report NonFinite; keep the filters clean
        };
        let gyro = self.lp_gyro.update(&s.gyro, dt);
        let r_1 = triad(&acc, &mag);
        match (&mut self.filter, r_1) {
            (None, Ok(r1)) => {
                self.filter = Some(self.config.filter(r1));
            }
            (None, Err(e)) => {
                // a rejected first sample must not seed the low-pass states
                self.lp_acc.reset();
                self.lp_gyro.reset();
                self.lp_mag.reset();
                return Err(EstimatorError::NotInitialised(e));
            }
            (Some(f), Ok(r1)) => f.update(&gyro, &r1, dt),
            (Some(f), Err(_)) => f.predict(&gyro, dt),
        }
        self.t_last = Some(s.t);
        let f = self.filter.as_ref().expect("initialised above");
        Ok(Estimate {
            t: s.t,
            r_hat: f.r_hat,
            b_hat: f.b_hat,
            r_1: r_1.ok(),
        })
    }
}

/// Offline replay of a log (the rig's `filter`, `tune` and `report`, `bicopter-estimate`):
/// a fresh [`super::state::StateEstimator`], the same block the flight binary runs, with its
/// pre-arm calibration off (a gimbal log moves from its first sample), writes one estimate
/// per sample into `out` (which must be at least as long). Allocation-free; the gimbal rig's
/// tuner calls this thousands of times. Returns the number of samples processed, or the
/// index and error of the first unusable sample (index 0 for a configuration error).
pub fn replay(
    config: &EstimatorConfig,
    samples: &[ImuSample],
    out: &mut [Estimate],
) -> Result<usize, (usize, EstimatorError)> {
    let n = samples.len().min(out.len());
    let mut i = 0;
    replay_with(config, &samples[..n], |k, e| {
        out[k] = *e;
        i = k + 1;
    })?;
    Ok(i)
}

/// Offline replay that hands each estimate to `f` instead of storing it (no buffer).
pub fn replay_with(
    config: &EstimatorConfig,
    samples: &[ImuSample],
    mut f: impl FnMut(usize, &Estimate),
) -> Result<(), (usize, EstimatorError)> {
    let mut cfg = *config;
    cfg.calibration.enabled = false;
    // g only scales the vertical channel, which a replay without lidar does not use
    let mut est =
        super::state::StateEstimator::new(cfg, 9.8).map_err(|e| (0, EstimatorError::Config(e)))?;
    for (i, s) in samples.iter().enumerate() {
        est.imu(s).map_err(|e| (i, e))?;
        let e = est.last_estimate().ok_or_else(|| {
            let why = est.last_triad_error().unwrap_or(TriadError::NonFinite);
            (i, EstimatorError::NotInitialised(why))
        })?;
        f(i, &e);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::so3::{log, Euler};

    #[test]
    fn eq46_step_is_the_exponential_of_eq45() {
        // Over a small dt the update matches the continuous-time derivative (45).
        let mut f = ComplementaryFilter::new(
            FilterGains::default(),
            Euler::new(0.1, -0.2, 0.3).to_rotation(),
        );
        f.b_hat = Vec3::new(0.01, 0.0, -0.02);
        let r1 = Euler::new(0.12, -0.18, 0.33).to_rotation();
        let gyro = Vec3::new(0.2, -0.1, 0.4);
        let (rdot, bdot) = f.derivative(&gyro, &r1);
        let (r0, b0) = (f.r_hat, f.b_hat);
        let dt = 1e-6;
        f.update(&gyro, &r1, dt);
        assert!(((f.r_hat - r0) / dt - rdot).norm() < 1e-4);
        assert!(((f.b_hat - b0) / dt - bdot).norm() < 1e-12);
    }

    #[test]
    fn bad_samples_are_errors() {
        let mut e = Estimator::new(EstimatorConfig::unfiltered(FilterGains::default()));
        let s = ImuSample {
            t: 0.0,
            acc: Vec3::new(0.0, 0.0, 9.8),
            gyro: Vec3::zeros(),
            mag: Vec3::new(0.4, 0.0, -0.1),
        };
        assert!(e
            .update(&ImuSample {
                acc: Vec3::zeros(),
                ..s
            })
            .is_err());
        e.update(&s).unwrap();
        assert!(matches!(
            e.update(&s),
            Err(EstimatorError::BadTimeStep { .. })
        ));
        let est = e
            .update(&ImuSample {
                t: 0.01,
                acc: Vec3::zeros(),
                ..s
            })
            .unwrap();
        assert!(est.r_1.is_none());
        assert!(log(&est.r_hat).norm() < 1e-12);
    }
}
