//! LSM9DS1-like sensor models for the simulators: accelerometer,
//! gyroscope and magnetometer readings from a true motion, with white noise, a constant or
//! random-walk gyro bias, hard- and soft-iron distortion of a local field, seeded and
//! reproducible.
//!
//! The accelerometer measures specific force at its own position. With the sensor at a
//! lever arm `r` (body frame) from a rotation centre whose inertial acceleration is `a_c`:
//! `acc = R^T (a_c + g e3) + Omega_dot x r + Omega x (Omega x r)`. The lever-arm terms are
//! what makes the roll ripple in the paper's fig. 10 ("due to nonzero link lengths").

use crate::rng::Rng;
use controller::so3::{Mat3, Vec3};

/// The true motion at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    /// Attitude (body to inertial).
    pub r: Mat3,
    /// Body angular velocity (rad/s).
    pub omega: Vec3,
    /// Body angular acceleration (rad/s^2).
    pub omega_dot: Vec3,
    /// Inertial acceleration of the rotation centre (m/s^2); zero on a gimbal.
    pub accel: Vec3,
}

/// Noise and bias of the three sensors (standard deviations per sample).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default)
)]
pub struct SensorNoise {
    /// Accelerometer white noise (m/s^2).
    pub acc_sigma: f64,
    /// Gyroscope white noise (rad/s).
    pub gyro_sigma: f64,
    /// Magnetometer white noise (gauss).
    pub mag_sigma: f64,
    /// Initial gyro bias (rad/s).
    pub gyro_bias: [f64; 3],
    /// Gyro bias random walk (rad/s per sqrt(s)); 0 = constant bias.
    pub gyro_bias_walk: f64,
    /// Accelerometer offset (m/s^2), added to every reading.
    pub acc_offset: [f64; 3],
    /// Accelerometer scale error (fraction): the reading is `(1 + s) f` per axis.
    pub acc_scale_error: [f64; 3],
}

impl Default for SensorNoise {
    /// LSM9DS1-like figures at about 100 Hz: accelerometer 0.02 m/s^2 (about 2 mg),
    /// gyroscope 0.01 rad/s (0.57 dps), magnetometer 3 mgauss; a residual gyro bias of
    /// (0.01, -0.02, 0.015) rad/s.
    fn default() -> Self {
        Self {
            acc_sigma: 0.02,
            gyro_sigma: 0.01,
            mag_sigma: 0.003,
            gyro_bias: [0.01, -0.02, 0.015],
            gyro_bias_walk: 0.0,
            acc_offset: [0.0; 3],
            acc_scale_error: [0.0; 3],
        }
    }
}

impl SensorNoise {
    /// No noise, no bias.
    pub fn ideal() -> Self {
        Self {
            acc_sigma: 0.0,
            gyro_sigma: 0.0,
            mag_sigma: 0.0,
            gyro_bias: [0.0; 3],
            gyro_bias_walk: 0.0,
            acc_offset: [0.0; 3],
            acc_scale_error: [0.0; 3],
        }
    }
}

/// The local magnetic field and the sensor's hard- and soft-iron distortion:
/// `mag_raw = soft_iron * (R^T field) + hard_iron`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default)
)]
pub struct MagneticModel {
    /// Local field in NWU (gauss).
    pub field_nwu: [f64; 3],
    /// Hard-iron offset (gauss).
    pub hard_iron: [f64; 3],
    /// Soft-iron distortion, row-major.
    pub soft_iron: [[f64; 3]; 3],
}

impl Default for MagneticModel {
    /// An undistorted 0.41 gauss field pointing north and 14 deg down.
    fn default() -> Self {
        Self {
            field_nwu: [0.40, 0.0, -0.10],
            hard_iron: [0.0; 3],
            soft_iron: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        }
    }
}

impl MagneticModel {
    /// The default field seen through a typical distortion: a hard-iron offset of
    /// (0.08, -0.05, 0.12) gauss and a symmetric soft-iron matrix.
    pub fn typical_distorted() -> Self {
        Self {
            hard_iron: [0.08, -0.05, 0.12],
            soft_iron: [[1.08, 0.04, -0.02], [0.04, 0.93, 0.03], [-0.02, 0.03, 1.01]],
            ..Default::default()
        }
    }

    /// The soft-iron matrix.
    pub fn soft_iron_matrix(&self) -> Mat3 {
        let s = &self.soft_iron;
        Mat3::new(
            s[0][0], s[0][1], s[0][2], s[1][0], s[1][1], s[1][2], s[2][0], s[2][1], s[2][2],
        )
    }
}

/// One set of readings, in SI units (magnetometer in gauss).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Readings {
    /// Specific force (m/s^2).
    pub acc: Vec3,
    /// Angular rate (rad/s).
    pub gyro: Vec3,
    /// Magnetic field (gauss).
    pub mag: Vec3,
}

/// A seeded IMU model.
#[derive(Clone, Debug)]
pub struct SensorModel {
    /// Gravity (m/s^2).
    pub g: f64,
    /// IMU position relative to the rotation centre, body frame (m).
    pub lever_arm: Vec3,
    /// Noise and bias.
    pub noise: SensorNoise,
    /// Field and distortion.
    pub magnetic: MagneticModel,
    bias: Vec3,
    rng: Rng,
}

impl SensorModel {
    /// A model with the given settings and random seed.
    pub fn new(
        g: f64,
        lever_arm: Vec3,
        noise: SensorNoise,
        magnetic: MagneticModel,
        seed: u64,
    ) -> Self {
        Self {
            g,
            lever_arm,
            noise,
            magnetic,
            bias: Vec3::from(noise.gyro_bias),
            rng: Rng::new(seed),
        }
    }

    /// The current gyro bias (rad/s).
    pub fn gyro_bias(&self) -> Vec3 {
        self.bias
    }

    /// Sets the current gyro bias (restoring a saved state).
    pub fn set_gyro_bias(&mut self, b: Vec3) {
        self.bias = b;
    }

    /// The noise generator (for saving a stream exactly).
    pub fn rng(&self) -> &Rng {
        &self.rng
    }

    /// Replaces the noise generator (restoring a saved stream).
    pub fn set_rng(&mut self, rng: Rng) {
        self.rng = rng;
    }

    /// The noise-free specific force at the sensor.
    pub fn specific_force(&self, t: &Truth) -> Vec3 {
        let r = &self.lever_arm;
        t.r.transpose() * (t.accel + Vec3::new(0.0, 0.0, self.g))
            + t.omega_dot.cross(r)
            + t.omega.cross(&t.omega.cross(r))
    }

    /// The noise-free (but distorted) magnetometer reading.
    pub fn magnetic_field(&self, t: &Truth) -> Vec3 {
        self.magnetic.soft_iron_matrix() * (t.r.transpose() * Vec3::from(self.magnetic.field_nwu))
            + Vec3::from(self.magnetic.hard_iron)
    }

    fn noise3(&mut self, sigma: f64) -> Vec3 {
        if sigma == 0.0 {
            return Vec3::zeros();
        }
        Vec3::new(self.rng.normal(), self.rng.normal(), self.rng.normal()) * sigma
    }

    /// Readings for the truth `t`; `dt` is the time since the previous sample (drives the
    /// bias random walk).
    pub fn sample(&mut self, t: &Truth, dt: f64) -> Readings {
        if self.noise.gyro_bias_walk > 0.0 && dt > 0.0 {
            let w = self.noise3(self.noise.gyro_bias_walk * libm::sqrt(dt));
            self.bias += w;
        }
        let scale = Vec3::from(self.noise.acc_scale_error).add_scalar(1.0);
        let acc = self.specific_force(t).component_mul(&scale)
            + Vec3::from(self.noise.acc_offset)
            + self.noise3(self.noise.acc_sigma);
        let gyro = t.omega + self.bias + self.noise3(self.noise.gyro_sigma);
        let mag = self.magnetic_field(t) + self.noise3(self.noise.mag_sigma);
        Readings { acc, gyro, mag }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_and_at_rest_reads_plus_g_and_the_field() {
        let mut m = SensorModel::new(
            9.8,
            Vec3::zeros(),
            SensorNoise::ideal(),
            MagneticModel::default(),
            1,
        );
        let truth = Truth {
            r: Mat3::identity(),
            omega: Vec3::zeros(),
            omega_dot: Vec3::zeros(),
            accel: Vec3::zeros(),
        };
        let s = m.sample(&truth, 0.01);
        assert_eq!(s.acc, Vec3::new(0.0, 0.0, 9.8));
        assert_eq!(s.mag, Vec3::new(0.40, 0.0, -0.10));
        assert_eq!(s.gyro, Vec3::zeros());
    }

    #[test]
    fn lever_arm_adds_centripetal_and_tangential_terms() {
        let r = Vec3::new(0.0, 0.0, 0.1);
        let m = SensorModel::new(9.8, r, SensorNoise::ideal(), MagneticModel::default(), 1);
        let truth = Truth {
            r: Mat3::identity(),
            omega: Vec3::new(2.0, 0.0, 0.0),
            omega_dot: Vec3::new(0.0, 3.0, 0.0),
            accel: Vec3::zeros(),
        };
        let f = m.specific_force(&truth);
        // centripetal: -omega^2 r along z; tangential: (3 e2) x (0.1 e3) = 0.3 e1
        assert!((f - Vec3::new(0.3, 0.0, 9.8 - 0.4)).norm() < 1e-12);
    }
}
