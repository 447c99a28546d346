//! TRIAD primary attitude estimate `R_1` (eq. 43 and the construction after eq. 44).
//!
//! `R_1 = [r1 r2 r3]^T`: its rows are the inertial North, West and Up directions seen in
//! the body frame (`r_i = R^T e_i`). From specific force `acc` and the magnetometer `mag`:
//! `r3 = acc/|acc|`, `p = West = r3 x m_n / |r3 x m_n|`, `r1 = North = p x r3 / |p x r3|`,
//! `r2 = r3 x r1`. The accelerometer direction is kept exactly; the magnetometer only sets
//! the heading. (North is magnetic north unless the field vector is corrected.)

use crate::so3::{Mat3, Vec3};
use core::fmt;

/// Why TRIAD cannot build an attitude from the two vectors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TriadError {
    /// A component is NaN or infinite.
    NonFinite,
    /// The accelerometer vector is (nearly) zero: free fall or a dead sensor.
    ZeroAcceleration,
    /// The magnetometer vector is (nearly) zero.
    ZeroMagneticField,
    /// Field and gravity (nearly) parallel: no heading information.
    ParallelVectors,
}

impl fmt::Display for TriadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TriadError::NonFinite => "TRIAD input is not finite",
            TriadError::ZeroAcceleration => "TRIAD: accelerometer vector is zero",
            TriadError::ZeroMagneticField => "TRIAD: magnetometer vector is zero",
            TriadError::ParallelVectors => "TRIAD: magnetic field parallel to gravity (no heading)",
        })
    }
}

impl core::error::Error for TriadError {}

/// Smallest accepted `|r3 x m_n|` (sine of the angle between field and gravity): 1 deg.
pub const MIN_SIN_ANGLE: f64 = 0.017;

/// The TRIAD estimate `R_1` (body to inertial) from specific force and magnetic field,
/// both in the body frame. Any units; only directions matter.
pub fn triad(acc: &Vec3, mag: &Vec3) -> Result<Mat3, TriadError> {
    if !(acc.iter().all(|x| x.is_finite()) && mag.iter().all(|x| x.is_finite())) {
        return Err(TriadError::NonFinite);
    }
    let na = acc.norm();
    if na <= 1e-9 || !na.is_normal() {
        return Err(TriadError::ZeroAcceleration);
    }
    let nm = mag.norm();
    if nm <= 1e-12 || !nm.is_normal() {
        return Err(TriadError::ZeroMagneticField);
    }
    let r3 = acc / na; // Up, in body axes
    let m_n = mag / nm;
    let west = r3.cross(&m_n);
    let s = west.norm();
    if s.is_nan() || s <= MIN_SIN_ANGLE {
        return Err(TriadError::ParallelVectors);
    }
    let p = west / s;
    let r1 = p.cross(&r3); // North (unit: p is orthogonal to r3)
    let r2 = r3.cross(&r1);
    // rows r1, r2, r3 (eq. 43)
    Ok(Mat3::from_rows(&[
        r1.transpose(),
        r2.transpose(),
        r3.transpose(),
    ]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::so3::{orthogonality_error, Euler};

    #[test]
    fn level_north_facing_body_gives_identity() {
        let acc = Vec3::new(0.0, 0.0, 9.81);
        let mag = Vec3::new(0.4, 0.0, -0.1);
        let r = triad(&acc, &mag).unwrap();
        assert!((r - Mat3::identity()).norm() < 1e-15);
    }

    #[test]
    fn noise_free_readings_recover_the_attitude() {
        // no declination: TRIAD's North is magnetic north
        let field = Vec3::new(0.38, 0.0, -0.12);
        for i in 0..50 {
            let f = i as f64;
            let r =
                Euler::new((f * 0.7).sin() * 3.0, (f * 1.3).cos() * 1.5, f * 0.41).to_rotation();
            let acc = r.transpose() * Vec3::new(0.0, 0.0, 9.81);
            let mag = r.transpose() * field;
            let est = triad(&acc, &mag).unwrap();
            assert!((est - r).norm() < 1e-12, "{i}: {}", (est - r).norm());
            assert!(orthogonality_error(&est) < 1e-14);
        }
    }

    #[test]
    fn declination_turns_the_estimate_about_vertical() {
        let decl: f64 = 0.05; // field 0.05 rad west of north
        let field = Vec3::new(0.38 * decl.cos(), 0.38 * decl.sin(), -0.12);
        let r = Euler::new(0.3, -0.2, 1.0).to_rotation();
        let est = triad(
            &(r.transpose() * Vec3::new(0.0, 0.0, 9.8)),
            &(r.transpose() * field),
        )
        .unwrap();
        assert!((est - crate::so3::rot_z(-decl) * r).norm() < 1e-12);
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let g = Vec3::new(0.0, 0.0, 9.8);
        assert_eq!(triad(&Vec3::zeros(), &g), Err(TriadError::ZeroAcceleration));
        assert_eq!(
            triad(&g, &Vec3::zeros()),
            Err(TriadError::ZeroMagneticField)
        );
        assert_eq!(triad(&g, &(g * 0.03)), Err(TriadError::ParallelVectors));
        assert_eq!(
            triad(&Vec3::new(f64::NAN, 0.0, 1.0), &g),
            Err(TriadError::NonFinite)
        );
    }
}
