//! The TFmini-S lidar's frames: the link layer's codec (`links::tfmini`). Invalid readings
//! (the -1, -2, -4 sentinels, weak or saturated signal) are classified by
//! `controller::estimation::lidar::distance_m`, never used as distances.

use controller::estimation::lidar::{distance_m, LidarInvalid};
pub use links::tfmini::{Frame, Parser, Tfmini, FRAME_LEN};

/// A frame's distance in metres, or why the reading is invalid.
pub fn distance(f: &Frame) -> Result<f64, LidarInvalid> {
    distance_m(f.dist_cm, f.strength)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_and_sentinels() {
        let f = |dist_cm, strength| Frame {
            dist_cm,
            strength,
            temp_raw: 2248,
        };
        assert_eq!(distance(&f(123, 500)), Ok(1.23));
        assert_eq!(distance(&f(0xFFFF, 50)), Err(LidarInvalid::WeakSignal));
        assert_eq!(
            distance(&f(0xFFFC, 900)),
            Err(LidarInvalid::AmbientSaturated)
        );
    }
}
