//! Altitude control, section 5 (eqs. 31-35).

use crate::params::Params;
use crate::so3::Mat3;
use core::fmt;

/// The desired altitude trajectory at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AltitudeReference {
    /// Desired altitude `z_d` (m, NWU: up positive).
    pub z_d: f64,
    /// Desired vertical velocity `v_zd` (m/s).
    pub v_zd: f64,
    /// Desired vertical acceleration `v_zd_dot` (m/s^2).
    pub a_zd: f64,
}

/// Eq. (33) divides by `e3^T R e3`; it is only defined on
/// `Gamma = {R | e3^T R e3 > 0}` (the note after Proposition 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrustAxisNotUp {
    /// The offending `e3^T R e3` (cosine of the tilt of body z from vertical).
    pub cos_tilt: f64,
    /// The threshold (`Params::min_cos_tilt`).
    pub min_cos_tilt: f64,
}

impl fmt::Display for ThrustAxisNotUp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "altitude control undefined: e3^T R e3 = {:.4} <= {:.4} (body z axis not pointing up)",
            self.cos_tilt, self.min_cos_tilt
        )
    }
}

impl core::error::Error for ThrustAxisNotUp {}

/// Altitude law, eq. (33):
/// `F_z = (m (g + v_zd_dot - k_v e_v - k_z e_z) - e3^T R e1 F_x) / (e3^T R e3)`,
/// with `e_z = z - z_d`, `e_v = v_z - v_zd` (eq. 32) and `F_x = tau_2 / l_p` (eq. 12).
/// Gives the closed loop `e_v_dot = -k_v e_v - k_z e_z` (eq. 34).
///
/// Returns [`ThrustAxisNotUp`] instead of dividing by (almost) zero when
/// `e3^T R e3 <= min_cos_tilt`.
pub fn altitude(
    p: &Params,
    r: &Mat3,
    z: f64,
    v_z: f64,
    reference: &AltitudeReference,
    tau_2: f64,
) -> Result<f64, ThrustAxisNotUp> {
    let r33 = r[(2, 2)]; // e3^T R e3
    let r31 = r[(2, 0)]; // e3^T R e1
                         // also catches a NaN entry
    if r33.is_nan() || r33 <= p.min_cos_tilt {
        return Err(ThrustAxisNotUp {
            cos_tilt: r33,
            min_cos_tilt: p.min_cos_tilt,
        });
    }
    let e_z = z - reference.z_d;
    let e_v = v_z - reference.v_zd;
    let f_x = tau_2 / p.l_p; // (12)
    Ok((p.m * (p.g + reference.a_zd - p.k_v * e_v - p.k_z * e_z) - r31 * f_x) / r33)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::so3::rot_x;

    #[test]
    fn hover_gives_weight() {
        let p = Params::PAPER;
        let reference = AltitudeReference {
            z_d: 0.6,
            ..Default::default()
        };
        let f = altitude(&p, &Mat3::identity(), 0.6, 0.0, &reference, 0.0).unwrap();
        assert_eq!(f, p.m * p.g);
    }

    #[test]
    fn tilted_body_thrusts_more_and_inverted_is_a_fault() {
        let p = Params::PAPER;
        let r = rot_x(0.5);
        let f = altitude(&p, &r, 0.0, 0.0, &AltitudeReference::default(), 0.0).unwrap();
        assert!((f - p.m * p.g / 0.5f64.cos()).abs() < 1e-12);
        let e = altitude(
            &p,
            &rot_x(1.6),
            0.0,
            0.0,
            &AltitudeReference::default(),
            0.0,
        )
        .unwrap_err();
        assert!(e.cos_tilt < 0.0);
    }
}
