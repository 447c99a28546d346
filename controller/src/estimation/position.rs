//! Horizontal position estimation for position control (docs/position-control.md
//! section "Estimation", eqs. (E1)-(E6)): a small Kalman filter per horizontal world axis
//! with the state `[p, v, b]` (position, velocity, accelerometer bias along that axis),
//! predicted with the accelerometer's specific force rotated by the attitude estimate and
//! corrected by a position source behind one trait, [`PositionFix`]:
//! - [`FlowFix`]: an optical-flow + range sensor, its flow compensated for body rates and
//!   scaled by the range into a body-frame velocity (see [`flow_body_velocity`]);
//! - [`MocapFix`]: a motion-capture position measured `latency` seconds ago, compared with
//!   the filter's own position at that time (a ring of past positions) and applied now;
//! - [`ZeroVelocity`]: at rest on the ground, before take-off.
//!
//! The altitude stays with the lidar's vertical filter ([`super::vertical`]). No heap.

use crate::field::Field;
use crate::so3::{Mat3, Vec3};
use core::fmt;

/// Noise figures and limits of the filter.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct PositionFilterConfig {
    /// Accelerometer white noise, as the process noise of the velocity (m/s^2).
    pub acc_sigma: f64,
    /// Random walk of the accelerometer bias (m/s^2 per sqrt(s)).
    pub bias_walk: f64,
    /// Initial uncertainty of the accelerometer bias (m/s^2).
    pub bias_sigma0: f64,
    /// Noise of the compensated flow (rad/s per sample); the velocity noise is this times
    /// the range. Default 0.15, PX4's `EKF2_OF_N_MIN` and the flow model's default.
    pub flow_sigma_rad_s: f64,
    /// Motion-capture position noise (m).
    pub mocap_sigma: f64,
    /// Innovations beyond this many standard deviations are rejected as outliers.
    pub gate_sigmas: f64,
}

impl Default for PositionFilterConfig {
    fn default() -> Self {
        Self {
            acc_sigma: 0.3,
            bias_walk: 0.002,
            bias_sigma0: 0.1,
            flow_sigma_rad_s: 0.15,
            mocap_sigma: 0.005,
            gate_sigmas: 6.0,
        }
    }
}

/// A configuration value out of its documented range: the crate's [`crate::FieldError`].
pub type PositionConfigError = crate::FieldError;

impl PositionFilterConfig {
    /// The schema: name as in files, range, unit and meaning, in
    /// [`PositionFilterConfig::values`] order.
    #[rustfmt::skip]
    pub const FIELDS: [Field; 6] = [
        Field::closed("acc_sigma", 1e-4, 10.0, "m/s2", "Accelerometer white noise of the prediction"),
        Field::closed("bias_walk", 0.0, 1.0, "m/s2", "Random walk of the accelerometer bias state, per sqrt(s)"),
        Field::closed("bias_sigma0", 0.0, 5.0, "m/s2", "Initial standard deviation of the accelerometer bias state"),
        Field::closed("flow_sigma_rad_s", 1e-4, 10.0, "rad/s", "Noise of a compensated flow sample (PX4's EKF2_OF_N_MIN)"),
        Field::closed("mocap_sigma", 1e-5, 10.0, "m", "Noise of a motion-capture position"),
        Field::closed("gate_sigmas", 1.0, 1e3, "", "A fix whose innovation is beyond this many standard deviations is rejected"),
    ];

    /// The values in [`PositionFilterConfig::FIELDS`] order.
    pub fn values(&self) -> [f64; 6] {
        [
            self.acc_sigma,
            self.bias_walk,
            self.bias_sigma0,
            self.flow_sigma_rad_s,
            self.mocap_sigma,
            self.gate_sigmas,
        ]
    }

    /// Checks every field against [`PositionFilterConfig::FIELDS`].
    pub fn validate(&self) -> Result<(), PositionConfigError> {
        crate::field::check_all(&Self::FIELDS, &self.values())
    }
}

/// Why a fix was not applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FixRejected {
    /// A value is not finite or out of range (which).
    Invalid(&'static str),
    /// The innovation is beyond the gate (`sigmas` standard deviations).
    Outlier {
        /// How many standard deviations.
        sigmas: f64,
    },
    /// A delayed measurement older than the filter's history.
    TooOld {
        /// Its age (s).
        age: f64,
    },
    /// The filter has not been started.
    NotStarted,
}

impl fmt::Display for FixRejected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FixRejected::Invalid(w) => write!(f, "position fix rejected: `{w}` invalid"),
            FixRejected::Outlier { sigmas } => {
                write!(f, "position fix rejected: innovation of {sigmas:.1} sigma")
            }
            FixRejected::TooOld { age } => write!(
                f,
                "position fix rejected: measured {age:.3} s ago, older than the filter's history"
            ),
            FixRejected::NotStarted => f.write_str("position fix rejected: filter not started"),
        }
    }
}

impl core::error::Error for FixRejected {}

/// One axis `[p, v, b]` with its covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Axis {
    x: [f64; 3],
    p: [[f64; 3]; 3],
}

impl Axis {
    fn new(p0: f64, sp: f64, sv: f64, sb: f64) -> Self {
        Self {
            x: [p0, 0.0, 0.0],
            p: [
                [sp * sp, 0.0, 0.0],
                [0.0, sv * sv, 0.0],
                [0.0, 0.0, sb * sb],
            ],
        }
    }

    /// (E2) `x+ = F x + G a`, `P+ = F P F^T + Q` with
    /// `F = [[1, dt, -dt^2/2], [0, 1, -dt], [0, 0, 1]]`.
    fn predict(&mut self, a: f64, dt: f64, q_a: f64, q_b: f64) {
        let [p, v, b] = self.x;
        let h = 0.5 * dt * dt;
        self.x = [p + v * dt + (a - b) * h, v + (a - b) * dt, b];
        let f = [[1.0, dt, -h], [0.0, 1.0, -dt], [0.0, 0.0, 1.0]];
        let mut fp = [[0.0; 3]; 3];
        for (i, row) in fp.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c = (0..3).map(|k| f[i][k] * self.p[k][j]).sum();
            }
        }
        let g = [h, dt, 0.0];
        for i in 0..3 {
            for j in 0..3 {
                self.p[i][j] = (0..3).map(|k| fp[i][k] * f[j][k]).sum::<f64>() + g[i] * g[j] * q_a;
            }
        }
        self.p[2][2] += q_b * dt;
    }

    /// (E4) scalar update of state `k` with innovation `y` and variance `r`; gated.
    fn update(&mut self, k: usize, y: f64, r: f64, gate: f64) -> Result<(), FixRejected> {
        let s = self.p[k][k] + r;
        let sigmas = crate::math::abs(y) / crate::math::sqrt(s);
        if sigmas.is_nan() || sigmas > gate {
            return Err(FixRejected::Outlier { sigmas });
        }
        let gain = [self.p[0][k] / s, self.p[1][k] / s, self.p[2][k] / s];
        for (i, gi) in gain.iter().enumerate() {
            self.x[i] += gi * y;
        }
        let row = self.p[k];
        for (i, gi) in gain.iter().enumerate() {
            for (j, rj) in row.iter().enumerate() {
                self.p[i][j] -= gi * rj;
            }
        }
        // keep P symmetric against rounding
        for i in 0..3 {
            for j in 0..i {
                let m = 0.5 * (self.p[i][j] + self.p[j][i]);
                self.p[i][j] = m;
                self.p[j][i] = m;
            }
        }
        Ok(())
    }
}

/// Past positions kept for delayed fixes: 128 IMU samples (1.28 s at 100 Hz).
pub const HISTORY: usize = 128;

/// Length of [`PositionFilter::state`].
pub const POSITION_STATE_LEN: usize = 2 * 12 + 7 + 3 * HISTORY;

/// The filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionFilter {
    config: PositionFilterConfig,
    axes: [Axis; 2],
    last_t: Option<f64>,
    last_fix: Option<f64>,
    history: [(f64, f64, f64); HISTORY],
    head: usize,
    filled: usize,
    started: bool,
}

impl PositionFilter {
    /// A validated filter, not yet started.
    pub fn new(config: PositionFilterConfig) -> Result<Self, PositionConfigError> {
        config.validate()?;
        Ok(Self {
            config,
            axes: [Axis::new(0.0, 0.0, 0.0, 0.0); 2],
            last_t: None,
            last_fix: None,
            history: [(0.0, 0.0, 0.0); HISTORY],
            head: 0,
            filled: 0,
            started: false,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PositionFilterConfig {
        &self.config
    }

    /// (E1) Starts (or restarts) the filter at rest at `xy` (m) with position uncertainty
    /// `sigma` (m): at take-off, the take-off point; with motion capture, its first fix.
    pub fn start(&mut self, t: f64, xy: [f64; 2], sigma: f64) {
        let sb = self.config.bias_sigma0;
        self.axes = [
            Axis::new(xy[0], sigma, 0.05, sb),
            Axis::new(xy[1], sigma, 0.05, sb),
        ];
        self.last_t = Some(t);
        self.last_fix = Some(t);
        self.filled = 0;
        self.started = true;
        self.remember(t);
    }

    /// Whether [`Self::start`] was called.
    pub fn is_started(&self) -> bool {
        self.started
    }

    fn remember(&mut self, t: f64) {
        self.history[self.head] = (t, self.axes[0].x[0], self.axes[1].x[0]);
        self.head = (self.head + 1) % HISTORY;
        self.filled = (self.filled + 1).min(HISTORY);
    }

    /// (E2) Prediction to IMU time `t` with the specific force `acc` (body, m/s^2) through the
    /// attitude estimate `r_hat`: the world acceleration is `r_hat acc - g e3` (E3). Returns
    /// `false` (and does nothing) for a non-finite input or a time that does not advance.
    pub fn predict(&mut self, t: f64, r_hat: &Mat3, acc: &Vec3, g: f64) -> bool {
        if !self.started
            || !t.is_finite()
            || !acc.iter().all(|c| c.is_finite())
            || !r_hat.iter().all(|c| c.is_finite())
        {
            return false;
        }
        let dt = t - self.last_t.unwrap_or(t);
        if !(dt > 0.0 && dt < 1.0) {
            if dt >= 1.0 {
                // a gap in the IMU stream: restart the clock, keep the state
                self.last_t = Some(t);
            }
            return false;
        }
        let a = r_hat * acc - Vec3::new(0.0, 0.0, g); // (E3)
        let qa = self.config.acc_sigma * self.config.acc_sigma;
        let qb = self.config.bias_walk * self.config.bias_walk;
        self.axes[0].predict(a.x, dt, qa, qb);
        self.axes[1].predict(a.y, dt, qa, qb);
        self.last_t = Some(t);
        self.remember(t);
        true
    }

    /// Applies a fix (any [`PositionFix`]); an accepted fix from a position source (not
    /// [`ZeroVelocity`]) resets the source's age.
    pub fn correct(&mut self, fix: &impl PositionFix) -> Result<(), FixRejected> {
        if !self.started {
            return Err(FixRejected::NotStarted);
        }
        fix.apply(self)?;
        if fix.is_source() {
            // a late (delayed) fix never moves the source's age backwards
            let t = fix.time();
            self.last_fix = Some(self.last_fix.map_or(t, |f| f.max(t)));
        }
        Ok(())
    }

    /// Seconds since the last accepted fix at time `t` (`None` before the start): the
    /// position source is lost when this grows beyond the failsafe's limit.
    pub fn fix_age(&self, t: f64) -> Option<f64> {
        self.last_fix.map(|f| t - f)
    }

    /// Horizontal position estimate (m).
    pub fn xy(&self) -> [f64; 2] {
        [self.axes[0].x[0], self.axes[1].x[0]]
    }

    /// Horizontal velocity estimate (m/s).
    pub fn v_xy(&self) -> [f64; 2] {
        [self.axes[0].x[1], self.axes[1].x[1]]
    }

    /// Accelerometer bias estimate along the world x and y axes (m/s^2).
    pub fn acc_bias_xy(&self) -> [f64; 2] {
        [self.axes[0].x[2], self.axes[1].x[2]]
    }

    /// Standard deviations of the position and velocity estimates, per axis.
    pub fn sigma(&self) -> [[f64; 2]; 2] {
        let s = |a: &Axis, k: usize| crate::math::sqrt(a.p[k][k].max(0.0));
        [
            [s(&self.axes[0], 0), s(&self.axes[1], 0)],
            [s(&self.axes[0], 1), s(&self.axes[1], 1)],
        ]
    }

    /// The complete state as numbers (FMU state save): per axis `[p, v, b]` and its 3x3
    /// covariance (row-major), then `[has_t, last_t, has_fix, last_fix, started, head,
    /// filled]`, then the history ring (`time, x, y` per entry). [`Self::set_state`] continues
    /// bit-identically. The configuration is not part of it.
    pub fn state(&self) -> [f64; POSITION_STATE_LEN] {
        let mut out = [0.0; POSITION_STATE_LEN];
        let mut k = 0;
        let mut put = |v: f64| {
            out[k] = v;
            k += 1;
        };
        for a in &self.axes {
            a.x.iter().for_each(|v| put(*v));
            a.p.iter().flatten().for_each(|v| put(*v));
        }
        put(self.last_t.is_some() as u8 as f64);
        put(self.last_t.unwrap_or(0.0));
        put(self.last_fix.is_some() as u8 as f64);
        put(self.last_fix.unwrap_or(0.0));
        put(self.started as u8 as f64);
        put(self.head as f64);
        put(self.filled as f64);
        for h in &self.history {
            put(h.0);
            put(h.1);
            put(h.2);
        }
        out
    }

    /// Checks a saved state: every number finite, flags 0 or 1, ring indices in range,
    /// covariances symmetric to rounding and positive semi-definite, and the times
    /// consistent: the last fix and the remembered samples no later than the filter's clock
    /// (its last prediction) plus [`STATE_TIME_SLACK_S`].
    pub fn validate_state(s: &[f64; POSITION_STATE_LEN]) -> Result<(), &'static str> {
        if !s.iter().all(|v| v.is_finite()) {
            return Err("position filter state: a value is not finite");
        }
        let (has_t, last_t, has_fix, last_fix) = (s[24] == 1.0, s[25], s[26] == 1.0, s[27]);
        if has_t && has_fix && last_fix > last_t + STATE_TIME_SLACK_S {
            return Err("position filter state: the last fix is later than the filter's clock");
        }
        let filled = s[30].clamp(0.0, HISTORY as f64) as usize;
        if has_t
            && s[31..31 + 3 * filled]
                .chunks_exact(3)
                .any(|h| h[0] > last_t + STATE_TIME_SLACK_S)
        {
            return Err(
                "position filter state: a remembered sample is later than the filter's clock",
            );
        }
        for a in 0..2 {
            if !positive_semidefinite(&s[a * 12 + 3..a * 12 + 12]) {
                return Err("position filter state: a covariance is not positive semi-definite");
            }
            let p = &s[a * 12 + 3..a * 12 + 12];
            for i in 0..3 {
                if p[i * 3 + i] < 0.0 {
                    return Err("position filter state: a negative variance");
                }
                for j in 0..3 {
                    let (x, y) = (p[i * 3 + j], p[j * 3 + i]);
                    if (x - y).abs() > 1e-9 * (1.0 + x.abs().max(y.abs())) {
                        return Err("position filter state: a covariance is not symmetric");
                    }
                }
            }
        }
        let flags = [s[24], s[26], s[28]];
        if !flags.iter().all(|f| *f == 0.0 || *f == 1.0) {
            return Err("position filter state: a flag is not 0 or 1");
        }
        let (head, filled) = (s[29], s[30]);
        let int_in = |v: f64, hi: usize| v >= 0.0 && v <= hi as f64 && (v as usize) as f64 == v;
        if !(int_in(head, HISTORY - 1) && int_in(filled, HISTORY)) {
            return Err("position filter state: history indices out of range");
        }
        Ok(())
    }

    /// Restores a state saved by [`Self::state`] (validate it first with
    /// [`Self::validate_state`]; an invalid one is refused and the filter is unchanged).
    pub fn set_state(&mut self, s: &[f64; POSITION_STATE_LEN]) -> Result<(), &'static str> {
        Self::validate_state(s)?;
        let mut k = 0;
        let mut get = || {
            let v = s[k];
            k += 1;
            v
        };
        for a in 0..2 {
            for i in 0..3 {
                self.axes[a].x[i] = get();
            }
            for i in 0..3 {
                for j in 0..3 {
                    self.axes[a].p[i][j] = get();
                }
            }
        }
        let has_t = get() == 1.0;
        let t = get();
        self.last_t = has_t.then_some(t);
        let has_fix = get() == 1.0;
        let f = get();
        self.last_fix = has_fix.then_some(f);
        self.started = get() == 1.0;
        self.head = get() as usize;
        self.filled = get() as usize;
        for h in self.history.iter_mut() {
            *h = (get(), get(), get());
        }
        Ok(())
    }

    /// The filter's own position at a past time `t` (linear between remembered samples),
    /// `None` if `t` is older than the history.
    fn position_at(&self, t: f64) -> Option<[f64; 2]> {
        let mut newer: Option<(f64, f64, f64)> = None;
        for k in 0..self.filled {
            let i = (self.head + HISTORY - 1 - k) % HISTORY;
            let h = self.history[i];
            if h.0 <= t {
                return Some(match newer {
                    Some(n) if n.0 > h.0 => {
                        let w = (t - h.0) / (n.0 - h.0);
                        [h.1 + w * (n.1 - h.1), h.2 + w * (n.2 - h.2)]
                    }
                    _ => [h.1, h.2],
                });
            }
            newer = Some(h);
        }
        None
    }

    /// A scalar update of axis `i`; the position change is carried into the history too,
    /// so that the next delayed fix is not compared with positions this one corrected.
    fn update_axis(&mut self, i: usize, k: usize, y: f64, r: f64) -> Result<(), FixRejected> {
        let gate = self.config.gate_sigmas;
        let before = self.axes[i].x[0];
        self.axes[i].update(k, y, r, gate)?;
        let d = self.axes[i].x[0] - before;
        for h in self.history.iter_mut().take(self.filled) {
            if i == 0 {
                h.1 += d;
            } else {
                h.2 += d;
            }
        }
        Ok(())
    }
}

/// A position source's measurement: the one trait the flight loop, the simulators and the
/// FMU feed the filter through.
pub trait PositionFix {
    /// When it was taken (s, the estimator's clock).
    fn time(&self) -> f64;
    /// Corrects the filter, or says why not.
    fn apply(&self, f: &mut PositionFilter) -> Result<(), FixRejected>;
    /// Whether it comes from a position source, so that it counts for the source's age
    /// ([`PositionFilter::fix_age`], the failsafe's input). [`ZeroVelocity`] does not.
    fn is_source(&self) -> bool {
        true
    }
}

/// (E5) Body velocity from a downward optical-flow sensor: the measured flow `flow` (rad/s,
/// body FLU x and y: the rate of the rotation that would move the image the same way, so a
/// pure rotation reads the gyro's `(omega_x, omega_y)` and a translation `v_b / range` with
/// `flow = (omega_x + v_by / range, omega_y - v_bx / range)`; docs/position-sensors.md) less
/// the body rates `gyro` (rad/s, bias-corrected, over the same interval), scaled by the
/// range along the sensor axis `range` (m; the slant distance, the depth of the image
/// centre, so the relation holds at any tilt over flat ground):
/// `v_bx = -range (flow_y - omega_y)`, `v_by = range (flow_x - omega_x)`.
pub fn flow_body_velocity(flow: [f64; 2], gyro: &Vec3, range: f64) -> [f64; 2] {
    [-range * (flow[1] - gyro.y), range * (flow[0] - gyro.x)]
}

/// An optical-flow fix: the body-frame horizontal velocity of [`flow_body_velocity`] at
/// range `range`, rotated to the world through the attitude estimate with the vertical
/// velocity `v_z` from the vertical filter (E6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowFix {
    /// Time (s).
    pub t: f64,
    /// Body-frame velocity along body x and y (m/s).
    pub v_body: [f64; 2],
    /// Range along the optical axis (m), which scales the noise.
    pub range: f64,
    /// Attitude estimate.
    pub r_hat: Mat3,
    /// Vertical velocity estimate (m/s).
    pub v_z: f64,
}

impl PositionFix for FlowFix {
    fn time(&self) -> f64 {
        self.t
    }

    fn apply(&self, f: &mut PositionFilter) -> Result<(), FixRejected> {
        if !(self.v_body.iter().all(|c| c.is_finite() && c.abs() < 50.0)) {
            return Err(FixRejected::Invalid("flow velocity"));
        }
        if !(self.range.is_finite() && self.range > 0.0 && self.range < 100.0) {
            return Err(FixRejected::Invalid("flow range"));
        }
        if !(self.r_hat.iter().all(|c| c.is_finite()) && self.v_z.is_finite()) {
            return Err(FixRejected::Invalid("attitude / v_z"));
        }
        // (E6) the body z velocity from the current estimate, then the world velocity
        let [vx, vy] = f.v_xy();
        let v_bz = (self.r_hat.transpose() * Vec3::new(vx, vy, self.v_z)).z;
        let v_w = self.r_hat * Vec3::new(self.v_body[0], self.v_body[1], v_bz);
        let sigma = f.config.flow_sigma_rad_s * self.range.max(0.3);
        let r = sigma * sigma;
        let yx = v_w.x - vx;
        let yy = v_w.y - vy;
        // gate both before applying either
        let gate = f.config.gate_sigmas;
        for (a, y) in [(0, yx), (1, yy)] {
            let s = crate::math::sqrt(f.axes[a].p[1][1] + r);
            let sigmas = crate::math::abs(y) / s;
            if sigmas.is_nan() || sigmas > gate {
                return Err(FixRejected::Outlier { sigmas });
            }
        }
        f.update_axis(0, 1, yx, r)?;
        f.update_axis(1, 1, yy, r)
    }
}

/// A motion-capture fix: the world position (m) measured at `t_meas`, applied now by
/// comparing it with the filter's position at `t_meas` (E4, latency compensation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MocapFix {
    /// When the pose was measured (s, the estimator's clock: the receive time less the
    /// source's known latency).
    pub t_meas: f64,
    /// World position (m); the filter takes x and y.
    pub position: Vec3,
}

impl PositionFix for MocapFix {
    fn time(&self) -> f64 {
        self.t_meas
    }

    fn apply(&self, f: &mut PositionFilter) -> Result<(), FixRejected> {
        if !(self.t_meas.is_finite() && self.position.iter().all(|c| c.is_finite())) {
            return Err(FixRejected::Invalid("mocap pose"));
        }
        let now = f.last_t.unwrap_or(self.t_meas);
        let then = f.position_at(self.t_meas).ok_or(FixRejected::TooOld {
            age: now - self.t_meas,
        })?;
        let r = f.config.mocap_sigma * f.config.mocap_sigma;
        let y = [self.position.x - then[0], self.position.y - then[1]];
        let gate = f.config.gate_sigmas;
        for (a, yy) in y.iter().enumerate() {
            let s = crate::math::sqrt(f.axes[a].p[0][0] + r);
            let sigmas = crate::math::abs(*yy) / s;
            if sigmas.is_nan() || sigmas > gate {
                return Err(FixRejected::Outlier { sigmas });
            }
        }
        f.update_axis(0, 0, y[0], r)?;
        f.update_axis(1, 0, y[1], r)
    }
}

/// At rest on the ground (disarmed, before take-off): the velocity is zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZeroVelocity {
    /// Time (s).
    pub t: f64,
}

impl PositionFix for ZeroVelocity {
    fn time(&self) -> f64 {
        self.t
    }

    fn is_source(&self) -> bool {
        false
    }

    fn apply(&self, f: &mut PositionFilter) -> Result<(), FixRejected> {
        let r = 1e-4;
        let [vx, vy] = f.v_xy();
        f.update_axis(0, 1, -vx, r)?;
        f.update_axis(1, 1, -vy, r)
    }
}

/// How much later than the clock it is saved with a time in a saved state may be (s): the
/// fixes and ticks of a tick come after its last IMU sample, by far less than this.
pub const STATE_TIME_SLACK_S: f64 = 1.0;

/// Whether the row-major 3x3 `p` (symmetric) is positive semi-definite to rounding: its
/// Cholesky factorisation, with `1e-12 (1 + trace)` added to the diagonal, has only
/// positive pivots.
fn positive_semidefinite(p: &[f64]) -> bool {
    let m = |i: usize, j: usize| p[i * 3 + j];
    let eps = 1e-12 * (1.0 + m(0, 0).abs() + m(1, 1).abs() + m(2, 2).abs());
    let d0 = m(0, 0) + eps;
    if d0 <= 0.0 {
        return false;
    }
    let l00 = crate::math::sqrt(d0);
    let (l10, l20) = (m(1, 0) / l00, m(2, 0) / l00);
    let d1 = m(1, 1) + eps - l10 * l10;
    if d1 <= 0.0 {
        return false;
    }
    let l11 = crate::math::sqrt(d1);
    let l21 = (m(2, 1) - l20 * l10) / l11;
    m(2, 2) + eps - l20 * l20 - l21 * l21 > 0.0
}

#[cfg(test)]
mod tests;
