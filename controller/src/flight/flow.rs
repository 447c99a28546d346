//! The optical-flow + range module as the flight core sees it: the two readings an MSP v2
//! module sends (INAV's `mspSensorOpflowDataMessage_t` and `mspSensorRangefinderDataMessage_t`),
//! INAV's scaling of raw motion counts into body flow rates, its quality hysteresis, and the
//! frame-rate meter of the arming check. One home for each: the flight binary's MSP codec, the
//! simulated module (`vehicle::flow`) and the FMUs all use these (`docs/position-sensors.md`).

use super::types::Note;
use crate::so3::Vec3;

/// INAV's default `opflow_scale` (raw motion counts per degree of flow), `sensors/opflow.c`.
pub const INAV_DEFAULT_OPFLOW_SCALE: f64 = 10.5;

/// One optical-flow reading (MSP2_SENSOR_OPTIC_FLOW payload).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OpticalFlow {
    /// Quality, 0..=255 (INAV uses `quality * 100 / 255` percent).
    pub quality: u8,
    /// Raw motion accumulated since the previous frame, sensor x (counts).
    pub motion_x: i32,
    /// Raw motion accumulated since the previous frame, sensor y (counts).
    pub motion_y: i32,
}

impl OpticalFlow {
    /// Quality in percent as INAV computes it (`quality * 100 / 255`, integer).
    pub fn quality_percent(&self) -> u8 {
        (self.quality as u32 * 100 / 255) as u8
    }
}

/// One range reading (MSP2_SENSOR_RANGEFINDER payload).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rangefinder {
    /// Quality, 0..=255.
    pub quality: u8,
    /// Distance along the sensor axis (mm); negative when out of range.
    pub distance_mm: i32,
}

/// Why a range reading is not a distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RangeInvalid {
    /// Quality 0.
    ZeroQuality,
    /// Distance `<= 0` (INAV maps it to `RANGEFINDER_OUT_OF_RANGE`).
    OutOfRange,
}

impl Rangefinder {
    /// Distance in metres, or why the reading is invalid: quality 0, or distance `<= 0`.
    pub fn distance_m(&self) -> Result<f64, RangeInvalid> {
        if self.quality == 0 {
            Err(RangeInvalid::ZeroQuality)
        } else if self.distance_mm <= 0 {
            Err(RangeInvalid::OutOfRange)
        } else {
            Ok(self.distance_mm as f64 * 1e-3)
        }
    }
}

/// Why flow cannot be converted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlowInvalid {
    /// The interval is not finite and positive.
    BadInterval(f64),
    /// The scale is not finite and positive.
    BadScale(f64),
}

/// Body-frame angular flow rates (rad/s, about body x and y of this project's FLU frame) from
/// one frame's raw motion, as INAV computes them (`sensors/opflow.c`) with its default
/// alignment `CW0_DEG_FLIP` (`x -> -x`, `y -> y`):
/// `rate = deg_to_rad(aligned_motion / dt / counts_per_deg)`.
///
/// `dt_s` is the interval the motion was accumulated over (INAV: the time between two
/// received frames), `counts_per_deg` INAV's `opflow_scale` ([`INAV_DEFAULT_OPFLOW_SCALE`]).
///
/// Convention (`docs/position-sensors.md`): the rates are those of a rotation that would
/// move the image as the ground moves, so a pure body rotation gives `rate = (p, q)` and a
/// translation at body velocity `v` over ground at range `r` along the sensor axis gives
/// `(v_y / r, -v_x / r)`; INAV's position estimator inverts exactly this.
pub fn flow_rates_body(
    flow: &OpticalFlow,
    dt_s: f64,
    counts_per_deg: f64,
) -> Result<[f64; 2], FlowInvalid> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(FlowInvalid::BadInterval(dt_s));
    }
    if !(counts_per_deg.is_finite() && counts_per_deg > 0.0) {
        return Err(FlowInvalid::BadScale(counts_per_deg));
    }
    let k = (1.0 / dt_s / counts_per_deg).to_radians();
    Ok([-(flow.motion_x as f64) * k, flow.motion_y as f64 * k])
}

/// The raw motion counts (`motion_x`, `motion_y`) a sensor reports for body flow rates
/// `rate` (rad/s) over `dt_s`: the inverse of [`flow_rates_body`], rounded to the nearest
/// count (saturating; a non-finite rate gives 0).
pub fn flow_counts(rate: [f64; 2], dt_s: f64, counts_per_deg: f64) -> [i32; 2] {
    let c = |r: f64| crate::math::round(r.to_degrees() * dt_s * counts_per_deg) as i32;
    [-c(rate[0]), c(rate[1])]
}

/// The shortest range a flow fix is scaled with (m): the module's rangefinder reads no
/// closer (a VL53L1X-class sensor), and a range near zero turns any flow into no velocity.
pub const FLOW_MIN_RANGE_M: f64 = 0.02;
/// How far the flow module's range may lie from the lidar's (both along body z, m): this
/// much, plus [`FLOW_RANGE_AGREE_REL`] of the lidar's range. It covers the two sensors'
/// mounting heights (the module a few cm above the ground when landed, the lidar's ground
/// offset subtracted) and their noise.
pub const FLOW_RANGE_AGREE_M: f64 = 0.25;
/// The share of the lidar's range added to [`FLOW_RANGE_AGREE_M`].
pub const FLOW_RANGE_AGREE_REL: f64 = 0.25;

/// Whether the flow module's `range` (m) is plausible: not below [`FLOW_MIN_RANGE_M`], and,
/// when the lidar has a reading `lidar_h` (m, along body z), within [`FLOW_RANGE_AGREE_M`] +
/// [`FLOW_RANGE_AGREE_REL`] `lidar_h` of it. A stuck or spoofed rangefinder (1 mm while the
/// lidar reads 0.6 m) fails it.
pub fn range_plausible(range: f64, lidar_h: Option<f64>) -> bool {
    range >= FLOW_MIN_RANGE_M
        && lidar_h.is_none_or(|h| {
            (range - h).abs() <= FLOW_RANGE_AGREE_M + FLOW_RANGE_AGREE_REL * h.abs()
        })
}

/// Frames of identical raw motion after which the module may be judged stuck
/// ([`FlowStuckDetector`]): 0.1 s at 100 Hz.
pub const STUCK_FRAMES: u32 = 10;
/// How far the rotation the gyro predicts must spread over such a run (raw counts, on
/// either axis) to judge the module stuck: a working module would have reported that
/// change of its image. One count is a body rate change of 0.17 rad/s at 100 Hz and INAV's
/// scale; 3 counts let a stuck module on a mission's legs fly the SIL's vehicle 105 m
/// away before anything changed that much.
pub const STUCK_SPREAD_COUNTS: f64 = 1.0;

/// A flow module that keeps reporting the same raw motion while the gyro says its view
/// turned (a frozen chip, a link that repeats its last frame), judged against the IMU.
///
/// A body rotation moves the image by the rotation itself (`flow_rates_body`: a rotation at
/// `(p, q)` reads as the rate `(p, q)`), so over a run of frames with identical raw motion
/// the rotational counts the gyro predicts for each frame must stay within a count for the
/// module to be believed: its translation flow would have to cancel every change of
/// the rotation exactly. The detector is judged stuck after [`STUCK_FRAMES`] identical
/// frames over which the predicted counts spread by [`STUCK_SPREAD_COUNTS`] or more, and
/// stays stuck until the motion changes. Identical frames in a calm hover (no rotation) are
/// what a working module reports too, and are not evidence: a module that sticks then is
/// caught at the vehicle's next rotation (a gust, a leg of the mission).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlowStuckDetector {
    /// The raw motion of the current run of identical frames, and the run's length.
    run: Option<([i32; 2], u32)>,
    /// The least and the largest rotational counts predicted over the run, per axis.
    lo: [f64; 2],
    hi: [f64; 2],
}

impl FlowStuckDetector {
    /// One frame `of`, with the bias-corrected body rate averaged over its interval
    /// (`omega`, rad/s) and the module's interval and scale: whether the module is stuck.
    pub fn update(
        &mut self,
        of: &OpticalFlow,
        omega: &Vec3,
        dt_s: f64,
        counts_per_deg: f64,
    ) -> bool {
        let m = [of.motion_x, of.motion_y];
        // the raw counts of a pure rotation (`flow_counts`, unrounded)
        let k = dt_s * counts_per_deg;
        let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
        let rot = [
            finite(-omega.x.to_degrees() * k),
            finite(omega.y.to_degrees() * k),
        ];
        match &mut self.run {
            Some((last, n)) if *last == m => {
                *n = n.saturating_add(1);
                for (i, r) in rot.iter().enumerate() {
                    self.lo[i] = self.lo[i].min(*r);
                    self.hi[i] = self.hi[i].max(*r);
                }
            }
            _ => {
                self.run = Some((m, 1));
                self.lo = rot;
                self.hi = rot;
            }
        }
        self.is_stuck()
    }

    /// Whether the current run says stuck.
    pub fn is_stuck(&self) -> bool {
        matches!(self.run, Some((_, n)) if n >= STUCK_FRAMES)
            && (0..2).any(|i| self.hi[i] - self.lo[i] >= STUCK_SPREAD_COUNTS)
    }

    /// The identical frames of the current run, and the spread of the rotation the gyro
    /// predicted over it (counts, the larger axis).
    pub fn run(&self) -> (u32, f64) {
        let n = self.run.map_or(0, |(_, n)| n);
        (n, (self.hi[0] - self.lo[0]).max(self.hi[1] - self.lo[1]))
    }

    /// The state as numbers: flag, motion x, y, run length, lo x, y, hi x, y.
    pub fn parts(&self) -> [f64; 8] {
        let (m, n) = self.run.unwrap_or(([0, 0], 0));
        [
            self.run.is_some() as u8 as f64,
            m[0] as f64,
            m[1] as f64,
            n as f64,
            self.lo[0],
            self.lo[1],
            self.hi[0],
            self.hi[1],
        ]
    }

    /// From [`FlowStuckDetector::parts`], checked: whole counts, finite spreads, `lo <= hi`.
    pub fn from_parts(p: &[f64; 8]) -> Option<Self> {
        let whole = |x: f64, max: f64| libm::trunc(x) == x && x.abs() <= max;
        let ok = (p[0] == 0.0 || p[0] == 1.0)
            && whole(p[1], i32::MAX as f64)
            && whole(p[2], i32::MAX as f64)
            && whole(p[3], u32::MAX as f64)
            && p[3] >= 0.0
            && p[4..].iter().all(|x| x.is_finite())
            && p[4] <= p[6]
            && p[5] <= p[7];
        ok.then(|| Self {
            run: (p[0] == 1.0).then_some(([p[1] as i32, p[2] as i32], p[3] as u32)),
            lo: [p[4], p[5]],
            hi: [p[6], p[7]],
        })
    }
}

/// INAV's hysteresis on the flow quality (`sensors/opflow.c`): flow becomes valid when the
/// quality reaches 35 %, invalid again when it drops to 10 %.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FlowQualityGate {
    valid: bool,
}

impl FlowQualityGate {
    /// Valid from this percentage up.
    pub const HIGH_PERCENT: u8 = 35;
    /// Invalid from this percentage down.
    pub const LOW_PERCENT: u8 = 10;

    /// Feeds one frame's quality; returns whether the flow is valid now.
    pub fn update(&mut self, flow: &OpticalFlow) -> bool {
        let q = flow.quality_percent();
        if self.valid {
            self.valid = q > Self::LOW_PERCENT;
        } else {
            self.valid = q >= Self::HIGH_PERCENT;
        }
        self.valid
    }

    /// Whether the flow is valid now.
    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// Restores the gate (a saved state).
    pub fn set_valid(&mut self, valid: bool) {
        self.valid = valid;
    }
}

/// The window over which the optical-flow frame rate is counted (s).
pub const FLOW_RATE_WINDOW_S: f64 = 5.0;
/// Arming is refused while the measured flow frame rate is off the configured `flow_rate_hz`
/// by more than this fraction: the flow's body rates are its counts divided by that interval
/// ([`flow_rates_body`]), so the velocity would be off by the same ratio.
pub const FLOW_RATE_TOLERANCE: f64 = 0.2;

/// Optical-flow frames counted at the receiver: the first and last frame's times and the
/// frames from the first to the last, both included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FlowWindow {
    pub(super) first: f64,
    pub(super) last: f64,
    pub(super) frames: u32,
}

impl FlowWindow {
    /// Frames per second between the first and the last frame.
    fn rate(&self) -> Option<f64> {
        (self.frames >= 2 && self.last > self.first)
            .then(|| (self.frames - 1) as f64 / (self.last - self.first))
    }
}

/// The optical-flow frame rate over [`FLOW_RATE_WINDOW_S`] windows, counted at the receiver
/// (frames read in one tick share its time; over a window that is one frame): the current
/// window and the rate of the last complete one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlowRateMeter {
    window: Option<FlowWindow>,
    complete: Option<f64>,
}

impl FlowRateMeter {
    /// The current window and the last complete window's rate (a saved state).
    pub(super) fn parts(&self) -> (Option<FlowWindow>, Option<f64>) {
        (self.window, self.complete)
    }

    /// A meter from [`FlowRateMeter::parts`].
    pub(super) fn from_parts(window: Option<FlowWindow>, complete: Option<f64>) -> Self {
        Self { window, complete }
    }

    /// Counts an optical-flow frame received at `t`. After a gap longer than `gap` s (a
    /// window across it would count the gap), or when time goes backwards, a new window
    /// starts.
    pub fn count(&mut self, t: f64, gap: f64) {
        let fresh = FlowWindow {
            first: t,
            last: t,
            frames: 1,
        };
        self.window = Some(match self.window {
            Some(w) if t >= w.last && t - w.last <= gap => {
                if t - w.first >= FLOW_RATE_WINDOW_S {
                    self.complete = w.rate().or(self.complete);
                    fresh
                } else {
                    FlowWindow {
                        last: t,
                        frames: w.frames.saturating_add(1),
                        ..w
                    }
                }
            }
            _ => fresh,
        });
    }

    /// The frame rate (Hz): the last complete window's, else the current window's once it
    /// spans 1 s and 10 frames.
    pub fn rate_hz(&self) -> Option<f64> {
        self.complete.or_else(|| {
            self.window
                .filter(|w| w.last - w.first >= 1.0 && w.frames >= 10)
                .and_then(|w| w.rate())
        })
    }

    /// Why arming is refused with `configured_hz`: the rate is not measured yet, or off by
    /// more than [`FLOW_RATE_TOLERANCE`]; `None` if it matches.
    pub fn arm_check(&self, configured_hz: f64) -> Option<Note> {
        match self.rate_hz() {
            None => Some(Note::ArmRefusedUnhealthy(
                "the flow module's frame rate is not measured yet (it needs 1 s and 10 frames)",
            )),
            Some(measured_hz)
                if crate::math::abs(measured_hz / configured_hz - 1.0) > FLOW_RATE_TOLERANCE =>
            {
                Some(Note::FlowRateMismatch {
                    measured_hz,
                    configured_hz,
                })
            }
            Some(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_range_the_lidar_contradicts_is_implausible() {
        // the module 10 cm above the lidar's zero, hovering at 0.6 m
        assert!(range_plausible(0.70, Some(0.6)));
        assert!(range_plausible(0.10, Some(0.0)));
        // 1 mm while the lidar reads 0.6 m; frozen at the ground's range while climbing
        assert!(!range_plausible(0.001, Some(0.6)));
        assert!(!range_plausible(0.10, Some(1.2)));
        // below the rangefinder's shortest, whatever the lidar says; none: the module alone
        assert!(!range_plausible(0.01, None));
        assert!(range_plausible(0.5, None));
        assert!(!range_plausible(f64::NAN, Some(0.6)));
    }

    #[test]
    fn flow_scaling_follows_inav() {
        // 21 counts on y over 20 ms at 10.5 counts/deg: 2 deg / 0.02 s = 100 deg/s
        let f = OpticalFlow {
            quality: 255,
            motion_x: 21,
            motion_y: 21,
        };
        let r = flow_rates_body(&f, 0.02, INAV_DEFAULT_OPFLOW_SCALE).unwrap();
        assert!((r[0] + 100f64.to_radians()).abs() < 1e-12);
        assert!((r[1] - 100f64.to_radians()).abs() < 1e-12);
        assert_eq!(flow_counts(r, 0.02, INAV_DEFAULT_OPFLOW_SCALE), [21, 21]);
        assert_eq!(
            flow_rates_body(&f, 0.0, 10.5),
            Err(FlowInvalid::BadInterval(0.0))
        );
        assert!(matches!(
            flow_rates_body(&f, 0.01, f64::NAN),
            Err(FlowInvalid::BadScale(_))
        ));
        // pure rotation: compensated, no velocity; forward flight: -rate_y r = v_x
        use crate::estimation::position::flow_body_velocity;
        use crate::so3::Vec3;
        let v = flow_body_velocity([0.3, -0.2], &Vec3::new(0.3, -0.2, 1.0), 2.0);
        assert_eq!(v, [0.0, 0.0]);
        assert_eq!(
            flow_body_velocity([0.0, -0.5], &Vec3::zeros(), 2.0),
            [1.0, 0.0]
        );
        assert_eq!(
            flow_body_velocity([0.25, 0.0], &Vec3::zeros(), 2.0),
            [0.0, 0.5]
        );
    }

    #[test]
    fn quality_gate_has_inav_hysteresis() {
        let q = |quality| OpticalFlow {
            quality,
            motion_x: 0,
            motion_y: 0,
        };
        let mut g = FlowQualityGate::default();
        assert!(!g.update(&q(80))); // 31 %
        assert!(g.update(&q(90))); // 35 %
        assert!(g.update(&q(30))); // 11 %
        assert!(!g.update(&q(28))); // 10 %
        assert!(!g.update(&q(85))); // 33 %
    }

    #[test]
    fn range_validity_follows_inav() {
        let r = |quality, distance_mm| Rangefinder {
            quality,
            distance_mm,
        };
        assert_eq!(r(200, 600).distance_m(), Ok(0.6));
        assert_eq!(r(0, 600).distance_m(), Err(RangeInvalid::ZeroQuality));
        assert_eq!(r(200, -1).distance_m(), Err(RangeInvalid::OutOfRange));
    }
}
