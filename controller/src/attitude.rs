//! Geometric attitude tracking on SO(3), section 4 (eqs. 18-27).

use crate::params::Params;
use crate::so3::{hat, vee_antisym, Mat3, Vec3};

/// The desired attitude trajectory at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeReference {
    /// Desired attitude `R_d`.
    pub r_d: Mat3,
    /// Desired body angular velocity `Omega_d` (`R_d_dot = R_d hat(Omega_d)`).
    pub omega_d: Vec3,
    /// Its time derivative `Omega_d_dot`.
    pub omega_d_dot: Vec3,
}

impl Default for AttitudeReference {
    fn default() -> Self {
        Self {
            r_d: Mat3::identity(),
            omega_d: Vec3::zeros(),
            omega_d_dot: Vec3::zeros(),
        }
    }
}

/// Tracking errors of eqs. (18), (21), (22).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeErrors {
    /// `e_R = (R_e - R_e^T)^vee` with `R_e = R_d^T R`, eq. (22). Note: the paper has no
    /// factor 1/2 here (Lee's papers do); its gains `k_R` are for this definition.
    pub e_r: Vec3,
    /// `e_Omega = Omega - R^T R_d Omega_d`, eq. (18).
    pub e_omega: Vec3,
    /// `Psi = tr(I - R_e)`, eq. (21): 0 at `R = R_d`, 4 at a half-turn error.
    pub psi: f64,
    /// `R_e = R_d^T R`, eq. (18).
    pub r_e: Mat3,
}

/// Computes `R_e`, `e_R`, `e_Omega` and `Psi` (eqs. 18, 21, 22).
pub fn errors(r: &Mat3, omega: &Vec3, reference: &AttitudeReference) -> AttitudeErrors {
    let r_e = reference.r_d.transpose() * r; // (18)
    AttitudeErrors {
        e_r: vee_antisym(&r_e),                               // (22)
        e_omega: omega - r_e.transpose() * reference.omega_d, // (18)
        psi: 3.0 - r_e.trace(),                               // (21)
        r_e,
    }
}

/// The output of the geometric law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeCommand {
    /// Control torque `tau_ext` (N m), eq. (27).
    pub tau: Vec3,
    /// The errors it was computed from.
    pub errors: AttitudeErrors,
}

/// Geometric attitude tracking law, eq. (27):
/// `tau = -k_R e_R - k_Omega e_Omega + Omega x J Omega + J (R_e^T Omega_d_dot - hat(e_Omega) R_e^T Omega_d)`.
///
/// With it the error dynamics become `J e_Omega_dot = -k_R e_R - k_Omega e_Omega` (eq. 28),
/// almost-globally asymptotically stable (Proposition 2).
pub fn geometric(
    p: &Params,
    r: &Mat3,
    omega: &Vec3,
    reference: &AttitudeReference,
) -> AttitudeCommand {
    let e = errors(r, omega, reference);
    let j = Vec3::from(p.inertia);
    let k_r = Vec3::from(p.k_r);
    let k_w = Vec3::from(p.k_omega);
    let rt_wd = e.r_e.transpose() * reference.omega_d;
    let feedforward = (e.r_e.transpose() * reference.omega_d_dot) - hat(&e.e_omega) * rt_wd;
    let tau = -k_r.component_mul(&e.e_r) - k_w.component_mul(&e.e_omega)
        + omega.cross(&j.component_mul(omega))
        + j.component_mul(&feedforward);
    AttitudeCommand { tau, errors: e }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::so3::{exp, Euler};

    #[test]
    fn zero_state_gives_zero_torque() {
        let c = geometric(
            &Params::PAPER,
            &Mat3::identity(),
            &Vec3::zeros(),
            &AttitudeReference::default(),
        );
        assert_eq!(c.tau, Vec3::zeros());
        assert_eq!(c.errors.psi, 0.0);
    }

    #[test]
    fn error_function_properties_eq_21() {
        // Psi = 2 (1 - cos k) for a rotation by k (property 3), 4 at a half turn.
        let r = exp(&(Vec3::new(1.0, 2.0, -0.5).normalize() * 1.2));
        let e = errors(&r, &Vec3::zeros(), &AttitudeReference::default());
        assert!((e.psi - 2.0 * (1.0 - 1.2f64.cos())).abs() < 1e-14);
        let half = exp(&Vec3::new(0.0, 0.0, core::f64::consts::PI));
        assert!(
            (errors(&half, &Vec3::zeros(), &AttitudeReference::default()).psi - 4.0).abs() < 1e-14
        );
    }

    #[test]
    fn e_r_is_the_gradient_of_psi_eq_22() {
        // D_R Psi . R hat(eta) = e_R . eta, checked by a central difference.
        let r_d = Euler::new(0.1, 0.3, -0.2).to_rotation();
        let r = Euler::new(-0.4, 0.2, 0.5).to_rotation();
        let reference = AttitudeReference {
            r_d,
            ..Default::default()
        };
        let e_r = errors(&r, &Vec3::zeros(), &reference).e_r;
        let eta = Vec3::new(0.3, -0.7, 0.2);
        let h = 1e-6;
        let psi = |rr: &Mat3| errors(rr, &Vec3::zeros(), &reference).psi;
        let d = (psi(&(r * exp(&(eta * h)))) - psi(&(r * exp(&(eta * -h))))) / (2.0 * h);
        assert!((d - e_r.dot(&eta)).abs() < 1e-8, "{d} vs {}", e_r.dot(&eta));
    }
}
