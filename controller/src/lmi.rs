//! The LMI state-feedback baseline, section 6.1.2 (eqs. 37-42).
//!
//! State `X = [phi, theta, psi, phi_dot, theta_dot, psi_dot]` (eq. 38) is taken from `R`
//! and `Omega` through the ZYX kinematics; the law is `U = K X` with the paper's gain
//! (eq. 42) and, as the paper states (eq. 38, `U = tau_ext`), `tau_ext = U` is applied to
//! the nonlinear dynamics (eq. 7). For a non-zero reference this module uses
//! `U = K (X - X_d)`, which is the paper's law when `X_d = 0`.
//!
//! The paper's K cannot be re-derived from its LMI statement (docs/control-notes.md 4),
//! so it is shipped as printed and *certified* here instead: [`certify`] checks the
//! closed-loop poles of the design model (eq. 40) against `-alpha` and finds a `Q > 0`
//! that satisfies the LMI (41) with K fixed.

use crate::params::Params;
use crate::so3::{body_to_euler_rates, Euler, Mat3, Vec3};
use nalgebra::{SMatrix, SVector};

/// The gain of eq. (42), row-major 3 x 6.
pub const PAPER_K: [[f64; 6]; 3] = [
    [-8.8666, 0.0, 0.0, -8.2950, 0.0, 0.0],
    [0.0, -7.0886, 0.0, 0.0, -6.6316, 0.0],
    [0.0, 0.0, -9.4722, 0.0, 0.0, -8.8616],
];

/// The LMI constants of section 6.1.2: `alpha = 0.4`, `epsilon = 0.02`, `gamma = 0.02`.
pub const PAPER_ALPHA: f64 = 0.4;
/// See [`PAPER_ALPHA`].
pub const PAPER_EPSILON: f64 = 0.02;
/// See [`PAPER_ALPHA`].
pub const PAPER_GAMMA: f64 = 0.02;

/// 6x6 matrix.
pub type Mat6 = SMatrix<f64, 6, 6>;
/// 6x3 matrix.
pub type Mat6x3 = SMatrix<f64, 6, 3>;
/// 3x6 matrix.
pub type Mat3x6 = SMatrix<f64, 3, 6>;
/// 6-vector.
pub type Vec6 = SVector<f64, 6>;

/// The paper's gain as a matrix.
pub fn paper_k() -> Mat3x6 {
    Mat3x6::from_fn(|i, j| PAPER_K[i][j])
}

/// The LMI state `X` (eq. 38) from `R` and `Omega`; `None` at the ZYX singularity
/// (`|theta| = pi/2`) where Euler rates do not exist.
pub fn state(r: &Mat3, omega: &Vec3) -> Option<Vec6> {
    let e = Euler::from_rotation(r);
    let rates = body_to_euler_rates(e, omega)?;
    Some(Vec6::new(e.phi, e.theta, e.psi, rates.x, rates.y, rates.z))
}

/// The law `U = K (X - X_d)`; `U = tau_ext` (eq. 38).
pub fn torque(k: &Mat3x6, x: &Vec6, x_d: &Vec6) -> Vec3 {
    k * (x - x_d)
}

/// The design model of eq. (40): per-axis double integrators
/// `x_ddot = (l_i / J_i) u_i` with arms `(l_m, l_p, l_m)`.
/// (The paper prints B with five rows; the sixth is the yaw row `l_m / J_z`.)
pub fn design_model(p: &Params) -> (Mat6, Mat6x3) {
    let mut a = Mat6::zeros();
    a[(0, 3)] = 1.0;
    a[(1, 4)] = 1.0;
    a[(2, 5)] = 1.0;
    let mut b = Mat6x3::zeros();
    b[(3, 0)] = p.l_m / p.inertia[0];
    b[(4, 1)] = p.l_p / p.inertia[1];
    b[(5, 2)] = p.l_m / p.inertia[2];
    (a, b)
}

/// The outcome of [`certify`].
#[derive(Clone, Copy, Debug)]
pub struct Certificate {
    /// Largest real part of the eigenvalues of `A + B K`.
    pub max_pole_real: f64,
    /// The certifying `Q > 0` of eq. (41) (if found).
    pub q: Option<Mat6>,
    /// Largest eigenvalue of the LMI matrix of eq. (41) at `Q` (negative: feasible).
    pub lmi_max_eigenvalue: f64,
    /// Smallest eigenvalue of `Q` (positive: `Q > 0`).
    pub q_min_eigenvalue: f64,
}

impl Certificate {
    /// Poles left of `-alpha` and a strictly feasible `Q` found.
    pub fn holds(&self, alpha: f64) -> bool {
        self.max_pole_real < -alpha
            && self.q.is_some()
            && self.lmi_max_eigenvalue < 0.0
            && self.q_min_eigenvalue > 0.0
    }
}

/// Certifies a fixed gain `K` for the design model against the LMI (41):
/// `[[A_cl Q + Q A_cl^T + alpha Q + I/epsilon, Q], [Q, -I/(epsilon gamma^2)]] < 0`, `Q > 0`,
/// with `A_cl = A + B K` (`Y = K Q`).
///
/// `Q` is sought as `s Q0` where `Q0` solves the Lyapunov equation
/// `(A_cl + alpha/2 I) Q0 + Q0 (A_cl + alpha/2 I)^T = -I` (it exists and is positive
/// definite exactly when the poles lie left of `-alpha/2`), over a logarithmic grid of `s`.
/// The returned certificate holds the best `Q` and the eigenvalues that prove it.
pub fn certify(p: &Params, k: &Mat3x6, alpha: f64, epsilon: f64, gamma: f64) -> Certificate {
    let (a, b) = design_model(p);
    let a_cl = a + b * k;
    let max_pole_real = a_cl
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);

    let shifted = a_cl + Mat6::identity() * (alpha / 2.0);
    let mut best = Certificate {
        max_pole_real,
        q: None,
        lmi_max_eigenvalue: f64::INFINITY,
        q_min_eigenvalue: f64::NEG_INFINITY,
    };
    let Some(q0) = lyapunov(&shifted) else {
        return best;
    };
    let q0 = (q0 + q0.transpose()) * 0.5;
    let mut s = 1e-2;
    while s < 1e8 {
        let q = q0 * s;
        let lam = lmi_max_eigenvalue(&a_cl, &q, alpha, epsilon, gamma);
        if lam < best.lmi_max_eigenvalue {
            best.lmi_max_eigenvalue = lam;
            best.q = Some(q);
            best.q_min_eigenvalue = q.symmetric_eigenvalues().min();
        }
        s *= 1.25;
    }
    best
}

/// Largest eigenvalue of the symmetric 12 x 12 matrix of eq. (41) at `q`.
pub fn lmi_max_eigenvalue(a_cl: &Mat6, q: &Mat6, alpha: f64, epsilon: f64, gamma: f64) -> f64 {
    let tl = a_cl * q + q * a_cl.transpose() + q * alpha + Mat6::identity() / epsilon;
    let br = -Mat6::identity() / (epsilon * gamma * gamma);
    let mut m = SMatrix::<f64, 12, 12>::zeros();
    m.fixed_view_mut::<6, 6>(0, 0).copy_from(&tl);
    m.fixed_view_mut::<6, 6>(0, 6).copy_from(q);
    m.fixed_view_mut::<6, 6>(6, 0).copy_from(q);
    m.fixed_view_mut::<6, 6>(6, 6).copy_from(&br);
    let m = (m + m.transpose()) * 0.5;
    m.symmetric_eigenvalues().max()
}

/// Solves `A X + X A^T = -I` through the Kronecker form `(I (x) A + A (x) I) vec X = -vec I`.
fn lyapunov(a: &Mat6) -> Option<Mat6> {
    let mut big = SMatrix::<f64, 36, 36>::zeros();
    let id = Mat6::identity();
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                for l in 0..6 {
                    // column-major vec: index (row r, col c) -> c * 6 + r
                    big[(j * 6 + i, l * 6 + k)] += id[(j, l)] * a[(i, k)] + a[(j, l)] * id[(i, k)];
                }
            }
        }
    }
    let rhs = SVector::<f64, 36>::from_fn(|idx, _| if idx % 7 == 0 { -1.0 } else { 0.0 });
    let x = big.lu().solve(&rhs)?;
    Some(Mat6::from_column_slice(x.as_slice()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_k_gives_one_normalised_closed_loop_per_axis() {
        // docs/control-notes.md 4: K_i l_i / J_i is [-6.151, -5.754] on every axis to 1e-3
        // relative (pitch is -6.1476, -5.7513).
        let p = Params::PAPER;
        let arms = [p.l_m, p.l_p, p.l_m];
        for i in 0..3 {
            let s = arms[i] / p.inertia[i];
            assert!((PAPER_K[i][i] * s / -6.151 - 1.0).abs() < 1e-3);
            assert!((PAPER_K[i][i + 3] * s / -5.754 - 1.0).abs() < 1e-3);
        }
    }

    #[test]
    fn lyapunov_solution_satisfies_the_equation() {
        let p = Params::PAPER;
        let (a, b) = design_model(&p);
        let a_cl = a + b * paper_k();
        let x = lyapunov(&a_cl).unwrap();
        let resid = a_cl * x + x * a_cl.transpose() + Mat6::identity();
        assert!(resid.norm() < 1e-10);
    }
}
