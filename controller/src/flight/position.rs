//! Position control inside the flight core: the filter, the law on the mission and the
//! source-loss failsafe of one vehicle, and the optical-flow bookkeeping (the pending flow
//! frame, the gyro averaged over its interval, the frame-rate meter).

use super::config::{PositionConfig, Source};
use super::flow::{FlowQualityGate, FlowRateMeter, FlowStuckDetector, OpticalFlow};
use super::types::{LawOutput, Note, PositionCounters, PositionLawOutput, PositionPhase};
use crate::allocation::forward;
use crate::control::{self, AttitudeLaw, Measured};
use crate::estimation::position::PositionFilter;
use crate::flat::{FlatOutput, ShapeLimits, Shaper};
use crate::params::Params;
use crate::position::{
    Failsafe, FailsafeState, ForceLimit, FullState, HoverThrustEstimator, PositionLaw,
    HOVER_MIN_Z_M, SHORTFALL_SHARE,
};
use crate::so3::Vec3;

/// A position fix at most this old (s) makes the estimated velocity's change the attitude
/// estimator's linear acceleration (E7); an older one, the reference's.
pub const FIX_FRESH_S: f64 = 0.1;

/// What one armed tick applied, for the hover-thrust estimate at the next (P16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Applied {
    /// The tick's time (s).
    pub t: f64,
    /// Vertical velocity and altitude then (m/s, m).
    pub v_z: f64,
    pub z: f64,
    /// The vertical component of the thrust under the attitude then (N).
    pub f_up: f64,
    /// The body force of the command (N, body x and z).
    pub f_body: [f64; 2],
}

/// The world-vertical component of the body force `(f_x, 0, f_z)` under the attitude of `m`.
fn upward(m: &Measured, [f_x, f_z]: [f64; 2]) -> f64 {
    m.r[(2, 0)] * f_x + m.r[(2, 2)] * f_z
}

/// A thrust demand beyond the cap: since when, and the last demand and cap (N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Shortfall {
    pub since: f64,
    pub demand_n: f64,
    pub cap_n: f64,
}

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
    /// The linear acceleration for the attitude estimator (E7), set by each step.
    pub(super) linear_acc: Option<Vec3>,
    /// The estimated horizontal velocity of the last tracking tick, with its time: the next
    /// tick differences it for (E7).
    pub(super) last_v: Option<(f64, [f64; 2])>,
    /// A reference the host gives each tick in place of the mission (absolute, world).
    pub(super) external: Option<FlatOutput>,
    /// The hover thrust (P16).
    pub(super) hover: HoverThrustEstimator,
    /// Whether the estimate has started in this flight (at lift-off it takes over the
    /// integral's vertical trim).
    pub(super) hover_started: bool,
    /// What the last armed tick applied.
    pub(super) applied: Option<Applied>,
    /// A thrust demand beyond the cap, while it lasts.
    pub(super) shortfall: Option<Shortfall>,
    /// Setpoint shaping (P17).
    pub(super) shaper: Shaper,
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
            last_v: None,
            external: None,
            hover: HoverThrustEstimator::new(),
            hover_started: false,
            applied: None,
            shortfall: None,
            shaper: Shaper::new(),
        }
    }

    /// The hover thrust ratio the laws use: the estimate (P16), or 1 with it off.
    pub(super) fn hover_ratio(&self) -> f64 {
        if self.config.gains.hover_estimator {
            self.hover.ratio()
        } else {
            1.0
        }
    }

    /// Whether `t` is in the landing mission's descent to the ground, tracked (not the
    /// failsafe's descent, nor once landed).
    pub(super) fn landing(&self, t: f64) -> bool {
        let from = self.config.mission.landing_from();
        match (self.phase, self.takeoff, from) {
            (PositionPhase::Tracking, Some((t0, ..)), Some(l)) => t - t0 >= l,
            _ => false,
        }
    }

    /// (P16) The vertical acceleration since the last armed tick against the thrust it
    /// applied (averaged over the attitudes at both ends), above [`HOVER_MIN_Z_M`] at both
    /// ends and over about one control period.
    fn update_hover(&mut self, p: &Params, t: f64, m: &Measured) {
        let Some(a) = self.applied.take() else {
            return;
        };
        let dt = t - a.t;
        let period = p.control_period();
        let airborne = a.z > HOVER_MIN_Z_M && m.z > HOVER_MIN_Z_M;
        if !self.config.gains.hover_estimator || !airborne || (dt - period).abs() > 0.5 * period {
            return;
        }
        let g = self.config.gains;
        if !self.hover_started {
            // lift-off: the integral's vertical trim, k_i int e_z, becomes the estimate's
            // start, theta (g - k_i int e_z) / g, so the force does not jump, and the
            // integral starts again from zero
            // (`with_ratio` clamps it to HOVER_RATIO_RANGE)
            let mut i = self.law.integral();
            let theta = self.hover.ratio() * (1.0 - g.k_i[2] * i.z / p.g);
            self.hover = HoverThrustEstimator::with_ratio(theta);
            i.z = 0.0;
            // zero is always within the clamp
            let _ = self.law.set_integral(i);
            self.hover_started = true;
        }
        let a_t = 0.5 * (a.f_up + upward(m, a.f_body)) / p.m;
        let a_z = (m.v_z - a.v_z) / dt;
        self.hover
            .update(a_t, a_z, p.g, (g.hover_noise, g.hover_acc_noise), dt);
    }

    /// Records what this tick applies (none: the motors are off).
    fn record(&mut self, p: &Params, t: f64, m: &Measured, out: &Result<Option<LawOutput>, ()>) {
        self.applied = match out {
            Ok(Some(l)) => {
                let f = forward(p, &l.control.allocation.actuators).force;
                Some(Applied {
                    t,
                    v_z: m.v_z,
                    z: m.z,
                    f_up: upward(m, [f.x, f.z]),
                    f_body: [f.x, f.z],
                })
            }
            _ => None,
        };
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
        self.hover = HoverThrustEstimator::new();
        self.hover_started = false;
        self.applied = None;
        self.shortfall = None;
        self.shaper = Shaper::new();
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
        // the source has timeout_s from take-off to deliver (the flow starts in the air)
        let takeoff = self.takeoff.unwrap_or((t, self.pf.xy(), psi));
        self.update_hover(p, t, m);
        self.linear_acc = None;
        let mut note = None;
        if let Some(s) = self
            .shortfall
            .filter(|s| t - s.since >= self.fs.config.shortfall_s)
        {
            self.fs.land(t, m.z, psi);
            note = Some(Note::ThrustShortfall {
                demand_n: s.demand_n,
                cap_n: s.cap_n,
                hover_ratio: self.hover_ratio(),
                z: m.z,
            });
        }
        let step = self.step_state((p, law), (t, m, psi), takeoff, truth);
        if self.fs.state() != FailsafeState::Tracking || !matches!(step.law, Ok(Some(_))) {
            self.shortfall = None;
        }
        self.record(p, t, m, &step.law);
        Step {
            note: note.or(step.note),
            ..step
        }
    }

    /// The tick in the failsafe's state: tracking, the descent (with the hover thrust's
    /// mass, P16), or landed.
    fn step_state(
        &mut self,
        (p, law): (&Params, AttitudeLaw),
        (t, m, psi): (f64, &Measured, f64),
        (t0, origin, psi0): (f64, [f64; 2], f64),
        truth: Option<&FullState>,
    ) -> Step {
        let fix_age = match truth {
            Some(_) => Some(0.0),
            None => self.pf.fix_age(t).map(|a| a.min(t - t0)),
        };
        let before = self.fs.state();
        match self.fs.update(t, fix_age, m.z, psi) {
            FailsafeState::Tracking => self.track(p, law, t, (t0, origin, psi0), m, truth),
            FailsafeState::Descending { .. } => {
                let note = matches!(before, FailsafeState::Tracking)
                    .then_some(Note::PositionLost { fix_age, z: m.z });
                self.phase = PositionPhase::Descending;
                let p_hat = Params {
                    m: p.m * self.hover_ratio(),
                    ..*p
                };
                let out = match self.fs.descent_reference(t) {
                    Some(d) => control::step(&p_hat, law, m, &d)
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

    /// (E7) The world acceleration the attitude estimator takes out of the specific force:
    /// horizontally, the change of the velocity the law flies on (the position filter's, or
    /// the truth) over the last control period, between two ticks with a fresh position fix,
    /// bounded by what the tilt limit gives (`a_max`, g tan(tilt_max)); vertically, at the
    /// first tick, after a gap, and on or just after a stale fix (whose first fresh fix jumps
    /// the velocity), the reference's. Never the commanded acceleration, which points
    /// against the motion a disturbance causes.
    fn linear_acceleration(
        &mut self,
        (t, dt): (f64, f64),
        s: &FullState,
        flat: &FlatOutput,
        fresh: bool,
        a_max: f64,
    ) -> Vec3 {
        let v = [s.v.x, s.v.y];
        let last = core::mem::replace(&mut self.last_v, fresh.then_some((t, v)));
        match last {
            Some((t0, v0)) if fresh && t > t0 && t - t0 <= 1.5 * dt => {
                let h = t - t0;
                let a = [(v[0] - v0[0]) / h, (v[1] - v0[1]) / h];
                let n = crate::math::sqrt(a[0] * a[0] + a[1] * a[1]);
                let k = if n > a_max { a_max / n } else { 1.0 };
                Vec3::new(k * a[0], k * a[1], flat.a.z)
            }
            _ => flat.a,
        }
    }

    /// Tracking at `t`: the mission's landing, or the law on its reference; a thrust
    /// demand beyond the cap starts or extends a shortfall.
    fn track(
        &mut self,
        p: &Params,
        law: AttitudeLaw,
        t: f64,
        (t0, origin, psi0): (f64, [f64; 2], f64),
        m: &Measured,
        truth: Option<&FullState>,
    ) -> Step {
        let tm = t - t0;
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
        // (P17) a reference at rest that jumps is shaped, from the vehicle at take-off
        let sh = &self.config.shaping;
        let flat = if sh.enabled {
            if !self.shaper.is_started() {
                self.shaper.start(s.xi, flat.psi);
            }
            let g = &self.config.gains;
            let ttw = (g.min_thrust_to_weight, g.max_thrust_to_weight);
            self.shaper
                .shape(t, &flat, &ShapeLimits::of(p, g.tilt_max, ttw, sh))
        } else {
            flat
        };
        self.phase = PositionPhase::Tracking;
        let dt = p.control_period();
        let hover_ratio = self.hover_ratio();
        match self.law.step(p, law, &s, &flat, (hover_ratio, dt)) {
            Ok(out) => {
                let capped = out.limit.0 & ForceLimit::MAX_THRUST != 0;
                let weight_bound = out.demand_z >= SHORTFALL_SHARE * out.thrust_cap;
                self.shortfall = (capped && weight_bound).then(|| Shortfall {
                    since: self.shortfall.map_or(t, |s| s.since),
                    demand_n: out.demand,
                    cap_n: out.thrust_cap,
                });
                let fresh = truth.is_some() || self.pf.fix_age(t).is_some_and(|a| a <= FIX_FRESH_S);
                let a_max = p.g * crate::math::tan(self.config.gains.tilt_max);
                self.linear_acc = Some(self.linear_acceleration((t, dt), &s, &flat, fresh, a_max));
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
