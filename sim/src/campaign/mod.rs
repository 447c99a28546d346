//! Campaigns: Monte Carlo robustness runs and gain sweeps from one TOML spec
//! (docs/campaigns.md).
//!
//! A spec names a scenario of [`crate::SCENARIOS`], a number of Monte Carlo draws `runs`, a
//! `seed`, distributions over the vehicle's parameters (`[params.NAME]`) and gain grids
//! (`[grid]`). The campaign is the cartesian product of the grid points times `runs` draws:
//! run id `g * runs + d` is draw `d` at grid point `g`. Draw `d` is sampled from
//! [`vehicle::rng::Rng`] seeded with [`run_seed`]`(seed, d)`, so every grid point sees the
//! same vehicles (common random numbers: gain points compare on equal terms), and a run's
//! parameters depend on `(seed, d)` only, not on threads or order.
//!
//! Every run is resolved into a full parameter row ([`COLUMNS`]) before it is simulated:
//! the native engine runs it here, and the distributed engine (`scripts/campaign.py`) reads
//! the same rows from `bicopter-sim campaign SPEC --plan FILE` and runs them through the FMUs.

use crate::error::{refuse, Context, Result, SimError};
use crate::{Sample, Scenario};
use controller::estimation::filter::EstimatorConfig;
use controller::field::Field;
use controller::params::Params;
use controller::so3::{Euler, Vec3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use vehicle::profile::Realistic;
use vehicle::rng::Rng;

/// Largest number of runs of a campaign (grid points x draws).
pub const MAX_RUNS: u64 = 1_000_000;
/// Largest number of values of one list distribution or grid axis.
pub const MAX_LIST: usize = 10_000;
/// Longest simulated time of one campaign run (s).
pub const MAX_DURATION: f64 = 600.0;

/// Number of resolved parameters of a run ([`COLUMNS`]).
pub const N_COLUMNS: usize = 33;

/// The resolved parameters of a run, in this order, as columns of the plan and results.
/// Physical fields (m, J, l_m, l_p) are the plant's truth; the controller's model keeps the
/// nominal values unless `controller_model = "matched"`. Gains go to the controller,
/// c_t/c_d to its power model, the initial state and actuator models to the plant.
pub const COLUMNS: [&str; N_COLUMNS] = [
    "m",
    "J[1]",
    "J[2]",
    "J[3]",
    "l_m",
    "l_p",
    "c_t",
    "c_d",
    "k_R[1]",
    "k_R[2]",
    "k_R[3]",
    "k_Omega[1]",
    "k_Omega[2]",
    "k_Omega[3]",
    "k_z",
    "k_v",
    "initial_euler_deg[1]",
    "initial_euler_deg[2]",
    "initial_euler_deg[3]",
    "Omega0[1]",
    "Omega0[2]",
    "Omega0[3]",
    "servo_rate_deg",
    "servo_tau",
    "motor_tau",
    "k_p",
    "k_b",
    "gyro_sigma",
    "gyro_turn_on_dps",
    "acc_sigma",
    "acc_offset_mg",
    "imu_latency_s",
    "drag",
];

/// The first of the columns that only a realistic campaign uses (the estimator's gains and
/// the unit's sensors and drag, [`REALISTIC_COLUMNS`]); a paper-profile campaign keeps them
/// at their defaults and refuses a key that sets them.
pub const FIRST_REALISTIC: usize = 25;

/// The realistic-only columns: [`COLUMNS`]`[FIRST_REALISTIC..]`.
pub const REALISTIC_COLUMNS: std::ops::Range<usize> = FIRST_REALISTIC..N_COLUMNS;

/// The row of a model's table as a column named `name` (the profile's `drag[1]` is the
/// column `drag`).
const fn col(f: Field, name: &'static str) -> Field {
    Field { name, ..f }
}

const P: [Field; 22] = Params::FIELDS;
const R: [Field; 18] = Realistic::FIELDS;
const E: [Field; 8] = EstimatorConfig::FIELDS;

/// The range every value of a parameter (fixed, drawn, listed or on the grid) must lie in,
/// with its unit, for each column of [`COLUMNS`] (in order), and `J_scale` last. The
/// vehicle's, the estimator's and the unit's columns are rows of the models' own tables, so
/// that a spec that passes here cannot fail in every run.
#[rustfmt::skip]
const RANGES: [Field; N_COLUMNS + 1] = [
    P[0], P[2], P[3], P[4], P[5], P[6], P[18], P[19], P[7], P[8], P[9], P[10], P[11], P[12],
    P[13], P[14],
    Field::closed("initial_euler_deg[1]", -180.0, 180.0, "deg", "Initial roll"),
    Field::closed("initial_euler_deg[2]", -90.0, 90.0, "deg", "Initial pitch"),
    Field::closed("initial_euler_deg[3]", -180.0, 180.0, "deg", "Initial yaw"),
    Field::closed("Omega0[1]", -50.0, 50.0, "rad/s", "Initial body rate"),
    Field::closed("Omega0[2]", -50.0, 50.0, "rad/s", "Initial body rate"),
    Field::closed("Omega0[3]", -50.0, 50.0, "rad/s", "Initial body rate"),
    Field::closed("servo_rate_deg", 0.0, 5000.0, "deg/s", "Servo speed limit; 0: no limit"),
    R[14], R[13], E[0], E[1], R[1], R[0], R[3], R[4], R[7], col(R[10], "drag"),
    Field::closed("J_scale", 0.1, 10.0, "", "Multiplier of the three inertia components"),
];

/// Index of `J_scale` in [`RANGES`]: a multiplier of the three inertia components, applied
/// after them.
const J_SCALE: usize = N_COLUMNS;

/// The metrics of a run, in order (docs/campaigns.md defines each).
pub const METRICS: [&str; 12] = [
    "settle_time",
    "rms_att_err",
    "max_att_err",
    "final_att_err",
    "final_alt_err",
    "max_alt_err",
    "max_thrust",
    "max_tilt",
    "saturated_fraction",
    "fault_fraction",
    "energy",
    "success",
];

/// Each metric's unit and what it is, in [`METRICS`] order (`summary.json`'s `units`, the
/// plots' axes).
pub const METRIC_UNITS: [(&str, &str); 12] = [
    ("s", "settle time to 1 mrad of attitude error"),
    ("rad", "RMS attitude error"),
    ("rad", "largest attitude error"),
    ("rad", "final attitude error"),
    ("m", "final altitude error"),
    ("m", "largest altitude error"),
    ("N", "largest commanded rotor thrust"),
    (
        "rad",
        "largest commanded rotor tilt |beta| (the tilt servos, not the body)",
    ),
    ("", "fraction of instants the allocator saturated"),
    (
        "",
        "fraction of instants with a law fault or the motors stopped",
    ),
    ("J", "rotor energy"),
    (
        "",
        "no error, finite, final attitude error below the threshold, no fault",
    ),
];

/// A distribution of one parameter.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "dist", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Dist {
    /// Always `value` (one uniform draw is still consumed, keeping the stream aligned).
    Fixed { value: f64 },
    /// Uniform in `[lo, hi)`.
    Uniform { lo: f64, hi: f64 },
    /// Normal `mean + std N(0, 1)` (a draw outside the parameter's range fails its run).
    Normal { mean: f64, std: f64 },
    /// `exp(U[ln lo, ln hi))`, `0 < lo <= hi`.
    LogUniform { lo: f64, hi: f64 },
    /// One of `values`, equally likely.
    List { values: Vec<f64> },
}

impl Dist {
    fn check(&self, key: &str, f: &Field) -> Result<()> {
        let within = |what: &str, v: f64| -> Result<()> {
            if !f.contains(v) {
                refuse!("[params.{key}] {what} = {v}: {}", f.range());
            }
            Ok(())
        };
        match self {
            Dist::Fixed { value } => within("value", *value),
            Dist::Uniform { lo: a, hi: b } | Dist::LogUniform { lo: a, hi: b } => {
                within("lo", *a)?;
                within("hi", *b)?;
                if a > b {
                    refuse!("[params.{key}] lo = {a} > hi = {b}: must be lo <= hi");
                }
                if matches!(self, Dist::LogUniform { .. }) && *a <= 0.0 {
                    refuse!("[params.{key}] lo = {a}: a log-uniform needs lo > 0");
                }
                Ok(())
            }
            Dist::Normal { mean, std } => {
                within("mean", *mean)?;
                if !std.is_finite() || *std < 0.0 {
                    refuse!("[params.{key}] std = {std}: must be finite and >= 0");
                }
                Ok(())
            }
            Dist::List { values } => {
                if values.is_empty() || values.len() > MAX_LIST {
                    refuse!(
                        "[params.{key}] values: {} values, must be 1 to {MAX_LIST}",
                        values.len()
                    );
                }
                for v in values {
                    within("values", *v)?;
                }
                Ok(())
            }
        }
    }

    /// One value drawn from `rng` (always one uniform, or one normal for `normal`).
    pub fn sample(&self, rng: &mut Rng) -> f64 {
        match self {
            Dist::Fixed { value } => {
                rng.uniform();
                *value
            }
            Dist::Uniform { lo, hi } => lo + (hi - lo) * rng.uniform(),
            Dist::Normal { mean, std } => mean + std * rng.normal(),
            Dist::LogUniform { lo, hi } => {
                let (a, b) = (lo.ln(), hi.ln());
                (a + (b - a) * rng.uniform()).exp()
            }
            Dist::List { values } => {
                let i = (rng.uniform() * values.len() as f64) as usize;
                values[i.min(values.len() - 1)]
            }
        }
    }
}

/// Whether the controller's model follows the sampled physical parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerModel {
    /// The controller keeps the nominal m, J, l_m, l_p (model error: the robustness question).
    Nominal,
    /// The controller knows the sampled values.
    Matched,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    scenario: String,
    runs: i64,
    seed: i64,
    duration: Option<f64>,
    h_max: Option<f64>,
    controller_model: Option<String>,
    profile: Option<String>,
    success_threshold: Option<f64>,
    metrics: Option<Vec<String>>,
    params: Option<BTreeMap<String, toml::Value>>,
    grid: Option<BTreeMap<String, toml::Value>>,
    plot: Option<PlotSpec>,
}

/// What `scripts/plot_campaign.py` draws (the success map's axes).
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// Two result columns for the success map (default: the first two varied ones).
    pub success_map: Option<[String; 2]>,
}

/// A gain axis of the grid: which columns it sets and the values, one row per grid value.
#[derive(Clone, Debug, Serialize)]
pub struct GridAxis {
    /// Grid key (k_R, k_Omega, k_z, k_v).
    pub key: String,
    /// Column indices it sets.
    pub columns: Vec<usize>,
    /// Each value: one entry per column.
    pub values: Vec<Vec<f64>>,
}

/// A validated campaign spec.
#[derive(Clone, Debug, Serialize)]
pub struct Spec {
    /// Scenario name.
    pub scenario: String,
    /// Monte Carlo draws per grid point.
    pub runs: u64,
    /// Seed.
    pub seed: u64,
    /// Simulated time override (s).
    pub duration: Option<f64>,
    /// Largest plant integration step override (s; default the scenario's 1 ms).
    pub h_max: Option<f64>,
    /// The controller's model.
    pub controller_model: ControllerModel,
    /// The realistic profile (`profile = "realistic"`): each draw is a unit of
    /// `vehicle::profile::Realistic` (sensor noise and biases, latency, drag, lags, AX-12A
    /// servos) with the flight estimator in the loop; native engine only.
    pub realistic: bool,
    /// Final attitude error below which a run converged (rad).
    pub success_threshold: f64,
    /// Metric columns written.
    pub metrics: Vec<String>,
    /// Distributions by key (a [`COLUMNS`] name or `J_scale`), in key order.
    pub params: Vec<(String, usize, Dist)>,
    /// Gain grid axes in key order; the last varies fastest.
    pub grid: Vec<GridAxis>,
    /// Plot settings.
    pub plot: PlotSpec,
    /// The spec text's SHA-256, its first 16 hex digits (those of `sha256sum spec.toml`):
    /// written in every results row, so that rows of another spec are refused on resume.
    pub sha256: String,
}

/// The first 16 hex digits of the SHA-256 of `text` ([`Spec::sha256`]).
pub fn spec_sha256(text: &str) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(text.as_bytes())[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn range_index(key: &str) -> Option<usize> {
    RANGES.iter().position(|r| r.name == key)
}

impl Spec {
    /// Parses and validates a spec: every key known, every number finite and in its range.
    pub fn from_toml_str(text: &str) -> Result<Spec> {
        let raw: RawSpec = toml::from_str(text).context("campaign spec")?;
        crate::Scenario::preset(&raw.scenario).context("scenario")?;
        if raw.runs < 1 || raw.runs as u64 > MAX_RUNS {
            refuse!("runs = {}: must be in [1, {MAX_RUNS}]", raw.runs);
        }
        if raw.seed < 0 {
            refuse!("seed = {}: must be >= 0", raw.seed);
        }
        if let Some(d) = raw.duration {
            if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION) {
                refuse!("duration = {d}: must be finite and in (0, {MAX_DURATION}] s");
            }
        }
        if let Some(h) = raw.h_max {
            if !(h.is_finite() && (1e-6..=0.02).contains(&h)) {
                refuse!("h_max = {h}: must be finite and in [1e-6, 0.02] s");
            }
        }
        let controller_model = match raw.controller_model.as_deref() {
            None | Some("nominal") => ControllerModel::Nominal,
            Some("matched") => ControllerModel::Matched,
            Some(o) => refuse!("controller_model = \"{o}\": must be \"nominal\" or \"matched\""),
        };
        let realistic = match raw.profile.as_deref() {
            None | Some("paper") => false,
            Some("realistic") => true,
            Some(o) => refuse!("profile = \"{o}\": must be \"paper\" or \"realistic\""),
        };
        if realistic && controller_model != ControllerModel::Matched {
            refuse!("profile = \"realistic\" needs controller_model = \"matched\": the realistic loop gives the controller the plant's parameters (its errors are the unit's sensors and actuators)");
        }
        let success_threshold = raw.success_threshold.unwrap_or(1e-2);
        if !(success_threshold.is_finite() && success_threshold > 0.0 && success_threshold <= 3.2) {
            refuse!("success_threshold = {success_threshold}: must be finite and in (0, 3.2] rad");
        }
        let metrics = metrics_of(raw.metrics)?;
        let params = params_of(raw.params.unwrap_or_default(), realistic)?;
        let mut grid = Vec::new();
        let mut points: u64 = 1;
        for (key, value) in raw.grid.unwrap_or_default() {
            let axis = grid_axis(key, value, realistic, &params)?;
            points = points.saturating_mul(axis.values.len() as u64);
            grid.push(axis);
        }
        let total = points.saturating_mul(raw.runs as u64);
        if total > MAX_RUNS {
            refuse!("runs x grid points = {total}: more than the {MAX_RUNS} a campaign may run");
        }
        let plot = raw.plot.unwrap_or_default();
        if let Some(axes) = &plot.success_map {
            for a in axes {
                if !COLUMNS.contains(&a.as_str()) {
                    refuse!("[plot] success_map: `{a}` is not a parameter column");
                }
            }
        }
        let spec = Spec {
            scenario: raw.scenario,
            runs: raw.runs as u64,
            seed: raw.seed as u64,
            duration: raw.duration,
            h_max: raw.h_max,
            controller_model,
            realistic,
            success_threshold,
            metrics,
            params,
            grid,
            plot,
            sha256: spec_sha256(text),
        };
        // a run's sample count is bounded before anything runs
        let base = spec.base(&Params::PAPER)?;
        crate::validate(&Params::PAPER, &base.scenario).context("scenario")?;
        Ok(spec)
    }

    /// Reads a spec file.
    pub fn load(path: &Path) -> Result<Spec> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read campaign spec {}", path.display()))?;
        Spec::from_toml_str(&text).with_context(|| format!("in {}", path.display()))
    }

    /// Number of grid points (1 without a grid).
    pub fn grid_points(&self) -> u64 {
        self.grid.iter().map(|a| a.values.len() as u64).product()
    }

    /// Total number of runs.
    pub fn total_runs(&self) -> u64 {
        self.grid_points() * self.runs
    }

    /// The nominal vehicle and scenario every run starts from.
    pub fn base(&self, nominal: &Params) -> Result<Base> {
        let mut scenario = Scenario::preset(&self.scenario)?;
        if let Some(d) = self.duration {
            scenario.duration = d;
        }
        if let Some(h) = self.h_max {
            scenario.h_max = h;
        }
        if self.realistic {
            // the unit's seed is set per run; this one lets `validate` check the scenario
            scenario.realistic = Some(crate::RealisticSetup::new(0));
        }
        let e = Euler::from_rotation(&scenario.initial.r);
        let a = scenario.actuator_model;
        let nominal_unit = crate::RealisticSetup::new(0);
        let (est, prof) = (nominal_unit.estimator, nominal_unit.profile);
        let w = scenario.initial.omega;
        let p = nominal;
        let values = [
            p.m,
            p.inertia[0],
            p.inertia[1],
            p.inertia[2],
            p.l_m,
            p.l_p,
            p.c_t,
            p.c_d,
            p.k_r[0],
            p.k_r[1],
            p.k_r[2],
            p.k_omega[0],
            p.k_omega[1],
            p.k_omega[2],
            p.k_z,
            p.k_v,
            e.phi.to_degrees(),
            e.theta.to_degrees(),
            e.psi.to_degrees(),
            w.x,
            w.y,
            w.z,
            a.servo_rate_max.to_degrees(),
            a.servo_tau,
            a.motor_tau,
            est.k_p,
            est.k_b,
            prof.gyro_sigma,
            prof.gyro_turn_on_dps,
            prof.acc_sigma,
            prof.acc_offset_mg,
            prof.imu_latency_s,
            prof.drag[0],
        ];
        Ok(Base {
            nominal: *nominal,
            scenario,
            values,
            model: self.controller_model,
            success_threshold: self.success_threshold,
            seed: self.seed,
        })
    }

    /// The resolved parameters of run `id` (< [`Spec::total_runs`]): nominal values, then the
    /// grid point's gains, then the draws in key order (J_scale after the J components).
    pub fn resolve(&self, base: &Base, id: u64) -> RunPlan {
        let g = id / self.runs;
        let d = id % self.runs;
        let mut v = base.values;
        let mut rest = g;
        for axis in self.grid.iter().rev() {
            let n = axis.values.len() as u64;
            let row = &axis.values[(rest % n) as usize];
            rest /= n;
            for (c, x) in axis.columns.iter().zip(row) {
                v[*c] = *x;
            }
        }
        let mut rng = Rng::new(run_seed(self.seed, d));
        let mut j_scale = 1.0;
        for (_, i, dist) in &self.params {
            let x = dist.sample(&mut rng);
            if *i == J_SCALE {
                j_scale = x;
            } else {
                v[*i] = x;
            }
        }
        for x in &mut v[1..4] {
            *x *= j_scale;
        }
        RunPlan {
            id,
            grid_point: g,
            draw: d,
            values: v,
        }
    }
}

mod engine;
mod results;
mod run;
pub use engine::*;
pub use results::*;
pub use run::*;
/// The spec's metrics: all of them when not given, else the ones named, in the documented
/// order, each once.
fn metrics_of(m: Option<Vec<String>>) -> Result<Vec<String>> {
    Ok(match m {
        None => METRICS.iter().map(|s| s.to_string()).collect(),
        Some(m) => {
            if m.is_empty() {
                refuse!("metrics: empty list (omit the key for all metrics)");
            }
            for x in &m {
                if !METRICS.contains(&x.as_str()) {
                    refuse!(
                        "metrics: unknown metric `{x}`; known: {}",
                        METRICS.join(", ")
                    );
                }
            }
            // always in the documented order, each once
            METRICS
                .iter()
                .filter(|k| m.iter().any(|x| x == *k))
                .map(|s| s.to_string())
                .collect()
        }
    })
}

/// The spec's drawn parameters: each known, its distribution within the column's range,
/// and only on the profile it exists on.
fn params_of(
    raw: BTreeMap<String, toml::Value>,
    realistic: bool,
) -> Result<Vec<(String, usize, Dist)>> {
    let mut params = Vec::new();
    for (key, value) in raw {
        let Some(i) = range_index(&key) else {
            refuse!(
                "[params.{key}]: unknown parameter; known: {}",
                RANGES.map(|r| r.name).join(", ")
            );
        };
        let dist: Dist = value.try_into().map_err(|e: toml::de::Error| {
            SimError::Setting(format!("[params.{key}] {}", e.message()))
        })?;
        dist.check(&key, &RANGES[i])?;
        params.push((key, i, dist));
    }
    if !realistic {
        for (k, i, _) in &params {
            if REALISTIC_COLUMNS.contains(i) {
                refuse!("[params.{k}]: the estimator's gains and the unit's sensors and drag exist on the realistic vehicle only: add profile = \"realistic\"");
            }
        }
    }
    if realistic {
        for (k, i, _) in &params {
            if (22..25).contains(i) {
                refuse!("[params.{k}]: with profile = \"realistic\" the unit's AX-12A servo and motor models apply (docs/realistic-profile.md); drop this key or use the paper profile");
            }
        }
    }
    Ok(params)
}

/// One `[grid]` key: its columns and values, each in its column's range, not also drawn.
fn grid_axis(
    key: String,
    value: toml::Value,
    realistic: bool,
    params: &[(String, usize, Dist)],
) -> Result<GridAxis> {
    let columns: Vec<usize> = match key.as_str() {
        "k_R" => (8..11).collect(),
        "k_Omega" => (11..14).collect(),
        "k_z" => vec![14],
        "k_v" => vec![15],
        "k_p" => vec![25],
        "k_b" => vec![26],
        _ => refuse!("[grid] {key}: unknown gain; known: k_R, k_Omega, k_z, k_v, k_p, k_b"),
    };
    if !realistic && columns.iter().any(|c| REALISTIC_COLUMNS.contains(c)) {
        refuse!("[grid] {key}: the estimator's gains exist on the realistic vehicle only: add profile = \"realistic\"");
    }
    let toml::Value::Array(list) = value else {
        refuse!("[grid] {key}: must be a list of values");
    };
    if list.is_empty() || list.len() > MAX_LIST {
        refuse!(
            "[grid] {key}: {} values, must be 1 to {MAX_LIST} (an empty grid runs nothing)",
            list.len()
        );
    }
    let num = |v: &toml::Value| -> Option<f64> {
        v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
    };
    let mut values = Vec::new();
    for v in &list {
        let row: Vec<f64> = match v {
            toml::Value::Array(a) if a.len() == columns.len() && columns.len() == 3 => {
                a.iter().map(num).collect::<Option<_>>()
            }
            other => num(other).map(|x| vec![x; columns.len()]),
        }
        .ok_or_else(|| {
            SimError::Setting(format!(
                "[grid] {key}: `{v}` must be a number{}",
                if columns.len() == 3 {
                    " or a list of 3 numbers"
                } else {
                    ""
                }
            ))
        })?;
        for (c, x) in columns.iter().zip(&row) {
            let f = &RANGES[*c];
            if !f.contains(*x) {
                refuse!("[grid] {key} = {x} ({}): {}", f.name, f.range());
            }
        }
        values.push(row);
    }
    for c in &columns {
        if let Some((k, _, _)) = params.iter().find(|p| p.1 == *c) {
            refuse!("[grid] {key} and [params.{k}] both set {}", COLUMNS[*c]);
        }
    }
    Ok(GridAxis {
        key,
        columns,
        values,
    })
}
