//! Flat outputs and position references for position control on SE(3) (the paper's future
//! work, section 6.2.5). Equation numbers (P1)-(P9) are those of `docs/position-control.md`.
//!
//! The flat outputs of a thrust-vectoring rigid body are the position `x` and the heading
//! `psi` (Mellinger & Kumar 2011). Given `x` and its derivatives up to snap, the attitude
//! whose body z axis carries the required specific force, and its angular velocity and
//! acceleration, follow in closed form ([`attitude_of`]). No finite differences.
//!
//! References: hold, step, circle, figure-eight ([`PositionReference`]) and waypoint lists
//! ([`WaypointPath`]) joined by polynomial segments continuous up to snap.

use crate::math::{abs, cos, sin, sqrt};
use crate::so3::{Mat3, Vec3};
use core::f64::consts::PI;
use core::fmt;

/// A point of a flat-output trajectory: position and its first four derivatives, heading
/// and its first two.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlatOutput {
    /// Position `x_d` (m, NWU).
    pub x: Vec3,
    /// Velocity `v_d` (m/s).
    pub v: Vec3,
    /// Acceleration `a_d` (m/s^2).
    pub a: Vec3,
    /// Jerk (m/s^3).
    pub jerk: Vec3,
    /// Snap (m/s^4).
    pub snap: Vec3,
    /// Heading `psi_d` (rad).
    pub psi: f64,
    /// Its rate (rad/s).
    pub psi_dot: f64,
    /// Its acceleration (rad/s^2).
    pub psi_ddot: f64,
}

impl FlatOutput {
    /// At rest at `x` with heading `psi`.
    pub fn at_rest(x: Vec3, psi: f64) -> Self {
        Self {
            x,
            psi,
            ..Default::default()
        }
    }

    /// Every value is finite.
    pub fn is_finite(&self) -> bool {
        [self.x, self.v, self.a, self.jerk, self.snap]
            .iter()
            .all(|w| w.iter().all(|c| c.is_finite()))
            && self.psi.is_finite()
            && self.psi_dot.is_finite()
            && self.psi_ddot.is_finite()
    }
}

/// The attitude a flat output requires: `R` with `R e3` along the specific force, its body
/// angular velocity and acceleration, and the specific thrust.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlatAttitude {
    /// `R_ref = [x_B y_B z_B]` (P2).
    pub r: Mat3,
    /// `Omega_ref` (rad/s), (P4)-(P5).
    pub omega: Vec3,
    /// `Omega_ref_dot` (rad/s^2), (P6).
    pub omega_dot: Vec3,
    /// Specific thrust `c = |a + g e3|` (m/s^2), (P1).
    pub thrust_acc: f64,
}

/// Why no attitude realises a flat output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlatError {
    /// `|a + g e3|` is (almost) zero: free fall, no thrust direction.
    FreeFall,
    /// The body z axis is (almost) horizontal along the heading: the heading is undefined.
    HeadingUndefined,
    /// A value is not finite.
    NonFinite,
}

impl fmt::Display for FlatError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FlatError::FreeFall => "the reference demands free fall (|a + g e3| ~ 0)",
            FlatError::HeadingUndefined => {
                "the reference's thrust axis lies along its heading (pitch of 90 deg)"
            }
            FlatError::NonFinite => "the reference is not finite",
        })
    }
}

impl core::error::Error for FlatError {}

/// The rotation whose third column is `b3` (unit) and whose first column lies in the plane
/// of `b3` and the heading `b1_c = (cos psi, sin psi, 0)`, (P2):
/// `b2 = b3 x b1_c / |b3 x b1_c|`, `b1 = b2 x b3`. `None` if `b3` is along `b1_c`.
pub fn rotation_from_axis(b3: &Vec3, psi: f64) -> Option<Mat3> {
    let b1c = Vec3::new(cos(psi), sin(psi), 0.0);
    let c = b3.cross(&b1c);
    let n = c.norm();
    if n.is_nan() || n < 1e-6 {
        return None;
    }
    let b2 = c / n;
    let b1 = b2.cross(b3);
    Some(Mat3::from_columns(&[b1, b2, *b3]))
}

/// Differential flatness, (P1)-(P6): the attitude, body rates and accelerations that make a
/// rigid body with thrust along body z follow `flat` (Mellinger & Kumar 2011, Faessler et
/// al. 2018), with gravity `g` along `-e3`.
pub fn attitude_of(flat: &FlatOutput, g: f64) -> Result<FlatAttitude, FlatError> {
    if !flat.is_finite() || !g.is_finite() {
        return Err(FlatError::NonFinite);
    }
    let t = flat.a + Vec3::new(0.0, 0.0, g); // (P1)
    let c = t.norm();
    if c < 1e-6 * g.max(1.0) {
        return Err(FlatError::FreeFall);
    }
    let zb = t / c;
    let r = rotation_from_axis(&zb, flat.psi).ok_or(FlatError::HeadingUndefined)?; // (P2)
    let (xb, yb) = (r.column(0).into_owned(), r.column(1).into_owned());
    let (sp, cp) = (sin(flat.psi), cos(flat.psi));
    let xc = Vec3::new(cp, sp, 0.0);
    let yc = Vec3::new(-sp, cp, 0.0);
    // (P3) c_dot = z_B . j; z_B_dot = (j - c_dot z_B) / c
    let c_dot = zb.dot(&flat.jerk);
    let zb_dot = (flat.jerk - zb * c_dot) / c;
    // (P4) z_B_dot = Omega_y x_B - Omega_x y_B
    let wx = -zb_dot.dot(&yb);
    let wy = zb_dot.dot(&xb);
    // (P5) from y_B . x_C = 0: Omega_z (x_B . x_C) = Omega_x (z_B . x_C) + psi_dot (y_B . y_C)
    let d = xb.dot(&xc);
    if abs(d) < 1e-6 {
        return Err(FlatError::HeadingUndefined);
    }
    let n = wx * zb.dot(&xc) + flat.psi_dot * yb.dot(&yc);
    let wz = n / d;
    // (P6) the derivatives of (P3)-(P5)
    let c_ddot = zb_dot.dot(&flat.jerk) + zb.dot(&flat.snap);
    let zb_ddot = (flat.snap - zb * c_ddot - zb_dot * (2.0 * c_dot)) / c;
    let xb_dot = yb * wz - zb * wy;
    let yb_dot = xb * (-wz) + zb * wx;
    let wx_dot = -zb_ddot.dot(&yb) - zb_dot.dot(&yb_dot);
    let wy_dot = zb_ddot.dot(&xb) + zb_dot.dot(&xb_dot);
    let xc_dot = yc * flat.psi_dot;
    let yc_dot = xc * (-flat.psi_dot);
    let n_dot = wx_dot * zb.dot(&xc)
        + wx * (zb_dot.dot(&xc) + zb.dot(&xc_dot))
        + flat.psi_ddot * yb.dot(&yc)
        + flat.psi_dot * (yb_dot.dot(&yc) + yb.dot(&yc_dot));
    let d_dot = xb_dot.dot(&xc) + xb.dot(&xc_dot);
    let wz_dot = (n_dot * d - n * d_dot) / (d * d);
    Ok(FlatAttitude {
        r,
        omega: Vec3::new(wx, wy, wz),
        omega_dot: Vec3::new(wx_dot, wy_dot, wz_dot),
        thrust_acc: c,
    })
}

/// The smooth step `s(u)` of degree 9 (P7): `s(0) = 0`, `s(1) = 1`, derivatives 1 to 4
/// zero at both ends, so that a rest-to-rest segment is continuous up to snap. Returns
/// `[s, s', s'', s''', s'''']` at `u`, clamped to `[0, 1]` (constant outside).
pub fn smoothstep9(u: f64) -> [f64; 5] {
    if u <= 0.0 {
        return [0.0; 5];
    }
    if u >= 1.0 {
        return [1.0, 0.0, 0.0, 0.0, 0.0];
    }
    // s = 126u^5 - 420u^6 + 540u^7 - 315u^8 + 70u^9
    let u2 = u * u;
    let u3 = u2 * u;
    let u4 = u3 * u;
    let u5 = u4 * u;
    let s = u5 * (126.0 + u * (-420.0 + u * (540.0 + u * (-315.0 + 70.0 * u))));
    let d1 = u4 * (630.0 + u * (-2520.0 + u * (3780.0 + u * (-2520.0 + 630.0 * u))));
    let d2 = u3 * (2520.0 + u * (-12600.0 + u * (22680.0 + u * (-17640.0 + 5040.0 * u))));
    let d3 = u2 * (7560.0 + u * (-50400.0 + u * (113400.0 + u * (-105840.0 + 35280.0 * u))));
    let d4 = u * (15120.0 + u * (-151200.0 + u * (453600.0 + u * (-529200.0 + 211680.0 * u))));
    [s, d1, d2, d3, d4]
}

/// The smooth start of the periodic references (P8): the phase `theta(t)` whose rate ramps
/// from 0 to `omega` over `ramp` seconds along the degree-7 smooth step
/// `sigma(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7` (rate, its first three derivatives zero at
/// both ends of the ramp), then stays at `omega`. Returns `[theta, theta', ..., theta'''']`.
fn ramped_phase(t: f64, omega: f64, ramp: f64) -> [f64; 5] {
    if t <= 0.0 {
        return [0.0; 5];
    }
    if ramp <= 0.0 || t >= ramp {
        // integral of sigma over [0, 1] is 1/2
        let t0 = if ramp > 0.0 { 0.5 * ramp } else { 0.0 };
        return [omega * (t - ramp.max(0.0) + t0), omega, 0.0, 0.0, 0.0];
    }
    let u = t / ramp;
    let u2 = u * u;
    let u3 = u2 * u;
    let u4 = u3 * u;
    // int sigma = 7u^5 - 14u^6 + 10u^7 - 2.5u^8
    let int = u4 * u * (7.0 + u * (-14.0 + u * (10.0 - 2.5 * u)));
    let sg = u4 * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u)));
    let sg1 = u3 * (140.0 + u * (-420.0 + u * (420.0 - 140.0 * u)));
    let sg2 = u2 * (420.0 + u * (-1680.0 + u * (2100.0 - 840.0 * u)));
    let sg3 = u * (840.0 + u * (-5040.0 + u * (8400.0 - 4200.0 * u)));
    [
        omega * ramp * int,
        omega * sg,
        omega * sg1 / ramp,
        omega * sg2 / (ramp * ramp),
        omega * sg3 / (ramp * ramp * ramp),
    ]
}

/// A curve `p(theta)` with its first four derivatives in `theta`, composed with `theta(t)`
/// by the chain rule (Faa di Bruno, (P9)): `[x, v, a, jerk, snap]`.
fn compose(p: [Vec3; 5], th: [f64; 5]) -> [Vec3; 5] {
    let [_, t1, t2, t3, t4] = th;
    [
        p[0],
        p[1] * t1,
        p[2] * (t1 * t1) + p[1] * t2,
        p[3] * (t1 * t1 * t1) + p[2] * (3.0 * t1 * t2) + p[1] * t3,
        p[4] * (t1 * t1 * t1 * t1)
            + p[3] * (6.0 * t1 * t1 * t2)
            + p[2] * (3.0 * t2 * t2 + 4.0 * t1 * t3)
            + p[1] * t4,
    ]
}

/// A position reference.
// The waypoint list is a fixed array (no heap in this crate), about 3 KB; a reference is
// built once per flight and read by reference, so the size of the variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum PositionReference {
    /// Hold `x` with heading `psi`.
    Hold {
        /// Position (m).
        x: Vec3,
        /// Heading (rad).
        psi: f64,
    },
    /// Hold `from` until `t_step`, then `to` (a true step: the law's tilt limit shapes it).
    Step {
        /// Position before the step (m).
        from: Vec3,
        /// Position after the step (m).
        to: Vec3,
        /// Time of the step (s).
        t_step: f64,
        /// Heading (rad).
        psi: f64,
    },
    /// A horizontal circle about `center` at `radius`, one turn per `period`, starting at
    /// `center + (radius, 0, 0)` after a smooth speed ramp (P8).
    Circle {
        /// Centre (m).
        center: Vec3,
        /// Radius (m).
        radius: f64,
        /// Period (s).
        period: f64,
        /// Speed ramp (s).
        ramp: f64,
        /// Heading (rad).
        psi: f64,
    },
    /// The figure-eight (lemniscate of Gerono) `center + (a sin th, b sin 2th / 2 ... )`:
    /// `x = a_x sin(theta)`, `y = a_y sin(2 theta)`, `2 a_x` by `2 a_y` in size, one loop per
    /// `period`, after a smooth speed ramp (P8).
    FigureEight {
        /// Centre (m).
        center: Vec3,
        /// Half-width along x (m).
        a_x: f64,
        /// Half-width along y (m).
        a_y: f64,
        /// Period (s).
        period: f64,
        /// Speed ramp (s).
        ramp: f64,
        /// Heading (rad).
        psi: f64,
    },
    /// Waypoints joined by rest-to-rest degree-9 segments (P7).
    Waypoints(WaypointPath),
}

impl PositionReference {
    /// The project's standard figure-eight: 2 m x 1 m, period 10 s, at `center`, with a one-period ramp.
    pub fn figure_eight(center: Vec3) -> Self {
        Self::figure_eight_with_period(center, 10.0)
    }

    /// The standard figure-eight flown in `period` seconds, with a ramp of one period.
    pub fn figure_eight_with_period(center: Vec3, period: f64) -> Self {
        PositionReference::FigureEight {
            center,
            a_x: 1.0,
            a_y: 0.5,
            period,
            ramp: period,
            psi: 0.0,
        }
    }

    /// The flat output at time `t` (s).
    pub fn at(&self, t: f64) -> FlatOutput {
        match self {
            PositionReference::Hold { x, psi } => FlatOutput::at_rest(*x, *psi),
            PositionReference::Step {
                from,
                to,
                t_step,
                psi,
            } => FlatOutput::at_rest(if t >= *t_step { *to } else { *from }, *psi),
            PositionReference::Circle {
                center,
                radius,
                period,
                ramp,
                psi,
            } => {
                let th = ramped_phase(t, 2.0 * PI / period, *ramp);
                let (s, c) = (sin(th[0]), cos(th[0]));
                let r = *radius;
                let p = [
                    Vec3::new(r * c, r * s, 0.0),
                    Vec3::new(-r * s, r * c, 0.0),
                    Vec3::new(-r * c, -r * s, 0.0),
                    Vec3::new(r * s, -r * c, 0.0),
                    Vec3::new(r * c, r * s, 0.0),
                ];
                periodic(*center, compose(p, th), *psi)
            }
            PositionReference::FigureEight {
                center,
                a_x,
                a_y,
                period,
                ramp,
                psi,
            } => {
                let th = ramped_phase(t, 2.0 * PI / period, *ramp);
                let (s1, c1) = (sin(th[0]), cos(th[0]));
                let (s2, c2) = (sin(2.0 * th[0]), cos(2.0 * th[0]));
                let (ax, ay) = (*a_x, *a_y);
                let p = [
                    Vec3::new(ax * s1, ay * s2, 0.0),
                    Vec3::new(ax * c1, 2.0 * ay * c2, 0.0),
                    Vec3::new(-ax * s1, -4.0 * ay * s2, 0.0),
                    Vec3::new(-ax * c1, -8.0 * ay * c2, 0.0),
                    Vec3::new(ax * s1, 16.0 * ay * s2, 0.0),
                ];
                periodic(*center, compose(p, th), *psi)
            }
            PositionReference::Waypoints(w) => w.at(t),
        }
    }

    /// Checks the reference against the law's limits: finite values in documented ranges,
    /// and a peak acceleration whose tilt stays below `tilt_max` (rad) with gravity `g`.
    pub fn validate(&self, g: f64, tilt_max: f64) -> Result<(), ReferenceError> {
        let limit = g * crate::math::tan(tilt_max);
        let fin = |name: &'static str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(ReferenceError::Range {
                    field: name,
                    value: v,
                    lo,
                    hi,
                })
            }
        };
        let point = |name: &'static str, x: &Vec3| -> Result<(), ReferenceError> {
            for c in x.iter() {
                fin(name, *c, -MAX_COORD, MAX_COORD)?;
            }
            Ok(())
        };
        let accel = |a: f64| {
            if a > limit {
                Err(ReferenceError::Infeasible {
                    accel: a,
                    limit,
                    tilt_max_deg: tilt_max.to_degrees(),
                })
            } else {
                Ok(())
            }
        };
        match self {
            PositionReference::Hold { x, psi } => {
                point("x", x)?;
                fin("psi", *psi, -10.0 * PI, 10.0 * PI)
            }
            PositionReference::Step {
                from,
                to,
                t_step,
                psi,
                ..
            } => {
                point("from", from)?;
                point("to", to)?;
                fin("t_step", *t_step, 0.0, 1e6)?;
                fin("psi", *psi, -10.0 * PI, 10.0 * PI)
            }
            PositionReference::Circle {
                center,
                radius,
                period,
                ramp,
                psi,
            } => {
                point("center", center)?;
                fin("radius", *radius, 0.0, 100.0)?;
                fin("period", *period, PERIOD_RANGE.0, PERIOD_RANGE.1)?;
                fin("ramp", *ramp, 0.0, 1e4)?;
                fin("psi", *psi, -10.0 * PI, 10.0 * PI)?;
                let w = 2.0 * PI / period;
                accel(radius * w * w + radius * w * ramp_rate(*ramp))
            }
            PositionReference::FigureEight {
                center,
                a_x,
                a_y,
                period,
                ramp,
                psi,
            } => {
                point("center", center)?;
                fin("a_x", *a_x, 0.0, 100.0)?;
                fin("a_y", *a_y, 0.0, 100.0)?;
                fin("period", *period, PERIOD_RANGE.0, PERIOD_RANGE.1)?;
                fin("ramp", *ramp, 0.0, 1e4)?;
                fin("psi", *psi, -10.0 * PI, 10.0 * PI)?;
                let w = 2.0 * PI / period;
                accel(
                    hypot2(*a_x, 4.0 * a_y) * w * w
                        + hypot2(*a_x, 2.0 * a_y) * w * ramp_rate(*ramp),
                )
            }
            PositionReference::Waypoints(w) => w.check_tilt(g, tilt_max),
        }
    }
}

fn hypot2(a: f64, b: f64) -> f64 {
    sqrt(a * a + b * b)
}

/// `max theta'' / omega` over the speed ramp of (P8): `max sigma' / ramp`, with
/// `max sigma' = 35/16` at `u = 1/2`. A periodic reference's peak acceleration is at most
/// `|p''| omega^2 + |p'| omega max sigma' / ramp` (P9). Without a ramp the speed jumps at
/// `t = 0` and only the steady term counts.
fn ramp_rate(ramp: f64) -> f64 {
    if ramp > 0.0 {
        35.0 / 16.0 / ramp
    } else {
        0.0
    }
}

/// Largest coordinate a reference may name (m).
pub const MAX_COORD: f64 = 1e4;

/// The range of a periodic reference's period (s): the circle's and the figure-eight's.
pub const PERIOD_RANGE: (f64, f64) = (0.5, 1e4);

fn periodic(center: Vec3, d: [Vec3; 5], psi: f64) -> FlatOutput {
    FlatOutput {
        x: center + d[0],
        v: d[1],
        a: d[2],
        jerk: d[3],
        snap: d[4],
        psi,
        psi_dot: 0.0,
        psi_ddot: 0.0,
    }
}

/// A reference that no law within its limits can follow, or a bad value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReferenceError {
    /// A value is not finite or outside its range.
    Range {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// The reference's peak acceleration needs more tilt than the law allows.
    Infeasible {
        /// Peak horizontal acceleration (m/s^2).
        accel: f64,
        /// `g tan(tilt_max)` (m/s^2).
        limit: f64,
        /// The tilt limit (deg).
        tilt_max_deg: f64,
    },
    /// A waypoint file problem.
    Waypoint {
        /// Index of the waypoint (0-based; shown 1-based: the first is "waypoint 1").
        index: usize,
        /// What is wrong.
        problem: &'static str,
    },
}

impl fmt::Display for ReferenceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReferenceError::Range {
                field,
                value,
                lo,
                hi,
            } => write!(
                f,
                "reference `{field}` = {value} must be finite and in [{lo}, {hi}]"
            ),
            ReferenceError::Infeasible {
                accel,
                limit,
                tilt_max_deg,
            } => write!(
                f,
                "reference infeasible: it needs {accel:.3} m/s^2 of horizontal acceleration, more than the {limit:.3} m/s^2 the tilt limit of {tilt_max_deg:.1} deg allows; slow it down (longer period or segment times) or shrink it"
            ),
            ReferenceError::Waypoint { index, problem } => {
                write!(f, "waypoint {}: {problem}", index + 1)
            }
        }
    }
}

impl core::error::Error for ReferenceError {}

mod shaper;
mod waypoints;
pub use shaper::{ShapeLimits, Shaper, ShapingConfig, MAX_TRIES, SHAPER_STATE_LEN, STEP9_PEAKS};
pub use waypoints::{Waypoint, WaypointPath, MAX_WAYPOINTS, SMOOTHSTEP9_PEAK_ACCEL};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::so3::vee;

    const G: f64 = 9.8;

    /// Body rates of `R(t)` by central differences: `vee(R^T R_dot)`.
    fn fd_omega(f: &dyn Fn(f64) -> Mat3, t: f64, h: f64) -> Vec3 {
        let r = f(t);
        let rd = (f(t + h) - f(t - h)) / (2.0 * h);
        vee(&(r.transpose() * rd))
    }

    fn check_flatness(reference: &PositionReference, times: &[f64]) {
        let att = |t: f64| attitude_of(&reference.at(t), G).unwrap();
        for &t in times {
            let a = att(t);
            // the thrust axis carries the specific force
            let f = reference.at(t).a + Vec3::new(0.0, 0.0, G);
            assert!((a.r.column(2) * a.thrust_acc - f).norm() < 1e-12);
            assert!((a.r.transpose() * a.r - Mat3::identity()).norm() < 1e-12);
            let h = 1e-4;
            let w = fd_omega(&|s| att(s).r, t, h);
            assert!((w - a.omega).norm() < 1e-6, "t={t}: {w} vs {}", a.omega);
            let wd = (att(t + h).omega - att(t - h).omega) / (2.0 * h);
            assert!(
                (wd - a.omega_dot).norm() < 1e-5,
                "t={t}: {wd} vs {}",
                a.omega_dot
            );
        }
    }

    #[test]
    fn flatness_matches_finite_differences_figure_eight_and_circle() {
        let times = [0.3, 2.0, 5.0, 7.7, 12.0, 13.1];
        check_flatness(&PositionReference::figure_eight(Vec3::zeros()), &times);
        check_flatness(
            &PositionReference::Circle {
                center: Vec3::new(1.0, 2.0, 0.6),
                radius: 1.5,
                period: 6.0,
                ramp: 4.0,
                psi: 0.7,
            },
            &times,
        );
    }

    #[test]
    fn flatness_with_turning_heading_matches_finite_differences() {
        let path = WaypointPath::new(&[
            Waypoint {
                x: [0.0, 0.0, 1.0],
                ..Default::default()
            },
            Waypoint {
                x: [3.0, -2.0, 2.0],
                psi_deg: 120.0,
                time: 4.0,
                hold: 1.0,
            },
            Waypoint {
                x: [3.0, 1.0, 1.0],
                psi_deg: -30.0,
                time: 3.0,
                hold: 0.0,
            },
        ])
        .unwrap();
        check_flatness(
            &PositionReference::Waypoints(path),
            &[0.5, 1.3, 2.0, 3.9, 5.5, 6.2, 7.0],
        );
    }

    #[test]
    fn derivatives_are_consistent_by_finite_differences() {
        let r = PositionReference::figure_eight(Vec3::zeros());
        let h = 1e-5;
        for t in [0.5, 3.0, 9.99, 10.01, 17.0] {
            let (a, p, m) = (r.at(t), r.at(t + h), r.at(t - h));
            let d = |x: Vec3, y: Vec3| (x - y) / (2.0 * h);
            assert!((d(p.x, m.x) - a.v).norm() < 1e-8);
            assert!((d(p.v, m.v) - a.a).norm() < 1e-7);
            assert!((d(p.a, m.a) - a.jerk).norm() < 1e-6);
            assert!((d(p.jerk, m.jerk) - a.snap).norm() < 1e-5);
        }
        // after the ramp: 2 m x 1 m, period 10 s
        let xs: Vec<Vec3> = (0..1000).map(|k| r.at(10.0 + k as f64 * 0.01).x).collect();
        let span = |i: usize| {
            xs.iter().map(|x| x[i]).fold(f64::MIN, f64::max)
                - xs.iter().map(|x| x[i]).fold(f64::MAX, f64::min)
        };
        assert!((span(0) - 2.0).abs() < 1e-3 && (span(1) - 1.0).abs() < 1e-3);
        assert!((r.at(10.0).x - r.at(20.0).x).norm() < 1e-9);
        // starts at rest
        assert_eq!(r.at(0.0).v, Vec3::zeros());
    }

    #[test]
    fn smoothstep9_is_continuous_up_to_snap() {
        let s0 = smoothstep9(0.0);
        let s1 = smoothstep9(1.0);
        let e0 = smoothstep9(1e-9);
        let e1 = smoothstep9(1.0 - 1e-9);
        for k in 0..5 {
            assert!((s0[k] - e0[k]).abs() < 1e-3, "{k}");
            assert!((s1[k] - e1[k]).abs() < 1e-3, "{k}");
        }
        let peak = (0..=10_000)
            .map(|k| smoothstep9(k as f64 / 10_000.0)[2].abs())
            .fold(0.0, f64::max);
        assert!((peak - SMOOTHSTEP9_PEAK_ACCEL).abs() < 1e-3, "{peak}");
        // derivative consistency
        let h = 1e-6;
        for u in [0.1, 0.37, 0.5, 0.81] {
            let (a, p, m) = (smoothstep9(u), smoothstep9(u + h), smoothstep9(u - h));
            for k in 0..4 {
                let fd = (p[k] - m[k]) / (2.0 * h);
                assert!(
                    (fd - a[k + 1]).abs() < 1e-4 * a[k + 1].abs().max(1.0),
                    "{u} {k}"
                );
            }
        }
    }

    #[test]
    fn hover_reference_is_level_with_zero_rates() {
        let a = attitude_of(&FlatOutput::at_rest(Vec3::new(1.0, 2.0, 3.0), 0.0), G).unwrap();
        assert!((a.r - Mat3::identity()).norm() < 1e-15);
        assert_eq!(a.omega, Vec3::zeros());
        assert_eq!(a.omega_dot, Vec3::zeros());
        assert_eq!(a.thrust_acc, G);
    }

    #[test]
    fn free_fall_and_bad_references_are_errors() {
        let mut f = FlatOutput::default();
        f.a.z = -G;
        assert_eq!(attitude_of(&f, G), Err(FlatError::FreeFall));
        f.a.z = f64::NAN;
        assert_eq!(attitude_of(&f, G), Err(FlatError::NonFinite));
        let fast = PositionReference::FigureEight {
            center: Vec3::zeros(),
            a_x: 5.0,
            a_y: 3.0,
            period: 3.0,
            ramp: 3.0,
            psi: 0.0,
        };
        let e = fast.validate(G, 25f64.to_radians()).unwrap_err();
        assert!(matches!(e, ReferenceError::Infeasible { .. }), "{e}");
        assert!(e.to_string().contains("tilt limit"));
        let e = WaypointPath::new(&[
            Waypoint::default(),
            Waypoint {
                x: [1.0, f64::NAN, 0.0],
                time: 2.0,
                ..Default::default()
            },
        ])
        .unwrap_err();
        assert_eq!(
            e,
            ReferenceError::Waypoint {
                index: 1,
                problem: "x must be three finite coordinates within 1e4 m"
            }
        );
        assert!(WaypointPath::new(&[]).is_err());
    }

    #[test]
    fn waypoint_paths_check_their_feasibility_against_the_tilt_limit() {
        let w = |x: [f64; 3], time: f64, hold: f64| Waypoint {
            x,
            time,
            hold,
            ..Default::default()
        };
        let feasible = |pts: &[Waypoint], tilt: f64| {
            PositionReference::Waypoints(WaypointPath::new(pts).unwrap()).validate(G, tilt)
        };
        let p = WaypointPath::new(&[w([0.0, 0.0, 0.6], 0.0, 0.0), w([2.0, 0.0, 0.6], 4.0, 1.0)])
            .unwrap();
        assert_eq!(p.points().len(), 2);
        assert_eq!(p.duration(), 5.0);
        assert_eq!(p.at(100.0).x, Vec3::new(2.0, 0.0, 0.6));
        // horizontally feasible alone (2 m in 2.2 s: 3.87 m/s^2 against 4.57), but not while
        // descending 3 m in the same segment (the downward 5.8 m/s^2 leaves 1.9 m/s^2)
        let tilt = 25f64.to_radians();
        let level = [w([0.0, 0.0, 4.0], 0.0, 0.0), w([2.0, 0.0, 4.0], 2.2, 0.0)];
        let slanted = [w([0.0, 0.0, 4.0], 0.0, 0.0), w([2.0, 0.0, 1.0], 2.2, 0.0)];
        assert!(feasible(&level, tilt).is_ok());
        let e = feasible(&slanted, tilt).unwrap_err();
        assert!(matches!(e, ReferenceError::Infeasible { .. }), "{e}");
        let fast = [w([0.0, 0.0, 0.6], 0.0, 0.0), w([20.0, 0.0, 0.6], 1.0, 0.0)];
        assert!(feasible(&fast, 0.4).is_err());
    }
}
