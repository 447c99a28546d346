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

use crate::{Sample, Scenario};
use anyhow::{bail, Context, Result};
use controller::params::Params;
use controller::so3::{Euler, Vec3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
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

/// The range every value of a parameter (fixed, drawn, listed or on the grid) must lie in,
/// with its unit, for each column of [`COLUMNS`] (in order), and `J_scale` last.
const RANGES: [(&str, f64, f64, &str); N_COLUMNS + 1] = [
    ("m", 0.1, 100.0, "kg"),
    ("J[1]", 1e-4, 100.0, "kg m^2"),
    ("J[2]", 1e-4, 100.0, "kg m^2"),
    ("J[3]", 1e-4, 100.0, "kg m^2"),
    ("l_m", 1e-3, 2.0, "m"),
    ("l_p", 0.0, 2.0, "m"),
    ("c_t", 1e-9, 1e-3, "N/rpm^2"),
    ("c_d", 1e-12, 1e-3, "N m/rpm^2"),
    ("k_R[1]", 0.0, 1000.0, ""),
    ("k_R[2]", 0.0, 1000.0, ""),
    ("k_R[3]", 0.0, 1000.0, ""),
    ("k_Omega[1]", 0.0, 1000.0, ""),
    ("k_Omega[2]", 0.0, 1000.0, ""),
    ("k_Omega[3]", 0.0, 1000.0, ""),
    ("k_z", 0.0, 1000.0, ""),
    ("k_v", 0.0, 1000.0, ""),
    ("initial_euler_deg[1]", -180.0, 180.0, "deg"),
    ("initial_euler_deg[2]", -90.0, 90.0, "deg"),
    ("initial_euler_deg[3]", -180.0, 180.0, "deg"),
    ("Omega0[1]", -50.0, 50.0, "rad/s"),
    ("Omega0[2]", -50.0, 50.0, "rad/s"),
    ("Omega0[3]", -50.0, 50.0, "rad/s"),
    ("servo_rate_deg", 0.0, 5000.0, "deg/s (0: no limit)"),
    ("servo_tau", 0.0, 1.0, "s (0: none)"),
    ("motor_tau", 0.0, 1.0, "s (0: none)"),
    ("k_p", 0.0, 100.0, "rad/s (eq. 46)"),
    ("k_b", 0.0, 10.0, "1/s (eq. 46)"),
    ("gyro_sigma", 0.0, 0.5, "rad/s per sample"),
    (
        "gyro_turn_on_dps",
        0.0,
        100.0,
        "dps (bias, per axis uniform in +/- this)",
    ),
    ("acc_sigma", 0.0, 2.0, "m/s^2 per sample"),
    (
        "acc_offset_mg",
        0.0,
        500.0,
        "mg (per axis uniform in +/- this)",
    ),
    ("imu_latency_s", 0.0, 0.1, "s"),
    ("drag", 0.0, 5.0, "1/s (rotor drag, body x and y)"),
    ("J_scale", 0.1, 10.0, "x nominal J"),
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
    fn check(&self, key: &str, lo: f64, hi: f64, unit: &str) -> Result<()> {
        let within = |what: &str, v: f64| -> Result<()> {
            if !v.is_finite() || v < lo || v > hi {
                bail!("[params.{key}] {what} = {v}: must be finite and in [{lo}, {hi}] {unit}");
            }
            Ok(())
        };
        match self {
            Dist::Fixed { value } => within("value", *value),
            Dist::Uniform { lo: a, hi: b } | Dist::LogUniform { lo: a, hi: b } => {
                within("lo", *a)?;
                within("hi", *b)?;
                if a > b {
                    bail!("[params.{key}] lo = {a} > hi = {b}: must be lo <= hi");
                }
                if matches!(self, Dist::LogUniform { .. }) && *a <= 0.0 {
                    bail!("[params.{key}] lo = {a}: a log-uniform needs lo > 0");
                }
                Ok(())
            }
            Dist::Normal { mean, std } => {
                within("mean", *mean)?;
                if !std.is_finite() || *std < 0.0 {
                    bail!("[params.{key}] std = {std}: must be finite and >= 0");
                }
                Ok(())
            }
            Dist::List { values } => {
                if values.is_empty() || values.len() > MAX_LIST {
                    bail!(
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
}

fn range_index(key: &str) -> Option<usize> {
    RANGES.iter().position(|r| r.0 == key)
}

impl Spec {
    /// Parses and validates a spec: every key known, every number finite and in its range.
    pub fn from_toml_str(text: &str) -> Result<Spec> {
        let raw: RawSpec = toml::from_str(text).context("campaign spec")?;
        crate::Scenario::preset(&raw.scenario).context("scenario")?;
        if raw.runs < 1 || raw.runs as u64 > MAX_RUNS {
            bail!("runs = {}: must be in [1, {MAX_RUNS}]", raw.runs);
        }
        if raw.seed < 0 {
            bail!("seed = {}: must be >= 0", raw.seed);
        }
        if let Some(d) = raw.duration {
            if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION) {
                bail!("duration = {d}: must be finite and in (0, {MAX_DURATION}] s");
            }
        }
        if let Some(h) = raw.h_max {
            if !(h.is_finite() && (1e-6..=0.02).contains(&h)) {
                bail!("h_max = {h}: must be finite and in [1e-6, 0.02] s");
            }
        }
        let controller_model = match raw.controller_model.as_deref() {
            None | Some("nominal") => ControllerModel::Nominal,
            Some("matched") => ControllerModel::Matched,
            Some(o) => bail!("controller_model = \"{o}\": must be \"nominal\" or \"matched\""),
        };
        let realistic = match raw.profile.as_deref() {
            None | Some("paper") => false,
            Some("realistic") => true,
            Some(o) => bail!("profile = \"{o}\": must be \"paper\" or \"realistic\""),
        };
        if realistic && controller_model != ControllerModel::Matched {
            bail!("profile = \"realistic\" needs controller_model = \"matched\": the realistic loop gives the controller the plant's parameters (its errors are the unit's sensors and actuators)");
        }
        let success_threshold = raw.success_threshold.unwrap_or(1e-2);
        if !(success_threshold.is_finite() && success_threshold > 0.0 && success_threshold <= 3.2) {
            bail!("success_threshold = {success_threshold}: must be finite and in (0, 3.2] rad");
        }
        let metrics = match raw.metrics {
            None => METRICS.iter().map(|s| s.to_string()).collect(),
            Some(m) => {
                if m.is_empty() {
                    bail!("metrics: empty list (omit the key for all metrics)");
                }
                for x in &m {
                    if !METRICS.contains(&x.as_str()) {
                        bail!(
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
        };
        let mut params = Vec::new();
        for (key, value) in raw.params.unwrap_or_default() {
            let Some(i) = range_index(&key) else {
                bail!(
                    "[params.{key}]: unknown parameter; known: {}",
                    RANGES.map(|r| r.0).join(", ")
                );
            };
            let dist: Dist = value
                .try_into()
                .map_err(|e: toml::de::Error| anyhow::anyhow!("[params.{key}] {}", e.message()))?;
            let (_, lo, hi, unit) = RANGES[i];
            dist.check(&key, lo, hi, unit)?;
            params.push((key, i, dist));
        }
        if !realistic {
            for (k, i, _) in &params {
                if REALISTIC_COLUMNS.contains(i) {
                    bail!("[params.{k}]: the estimator's gains and the unit's sensors and drag exist on the realistic vehicle only: add profile = \"realistic\"");
                }
            }
        }
        if realistic {
            for (k, i, _) in &params {
                if (22..25).contains(i) {
                    bail!("[params.{k}]: with profile = \"realistic\" the unit's AX-12A servo and motor models apply (docs/realistic-profile.md); drop this key or use the paper profile");
                }
            }
        }
        let mut grid = Vec::new();
        let mut points: u64 = 1;
        for (key, value) in raw.grid.unwrap_or_default() {
            let columns: Vec<usize> = match key.as_str() {
                "k_R" => (8..11).collect(),
                "k_Omega" => (11..14).collect(),
                "k_z" => vec![14],
                "k_v" => vec![15],
                "k_p" => vec![25],
                "k_b" => vec![26],
                _ => bail!("[grid] {key}: unknown gain; known: k_R, k_Omega, k_z, k_v, k_p, k_b"),
            };
            if !realistic && columns.iter().any(|c| REALISTIC_COLUMNS.contains(c)) {
                bail!("[grid] {key}: the estimator's gains exist on the realistic vehicle only: add profile = \"realistic\"");
            }
            let toml::Value::Array(list) = value else {
                bail!("[grid] {key}: must be a list of values");
            };
            if list.is_empty() || list.len() > MAX_LIST {
                bail!(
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
                .with_context(|| {
                    format!(
                        "[grid] {key}: `{v}` must be a number{}",
                        if columns.len() == 3 {
                            " or a list of 3 numbers"
                        } else {
                            ""
                        }
                    )
                })?;
                for (c, x) in columns.iter().zip(&row) {
                    let (name, lo, hi, _) = RANGES[*c];
                    if !x.is_finite() || *x < lo || *x > hi {
                        bail!("[grid] {key} = {x} ({name}): must be finite and in [{lo}, {hi}]");
                    }
                }
                values.push(row);
            }
            for c in &columns {
                if let Some((k, _, _)) = params.iter().find(|p| p.1 == *c) {
                    bail!("[grid] {key} and [params.{k}] both set {}", COLUMNS[*c]);
                }
            }
            points = points.saturating_mul(values.len() as u64);
            grid.push(GridAxis {
                key,
                columns,
                values,
            });
        }
        let total = points.saturating_mul(raw.runs as u64);
        if total > MAX_RUNS {
            bail!("runs x grid points = {total}: more than the {MAX_RUNS} a campaign may run");
        }
        let plot = raw.plot.unwrap_or_default();
        if let Some(axes) = &plot.success_map {
            for a in axes {
                if !COLUMNS.contains(&a.as_str()) {
                    bail!("[plot] success_map: `{a}` is not a parameter column");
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
    fn get(&self, name: &str) -> f64 {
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
            let (name, lo, hi, unit) = RANGES[i];
            if !x.is_finite() || *x < lo || *x > hi {
                bail!("sampled {name} = {x}: outside [{lo}, {hi}] {unit}");
            }
        }
        // a first-order lag faster than the integrator resolves diverges: RK4's real-axis
        // stability limit is h / tau < 2.785
        for (name, tau) in [("servo_tau", v[23]), ("motor_tau", v[24])] {
            let floor = self.scenario.h_max / 2.5;
            if tau > 0.0 && tau < floor {
                bail!(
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
        truth.validate().context("plant parameters")?;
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
                error: format!("{e:#}"),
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

/// Columns of the plan: run id, grid point, draw, then [`COLUMNS`].
pub fn plan_header() -> Vec<String> {
    let mut h: Vec<String> = ["run_id", "grid_point", "draw"].map(String::from).to_vec();
    h.extend(COLUMNS.map(String::from));
    h
}

/// Columns of the results: the plan's, then the spec's metrics, then `error`.
pub fn results_header(spec: &Spec) -> Vec<String> {
    let mut h = plan_header();
    h.extend(spec.metrics.iter().cloned());
    h.push("error".into());
    h
}

/// A plan row (floats in shortest round-trip form).
pub fn plan_row(p: &RunPlan) -> Vec<String> {
    let mut r = vec![
        p.id.to_string(),
        p.grid_point.to_string(),
        p.draw.to_string(),
    ];
    r.extend(p.values.iter().map(|x| x.to_string()));
    r
}

/// A results row for `p` and its outcome.
pub fn result_row(spec: &Spec, p: &RunPlan, o: &Outcome) -> Vec<String> {
    let mut r = plan_row(p);
    for name in &spec.metrics {
        if name == "success" {
            r.push(o.success.to_string());
        } else {
            r.push(o.metrics.get(name).to_string());
        }
    }
    r.push(o.error.replace(['\n', '\r'], " "));
    r
}

/// Which varied columns the spec has (for plots and the summary).
pub fn varied_columns(spec: &Spec) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for (k, i, _) in &spec.params {
        if *i == J_SCALE {
            v.extend(["J[1]", "J[2]", "J[3]"].map(String::from));
        } else {
            v.push(k.clone());
        }
    }
    for a in &spec.grid {
        v.extend(a.columns.iter().map(|c| COLUMNS[*c].to_string()));
    }
    v.dedup();
    v
}

/// The parameter ranges, for the docs and the error messages' users.
pub fn ranges() -> Vec<(&'static str, f64, f64, &'static str)> {
    RANGES.to_vec()
}

/// Streaming summary of a results table (one record at a time, so a million-run table is
/// never held in memory: only the metric values, 8 bytes each, are kept for the quantiles):
/// counts, success rate, per-metric statistics of the successful runs, and per grid point
/// success counts with settle-time and energy statistics.
pub struct Summariser<'a> {
    spec: &'a Spec,
    metric_cols: Vec<(String, usize)>,
    metric_vals: Vec<Vec<f64>>,
    succ: Option<usize>,
    err: Option<usize>,
    gp: usize,
    gain_cols: Vec<(String, usize)>,
    settle: Option<usize>,
    energy: Option<usize>,
    points: BTreeMap<u64, GridAcc>,
    rows: u64,
    ok: u64,
    errors: u64,
}

#[derive(Default)]
struct GridAcc {
    runs: u64,
    successes: u64,
    settle: Vec<f64>,
    energy: Vec<f64>,
    gains: Vec<(String, f64)>,
}

impl<'a> Summariser<'a> {
    /// A summariser of rows with columns `header` (a [`results_header`] of `spec`).
    pub fn new(spec: &'a Spec, header: &[String]) -> Self {
        let col = |name: &str| header.iter().position(|h| h == name);
        let metric_cols: Vec<(String, usize)> = spec
            .metrics
            .iter()
            .filter(|m| *m != "success")
            .filter_map(|m| Some((m.clone(), col(m)?)))
            .collect();
        let gain_cols = spec
            .grid
            .iter()
            .flat_map(|a| a.columns.iter())
            .filter_map(|c| Some((COLUMNS[*c].to_string(), col(COLUMNS[*c])?)))
            .collect();
        Self {
            spec,
            metric_vals: vec![Vec::new(); metric_cols.len()],
            metric_cols,
            succ: col("success"),
            err: col("error"),
            gp: col("grid_point").unwrap_or(1),
            gain_cols,
            settle: col("settle_time"),
            energy: col("energy"),
            points: BTreeMap::new(),
            rows: 0,
            ok: 0,
            errors: 0,
        }
    }

    /// Adds one row.
    pub fn add<S: AsRef<str>>(&mut self, r: &[S]) {
        let get = |i: usize| r.get(i).map_or("", |x| x.as_ref());
        let has_err = self.err.is_some_and(|i| !get(i).is_empty());
        // without a `success` column (a spec's metrics subset), a run without error counts
        let ok = match self.succ {
            Some(i) => get(i) == "true",
            None => !has_err,
        };
        let num = |i: Option<usize>| i.and_then(|i| get(i).parse::<f64>().ok());
        self.rows += 1;
        self.errors += has_err as u64;
        let g: u64 = get(self.gp).parse().unwrap_or(u64::MAX);
        let e = self.points.entry(g).or_default();
        if e.runs == 0 {
            e.gains = self
                .gain_cols
                .iter()
                .filter_map(|(n, i)| Some((n.clone(), get(*i).parse().ok()?)))
                .collect();
        }
        e.runs += 1;
        if ok {
            self.ok += 1;
            e.successes += 1;
            e.settle.extend(num(self.settle));
            e.energy.extend(num(self.energy));
            for (k, (_, i)) in self.metric_cols.iter().enumerate() {
                self.metric_vals[k].extend(num(Some(*i)));
            }
        }
    }

    /// The summary (JSON).
    pub fn finish(self) -> serde_json::Value {
        use serde_json::json;
        fn stats(mut vals: Vec<f64>) -> serde_json::Value {
            vals.retain(|x| x.is_finite());
            vals.sort_by(f64::total_cmp);
            if vals.is_empty() {
                return json!(null);
            }
            let q = |p: f64| vals[((vals.len() - 1) as f64 * p).round() as usize];
            let mean = vals.iter().sum::<f64>() / vals.len() as f64;
            json!({"n": vals.len(), "min": vals[0], "p05": q(0.05), "median": q(0.5), "mean": mean,
                   "p95": q(0.95), "max": vals[vals.len() - 1]})
        }
        let spec = self.spec;
        let mut metrics = serde_json::Map::new();
        for ((name, _), vals) in self.metric_cols.into_iter().zip(self.metric_vals) {
            metrics.insert(name, stats(vals));
        }
        let grid: Vec<serde_json::Value> = self
            .points
            .into_iter()
            .map(|(g, p)| {
                let gains: serde_json::Map<String, serde_json::Value> =
                    p.gains.into_iter().map(|(k, v)| (k, json!(v))).collect();
                json!({"grid_point": g, "gains": gains, "runs": p.runs, "successes": p.successes,
                       "settle_time": stats(p.settle), "energy": stats(p.energy)})
            })
            .collect();
        json!({
            "scenario": spec.scenario,
            "seed": spec.seed,
            "runs_per_grid_point": spec.runs,
            "grid_points": spec.grid_points(),
            "planned_runs": spec.total_runs(),
            "completed_runs": self.rows,
            "successes": self.ok,
            "success_rate": if self.rows == 0 { 0.0 } else { self.ok as f64 / self.rows as f64 },
            "runs_with_error": self.errors,
            "controller_model": spec.controller_model,
            "success_threshold": spec.success_threshold,
            "varied": varied_columns(spec),
            "metrics": metrics,
            "grid": grid,
        })
    }
}

/// The summary of `rows` (see [`Summariser`]).
pub fn summarise(spec: &Spec, header: &[String], rows: &[Vec<String>]) -> serde_json::Value {
    let mut s = Summariser::new(spec, header);
    for r in rows {
        s.add(r);
    }
    s.finish()
}

/// Summarises `results.csv` at `path` record by record, checking its header against `spec`.
pub fn summarise_file(spec: &Spec, path: &Path) -> Result<serde_json::Value> {
    let header = results_header(spec);
    let mut s = Summariser::new(spec, &header);
    let h = scan_results(path, |r| s.add(&r.iter().collect::<Vec<_>>()))?;
    if h != header {
        bail!(
            "{}: its columns differ from this spec's results",
            path.display()
        );
    }
    Ok(s.finish())
}

/// Writes `bytes` to `path` atomically (a temporary file in the same directory, renamed).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp{}", std::process::id()));
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
}

/// Options of [`run_campaign`].
#[derive(Clone, Debug)]
pub struct EngineOptions {
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Stop after this many new runs (a campaign stopped this way resumes like any other).
    pub max_runs: Option<u64>,
    /// Show a progress bar.
    pub progress: bool,
}

/// What [`run_campaign`] did.
#[derive(Clone, Debug)]
pub struct EngineReport {
    /// Runs found done in `results.csv` before starting.
    pub resumed: u64,
    /// Runs completed now.
    pub completed: u64,
    /// Runs of the campaign.
    pub total: u64,
    /// Whether the stop flag (Ctrl-C) ended the campaign early.
    pub interrupted: bool,
}

/// Reads `results.csv` record by record, calling `on_row` on each well-formed one, and
/// returns the header. A last record cut short (the process killed while writing it) is
/// removed from the file; any other malformed record is an error.
pub fn scan_results(
    path: &Path,
    mut on_row: impl FnMut(&csv::StringRecord),
) -> Result<Vec<String>> {
    let mut rd = csv::ReaderBuilder::new()
        .flexible(true)
        .has_headers(true)
        .from_path(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let header: Vec<String> = rd
        .headers()
        .with_context(|| format!("{}: no header", path.display()))?
        .iter()
        .map(String::from)
        .collect();
    let mut good_end = rd.position().byte();
    let mut rec = csv::StringRecord::new();
    let mut cut = None;
    loop {
        match rd.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) if rec.len() == header.len() && rec[0].parse::<u64>().is_ok() => {
                if cut.is_some() {
                    bail!(
                        "{}: a malformed record before byte {}: not a file this engine wrote",
                        path.display(),
                        rd.position().byte()
                    );
                }
                on_row(&rec);
                good_end = rd.position().byte();
            }
            _ => {
                if cut.is_some() {
                    bail!("{}: more than one malformed record", path.display());
                }
                cut = Some(good_end);
            }
        }
    }
    if let Some(end) = cut {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        f.set_len(end)
            .with_context(|| format!("cannot truncate {}", path.display()))?;
        eprintln!(
            "{}: dropped a last record cut short at byte {end}",
            path.display()
        );
    }
    Ok(header)
}

/// Reads `results.csv` as (header, rows) (see [`scan_results`]).
pub fn read_results(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>)> {
    let mut rows = Vec::new();
    let header = scan_results(path, |r| rows.push(r.iter().map(String::from).collect()))?;
    Ok((header, rows))
}

/// Writes the plan of `spec` to `dir/plan.csv` and `dir/plan.json` (atomically): one row per
/// run with its resolved parameters, and what an engine needs besides (scenario, duration,
/// control period, the results header).
pub fn write_plan(spec: &Spec, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let base = spec.base(&Params::PAPER)?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(plan_header())?;
    for id in 0..spec.total_runs() {
        w.write_record(plan_row(&spec.resolve(&base, id)))?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
    write_atomic(&dir.join("plan.csv"), &bytes)?;
    let meta = serde_json::json!({
        "scenario": spec.scenario,
        "duration": base.scenario.duration,
        "control_period": base.nominal.control_period(),
        "h_max": base.scenario.h_max,
        "direct_wrench": base.scenario.direct_wrench,
        "profile": if spec.realistic { "realistic" } else { "paper" },
        "controller_model": spec.controller_model,
        "success_threshold": spec.success_threshold,
        "nominal": {"m": base.nominal.m, "J": base.nominal.inertia, "l_m": base.nominal.l_m,
                    "l_p": base.nominal.l_p},
        "metrics": spec.metrics,
        "results_header": results_header(spec),
        "total_runs": spec.total_runs(),
    });
    let mut meta = meta;
    if spec.realistic {
        // what the FMU loop needs besides the plan rows to run the realistic loop
        let est = crate::RealisticSetup::new(0).estimator;
        let period = base.nominal.control_period();
        let n_imu = crate::realistic::imu_samples_per_tick(period);
        meta["realistic"] = serde_json::json!({
            "unit_seed_base": base.unit_seed_base(),
            "imu_samples_per_tick": n_imu,
            "ground_limit": crate::realistic::ground_limit(&est),
            "estimator": {
                "lowpass_acc": est.acc_cutoff_hz.unwrap_or(0.0),
                "lowpass_gyro": est.gyro_cutoff_hz.unwrap_or(0.0),
                "lowpass_mag": est.mag_cutoff_hz.unwrap_or(0.0),
                "vertical_omega": est.vertical_omega,
                "ground_time": est.calibration.duration_s,
            },
        });
    }
    write_atomic(
        &dir.join("plan.json"),
        serde_json::to_string_pretty(&meta)?.as_bytes(),
    )
}

/// Runs a campaign into `dir`: `results.csv` streamed row by row (resumable: run ids already
/// there are skipped), `spec.toml` (a rerun with another spec is refused) and `summary.json`
/// (atomic). `stop` (set by Ctrl-C) lets in-flight runs finish and starts no new one.
pub fn run_campaign(
    spec: &Spec,
    spec_text: &str,
    dir: &Path,
    opts: &EngineOptions,
    stop: &AtomicBool,
) -> Result<EngineReport> {
    use rayon::prelude::*;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let spec_path = dir.join("spec.toml");
    match std::fs::read_to_string(&spec_path) {
        Ok(old) if old != spec_text => bail!(
            "{} holds a campaign of another spec ({} differs): choose another --out or remove it",
            dir.display(),
            spec_path.display()
        ),
        Ok(_) => {}
        Err(_) => write_atomic(&spec_path, spec_text.as_bytes())?,
    }
    let results = dir.join("results.csv");
    let header = results_header(spec);
    let total = spec.total_runs();
    let mut done = vec![false; total as usize];
    let mut resumed = 0;
    if results.exists() {
        let mut outside = None;
        let h = scan_results(&results, |r| {
            let id: u64 = r[0].parse().expect("checked by scan_results");
            match done.get_mut(id as usize) {
                Some(d) => {
                    resumed += u64::from(!*d);
                    *d = true;
                }
                None => outside = Some(id),
            }
        })?;
        if h != header {
            bail!(
                "{}: its columns differ from this spec's results: choose another --out",
                results.display()
            );
        }
        if let Some(id) = outside {
            bail!("{}: run id {id} is not in this campaign", results.display());
        }
    }
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&results)
        .with_context(|| format!("cannot open {}", results.display()))?;
    let fresh = file.metadata()?.len() == 0;
    let mut w = csv::Writer::from_writer(file);
    if fresh {
        w.write_record(&header)?;
        w.flush()?;
    }
    let writer = Mutex::new(w);
    let mut pending: Vec<u64> = (0..total).filter(|i| !done[*i as usize]).collect();
    if let Some(m) = opts.max_runs {
        pending.truncate(m.min(MAX_RUNS) as usize);
    }
    let bar = if opts.progress {
        indicatif::ProgressBar::new(total)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} runs ({per_sec}, ETA {eta}) {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(spec.scenario.clone());
    bar.set_position(resumed);
    let base = spec.base(&Params::PAPER)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .context("thread pool")?;
    let completed = AtomicU64::new(0);
    let write_err: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    pool.install(|| {
        pending.par_iter().with_max_len(1).for_each(|id| {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            let plan = spec.resolve(&base, *id);
            let outcome = base.run(&plan);
            let row = result_row(spec, &plan, &outcome);
            let mut w = writer.lock().unwrap_or_else(|e| e.into_inner());
            if let Err(e) = w
                .write_record(&row)
                .and_then(|_| w.flush().map_err(Into::into))
            {
                stop.store(true, Ordering::Relaxed);
                write_err
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(anyhow::Error::new(e).context("cannot append to results.csv"));
                return;
            }
            drop(w);
            completed.fetch_add(1, Ordering::Relaxed);
            bar.inc(1);
        })
    });
    bar.finish_and_clear();
    drop(writer);
    if let Some(e) = write_err.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let summary = summarise_file(spec, &results)?;
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let completed = completed.into_inner();
    Ok(EngineReport {
        resumed,
        completed,
        total,
        interrupted: stop.load(Ordering::Relaxed) && resumed + completed < total,
    })
}
