//! Physical parameters, gains and limits, with the paper's values as defaults
//! (section 6 and docs/conventions.md), validated with an error that names the bad field.
//!
//! Field names in files are the paper's (`J`, `k_R`, `k_Omega`, ...). With the `std`
//! feature, [`Params::from_toml_str`] and [`Params::from_json_str`] parse a configuration;
//! a missing field keeps its default, an unknown field is an error.

use crate::field::Field;
use core::f64::consts::PI;

/// Everything the model, the controllers and the allocator need.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct Params {
    /// Mass `m` (kg). Paper: 4.7.
    pub m: f64,
    /// Gravity `g` (m/s^2). Paper: 9.8.
    pub g: f64,
    /// Principal inertia `J = diag(J_x, J_y, J_z)` (kg m^2). Paper: (0.366, 0.171, 0.391).
    #[cfg_attr(feature = "serde", serde(rename = "J"))]
    pub inertia: [f64; 3],
    /// Lateral arm `l_m` (m): rotors at `y = +/- l_m`. Paper: 0.2539.
    pub l_m: f64,
    /// Vertical arm `l_p` (m): rotors at `z = l_p` above the centre of mass. Paper: 0.1483.
    pub l_p: f64,
    /// Attitude gain `k_R` (diagonal). Paper: (6, 7, 6).
    #[cfg_attr(feature = "serde", serde(rename = "k_R"))]
    pub k_r: [f64; 3],
    /// Angular-rate gain `k_Omega` (diagonal). Paper: (2.5, 2, 2.5).
    #[cfg_attr(feature = "serde", serde(rename = "k_Omega"))]
    pub k_omega: [f64; 3],
    /// Altitude gain `k_z` (1/s^2). Paper: 2.5.
    pub k_z: f64,
    /// Vertical-velocity gain `k_v` (1/s). Paper: 1.9.
    pub k_v: f64,
    /// Minimum thrust per rotor (N).
    pub f_min: f64,
    /// Maximum thrust per rotor (N). Paper: 3.5 kgf = 34.3 N.
    pub f_max: f64,
    /// Tilt limit `|beta| <= beta_max` (rad), below pi/2. The paper only requires
    /// `|beta| < 90 deg`; 80 deg is this project's default.
    pub beta_max: f64,
    /// Propeller thrust coefficient `c_t` (N/rpm^2). Paper: 1.39e-6.
    pub c_t: f64,
    /// Propeller drag coefficient `c_d` (N m/rpm^2). Paper: 6.567e-8.
    pub c_d: f64,
    /// Control-loop rate (Hz). Paper: 50.
    pub control_rate_hz: f64,
    /// The altitude law (eq. 33) divides by `e3^T R e3`; below this value the thrust axis
    /// is treated as not pointing up and the altitude controller reports a fault.
    pub min_cos_tilt: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self::PAPER
    }
}

/// A parameter that fails validation: the crate's [`crate::FieldError`] (its range a rule
/// in words).
pub type ParamError = crate::FieldError;

/// `Ok` if `ok`, else the [`ParamError`] naming `field`, its `value` and the `requirement`
/// (the validation helper of every parameter set of this crate).
pub(crate) fn check(
    ok: bool,
    field: &'static str,
    value: f64,
    requirement: &'static str,
) -> Result<(), ParamError> {
    crate::FieldError::check(ok, field, value, crate::field::Range::Rule(requirement))
}

impl Params {
    /// The paper's parameters (section 6; docs/conventions.md).
    pub const PAPER: Params = Params {
        m: 4.7,
        g: 9.8,
        inertia: [0.366, 0.171, 0.391],
        l_m: 0.2539,
        l_p: 0.1483,
        k_r: [6.0, 7.0, 6.0],
        k_omega: [2.5, 2.0, 2.5],
        k_z: 2.5,
        k_v: 1.9,
        f_min: 0.0,
        f_max: 3.5 * 9.8,
        beta_max: 80.0 * PI / 180.0,
        c_t: 1.39e-6,
        c_d: 6.567e-8,
        control_rate_hz: 50.0,
        min_cos_tilt: 0.05,
    };

    /// The schema: every field's name as in files, range, unit and meaning, in
    /// [`Params::values`] order.
    #[rustfmt::skip]
    pub const FIELDS: [Field; 22] = [
        Field::above("m", 0.0, 100.0, "kg", "Mass (paper: 4.7 kg)"),
        Field::above("g", 0.0, 100.0, "m/s2", "Gravity (paper: 9.8)"),
        Field::above("J[1]", 0.0, 100.0, "kg.m2", "Principal inertia J = diag(J_x, J_y, J_z) (paper: 0.366, 0.171, 0.391)"),
        Field::above("J[2]", 0.0, 100.0, "kg.m2", "Principal inertia J = diag(J_x, J_y, J_z) (paper: 0.366, 0.171, 0.391)"),
        Field::above("J[3]", 0.0, 100.0, "kg.m2", "Principal inertia J = diag(J_x, J_y, J_z) (paper: 0.366, 0.171, 0.391)"),
        Field::above("l_m", 0.0, 2.0, "m", "Lateral rotor arm: rotors at y = +/- l_m (paper: 0.2539 m)"),
        Field::above("l_p", 0.0, 2.0, "m", "Vertical rotor arm: rotors l_p above the centre of mass (paper: 0.1483 m)"),
        Field::above("k_R[1]", 0.0, 1000.0, "", "Attitude gain k_R, diagonal (paper: 6, 7, 6)"),
        Field::above("k_R[2]", 0.0, 1000.0, "", "Attitude gain k_R, diagonal (paper: 6, 7, 6)"),
        Field::above("k_R[3]", 0.0, 1000.0, "", "Attitude gain k_R, diagonal (paper: 6, 7, 6)"),
        Field::above("k_Omega[1]", 0.0, 1000.0, "", "Angular-rate gain k_Omega, diagonal (paper: 2.5, 2, 2.5)"),
        Field::above("k_Omega[2]", 0.0, 1000.0, "", "Angular-rate gain k_Omega, diagonal (paper: 2.5, 2, 2.5)"),
        Field::above("k_Omega[3]", 0.0, 1000.0, "", "Angular-rate gain k_Omega, diagonal (paper: 2.5, 2, 2.5)"),
        Field::above("k_z", 0.0, 1000.0, "1/s2", "Altitude gain of eq. 33 (paper: 2.5)"),
        Field::above("k_v", 0.0, 1000.0, "1/s", "Vertical-velocity gain of eq. 33 (paper: 1.9)"),
        Field::closed("f_min", 0.0, 1000.0, "N", "Minimum thrust per rotor; 2 f_min < m g"),
        Field::above("f_max", 0.0, 1000.0, "N", "Maximum thrust per rotor, above f_min; 2 f_max > m g (paper: 3.5 kgf = 34.3 N)"),
        Field::open("beta_max", 0.0, PI / 2.0, "rad", "Tilt limit |beta| <= beta_max (the paper asks |beta| < 90 deg; default 80 deg)"),
        Field::closed("c_t", 1e-9, 1e-3, "N/rpm^2", "Propeller thrust coefficient (paper: 1.39e-6)"),
        Field::closed("c_d", 1e-12, 1e-3, "N.m/rpm^2", "Propeller drag coefficient (paper: 6.567e-8)"),
        Field::closed("control_rate_hz", 1.0, 10_000.0, "Hz", "Control-loop rate (paper: 50)"),
        Field::open("min_cos_tilt", 0.0, 1.0, "", "Below this e3^T R e3 the altitude law (eq. 33) is undefined and F_z = 0"),
    ];

    /// The values in [`Params::FIELDS`] order.
    pub fn values(&self) -> [f64; 22] {
        let (j, r, w) = (self.inertia, self.k_r, self.k_omega);
        [
            self.m,
            self.g,
            j[0],
            j[1],
            j[2],
            self.l_m,
            self.l_p,
            r[0],
            r[1],
            r[2],
            w[0],
            w[1],
            w[2],
            self.k_z,
            self.k_v,
            self.f_min,
            self.f_max,
            self.beta_max,
            self.c_t,
            self.c_d,
            self.control_rate_hz,
            self.min_cos_tilt,
        ]
    }

    /// The parameters of `x`, in [`Params::FIELDS`] order (unchecked).
    pub fn from_values(x: [f64; 22]) -> Self {
        Self {
            m: x[0],
            g: x[1],
            inertia: [x[2], x[3], x[4]],
            l_m: x[5],
            l_p: x[6],
            k_r: [x[7], x[8], x[9]],
            k_omega: [x[10], x[11], x[12]],
            k_z: x[13],
            k_v: x[14],
            f_min: x[15],
            f_max: x[16],
            beta_max: x[17],
            c_t: x[18],
            c_d: x[19],
            control_rate_hz: x[20],
            min_cos_tilt: x[21],
        }
    }

    /// Checks every field against [`Params::FIELDS`], then the thrust limits against the
    /// weight; the first violation is returned, named as in files.
    pub fn validate(&self) -> Result<(), ParamError> {
        crate::field::check_all(&Self::FIELDS, &self.values())?;
        check(
            self.f_max > self.f_min,
            "f_max",
            self.f_max,
            "must be greater than f_min",
        )?;
        check(
            2.0 * self.f_max > self.m * self.g,
            "f_max",
            self.f_max,
            "must let two rotors lift the vehicle (2 f_max > m g)",
        )?;
        check(
            2.0 * self.f_min < self.m * self.g,
            "f_min",
            self.f_min,
            "must let the vehicle descend (2 f_min < m g)",
        )
    }

    /// The control period `1 / control_rate_hz` (s).
    pub fn control_period(&self) -> f64 {
        1.0 / self.control_rate_hz
    }
}

#[cfg(feature = "std")]
mod config {
    use super::{ParamError, Params};
    use std::fmt;

    /// Why a configuration could not be turned into valid [`Params`].
    #[derive(Debug)]
    pub enum ConfigError {
        /// The TOML text does not parse or has an unknown / mistyped field.
        Toml(toml::de::Error),
        /// The JSON text does not parse or has an unknown / mistyped field.
        Json(serde_json::Error),
        /// It parsed, but a value is out of range.
        Invalid(ParamError),
    }

    impl fmt::Display for ConfigError {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            match self {
                ConfigError::Toml(e) => write!(f, "TOML: {e}"),
                ConfigError::Json(e) => write!(f, "JSON: {e}"),
                ConfigError::Invalid(e) => e.fmt(f),
            }
        }
    }

    impl std::error::Error for ConfigError {}

    impl Params {
        /// Parses TOML (missing fields keep the paper's defaults) and validates.
        pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
            let p: Params = toml::from_str(text).map_err(ConfigError::Toml)?;
            p.validate().map_err(ConfigError::Invalid)?;
            Ok(p)
        }

        /// Parses JSON (missing fields keep the paper's defaults) and validates.
        pub fn from_json_str(text: &str) -> Result<Self, ConfigError> {
            let p: Params = serde_json::from_str(text).map_err(ConfigError::Json)?;
            p.validate().map_err(ConfigError::Invalid)?;
            Ok(p)
        }

        /// The parameters as TOML, with the paper's field names.
        pub fn to_toml_string(&self) -> String {
            toml::to_string(self).expect("Params always serialises")
        }
    }
}

#[cfg(feature = "std")]
pub use config::ConfigError;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_defaults_validate() {
        Params::PAPER.validate().unwrap();
        assert!((Params::PAPER.f_max - 34.3).abs() < 1e-12);
    }

    #[test]
    fn the_values_are_the_tables_rows_and_come_back() {
        let p = Params::PAPER;
        assert_eq!(Params::from_values(p.values()), p);
        let mut x = p.values();
        x[20] = 0.5;
        let e = Params::from_values(x).validate().unwrap_err();
        assert_eq!(e.field, Params::FIELDS[20].name);
        assert_eq!(e.field, "control_rate_hz");
    }

    #[test]
    fn bad_field_is_named() {
        let mut p = Params::PAPER;
        p.inertia[1] = -0.1;
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "J[2]");
        let mut p = Params::PAPER;
        p.f_max = 20.0; // 2 * 20 < 4.7 * 9.8
        assert_eq!(p.validate().unwrap_err().field, "f_max");
        let mut p = Params::PAPER;
        p.beta_max = 2.0;
        assert_eq!(p.validate().unwrap_err().field, "beta_max");
        let mut p = Params::PAPER;
        p.k_omega[2] = f64::NAN;
        assert_eq!(p.validate().unwrap_err().field, "k_Omega[3]");
    }

    #[cfg(feature = "std")]
    #[test]
    fn toml_and_json_round_trip_with_paper_names() {
        let text = Params::PAPER.to_toml_string();
        assert!(text.contains("k_Omega") && text.contains("J = "));
        assert_eq!(Params::from_toml_str(&text).unwrap(), Params::PAPER);
        let p = Params::from_toml_str("m = 5.0\nk_R = [1.0, 2.0, 3.0]\n").unwrap();
        assert_eq!(p.m, 5.0);
        assert_eq!(p.k_r, [1.0, 2.0, 3.0]);
        assert_eq!(p.l_m, Params::PAPER.l_m);
        let p = Params::from_json_str(r#"{"k_z": 3.0}"#).unwrap();
        assert_eq!(p.k_z, 3.0);
    }

    #[cfg(feature = "std")]
    #[test]
    fn config_errors_name_the_problem() {
        let e = Params::from_toml_str("mass = 5.0").unwrap_err().to_string();
        assert!(e.contains("mass"), "{e}");
        let e = Params::from_toml_str("l_m = -1.0").unwrap_err().to_string();
        assert!(e.contains("l_m"), "{e}");
        let e = Params::from_json_str(r#"{"J": [1, 2]}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("JSON"), "{e}");
    }
}
