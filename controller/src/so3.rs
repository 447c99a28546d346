//! The SO(3) toolkit: hat / vee (eqs. 8-9), exponential and logarithm maps, projection
//! onto SO(3), ZYX Euler angles and the Euler-rate kinematics.
//!
//! Conventions (docs/conventions.md): frames are NWU, right-handed, z up; `R` maps body
//! to inertial; Euler angles are ZYX, `R = Rz(psi) Ry(theta) Rx(phi)`.

use crate::math::{abs, atan2, clamp, cos, sin, sqrt};
use nalgebra::{Matrix3, Vector3};

/// A 3-vector of `f64`.
pub type Vec3 = Vector3<f64>;
/// A 3x3 matrix of `f64`.
pub type Mat3 = Matrix3<f64>;

/// Hat map `R^3 -> so(3)`, eq. (8): `hat(a) b = a x b`.
#[inline]
pub fn hat(w: &Vec3) -> Mat3 {
    Mat3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

/// Vee map `so(3) -> R^3`, eq. (9): the inverse of [`hat`]. Only the lower-left /
/// upper-right entries named in eq. (9) are read.
#[inline]
pub fn vee(c: &Mat3) -> Vec3 {
    Vec3::new(c[(2, 1)], c[(0, 2)], c[(1, 0)])
}

/// `(A - A^T)^vee`, the form in which the paper uses vee (eqs. 22, 24, 45).
#[inline]
pub fn vee_antisym(a: &Mat3) -> Vec3 {
    Vec3::new(
        a[(2, 1)] - a[(1, 2)],
        a[(0, 2)] - a[(2, 0)],
        a[(1, 0)] - a[(0, 1)],
    )
}

/// Exponential map `exp(hat(w))` (Rodrigues' formula), with its series below 0.02 rad.
#[inline]
pub fn exp(w: &Vec3) -> Mat3 {
    let (a, b) = exp_coefficients(w.norm_squared());
    let k = hat(w);
    Mat3::identity() + k * a + k * k * b
}

/// `exp(hat(w)) x` without forming the matrix: `x + a w x x + b w x (w x x)`, with the
/// coefficients of [`exp`] (two cross products instead of a 3 x 3 product).
#[inline]
pub fn exp_apply(w: &Vec3, x: &Vec3) -> Vec3 {
    let (a, b) = exp_coefficients(w.norm_squared());
    let wx = w.cross(x);
    x + wx * a + w.cross(&wx) * b
}

/// Rodrigues' coefficients `(sin(t) / t, (1 - cos t) / t^2)` for `t^2 = |w|^2`.
#[inline]
fn exp_coefficients(t2: f64) -> (f64, f64) {
    if t2 < 4e-4 {
        // t < 0.02 rad (an integrator step): the series to t^8, whose first omitted
        // terms (t^10 / 11!, t^10 / 12!) are below 3e-25, so exact to rounding, without
        // the square root, sine, cosine and divisions of the closed form
        let a =
            1.0 + t2 * (-1.0 / 6.0 + t2 * (1.0 / 120.0 + t2 * (-1.0 / 5040.0 + t2 / 362_880.0)));
        let b = 0.5
            + t2 * (-1.0 / 24.0 + t2 * (1.0 / 720.0 + t2 * (-1.0 / 40_320.0 + t2 / 3_628_800.0)));
        (a, b)
    } else {
        let t = sqrt(t2);
        (sin(t) / t, (1.0 - cos(t)) / t2)
    }
}

/// Logarithm map: the rotation vector `w` (|w| <= pi) with `exp(hat(w)) = R`.
///
/// Accurate over the whole range, including angles near pi where `sin` vanishes
/// (there the axis is read from the symmetric part of `R`).
pub fn log(r: &Mat3) -> Vec3 {
    let c = clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0);
    let anti = vee_antisym(r); // = 2 sin(t) s
    let s2 = 0.5 * anti.norm(); // sin(t) >= 0
    let t = atan2(s2, c);
    if t < 1e-6 {
        // t/(2 sin t) = 1/2 (1 + t^2/6 + ...)
        return anti * (0.5 * (1.0 + t * t / 6.0));
    }
    if c > -0.9 {
        return anti * (t / (2.0 * s2));
    }
    // Near pi: R + R^T = 2 cos(t) I + 2 (1 - cos t) s s^T.
    let sym = (r + r.transpose()) * 0.5;
    let d = Vec3::new(sym[(0, 0)], sym[(1, 1)], sym[(2, 2)]) - Vec3::repeat(c);
    let i = if d.x >= d.y && d.x >= d.z {
        0
    } else if d.y >= d.z {
        1
    } else {
        2
    };
    let mut col: Vec3 = sym.column(i).into_owned();
    col[i] -= c;
    let mut s = col / col.norm();
    if s.dot(&anti) < 0.0 {
        s = -s;
    }
    s * t
}

/// Most iterations of the eigen-solver in [`project`] (and of its power-iteration
/// fallback): the work of a projection is bounded whatever the input.
pub const PROJECT_MAX_ITER: usize = 100;

/// The closest rotation to `m` in the Frobenius norm: the rotation `R` that maximises
/// `tr(R^T m)`, found as the unit quaternion of the largest eigenvalue of the symmetric
/// 4 x 4 matrix `N(m)` with `q^T N q = tr(R(q)^T m)` (Horn 1987; Bar-Itzhack 2000). Used to
/// re-project a numerically drifted rotation.
///
/// Bounded for every input: `m` is first scaled by its largest entry (the closest rotation
/// of `c m` is that of `m` for `c > 0`), so entries of 1e300 or 1e-300 do not overflow or
/// underflow; the eigen-solver stops after [`PROJECT_MAX_ITER`] sweeps, then a bounded
/// power iteration takes over. A matrix with a non-finite entry, or zero, gives the
/// identity. (Mueller's method, used before, never returned on a finite matrix with one
/// entry of 1e18: its perturbation loop waits for a change below the rounding of `|m|^2`.)
pub fn project(m: &Mat3) -> Mat3 {
    let s = m.iter().fold(0.0f64, |a, x| a.max(abs(*x)));
    if !s.is_finite() || s == 0.0 || m.iter().any(|x| !x.is_finite()) {
        return Mat3::identity();
    }
    let a = m / s;
    let (m00, m01, m02) = (a[(0, 0)], a[(0, 1)], a[(0, 2)]);
    let (m10, m11, m12) = (a[(1, 0)], a[(1, 1)], a[(1, 2)]);
    let (m20, m21, m22) = (a[(2, 0)], a[(2, 1)], a[(2, 2)]);
    // quaternion order (w, x, y, z)
    #[rustfmt::skip]
    let n = nalgebra::Matrix4::new(
        m00 + m11 + m22, m21 - m12, m02 - m20, m10 - m01,
        m21 - m12, m00 - m11 - m22, m01 + m10, m02 + m20,
        m02 - m20, m01 + m10, -m00 + m11 - m22, m12 + m21,
        m10 - m01, m02 + m20, m12 + m21, -m00 - m11 + m22,
    );
    let q = match nalgebra::SymmetricEigen::try_new(n, f64::EPSILON, PROJECT_MAX_ITER) {
        Some(e) => {
            let mut k = 0;
            for i in 1..4 {
                if e.eigenvalues[i] > e.eigenvalues[k] {
                    k = i;
                }
            }
            e.eigenvectors.column(k).into_owned()
        }
        None => {
            // power iteration on N + c I (c >= |N|, so positive semi-definite)
            let c = n.norm() + 1.0;
            let shifted = n + nalgebra::Matrix4::identity() * c;
            let mut q = nalgebra::Vector4::new(1.0, 0.0, 0.0, 0.0);
            for _ in 0..PROJECT_MAX_ITER {
                let next = shifted * q;
                let len = next.norm();
                if !(len.is_finite() && len > 0.0) {
                    break;
                }
                q = next / len;
            }
            q
        }
    };
    let len = q.norm();
    if !(len.is_finite() && len > 0.0) {
        return Mat3::identity();
    }
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q[0] / len,
        q[1] / len,
        q[2] / len,
        q[3] / len,
    ));
    q.to_rotation_matrix().into_inner()
}

/// `|R^T R - I|_F + |det R - 1|`: how far `r` is from SO(3).
pub fn orthogonality_error(r: &Mat3) -> f64 {
    (r.transpose() * r - Mat3::identity()).norm() + abs(r.determinant() - 1.0)
}

/// Rotation about x by `a` (roll).
pub fn rot_x(a: f64) -> Mat3 {
    let (s, c) = (sin(a), cos(a));
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation about y by `a`, eq. (10) (the servo tilt `R_Y(beta)`).
pub fn rot_y(a: f64) -> Mat3 {
    let (s, c) = (sin(a), cos(a));
    Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Rotation about z by `a` (yaw).
pub fn rot_z(a: f64) -> Mat3 {
    let (s, c) = (sin(a), cos(a));
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// ZYX Euler angles (radians): roll `phi` about x, pitch `theta` about y, yaw `psi` about z.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Euler {
    /// Roll (rad).
    pub phi: f64,
    /// Pitch (rad).
    pub theta: f64,
    /// Yaw (rad).
    pub psi: f64,
}

impl Euler {
    /// Euler angles from roll, pitch, yaw in radians.
    pub const fn new(phi: f64, theta: f64, psi: f64) -> Self {
        Self { phi, theta, psi }
    }

    /// The angles as a vector `[phi, theta, psi]`.
    pub fn to_vec(self) -> Vec3 {
        Vec3::new(self.phi, self.theta, self.psi)
    }

    /// `R = Rz(psi) Ry(theta) Rx(phi)`.
    pub fn to_rotation(self) -> Mat3 {
        let (sf, cf) = (sin(self.phi), cos(self.phi));
        let (st, ct) = (sin(self.theta), cos(self.theta));
        let (sp, cp) = (sin(self.psi), cos(self.psi));
        Mat3::new(
            cp * ct,
            cp * st * sf - sp * cf,
            cp * st * cf + sp * sf,
            sp * ct,
            sp * st * sf + cp * cf,
            sp * st * cf - cp * sf,
            -st,
            ct * sf,
            ct * cf,
        )
    }

    /// ZYX angles of a rotation matrix, `theta` in `[-pi/2, pi/2]`. At gimbal lock
    /// (`|theta| = pi/2`) roll is set to zero and the rotation is carried by yaw.
    pub fn from_rotation(r: &Mat3) -> Self {
        let st = clamp(-r[(2, 0)], -1.0, 1.0);
        let theta = crate::math::asin(st);
        if abs(st) > 1.0 - 1e-12 {
            // r01 = -sin(psi - s*phi) ... choose phi = 0.
            let psi = atan2(-r[(0, 1)], r[(1, 1)]);
            return Self::new(0.0, theta, psi);
        }
        Self::new(
            atan2(r[(2, 1)], r[(2, 2)]),
            theta,
            atan2(r[(1, 0)], r[(0, 0)]),
        )
    }
}

/// The matrix `W(phi, theta)` of the ZYX kinematics, `Omega = W eta_dot` with
/// `eta = [phi, theta, psi]` (body angular velocity from Euler rates).
pub fn euler_rate_matrix(e: Euler) -> Mat3 {
    let (sf, cf) = (sin(e.phi), cos(e.phi));
    let (st, ct) = (sin(e.theta), cos(e.theta));
    Mat3::new(1.0, 0.0, -st, 0.0, cf, sf * ct, 0.0, -sf, cf * ct)
}

/// Body angular velocity from Euler angles and their rates: `Omega = W(eta) eta_dot`.
pub fn euler_rates_to_body(e: Euler, eta_dot: &Vec3) -> Vec3 {
    euler_rate_matrix(e) * eta_dot
}

/// Body angular acceleration from the Euler angles, rates and accelerations:
/// `Omega_dot = W eta_ddot + W_dot eta_dot` (the time derivative of the ZYX kinematics).
pub fn euler_accel_to_body(e: Euler, eta_dot: &Vec3, eta_ddot: &Vec3) -> Vec3 {
    let (sf, cf) = (sin(e.phi), cos(e.phi));
    let (st, ct) = (sin(e.theta), cos(e.theta));
    let (fd, td) = (eta_dot.x, eta_dot.y);
    let w_dot = Mat3::new(
        0.0,
        0.0,
        -ct * td,
        0.0,
        -sf * fd,
        cf * ct * fd - sf * st * td,
        0.0,
        -cf * fd,
        -sf * ct * fd - cf * st * td,
    );
    euler_rate_matrix(e) * eta_ddot + w_dot * eta_dot
}

/// Euler rates from the body angular velocity: `eta_dot = W^-1 Omega`.
/// `None` at gimbal lock (`|cos theta| < 1e-9`), where ZYX rates are undefined.
pub fn body_to_euler_rates(e: Euler, omega: &Vec3) -> Option<Vec3> {
    let (sf, cf) = (sin(e.phi), cos(e.phi));
    let ct = cos(e.theta);
    if abs(ct) < 1e-9 {
        return None;
    }
    let tt = crate::math::tan(e.theta);
    let (p, q, r) = (omega.x, omega.y, omega.z);
    Some(Vec3::new(
        p + (sf * q + cf * r) * tt,
        cf * q - sf * r,
        (sf * q + cf * r) / ct,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        (a - b).norm() < tol
    }

    #[test]
    fn hat_matches_cross_product_and_vee_inverts_it() {
        let a = Vec3::new(0.3, -1.2, 2.5);
        let b = Vec3::new(-0.7, 0.4, 1.1);
        assert!((hat(&a) * b - a.cross(&b)).norm() < 1e-15);
        assert_eq!(vee(&hat(&a)), a);
        assert_eq!(vee_antisym(&hat(&a)), a * 2.0);
    }

    #[test]
    fn exp_of_axis_angle_is_the_elementary_rotation() {
        assert!(close(&exp(&Vec3::new(0.7, 0.0, 0.0)), &rot_x(0.7), 1e-15));
        assert!(close(&exp(&Vec3::new(0.0, -1.3, 0.0)), &rot_y(-1.3), 1e-15));
        assert!(close(&exp(&Vec3::new(0.0, 0.0, 3.0)), &rot_z(3.0), 1e-15));
        // small-angle branch against nalgebra's own exponential
        let w = Vec3::new(3e-5, -2e-5, 1e-5);
        let reference = nalgebra::Rotation3::new(w).into_inner();
        assert!(close(&exp(&w), &reference, 1e-15));
    }

    #[test]
    fn the_series_branch_is_the_closed_form_to_rounding_and_exp_apply_is_exp_times_x() {
        // either side of the 0.02 rad switch and well inside it, along a skew axis, against
        // nalgebra's exponential (its own closed form)
        let axis = Vec3::new(0.48, -0.6, 0.64);
        let x = Vec3::new(0.3, 9.81, -1.7);
        for t in [
            1e-12,
            1e-6,
            1e-3,
            0.0199,
            0.019_999_999,
            0.020_000_001,
            0.03,
            1.0,
        ] {
            let w = axis * t;
            let reference = nalgebra::Rotation3::new(w).into_inner();
            assert!(close(&exp(&w), &reference, 3e-16), "t = {t}");
            let r = exp(&w);
            assert!(
                (r.transpose() * r - Mat3::identity()).norm() < 3e-16,
                "t = {t}"
            );
            assert!(
                (exp_apply(&w, &x) - reference * x).norm() < 1e-14,
                "t = {t}"
            );
        }
    }

    #[test]
    fn log_inverts_exp_across_the_whole_range_including_near_pi() {
        for &t in &[
            0.0,
            1e-9,
            1e-5,
            0.3,
            1.5,
            2.6,
            3.0,
            3.1,
            core::f64::consts::PI - 1e-5,
        ] {
            let axis = Vec3::new(0.2, -0.5, 0.84).normalize();
            let w = axis * t;
            let back = log(&exp(&w));
            assert!((back - w).norm() < 1e-9, "t = {t}: {back:?} vs {w:?}");
        }
    }

    #[test]
    fn euler_round_trip_and_composition_order() {
        let e = Euler::new(0.3, -0.4, 2.0);
        let r = e.to_rotation();
        assert!(close(
            &r,
            &(rot_z(e.psi) * rot_y(e.theta) * rot_x(e.phi)),
            1e-15
        ));
        let back = Euler::from_rotation(&r);
        assert!((back.to_vec() - e.to_vec()).norm() < 1e-14);
    }

    #[test]
    fn euler_rates_round_trip() {
        let e = Euler::new(0.2, 0.5, -1.0);
        let eta_dot = Vec3::new(0.3, -0.2, 0.7);
        let omega = euler_rates_to_body(e, &eta_dot);
        let back = body_to_euler_rates(e, &omega).unwrap();
        assert!((back - eta_dot).norm() < 1e-14);
        assert!(
            body_to_euler_rates(Euler::new(0.0, core::f64::consts::FRAC_PI_2, 0.0), &omega)
                .is_none()
        );
    }

    #[test]
    fn projection_recovers_a_perturbed_rotation() {
        let r = Euler::new(0.4, 0.1, -2.2).to_rotation();
        let noisy = r + Mat3::new(1e-4, -2e-4, 0.0, 3e-5, 0.0, 1e-4, 0.0, -5e-5, 2e-4);
        let p = project(&noisy);
        assert!(orthogonality_error(&p) < 1e-13);
        assert!((p - r).norm() < 1e-3);
        assert!(close(&project(&r), &r, 1e-14));
    }

    #[test]
    fn projection_is_bounded_and_exact_for_huge_and_tiny_entries() {
        // before: never returned on a finite matrix with one entry of 1e18
        let mut m = Mat3::identity();
        m[(0, 1)] = 1e18;
        let p = project(&m);
        assert!(orthogonality_error(&p) < 1e-12, "{p}");
        let r = Euler::new(0.3, -0.7, 2.0).to_rotation();
        for scale in [1e-300, 1e-150, 1e-20, 1.0, 1e20, 1e150, 1e300] {
            let p = project(&(r * scale));
            assert!(close(&p, &r, 1e-13), "scale {scale}: {p}");
        }
        // a reflection and a singular matrix still give a rotation
        for m in [
            Mat3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
            Mat3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 3.0, 6.0, 9.0),
            Mat3::zeros(),
        ] {
            assert!(orthogonality_error(&project(&m)) < 1e-12);
        }
        assert_eq!(project(&Mat3::from_element(f64::NAN)), Mat3::identity());
    }

    /// The projection maximises `tr(R^T m)` (hence minimises `|m - R|_F`) over rotations:
    /// checked against the rotations near it, for random finite matrices of any scale.
    #[test]
    fn projection_property_random_scales() {
        let mut state = 0x2545F4914F6CDD1Du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for case in 0..2000 {
            let mut m = Mat3::from_fn(|_, _| next());
            // one entry huge or tiny, the rest ordinary
            let e = 10f64.powi((next() * 300.0) as i32);
            m[(case % 3, (case / 3) % 3)] *= e;
            let p = project(&m);
            assert!(orthogonality_error(&p) < 1e-12, "{m} -> {p}");
            let s = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let score = |r: &Mat3| (r.transpose() * (m / s)).trace();
            let best = score(&p);
            for axis in [Vec3::x(), Vec3::y(), Vec3::z()] {
                for d in [1e-4, -1e-4] {
                    let q = p * exp(&(axis * d));
                    assert!(score(&q) <= best + 1e-12, "{m}: not a maximum");
                }
            }
        }
    }
}
