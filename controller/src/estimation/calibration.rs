//! Pre-arm calibration at rest: the gyro bias is averaged and the attitude initialised by
//! TRIAD (eqs. 43-44) from the averaged vectors before the vehicle may arm.
//!
//! Why on the ground: in flight the specific force of a thrust-driven vehicle points along
//! body z whatever its tilt, so eq. (46)'s bias estimate cannot see a gyro bias there. A
//! real LSM9DS1's zero-rate level is up to +/-30 dps at turn-on (datasheet, table 3), which
//! left uncorrected tilts the vehicle by `|b| / (2 k_p)` to first order, and more in flight.
//!
//! A window of `duration_s` of samples is accumulated. At its end the window is accepted
//! only if the vehicle was still (gyro and accelerometer standard deviations below their
//! limits), the gyro mean lies inside the datasheet range, the accelerometer norm is `g`
//! within a tolerance, and the magnetic field strength is plausible for the Earth's.
//! Otherwise the window is refused with the first failing reason and a new one starts, so a
//! vehicle that was moved calibrates once it is set down.

use super::filter::{ConfigError, ImuSample};
use super::triad::triad;
use crate::field::{Field, FieldError, Range};
use crate::math::sqrt;
use crate::so3::{Mat3, Vec3};
use core::fmt;

/// Calibration settings (ranges are checked by [`CalibrationConfig::validate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct CalibrationConfig {
    /// Calibrate before arming. Off: the filter starts from the first TRIAD with zero bias
    /// (the behaviour of eq. 46 alone).
    pub enabled: bool,
    /// Window length (s), in [0.2, 60].
    pub duration_s: f64,
    /// Stillness: largest standard deviation of any gyro axis over the window (rad/s), in (0, 1].
    pub max_gyro_std: f64,
    /// Stillness: largest standard deviation of any accelerometer axis (m/s^2), in (0, 5].
    pub max_acc_std: f64,
    /// Largest gyro bias accepted per axis (dps), in (0, 100]. LSM9DS1 zero-rate level: +/-30 dps.
    pub max_bias_dps: f64,
    /// Largest `| |acc| - g |` (m/s^2), in (0, 5].
    pub acc_norm_tol: f64,
    /// Plausible magnetic field strength (gauss): `[min, max]`, within [0.05, 2].
    /// The Earth's field is 0.25-0.65 gauss.
    pub mag_range: [f64; 2],
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            duration_s: 2.0,
            max_gyro_std: 0.03,
            max_acc_std: 0.2,
            max_bias_dps: 30.0,
            acc_norm_tol: 0.5,
            mag_range: [0.2, 0.8],
        }
    }
}

impl CalibrationConfig {
    /// The schema: name as in files, range, unit and meaning, in
    /// [`CalibrationConfig::values`] order.
    #[rustfmt::skip]
    pub const FIELDS: [Field; 7] = [
        Field::closed("calibration.duration_s", 0.2, 60.0, "s", "Length of the window at rest"),
        Field::above("calibration.max_gyro_std", 0.0, 1.0, "rad/s", "Stillness: largest standard deviation of a gyro axis over the window"),
        Field::above("calibration.max_acc_std", 0.0, 5.0, "m/s2", "Stillness: largest standard deviation of an accelerometer axis"),
        Field::above("calibration.max_bias_dps", 0.0, 100.0, "deg/s", "Largest gyro bias accepted per axis (LSM9DS1 zero-rate level: +/-30 dps)"),
        Field::above("calibration.acc_norm_tol", 0.0, 5.0, "m/s2", "Largest | |acc| - g |"),
        Field::closed("calibration.mag_range[1]", 0.05, 2.0, "gauss", "Plausible magnetic field strength, lowest (the Earth's: 0.25-0.65)"),
        Field::closed("calibration.mag_range[2]", 0.05, 2.0, "gauss", "Plausible magnetic field strength, highest, above the lowest"),
    ];

    /// The values in [`CalibrationConfig::FIELDS`] order.
    pub fn values(&self) -> [f64; 7] {
        let c = self;
        [
            c.duration_s,
            c.max_gyro_std,
            c.max_acc_std,
            c.max_bias_dps,
            c.acc_norm_tol,
            c.mag_range[0],
            c.mag_range[1],
        ]
    }

    /// Checks every field against [`CalibrationConfig::FIELDS`], and the field strength's
    /// range; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::field::check_all(&Self::FIELDS, &self.values())?;
        FieldError::check(
            self.mag_range[1] > self.mag_range[0],
            "calibration.mag_range[2]",
            self.mag_range[1],
            Range::Rule("must be above mag_range[1]"),
        )
    }
}

/// Why a calibration window was refused (and so why arming is refused).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Refusal {
    /// Still calibrating: the window is not complete yet.
    Calibrating,
    /// The vehicle moved: a gyro or accelerometer standard deviation (the largest axis,
    /// rad/s or m/s^2) was above its limit.
    Moving {
        /// Largest gyro axis standard deviation (rad/s).
        gyro_std: f64,
        /// Largest accelerometer axis standard deviation (m/s^2).
        acc_std: f64,
    },
    /// The gyro bias is outside the datasheet range (largest axis, dps).
    BiasOutOfRange {
        /// The largest axis of the mean rate (dps).
        bias_dps: f64,
    },
    /// The accelerometer norm is not `g` (its value, m/s^2).
    AccNorm {
        /// Mean specific-force norm (m/s^2).
        norm: f64,
    },
    /// The magnetic field strength is implausible (gauss).
    MagAnomalous {
        /// Mean field norm (gauss).
        norm: f64,
    },
    /// The averaged vectors defeat TRIAD (parallel or zero).
    Degenerate,
    /// A sample was not finite.
    NonFinite,
}

impl Refusal {
    /// A small code for logs and the board link: 1 calibrating, 2 moving, 3 bias, 4 acc
    /// norm, 5 magnetic field, 6 degenerate, 7 non-finite.
    pub fn code(&self) -> u8 {
        match self {
            Refusal::Calibrating => 1,
            Refusal::Moving { .. } => 2,
            Refusal::BiasOutOfRange { .. } => 3,
            Refusal::AccNorm { .. } => 4,
            Refusal::MagAnomalous { .. } => 5,
            Refusal::Degenerate => 6,
            Refusal::NonFinite => 7,
        }
    }

    /// The reason's name for a code of [`Refusal::code`].
    pub fn name_of(code: u8) -> &'static str {
        match code {
            0 => "calibrated",
            1 => "calibrating",
            2 => "moved during calibration",
            3 => "gyro bias outside the datasheet range",
            4 => "accelerometer norm is not g",
            5 => "magnetic field anomalous",
            6 => "degenerate vectors",
            7 => "non-finite sample",
            _ => "unknown",
        }
    }
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Refusal::Calibrating => f.write_str("calibrating (keep the vehicle still)"),
            Refusal::Moving { gyro_std, acc_std } => write!(
                f,
                "moved during calibration (gyro std {gyro_std:.4} rad/s, acc std {acc_std:.3} m/s^2)"
            ),
            Refusal::BiasOutOfRange { bias_dps } => write!(
                f,
                "gyro bias {bias_dps:.1} dps outside the datasheet range"
            ),
            Refusal::AccNorm { norm } => {
                write!(f, "accelerometer norm {norm:.3} m/s^2 is not g")
            }
            Refusal::MagAnomalous { norm } => {
                write!(f, "magnetic field {norm:.3} gauss is anomalous")
            }
            Refusal::Degenerate => f.write_str("accelerometer and magnetometer are parallel or zero"),
            Refusal::NonFinite => f.write_str("a sample was not finite"),
        }
    }
}

/// What an accepted window found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// Mean gyro rate: the bias (rad/s).
    pub gyro_bias: Vec3,
    /// Attitude by TRIAD from the mean accelerometer and magnetometer vectors.
    pub r: Mat3,
    /// Mean specific force (m/s^2).
    pub acc_mean: Vec3,
    /// Mean field norm (gauss).
    pub mag_norm: f64,
    /// Largest gyro axis standard deviation (rad/s).
    pub gyro_std: f64,
    /// Samples in the window.
    pub samples: u32,
}

/// The running window: sums and sums of squares (`f64`, no allocation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibrator {
    start: Option<f64>,
    n: u32,
    sum_g: Vec3,
    sq_g: Vec3,
    sum_a: Vec3,
    sq_a: Vec3,
    sum_m: Vec3,
    bad: bool,
}

impl Default for Calibrator {
    fn default() -> Self {
        Self {
            start: None,
            n: 0,
            sum_g: Vec3::zeros(),
            sq_g: Vec3::zeros(),
            sum_a: Vec3::zeros(),
            sq_a: Vec3::zeros(),
            sum_m: Vec3::zeros(),
            bad: false,
        }
    }
}

/// Length of [`Calibrator::state`].
pub const CALIBRATOR_STATE_LEN: usize = 19;

impl Calibrator {
    /// Adds a sample; at the end of the window returns the verdict and starts a new one.
    pub fn add(
        &mut self,
        cfg: &CalibrationConfig,
        g: f64,
        s: &ImuSample,
    ) -> Option<Result<Calibration, Refusal>> {
        let start = *self.start.get_or_insert(s.t);
        let finite = s
            .acc
            .iter()
            .chain(s.gyro.iter())
            .chain(s.mag.iter())
            .all(|x| x.is_finite());
        if finite {
            self.n += 1;
            self.sum_g += s.gyro;
            self.sq_g += s.gyro.component_mul(&s.gyro);
            self.sum_a += s.acc;
            self.sq_a += s.acc.component_mul(&s.acc);
            self.sum_m += s.mag;
        } else {
            self.bad = true;
        }
        if s.t - start < cfg.duration_s || self.n < 2 {
            return None;
        }
        let verdict = self.verdict(cfg, g);
        *self = Self::default();
        Some(verdict)
    }

    fn verdict(&self, cfg: &CalibrationConfig, g: f64) -> Result<Calibration, Refusal> {
        if self.bad {
            return Err(Refusal::NonFinite);
        }
        let n = self.n as f64;
        let std = |sum: Vec3, sq: Vec3| {
            let mean = sum / n;
            let var = sq / n - mean.component_mul(&mean);
            var.iter().map(|v| sqrt(v.max(0.0))).fold(0.0, f64::max)
        };
        let (gyro_std, acc_std) = (std(self.sum_g, self.sq_g), std(self.sum_a, self.sq_a));
        if gyro_std > cfg.max_gyro_std || acc_std > cfg.max_acc_std {
            return Err(Refusal::Moving { gyro_std, acc_std });
        }
        let bias = self.sum_g / n;
        let bias_dps = bias.amax().to_degrees();
        if bias_dps > cfg.max_bias_dps {
            return Err(Refusal::BiasOutOfRange { bias_dps });
        }
        let acc = self.sum_a / n;
        if (acc.norm() - g).abs() > cfg.acc_norm_tol {
            return Err(Refusal::AccNorm { norm: acc.norm() });
        }
        let mag = self.sum_m / n;
        let mag_norm = mag.norm();
        if !(mag_norm >= cfg.mag_range[0] && mag_norm <= cfg.mag_range[1]) {
            return Err(Refusal::MagAnomalous { norm: mag_norm });
        }
        let r = triad(&acc, &mag).map_err(|_| Refusal::Degenerate)?;
        Ok(Calibration {
            gyro_bias: bias,
            r,
            acc_mean: acc,
            mag_norm,
            gyro_std,
            samples: self.n,
        })
    }

    /// The window's state as numbers (FMU state save).
    pub fn state(&self) -> [f64; CALIBRATOR_STATE_LEN] {
        let mut s = [0.0; CALIBRATOR_STATE_LEN];
        if let Some(t) = self.start {
            s[0] = 1.0;
            s[1] = t;
        }
        s[2] = self.n as f64;
        s[3] = self.bad as u8 as f64;
        for (k, v) in [self.sum_g, self.sq_g, self.sum_a, self.sq_a, self.sum_m]
            .iter()
            .enumerate()
        {
            s[4 + 3 * k..7 + 3 * k].copy_from_slice(v.as_slice());
        }
        s
    }

    /// Restores [`Calibrator::state`].
    pub fn set_state(&mut self, s: &[f64; CALIBRATOR_STATE_LEN]) {
        self.start = (s[0] != 0.0).then_some(s[1]);
        self.n = s[2] as u32;
        self.bad = s[3] != 0.0;
        let v = |k: usize| Vec3::new(s[4 + 3 * k], s[5 + 3 * k], s[6 + 3 * k]);
        self.sum_g = v(0);
        self.sq_g = v(1);
        self.sum_a = v(2);
        self.sq_a = v(3);
        self.sum_m = v(4);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still(t: f64, gyro: Vec3) -> ImuSample {
        ImuSample {
            t,
            acc: Vec3::new(0.0, 0.0, 9.8),
            gyro,
            mag: Vec3::new(0.4, 0.0, -0.1),
        }
    }

    fn run(c: &mut Calibrator, f: impl Fn(f64) -> ImuSample) -> Result<Calibration, Refusal> {
        let cfg = CalibrationConfig::default();
        for k in 0..10_000 {
            if let Some(v) = c.add(&cfg, 9.8, &f(k as f64 * 0.005)) {
                return v;
            }
        }
        panic!("window never closed");
    }

    #[test]
    fn a_still_window_gives_the_bias_and_level_attitude() {
        let b = Vec3::new(0.3, -0.2, 0.1);
        let cal = run(&mut Calibrator::default(), |t| still(t, b)).unwrap();
        assert!((cal.gyro_bias - b).norm() < 1e-12);
        assert!((cal.r - Mat3::identity()).norm() < 1e-12);
        assert_eq!(cal.samples, 401);
    }

    #[test]
    fn each_refusal_reason() {
        let moving = run(&mut Calibrator::default(), |t| {
            still(t, Vec3::new(0.2 * (6.0 * t).sin(), 0.0, 0.0))
        });
        assert!(matches!(moving, Err(Refusal::Moving { .. })), "{moving:?}");
        let bias = run(&mut Calibrator::default(), |t| {
            still(t, Vec3::new(40f64.to_radians(), 0.0, 0.0))
        });
        assert!(matches!(bias, Err(Refusal::BiasOutOfRange { .. })));
        let acc = run(&mut Calibrator::default(), |t| ImuSample {
            acc: Vec3::new(0.0, 0.0, 8.0),
            ..still(t, Vec3::zeros())
        });
        assert!(matches!(acc, Err(Refusal::AccNorm { .. })));
        let mag = run(&mut Calibrator::default(), |t| ImuSample {
            mag: Vec3::new(2.0, 0.0, 0.0),
            ..still(t, Vec3::zeros())
        });
        assert!(matches!(mag, Err(Refusal::MagAnomalous { .. })));
        let nan = run(&mut Calibrator::default(), |t| {
            still(
                t,
                Vec3::new(if t > 0.5 && t < 0.51 { f64::NAN } else { 0.0 }, 0.0, 0.0),
            )
        });
        assert_eq!(nan, Err(Refusal::NonFinite));
    }

    #[test]
    fn bad_settings_are_named() {
        let e = CalibrationConfig {
            duration_s: f64::NAN,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "calibration.duration_s");
    }
}
