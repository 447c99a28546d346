//! Wind: a steady wind plus Dryden turbulence after MIL-F-8785C (MIL-HDBK-1797), at low
//! altitude, seeded. The air's velocity acts on the vehicle through the rotor-drag model,
//! on the air-relative velocity `v - w` (`dynamics::Disturbance::wind`): a vehicle without
//! drag feels no wind.
//!
//! Low altitude (below 1000 ft), `h` in feet, `W20` the wind speed at 20 ft (light 15 kt,
//! moderate 30 kt, severe 45 kt):
//! - `sigma_w = 0.1 W20`, `sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4`;
//! - `L_w = h`, `L_u = L_v = h / (0.177 + 0.000823 h)^1.2`;
//! - along the mean wind (`u`), `H_u(s) = sigma_u sqrt(2 L_u / V) / (1 + (L_u / V) s)`;
//!   across it (`v`) and vertically (`w`), `H(s) = sigma sqrt(L / V) (1 + sqrt(3) (L / V) s)
//!   / (1 + (L / V) s)^2`: unit white noise through these has the variance `sigma^2`.
//!
//! Choices (a hovering vehicle meets the field at the mean wind speed, so the frozen-field
//! assumption of the Dryden model holds only roughly): the airspeed `V` is the mean wind
//! speed, at least 1 m/s (as small-UAV simulators take it); the altitude is the vehicle's,
//! at least 10 ft (the scale lengths vanish on the ground); the filters advance by
//! Euler-Maruyama at the simulation step (its error is of order `dt V / L`).

use crate::rng::Rng;
use controller::so3::Vec3;
use libm::{cos, pow, sin, sqrt};

/// Knots to m/s.
const KT: f64 = 0.514_444;
/// Feet to metres.
const FT: f64 = 0.3048;
/// The lowest altitude the scale lengths are taken at (ft).
pub const MIN_ALTITUDE_FT: f64 = 10.0;
/// The lowest airspeed the filters are taken at (m/s).
pub const MIN_AIRSPEED: f64 = 1.0;

/// Turbulence intensity (MIL-F-8785C): the wind speed at 20 ft it stands for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Turbulence {
    /// None: the steady wind only.
    #[default]
    None,
    /// `W20` = 15 kt.
    Light,
    /// `W20` = 30 kt.
    Moderate,
    /// `W20` = 45 kt.
    Severe,
}

impl Turbulence {
    /// `W20` (m/s).
    pub fn w20(self) -> f64 {
        KT * match self {
            Turbulence::None => 0.0,
            Turbulence::Light => 15.0,
            Turbulence::Moderate => 30.0,
            Turbulence::Severe => 45.0,
        }
    }

    /// From its name (`none`, `light`, `moderate`, `severe`).
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "none" => Turbulence::None,
            "light" => Turbulence::Light,
            "moderate" => Turbulence::Moderate,
            "severe" => Turbulence::Severe,
            _ => return None,
        })
    }
}

/// The wind settings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WindConfig {
    /// Mean wind speed (m/s), in [0, 30].
    pub speed: f64,
    /// Where the wind blows toward, as a heading in the horizontal plane (rad, from +x
    /// toward +y, NWU).
    pub direction: f64,
    /// The turbulence on top of it.
    pub turbulence: Turbulence,
}

/// Why wind settings were refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindError(pub &'static str, pub f64);

impl core::fmt::Display for WindError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.1.is_nan() {
            write!(f, "wind {}: not understood", self.0)
        } else {
            write!(f, "wind {} = {} is out of its range", self.0, self.1)
        }
    }
}

impl WindConfig {
    /// Checks the speed (finite, in [0, 30] m/s) and the direction (finite).
    pub fn validate(&self) -> Result<(), WindError> {
        if !(self.speed.is_finite() && (0.0..=30.0).contains(&self.speed)) {
            return Err(WindError("speed (m/s, [0, 30])", self.speed));
        }
        if !self.direction.is_finite() {
            return Err(WindError("direction (rad, finite)", self.direction));
        }
        Ok(())
    }

    /// From the command-line forms: `speed` as `SPEED` or `SPEED,DIRECTION_DEG` (m/s, and
    /// the heading the wind blows toward, deg), and the turbulence's name; validated.
    pub fn parse(speed: &str, turbulence: &str) -> Result<Self, WindError> {
        let mut parts = speed.splitn(2, ',');
        let num = |s: Option<&str>, what| -> Result<f64, WindError> {
            match s.map(str::trim) {
                None => Ok(0.0),
                Some(t) => t.parse().map_err(|_| WindError(what, f64::NAN)),
            }
        };
        let c = WindConfig {
            speed: num(parts.next(), "speed (m/s, [0, 30])")?,
            direction: num(parts.next(), "direction (deg, finite)")?.to_radians(),
            turbulence: Turbulence::from_name(turbulence).ok_or(WindError(
                "turbulence (none, light, moderate or severe)",
                f64::NAN,
            ))?,
        };
        c.validate()?;
        Ok(c)
    }

    /// Whether it moves the air at all.
    pub fn is_calm(&self) -> bool {
        self.speed == 0.0 && self.turbulence == Turbulence::None
    }
}

/// Intensities and scale lengths at altitude `h_m` (m): `([sigma_u, sigma_v, sigma_w],
/// [L_u, L_v, L_w])` in m/s and m.
pub fn dryden_parameters(t: Turbulence, h_m: f64) -> ([f64; 3], [f64; 3]) {
    let h = (h_m / FT).max(MIN_ALTITUDE_FT);
    let k = 0.177 + 0.000823 * h;
    let sw = 0.1 * t.w20();
    let su = sw / pow(k, 0.4);
    let lu = h / pow(k, 1.2) * FT;
    ([su, su, sw], [lu, lu, h * FT])
}

/// The wind field a vehicle flies through: the steady wind and the Dryden filters' states.
#[derive(Clone, Debug, PartialEq)]
pub struct Wind {
    config: WindConfig,
    rng: Rng,
    /// `u`: one lag; `v`, `w`: two lags each.
    u: f64,
    v: [f64; 2],
    w: [f64; 2],
}

impl Wind {
    /// The field of `config` (validated), its turbulence drawn from `seed`.
    pub fn new(config: WindConfig, seed: u64) -> Self {
        Self {
            config,
            rng: Rng::new(seed),
            u: 0.0,
            v: [0.0; 2],
            w: [0.0; 2],
        }
    }

    /// The settings.
    pub fn config(&self) -> &WindConfig {
        &self.config
    }

    /// The air's velocity (m/s, world) after a step of `dt` at altitude `h_m`.
    pub fn step(&mut self, dt: f64, h_m: f64) -> Vec3 {
        let c = self.config;
        let along = Vec3::new(cos(c.direction), sin(c.direction), 0.0);
        let across = Vec3::new(-sin(c.direction), cos(c.direction), 0.0);
        let steady = along * c.speed;
        if c.turbulence == Turbulence::None || dt.is_nan() || dt <= 0.0 {
            return steady;
        }
        let ([su, sv, sw], [lu, lv, lw]) = dryden_parameters(c.turbulence, h_m);
        let speed = c.speed.max(MIN_AIRSPEED);
        let n = sqrt(1.0 / dt); // unit white noise over dt
                                // u: sigma sqrt(2 tau) / (1 + tau s), tau = L / V
        let tau = lu / speed;
        let xi = self.rng.normal() * n;
        self.u += dt * (-self.u + su * sqrt(2.0 * tau) * xi) / tau;
        let lateral = |x: &mut [f64; 2], sigma: f64, l: f64, rng: &mut Rng| {
            // sigma sqrt(tau) (1 + sqrt(3) tau s) / (1 + tau s)^2 as two lags: x0 then x1,
            // output sigma sqrt(tau) (x1 + sqrt(3) tau x1')
            let tau = l / speed;
            let xi = rng.normal() * n;
            let d0 = (-x[0] + xi) / tau;
            let d1 = (-x[1] + x[0]) / tau;
            x[0] += dt * d0;
            x[1] += dt * d1;
            sigma * sqrt(tau) * (x[1] + sqrt(3.0) * (x[0] - x[1]))
        };
        let gv = lateral(&mut self.v, sv, lv, &mut self.rng);
        let gw = lateral(&mut self.w, sw, lw, &mut self.rng);
        steady + along * self.u + across * gv + Vec3::new(0.0, 0.0, gw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dryden_parameters_are_the_low_altitude_formulas() {
        // at 50 ft, moderate: sigma_w = 0.1 * 30 kt, sigma_u = sigma_w / (0.177 + 0.04115)^0.4
        let (s, l) = dryden_parameters(Turbulence::Moderate, 50.0 * FT);
        let sw = 3.0 * KT;
        assert!((s[2] - sw).abs() < 1e-12);
        let k: f64 = 0.177 + 0.000823 * 50.0;
        assert!((s[0] - sw / k.powf(0.4)).abs() < 1e-12 && s[0] == s[1]);
        assert!((l[2] - 50.0 * FT).abs() < 1e-9);
        assert!((l[0] - 50.0 / k.powf(1.2) * FT).abs() < 1e-9);
        // the scale lengths are floored at 10 ft on the ground
        assert_eq!(
            dryden_parameters(Turbulence::Light, 0.0),
            dryden_parameters(Turbulence::Light, 10.0 * FT)
        );
        assert_eq!(dryden_parameters(Turbulence::None, 3.0).0, [0.0; 3]);
    }

    /// Over a long run the gusts have the Dryden variances and the mean wind is the steady
    /// one; the along-wind gust's correlation time is L_u / V.
    #[test]
    fn the_gusts_have_the_dryden_statistics() {
        let c = WindConfig {
            speed: 5.0,
            direction: 0.7,
            turbulence: Turbulence::Moderate,
        };
        let h = 0.6;
        let (sigma, l) = dryden_parameters(c.turbulence, h);
        let mut wind = Wind::new(c, 7);
        let dt = 0.005;
        let n = 4_000_000; // 20000 s, hundreds of correlation times
        let along = Vec3::new(c.direction.cos(), c.direction.sin(), 0.0);
        let across = Vec3::new(-c.direction.sin(), c.direction.cos(), 0.0);
        let (mut m, mut s2) = ([0.0; 3], [0.0; 3]);
        let mut lag = 0.0;
        let k_lag = (l[0] / 5.0 / dt) as usize; // one correlation time
        let mut hist = std::collections::VecDeque::new();
        for _ in 0..n {
            let w = wind.step(dt, h) - along * 5.0;
            let g = [w.dot(&along), w.dot(&across), w.z];
            for k in 0..3 {
                m[k] += g[k];
                s2[k] += g[k] * g[k];
            }
            hist.push_back(g[0]);
            if hist.len() > k_lag {
                lag += hist.pop_front().unwrap() * g[0];
            }
        }
        for k in 0..3 {
            let mean = m[k] / n as f64;
            let var = s2[k] / n as f64 - mean * mean;
            assert!(mean.abs() < 0.1 * sigma[k], "axis {k}: mean {mean}");
            assert!(
                (var.sqrt() / sigma[k] - 1.0).abs() < 0.1,
                "axis {k}: sigma {} vs {}",
                var.sqrt(),
                sigma[k]
            );
        }
        // the first-order u gust: correlation e^-1 after one time constant
        let var_u = s2[0] / n as f64;
        let rho = lag / (n - k_lag) as f64 / var_u;
        assert!(
            (rho - (-1.0f64).exp()).abs() < 0.1,
            "correlation after L/V: {rho}"
        );
    }

    #[test]
    fn calm_and_steady_winds_and_bad_settings() {
        let mut w = Wind::new(WindConfig::default(), 1);
        assert_eq!(w.step(0.01, 1.0), Vec3::zeros());
        let c = WindConfig {
            speed: 3.0,
            direction: core::f64::consts::FRAC_PI_2,
            turbulence: Turbulence::None,
        };
        let v = Wind::new(c, 1).step(0.01, 1.0);
        assert!((v - Vec3::new(0.0, 3.0, 0.0)).norm() < 1e-12);
        assert!(WindConfig { speed: 31.0, ..c }.validate().is_err());
        assert!(WindConfig {
            speed: f64::NAN,
            ..c
        }
        .validate()
        .is_err());
        assert!(WindConfig {
            direction: f64::INFINITY,
            ..c
        }
        .validate()
        .is_err());
        assert_eq!(
            Turbulence::from_name("moderate"),
            Some(Turbulence::Moderate)
        );
        let p = WindConfig::parse("5,90", "moderate").unwrap();
        assert!((p.direction - core::f64::consts::FRAC_PI_2).abs() < 1e-12 && p.speed == 5.0);
        assert_eq!(WindConfig::parse("4", "none").unwrap().direction, 0.0);
        for (s, t) in [
            ("x", "none"),
            ("50", "none"),
            ("5,y", "light"),
            ("5", "gale"),
        ] {
            assert!(WindConfig::parse(s, t).is_err(), "{s} {t}");
        }
        assert_eq!(Turbulence::from_name("gale"), None);
    }
}
