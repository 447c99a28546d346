//! Magnetometer calibration by the least-squares ellipsoid fit of Li and Griffiths (2004),
//! the paper's reference 38 (docs/control-notes.md 3).
//!
//! Design row `d = [x^2, y^2, z^2, 2yz, 2xz, 2xy, 2x, 2y, 2z, 1]`, quadric coefficients
//! `v = [a, b, c, f, g, h, p, q, r, d]`. With the scatter matrix `S = sum d d^T` split as
//! `S11` (6x6), `S12` (6x4), `S22` (4x4), and the constraint `4J - I^2 = 1` written as
//! `C1 = [[-1,1,1],[1,-1,1],[1,1,-1]] (+) diag(-4,-4,-4)` (entries `k/2 - 1 = 1` off the
//! diagonal, -1 on it, for `k = 4`): `v1` is the eigenvector of
//! `C1^-1 (S11 - S12 S22^-1 S21)` with the largest eigenvalue, `v2 = -S22^-1 S21 v1`.
//!
//! Then `M = [[a,h,g],[h,b,f],[g,f,c]]`, `n = [p,q,r]`, the hard-iron offset is `b = -M^-1 n`
//! and the soft-iron correction `A^-1 = F / sqrt(n^T M^-1 n - d) sqrtm(M)`, so that
//! `|A^-1 (m - b)| = F` on the fitted ellipsoid. The soft iron is recoverable only up to a
//! rotation; `sqrtm` picks the symmetric one.
//!
//! Points are accumulated into `S` one at a time (no buffer, no heap).

use crate::so3::{Mat3, Vec3};
use core::fmt;
use nalgebra::{SMatrix, SVector};

type Mat10 = SMatrix<f64, 10, 10>;
type Mat6 = SMatrix<f64, 6, 6>;

/// Smallest accepted ratio of the point cloud's least to largest variance (a thickness of
/// about 3% of its extent).
pub const MIN_SPREAD_RATIO: f64 = 1e-3;

/// Hard-iron offset and soft-iron matrix: `m_cal = soft_iron (m_raw - offset)`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MagCalibration {
    /// Hard-iron offset `b` (sensor units).
    pub offset: [f64; 3],
    /// Soft-iron correction `A^-1`, row-major.
    pub soft_iron: [[f64; 3]; 3],
    /// Field magnitude `F` the calibrated vectors are scaled to.
    pub field_strength: f64,
    /// RMS of `(|m_cal| - F) / F` over the fitted points.
    pub rms_relative_residual: f64,
    /// Number of points fitted.
    pub points: usize,
}

impl MagCalibration {
    /// No correction.
    pub fn identity() -> Self {
        Self {
            offset: [0.0; 3],
            soft_iron: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            field_strength: 1.0,
            rms_relative_residual: 0.0,
            points: 0,
        }
    }

    /// The soft-iron matrix.
    pub fn soft_iron_matrix(&self) -> Mat3 {
        let s = &self.soft_iron;
        Mat3::new(
            s[0][0], s[0][1], s[0][2], s[1][0], s[1][1], s[1][2], s[2][0], s[2][1], s[2][2],
        )
    }

    /// Applies the calibration to a raw reading.
    pub fn apply(&self, raw: &Vec3) -> Vec3 {
        self.soft_iron_matrix() * (raw - Vec3::from(self.offset))
    }
}

#[cfg(feature = "std")]
impl MagCalibration {
    /// The calibration as TOML (`offset`, `soft_iron`, `field_strength`, fit figures).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("MagCalibration always serialises")
    }

    /// Reads a calibration written by [`MagCalibration::to_toml_string`]; rejects
    /// non-finite entries and a singular soft-iron matrix.
    pub fn from_toml_str(text: &str) -> Result<Self, String> {
        let c: MagCalibration = toml::from_str(text).map_err(|e| e.to_string())?;
        let finite = c
            .offset
            .iter()
            .chain(c.soft_iron.iter().flatten())
            .all(|x| x.is_finite());
        if !finite || !c.field_strength.is_finite() {
            return Err("magnetometer calibration holds a non-finite value".into());
        }
        if c.soft_iron_matrix().determinant().abs() < 1e-12 {
            return Err("magnetometer calibration: soft_iron matrix is singular".into());
        }
        Ok(c)
    }
}

/// Why the fit failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MagCalError {
    /// Fewer than 10 points (the quadric has 10 coefficients).
    TooFewPoints(usize),
    /// A reading was not finite.
    NonFinite,
    /// The points do not determine an ellipsoid (e.g. all in one plane: rotate the sensor
    /// about more than one axis).
    Degenerate(&'static str),
}

impl fmt::Display for MagCalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MagCalError::TooFewPoints(n) => write!(f, "ellipsoid fit needs at least 10 points, got {n}"),
            MagCalError::NonFinite => f.write_str("ellipsoid fit: a reading is not finite"),
            MagCalError::Degenerate(why) => write!(
                f,
                "ellipsoid fit: data do not determine an ellipsoid ({why}); rotate the sensor through all orientations"
            ),
        }
    }
}

impl core::error::Error for MagCalError {}

/// Incremental ellipsoid fit.
#[derive(Clone, Copy, Debug)]
pub struct EllipsoidFit {
    s: Mat10,
    n: usize,
    scale: f64,
    non_finite: bool,
}

impl EllipsoidFit {
    /// An empty fit. `scale` (a typical field magnitude in sensor units, e.g. 0.5 gauss)
    /// conditions the normal equations; points are divided by it internally.
    pub fn new(scale: f64) -> Self {
        Self {
            s: Mat10::zeros(),
            n: 0,
            scale: if scale.is_finite() && scale > 0.0 {
                scale
            } else {
                1.0
            },
            non_finite: false,
        }
    }

    /// Points added so far.
    pub fn len(&self) -> usize {
        self.n
    }

    /// No point added yet.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Adds one raw reading.
    pub fn add(&mut self, m: &Vec3) {
        if !m.iter().all(|x| x.is_finite()) {
            self.non_finite = true;
            return;
        }
        let (x, y, z) = (m.x / self.scale, m.y / self.scale, m.z / self.scale);
        let d = SVector::<f64, 10>::from_column_slice(&[
            x * x,
            y * y,
            z * z,
            2.0 * y * z,
            2.0 * x * z,
            2.0 * x * y,
            2.0 * x,
            2.0 * y,
            2.0 * z,
            1.0,
        ]);
        self.s += d * d.transpose();
        self.n += 1;
    }

    /// Solves the fit. `field_strength`: the magnitude `F` calibrated vectors should have;
    /// `None` keeps the sensor's scale (the geometric mean of the ellipsoid's radii).
    /// `points` (optional) are re-read to compute the residual figure.
    pub fn solve(
        &self,
        field_strength: Option<f64>,
        points: &[Vec3],
    ) -> Result<MagCalibration, MagCalError> {
        if self.non_finite {
            return Err(MagCalError::NonFinite);
        }
        if self.n < 10 {
            return Err(MagCalError::TooFewPoints(self.n));
        }
        // The point cloud's covariance, read off S (column 9 of S holds the sums of d):
        // points in one plane (a rotation about a single axis) leave the fit undetermined.
        let n = self.s[(9, 9)];
        let mean = Vec3::new(self.s[(6, 9)], self.s[(7, 9)], self.s[(8, 9)]) / (2.0 * n);
        let second = Mat3::new(
            self.s[(0, 9)],
            self.s[(5, 9)] / 2.0,
            self.s[(4, 9)] / 2.0,
            self.s[(5, 9)] / 2.0,
            self.s[(1, 9)],
            self.s[(3, 9)] / 2.0,
            self.s[(4, 9)] / 2.0,
            self.s[(3, 9)] / 2.0,
            self.s[(2, 9)],
        ) / n;
        let cov = second - mean * mean.transpose();
        let ev = cov.symmetric_eigenvalues();
        if ev.min().is_nan() || ev.min() <= MIN_SPREAD_RATIO * ev.max() {
            return Err(MagCalError::Degenerate(
                "points lie in a plane: rotation about one axis only",
            ));
        }
        let s11: Mat6 = self.s.fixed_view::<6, 6>(0, 0).into_owned();
        let s12: SMatrix<f64, 6, 4> = self.s.fixed_view::<6, 4>(0, 6).into_owned();
        let s22: SMatrix<f64, 4, 4> = self.s.fixed_view::<4, 4>(6, 6).into_owned();
        let s22_inv = s22
            .try_inverse()
            .ok_or(MagCalError::Degenerate("singular S22"))?;
        let reduced = s11 - s12 * s22_inv * s12.transpose();
        let mut c1 = Mat6::zeros();
        for i in 0..3 {
            for j in 0..3 {
                c1[(i, j)] = if i == j { -1.0 } else { 1.0 };
            }
            c1[(i + 3, i + 3)] = -4.0;
        }
        let c1_inv = c1.try_inverse().expect("C1 is invertible");
        let e = c1_inv * reduced;
        // the largest real eigenvalue; its eigenvector spans the null space of (E - lambda I)
        let lambda = e
            .complex_eigenvalues()
            .iter()
            .filter(|z| z.im.abs() <= 1e-9 * (1.0 + z.re.abs()))
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        if !(lambda.is_finite() && lambda > 0.0) {
            return Err(MagCalError::Degenerate("no positive eigenvalue"));
        }
        let svd = (e - Mat6::identity() * lambda).svd(false, true);
        let v_t = svd.v_t.ok_or(MagCalError::Degenerate("SVD failed"))?;
        let (imin, _) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |acc, (i, &s)| if s < acc.1 { (i, s) } else { acc },
                );
        let mut v1: SVector<f64, 6> = v_t.row(imin).transpose();
        let v2 = -s22_inv * s12.transpose() * v1;
        let mut v2 = v2;
        // orient so that M is positive definite
        if v1[0] + v1[1] + v1[2] < 0.0 {
            v1 = -v1;
            v2 = -v2;
        }
        let (a, b, c, f, g, h) = (v1[0], v1[1], v1[2], v1[3], v1[4], v1[5]);
        let m = Mat3::new(a, h, g, h, b, f, g, f, c);
        let nvec = Vec3::new(v2[0], v2[1], v2[2]);
        let d = v2[3];
        let eig = m.symmetric_eigen();
        if eig.eigenvalues.iter().any(|&l| l.is_nan() || l <= 0.0) {
            return Err(MagCalError::Degenerate(
                "fitted quadric is not an ellipsoid",
            ));
        }
        let m_inv = m
            .try_inverse()
            .ok_or(MagCalError::Degenerate("singular M"))?;
        let center = -m_inv * nvec;
        let k = nvec.dot(&(m_inv * nvec)) - d;
        if k.is_nan() || k <= 0.0 {
            return Err(MagCalError::Degenerate("imaginary ellipsoid"));
        }
        // sqrtm(M) = V diag(sqrt(l)) V^T
        let sq = Mat3::from_diagonal(&eig.eigenvalues.map(libm::sqrt));
        let sqrt_m = eig.eigenvectors * sq * eig.eigenvectors.transpose();
        // radii are sqrt(k / l_i) (scaled units); geometric mean keeps the sensor's scale
        let radii_gm = libm::cbrt(k * libm::sqrt(k) / libm::sqrt(eig.eigenvalues.product()));
        let f_target = field_strength.unwrap_or(radii_gm * self.scale);
        // A^-1 maps scaled (m - b) onto the sphere of radius F (in output units)
        let a_inv_scaled = sqrt_m * (f_target / libm::sqrt(k));
        // in raw units: m_cal = A^-1_scaled ((m - b_raw) / scale)
        let soft = a_inv_scaled / self.scale;
        let offset = center * self.scale;
        let mut cal = MagCalibration {
            offset: [offset.x, offset.y, offset.z],
            soft_iron: [
                [soft[(0, 0)], soft[(0, 1)], soft[(0, 2)]],
                [soft[(1, 0)], soft[(1, 1)], soft[(1, 2)]],
                [soft[(2, 0)], soft[(2, 1)], soft[(2, 2)]],
            ],
            field_strength: f_target,
            rms_relative_residual: 0.0,
            points: self.n,
        };
        if !points.is_empty() {
            let mut ss = 0.0;
            for p in points {
                let r = (cal.apply(p).norm() - f_target) / f_target;
                ss += r * r;
            }
            cal.rms_relative_residual = libm::sqrt(ss / points.len() as f64);
        }
        Ok(cal)
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    #[test]
    fn calibration_round_trips_through_toml_and_rejects_bad_files() {
        let mut c = MagCalibration::identity();
        c.offset = [0.1, -0.2, 0.05];
        c.soft_iron[0][1] = 0.03;
        c.rms_relative_residual = 0.004;
        let text = c.to_toml_string();
        assert!(text.contains("offset") && text.contains("soft_iron"));
        assert_eq!(MagCalibration::from_toml_str(&text).unwrap(), c);
        assert!(MagCalibration::from_toml_str("offset = [1.0]").is_err());
        let mut z = c;
        z.soft_iron = [[0.0; 3]; 3];
        assert!(MagCalibration::from_toml_str(&z.to_toml_string())
            .unwrap_err()
            .contains("singular"));
    }
}

/// Fits an ellipsoid to `points` in one call (see [`EllipsoidFit`]).
pub fn fit(points: &[Vec3], field_strength: Option<f64>) -> Result<MagCalibration, MagCalError> {
    let scale = points
        .iter()
        .map(|p| p.norm())
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    let mut f = EllipsoidFit::new(scale);
    for p in points {
        f.add(p);
    }
    f.solve(field_strength, points)
}
