//! The two-axis gimbal: an outer servo turns the inner servo's bracket, the inner servo
//! turns the IMU (paper section 6.2.3, fig. 9). Which body axis each servo turns (x or y),
//! their signs and zero offsets are configurable. Ground truth is `R = exp(a1 u1) exp(a2 u2)`
//! from the two shaft angles, with body rates and accelerations from their derivatives.

use controller::so3::{exp, Euler, Mat3, Vec3};
use serde::{Deserialize, Serialize};

/// One servo's role on the gimbal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    /// Dynamixel ID.
    pub id: u8,
    /// Body axis it turns: "x" or "y".
    pub axis: char,
    /// +1 if a positive servo angle (counter-clockwise, higher units) is a positive rotation
    /// about that axis, -1 otherwise.
    pub sign: f64,
    /// The servo position (units) at which the IMU is level.
    pub zero_units: f64,
}

/// The gimbal geometry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gimbal {
    /// The outer servo (turns the inner one).
    pub outer: Joint,
    /// The inner servo (turns the IMU).
    pub inner: Joint,
    /// IMU position from the rotation centre, body frame (m): the lever arm that makes
    /// the roll ripple of fig. 10.
    pub lever_arm: [f64; 3],
}

impl Default for Gimbal {
    /// Servo 1 rolls (x), servo 2 pitches (y), both centred at 512 units (= 150 deg), the
    /// IMU 5 cm above the rotation centre (the paper gives no figure).
    fn default() -> Self {
        Self {
            outer: Joint {
                id: 1,
                axis: 'x',
                sign: 1.0,
                zero_units: 512.0,
            },
            inner: Joint {
                id: 2,
                axis: 'y',
                sign: 1.0,
                zero_units: 512.0,
            },
            lever_arm: [0.0, 0.0, 0.05],
        }
    }
}

/// The gimbal's motion at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Attitude of the IMU.
    pub r: Mat3,
    /// Body angular velocity (rad/s).
    pub omega: Vec3,
    /// Body angular acceleration (rad/s^2).
    pub omega_dot: Vec3,
}

impl Joint {
    fn unit(&self) -> Vec3 {
        match self.axis {
            'y' => Vec3::new(0.0, self.sign, 0.0),
            _ => Vec3::new(self.sign, 0.0, 0.0),
        }
    }

    /// The joint angle (rad) for a servo position in units.
    pub fn angle(&self, units: f64) -> f64 {
        (units - self.zero_units) * crate::ax12::DEG_PER_UNIT.to_radians()
    }

    /// The servo position (units) for a joint angle (rad).
    pub fn units(&self, angle: f64) -> f64 {
        angle / crate::ax12::DEG_PER_UNIT.to_radians() + self.zero_units
    }
}

impl Gimbal {
    /// Checks the axes.
    pub fn validate(&self) -> Result<(), String> {
        for (name, j) in [("outer", self.outer), ("inner", self.inner)] {
            if !matches!(j.axis, 'x' | 'y') {
                return Err(format!(
                    "gimbal {name} joint: axis {:?} must be 'x' or 'y'",
                    j.axis
                ));
            }
            if j.sign.abs() != 1.0 {
                return Err(format!(
                    "gimbal {name} joint: sign {} must be 1 or -1",
                    j.sign
                ));
            }
        }
        for (name, j) in [("outer", self.outer), ("inner", self.inner)] {
            if !(j.zero_units.is_finite() && (0.0..=1023.0).contains(&j.zero_units)) {
                return Err(format!(
                    "gimbal {name} joint: zero_units = {} is out of range: must be finite in [0, 1023]",
                    j.zero_units
                ));
            }
            if j.id > 253 {
                return Err(format!(
                    "gimbal {name} joint: id = {} is out of range: must be in [0, 253]",
                    j.id
                ));
            }
        }
        for (k, x) in self.lever_arm.iter().enumerate() {
            if !(x.is_finite() && x.abs() <= 1.0) {
                return Err(format!(
                    "gimbal: lever_arm[{k}] = {x} is out of range: must be finite in [-1, 1] m"
                ));
            }
        }
        if self.outer.axis == self.inner.axis {
            return Err("gimbal: the two joints must turn different axes".into());
        }
        if self.outer.id == self.inner.id {
            return Err("gimbal: the two joints need different servo IDs".into());
        }
        Ok(())
    }

    /// Attitude from the two servo positions (units): `R = exp(a1 u1) exp(a2 u2)`.
    pub fn attitude(&self, outer_units: f64, inner_units: f64) -> Mat3 {
        let (a1, a2) = (self.outer.angle(outer_units), self.inner.angle(inner_units));
        exp(&(self.outer.unit() * a1)) * exp(&(self.inner.unit() * a2))
    }

    /// Full motion from joint angles, rates and accelerations (rad, rad/s, rad/s^2):
    /// `Omega = exp(-a2 u2) u1 a1' + u2 a2'`, and its derivative.
    pub fn pose(&self, a: [f64; 2], ad: [f64; 2], add: [f64; 2]) -> Pose {
        let (u1, u2) = (self.outer.unit(), self.inner.unit());
        let r2 = exp(&(u2 * a[1]));
        let r = exp(&(u1 * a[0])) * r2;
        let u1b = r2.transpose() * u1;
        let omega = u1b * ad[0] + u2 * ad[1];
        let omega_dot = u1b * add[0] - (u2 * ad[1]).cross(&u1b) * ad[0] + u2 * add[1];
        Pose {
            r,
            omega,
            omega_dot,
        }
    }

    /// Roll and pitch (ZYX Euler) of the attitude given by two servo positions.
    pub fn roll_pitch(&self, outer_units: f64, inner_units: f64) -> (f64, f64) {
        let e = Euler::from_rotation(&self.attitude(outer_units, inner_units));
        (e.phi, e.theta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use controller::so3::log;

    #[test]
    fn default_gimbal_rolls_then_pitches() {
        let g = Gimbal::default();
        let u = g.outer.units(0.2);
        let r = g.attitude(u, 512.0);
        assert!((log(&r) - Vec3::new(0.2, 0.0, 0.0)).norm() < 1e-12);
        // roll-only motion: ZYX roll equals the joint angle
        let (phi, theta) = g.roll_pitch(u, 512.0);
        assert!((phi - 0.2).abs() < 1e-12 && theta.abs() < 1e-12);
    }

    #[test]
    fn body_rate_matches_the_attitude_derivative() {
        let g = Gimbal::default();
        let (a, ad, add) = ([0.3, -0.2], [1.1, -0.7], [2.0, 0.5]);
        let p = g.pose(a, ad, add);
        let h = 1e-6;
        let at = |dt: f64| {
            g.pose(
                [
                    a[0] + ad[0] * dt + 0.5 * add[0] * dt * dt,
                    a[1] + ad[1] * dt + 0.5 * add[1] * dt * dt,
                ],
                [ad[0] + add[0] * dt, ad[1] + add[1] * dt],
                add,
            )
        };
        let fd = log(&(at(-h).r.transpose() * at(h).r)) / (2.0 * h);
        assert!((fd - p.omega).norm() < 1e-7);
        let fdd = (at(h).omega - at(-h).omega) / (2.0 * h);
        assert!((fdd - p.omega_dot).norm() < 1e-6);
        assert!(Gimbal {
            inner: Joint {
                axis: 'x',
                ..g.inner
            },
            ..g
        }
        .validate()
        .is_err());
    }
}
