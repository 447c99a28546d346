//! Hover-thrust estimation (P16 of `docs/position-control.md`): the thrust the vehicle
//! needs to hover, as a ratio `theta` of the model's weight `m g`, estimated online from the
//! thrust applied and the vertical acceleration it produced. After PX4's
//! `mc_hover_thrust_estimator` (a one-state Kalman filter with an innovation gate).
//!
//! - State: `theta = m_true / m` (1 when the model's mass is right), a random walk
//!   `theta[k+1] = theta[k] + w`, `w ~ N(0, q^2 dt)`.
//! - Measurement: the vertical acceleration over a control period,
//!   `a_z = a_T / theta - g` (P16), where `a_T` is the vertical thrust applied over that
//!   period divided by the model's mass; the Jacobian is `H = -a_T / theta^2`.
//! - Gate: an innovation `y` with `y^2 > gate^2 S` (`S = H^2 P + r^2`) is rejected, and the
//!   variance is inflated, so that a real change (a payload) opens the gate within a few
//!   periods while a single outlier moves nothing.
//!
//! The position law multiplies its desired force by `theta` (P10), so the integral only
//! trims what the estimate leaves; the failsafe's descent flies the altitude law (eq. 33)
//! with the mass `theta m`.

use crate::math::{clamp, sqrt};

/// The smallest and largest ratio the estimate may take: a vehicle lighter than half its
/// model or heavier than twice it is not one the model describes.
pub const HOVER_RATIO_RANGE: (f64, f64) = (0.5, 2.0);
/// The initial standard deviation of the ratio (a 20 % mass error is within one sigma).
pub const HOVER_INITIAL_SIGMA: f64 = 0.2;
/// The innovation gate, in standard deviations.
pub const HOVER_GATE_SIGMA: f64 = 3.0;
/// The estimate is updated only above this altitude (m): on the ground the rotors push
/// against it, and the acceleration says nothing about the thrust.
pub const HOVER_MIN_Z_M: f64 = 0.15;

/// What one measurement did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HoverUpdate {
    /// Accepted; the innovation test ratio `y^2 / (gate^2 S)` (below 1).
    Accepted(f64),
    /// Rejected by the gate (the ratio, above 1); the variance was inflated.
    Rejected(f64),
    /// Not informative (no thrust, or a non-finite input): nothing changed.
    Skipped,
}

/// The one-state filter of (P16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoverThrustEstimator {
    theta: f64,
    var: f64,
}

impl Default for HoverThrustEstimator {
    fn default() -> Self {
        Self::new()
    }
}

impl HoverThrustEstimator {
    /// The model's ratio (1) with the initial variance.
    pub const fn new() -> Self {
        Self {
            theta: 1.0,
            var: HOVER_INITIAL_SIGMA * HOVER_INITIAL_SIGMA,
        }
    }

    /// Starts from `theta` (clamped to [`HOVER_RATIO_RANGE`]) with the initial variance.
    pub fn with_ratio(theta: f64) -> Self {
        let (lo, hi) = HOVER_RATIO_RANGE;
        Self {
            theta: if theta.is_finite() {
                clamp(theta, lo, hi)
            } else {
                1.0
            },
            ..Self::new()
        }
    }

    /// The hover thrust as a ratio of the model's weight `m g`.
    pub fn ratio(&self) -> f64 {
        self.theta
    }

    /// The variance of [`HoverThrustEstimator::ratio`].
    pub fn variance(&self) -> f64 {
        self.var
    }

    /// The state `[theta, P]`.
    pub fn parts(&self) -> [f64; 2] {
        [self.theta, self.var]
    }

    /// Restores [`HoverThrustEstimator::parts`]: the ratio within [`HOVER_RATIO_RANGE`], the
    /// variance positive and at most the initial one.
    pub fn from_parts(p: [f64; 2]) -> Option<Self> {
        let (lo, hi) = HOVER_RATIO_RANGE;
        let v_max = HOVER_INITIAL_SIGMA * HOVER_INITIAL_SIGMA;
        (p[0] >= lo && p[0] <= hi && p[1] > 0.0 && p[1] <= v_max).then_some(Self {
            theta: p[0],
            var: p[1],
        })
    }

    /// One period `dt` (s): the vertical thrust acceleration `a_t` that was applied
    /// (vertical thrust / model mass, m/s^2) and the vertical acceleration `a_z` measured
    /// over the period (m/s^2), with gravity `g`, process noise `q` (1/sqrt(s)) and
    /// measurement noise `r` (m/s^2).
    pub fn update(
        &mut self,
        a_t: f64,
        a_z: f64,
        g: f64,
        (q, r): (f64, f64),
        dt: f64,
    ) -> HoverUpdate {
        let finite = [a_t, a_z, g, q, r, dt].iter().all(|x| x.is_finite());
        if !finite || a_t <= 0.0 || dt <= 0.0 || r <= 0.0 {
            return HoverUpdate::Skipped;
        }
        let v_max = HOVER_INITIAL_SIGMA * HOVER_INITIAL_SIGMA;
        self.var = (self.var + q * q * dt).min(v_max);
        // (P16) a_z = a_T / theta - g, H = -a_T / theta^2
        let h = -a_t / (self.theta * self.theta);
        let s = h * h * self.var + r * r;
        let y = a_z - (a_t / self.theta - g);
        let ratio = y * y / (HOVER_GATE_SIGMA * HOVER_GATE_SIGMA * s);
        if ratio > 1.0 {
            self.var = (self.var * 1.5).min(v_max);
            return HoverUpdate::Rejected(ratio);
        }
        let k = self.var * h / s;
        let (lo, hi) = HOVER_RATIO_RANGE;
        self.theta = clamp(self.theta + k * y, lo, hi);
        // Joseph-free form, floored so the filter never stops listening
        self.var = ((1.0 - k * h) * self.var).max(1e-12);
        HoverUpdate::Accepted(ratio)
    }

    /// The ratio's standard deviation.
    pub fn sigma(&self) -> f64 {
        sqrt(self.var)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;
    const DT: f64 = 0.02;
    const NOISE: (f64, f64) = (0.005, 0.5);

    /// The vehicle with `theta_true`: a thrust `a_t` (per model mass) gives
    /// `a_t / theta_true - g`.
    fn fly(e: &mut HoverThrustEstimator, theta_true: f64, n: usize, wobble: f64) {
        for k in 0..n {
            // a thrust that varies about hover, as in flight
            let a_t = theta_true * G * (1.0 + wobble * (k as f64 * 0.37).sin());
            e.update(a_t, a_t / theta_true - G, G, NOISE, DT);
        }
    }

    #[test]
    fn converges_to_the_true_ratio_from_the_model_and_from_either_side() {
        for theta in [0.8, 1.0, 1.2, 1.35] {
            let mut e = HoverThrustEstimator::new();
            fly(&mut e, theta, 250, 0.05); // 5 s
            assert!((e.ratio() - theta).abs() < 1e-3, "{theta}: {}", e.ratio());
            assert!(e.sigma() < HOVER_INITIAL_SIGMA);
        }
    }

    #[test]
    fn one_outlier_is_rejected_and_moves_nothing() {
        let mut e = HoverThrustEstimator::new();
        fly(&mut e, 1.1, 500, 0.05);
        let before = e.ratio();
        let a_t = 1.1 * G;
        // a 3 g knock
        assert!(matches!(
            e.update(a_t, 30.0, G, NOISE, DT),
            HoverUpdate::Rejected(_)
        ));
        assert_eq!(e.ratio(), before);
        // and a real change (a payload: 1.1 -> 1.3) is followed within 2 s
        fly(&mut e, 1.3, 100, 0.05);
        assert!((e.ratio() - 1.3).abs() < 0.01, "{}", e.ratio());
    }

    #[test]
    fn no_thrust_or_bad_numbers_change_nothing_and_the_state_is_checked() {
        let mut e = HoverThrustEstimator::new();
        for (a_t, a_z) in [(0.0, -G), (-1.0, 0.0), (f64::NAN, 0.0), (G, f64::INFINITY)] {
            assert_eq!(e.update(a_t, a_z, G, NOISE, DT), HoverUpdate::Skipped);
        }
        assert_eq!(e, HoverThrustEstimator::new());
        // an estimate cannot leave its range, however wrong the measurements
        for _ in 0..10_000 {
            e.update(G, -G + 4.0, G, NOISE, DT); // theta = 2.45
        }
        assert!(e.ratio() <= HOVER_RATIO_RANGE.1);
        assert_eq!(HoverThrustEstimator::from_parts(e.parts()), Some(e));
        assert!(HoverThrustEstimator::from_parts([3.0, 0.01]).is_none());
        assert!(HoverThrustEstimator::from_parts([1.0, 0.0]).is_none());
        assert!(HoverThrustEstimator::from_parts([f64::NAN, 0.01]).is_none());
    }
}
