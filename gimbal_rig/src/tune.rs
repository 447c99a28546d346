//! Gain tuning: the complementary filter (eq. 46) replayed over logs for a grid of
//! `(k_p, k_b)`, scored by RMS and peak roll/pitch error against the servo ground truth,
//! then refined by a pattern search in log space around the best grid point. Runs on all
//! cores (rayon); each evaluation is an allocation-free replay.

use crate::log::Log;
use controller::estimation::filter::{replay_with, EstimatorConfig, ImuSample};
use controller::so3::Euler;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The scores of one `(k_p, k_b)` over a set of logs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    /// Attitude gain.
    pub k_p: f64,
    /// Bias gain.
    pub k_b: f64,
    /// RMS roll error (rad).
    pub rms_roll: f64,
    /// RMS pitch error (rad).
    pub rms_pitch: f64,
    /// Peak roll error (rad).
    pub peak_roll: f64,
    /// Peak pitch error (rad).
    pub peak_pitch: f64,
    /// Per frequency (Hz): combined RMS (rad).
    pub per_frequency: Vec<(f64, f64)>,
}

impl Score {
    /// The objective: `sqrt((rms_roll^2 + rms_pitch^2) / 2)`.
    pub fn objective(&self) -> f64 {
        ((self.rms_roll.powi(2) + self.rms_pitch.powi(2)) / 2.0).sqrt()
    }
}

/// One log prepared for replays.
pub struct Prepared {
    samples: Vec<ImuSample>,
    truth: Vec<(f64, f64)>,
    freq: Vec<f64>,
    settings: EstimatorConfig,
}

/// Prepares a log: IMU samples (magnetometer calibrated as during the run), truth, segments.
pub fn prepare(log: &Log) -> Prepared {
    let cal = log.settings.mag_calibration.as_ref();
    Prepared {
        samples: log.rows.iter().map(|r| r.sample(cal)).collect(),
        truth: log
            .rows
            .iter()
            .map(|r| (r.get("roll_true"), r.get("pitch_true")))
            .collect(),
        freq: log.rows.iter().map(|r| r.get("freq_hz")).collect(),
        settings: log
            .settings
            .estimator_config(log.settings.k_p, log.settings.k_b),
    }
}

/// Scores `(k_p, k_b)` over the prepared logs, skipping the first `warmup` seconds of
/// each (bias settling).
pub fn evaluate(logs: &[Prepared], k_p: f64, k_b: f64, warmup: f64) -> Score {
    let (mut sr, mut sp, mut pr, mut pp, mut n) = (0.0, 0.0, 0.0f64, 0.0f64, 0usize);
    let mut per: Vec<(f64, f64, usize)> = Vec::new();
    for lg in logs {
        let cfg = EstimatorConfig {
            k_p,
            k_b,
            ..lg.settings
        };
        let t0 = lg.samples.first().map_or(0.0, |s| s.t);
        let res = replay_with(&cfg, &lg.samples, |i, e| {
            if lg.samples[i].t - t0 < warmup {
                return;
            }
            let eu = Euler::from_rotation(&e.r_hat);
            let (er, ep) = (eu.phi - lg.truth[i].0, eu.theta - lg.truth[i].1);
            sr += er * er;
            sp += ep * ep;
            pr = pr.max(er.abs());
            pp = pp.max(ep.abs());
            n += 1;
            let f = lg.freq[i];
            match per.iter_mut().find(|(ff, _, _)| *ff == f) {
                Some(x) => {
                    x.1 += (er * er + ep * ep) / 2.0;
                    x.2 += 1;
                }
                None => per.push((f, (er * er + ep * ep) / 2.0, 1)),
            }
        });
        if res.is_err() {
            // a gain that cannot run (should not happen for positive gains): worst score
            return Score {
                k_p,
                k_b,
                rms_roll: f64::INFINITY,
                rms_pitch: f64::INFINITY,
                peak_roll: f64::INFINITY,
                peak_pitch: f64::INFINITY,
                per_frequency: vec![],
            };
        }
    }
    let n = n.max(1) as f64;
    per.sort_by(|a, b| a.0.total_cmp(&b.0));
    Score {
        k_p,
        k_b,
        rms_roll: (sr / n).sqrt(),
        rms_pitch: (sp / n).sqrt(),
        peak_roll: pr,
        peak_pitch: pp,
        per_frequency: per
            .into_iter()
            .map(|(f, s, c)| (f, (s / c.max(1) as f64).sqrt()))
            .collect(),
    }
}

/// The search space.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Grid {
    /// `k_p` range (log-spaced), rad/s.
    pub k_p: (f64, f64),
    /// `k_b` range (log-spaced).
    pub k_b: (f64, f64),
    /// Points per axis.
    pub n: usize,
}

impl Default for Grid {
    fn default() -> Self {
        Self {
            k_p: (0.3, 30.0),
            k_b: (0.002, 2.0),
            n: 25,
        }
    }
}

fn logspace(lo: f64, hi: f64, n: usize, i: usize) -> f64 {
    if n <= 1 {
        return lo;
    }
    (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp()
}

/// The full result of a tuning.
#[derive(Clone, Debug, Serialize)]
pub struct Tuning {
    /// Every grid point, row-major over (k_b index, k_p index).
    pub grid: Vec<Score>,
    /// The grid used.
    pub grid_spec: Grid,
    /// The best point after refinement.
    pub best: Score,
    /// The gains the logs were recorded with, scored the same way.
    pub baseline: Score,
    /// Best grid gains per frequency: (Hz, k_p, k_b, RMS rad).
    pub best_per_frequency: Vec<(f64, f64, f64, f64)>,
    /// Evaluations made.
    pub evaluations: usize,
}

/// Grid search, then refinement. `progress(done, total)` is called from the workers.
pub fn tune(
    logs: &[Prepared],
    grid: Grid,
    warmup: f64,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Tuning {
    let total = grid.n * grid.n;
    let done = AtomicUsize::new(0);
    let points: Vec<(f64, f64)> = (0..grid.n)
        .flat_map(|j| {
            (0..grid.n).map(move |i| {
                (
                    logspace(grid.k_p.0, grid.k_p.1, grid.n, i),
                    logspace(grid.k_b.0, grid.k_b.1, grid.n, j),
                )
            })
        })
        .collect();
    let scores: Vec<Score> = points
        .par_iter()
        .map(|&(kp, kb)| {
            let s = evaluate(logs, kp, kb, warmup);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            s
        })
        .collect();
    let mut best = scores
        .iter()
        .min_by(|a, b| a.objective().total_cmp(&b.objective()))
        .cloned()
        .expect("non-empty grid");
    // pattern search in (ln k_p, ln k_b), starting at half a grid step
    let mut step = [
        (grid.k_p.1 / grid.k_p.0).ln() / (grid.n.max(2) - 1) as f64 / 2.0,
        (grid.k_b.1 / grid.k_b.0).ln() / (grid.n.max(2) - 1) as f64 / 2.0,
    ];
    let mut evals = total;
    while (step[0] > 1e-3 || step[1] > 1e-3) && evals < total + 200 {
        let mut improved = false;
        for (d, sgn) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)] {
            let mut p = [best.k_p.ln(), best.k_b.ln()];
            p[d] += sgn * step[d];
            let s = evaluate(logs, p[0].exp(), p[1].exp(), warmup);
            evals += 1;
            if s.objective() < best.objective() {
                best = s;
                improved = true;
            }
        }
        if !improved {
            step = [step[0] / 2.0, step[1] / 2.0];
        }
    }
    let baseline = evaluate(logs, logs[0].settings.k_p, logs[0].settings.k_b, warmup);
    let mut freqs: Vec<f64> = best.per_frequency.iter().map(|x| x.0).collect();
    freqs.dedup();
    let best_per_frequency = freqs
        .iter()
        .map(|&f| {
            let (s, v) = scores
                .iter()
                .filter_map(|s| s.per_frequency.iter().find(|x| x.0 == f).map(|x| (s, x.1)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("scores");
            (f, s.k_p, s.k_b, v)
        })
        .collect();
    Tuning {
        grid: scores,
        grid_spec: grid,
        best,
        baseline,
        best_per_frequency,
        evaluations: evals,
    }
}

/// The gains as TOML the drone configuration can use.
pub fn gains_toml(t: &Tuning, logs: &[String]) -> String {
    let b = &t.best;
    let mut s = String::new();
    s.push_str(&format!("# gimbal_rig tune on {}\n", logs.join(", ")));
    s.push_str(&format!(
        "# objective sqrt((rms_roll^2 + rms_pitch^2)/2): tuned {:.4} deg, recorded gains {:.4} deg\n",
        b.objective().to_degrees(),
        t.baseline.objective().to_degrees()
    ));
    s.push_str(&format!("k_p = {}\nk_b = {}\n", b.k_p, b.k_b));
    s.push_str(&format!(
        "# equivalent cut-off f_p = k_p / (2 pi), the paper's convention\nf_p_hz = {}\n",
        b.k_p / (2.0 * std::f64::consts::PI)
    ));
    s.push_str(&format!(
        "rms_roll_deg = {}\nrms_pitch_deg = {}\npeak_roll_deg = {}\npeak_pitch_deg = {}\n",
        b.rms_roll.to_degrees(),
        b.rms_pitch.to_degrees(),
        b.peak_roll.to_degrees(),
        b.peak_pitch.to_degrees()
    ));
    s.push_str("\n[[per_frequency]]\n");
    let mut first = true;
    for (f, kp, kb, rms) in &t.best_per_frequency {
        if !first {
            s.push_str("\n[[per_frequency]]\n");
        }
        first = false;
        s.push_str(&format!(
            "freq_hz = {f}\nk_p = {kp}\nk_b = {kb}\nrms_deg = {}\n",
            rms.to_degrees()
        ));
    }
    s
}
