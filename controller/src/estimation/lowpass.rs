//! First-order low-pass filter for raw IMU vectors (section 6.2.2: "the raw data from each
//! sensor are sent through a first-order low-pass filter").
//!
//! Discretised exactly for a held input: `y += (1 - exp(-dt / RC)) (x - y)`, `RC = 1/(2 pi f_c)`,
//! so a variable sample period is handled correctly.

use crate::math::exp;
use crate::so3::Vec3;
use core::f64::consts::PI;

/// A first-order low-pass filter on a 3-vector. `cutoff_hz = None` passes input through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LowPass3 {
    cutoff_hz: Option<f64>,
    state: Option<Vec3>,
}

impl LowPass3 {
    /// A filter with cut-off `cutoff_hz` (Hz), or a pass-through for `None`.
    pub const fn new(cutoff_hz: Option<f64>) -> Self {
        Self {
            cutoff_hz,
            state: None,
        }
    }

    /// Filters `x` sampled `dt` seconds after the previous input. The first sample
    /// initialises the state (no start-up transient).
    pub fn update(&mut self, x: &Vec3, dt: f64) -> Vec3 {
        let y = match (self.cutoff_hz, self.state) {
            (None, _) | (_, None) => *x,
            (Some(fc), Some(prev)) => {
                let a = 1.0 - exp(-dt * 2.0 * PI * fc);
                prev + (x - prev) * a
            }
        };
        self.state = Some(y);
        y
    }

    /// The state as `[initialised, x, y, z]`.
    pub fn state(&self) -> [f64; 4] {
        match self.state {
            None => [0.0; 4],
            Some(v) => [1.0, v.x, v.y, v.z],
        }
    }

    /// Restores what [`LowPass3::state`] returned.
    pub fn set_state(&mut self, s: &[f64; 4]) {
        self.state = (s[0] != 0.0).then(|| Vec3::new(s[1], s[2], s[3]));
    }

    /// Forgets the state.
    pub fn reset(&mut self) {
        self.state = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_response_reaches_63_percent_after_one_time_constant() {
        let fc = 2.0;
        let mut f = LowPass3::new(Some(fc));
        f.update(&Vec3::zeros(), 0.0);
        let tau = 1.0 / (2.0 * PI * fc);
        let n = 1000;
        let mut y = Vec3::zeros();
        for _ in 0..n {
            y = f.update(&Vec3::new(1.0, -2.0, 0.0), tau / n as f64);
        }
        assert!((y.x - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
        assert!((y.y + 2.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-12);
    }

    #[test]
    fn sinusoid_at_cutoff_is_attenuated_by_sqrt2() {
        let fc = 5.0;
        let dt = 1e-4;
        let mut f = LowPass3::new(Some(fc));
        let mut peak: f64 = 0.0;
        for k in 0..200_000 {
            let t = k as f64 * dt;
            let y = f.update(&Vec3::new((2.0 * PI * fc * t).sin(), 0.0, 0.0), dt);
            if t > 10.0 {
                peak = peak.max(y.x.abs());
            }
        }
        assert!((peak - 1.0 / 2f64.sqrt()).abs() < 2e-3, "{peak}");
    }
}
