//! The plan and results files: their columns, rows and the summary.

use super::*;
use crate::error::{refuse, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// Columns of the plan: run id, grid point, draw, then [`COLUMNS`].
pub fn plan_header() -> Vec<String> {
    let mut h: Vec<String> = ["run_id", "grid_point", "draw"].map(String::from).to_vec();
    h.extend(COLUMNS.map(String::from));
    h
}

/// The results' last column: the [`Spec::sha256`] of the spec that wrote the row.
pub const SPEC_COLUMN: &str = "spec_sha256";

/// Columns of the results: the plan's, then the spec's metrics, `error` and [`SPEC_COLUMN`].
pub fn results_header(spec: &Spec) -> Vec<String> {
    let mut h = plan_header();
    h.extend(spec.metrics.iter().cloned());
    h.push("error".into());
    h.push(SPEC_COLUMN.into());
    h
}

/// `x` in shortest round-trip form, written as Python's `repr` writes it (the Dask
/// engine's): fixed notation with at least one decimal for `1e-4 <= |x| < 1e16` (`0.0`,
/// `12.5`), otherwise `d.ddde-XX` (`3.8e-17`, `1e+16`); `NaN`, `inf`, `-inf`. Both engines
/// write one value as one text, so two results files compare with `cmp`.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    let a = x.abs();
    if a == 0.0 || (1e-4..1e16).contains(&a) {
        let s = format!("{x}");
        return if s.contains('.') { s } else { s + ".0" };
    }
    let s = format!("{x:e}");
    let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
    let e: i32 = e.parse().unwrap_or(0);
    format!(
        "{m}e{}{:02}",
        if e < 0 { '-' } else { '+' },
        e.unsigned_abs()
    )
}

/// A plan row (floats in shortest round-trip form, [`num`]).
pub fn plan_row(p: &RunPlan) -> Vec<String> {
    let mut r = vec![
        p.id.to_string(),
        p.grid_point.to_string(),
        p.draw.to_string(),
    ];
    r.extend(p.values.iter().map(|x| num(*x)));
    r
}

/// A results row for `p` and its outcome.
pub fn result_row(spec: &Spec, p: &RunPlan, o: &Outcome) -> Vec<String> {
    let mut r = plan_row(p);
    for name in &spec.metrics {
        if name == "success" {
            r.push(o.success.to_string());
        } else {
            r.push(num(o.metrics.get(name)));
        }
    }
    r.push(o.error.replace(['\n', '\r'], " "));
    r.push(spec.sha256.clone());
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
pub fn ranges() -> Vec<controller::field::Field> {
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
    fault_col: Option<usize>,
    /// Failed runs by reason: an error, the motors stopped or a law fault, or the attitude
    /// not converged (or a metric not finite); and the errors by their first words.
    failures: [u64; 3],
    error_kinds: BTreeMap<String, u64>,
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
            fault_col: col("fault_fraction"),
            failures: [0; 3],
            error_kinds: BTreeMap::new(),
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
        if !ok {
            let faulted = num(self.fault_col).is_some_and(|f| f > 0.0);
            let reason = if has_err {
                let msg = self.err.map_or("", get);
                // the message up to its first number or colon: runs of one cause group
                let kind: String = msg
                    .split(|c: char| c == ':' || c == '=' || c.is_ascii_digit())
                    .next()
                    .unwrap_or("")
                    .trim()
                    .chars()
                    .take(60)
                    .collect();
                *self.error_kinds.entry(kind).or_default() += 1;
                0
            } else if faulted {
                1
            } else {
                2
            };
            self.failures[reason] += 1;
        }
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
            "failures": {
                "error": self.failures[0],
                "faults_or_motors_stopped": self.failures[1],
                "not_converged": self.failures[2],
                "errors_by_kind": self.error_kinds,
            },
            "units": METRICS.iter().zip(METRIC_UNITS).map(|(m, (u, what))| {
                (m.to_string(), json!({"unit": u, "meaning": what}))
            }).collect::<serde_json::Map<_, _>>(),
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
        refuse!(
            "{}: its columns differ from this spec's results",
            path.display()
        );
    }
    Ok(s.finish())
}

#[cfg(test)]
mod tests {
    use super::num;

    /// The texts Python 3's `repr` gives (the Dask engine's `fmt`).
    #[test]
    fn numbers_are_written_as_python_writes_them() {
        for (x, text) in [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (4.7, "4.7"),
            (-123.456, "-123.456"),
            (0.0001, "0.0001"),
            (1e-5, "1e-05"),
            (3.8e-17, "3.8e-17"),
            (-2.5e-300, "-2.5e-300"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e+16"),
            (1.7976931348623157e308, "1.7976931348623157e+308"),
            (5e-324, "5e-324"),
            (0.1 + 0.2, "0.30000000000000004"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(num(x), text, "{x:e}");
            if x.is_finite() {
                assert_eq!(num(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
            }
        }
    }
}
