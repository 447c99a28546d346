//! Position control on SE(3): the paper's future work (section 6.2.5), after Lee, Leok &
//! McClamroch (2010) with the flat feed-forward of Mellinger & Kumar (2011). Equation
//! numbers (P10)-(P15) are those of `docs/position-control.md`, where the derivation and
//! the stability argument are.
//!
//! The law replaces the altitude law (eq. 33) and feeds the attitude law (eq. 27):
//! 1. a desired force `A = theta m (a_d - k_x e_x - k_v e_v - k_i int e_x + g e3)` (P10), less the
//!    body-x force the reference's own pitch torque makes, `F_x = tau_2 / l_p` (eq. 12,
//!    P11); the horizontal part of `e_x` it acts on is at most `xy_error_max` long (P10c,
//!    [`limited_xy`]), so a vehicle far off comes back at a bounded speed;
//! 2. tilt and thrust limits on `A` (P12);
//! 3. `b3_d = A / |A|` and the heading give `R_d` (P2); `Omega_d`, `Omega_d_dot` come from
//!    the reference's flat outputs in closed form (P4)-(P6);
//! 4. the thrust along the body axis `F_z = A . R e3` (P13) replaces eq. (33);
//! 5. the integral grows only while nothing saturates and the velocity error is within a
//!    band, and is clamped (P14);
//! 6. [`Failsafe`]: when the position source is lost, a level descent to a landing (P15);
//! 7. [`HoverThrustEstimator`]: the hover thrust as a ratio `theta` of the model's weight,
//!    which scales `A` (P16); a demand the thrust cap cuts is a shortfall.

use crate::altitude::AltitudeReference;
use crate::attitude::AttitudeReference;
use crate::control::{allocate, attitude_torque, AttitudeLaw, ControlOutput, Faults, Measured};
use crate::field::Field;
use crate::flat::{attitude_of, rotation_from_axis, FlatError, FlatOutput};
use crate::math::{abs, clamp, sqrt, tan};
use crate::params::{check, ParamError, Params};
use crate::reference::Desired;
use crate::so3::{body_to_euler_rates, Euler, Mat3, Vec3};
use core::f64::consts::PI;
use core::fmt;

/// Gains and limits of the position law.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct PositionGains {
    /// Position gain `k_x` per world axis (1/s^2).
    pub k_x: [f64; 3],
    /// Velocity gain `k_v` per world axis (1/s).
    pub k_v: [f64; 3],
    /// Integral gain `k_i` per world axis (1/s^3); 0 disables the integral.
    pub k_i: [f64; 3],
    /// Largest integral acceleration `|k_i int e_x|` per axis (m/s^2), the anti-windup clamp.
    pub i_max: f64,
    /// The integral only grows on an axis whose velocity error is within this band (m/s):
    /// near a steady state, whatever the position error, but not during a transient (a step),
    /// which would wind it up.
    pub i_zone: f64,
    /// Largest tilt of the desired thrust axis from vertical (rad).
    pub tilt_max: f64,
    /// Smallest vertical force, as a fraction of the weight `m g` (no commanded free fall).
    pub min_thrust_to_weight: f64,
    /// Largest total thrust `|A|`, as a multiple of the weight; at most `2 f_max / (m g)`
    /// less a margin for the roll torque.
    pub max_thrust_to_weight: f64,
    /// Subtract the reference's body-x force `F_x = tau_2 / l_p` (eq. 12) from the desired
    /// force, (P11).
    pub fx_feedforward: bool,
    /// Rotor-drag coefficients `D = diag(d_x, d_y, d_z)` (1/s, mass-normalised, body axes)
    /// of the drag force `-m R D R^T v`, fed forward on the reference velocity (P10b,
    /// Faessler et al. 2018). Zero (the paper's vehicle has no drag) disables it.
    pub drag: [f64; 3],
    /// Estimate the hover thrust online and scale the desired force by it (P16); off, the
    /// law takes the model's mass as exact and only the integral trims a mass error.
    pub hover_estimator: bool,
    /// Process noise `q` of the hover-thrust ratio (1/sqrt(s)): how fast it may change.
    pub hover_noise: f64,
    /// Measurement noise `r` of the vertical acceleration over one period (m/s^2).
    pub hover_acc_noise: f64,
    /// Largest horizontal position error the law acts on (m, P10c): a longer one is scaled
    /// down to this length, so a vehicle far from its reference (blown off by a gust,
    /// released away from it) comes back at about `k_x xy_error_max / k_v` instead of at
    /// full tilt and through the reference. At least `g tan(tilt_max) / k_x` on each
    /// horizontal axis, so that the bounded error still reaches the tilt limit. Zero: no
    /// limit.
    pub xy_error_max: f64,
}

impl Default for PositionGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl PositionGains {
    /// This project's defaults: horizontal `omega_n = 2 rad/s`, `zeta = 0.75`; vertical the
    /// paper's altitude gains (`k_z = 2.5`, `k_v = 1.9`); a slow integral; 25 deg of tilt.
    pub const DEFAULT: PositionGains = PositionGains {
        k_x: [4.0, 4.0, 2.5],
        k_v: [3.0, 3.0, 1.9],
        k_i: [0.4, 0.4, 0.4],
        i_max: 2.0,
        i_zone: 0.1,
        tilt_max: 25.0 * PI / 180.0,
        min_thrust_to_weight: 0.3,
        max_thrust_to_weight: 1.3,
        fx_feedforward: true,
        drag: [0.0; 3],
        hover_estimator: true,
        hover_noise: 0.005,
        hover_acc_noise: 0.5,
        xy_error_max: 1.5,
    };

    /// The schema: name as in files, range, unit and meaning of every number, in
    /// [`PositionGains::values`] order (`fx_feedforward` and `hover_estimator` are
    /// switches).
    #[rustfmt::skip]
    pub const FIELDS: [Field; 20] = [
        Field::closed("k_x[1]", 1e-3, 100.0, "1/s2", "Position gain per world axis (P10)"),
        Field::closed("k_x[2]", 1e-3, 100.0, "1/s2", "Position gain per world axis (P10)"),
        Field::closed("k_x[3]", 1e-3, 100.0, "1/s2", "Position gain per world axis (P10)"),
        Field::closed("k_v[1]", 1e-3, 100.0, "1/s", "Velocity gain of the position law per world axis (P10); the altitude law's is the vehicle's k_v"),
        Field::closed("k_v[2]", 1e-3, 100.0, "1/s", "Velocity gain of the position law per world axis (P10); the altitude law's is the vehicle's k_v"),
        Field::closed("k_v[3]", 1e-3, 100.0, "1/s", "Velocity gain of the position law per world axis (P10); the altitude law's is the vehicle's k_v"),
        Field::closed("k_i[1]", 0.0, 100.0, "1/s3", "Position integral gain per world axis, below k_x k_v (P14); 0: no integral"),
        Field::closed("k_i[2]", 0.0, 100.0, "1/s3", "Position integral gain per world axis, below k_x k_v (P14); 0: no integral"),
        Field::closed("k_i[3]", 0.0, 100.0, "1/s3", "Position integral gain per world axis, below k_x k_v (P14); 0: no integral"),
        Field::closed("i_max", 0.0, 5.0, "m/s2", "Anti-windup clamp |k_i int e_x| <= i_max per axis (P14)"),
        Field::closed("i_zone", 0.0, 100.0, "m/s", "The integral grows only on an axis whose velocity error is within this band (P14)"),
        Field::closed("tilt_max", PI / 180.0, PI / 3.0, "rad", "Largest tilt of the desired thrust axis, 1 to 60 deg (P12)"),
        Field::closed("min_thrust_to_weight", 0.0, 0.95, "", "Smallest vertical force / (m g), at least 2 f_min / (m g) (P12)"),
        Field::closed("max_thrust_to_weight", 1.05, 100.0, "", "Largest total thrust / (m g): at least 1/cos(tilt_max), at most 0.95 * 2 f_max / (m g) (P12)"),
        Field::closed("drag[1]", 0.0, 5.0, "1/s", "Rotor drag D = diag(drag), mass-normalised, body axes, fed forward on the reference velocity (P10b); 0: none"),
        Field::closed("drag[2]", 0.0, 5.0, "1/s", "Rotor drag D = diag(drag), mass-normalised, body axes, fed forward on the reference velocity (P10b); 0: none"),
        Field::closed("drag[3]", 0.0, 5.0, "1/s", "Rotor drag D = diag(drag), mass-normalised, body axes, fed forward on the reference velocity (P10b); 0: none"),
        Field::closed("hover_noise", 1e-5, 1.0, "1/s0.5", "Process noise of the hover-thrust ratio: how fast the estimate may follow a mass change (P16)"),
        Field::closed("hover_acc_noise", 0.01, 10.0, "m/s2", "Noise of the vertical acceleration over one control period, for the hover-thrust estimate (P16)"),
        Field::closed("xy_error_max", 0.0, 1000.0, "m", "Largest horizontal position error the law acts on: a longer one is scaled down to it, and the vehicle comes back at about k_x xy_error_max / k_v (P10c); at least g tan(tilt_max) / k_x; 0: no limit"),
    ];

    /// The values in [`PositionGains::FIELDS`] order.
    pub fn values(&self) -> [f64; 20] {
        let (x, v, i, d) = (self.k_x, self.k_v, self.k_i, self.drag);
        [
            x[0],
            x[1],
            x[2],
            v[0],
            v[1],
            v[2],
            i[0],
            i[1],
            i[2],
            self.i_max,
            self.i_zone,
            self.tilt_max,
            self.min_thrust_to_weight,
            self.max_thrust_to_weight,
            d[0],
            d[1],
            d[2],
            self.hover_noise,
            self.hover_acc_noise,
            self.xy_error_max,
        ]
    }

    /// Checks every field against [`PositionGains::FIELDS`] and against `p` (the thrust
    /// limit must let the vehicle hover at full tilt and leave room below `2 f_max`).
    pub fn validate(&self, p: &Params) -> Result<(), ParamError> {
        crate::field::check_all(&Self::FIELDS, &self.values())?;
        for k in 0..3 {
            // Routh-Hurwitz of s^3 + k_v s^2 + k_x s + k_i (docs/position-control.md, section 4)
            check(
                self.k_i[k] < self.k_x[k] * self.k_v[k],
                ["k_i[1]", "k_i[2]", "k_i[3]"][k],
                self.k_i[k],
                "must be below k_x k_v on its axis (the integral loop's stability)",
            )?;
        }
        // (P10c) the bounded error must still ask for the whole tilt the law may use: a
        // smaller bound would leave a steady push between the two uncorrected (the integral
        // is gated off while the vehicle drifts)
        let full_tilt = p.g * tan(self.tilt_max);
        for k in 0..2 {
            check(
                self.xy_error_max == 0.0 || self.k_x[k] * self.xy_error_max >= full_tilt,
                "xy_error_max",
                self.xy_error_max,
                "must be 0 (no limit) or at least g tan(tilt_max) / k_x on each horizontal axis (the bounded error must still reach the tilt limit)",
            )?;
        }
        check(
            self.min_thrust_to_weight * p.m * p.g >= 2.0 * p.f_min,
            "min_thrust_to_weight",
            self.min_thrust_to_weight,
            "must ask at least the rotors' 2 f_min",
        )?;
        let hover_at_tilt = 1.0 / crate::math::cos(self.tilt_max);
        check(
            self.max_thrust_to_weight >= hover_at_tilt
                && self.max_thrust_to_weight * p.m * p.g <= 0.95 * 2.0 * p.f_max,
            "max_thrust_to_weight",
            self.max_thrust_to_weight,
            "must be at least 1/cos(tilt_max) and at most 0.95 * 2 f_max / (m g)",
        )
    }
}

/// The full state the position law reads (measured or estimated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FullState {
    /// Attitude `R` (body to world).
    pub r: Mat3,
    /// Body angular velocity (rad/s).
    pub omega: Vec3,
    /// Position `xi` (m, NWU).
    pub xi: Vec3,
    /// Velocity (m/s, world).
    pub v: Vec3,
}

/// Which limits of (P12) shaped the desired force (bits can combine).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ForceLimit(pub u8);

impl ForceLimit {
    /// The vertical force was raised to `min_thrust_to_weight m g`.
    pub const MIN_THRUST: u8 = 1;
    /// The horizontal force was cut to the tilt limit.
    pub const TILT: u8 = 2;
    /// The total force was cut to `max_thrust_to_weight m g`.
    pub const MAX_THRUST: u8 = 4;

    /// No limit acted.
    pub fn is_none(self) -> bool {
        self.0 == 0
    }
}

/// A thrust shortfall is a demand the cap cuts (`ForceLimit::MAX_THRUST`) whose vertical
/// part is at least this share of the cap: the weight, not a horizontal push (a gust that
/// the tilt and thrust limits cut while the vertical demand is well below the cap), is what
/// the rotors cannot carry.
pub const SHORTFALL_SHARE: f64 = 0.98;

/// Everything a position step produces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionOutput {
    /// Torque, thrust, allocation, attitude errors, power, faults (as the attitude mode).
    pub control: ControlOutput,
    /// The attitude and altitude references the step derived (`R_d` from the force).
    pub desired: Desired,
    /// The desired force `A` after the limits (N, world).
    pub force: Vec3,
    /// Position error `e_x = xi - x_d` (m).
    pub e_x: Vec3,
    /// Velocity error `e_v = v - v_d` (m/s).
    pub e_v: Vec3,
    /// The reference's body-x force feed-forward `F_x` (N), (P11).
    pub f_x_ff: f64,
    /// Limits that acted on `A`.
    pub limit: ForceLimit,
    /// The thrust `|A|` the law asked for before the limits (N).
    pub demand: f64,
    /// Its vertical part (N): within [`SHORTFALL_SHARE`] of the cap while the cap cuts the
    /// demand, the vehicle cannot carry its weight and more (a thrust shortfall).
    pub demand_z: f64,
    /// The cap on the total thrust, `max_thrust_to_weight m g` (N).
    pub thrust_cap: f64,
}

/// Why a position step could not run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PositionError {
    /// A state value is not finite (which one).
    NonFinite(&'static str),
    /// The reference has no attitude.
    Reference(FlatError),
    /// The numbers overflowed in the allocation.
    Overflow,
}

impl fmt::Display for PositionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PositionError::NonFinite(w) => write!(f, "position control input `{w}` is not finite"),
            PositionError::Reference(e) => write!(f, "position reference: {e}"),
            PositionError::Overflow => f.write_str("position control: allocation overflowed"),
        }
    }
}

impl core::error::Error for PositionError {}

/// The position law with its one state, the integral of the position error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionLaw {
    /// Gains and limits (validate them with [`PositionGains::validate`]).
    pub gains: PositionGains,
    integral: Vec3,
}

impl PositionLaw {
    /// A law with a zero integral.
    pub fn new(gains: PositionGains) -> Self {
        Self {
            gains,
            integral: Vec3::zeros(),
        }
    }

    /// The integral `int e_x dt` (m s).
    pub fn integral(&self) -> Vec3 {
        self.integral
    }

    /// Restores the integral (a saved FMU state); it must be finite and within the clamp.
    pub fn set_integral(&mut self, i: Vec3) -> Result<(), PositionError> {
        if !i.iter().all(|c| c.is_finite()) {
            return Err(PositionError::NonFinite("integral"));
        }
        for k in 0..3 {
            if abs(self.gains.k_i[k] * i[k]) > self.gains.i_max * (1.0 + 1e-9) + 1e-12 {
                return Err(PositionError::NonFinite(
                    "integral (beyond the i_max clamp)",
                ));
            }
        }
        self.integral = i;
        Ok(())
    }

    /// Zeroes the integral (on the ground, before take-off).
    pub fn reset(&mut self) {
        self.integral = Vec3::zeros();
    }

    /// One step of the law at the control period `dt` (s), with the hover thrust `hover` as
    /// a ratio of the model's weight (1: the model is right; [`HoverThrustEstimator`]):
    /// desired force, `R_d`, torque of the chosen attitude law, `F_z`, allocation; then the
    /// integral update.
    pub fn step(
        &mut self,
        p: &Params,
        law: AttitudeLaw,
        s: &FullState,
        flat: &FlatOutput,
        (hover, dt): (f64, f64),
    ) -> Result<PositionOutput, PositionError> {
        let (lo, hi) = HOVER_RATIO_RANGE;
        for (name, ok) in [
            ("R", s.r.iter().all(|c| c.is_finite())),
            ("Omega", s.omega.iter().all(|c| c.is_finite())),
            ("xi", s.xi.iter().all(|c| c.is_finite())),
            ("v", s.v.iter().all(|c| c.is_finite())),
            ("dt", dt.is_finite() && dt > 0.0),
            (
                "hover thrust ratio (in [0.5, 2])",
                (lo..=hi).contains(&hover),
            ),
        ] {
            if !ok {
                return Err(PositionError::NonFinite(name));
            }
        }
        let g = &self.gains;
        let ff = attitude_of(flat, p.g).map_err(PositionError::Reference)?;
        let e_x = s.xi - flat.x;
        let e_v = s.v - flat.v;
        // (P10) A = theta m (a_d - k_x e_x - k_v e_v - k_i int e_x + g e3), theta of (P16),
        // e_x's horizontal part at most xy_error_max long in the k_x term and the integral
        // (P10c)
        let kx = Vec3::from(g.k_x);
        let kv = Vec3::from(g.k_v);
        let ki = Vec3::from(g.k_i);
        let e_p = limited_xy(e_x, g.xy_error_max);
        let a_cmd = flat.a
            - kx.component_mul(&e_p)
            - kv.component_mul(&e_v)
            - ki.component_mul(&self.integral);
        let m_hat = hover * p.m;
        let mut force = (a_cmd + Vec3::new(0.0, 0.0, p.g)) * m_hat;
        // (P10b) the drag the reference velocity meets, -m R D R^T v_d, is fed forward
        let d = Vec3::from(g.drag);
        force += ff.r * d.component_mul(&(ff.r.transpose() * flat.v)) * m_hat;
        // (P11) the reference's pitch torque makes F_x = tau_2 / l_p along body x (eq. 12)
        let j = Vec3::from(p.inertia);
        let tau_ff = j.component_mul(&ff.omega_dot) + ff.omega.cross(&j.component_mul(&ff.omega));
        let f_x_ff = if g.fx_feedforward {
            tau_ff.y / p.l_p
        } else {
            0.0
        };
        force -= ff.r.column(0) * f_x_ff;
        // (P12) limits: vertical floor, tilt cone, thrust ball (altitude first)
        let w = p.m * p.g;
        let mut limit = ForceLimit::default();
        let fz_min = g.min_thrust_to_weight * w;
        let f_max = g.max_thrust_to_weight * w;
        let demand = force.norm();
        let demand_z = force.z;
        if force.z < fz_min {
            force.z = fz_min;
            limit.0 |= ForceLimit::MIN_THRUST;
        }
        if force.z > f_max {
            force.z = f_max;
            limit.0 |= ForceLimit::MAX_THRUST;
        }
        let h = sqrt(force.x * force.x + force.y * force.y);
        let h_tilt = force.z * tan(g.tilt_max);
        let h_thrust = sqrt((f_max * f_max - force.z * force.z).max(0.0));
        let h_lim = h_tilt.min(h_thrust);
        if h > h_lim {
            let k = h_lim / h;
            force.x *= k;
            force.y *= k;
            limit.0 |= if h_tilt <= h_thrust {
                ForceLimit::TILT
            } else {
                ForceLimit::MAX_THRUST
            };
        }
        // (P2) R_d from b3_d = A / |A| and the heading
        let b3 = force / force.norm();
        let r_d = rotation_from_axis(&b3, flat.psi).unwrap_or(ff.r);
        let euler = Euler::from_rotation(&r_d);
        let desired = Desired {
            attitude: AttitudeReference {
                r_d,
                omega_d: ff.omega,
                omega_d_dot: ff.omega_dot,
            },
            euler,
            euler_rate: body_to_euler_rates(euler, &ff.omega).unwrap_or_default(),
            altitude: AltitudeReference {
                z_d: flat.x.z,
                v_zd: flat.v.z,
                a_zd: flat.a.z,
            },
        };
        let m = Measured {
            r: s.r,
            omega: s.omega,
            z: s.xi.z,
            v_z: s.v.z,
        };
        let (tau, errors, mut faults) = attitude_torque(p, law, &m, &desired);
        // (P13) thrust along the body axis
        let re3 = s.r.column(2).into_owned();
        let f_z = if re3.dot(&b3) <= p.min_cos_tilt {
            faults.0 |= Faults::ALTITUDE_UNDEFINED;
            0.0
        } else {
            force.dot(&re3)
        };
        let control = allocate(p, tau, f_z, errors, faults).ok_or(PositionError::Overflow)?;
        // (P14) conditional integration with a clamp
        if limit.is_none() && control.allocation.saturation.is_none() && faults.is_none() {
            for k in 0..3 {
                if g.k_i[k] > 0.0 && abs(e_v[k]) <= g.i_zone {
                    let cap = g.i_max / g.k_i[k];
                    // the bounded error (P10c): a long one does not wind the cross axis up
                    self.integral[k] = clamp(self.integral[k] + e_p[k] * dt, -cap, cap);
                }
            }
        }
        Ok(PositionOutput {
            control,
            desired,
            force,
            e_x,
            e_v,
            f_x_ff,
            limit,
            demand,
            demand_z,
            thrust_cap: f_max,
        })
    }
}

mod failsafe;
mod hover;

pub use failsafe::{Failsafe, FailsafeConfig, FailsafeState, SAFE_CUT_HEIGHT_M};
pub use hover::{
    HoverThrustEstimator, HoverUpdate, HOVER_GATE_SIGMA, HOVER_INITIAL_SIGMA, HOVER_MIN_Z_M,
    HOVER_RATIO_RANGE,
};

/// (P10c) The position error the law acts on: `e_x` with its horizontal part scaled down to
/// at most `max` long (0: as it is); the vertical part as it is.
pub fn limited_xy(e_x: Vec3, max: f64) -> Vec3 {
    let h = sqrt(e_x.x * e_x.x + e_x.y * e_x.y);
    if max > 0.0 && h > max {
        let k = max / h;
        Vec3::new(e_x.x * k, e_x.y * k, e_x.z)
    } else {
        e_x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flat::PositionReference;
    use crate::so3::rot_x;

    fn at(xi: Vec3) -> FullState {
        FullState {
            r: Mat3::identity(),
            omega: Vec3::zeros(),
            xi,
            v: Vec3::zeros(),
        }
    }

    #[test]
    fn zero_error_gives_hover_thrust_and_zero_torque() {
        let p = Params::PAPER;
        let mut law = PositionLaw::new(PositionGains::DEFAULT);
        let x = Vec3::new(1.0, -2.0, 0.6);
        let out = law
            .step(
                &p,
                AttitudeLaw::Geometric,
                &at(x),
                &FlatOutput::at_rest(x, 0.0),
                (1.0, 0.02),
            )
            .unwrap();
        assert_eq!(out.control.f_z, p.m * p.g);
        assert_eq!(out.control.tau, Vec3::zeros());
        assert_eq!(out.desired.attitude.r_d, Mat3::identity());
        assert!(out.limit.is_none() && out.control.allocation.saturation.is_none());
        assert_eq!(law.integral(), Vec3::zeros());
    }

    #[test]
    fn a_position_error_tilts_the_thrust_toward_the_target() {
        let p = Params::PAPER;
        let mut law = PositionLaw::new(PositionGains::DEFAULT);
        // target 0.2 m ahead (+x) and 0.1 m to the left (+y)
        let out = law
            .step(
                &p,
                AttitudeLaw::Geometric,
                &at(Vec3::zeros()),
                &FlatOutput::at_rest(Vec3::new(0.2, 0.1, 0.0), 0.0),
                (1.0, 0.02),
            )
            .unwrap();
        let b3 = out.desired.attitude.r_d.column(2);
        assert!(b3.x > 0.0 && b3.y > 0.0);
        // A = m (k_x e + g e3) exactly (no limit active)
        let expect = Vec3::new(4.0 * 0.2, 4.0 * 0.1, p.g) * p.m;
        assert!((out.force - expect).norm() < 1e-12);
        // pitch torque forward, roll torque to the left (negative roll about x)
        assert!(out.control.tau.y > 0.0 && out.control.tau.x < 0.0);
        // the integral grew by e_x dt
        assert!((law.integral() - Vec3::new(-0.2, -0.1, 0.0) * 0.02).norm() < 1e-15);
    }

    #[test]
    fn limits_cap_tilt_and_thrust_and_freeze_the_integral() {
        let p = Params::PAPER;
        let gains = PositionGains::DEFAULT;
        let mut law = PositionLaw::new(gains);
        let far = FlatOutput::at_rest(Vec3::new(50.0, 0.0, 30.0), 0.0);
        let out = law
            .step(
                &p,
                AttitudeLaw::Geometric,
                &at(Vec3::zeros()),
                &far,
                (1.0, 0.02),
            )
            .unwrap();
        assert!(!out.limit.is_none());
        let f = out.force;
        let tilt = (f.x.hypot(f.y)).atan2(f.z);
        assert!(tilt <= gains.tilt_max + 1e-12, "{tilt}");
        assert!(f.norm() <= gains.max_thrust_to_weight * p.m * p.g * (1.0 + 1e-12));
        assert_eq!(law.integral(), Vec3::zeros(), "no wind-up while limited");
        // a large descent demand keeps the floor
        let down = FlatOutput::at_rest(Vec3::new(0.0, 0.0, -50.0), 0.0);
        let out = law
            .step(
                &p,
                AttitudeLaw::Geometric,
                &at(Vec3::zeros()),
                &down,
                (1.0, 0.02),
            )
            .unwrap();
        assert_eq!(out.force.z, gains.min_thrust_to_weight * p.m * p.g);
        assert!(out.limit.0 & ForceLimit::MIN_THRUST != 0);
    }

    #[test]
    fn integral_is_clamped_and_its_state_validated() {
        let p = Params::PAPER;
        let gains = PositionGains::DEFAULT;
        let mut law = PositionLaw::new(gains);
        let target = FlatOutput::at_rest(Vec3::new(0.05, 0.0, 0.0), 0.0);
        for _ in 0..10_000 {
            law.step(
                &p,
                AttitudeLaw::Geometric,
                &at(Vec3::zeros()),
                &target,
                (1.0, 0.02),
            )
            .unwrap();
        }
        assert!((gains.k_i[0] * law.integral().x + gains.i_max).abs() < 1e-12);
        assert!(law.set_integral(Vec3::new(f64::NAN, 0.0, 0.0)).is_err());
        assert!(law.set_integral(Vec3::new(100.0, 0.0, 0.0)).is_err());
        assert!(law.set_integral(Vec3::new(1.0, 0.0, 0.0)).is_ok());
    }

    #[test]
    fn tilted_body_gets_the_projected_thrust_and_bad_inputs_are_refused() {
        let p = Params::PAPER;
        let mut law = PositionLaw::new(PositionGains::DEFAULT);
        let mut s = at(Vec3::zeros());
        s.r = rot_x(0.3);
        let out = law
            .step(
                &p,
                AttitudeLaw::Geometric,
                &s,
                &FlatOutput::default(),
                (1.0, 0.02),
            )
            .unwrap();
        assert!((out.control.f_z - p.m * p.g * 0.3f64.cos()).abs() < 1e-12);
        s.v.y = f64::INFINITY;
        assert_eq!(
            law.step(
                &p,
                AttitudeLaw::Geometric,
                &s,
                &FlatOutput::default(),
                (1.0, 0.02)
            ),
            Err(PositionError::NonFinite("v"))
        );
    }

    #[test]
    fn on_a_reference_the_feedforward_torque_is_the_flat_one() {
        // zero tracking error on the figure-eight: tau = J Omega_dot + Omega x J Omega
        let p = Params::PAPER;
        let mut gains = PositionGains::DEFAULT;
        gains.fx_feedforward = false;
        let mut law = PositionLaw::new(gains);
        let r = PositionReference::figure_eight(Vec3::new(0.0, 0.0, 1.0));
        let f = r.at(13.0);
        let ff = attitude_of(&f, p.g).unwrap();
        let s = FullState {
            r: ff.r,
            omega: ff.omega,
            xi: f.x,
            v: f.v,
        };
        let out = law
            .step(&p, AttitudeLaw::Geometric, &s, &f, (1.0, 0.02))
            .unwrap();
        let j = Vec3::from(p.inertia);
        let expect = j.component_mul(&ff.omega_dot) + ff.omega.cross(&j.component_mul(&ff.omega));
        assert!(
            (out.control.tau - expect).norm() < 1e-12,
            "{}",
            out.control.tau
        );
        assert!((out.control.f_z - p.m * ff.thrust_acc).abs() < 1e-9);
        assert!(out.control.errors.psi.abs() < 1e-15);
    }

    #[test]
    fn gains_are_validated_by_name() {
        let p = Params::PAPER;
        PositionGains::DEFAULT.validate(&p).unwrap();
        let mut g = PositionGains::DEFAULT;
        g.k_v[1] = -1.0;
        assert_eq!(g.validate(&p).unwrap_err().field, "k_v[2]");
        let mut g = PositionGains::DEFAULT;
        g.max_thrust_to_weight = 1.6; // 1.6 m g > 0.95 * 2 f_max
        assert_eq!(g.validate(&p).unwrap_err().field, "max_thrust_to_weight");
        let mut g = PositionGains::DEFAULT;
        g.tilt_max = f64::NAN;
        assert_eq!(g.validate(&p).unwrap_err().field, "tilt_max");
        // (P10c) 40 deg of tilt needs k_x e_max >= g tan 40 deg = 8.2 m/s^2: 1.5 m is short
        let mut g = PositionGains::DEFAULT;
        g.tilt_max = 40f64.to_radians();
        g.max_thrust_to_weight = 1.4;
        assert_eq!(g.validate(&p).unwrap_err().field, "xy_error_max");
        g.xy_error_max = 2.1;
        g.validate(&p).unwrap();
        g.xy_error_max = 0.0;
        g.validate(&p).unwrap();
    }

    #[test]
    fn the_bounded_error_keeps_its_direction_and_the_vertical() {
        let e = Vec3::new(3.0, -4.0, 0.7);
        let l = limited_xy(e, 1.5);
        assert!((l.x.hypot(l.y) - 1.5).abs() < 1e-12);
        assert!((l.x / l.y - e.x / e.y).abs() < 1e-12 && l.z == 0.7);
        assert_eq!(limited_xy(e, 0.0), e);
        assert_eq!(limited_xy(e, 5.0), e);
        let near = Vec3::new(0.3, 0.4, -2.0);
        assert_eq!(limited_xy(near, 1.5), near);
    }
}
