//! Lidar altitude (section 6.2.3): `z_est = e3^T R_hat h e3`, with the TFmini-S invalid
//! readings (docs/hardware.md 3, manual table 8) rejected rather than used as
//! distances.

use crate::so3::Mat3;
use core::fmt;

/// TFmini-S raw distance sentinel: signal strength too low (`Dist = -1`).
pub const DIST_WEAK_SIGNAL: u16 = 0xFFFF;
/// TFmini-S raw distance sentinel: signal strength saturated (`Dist = -2`).
pub const DIST_STRENGTH_SATURATED: u16 = 0xFFFE;
/// TFmini-S raw distance sentinel: ambient light saturated (`Dist = -4`).
pub const DIST_AMBIENT_SATURATED: u16 = 0xFFFC;
/// Strength at or below which a reading is unreliable (the manual's table says <= 100).
pub const MIN_STRENGTH: u16 = 100;
/// Strength value reported when the receiver saturates.
pub const STRENGTH_SATURATED: u16 = 0xFFFF;
/// Largest distance of the TFmini-S (12 m), in cm.
pub const MAX_RANGE_CM: u16 = 1200;

/// Why a lidar reading is not a distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LidarInvalid {
    /// Signal strength <= 100, or the `-1` sentinel.
    WeakSignal,
    /// Signal strength saturated, or the `-2` sentinel.
    StrengthSaturated,
    /// Ambient light saturated (`-4` sentinel).
    AmbientSaturated,
    /// Outside 0..=1200 cm.
    OutOfRange(u16),
}

impl fmt::Display for LidarInvalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LidarInvalid::WeakSignal => f.write_str("lidar: signal too weak (strength <= 100)"),
            LidarInvalid::StrengthSaturated => f.write_str("lidar: signal strength saturated"),
            LidarInvalid::AmbientSaturated => f.write_str("lidar: ambient light saturated"),
            LidarInvalid::OutOfRange(d) => write!(f, "lidar: distance {d} cm outside 0..=1200 cm"),
        }
    }
}

impl core::error::Error for LidarInvalid {}

/// Validates a TFmini-S reading (raw distance in cm, raw strength) and returns metres.
pub fn distance_m(dist_cm: u16, strength: u16) -> Result<f64, LidarInvalid> {
    match dist_cm {
        DIST_WEAK_SIGNAL => return Err(LidarInvalid::WeakSignal),
        DIST_STRENGTH_SATURATED => return Err(LidarInvalid::StrengthSaturated),
        DIST_AMBIENT_SATURATED => return Err(LidarInvalid::AmbientSaturated),
        _ => {}
    }
    if strength == STRENGTH_SATURATED {
        return Err(LidarInvalid::StrengthSaturated);
    }
    if strength <= MIN_STRENGTH {
        return Err(LidarInvalid::WeakSignal);
    }
    if dist_cm > MAX_RANGE_CM {
        return Err(LidarInvalid::OutOfRange(dist_cm));
    }
    Ok(dist_cm as f64 / 100.0)
}

/// Altitude from a body-axis range `h` (along body z, pointing down at the ground):
/// `z_est = e3^T R_hat h e3 = R_hat[3,3] h`.
pub fn altitude(r_hat: &Mat3, h: f64) -> f64 {
    r_hat[(2, 2)] * h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::so3::rot_x;

    #[test]
    fn sentinels_and_weak_signals_are_rejected() {
        assert_eq!(distance_m(0xFFFF, 500), Err(LidarInvalid::WeakSignal));
        assert_eq!(
            distance_m(0xFFFE, 500),
            Err(LidarInvalid::StrengthSaturated)
        );
        assert_eq!(distance_m(0xFFFC, 500), Err(LidarInvalid::AmbientSaturated));
        assert_eq!(distance_m(120, 100), Err(LidarInvalid::WeakSignal));
        assert_eq!(
            distance_m(120, 0xFFFF),
            Err(LidarInvalid::StrengthSaturated)
        );
        assert_eq!(distance_m(1300, 800), Err(LidarInvalid::OutOfRange(1300)));
        assert_eq!(distance_m(60, 101), Ok(0.6));
    }

    #[test]
    fn tilted_range_projects_onto_the_vertical() {
        let z = altitude(&rot_x(0.3), 1.0);
        assert!((z - 0.3f64.cos()).abs() < 1e-15);
    }
}
