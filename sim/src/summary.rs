//! What a run adds up to: the summary's figures, accumulated sample by sample.

use crate::{law_name, Sample, Scenario};
use controller::so3::Euler;
use serde::Serialize;

/// Aggregate figures of a run.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// `geometric` or `lmi`.
    pub law: String,
    /// Samples logged.
    pub samples: usize,
    /// Attitude error angle at the end (rad).
    pub final_attitude_error: f64,
    /// First time after which the attitude error stays below 1 mrad (s), if it does.
    pub settle_time_1mrad: Option<f64>,
    /// Largest attitude error over the last `tail` seconds (rad).
    pub tail_max_attitude_error: f64,
    /// RMS attitude error over the whole run, excluding 0.5 s after each reference jump (rad).
    pub rms_attitude_error: f64,
    /// Altitude error `z - z_d` at the end (m).
    pub final_altitude_error: f64,
    /// Horizontal distance from the start at the end (m).
    pub final_xy_drift: f64,
    /// Samples in which the allocator saturated.
    pub saturated_samples: usize,
    /// Samples in which a law was undefined (see `controller::control::Faults`).
    pub fault_samples: usize,
    /// Largest commanded tilt (rad).
    pub max_abs_tilt: f64,
    /// Largest commanded thrust (N).
    pub max_thrust: f64,
}

/// How the summary's tail window is chosen: the last 2 s of the run.
pub const TAIL: f64 = 2.0;

pub(crate) struct Accumulator {
    n: usize,
    sum_sq: f64,
    n_rms: usize,
    last_above: Option<f64>,
    tail: Vec<(f64, f64)>,
    last: Option<Sample>,
    start_xy: (f64, f64),
    saturated: usize,
    faults: usize,
    max_tilt: f64,
    max_thrust: f64,
    last_euler: Option<Euler>,
    since_jump: f64,
}

impl Accumulator {
    pub(crate) fn new(s: &Scenario) -> Self {
        Self {
            n: 0,
            sum_sq: 0.0,
            n_rms: 0,
            last_above: None,
            tail: Vec::new(),
            last: None,
            start_xy: (s.initial.xi.x, s.initial.xi.y),
            saturated: 0,
            faults: 0,
            max_tilt: 0.0,
            max_thrust: 0.0,
            last_euler: None,
            since_jump: f64::INFINITY,
        }
    }

    pub(crate) fn add(&mut self, s: &Sample) {
        let e = s.attitude_error();
        self.n += 1;
        // eq. (36) jumps at segment boundaries: leave 0.5 s after each out of the RMS
        if let Some(prev) = self.last_euler {
            if (prev.to_vec() - s.desired.euler.to_vec()).norm() > 0.05 {
                self.since_jump = 0.0;
            }
        }
        self.last_euler = Some(s.desired.euler);
        if self.since_jump > 0.5 {
            self.sum_sq += e * e;
            self.n_rms += 1;
        }
        if let Some(prev) = &self.last {
            self.since_jump += s.t - prev.t;
        }
        if e >= 1e-3 {
            self.last_above = Some(s.t);
        }
        self.tail.push((s.t, e));
        if !s.control.allocation.saturation.is_none() {
            self.saturated += 1;
        }
        if !s.control.faults.is_none() {
            self.faults += 1;
        }
        let a = s.control.allocation.actuators;
        self.max_tilt = self.max_tilt.max(a.beta_l.abs()).max(a.beta_r.abs());
        self.max_thrust = self.max_thrust.max(a.f_l).max(a.f_r);
        self.last = Some(*s);
    }

    pub(crate) fn finish(self, scenario: &Scenario, t_end: f64) -> Summary {
        let last = self.last.expect("at least one sample");
        let tail_max = self
            .tail
            .iter()
            .filter(|(t, _)| *t >= t_end - TAIL)
            .map(|(_, e)| *e)
            .fold(0.0, f64::max);
        let settle = match self.last_above {
            None => Some(0.0),
            Some(t) if t < t_end => self.tail.iter().find(|(tt, _)| *tt > t).map(|(tt, _)| *tt),
            Some(_) => None,
        };
        Summary {
            scenario: scenario.name.clone(),
            law: law_name(scenario.law).to_string(),
            samples: self.n,
            final_attitude_error: last.attitude_error(),
            settle_time_1mrad: settle,
            tail_max_attitude_error: tail_max,
            rms_attitude_error: (self.sum_sq / self.n_rms.max(1) as f64).sqrt(),
            final_altitude_error: last.state.xi.z - last.desired.altitude.z_d,
            final_xy_drift: (last.state.xi.x - self.start_xy.0)
                .hypot(last.state.xi.y - self.start_xy.1),
            saturated_samples: self.saturated,
            fault_samples: self.faults,
            max_abs_tilt: self.max_tilt,
            max_thrust: self.max_thrust,
        }
    }
}
