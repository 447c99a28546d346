//! The run log of `bicopter-sim`: one CSV row per control instant, written and read with
//! the csv crate through the serde structs below (one style with the rig's and the drone's
//! logs). The columns, in order: [`LogRow`]'s fields; with the realistic profile
//! [`EstimateCols`] follow, in position mode [`PositionCols`], and with both
//! [`PositionEstimateCols`] last. SI units, radians. [`read_log`] finds the columns by name
//! in any order and ignores extra ones; only [`LogRow`]'s are required.

use crate::error::{refuse, Context, Result};
use crate::Sample;
use controller::so3::Euler;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The columns every run log has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LogRow {
    /// Time (s).
    pub t: f64,
    /// Position (m, world frame, z up).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Altitude (m).
    pub z: f64,
    /// Velocity (m/s).
    pub v_x: f64,
    /// Velocity y (m/s).
    pub v_y: f64,
    /// Velocity z (m/s).
    pub v_z: f64,
    /// Attitude `R` (body to world), row-major.
    #[serde(rename = "R[1,1]")]
    pub r11: f64,
    #[serde(rename = "R[1,2]")]
    pub r12: f64,
    #[serde(rename = "R[1,3]")]
    pub r13: f64,
    #[serde(rename = "R[2,1]")]
    pub r21: f64,
    #[serde(rename = "R[2,2]")]
    pub r22: f64,
    #[serde(rename = "R[2,3]")]
    pub r23: f64,
    #[serde(rename = "R[3,1]")]
    pub r31: f64,
    #[serde(rename = "R[3,2]")]
    pub r32: f64,
    #[serde(rename = "R[3,3]")]
    pub r33: f64,
    /// Body rates `Omega` (rad/s).
    #[serde(rename = "Omega[1]")]
    pub omega1: f64,
    #[serde(rename = "Omega[2]")]
    pub omega2: f64,
    #[serde(rename = "Omega[3]")]
    pub omega3: f64,
    /// ZYX Euler angles of `R` (rad).
    pub phi: f64,
    pub theta: f64,
    pub psi: f64,
    /// ZYX Euler angles of `R_d` (rad).
    pub phi_d: f64,
    pub theta_d: f64,
    pub psi_d: f64,
    /// Altitude reference (m).
    pub z_d: f64,
    /// Attitude error `e_R` (eq. 11).
    #[serde(rename = "e_R[1]")]
    pub e_r1: f64,
    #[serde(rename = "e_R[2]")]
    pub e_r2: f64,
    #[serde(rename = "e_R[3]")]
    pub e_r3: f64,
    /// Rate error `e_Omega` (eq. 12, rad/s).
    #[serde(rename = "e_Omega[1]")]
    pub e_omega1: f64,
    #[serde(rename = "e_Omega[2]")]
    pub e_omega2: f64,
    #[serde(rename = "e_Omega[3]")]
    pub e_omega3: f64,
    /// Attitude error function `Psi` (eq. 10).
    #[serde(rename = "Psi")]
    pub psi_err: f64,
    /// Attitude error angle `|log(R_d^T R)|` (rad).
    pub att_err: f64,
    /// Torque `tau` (N m).
    #[serde(rename = "tau[1]")]
    pub tau1: f64,
    #[serde(rename = "tau[2]")]
    pub tau2: f64,
    #[serde(rename = "tau[3]")]
    pub tau3: f64,
    /// Vertical force `F_z` (N).
    #[serde(rename = "F_z")]
    pub f_z: f64,
    /// Allocated thrusts (N) and tilts (rad).
    pub f_l: f64,
    pub f_r: f64,
    pub beta_l: f64,
    pub beta_r: f64,
    /// Rotor powers from the power model (W).
    #[serde(rename = "P_l")]
    pub p_l: f64,
    #[serde(rename = "P_r")]
    pub p_r: f64,
    /// Saturation bits of the allocator (`Saturation`).
    pub saturated: u8,
    /// Fault bits of the laws (`Faults`).
    pub faults: u8,
}

/// The estimator's columns of a realistic run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EstimateCols {
    /// The attitude the law took, ZYX Euler (rad); NaN while calibrating.
    pub phi_hat: f64,
    pub theta_hat: f64,
    pub psi_hat: f64,
    /// The altitude and vertical velocity the law took (m, m/s); NaN while calibrating.
    pub z_hat: f64,
    pub v_z_hat: f64,
    /// Gyro-bias estimate (rad/s).
    #[serde(rename = "b_hat[1]")]
    pub b_hat1: f64,
    #[serde(rename = "b_hat[2]")]
    pub b_hat2: f64,
    #[serde(rename = "b_hat[3]")]
    pub b_hat3: f64,
    /// The unit's true gyro bias (rad/s).
    #[serde(rename = "gyro_bias[1]")]
    pub gyro_bias1: f64,
    #[serde(rename = "gyro_bias[2]")]
    pub gyro_bias2: f64,
    #[serde(rename = "gyro_bias[3]")]
    pub gyro_bias3: f64,
}

/// The position law's columns of a position-control run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PositionCols {
    /// The reference's horizontal position (m).
    pub x_d: f64,
    pub y_d: f64,
    /// Position error as the law saw it (m).
    #[serde(rename = "e_x[1]")]
    pub e_x1: f64,
    #[serde(rename = "e_x[2]")]
    pub e_x2: f64,
    #[serde(rename = "e_x[3]")]
    pub e_x3: f64,
    /// Its integral (m s).
    #[serde(rename = "int_e_x[1]")]
    pub int_e_x1: f64,
    #[serde(rename = "int_e_x[2]")]
    pub int_e_x2: f64,
    #[serde(rename = "int_e_x[3]")]
    pub int_e_x3: f64,
    /// Limits of (P12) that acted (`ForceLimit` bits).
    pub force_limit: u8,
    /// The hover thrust as a ratio of the model's weight that the laws used (P16).
    pub hover_ratio: f64,
}

/// The position estimate of a realistic position-control run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PositionEstimateCols {
    /// The position filter's estimate (m, m/s); NaN until it starts.
    pub x_hat: f64,
    pub y_hat: f64,
    pub v_x_hat: f64,
    pub v_y_hat: f64,
    /// 0 tracking, 1 descending after a source loss, 2 landed.
    pub failsafe: u8,
}

/// One row of a run log: the column groups a run has.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Record {
    /// Always present.
    pub base: LogRow,
    /// With the realistic profile.
    pub estimate: Option<EstimateCols>,
    /// In position mode.
    pub position: Option<PositionCols>,
    /// Realistic and position mode.
    pub position_estimate: Option<PositionEstimateCols>,
}

impl Record {
    /// The row of `s`.
    pub fn from_sample(s: &Sample) -> Self {
        let st = &s.state;
        let e = Euler::from_rotation(&st.r);
        let c = &s.control;
        let a = c.allocation.actuators;
        let r = |i: usize, j: usize| st.r[(i, j)];
        let base = LogRow {
            t: s.t,
            x: st.xi.x,
            y: st.xi.y,
            z: st.xi.z,
            v_x: st.v.x,
            v_y: st.v.y,
            v_z: st.v.z,
            r11: r(0, 0),
            r12: r(0, 1),
            r13: r(0, 2),
            r21: r(1, 0),
            r22: r(1, 1),
            r23: r(1, 2),
            r31: r(2, 0),
            r32: r(2, 1),
            r33: r(2, 2),
            omega1: st.omega.x,
            omega2: st.omega.y,
            omega3: st.omega.z,
            phi: e.phi,
            theta: e.theta,
            psi: e.psi,
            phi_d: s.desired.euler.phi,
            theta_d: s.desired.euler.theta,
            psi_d: s.desired.euler.psi,
            z_d: s.desired.altitude.z_d,
            e_r1: c.errors.e_r.x,
            e_r2: c.errors.e_r.y,
            e_r3: c.errors.e_r.z,
            e_omega1: c.errors.e_omega.x,
            e_omega2: c.errors.e_omega.y,
            e_omega3: c.errors.e_omega.z,
            psi_err: c.errors.psi,
            att_err: s.attitude_error(),
            tau1: c.tau.x,
            tau2: c.tau.y,
            tau3: c.tau.z,
            f_z: c.f_z,
            f_l: a.f_l,
            f_r: a.f_r,
            beta_l: a.beta_l,
            beta_r: a.beta_r,
            p_l: c.power_l.power,
            p_r: c.power_r.power,
            saturated: c.allocation.saturation.0,
            faults: c.faults.0,
        };
        let estimate = s.estimate.as_ref().map(|e| {
            let (eu, z, v_z) = match &e.measured {
                Some(m) => (Euler::from_rotation(&m.r), m.z, m.v_z),
                None => (
                    Euler {
                        phi: f64::NAN,
                        theta: f64::NAN,
                        psi: f64::NAN,
                    },
                    f64::NAN,
                    f64::NAN,
                ),
            };
            EstimateCols {
                phi_hat: eu.phi,
                theta_hat: eu.theta,
                psi_hat: eu.psi,
                z_hat: z,
                v_z_hat: v_z,
                b_hat1: e.b_hat.x,
                b_hat2: e.b_hat.y,
                b_hat3: e.b_hat.z,
                gyro_bias1: e.gyro_bias.x,
                gyro_bias2: e.gyro_bias.y,
                gyro_bias3: e.gyro_bias.z,
            }
        });
        let position = s.position.as_ref().map(|p| PositionCols {
            x_d: p.x_d.x,
            y_d: p.x_d.y,
            e_x1: p.e_x.x,
            e_x2: p.e_x.y,
            e_x3: p.e_x.z,
            int_e_x1: p.integral.x,
            int_e_x2: p.integral.y,
            int_e_x3: p.integral.z,
            force_limit: p.limit,
            hover_ratio: p.hover_ratio,
        });
        let position_estimate = match (&s.estimate, &s.position) {
            (Some(_), Some(p)) => {
                let [x_hat, y_hat, v_x_hat, v_y_hat] = p.estimate.unwrap_or([f64::NAN; 4]);
                Some(PositionEstimateCols {
                    x_hat,
                    y_hat,
                    v_x_hat,
                    v_y_hat,
                    failsafe: p.failsafe,
                })
            }
            _ => None,
        };
        Self {
            base,
            estimate,
            position,
            position_estimate,
        }
    }

    /// Writes this row (and, on the writer's first row, the header of its column groups).
    pub fn write<W: std::io::Write>(&self, w: &mut csv::Writer<W>) -> csv::Result<()> {
        w.serialize((
            &self.base,
            self.estimate.as_slice(),
            self.position.as_slice(),
            self.position_estimate.as_slice(),
        ))
    }
}

/// The column names of a run log with the given groups, in order.
pub fn header(estimate: bool, position: bool) -> Vec<String> {
    let row = Record {
        estimate: estimate.then(EstimateCols::default),
        position: position.then(PositionCols::default),
        position_estimate: (estimate && position).then(PositionEstimateCols::default),
        ..Default::default()
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    // writing to memory cannot fail, and the structs have no nested containers
    row.write(&mut w).expect("in-memory CSV header");
    let bytes = w.into_inner().expect("in-memory CSV header");
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    r.headers()
        .expect("in-memory CSV header")
        .iter()
        .map(String::from)
        .collect()
}

/// Largest log [`read_log`] reads (rows): `bicopter-sim`'s own bound on the samples of a run.
pub const MAX_ROWS: usize = crate::MAX_SAMPLES as usize + 1;

/// Reads a run log by column name (any order, extra columns ignored). A column group is
/// read when its first column is in the header; [`LogRow`]'s columns are required. The
/// error names the line and the column.
pub fn read_log(path: &Path) -> Result<Vec<Record>> {
    let mut rd = csv::Reader::from_path(path)
        .with_context(|| format!("cannot read run log {}", path.display()))?;
    let header = rd
        .headers()
        .with_context(|| format!("{}: no header", path.display()))?
        .clone();
    let has = |name: &str| header.iter().any(|h| h == name);
    let (estimate, position) = (has("phi_hat"), has("x_d"));
    let position_estimate = has("x_hat");
    let mut out = Vec::new();
    let mut rec = csv::StringRecord::new();
    while rd
        .read_record(&mut rec)
        .with_context(|| format!("{}: unreadable row", path.display()))?
    {
        if out.len() >= MAX_ROWS {
            refuse!(
                "{}: more than {MAX_ROWS} rows, the most a run logs",
                path.display()
            );
        }
        let line = rec.position().map_or(0, |p| p.line());
        let ctx = || format!("{}:{line}", path.display());
        out.push(Record {
            base: rec.deserialize(Some(&header)).with_context(ctx)?,
            estimate: estimate
                .then(|| rec.deserialize(Some(&header)))
                .transpose()
                .with_context(ctx)?,
            position: position
                .then(|| rec.deserialize(Some(&header)))
                .transpose()
                .with_context(ctx)?,
            position_estimate: position_estimate
                .then(|| rec.deserialize(Some(&header)))
                .transpose()
                .with_context(ctx)?,
        });
    }
    Ok(out)
}
