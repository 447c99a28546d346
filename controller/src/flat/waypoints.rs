//! Waypoint paths: a list of waypoints flown as degree-9 segments (smooth to snap), each
//! from rest to rest, with holds.

use super::*;

/// Most waypoints in a [`WaypointPath`] (no heap: a fixed array).
pub const MAX_WAYPOINTS: usize = 64;

/// One waypoint: where, with what heading, reached how long after the previous one, and
/// held for how long.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Waypoint {
    /// Position (m, NWU).
    pub x: [f64; 3],
    /// Heading (deg).
    #[cfg_attr(feature = "serde", serde(default))]
    pub psi_deg: f64,
    /// Time of the segment from the previous waypoint (s); ignored for the first.
    #[cfg_attr(feature = "serde", serde(default))]
    pub time: f64,
    /// Time to hold here after arriving (s).
    #[cfg_attr(feature = "serde", serde(default))]
    pub hold: f64,
}

/// Waypoints joined by straight rest-to-rest segments with the degree-9 smooth step (P7):
/// position, heading and their derivatives up to snap are continuous everywhere (all zero
/// at each waypoint). The vehicle stops at every waypoint.
#[derive(Clone, Debug, PartialEq)]
pub struct WaypointPath {
    points: [Waypoint; MAX_WAYPOINTS],
    len: usize,
}

/// Peak of `|s''|` of [`smoothstep9`] on `[0, 1]` (at `u = 0.311` and `u = 0.689`).
pub const SMOOTHSTEP9_PEAK_ACCEL: f64 = 9.37198;

impl WaypointPath {
    /// Checks and stores `points`: 1 to [`MAX_WAYPOINTS`], finite coordinates within
    /// [`MAX_COORD`], segment times in `[0.1, 1e4]` s, holds in `[0, 1e4]` s.
    pub fn new(points: &[Waypoint]) -> Result<Self, ReferenceError> {
        if points.is_empty() {
            return Err(ReferenceError::Waypoint {
                index: 0,
                problem: "the list is empty; give at least one waypoint",
            });
        }
        if points.len() > MAX_WAYPOINTS {
            return Err(ReferenceError::Waypoint {
                index: MAX_WAYPOINTS,
                problem: "too many waypoints (at most 64)",
            });
        }
        for (i, w) in points.iter().enumerate() {
            if !w.x.iter().all(|c| c.is_finite() && abs(*c) <= MAX_COORD) {
                return Err(ReferenceError::Waypoint {
                    index: i,
                    problem: "x must be three finite coordinates within 1e4 m",
                });
            }
            if !(w.psi_deg.is_finite() && abs(w.psi_deg) <= 1800.0) {
                return Err(ReferenceError::Waypoint {
                    index: i,
                    problem: "psi_deg must be finite and within +/-1800 deg",
                });
            }
            if i > 0 && !(w.time.is_finite() && (0.1..=1e4).contains(&w.time)) {
                return Err(ReferenceError::Waypoint {
                    index: i,
                    problem:
                        "time (of the segment from the previous waypoint) must be in [0.1, 1e4] s",
                });
            }
            if !(w.hold.is_finite() && (0.0..=1e4).contains(&w.hold)) {
                return Err(ReferenceError::Waypoint {
                    index: i,
                    problem: "hold must be in [0, 1e4] s",
                });
            }
        }
        let mut p = [Waypoint::default(); MAX_WAYPOINTS];
        p[..points.len()].copy_from_slice(points);
        Ok(Self {
            points: p,
            len: points.len(),
        })
    }

    /// The waypoints.
    pub fn points(&self) -> &[Waypoint] {
        &self.points[..self.len]
    }

    /// Time at which the last waypoint is reached and its hold ends (s).
    pub fn duration(&self) -> f64 {
        self.points()
            .iter()
            .enumerate()
            .map(|(i, w)| if i > 0 { w.time + w.hold } else { w.hold })
            .sum()
    }

    /// Checks every segment against the tilt limit with its vertical acceleration: along a
    /// segment `Delta` of time `T` the acceleration is `Delta s''(u) / T^2`, so the tilt
    /// `atan(|a_h| / (g + a_z))` is largest where the segment accelerates downward, at
    /// `|s''| = ` [`SMOOTHSTEP9_PEAK_ACCEL`]: the horizontal peak `|Delta_h| P / T^2` must
    /// stay within `(g - |Delta_z| P / T^2) tan(tilt_max)`.
    pub fn check_tilt(&self, g: f64, tilt_max: f64) -> Result<(), ReferenceError> {
        let tan_max = crate::math::tan(tilt_max);
        for (i, w) in self.points().windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            let k = SMOOTHSTEP9_PEAK_ACCEL / (b.time * b.time);
            let h = hypot2(b.x[0] - a.x[0], b.x[1] - a.x[1]) * k;
            let down = abs(b.x[2] - a.x[2]) * k;
            if down >= g {
                return Err(ReferenceError::Waypoint {
                    index: i + 1,
                    problem: "its segment is vertically infeasible: it needs a downward acceleration of g or more (faster than free fall); give it more time",
                });
            }
            let limit = (g - down) * tan_max;
            if h > limit {
                return Err(ReferenceError::Infeasible {
                    accel: h,
                    limit,
                    tilt_max_deg: tilt_max.to_degrees(),
                });
            }
        }
        Ok(())
    }

    /// Peak horizontal acceleration over all segments (m/s^2).
    pub fn peak_accel(&self) -> f64 {
        self.points()
            .windows(2)
            .map(|w| {
                let d = hypot2(w[1].x[0] - w[0].x[0], w[1].x[1] - w[0].x[1]);
                d * SMOOTHSTEP9_PEAK_ACCEL / (w[1].time * w[1].time)
            })
            .fold(0.0, f64::max)
    }

    /// The flat output at time `t` (s): before the first waypoint's hold ends, at it; then
    /// each segment in turn; after the last, at rest there.
    pub fn at(&self, t: f64) -> FlatOutput {
        let pts = self.points();
        let first = pts[0];
        let rest = |w: &Waypoint| FlatOutput::at_rest(Vec3::from(w.x), w.psi_deg.to_radians());
        let mut t0 = first.hold;
        if t < t0 {
            return rest(&first);
        }
        for i in 1..pts.len() {
            let (a, b) = (pts[i - 1], pts[i]);
            if t < t0 + b.time {
                let s = smoothstep9((t - t0) / b.time);
                let dx = Vec3::from(b.x) - Vec3::from(a.x);
                let dpsi = (b.psi_deg - a.psi_deg).to_radians();
                let tt = b.time;
                let k = [
                    1.0,
                    1.0 / tt,
                    1.0 / (tt * tt),
                    1.0 / (tt * tt * tt),
                    1.0 / (tt * tt * tt * tt),
                ];
                return FlatOutput {
                    x: Vec3::from(a.x) + dx * s[0],
                    v: dx * (s[1] * k[1]),
                    a: dx * (s[2] * k[2]),
                    jerk: dx * (s[3] * k[3]),
                    snap: dx * (s[4] * k[4]),
                    psi: a.psi_deg.to_radians() + dpsi * s[0],
                    psi_dot: dpsi * s[1] * k[1],
                    psi_ddot: dpsi * s[2] * k[2],
                };
            }
            t0 += b.time;
            if t < t0 + b.hold {
                return rest(&b);
            }
            t0 += b.hold;
        }
        rest(&pts[pts.len() - 1])
    }
}
