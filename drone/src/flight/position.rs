//! Position control in the flight loop (issue 10): the filter, the law on the mission and
//! the source-loss failsafe of one vehicle, and the optical-flow frame-rate check of arming.

use super::{Note, PositionCounters, PositionPhase};
use crate::config::{Config, PositionSource};
use crate::mission::Mission;
use crate::msp;
use controller::control::{self, AttitudeLaw};
use controller::estimation::position::PositionFilter;
use controller::flat::FlatOutput;
use controller::position::{Failsafe as SourceFailsafe, FailsafeState, FullState, PositionLaw};
use controller::so3::Vec3;

/// Position control: the filter, the law on the mission, the source-loss failsafe.
pub(super) struct PositionControl {
    pub(super) source: PositionSource,
    pub(super) mission: Mission,
    pub(super) pf: PositionFilter,
    pub(super) law: PositionLaw,
    pub(super) fs: SourceFailsafe,
    /// At take-off: time, horizontal position, heading.
    pub(super) takeoff: Option<(f64, [f64; 2], f64)>,
    pub(super) phase: PositionPhase,
    pub(super) gate: msp::FlowQualityGate,
    pub(super) pending_flow: Option<msp::OpticalFlow>,
    pub(super) gyro_sum: Vec3,
    pub(super) gyro_n: u32,
    /// When the flow module's link last delivered a frame (its health on the ground, where
    /// the flow itself may be below its range).
    pub(super) last_frame: Option<f64>,
    /// The optical-flow module's frame rate, for the arming check.
    pub(super) flow_rate: FlowRateMeter,
    pub(super) counters: PositionCounters,
    /// The reference's acceleration for the attitude estimator (E7), set by each step.
    pub(super) linear_acc: Option<Vec3>,
}

/// The window over which the optical-flow frame rate is counted (s).
pub const FLOW_RATE_WINDOW_S: f64 = 5.0;
/// Arming is refused while the measured flow frame rate is off `[position] flow_rate_hz` by
/// more than this fraction: the flow's body rates are its counts divided by that interval
/// (`msp::flow_rates_body`), so the velocity would be off by the same ratio.
pub const FLOW_RATE_TOLERANCE: f64 = 0.2;

/// Optical-flow frames counted at the receiver: the first and last frame's times and the
/// frames from the first to the last, both included.
#[derive(Clone, Copy, Debug)]
struct FlowWindow {
    first: f64,
    last: f64,
    frames: u32,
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
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct FlowRateMeter {
    window: Option<FlowWindow>,
    complete: Option<f64>,
}

impl FlowRateMeter {
    /// Counts an optical-flow frame received at `t`. After a gap longer than `gap` s (a
    /// window across it would count the gap), or when time goes backwards, a new window
    /// starts.
    pub(super) fn count(&mut self, t: f64, gap: f64) {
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
    fn rate_hz(&self) -> Option<f64> {
        self.complete.or_else(|| {
            self.window
                .filter(|w| w.last - w.first >= 1.0 && w.frames >= 10)
                .and_then(|w| w.rate())
        })
    }

    /// Why arming is refused with `configured_hz` (`[position] flow_rate_hz`): the rate is not
    /// measured yet, or off by more than [`FLOW_RATE_TOLERANCE`]; `None` if it matches.
    pub(super) fn arm_check(&self, configured_hz: f64) -> Option<Note> {
        match self.rate_hz() {
            None => Some(Note::ArmRefusedUnhealthy(
                "the flow module's frame rate is not measured yet (it needs 1 s and 10 frames)",
            )),
            Some(measured_hz)
                if (measured_hz / configured_hz - 1.0).abs() > FLOW_RATE_TOLERANCE =>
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

impl PositionControl {
    /// One armed tick: the source failsafe (P15), then the position law on the mission, the
    /// failsafe's level descent (attitude + altitude laws, eqs. 27 and 33) or motors off
    /// once landed (`Ok(None)`). Also returns a note for the log and, when tracking, the
    /// reference position and the error `e_x`.
    #[allow(clippy::type_complexity)]
    pub(super) fn step(
        &mut self,
        cfg: &Config,
        t: f64,
        m: &control::Measured,
        psi: f64,
        dt: f64,
    ) -> (
        Result<Option<controller::allocation::Actuators>, ()>,
        Option<Note>,
        Option<([f64; 3], [f64; 3])>,
    ) {
        let (t0, origin, psi0) = self.takeoff.unwrap_or((t, self.pf.xy(), psi));
        // the source has timeout_s from take-off to deliver (the flow starts in the air)
        let fix_age = self.pf.fix_age(t).map(|a| a.min(t - t0));
        let before = self.fs.state();
        self.linear_acc = None;
        match self.fs.update(t, fix_age, m.z, psi) {
            FailsafeState::Tracking => {
                let tm = t - t0;
                if self.mission.lands()
                    && tm >= self.mission.path_duration()
                    && m.z <= self.fs.config.landed_z
                {
                    self.phase = PositionPhase::MissionLanded;
                    return (Ok(None), Some(Note::Landed { failsafe: false }), None);
                }
                let mut flat: FlatOutput = self.mission.at(tm);
                flat.x += Vec3::new(origin[0], origin[1], 0.0);
                flat.psi += psi0;
                let [x, y] = self.pf.xy();
                let [vx, vy] = self.pf.v_xy();
                let s = FullState {
                    r: m.r,
                    omega: m.omega,
                    xi: Vec3::new(x, y, m.z),
                    v: Vec3::new(vx, vy, m.v_z),
                };
                self.phase = PositionPhase::Tracking;
                match self
                    .law
                    .step(&cfg.vehicle, AttitudeLaw::Geometric, &s, &flat, dt)
                {
                    Ok(out) => {
                        // the reference's acceleration, not the commanded one (which
                        // depends on the estimate): docs/position-control.md (E7)
                        self.linear_acc = Some(flat.a);
                        (
                            Ok(Some(out.control.allocation.actuators)),
                            None,
                            Some((flat.x.into(), out.e_x.into())),
                        )
                    }
                    Err(_) => (Err(()), None, None),
                }
            }
            FailsafeState::Descending { .. } => {
                let note = matches!(before, FailsafeState::Tracking)
                    .then_some(Note::PositionLost { fix_age, z: m.z });
                self.phase = PositionPhase::Descending;
                let r = match self.fs.descent_reference(t) {
                    Some(d) => control::step(&cfg.vehicle, AttitudeLaw::Geometric, m, &d)
                        .map(|o| Some(o.allocation.actuators))
                        .map_err(|_| ()),
                    None => Err(()),
                };
                (r, note, None)
            }
            FailsafeState::Landed { .. } => {
                self.phase = PositionPhase::FailsafeLanded;
                let note = (!matches!(before, FailsafeState::Landed { .. }))
                    .then_some(Note::Landed { failsafe: true });
                (Ok(None), note, None)
            }
        }
    }
}
