//! Setpoint shaping (P17 of `docs/position-control.md`): a setpoint that jumps (a step, a
//! waypoint or a position the host sets, a heading change) becomes a degree-9 segment from
//! where the shaped reference is, with its velocity, acceleration, jerk and snap, to the
//! new setpoint at rest. Its duration is the shortest whose peaks keep within the vehicle's
//! limits:
//! - acceleration: a share of the tilt limit horizontally, `g tan(tilt_max)`, and of the
//!   thrust margin vertically, `g (max_thrust_to_weight - 1)` up and
//!   `g (1 - min_thrust_to_weight)` down;
//! - jerk: the tilt rate the attitude loop may be asked for, `|j| <= g tilt_rate_max`
//!   (the thrust axis turns at about `|j| / g`);
//! - the fifth derivative: the tilt servos' speed. The pitch torque is made by tilting the
//!   rotors, `tau_2 = l_p F sin(beta)` (eq. 12), and on the reference
//!   `tau_2 = J_2 theta_ddot` with `theta ~ a_x / g`, so the servo turns at about
//!   `J_2 |d^5 x / dt^5| / (g l_p m g)`, held within a share of `servo_rate_max` (the AX-12A's
//!   no-load 6.18 rad/s);
//! - the heading's rate and acceleration.
//!
//! A reference that moves (any derivative non-zero: a figure-eight, a mission's segment) is
//! passed through unchanged and the shaper follows it, so that a jump after it starts from
//! its motion. No heap; a plan is a 5 x 5 solve and at most [`MAX_TRIES`] duration checks.

use super::FlatOutput;
use crate::field::Field;
use crate::math::{abs, sqrt, tan};
use crate::params::{ParamError, Params};
use crate::so3::Vec3;
use core::f64::consts::PI;

/// Numbers of [`Shaper::parts`].
pub const SHAPER_STATE_LEN: usize = 70;

/// Samples per duration check (a peak between samples may pass its limit by about 1 %).
const SAMPLES: usize = 128;
/// Most durations tried per plan, each 15 % longer than the last (the last is 240 times
/// the first).
pub const MAX_TRIES: usize = 40;
/// Peaks of the degree-9 rest-to-rest step's derivatives on `[0, 1]`: `s'`, `s''`, `s'''`,
/// `s''''`, `s'''''` (at u = 0).
pub const STEP9_PEAKS: [f64; 5] = [2.4609375, 9.371976, 78.75, 622.5327, 15120.0];

/// The shaping settings: `[position.shaping]`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct ShapingConfig {
    /// Shape setpoints that jump (off: a step is flown as it is given).
    pub enabled: bool,
    /// The share of each limit a shaped path may use (the rest is the feedback's).
    pub margin: f64,
    /// The fastest the thrust axis may be asked to turn (rad/s).
    pub tilt_rate_max: f64,
    /// The tilt servos' speed (rad/s): the AX-12A's no-load 59 rpm.
    pub servo_rate_max: f64,
    /// The fastest heading change (rad/s).
    pub psi_rate_max: f64,
    /// The largest heading acceleration (rad/s^2).
    pub psi_accel_max: f64,
}

impl Default for ShapingConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            margin: 0.6,
            tilt_rate_max: 0.8,
            servo_rate_max: 6.18,
            psi_rate_max: 1.5,
            psi_accel_max: 3.0,
        }
    }
}

impl ShapingConfig {
    /// The schema, in [`ShapingConfig::values`] order (`enabled` is a switch).
    #[rustfmt::skip]
    pub const FIELDS: [Field; 5] = [
        Field::above("margin", 0.0, 1.0, "", "Share of each limit (tilt, thrust margin, tilt rate, servo speed) a shaped setpoint may use (P17)"),
        Field::closed("tilt_rate_max", 0.05, 20.0, "rad/s", "Fastest turn of the thrust axis a shaped setpoint asks for: |jerk| <= g tilt_rate_max (P17)"),
        Field::closed("servo_rate_max", 0.1, 50.0, "rad/s", "Speed of the tilt servos (AX-12A: 6.18 rad/s, 59 rpm); bounds the fifth derivative of a shaped setpoint (P17)"),
        Field::closed("psi_rate_max", 0.05, 20.0, "rad/s", "Fastest heading change of a shaped heading setpoint (P17)"),
        Field::closed("psi_accel_max", 0.05, 100.0, "rad/s2", "Largest heading acceleration of a shaped heading setpoint (P17)"),
    ];

    /// The values in [`ShapingConfig::FIELDS`] order.
    pub fn values(&self) -> [f64; 5] {
        [
            self.margin,
            self.tilt_rate_max,
            self.servo_rate_max,
            self.psi_rate_max,
            self.psi_accel_max,
        ]
    }

    /// Checks every field against [`ShapingConfig::FIELDS`].
    pub fn validate(&self) -> Result<(), ParamError> {
        crate::field::check_all(&Self::FIELDS, &self.values())
    }
}

/// The peaks a shaped path may reach, from the settings, the vehicle and the law's limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeLimits {
    /// Horizontal acceleration (m/s^2).
    pub a_h: f64,
    /// Vertical acceleration up (m/s^2).
    pub a_up: f64,
    /// Vertical acceleration down (m/s^2).
    pub a_down: f64,
    /// Jerk (m/s^3).
    pub jerk: f64,
    /// The fifth derivative (m/s^5).
    pub d5: f64,
    /// Heading rate (rad/s).
    pub psi_rate: f64,
    /// Heading acceleration (rad/s^2).
    pub psi_accel: f64,
}

impl ShapeLimits {
    /// The limits of (P17) for vehicle `p`, the law's `tilt_max` and thrust-to-weight
    /// bounds `(min, max)`, and `c`.
    pub fn of(
        p: &Params,
        tilt_max: f64,
        (ttw_min, ttw_max): (f64, f64),
        c: &ShapingConfig,
    ) -> Self {
        let k = c.margin;
        let w = p.m * p.g;
        Self {
            a_h: k * p.g * tan(tilt_max),
            a_up: k * p.g * (ttw_max - 1.0).max(0.0),
            a_down: k * p.g * (1.0 - ttw_min).max(0.0),
            jerk: k * p.g * c.tilt_rate_max,
            d5: k * c.servo_rate_max * p.g * p.l_p * w / p.inertia[1],
            psi_rate: k * c.psi_rate_max,
            psi_accel: k * c.psi_accel_max,
        }
    }
}

/// A degree-9 segment over `dur` from `t0`: `q(u) = sum b_k u^k`, `u = (t - t0) / dur`, per
/// coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment<const N: usize> {
    t0: f64,
    dur: f64,
    b: [[f64; 10]; N],
}

/// Falling factorial `k (k - 1) ... (k - n + 1)`.
fn falling(k: usize, n: usize) -> f64 {
    (0..n).map(|i| (k - i) as f64).product()
}

impl<const N: usize> Segment<N> {
    /// From `start` (per coordinate: value and derivatives 1..4) to `end` at rest, over
    /// `dur`.
    fn plan(t0: f64, dur: f64, start: &[[f64; 5]; N], end: &[f64; N]) -> Self {
        let mut b = [[0.0; 10]; N];
        for (n, row) in b.iter_mut().enumerate() {
            // b_k = q^(k)(0) dur^k / k!
            let mut scale = 1.0;
            for k in 0..5 {
                row[k] = start[n][k] * scale / falling(k, k);
                scale *= dur;
            }
            // at u = 1: q = end, q' .. q'''' = 0; unknown b_5 .. b_9
            let mut m = [[0.0; 6]; 5];
            for (i, mi) in m.iter_mut().enumerate() {
                for (j, mij) in mi[..5].iter_mut().enumerate() {
                    *mij = falling(5 + j, i);
                }
                let known: f64 = (i..5).map(|k| falling(k, i) * row[k]).sum();
                mi[5] = if i == 0 { end[n] } else { 0.0 } - known;
            }
            // one round of refinement on the residual: the matrix spans 1 to 3024
            let m0 = m;
            let mut x = solve5(&mut m);
            let mut r = m0;
            for (ri, mi) in r.iter_mut().zip(m0.iter()) {
                ri[5] = mi[5] - (0..5).map(|j| mi[j] * x[j]).sum::<f64>();
            }
            let dx = solve5(&mut r);
            for (xj, dj) in x.iter_mut().zip(dx) {
                *xj += dj;
            }
            row[5..].copy_from_slice(&x);
        }
        Self { t0, dur, b }
    }

    /// Value and derivatives 1..5 of each coordinate at `t` (at rest at the end after it).
    fn at(&self, t: f64) -> [[f64; 6]; N] {
        let u = ((t - self.t0) / self.dur).clamp(0.0, 1.0);
        let mut out = [[0.0; 6]; N];
        for (n, o) in out.iter_mut().enumerate() {
            let mut scale = 1.0;
            for (d, od) in o.iter_mut().enumerate() {
                // q^(d)(u) / dur^d, Horner on the derivative's coefficients
                let mut acc = 0.0;
                for k in (d..10).rev() {
                    acc = acc * u + falling(k, d) * self.b[n][k];
                }
                *od = acc / scale;
                scale *= self.dur;
            }
        }
        out
    }

    fn ends(&self) -> f64 {
        self.t0 + self.dur
    }
}

/// Gaussian elimination with partial pivoting on the augmented 5 x 6 matrix (the
/// segment's end conditions, always regular).
fn solve5(m: &mut [[f64; 6]; 5]) -> [f64; 5] {
    for c in 0..5 {
        let p = (c..5)
            .max_by(|&a, &b| abs(m[a][c]).total_cmp(&abs(m[b][c])))
            .unwrap_or(c);
        m.swap(c, p);
        let pivot = m[c];
        for row in m[c + 1..].iter_mut() {
            let f = row[c] / pivot[c];
            for (x, p) in row[c..].iter_mut().zip(&pivot[c..]) {
                *x -= f * p;
            }
        }
    }
    let mut x = [0.0; 5];
    for r in (0..5).rev() {
        let s: f64 = (r + 1..5).map(|k| m[r][k] * x[k]).sum();
        x[r] = (m[r][5] - s) / m[r][r];
    }
    x
}

/// Whether a flat output moves (any derivative of position or heading is non-zero).
fn moves(f: &FlatOutput) -> bool {
    [f.v, f.a, f.jerk, f.snap]
        .iter()
        .any(|d| d.iter().any(|c| *c != 0.0))
        || f.psi_dot != 0.0
        || f.psi_ddot != 0.0
}

/// The setpoint shaper of (P17): its plans for position and heading, and the setpoint
/// each is heading for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shaper {
    pos: Option<Segment<3>>,
    psi: Option<Segment<1>>,
    /// The last output (where the reference is when nothing is planned).
    last: FlatOutput,
    /// The setpoint the plans head for.
    target: (Vec3, f64),
    /// Where the heading plan ends (the setpoint modulo a full turn).
    psi_end: f64,
    started: bool,
}

impl Default for Shaper {
    fn default() -> Self {
        Self::new()
    }
}

impl Shaper {
    /// A shaper that starts at the first reference it is given ([`Shaper::start`] sets
    /// where it starts instead).
    pub fn new() -> Self {
        Self {
            pos: None,
            psi: None,
            last: FlatOutput::default(),
            target: (Vec3::zeros(), 0.0),
            psi_end: 0.0,
            started: false,
        }
    }

    /// Whether it has a starting point ([`Shaper::start`], or a first reference).
    pub fn is_started(&self) -> bool {
        self.started
    }

    /// Starts at rest at `x`, heading `psi` (the vehicle at take-off): the first setpoint
    /// is shaped from there.
    pub fn start(&mut self, x: Vec3, psi: f64) {
        *self = Self {
            last: FlatOutput::at_rest(x, psi),
            target: (x, psi),
            psi_end: psi,
            started: true,
            ..Self::new()
        };
    }

    /// The state as numbers: the flags (started, a position plan, a heading plan), each
    /// plan's start, duration and coefficients, the last output, the setpoint and the
    /// heading plan's end.
    pub fn parts(&self) -> [f64; SHAPER_STATE_LEN] {
        let mut out = [0.0; SHAPER_STATE_LEN];
        let flag = |b: bool| b as u8 as f64;
        out[..3].copy_from_slice(&[
            flag(self.started),
            flag(self.pos.is_some()),
            flag(self.psi.is_some()),
        ]);
        let mut at = 3;
        let mut put = |xs: &[f64]| {
            out[at..at + xs.len()].copy_from_slice(xs);
            at += xs.len();
        };
        let p = self.pos.unwrap_or(Segment {
            t0: 0.0,
            dur: 1.0,
            b: [[0.0; 10]; 3],
        });
        put(&[p.t0, p.dur]);
        p.b.iter().for_each(|row| put(row));
        let h = self.psi.unwrap_or(Segment {
            t0: 0.0,
            dur: 1.0,
            b: [[0.0; 10]; 1],
        });
        put(&[h.t0, h.dur]);
        put(&h.b[0]);
        let f = &self.last;
        for v in [f.x, f.v, f.a, f.jerk, f.snap] {
            put(v.as_slice());
        }
        put(&[f.psi, f.psi_dot, f.psi_ddot]);
        put(self.target.0.as_slice());
        put(&[self.target.1, self.psi_end]);
        out
    }

    /// Restores [`Shaper::parts`]: every number finite, flags 0 or 1, durations positive.
    pub fn from_parts(d: &[f64; SHAPER_STATE_LEN]) -> Option<Self> {
        let flag = |x: f64| (x == 0.0 || x == 1.0).then_some(x == 1.0);
        if !d.iter().all(|x| x.is_finite()) {
            return None;
        }
        let (started, has_pos, has_psi) = (flag(d[0])?, flag(d[1])?, flag(d[2])?);
        let mut pos = Segment {
            t0: d[3],
            dur: d[4],
            b: [[0.0; 10]; 3],
        };
        for (n, row) in pos.b.iter_mut().enumerate() {
            row.copy_from_slice(&d[5 + 10 * n..15 + 10 * n]);
        }
        let mut psi = Segment {
            t0: d[35],
            dur: d[36],
            b: [[0.0; 10]; 1],
        };
        psi.b[0].copy_from_slice(&d[37..47]);
        if pos.dur <= 0.0 || psi.dur <= 0.0 {
            return None;
        }
        let v = |at: usize| Vec3::new(d[at], d[at + 1], d[at + 2]);
        let last = FlatOutput {
            x: v(47),
            v: v(50),
            a: v(53),
            jerk: v(56),
            snap: v(59),
            psi: d[62],
            psi_dot: d[63],
            psi_ddot: d[64],
        };
        Some(Self {
            pos: has_pos.then_some(pos),
            psi: has_psi.then_some(psi),
            last,
            target: (v(65), d[68]),
            psi_end: d[69],
            started,
        })
    }

    /// Whether a plan is being flown.
    pub fn is_shaping(&self) -> bool {
        self.pos.is_some() || self.psi.is_some()
    }

    /// The shaped reference at `t` for the reference `r` (absolute, world), within
    /// `limits`: `r` itself while it moves; otherwise the plans toward it, made again when
    /// it jumps, from where the shaped reference is (the plans', or the last moving
    /// reference's, position and derivatives).
    pub fn shape(&mut self, t: f64, r: &FlatOutput, limits: &ShapeLimits) -> FlatOutput {
        if !self.started {
            self.start(r.x, r.psi);
        }
        if moves(r) || !r.is_finite() {
            self.start(r.x, r.psi);
            self.last = *r;
            return *r;
        }
        let now = if self.is_shaping() {
            self.evaluate(t)
        } else {
            self.last
        };
        if r.x != self.target.0 {
            let start = [0, 1, 2].map(|k| [now.x[k], now.v[k], now.a[k], now.jerk[k], now.snap[k]]);
            self.pos = Some(plan_position(t, &start, &r.x, limits));
            self.target.0 = r.x;
        }
        if r.psi != self.target.1 {
            let start = [[now.psi, now.psi_dot, now.psi_ddot, 0.0, 0.0]];
            let (seg, end) = plan_heading(t, &start, r.psi, limits);
            self.psi = Some(seg);
            (self.target.1, self.psi_end) = (r.psi, end);
        }
        self.evaluate(t)
    }

    /// The plans at `t`, at rest at the setpoint where none is flown (a plan that has
    /// ended is dropped), kept as the last output.
    fn evaluate(&mut self, t: f64) -> FlatOutput {
        let mut f = FlatOutput::at_rest(self.target.0, self.psi_end);
        if let Some(s) = self.pos {
            if t >= s.ends() {
                self.pos = None;
            } else {
                let q = s.at(t);
                let axis = |d: usize| Vec3::new(q[0][d], q[1][d], q[2][d]);
                (f.x, f.v, f.a, f.jerk, f.snap) = (axis(0), axis(1), axis(2), axis(3), axis(4));
            }
        }
        if let Some(s) = self.psi {
            if t >= s.ends() {
                self.psi = None;
            } else {
                let q = s.at(t)[0];
                (f.psi, f.psi_dot, f.psi_ddot) = (q[0], q[1], q[2]);
            }
        }
        self.last = f;
        f
    }
}

/// The first of the durations `dur0 1.15^k` (k < [`MAX_TRIES`]) whose segment from `start`
/// to `end` keeps `excess` (the largest ratio of a sampled peak to its limit) within 1;
/// when none does (a start whose motion itself carries a peak beyond a limit: the jerk an
/// initial snap makes before any segment can turn it), the one that exceeds least.
fn shortest<const N: usize>(
    t0: f64,
    dur0: f64,
    (start, end): (&[[f64; 5]; N], &[f64; N]),
    excess: impl Fn(&Segment<N>) -> f64,
) -> Segment<N> {
    let mut best: Option<(f64, Segment<N>)> = None;
    let mut dur = dur0;
    for _ in 0..MAX_TRIES {
        let seg = Segment::plan(t0, dur, start, end);
        let e = excess(&seg);
        if e <= 1.0 + 1e-6 {
            return seg;
        }
        if best.is_none_or(|(b, _)| e < b) {
            best = Some((e, seg));
        }
        dur *= 1.15;
    }
    best.map_or_else(|| Segment::plan(t0, dur0, start, end), |(_, s)| s)
}

/// The largest ratio of a sampled value of `f` to 1 over the segment.
fn sampled_max<const N: usize>(s: &Segment<N>, f: impl Fn(&[[f64; 6]; N]) -> f64) -> f64 {
    (0..=SAMPLES)
        .map(|i| f(&s.at(s.t0 + s.dur * i as f64 / SAMPLES as f64)))
        .fold(0.0, f64::max)
}

/// The shortest position segment within `l`, searched from the rest-to-rest bound for its
/// distance.
fn plan_position(t0: f64, start: &[[f64; 5]; 3], end: &Vec3, l: &ShapeLimits) -> Segment<3> {
    let d = Vec3::new(
        end.x - start[0][0],
        end.y - start[1][0],
        end.z - start[2][0],
    );
    let dh = sqrt(d.x * d.x + d.y * d.y);
    let a_z = if d.z >= 0.0 { l.a_up } else { l.a_down };
    let p = STEP9_PEAKS;
    let dur = [
        sqrt(p[1] * dh / l.a_h),
        sqrt(p[1] * abs(d.z) / a_z),
        libm::cbrt(p[2] * d.norm() / l.jerk),
        libm::pow(p[4] * d.norm() / l.d5, 0.2),
        0.05,
    ]
    .iter()
    .fold(0.0f64, |a, b| if b.is_finite() { a.max(*b) } else { a });
    shortest(t0, dur, (start, &[end.x, end.y, end.z]), |s| {
        sampled_max(s, |q| {
            let n = |d: usize| sqrt(q[0][d] * q[0][d] + q[1][d] * q[1][d] + q[2][d] * q[2][d]);
            let a_h = sqrt(q[0][2] * q[0][2] + q[1][2] * q[1][2]);
            [
                a_h / l.a_h,
                q[2][2] / l.a_up,
                -q[2][2] / l.a_down,
                n(3) / l.jerk,
                n(5) / l.d5,
            ]
            .iter()
            .fold(0.0, |a: f64, b| a.max(*b))
        })
    })
}

/// The shortest heading segment within the heading's rate and acceleration limits, along
/// the shorter turn to `end` (modulo a full turn; half a turn goes left); and where it ends.
fn plan_heading(t0: f64, start: &[[f64; 5]; 1], end: f64, l: &ShapeLimits) -> (Segment<1>, f64) {
    let mut turn = libm::remainder(end - start[0][0], 2.0 * PI);
    if turn <= -PI + 1e-12 {
        turn += 2.0 * PI;
    }
    let end = start[0][0] + turn;
    let d = abs(turn);
    let p = STEP9_PEAKS;
    let dur = (p[0] * d / l.psi_rate)
        .max(sqrt(p[1] * d / l.psi_accel))
        .max(0.05);
    let seg = shortest(t0, dur, (start, &[end]), |s| {
        sampled_max(s, |q| {
            (abs(q[0][1]) / l.psi_rate).max(abs(q[0][2]) / l.psi_accel)
        })
    });
    (seg, end)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flat::smoothstep9;

    fn limits() -> ShapeLimits {
        let g = crate::position::PositionGains::DEFAULT;
        ShapeLimits::of(
            &Params::PAPER,
            g.tilt_max,
            (g.min_thrust_to_weight, g.max_thrust_to_weight),
            &ShapingConfig::default(),
        )
    }

    /// Runs the shaper at 50 Hz on `r(t)` from `t0` to `t1`.
    fn run(
        sh: &mut Shaper,
        r: impl Fn(f64) -> FlatOutput,
        (t0, t1): (f64, f64),
    ) -> Vec<(f64, FlatOutput)> {
        let l = limits();
        let n = ((t1 - t0) / 0.02).round() as usize;
        (0..=n)
            .map(|k| {
                let t = t0 + k as f64 * 0.02;
                (t, sh.shape(t, &r(t), &l))
            })
            .collect()
    }

    #[test]
    fn a_step_from_rest_is_the_degree_9_smooth_step_within_every_limit() {
        let l = limits();
        let mut sh = Shaper::new();
        sh.start(Vec3::new(0.0, 0.0, 0.6), 0.0);
        let to = Vec3::new(1.0, 0.0, 0.6);
        let out = run(&mut sh, |_| FlatOutput::at_rest(to, 0.0), (2.0, 6.0));
        // its duration: the longest of the rest-to-rest bounds, here the tilt rate's
        let p = STEP9_PEAKS;
        let dur = (p[1] / l.a_h)
            .sqrt()
            .max((p[2] / l.jerk).cbrt())
            .max((p[4] / l.d5).powf(0.2));
        assert_eq!(dur, (p[2] / l.jerk).cbrt());
        let tol = 1e-9;
        for (t, f) in &out {
            let u = ((t - 2.0) / dur).min(1.0);
            let s = smoothstep9(u);
            assert!((f.x.x - s[0]).abs() < tol, "t {t}: {} vs {}", f.x.x, s[0]);
            assert!((f.v.x - s[1] / dur).abs() < tol);
            assert!((f.a.x - s[2] / (dur * dur)).abs() < 1e-8);
            assert!((f.jerk.x - s[3] / dur.powi(3)).abs() < 1e-7);
            assert!((f.snap.x - s[4] / dur.powi(4)).abs() < 1e-6);
            assert!(f.a.x.abs() <= l.a_h && f.jerk.norm() <= l.jerk * (1.0 + 1e-6));
            assert_eq!((f.x.y, f.x.z), (0.0, 0.6));
        }
        assert_eq!(out.last().unwrap().1, FlatOutput::at_rest(to, 0.0));
        assert!(!sh.is_shaping());
        // the vertical thrust margin binds for a climb, the servo speed for a short hop
        assert!(l.a_up < l.a_h && l.d5 > 0.0);
    }

    #[test]
    fn a_new_setpoint_mid_plan_continues_smoothly_to_snap() {
        let l = limits();
        let mut sh = Shaper::new();
        sh.start(Vec3::zeros(), 0.0);
        let target = |t: f64| {
            let x = if t < 1.0 {
                Vec3::new(2.0, 0.0, 1.0)
            } else {
                Vec3::new(-1.0, 1.5, 0.5)
            };
            FlatOutput::at_rest(x, 0.0)
        };
        let out = run(&mut sh, target, (0.0, 12.0));
        // the re-plan at t = 1 s starts from the plan's own state: no jump in any derivative
        let (a, b) = (out[49].1, out[50].1);
        for (p, q, step) in [
            (a.x, b.x, 0.05),
            (a.v, b.v, 0.1),
            (a.a, b.a, 0.3),
            (a.jerk, b.jerk, 1.0),
            (a.snap, b.snap, 10.0),
        ] {
            assert!((p - q).norm() < step, "{p} -> {q}");
        }
        let worst = out
            .iter()
            .map(|(_, f)| {
                let ratios = [
                    f.a.x.hypot(f.a.y) / l.a_h,
                    f.a.z / l.a_up,
                    -f.a.z / l.a_down,
                    f.jerk.norm() / l.jerk,
                ];
                ratios.iter().fold(0.0f64, |a, b| a.max(*b))
            })
            .fold(0.0, f64::max);
        // a reversal at speed cannot keep every peak within its share: the motion it
        // starts from carries the jerk on; it stays well within the whole limit (1 / margin)
        eprintln!("a reversal mid-plan: largest peak / limit {worst:.4}");
        assert!(
            worst <= 1.2 && worst < 1.0 / ShapingConfig::default().margin,
            "{worst}"
        );
        assert_eq!(out.last().unwrap().1.x, Vec3::new(-1.0, 1.5, 0.5));
        // a state saved mid-plan continues bit for bit
        let mut sh = Shaper::new();
        sh.start(Vec3::zeros(), 0.0);
        run(&mut sh, target, (0.0, 1.5));
        let mut copy = Shaper::from_parts(&sh.parts()).unwrap();
        assert_eq!(copy, sh);
        let (a, b) = (
            run(&mut sh, target, (1.52, 3.0)),
            run(&mut copy, target, (1.52, 3.0)),
        );
        assert_eq!(a, b);
        let mut bad = sh.parts();
        bad[4] = 0.0;
        assert!(Shaper::from_parts(&bad).is_none());
        bad = sh.parts();
        bad[1] = 0.5;
        assert!(Shaper::from_parts(&bad).is_none());
    }

    #[test]
    fn a_moving_reference_passes_through_and_a_heading_takes_the_shorter_turn() {
        let l = limits();
        let mut sh = Shaper::new();
        let mut moving = FlatOutput::at_rest(Vec3::new(1.0, 2.0, 3.0), 0.2);
        moving.v.x = 0.5;
        assert_eq!(sh.shape(0.0, &moving, &l), moving);
        assert!(!sh.is_shaping());
        for (to, turn) in [
            (1.5 * PI, -0.5 * PI),
            (PI, PI),
            (-PI, PI),
            (0.3 + 4.0 * PI, 0.3),
        ] {
            let mut sh = Shaper::new();
            sh.start(Vec3::zeros(), 0.0);
            let out = run(
                &mut sh,
                |_| FlatOutput::at_rest(Vec3::zeros(), to),
                (0.0, 20.0),
            );
            let end = out.last().unwrap().1;
            assert!((end.psi - turn).abs() < 1e-9, "{to}: {}", end.psi);
            assert_eq!((end.psi_dot, end.psi_ddot), (0.0, 0.0));
            for (_, f) in &out {
                assert!(
                    f.psi_dot.abs() <= l.psi_rate * 1.0001
                        && f.psi_ddot.abs() <= l.psi_accel * 1.0001
                );
                assert_eq!(f.x, Vec3::zeros());
            }
        }
    }

    #[test]
    fn settings_are_checked_by_name() {
        ShapingConfig::default().validate().unwrap();
        let c = ShapingConfig {
            servo_rate_max: 0.0,
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "servo_rate_max");
        let c = ShapingConfig {
            margin: f64::NAN,
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "margin");
    }
}
