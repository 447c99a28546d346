//! The bicopter's helpers over the FMI layer's variable table: the vehicle parameters both
//! models share, and vectors and matrices in consecutive values.

use crate::model::{Table, Var, UNITS};
use controller::field::{Field, Interval};
use controller::params::Params;
use controller::so3::{Mat3, Vec3};

/// A fixed Real parameter `name` from a schema row: its start value `start`, its unit (when
/// the FMI layer defines it), `min` and `max`, and a description of `prefix`, the row's
/// meaning, its range and `suffix`.
pub fn schema_param(name: &str, f: &Field, start: f64, prefix: &str, suffix: &str) -> Var {
    let unit = UNITS.iter().map(|u| u.0).find(|u| *u == f.unit);
    let d = format!("{prefix}{}, in {}{suffix}", f.doc, Interval(&f.range()));
    Var {
        bounds: Some((f.lo, f.hi)),
        ..Var::param(name, start, unit, d)
    }
}

/// Adds the parameters of schema rows `fields` with start values `starts`, each named as
/// the row with `prefix` before it; returns the first value reference.
pub fn add_schema(t: &mut Table, fields: &[Field], starts: &[f64], prefix: &str) -> usize {
    let first = t.vars.len();
    for (f, x) in fields.iter().zip(starts) {
        t.add(schema_param(&format!("{prefix}{}", f.name), f, *x, "", ""));
    }
    first
}

/// The value references of the vehicle parameters both models share, first in each table
/// ([`add_vehicle`]): each model's `vr` module takes them in.
pub mod vehicle_vr {
    /// `m`
    pub const M: usize = 0;
    /// `g`
    pub const G: usize = 1;
    /// `J[1]` .. `J[3]`
    pub const J: usize = 2;
    /// `l_m`
    pub const L_M: usize = 5;
    /// `l_p`
    pub const L_P: usize = 6;
}

/// Adds the vehicle parameters both models share: `m`, `g`, `J[1..3]`, `l_m`, `l_p`, the
/// first rows of [`Params::FIELDS`], with the paper's values (section 6) as start values;
/// returns the value reference of `m` (the others follow in that order).
pub fn add_vehicle(t: &mut Table) -> usize {
    add_schema(t, &Params::FIELDS[..7], &Params::PAPER.values()[..7], "")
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

#[cfg(test)]
mod tests {
    use super::{add_vehicle, vehicle_vr as vr, Table};

    /// The shared vehicle parameters sit where [`vehicle_vr`](super::vehicle_vr) says.
    #[test]
    fn the_vehicle_parameters_are_at_their_value_references() {
        let mut t = Table::default();
        assert_eq!(add_vehicle(&mut t), vr::M);
        for (at, name) in [
            (vr::M, "m"),
            (vr::G, "g"),
            (vr::J, "J[1]"),
            (vr::J + 2, "J[3]"),
            (vr::L_M, "l_m"),
            (vr::L_P, "l_p"),
        ] {
            assert_eq!(t.vars[at].name, name);
        }
        assert_eq!(t.vars.len(), vr::L_P + 1);
    }
}
