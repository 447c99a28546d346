//! Vertical channel: altitude and vertical velocity from the lidar altitude
//! (`z = e3^T R_hat h e3`) fused with the accelerometer's vertical acceleration
//! (`a_z = e3^T R_hat acc - g`, specific force rotated to inertial, minus gravity).
//!
//! Complementary filter with accelerometer-bias estimation:
//! `z_dot = v + k1 e`, `v_dot = a_z - b + k2 e`, `b_dot = -k3 e`, `e = z_m - z`,
//! with `k1 = 2 zeta w`, `k2 = w^2` and `k3 = 0.1 w^3` (stable for `k3 < k1 k2`): below `w`
//! the lidar dominates, above it the accelerometer. The slow third state `b` removes the
//! accelerometer's vertical offset and scale error (a 1 % scale error is 0.1 m/s^2 in hover),
//! which a two-state filter turns into a steady velocity error, and through the altitude law
//! into a steady altitude error. The pre-arm calibration initialises `b` from `|acc| - g` at
//! rest. Without a valid lidar sample the filter predicts with `a_z - b` alone.

use crate::so3::{Mat3, Vec3};

/// State and gains of the vertical filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerticalFilter {
    /// Crossover `w` (rad/s).
    pub omega: f64,
    /// Damping `zeta`.
    pub zeta: f64,
    /// Altitude estimate (m).
    pub z: f64,
    /// Vertical velocity estimate (m/s).
    pub v_z: f64,
    /// Vertical accelerometer bias estimate (m/s^2).
    pub acc_bias: f64,
    initialised: bool,
}

impl Default for VerticalFilter {
    fn default() -> Self {
        Self::new(4.0, 1.0)
    }
}

impl VerticalFilter {
    /// A filter with crossover `omega` (rad/s) and damping `zeta`.
    pub fn new(omega: f64, zeta: f64) -> Self {
        Self {
            omega,
            zeta,
            z: 0.0,
            v_z: 0.0,
            acc_bias: 0.0,
            initialised: false,
        }
    }

    /// Whether a lidar sample has initialised the altitude.
    pub fn is_initialised(&self) -> bool {
        self.initialised
    }

    /// The state as `[z, v_z, initialised, acc_bias]`.
    pub fn state(&self) -> [f64; 4] {
        [
            self.z,
            self.v_z,
            self.initialised as u8 as f64,
            self.acc_bias,
        ]
    }

    /// Restores what [`VerticalFilter::state`] returned.
    pub fn set_state(&mut self, s: &[f64; 4]) {
        self.z = s[0];
        self.v_z = s[1];
        self.initialised = s[2] != 0.0;
        self.acc_bias = s[3];
    }

    /// One step of `dt` with the attitude estimate, specific force, gravity and an
    /// optional lidar altitude (already `e3^T R_hat h e3`).
    pub fn update(&mut self, r_hat: &Mat3, acc: &Vec3, g: f64, z_lidar: Option<f64>, dt: f64) {
        match (self.initialised, z_lidar) {
            (false, Some(z)) => {
                self.z = z;
                self.v_z = 0.0;
                self.initialised = true;
            }
            (false, None) => {}
            (true, m) => {
                // explicit steps stay stable while k1 h is small: a long dt (a slow master's
                // communication step) is split into up to 1000 sub-steps with k1 h <= 0.25
                let w = self.omega;
                let (k1, k2, k3) = (2.0 * self.zeta * w, w * w, 0.1 * w * w * w);
                let n = libm::ceil(k1 * dt / 0.25).clamp(1.0, 1000.0);
                let h = dt / n;
                for _ in 0..n as u32 {
                    let a_z = (r_hat * acc).z - g - self.acc_bias;
                    let e = m.map_or(0.0, |z| z - self.z);
                    self.z += (self.v_z + k1 * e) * h + 0.5 * a_z * h * h;
                    self.v_z += (a_z + k2 * e) * h;
                    self.acc_bias -= k3 * e * h;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_a_climb_from_lidar_and_accelerometer() {
        // z = 0.3 t^2 (a = 0.6): the velocity estimate converges to 0.6 t
        let mut f = VerticalFilter::default();
        let dt = 0.01;
        for k in 0..500 {
            let t = k as f64 * dt;
            let acc = Vec3::new(0.0, 0.0, 9.8 + 0.6);
            f.update(&Mat3::identity(), &acc, 9.8, Some(0.3 * t * t), dt);
        }
        let t = 499.0 * dt + dt;
        assert!((f.v_z - 0.6 * t).abs() < 0.01, "{} vs {}", f.v_z, 0.6 * t);
        assert!((f.z - 0.3 * t * t).abs() < 0.01);
    }

    #[test]
    fn long_steps_stay_stable_at_the_largest_gains() {
        // omega 50 rad/s, zeta 5, 50 ms steps: k1 dt = 25 without the sub-steps
        let mut f = VerticalFilter::new(50.0, 5.0);
        for _ in 0..500 {
            f.update(
                &Mat3::identity(),
                &Vec3::new(0.0, 0.0, 9.8),
                9.8,
                Some(0.6),
                0.05,
            );
        }
        assert!(
            (f.z - 0.6).abs() < 1e-6 && f.v_z.abs() < 1e-6,
            "{} {}",
            f.z,
            f.v_z
        );
    }

    #[test]
    fn a_constant_accelerometer_offset_leaves_no_steady_error() {
        // hover at 0.6 m; the accelerometer reads 0.15 m/s^2 too much
        let mut f = VerticalFilter::default();
        let dt = 0.005;
        for _ in 0..20_000 {
            f.update(
                &Mat3::identity(),
                &Vec3::new(0.0, 0.0, 9.8 + 0.15),
                9.8,
                Some(0.6),
                dt,
            );
        }
        assert!((f.acc_bias - 0.15).abs() < 1e-6, "{}", f.acc_bias);
        assert!(f.v_z.abs() < 1e-6 && (f.z - 0.6).abs() < 1e-6);
    }
}
