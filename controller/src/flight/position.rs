//! Position control inside the flight core: the filter, the law on the mission and the
//! source-loss failsafe of one vehicle, and the optical-flow bookkeeping (the pending flow
//! frame, the gyro averaged over its interval, the frame-rate meter).

use super::config::{PositionConfig, Source};
use super::flow::{FlowQualityGate, FlowRateMeter, FlowStuckDetector, OpticalFlow};
use super::types::{LawOutput, Note, PositionCounters, PositionLawOutput, PositionPhase};
use crate::control::{self, AttitudeLaw, Measured};
use crate::estimation::position::PositionFilter;
use crate::flat::FlatOutput;
use crate::params::Params;
use crate::position::{Failsafe, FailsafeState, FullState, PositionLaw};
use crate::so3::Vec3;

/// What one armed position tick asks for.
pub(super) struct Step {
    /// The law's output, `Ok(None)` when landed (motors off), `Err` when the law failed.
    pub law: Result<Option<LawOutput>, ()>,
    /// A note for the log.
    pub note: Option<Note>,
}

/// Position control: the filter, the law on the mission, the source-loss failsafe.
#[derive(Clone, Debug)]
pub(super) struct PositionControl {
    pub(super) config: PositionConfig,
    pub(super) pf: PositionFilter,
    pub(super) law: PositionLaw,
    pub(super) fs: Failsafe,
    /// At take-off: time, horizontal position, heading.
    pub(super) takeoff: Option<(f64, [f64; 2], f64)>,
    pub(super) phase: PositionPhase,
    pub(super) gate: FlowQualityGate,
    /// Whether the module repeats its motion while the gyro says its view turns.
    pub(super) stuck: FlowStuckDetector,
    pub(super) pending_flow: Option<OpticalFlow>,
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
    /// A reference the host gives each tick in place of the mission (absolute, world).
    pub(super) external: Option<FlatOutput>,
}

impl PositionControl {
    /// Position control from validated settings.
    pub(super) fn new(config: PositionConfig, pf: PositionFilter) -> Self {
        Self {
            law: PositionLaw::new(config.gains),
            fs: Failsafe::new(config.failsafe),
            config,
            pf,
            takeoff: None,
            phase: PositionPhase::Ground,
            gate: FlowQualityGate::default(),
            stuck: FlowStuckDetector::default(),
            pending_flow: None,
            gyro_sum: Vec3::zeros(),
            gyro_n: 0,
            last_frame: None,
            flow_rate: FlowRateMeter::default(),
            counters: PositionCounters::default(),
            linear_acc: None,
            external: None,
        }
    }

    /// Whether the source is the optical-flow module.
    pub(super) fn is_flow(&self) -> bool {
        matches!(self.config.source, Source::Flow { .. })
    }

    /// The source's health on the ground, for arming: `None` when it may arm.
    pub(super) fn arm_check(&self, t: f64) -> Option<Note> {
        // for motion capture its last accepted pose; for the flow module its link (on the
        // ground the flow may be below its range: its fixes start in the air, and the
        // failsafe gives it timeout_s from take-off). The zero-velocity fixes at rest do not
        // count (PositionFix::is_source).
        let age = match self.config.source {
            Source::Flow { .. } => self.last_frame.map(|f| t - f),
            Source::Mocap { .. } => self.pf.fix_age(t),
        };
        if !self.pf.is_started() {
            Some(Note::ArmRefusedUnhealthy("no position fix yet"))
        } else if age.is_none_or(|a| a.is_nan() || a > self.fs.config.timeout_s) {
            Some(Note::ArmRefusedUnhealthy("the position source is stale"))
        } else if let Source::Flow { rate_hz, .. } = self.config.source {
            self.flow_rate.arm_check(rate_hz)
        } else {
            None
        }
    }

    /// Take-off at `t` at heading `psi`: the mission's origin, a zero integral, a fresh
    /// failsafe.
    pub(super) fn take_off(&mut self, t: f64, psi: f64) {
        self.take_off_at(t, self.pf.xy(), psi);
    }

    /// Take-off at `t` from `origin` at heading `psi`.
    pub(super) fn take_off_at(&mut self, t: f64, origin: [f64; 2], psi: f64) {
        self.takeoff = Some((t, origin, psi));
        self.law.reset();
        self.fs = Failsafe::new(self.config.failsafe);
        self.phase = PositionPhase::Tracking;
    }

    /// One armed tick: the source failsafe (P15), then the position law on the mission, the
    /// failsafe's level descent (attitude + altitude laws, eqs. 27 and 33) or motors off
    /// once landed. With `truth` (an ideal core) the law takes its position and velocity,
    /// a fix that is always fresh.
    pub(super) fn step(
        &mut self,
        p: &Params,
        law: AttitudeLaw,
        t: f64,
        m: &Measured,
        psi: f64,
        truth: Option<&FullState>,
    ) -> Step {
        let (t0, origin, psi0) = self.takeoff.unwrap_or((t, self.pf.xy(), psi));
        // the source has timeout_s from take-off to deliver (the flow starts in the air)
        let fix_age = match truth {
            Some(_) => Some(0.0),
            None => self.pf.fix_age(t).map(|a| a.min(t - t0)),
        };
        let before = self.fs.state();
        self.linear_acc = None;
        match self.fs.update(t, fix_age, m.z, psi) {
            FailsafeState::Tracking => self.track(p, law, t - t0, (origin, psi0), m, truth),
            FailsafeState::Descending { .. } => {
                let note = matches!(before, FailsafeState::Tracking)
                    .then_some(Note::PositionLost { fix_age, z: m.z });
                self.phase = PositionPhase::Descending;
                let out = match self.fs.descent_reference(t) {
                    Some(d) => control::step(p, law, m, &d)
                        .map(|control| {
                            Some(LawOutput {
                                desired: d,
                                control,
                                position: None,
                            })
                        })
                        .map_err(|_| ()),
                    None => Err(()),
                };
                Step { law: out, note }
            }
            FailsafeState::Landed { .. } => {
                self.phase = PositionPhase::FailsafeLanded;
                let note = (!matches!(before, FailsafeState::Landed { .. }))
                    .then_some(Note::Landed { failsafe: true });
                Step {
                    law: Ok(None),
                    note,
                }
            }
        }
    }

    /// Tracking, `tm` s after take-off: the mission's landing, or the law on its reference.
    fn track(
        &mut self,
        p: &Params,
        law: AttitudeLaw,
        tm: f64,
        (origin, psi0): ([f64; 2], f64),
        m: &Measured,
        truth: Option<&FullState>,
    ) -> Step {
        let mission = &self.config.mission;
        if mission.lands() && tm >= mission.path_duration() && m.z <= self.fs.config.landed_z {
            self.phase = PositionPhase::MissionLanded;
            return Step {
                law: Ok(None),
                note: Some(Note::Landed { failsafe: false }),
            };
        }
        let flat = match self.external {
            Some(f) => f,
            None => {
                let mut f: FlatOutput = mission.at(tm);
                f.x += Vec3::new(origin[0], origin[1], 0.0);
                f.psi += psi0;
                f
            }
        };
        let s = match truth {
            Some(s) => *s,
            None => {
                let [x, y] = self.pf.xy();
                let [vx, vy] = self.pf.v_xy();
                FullState {
                    r: m.r,
                    omega: m.omega,
                    xi: Vec3::new(x, y, m.z),
                    v: Vec3::new(vx, vy, m.v_z),
                }
            }
        };
        self.phase = PositionPhase::Tracking;
        let dt = p.control_period();
        match self.law.step(p, law, &s, &flat, dt) {
            Ok(out) => {
                // the reference's acceleration, not the commanded one (which depends on
                // the estimate): docs/position-control.md (E7)
                self.linear_acc = Some(flat.a);
                let position = PositionLawOutput {
                    x_d: flat.x,
                    e_x: out.e_x,
                    e_v: out.e_v,
                    integral: self.law.integral(),
                    force_limit: out.limit.0,
                };
                Step {
                    law: Ok(Some(LawOutput {
                        desired: out.desired,
                        control: out.control,
                        position: Some(position),
                    })),
                    note: None,
                }
            }
            Err(_) => Step {
                law: Err(()),
                note: None,
            },
        }
    }
}
