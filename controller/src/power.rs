//! Thruster power model, section 6: `omega = sqrt(f / c_t)` (rpm), drag torque
//! `tau = f c_d / c_t`, power `P = tau * omega` with omega in rad/s.
//!
//! (The paper prints `omega = sqrt(c_t / c_d)`, which is dimensionally a typo; with its
//! `c_t = 1.39e-6 N/rpm^2`, hover at 23 N per rotor is about 4070 rpm and 460 W.)

use crate::math::sqrt;
use core::f64::consts::PI;

/// Speed, drag torque and shaft power of one rotor.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorPower {
    /// Rotor speed (rpm).
    pub rpm: f64,
    /// Drag torque `f c_d / c_t` (N m).
    pub drag_torque: f64,
    /// Power `tau * omega` (W).
    pub power: f64,
}

/// Power of a rotor producing thrust `f` (N). Non-positive thrust draws no power.
pub fn rotor_power(f: f64, c_t: f64, c_d: f64) -> RotorPower {
    if f.is_nan() || f <= 0.0 {
        return RotorPower::default();
    }
    let rpm = sqrt(f / c_t);
    let drag_torque = f * c_d / c_t;
    RotorPower {
        rpm,
        drag_torque,
        power: drag_torque * rpm * 2.0 * PI / 60.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_figures_from_design_md() {
        let p = rotor_power(23.0, 1.39e-6, 6.567e-8);
        assert!((p.rpm - 4067.8).abs() < 0.1, "{}", p.rpm);
        assert!((p.power - 462.9).abs() < 0.1, "{}", p.power);
        assert_eq!(rotor_power(-1.0, 1.39e-6, 6.567e-8).power, 0.0);
    }
}
