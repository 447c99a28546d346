//! The bicopter's helpers over the FMI layer's variable table: the vehicle parameters both
//! models share, and vectors and matrices in consecutive values.

use crate::model::{Table, Var};
use controller::so3::{Mat3, Vec3};

/// Value references of the shared vehicle parameters.
#[derive(Clone, Copy, Debug)]
pub struct VehicleVars {
    /// `m`.
    pub m: usize,
    /// `g`.
    pub g: usize,
    /// `J[1]` (then `J[2]`, `J[3]`).
    pub j: usize,
    /// `l_m`.
    pub l_m: usize,
    /// `l_p`.
    pub l_p: usize,
}

/// Adds the vehicle parameters both models share: `m`, `g`, `J[1..3]`, `l_m`, `l_p`,
/// with the paper's values (section 6) as start values.
pub fn add_vehicle(t: &mut Table) -> VehicleVars {
    let p = controller::params::Params::PAPER;
    VehicleVars {
        m: t.add(Var::param("m", p.m, Some("kg"), "Mass (paper: 4.7 kg)")),
        g: t.add(Var::param("g", p.g, Some("m/s2"), "Gravity (paper: 9.8)")),
        j: t.add3_start(
            "J",
            p.inertia,
            Some("kg.m2"),
            "Principal inertia J = diag(0.366, 0.171, 0.391)",
        ),
        l_m: t.add(Var::param(
            "l_m",
            p.l_m,
            Some("m"),
            "Lateral rotor arm l_m (paper: 0.2539 m)",
        )),
        l_p: t.add(Var::param(
            "l_p",
            p.l_p,
            Some("m"),
            "Vertical rotor arm l_p (paper: 0.1483 m)",
        )),
    }
}

/// Reads three consecutive values as a vector.
pub fn get3(v: &[f64], at: usize) -> Vec3 {
    Vec3::new(v[at], v[at + 1], v[at + 2])
}

/// Writes a vector into three consecutive values.
pub fn put3(v: &mut [f64], at: usize, x: &Vec3) {
    v[at..at + 3].copy_from_slice(x.as_slice());
}

/// Reads nine consecutive values as a row-major matrix.
pub fn get9(v: &[f64], at: usize) -> Mat3 {
    Mat3::from_row_slice(&v[at..at + 9])
}

/// Writes a matrix row-major into nine consecutive values.
pub fn put9(v: &mut [f64], at: usize, m: &Mat3) {
    for i in 0..3 {
        for j in 0..3 {
            v[at + 3 * i + j] = m[(i, j)];
        }
    }
}
