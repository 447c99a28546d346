//! Control allocation, section 3: the forward map from actuators to the body wrench
//! (eqs. 2-3, 10-12) and its exact inverse (eqs. 13-17).
//!
//! Rotors sit at `d_l = [0, l_m, l_p]` and `d_r = [0, -l_m, l_p]`; each thrust `f_i e3` is
//! tilted by `beta_i` about body y, eq. (10). Writing `u_i = f_i cos(beta_i)` and
//! `v_i = f_i sin(beta_i)` the wrench is linear in `(u, v)`:
//! `tau_1 = l_m (u_l - u_r)`, `tau_2 = l_p (v_l + v_r)`, `tau_3 = l_m (v_r - v_l)`,
//! `F_z = u_l + u_r`, and `F_x = tau_2 / l_p` (eq. 12) is not independent.
//! The inverse is `u_{l,r} = (F_z +/- tau_1/l_m)/2`, `v_{l,r} = tau_2/(2 l_p) -/+ tau_3/(2 l_m)`
//! (eqs. 13, 15), `f_i = hypot(u_i, v_i)` (eqs. 16a, 17a), `beta_i = atan2(v_i, u_i)`.
//! `atan2` makes `cos(beta_i) > 0` a checked condition (`u_i > 0`, i.e. `F_z > |tau_1|/l_m`)
//! rather than the assumption hidden in the paper's `beta = asin(u)` (eqs. 16b, 17b).

use crate::math::{atan2, cos, hypot, sin};
use crate::params::Params;
use crate::so3::Vec3;
use core::fmt;

/// The actuator vector `U_1 = [f_l, f_r, beta_l, beta_r]` (N, N, rad, rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Actuators {
    /// Left thrust (N).
    pub f_l: f64,
    /// Right thrust (N).
    pub f_r: f64,
    /// Left tilt about body y (rad).
    pub beta_l: f64,
    /// Right tilt about body y (rad).
    pub beta_r: f64,
}

impl Actuators {
    /// All four values are finite.
    pub fn is_finite(&self) -> bool {
        self.f_l.is_finite()
            && self.f_r.is_finite()
            && self.beta_l.is_finite()
            && self.beta_r.is_finite()
    }
}

/// A body-frame wrench: force `F^b_ext` and torque `tau_ext`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    /// Force in the body frame (N); `force.y` is always 0 for the bicopter.
    pub force: Vec3,
    /// Torque about the centre of mass, body frame (N m).
    pub torque: Vec3,
}

/// Forward map, eqs. (2)-(3) evaluated as (11a)-(11b): actuators to body wrench.
pub fn forward(p: &Params, a: &Actuators) -> Wrench {
    let (ul, vl) = (a.f_l * cos(a.beta_l), a.f_l * sin(a.beta_l));
    let (ur, vr) = (a.f_r * cos(a.beta_r), a.f_r * sin(a.beta_r));
    Wrench {
        // (11a)
        force: Vec3::new(vl + vr, 0.0, ul + ur),
        // (11b)
        torque: Vec3::new(p.l_m * (ul - ur), p.l_p * (vl + vr), p.l_m * (vr - vl)),
    }
}

/// Which limits an allocation hit. Bits can combine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Saturation(pub u8);

impl Saturation {
    /// Left rotor thrust would fall below `f_min`.
    pub const F_L_MIN: u8 = 1 << 0;
    /// Left rotor thrust would exceed `f_max`.
    pub const F_L_MAX: u8 = 1 << 1;
    /// Left tilt would exceed `beta_max` (this includes `cos(beta_l) <= 0`).
    pub const BETA_L: u8 = 1 << 2;
    /// Right rotor thrust would fall below `f_min`.
    pub const F_R_MIN: u8 = 1 << 3;
    /// Right rotor thrust would exceed `f_max`.
    pub const F_R_MAX: u8 = 1 << 4;
    /// Right tilt would exceed `beta_max` (this includes `cos(beta_r) <= 0`).
    pub const BETA_R: u8 = 1 << 5;
    /// `F_z <= |tau_1| / l_m`: one thrust row non-positive, outside the paper's closed form.
    pub const THRUST_ROW: u8 = 1 << 6;

    const NAMES: [(u8, &'static str); 7] = [
        (Self::F_L_MIN, "f_l<f_min"),
        (Self::F_L_MAX, "f_l>f_max"),
        (Self::BETA_L, "|beta_l|>beta_max"),
        (Self::F_R_MIN, "f_r<f_min"),
        (Self::F_R_MAX, "f_r>f_max"),
        (Self::BETA_R, "|beta_r|>beta_max"),
        (Self::THRUST_ROW, "F_z<=|tau_1|/l_m"),
    ];

    /// No limit was hit: the command realises the requested wrench exactly.
    pub fn is_none(self) -> bool {
        self.0 == 0
    }

    /// Whether the given bit is set.
    pub fn has(self, bit: u8) -> bool {
        self.0 & bit != 0
    }
}

impl fmt::Display for Saturation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_none() {
            return f.write_str("none");
        }
        let mut first = true;
        for (bit, name) in Self::NAMES {
            if self.has(bit) {
                if !first {
                    f.write_str(",")?;
                }
                f.write_str(name)?;
                first = false;
            }
        }
        Ok(())
    }
}

/// The allocator's answer: a feasible command, what it produces, and what saturated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocation {
    /// A command inside all limits.
    pub actuators: Actuators,
    /// The wrench that command produces (equals the request when not saturated).
    pub achieved: Wrench,
    /// Which limits bit.
    pub saturation: Saturation,
}

/// Allocation input was not finite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NonFiniteWrench;

impl fmt::Display for NonFiniteWrench {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("allocation request (tau, F_z) is not finite")
    }
}

impl core::error::Error for NonFiniteWrench {}

/// Exact inverse allocation, eqs. (13)-(17): torque `tau` and vertical body force `F_z`
/// to `U_1`. Inside the feasible set the result reproduces `(tau, F_z)` to rounding.
///
/// Outside it (thrust in `[f_min, f_max]`, `|beta| <= beta_max`, `u_i > 0`) each rotor's
/// force vector `(u_i, v_i)` in the body x-z plane is replaced by the nearest point of its
/// feasible annular sector `{f_min <= |.| <= f_max, |angle| <= beta_max}`, and the
/// saturation bits say which limits bit. Never NaN for finite input.
pub fn inverse(p: &Params, tau: &Vec3, f_z: f64) -> Result<Allocation, NonFiniteWrench> {
    if !(tau.x.is_finite() && tau.y.is_finite() && tau.z.is_finite() && f_z.is_finite()) {
        return Err(NonFiniteWrench);
    }
    // (13a), (13b): the tilted components f_i sin(beta_i)
    let v_l = tau.y / (2.0 * p.l_p) - tau.z / (2.0 * p.l_m);
    let v_r = tau.y / (2.0 * p.l_p) + tau.z / (2.0 * p.l_m);
    // (15) and its left twin: the vertical components f_i cos(beta_i)
    let u_l = 0.5 * f_z + tau.x / (2.0 * p.l_m);
    let u_r = 0.5 * f_z - tau.x / (2.0 * p.l_m);

    let mut sat = 0u8;
    if u_l <= 0.0 || u_r <= 0.0 {
        sat |= Saturation::THRUST_ROW;
    }
    let (f_l, beta_l, s_l) = rotor(p, u_l, v_l);
    let (f_r, beta_r, s_r) = rotor(p, u_r, v_r);
    sat |= s_l | (s_r << 3);
    let actuators = Actuators {
        f_l,
        f_r,
        beta_l,
        beta_r,
    };
    let achieved = if sat == 0 {
        Wrench {
            force: Vec3::new(tau.y / p.l_p, 0.0, f_z),
            torque: *tau,
        }
    } else {
        forward(p, &actuators)
    };
    Ok(Allocation {
        actuators,
        achieved,
        saturation: Saturation(sat),
    })
}

/// One rotor: polar form of `(u, v)` (eqs. 16-17 with atan2), projected onto the feasible
/// annular sector. Returns `(f, beta, bits)` with the left-rotor bit layout.
fn rotor(p: &Params, u: f64, v: f64) -> (f64, f64, u8) {
    let f = hypot(u, v);
    let beta = atan2(v, u);
    let mut bits = 0u8;
    if beta.abs() <= p.beta_max {
        let fc = if f < p.f_min {
            bits |= Saturation::F_L_MIN;
            p.f_min
        } else if f > p.f_max {
            bits |= Saturation::F_L_MAX;
            p.f_max
        } else {
            f
        };
        return (fc, beta, bits);
    }
    bits |= Saturation::BETA_L;
    // Outside the angular range the nearest point lies on one of the two boundary rays:
    // project onto each, clamp the length, keep the closer.
    let mut best = (p.f_min, p.beta_max, f64::INFINITY);
    for b in [p.beta_max, -p.beta_max] {
        let (c, s) = (cos(b), sin(b));
        let along = (u * c + v * s).clamp(p.f_min, p.f_max);
        let (du, dv) = (u - along * c, v - along * s);
        let d2 = du * du + dv * dv;
        if d2 < best.2 {
            best = (along, b, d2);
        }
    }
    let (fc, b, _) = best;
    // Report the thrust bits the projection applied as well.
    let along_unclamped = {
        let (c, s) = (cos(b), sin(b));
        u * c + v * s
    };
    if along_unclamped < p.f_min {
        bits |= Saturation::F_L_MIN;
    } else if along_unclamped > p.f_max {
        bits |= Saturation::F_L_MAX;
    }
    (fc, b, bits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_wrench_gives_half_weight_per_rotor_and_no_tilt() {
        let p = Params::PAPER;
        let a = inverse(&p, &Vec3::zeros(), p.m * p.g).unwrap();
        assert!(a.saturation.is_none());
        assert!((a.actuators.f_l - 23.03).abs() < 1e-12);
        assert!((a.actuators.f_r - 23.03).abs() < 1e-12);
        assert_eq!(a.actuators.beta_l, 0.0);
        assert_eq!(a.actuators.beta_r, 0.0);
    }

    #[test]
    fn paper_closed_form_eqs_16_17_agree_with_atan2_form() {
        let p = Params::PAPER;
        let tau = Vec3::new(0.8, -0.6, 1.1);
        let fz = 40.0;
        let a = inverse(&p, &tau, fz).unwrap().actuators;
        let c_r = tau.y / (2.0 * p.l_p) + tau.z / (2.0 * p.l_m);
        let f_r = (c_r * c_r + (fz / 2.0 - tau.x / (2.0 * p.l_m)).powi(2)).sqrt(); // (16a)
        let c_l = tau.y / (2.0 * p.l_p) - tau.z / (2.0 * p.l_m);
        let f_l = (c_l * c_l + (fz / 2.0 + tau.x / (2.0 * p.l_m)).powi(2)).sqrt(); // (17a)
        assert!((a.f_r - f_r).abs() < 1e-12 && (a.f_l - f_l).abs() < 1e-12);
        assert!((a.beta_r - (c_r / f_r).asin()).abs() < 1e-12); // (16b)
        assert!((a.beta_l - (c_l / f_l).asin()).abs() < 1e-12); // (17b)
    }

    #[test]
    fn forward_reproduces_eq_12_force_torque_relation() {
        let p = Params::PAPER;
        let w = forward(
            &p,
            &Actuators {
                f_l: 20.0,
                f_r: 25.0,
                beta_l: 0.2,
                beta_r: -0.1,
            },
        );
        assert!((w.force.x - w.torque.y / p.l_p).abs() < 1e-12); // (12)
        assert_eq!(w.force.y, 0.0);
    }

    #[test]
    fn thrust_row_violation_is_flagged_and_finite() {
        let p = Params::PAPER;
        // F_z < |tau_1| / l_m: the right rotor would need negative vertical thrust.
        let a = inverse(&p, &Vec3::new(10.0, 0.0, 0.0), 20.0).unwrap();
        assert!(a.saturation.has(Saturation::THRUST_ROW));
        assert!(a.saturation.has(Saturation::BETA_R));
        assert!(a.actuators.is_finite());
        assert!(a.actuators.beta_r.abs() <= p.beta_max);
        assert!(inverse(&p, &Vec3::new(f64::NAN, 0.0, 0.0), 1.0).is_err());
    }

    #[test]
    fn saturation_names_the_bits() {
        let s = Saturation(Saturation::F_L_MAX | Saturation::THRUST_ROW);
        assert_eq!(format!("{s}"), "f_l>f_max,F_z<=|tau_1|/l_m");
        assert_eq!(format!("{}", Saturation::default()), "none");
    }
}
