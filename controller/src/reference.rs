//! Reference trajectories: the paper's alternating roll / pitch / yaw sinusoid (eq. 36),
//! hover and step references. `Omega_d` and `Omega_d_dot` come analytically from the
//! ZYX Euler-rate kinematics (`R_d_dot = R_d hat(Omega_d)`), never by finite differences.

use crate::altitude::AltitudeReference;
use crate::attitude::AttitudeReference;
use crate::math::{cos, sin};
use crate::so3::{euler_accel_to_body, euler_rates_to_body, Euler, Vec3};
use core::f64::consts::PI;

/// Everything a controller needs to know about the desired motion at time `t`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Desired {
    /// `R_d`, `Omega_d`, `Omega_d_dot`.
    pub attitude: AttitudeReference,
    /// The desired attitude as ZYX Euler angles (for logs and plots).
    pub euler: Euler,
    /// Euler-angle rates of the desired attitude.
    pub euler_rate: Vec3,
    /// `z_d`, `v_zd`, `v_zd_dot`.
    pub altitude: AltitudeReference,
}

impl Desired {
    /// A desired state from Euler angles, their first and second time derivatives, and an
    /// altitude reference: `Omega_d = W eta_dot`, `Omega_d_dot = W eta_ddot + W_dot eta_dot`.
    pub fn from_euler(
        e: Euler,
        eta_dot: Vec3,
        eta_ddot: Vec3,
        altitude: AltitudeReference,
    ) -> Self {
        Self {
            attitude: AttitudeReference {
                r_d: e.to_rotation(),
                omega_d: euler_rates_to_body(e, &eta_dot),
                omega_d_dot: euler_accel_to_body(e, &eta_dot, &eta_ddot),
            },
            euler: e,
            euler_rate: eta_dot,
            altitude,
        }
    }
}

/// Which Euler angle a segment of eq. (36) excites.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// `phi_d` (roll).
    Roll,
    /// `theta_d` (pitch).
    Pitch,
    /// `psi_d` (yaw).
    Yaw,
}

/// The sinusoidal segments of eq. (36): `(start, end, axis)`, each active on `(start, end]`;
/// all angles are zero elsewhere.
pub const PAPER_SEGMENTS: [(f64, f64, Axis); 3] = [
    (4.0, 16.0, Axis::Yaw),
    (20.0, 32.0, Axis::Roll),
    (36.0, 48.0, Axis::Pitch),
];

/// The paper's attitude trajectory, eq. (36), with a constant altitude `z_d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperTrajectory {
    /// Amplitude `A` (rad). Paper: pi/6.
    pub amplitude: f64,
    /// Angular frequency `omega` (rad/s). Paper: 2 pi / 5.
    pub omega: f64,
    /// `false` (default): `A sin(omega t)` with absolute `t`, as written in eq. (36), so the
    /// desired angle jumps at 4, 16, 32, 36 and 48 s. `true`: `A sin(omega (t - t_start))`,
    /// continuous at segment starts.
    pub phase_continuous: bool,
    /// Desired altitude (m). Paper: 0.6.
    pub z_d: f64,
}

impl Default for PaperTrajectory {
    fn default() -> Self {
        Self {
            amplitude: PI / 6.0,
            omega: 2.0 * PI / 5.0,
            phase_continuous: false,
            z_d: 0.6,
        }
    }
}

impl PaperTrajectory {
    /// The desired state at time `t` (s), eq. (36).
    pub fn at(&self, t: f64) -> Desired {
        let mut eta = Vec3::zeros();
        let mut eta_dot = Vec3::zeros();
        let mut eta_ddot = Vec3::zeros();
        for (start, end, axis) in PAPER_SEGMENTS {
            if t > start && t <= end {
                let tau = if self.phase_continuous { t - start } else { t };
                let (s, c) = (sin(self.omega * tau), cos(self.omega * tau));
                let i = match axis {
                    Axis::Roll => 0,
                    Axis::Pitch => 1,
                    Axis::Yaw => 2,
                };
                eta[i] = self.amplitude * s;
                eta_dot[i] = self.amplitude * self.omega * c;
                eta_ddot[i] = -self.amplitude * self.omega * self.omega * s;
            }
        }
        Desired::from_euler(
            Euler::new(eta.x, eta.y, eta.z),
            eta_dot,
            eta_ddot,
            AltitudeReference {
                z_d: self.z_d,
                ..Default::default()
            },
        )
    }
}

/// A reference generator: the paper's trajectory, hover, or a step in attitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Trajectory {
    /// Eq. (36) with altitude hold.
    Paper(PaperTrajectory),
    /// Hold `R_d = Rz(psi_d)` and altitude `z_d` (the paper's experiments, section 6.2.4).
    Hover {
        /// Desired altitude (m).
        z_d: f64,
        /// Desired yaw (rad).
        psi_d: f64,
    },
    /// Level until `t_step`, then hold `euler` (attitude step), altitude `z_d` throughout.
    Step {
        /// Time of the step (s).
        t_step: f64,
        /// Attitude after the step.
        euler: Euler,
        /// Desired altitude (m).
        z_d: f64,
    },
}

impl Trajectory {
    /// The desired state at time `t` (s).
    pub fn at(&self, t: f64) -> Desired {
        let alt = |z_d| AltitudeReference {
            z_d,
            ..Default::default()
        };
        match *self {
            Trajectory::Paper(p) => p.at(t),
            Trajectory::Hover { z_d, psi_d } => Desired::from_euler(
                Euler::new(0.0, 0.0, psi_d),
                Vec3::zeros(),
                Vec3::zeros(),
                alt(z_d),
            ),
            Trajectory::Step { t_step, euler, z_d } => {
                let e = if t >= t_step { euler } else { Euler::default() };
                Desired::from_euler(e, Vec3::zeros(), Vec3::zeros(), alt(z_d))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_trajectory_segments_and_jumps() {
        let p = PaperTrajectory::default();
        assert_eq!(p.at(4.0).euler, Euler::default());
        // just after 4 s the absolute-time form jumps to A sin(omega 4) != 0
        let e = p.at(4.0 + 1e-9).euler;
        assert!((e.psi - (PI / 6.0) * (2.0 * PI / 5.0 * 4.0).sin()).abs() < 1e-8);
        assert!(e.psi.abs() > 0.4);
        let c = PaperTrajectory {
            phase_continuous: true,
            ..p
        };
        assert!(c.at(4.0 + 1e-9).euler.psi.abs() < 1e-8);
        assert!(p.at(25.0).euler.phi != 0.0 && p.at(25.0).euler.theta == 0.0);
        assert!(p.at(40.0).euler.theta != 0.0);
        assert_eq!(p.at(50.0).euler, Euler::default());
        assert_eq!(p.at(50.0).altitude.z_d, 0.6);
    }
}
