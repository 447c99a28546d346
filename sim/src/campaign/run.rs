//! Resolving a run: its seed, its parameter row and its scenario, and simulating it
//! (native engine).

use super::*;
use crate::error::{refuse, Context, Result, SimError};
use controller::params::Params;

/// The seed of draw `d`: SplitMix64's finaliser of `seed` xor that of `d + 1`, so draws of
/// one campaign seed unrelated generators (consecutive raw seeds would share state words in
/// [`Rng::new`]'s expansion).
pub fn run_seed(seed: u64, d: u64) -> u64 {
    fn mix(mut x: u64) -> u64 {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        x ^ (x >> 31)
    }
    mix(seed) ^ mix(d.wrapping_add(1).wrapping_mul(0xD1B5_4A32_D192_ED03))
}

/// The nominal vehicle and scenario of a campaign.
#[derive(Clone, Debug)]
pub struct Base {
    /// Nominal parameters (the controller's model with `controller_model = "nominal"`).
    pub nominal: Params,
    /// The scenario with the spec's duration.
    pub scenario: Scenario,
    /// Nominal column values.
    pub values: [f64; N_COLUMNS],
    /// The controller's model.
    pub model: ControllerModel,
    /// Success threshold (rad).
    pub success_threshold: f64,
    /// The campaign's seed (the realistic units' seeds derive from it).
    pub seed: u64,
}

/// One run of the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct RunPlan {
    /// Run id.
    pub id: u64,
    /// Grid point index.
    pub grid_point: u64,
    /// Draw index.
    pub draw: u64,
    /// Values of [`COLUMNS`].
    pub values: [f64; N_COLUMNS],
}

/// The metrics of a run (docs/campaigns.md).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Metrics {
    /// First time after which the attitude error stays below 1 mrad (s); inf if never.
    pub settle_time: f64,
    /// RMS attitude error over all control instants (rad).
    pub rms_att_err: f64,
    /// Largest attitude error (rad).
    pub max_att_err: f64,
    /// Attitude error at the end (rad).
    pub final_att_err: f64,
    /// `|z - z_d|` at the end (m).
    pub final_alt_err: f64,
    /// Largest `|z - z_d|` (m).
    pub max_alt_err: f64,
    /// Largest commanded rotor thrust (N).
    pub max_thrust: f64,
    /// Largest commanded rotor tilt `|beta|` (rad).
    pub max_tilt: f64,
    /// Fraction of control instants in which the allocator saturated.
    pub saturated_fraction: f64,
    /// Fraction of control instants in which a law was undefined.
    pub fault_fraction: f64,
    /// Rotor energy of the power model, `sum_k (P_l + P_r) T` over the held intervals (J).
    pub energy: f64,
}

impl Metrics {
    pub(super) fn get(&self, name: &str) -> f64 {
        match name {
            "settle_time" => self.settle_time,
            "rms_att_err" => self.rms_att_err,
            "max_att_err" => self.max_att_err,
            "final_att_err" => self.final_att_err,
            "final_alt_err" => self.final_alt_err,
            "max_alt_err" => self.max_alt_err,
            "max_thrust" => self.max_thrust,
            "max_tilt" => self.max_tilt,
            "saturated_fraction" => self.saturated_fraction,
            "fault_fraction" => self.fault_fraction,
            "energy" => self.energy,
            _ => f64::NAN,
        }
    }
}

/// Running metrics over the samples of a run.
#[derive(Default)]
struct MetricAcc {
    n: usize,
    sum_sq: f64,
    last_above: Option<usize>,
    times: Vec<f64>,
    m: Metrics,
    saturated: usize,
    faults: usize,
}

impl MetricAcc {
    fn add(&mut self, s: &Sample, period: f64, last: bool) {
        let e = s.attitude_error();
        let alt = (s.state.xi.z - s.desired.altitude.z_d).abs();
        let a = s.control.allocation.actuators;
        self.sum_sq += e * e;
        if e >= 1e-3 {
            self.last_above = Some(self.n);
        }
        self.times.push(s.t);
        self.n += 1;
        let m = &mut self.m;
        m.max_att_err = m.max_att_err.max(e);
        m.final_att_err = e;
        m.final_alt_err = alt;
        m.max_alt_err = m.max_alt_err.max(alt);
        m.max_thrust = m.max_thrust.max(a.f_l).max(a.f_r);
        m.max_tilt = m.max_tilt.max(a.beta_l.abs()).max(a.beta_r.abs());
        if !s.control.allocation.saturation.is_none() {
            self.saturated += 1;
        }
        if !s.control.faults.is_none() {
            self.faults += 1;
        }
        if !last {
            m.energy += (s.control.power_l.power + s.control.power_r.power) * period;
        }
    }

    fn finish(mut self) -> Metrics {
        let n = self.n.max(1) as f64;
        self.m.rms_att_err = (self.sum_sq / n).sqrt();
        self.m.saturated_fraction = self.saturated as f64 / n;
        self.m.fault_fraction = self.faults as f64 / n;
        self.m.settle_time = match self.last_above {
            None => 0.0,
            Some(k) if k + 1 < self.n => self.times[k + 1],
            Some(_) => f64::INFINITY,
        };
        self.m
    }
}

/// What a run gave: its metrics, or the error that stopped it.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Metrics (all NaN when the run failed).
    pub metrics: Metrics,
    /// Converged (final attitude error below the threshold), no fault, everything finite.
    pub success: bool,
    /// Why the run failed, if it did (empty otherwise).
    pub error: String,
}

impl Base {
    /// The plant's truth, the controller's parameters and the scenario of a run.
    pub fn configure(&self, v: &[f64; N_COLUMNS]) -> Result<(Params, Params, Scenario)> {
        for (i, x) in v.iter().enumerate() {
            let f = &RANGES[i];
            if !f.contains(*x) {
                refuse!("sampled {} = {x}: {}", f.name, f.range());
            }
        }
        // a first-order lag faster than the integrator resolves diverges: RK4's real-axis
        // stability limit is h / tau < 2.785
        for (name, tau) in [("servo_tau", v[23]), ("motor_tau", v[24])] {
            let floor = self.scenario.h_max / 2.5;
            if tau > 0.0 && tau < floor {
                refuse!(
                    "sampled {name} = {tau}: below h_max / 2.5 = {floor} s, where the plant's RK4 integration diverges (use 0 for no lag)"
                );
            }
        }
        let mut truth = self.nominal;
        truth.m = v[0];
        truth.inertia = [v[1], v[2], v[3]];
        truth.l_m = v[4];
        truth.l_p = v[5];
        truth.c_t = v[6];
        truth.c_d = v[7];
        let mut ctrl = match self.model {
            ControllerModel::Nominal => self.nominal,
            ControllerModel::Matched => truth,
        };
        ctrl.c_t = v[6];
        ctrl.c_d = v[7];
        ctrl.k_r = [v[8], v[9], v[10]];
        ctrl.k_omega = [v[11], v[12], v[13]];
        ctrl.k_z = v[14];
        ctrl.k_v = v[15];
        truth.k_r = ctrl.k_r;
        truth.k_omega = ctrl.k_omega;
        truth.k_z = ctrl.k_z;
        truth.k_v = ctrl.k_v;
        truth
            .validate()
            .map_err(|e| SimError::Params(e).within("plant"))?;
        let mut s = self.scenario.clone();
        s.initial.r =
            Euler::new(v[16].to_radians(), v[17].to_radians(), v[18].to_radians()).to_rotation();
        s.initial.omega = Vec3::new(v[19], v[20], v[21]);
        s.actuator_model.servo_rate_max = v[22].to_radians();
        s.actuator_model.servo_tau = v[23];
        s.actuator_model.motor_tau = v[24];
        crate::validate(&ctrl, &s).context("controller parameters or scenario")?;
        Ok((truth, ctrl, s))
    }

    /// Runs one plan row natively. Never panics on bad values: they fail the run.
    pub fn run(&self, plan: &RunPlan) -> Outcome {
        let result = if self.scenario.realistic.is_some() {
            self.simulate_realistic(plan)
        } else {
            self.simulate(&plan.values)
        };
        match result {
            Ok(m) => {
                let finite = [
                    m.rms_att_err,
                    m.max_att_err,
                    m.final_att_err,
                    m.max_alt_err,
                    m.max_thrust,
                    m.max_tilt,
                    m.energy,
                ]
                .iter()
                .all(|x| x.is_finite());
                Outcome {
                    success: finite
                        && m.final_att_err < self.success_threshold
                        && m.fault_fraction == 0.0,
                    metrics: m,
                    error: if finite {
                        String::new()
                    } else {
                        "non-finite metric".into()
                    },
                }
            }
            Err(e) => Outcome {
                metrics: Metrics {
                    settle_time: f64::NAN,
                    rms_att_err: f64::NAN,
                    max_att_err: f64::NAN,
                    final_att_err: f64::NAN,
                    final_alt_err: f64::NAN,
                    max_alt_err: f64::NAN,
                    max_thrust: f64::NAN,
                    max_tilt: f64::NAN,
                    saturated_fraction: f64::NAN,
                    fault_fraction: f64::NAN,
                    energy: f64::NAN,
                },
                success: false,
                error: e.to_string(),
            },
        }
    }

    /// The base of the realistic units' seeds: draw `d`'s unit has seed
    /// `run_seed(unit_seed_base, d)`.
    pub fn unit_seed_base(&self) -> u64 {
        self.seed ^ 0x0005_EED0_FA11_u64
    }

    /// The realistic loop of [`crate::run`]: the unit drawn from `(seed, draw)`, the
    /// estimator in the loop; metrics over the flight (after the pre-arm calibration on the
    /// ground), its time counted from the take-off command.
    fn simulate_realistic(&self, plan: &RunPlan) -> Result<Metrics> {
        let (_, ctrl, mut scenario) = self.configure(&plan.values)?;
        let v = &plan.values;
        let mut unit = crate::RealisticSetup::new(run_seed(self.unit_seed_base(), plan.draw));
        unit.estimator.k_p = v[25];
        unit.estimator.k_b = v[26];
        unit.profile.gyro_sigma = v[27];
        unit.profile.gyro_turn_on_dps = v[28];
        unit.profile.acc_sigma = v[29];
        unit.profile.acc_offset_mg = v[30];
        unit.profile.imu_latency_s = v[31];
        unit.profile.drag = [v[32], v[32], unit.profile.drag[2]];
        scenario.realistic = Some(unit);
        let period = ctrl.control_period();
        let mut acc = MetricAcc::default();
        let mut t0: Option<f64> = None;
        let mut last_power = 0.0;
        crate::run(&ctrl, &scenario, |s| {
            let ready = s.estimate.is_some_and(|e| e.measured.is_some());
            if t0.is_none() && ready {
                t0 = Some(s.t);
            }
            if let Some(t0) = t0 {
                let shifted = Sample { t: s.t - t0, ..*s };
                acc.add(&shifted, period, false);
                last_power = (s.control.power_l.power + s.control.power_r.power) * period;
            }
        })?;
        // the last instant's power is not held over an interval
        acc.m.energy -= last_power;
        Ok(acc.finish())
    }

    /// The closed loop of [`crate::run`] (ideal vehicle), with the plant's truth apart from
    /// the controller's model.
    fn simulate(&self, v: &[f64; N_COLUMNS]) -> Result<Metrics> {
        let (truth, ctrl, scenario) = self.configure(v)?;
        let period = ctrl.control_period();
        let mut acc = MetricAcc::default();
        crate::run_ideal(&truth, &ctrl, &scenario, |sample, last| {
            acc.add(sample, period, last)
        })?;
        Ok(acc.finish())
    }
}
