//! Gain tuning: the complementary filter (eq. 46) replayed over logs for a grid of
//! `(k_p, k_b)`, scored by RMS and peak roll/pitch error against the servo ground truth,
//! then refined by a pattern search in log space around the best grid point. Runs on all
//! cores (rayon): the grid points, and the four trial points of each refinement step, are
//! evaluated in parallel; each evaluation is an allocation-free replay.
//!
//! Bounds: at most [`limits::MAX_GRID`]^2 grid evaluations and [`MAX_REFINE`] refinement
//! evaluations; per-frequency statistics hold at most [`crate::limits::MAX_FREQUENCIES`]
//! entries (the reader's bound on distinct `freq_hz` values). A tuning that cannot score
//! (a replay error, no sample after the warm-up, a non-finite score) is an error, never a
//! gains file with `inf` or `NaN`.

use crate::error::{bad_log, no_score, Result, RigError};
use crate::limits::{self, MAX_REFINE};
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
    /// Samples scored (after the warm-up), over all logs.
    pub samples: usize,
}

impl Score {
    /// The objective: `sqrt((rms_roll^2 + rms_pitch^2) / 2)`.
    pub fn objective(&self) -> f64 {
        ((self.rms_roll.powi(2) + self.rms_pitch.powi(2)) / 2.0).sqrt()
    }
}

/// One log prepared for replays.
pub struct Prepared {
    name: String,
    samples: Vec<ImuSample>,
    truth: Vec<(f64, f64)>,
    freq: Vec<f64>,
    settings: EstimatorConfig,
    recorded: (f64, f64),
}

/// Prepares a log: IMU samples (magnetometer calibrated as during the run), truth, segments.
/// Checks what the scores depend on (the settings; time, truth, IMU and `freq_hz` finite,
/// time increasing), so a log built in code gets the reader's guarantees.
pub fn prepare(log: &Log) -> Result<Prepared> {
    let name = log.path.display().to_string();
    log.settings.validate().map_err(|e| e.within(&name))?;
    if log.rows.is_empty() || log.rows.len() > limits::MAX_ROWS {
        bad_log!(
            "{name}: {} rows: a log needs 1 to {} rows",
            log.rows.len(),
            limits::MAX_ROWS
        );
    }
    let mut prev = f64::NEG_INFINITY;
    let mut freqs: Vec<f64> = Vec::new();
    for (i, r) in log.rows.iter().enumerate() {
        for c in crate::log::REQUIRED_COLUMNS {
            let x = r.get(c);
            if !x.is_finite() {
                bad_log!(
                    "{name}: row {}: column `{c}` = {x} is out of range: must be finite",
                    i + 1
                );
            }
        }
        if r.v[0] <= prev {
            bad_log!(
                "{name}: row {}: time {} does not increase (previous {prev})",
                i + 1,
                r.v[0]
            );
        }
        prev = r.v[0];
        if !freqs.contains(&r.v[1]) {
            if freqs.len() == limits::MAX_FREQUENCIES {
                bad_log!(
                    "{name}: more than {} distinct freq_hz values",
                    limits::MAX_FREQUENCIES
                );
            }
            freqs.push(r.v[1]);
        }
    }
    let cal = log.settings.mag_calibration.as_ref();
    Ok(Prepared {
        name,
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
        recorded: (log.settings.k_p, log.settings.k_b),
    })
}

/// Scores `(k_p, k_b)` over the prepared logs, skipping the first `warmup` seconds of
/// each (bias settling). Errors: a replay error (named by log and sample), or no sample
/// left after the warm-up in any log.
pub fn evaluate(logs: &[Prepared], k_p: f64, k_b: f64, warmup: f64) -> Result<Score> {
    let (mut sr, mut sp, mut pr, mut pp, mut n) = (0.0, 0.0, 0.0f64, 0.0f64, 0usize);
    // at most MAX_FREQUENCIES entries (checked by `prepare`)
    let mut per: Vec<(f64, f64, usize)> = Vec::new();
    for lg in logs {
        let cfg = EstimatorConfig {
            k_p,
            k_b,
            ..lg.settings
        };
        let t0 = lg.samples.first().map_or(0.0, |s| s.t);
        replay_with(&cfg, &lg.samples, |i, e| {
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
            match per.iter_mut().find(|(ff, _, _)| ff.total_cmp(&f).is_eq()) {
                Some(x) => {
                    x.1 += (er * er + ep * ep) / 2.0;
                    x.2 += 1;
                }
                None => per.push((f, (er * er + ep * ep) / 2.0, 1)),
            }
        })
        .map_err(|(i, e)| {
            RigError::Tune(format!(
                "{}: sample {} (t = {} s): replay with k_p = {k_p}, k_b = {k_b} failed: {e}",
                lg.name,
                i + 1,
                lg.samples[i].t
            ))
        })?;
    }
    if n == 0 {
        let span = logs
            .iter()
            .map(|l| l.samples.last().map_or(0.0, |s| s.t) - l.samples.first().map_or(0.0, |s| s.t))
            .fold(0.0, f64::max);
        no_score!("no sample after the warm-up of {warmup} s (the longest log spans {span} s): lower --warmup or record longer");
    }
    let nf = n as f64;
    per.sort_by(|a, b| a.0.total_cmp(&b.0));
    let score = Score {
        k_p,
        k_b,
        rms_roll: (sr / nf).sqrt(),
        rms_pitch: (sp / nf).sqrt(),
        peak_roll: pr,
        peak_pitch: pp,
        per_frequency: per
            .into_iter()
            .map(|(f, s, c)| (f, (s / c.max(1) as f64).sqrt()))
            .collect(),
        samples: n,
    };
    if !(score.objective().is_finite() && pr.is_finite() && pp.is_finite()) {
        no_score!("k_p = {k_p}, k_b = {k_b}: the estimate diverged (non-finite error)");
    }
    Ok(score)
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
/// Checks the grid (finite positive ranges, `2..=MAX_GRID` points per axis) and the
/// warm-up first.
pub fn tune(
    logs: &[Prepared],
    grid: Grid,
    warmup: f64,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Tuning> {
    if logs.is_empty() {
        no_score!("no log to tune on");
    }
    limits::grid("grid", grid.n)?;
    limits::search_range("k_p range", &[grid.k_p.0, grid.k_p.1], limits::K_P.1)?;
    limits::search_range("k_b range", &[grid.k_b.0, grid.k_b.1], limits::K_B.1)?;
    limits::closed("warmup", warmup, limits::WARMUP_S)?;
    let total = grid.n * grid.n; // <= MAX_GRID^2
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
        .collect::<Result<_>>()?;
    let mut best = scores
        .iter()
        .min_by(|a, b| a.objective().total_cmp(&b.objective()))
        .cloned()
        .ok_or_else(|| RigError::Tune("empty grid".into()))?;
    // pattern search in (ln k_p, ln k_b), starting at half a grid step; the four trial
    // points of a step are evaluated in parallel; at most MAX_REFINE evaluations, and the
    // step halves on every non-improving round, so it also ends by the step size
    let mut step = [
        (grid.k_p.1 / grid.k_p.0).ln() / (grid.n - 1) as f64 / 2.0,
        (grid.k_b.1 / grid.k_b.0).ln() / (grid.n - 1) as f64 / 2.0,
    ];
    let mut refine = 0usize;
    while (step[0] > 1e-3 || step[1] > 1e-3) && refine + 4 <= MAX_REFINE {
        let trials: Vec<(f64, f64)> = [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)]
            .iter()
            .map(|&(d, sgn)| {
                let mut p = [best.k_p.ln(), best.k_b.ln()];
                p[d] += sgn * step[d];
                // stay inside the documented gain ranges
                (p[0].exp().min(limits::K_P.1), p[1].exp().min(limits::K_B.1))
            })
            .collect();
        let results: Vec<Score> = trials
            .par_iter()
            .map(|&(kp, kb)| evaluate(logs, kp, kb, warmup))
            .collect::<Result<_>>()?;
        refine += trials.len();
        let cand = results
            .into_iter()
            .min_by(|a, b| a.objective().total_cmp(&b.objective()))
            .expect("four trials");
        if cand.objective() < best.objective() {
            best = cand;
        } else {
            step = [step[0] / 2.0, step[1] / 2.0];
        }
    }
    let (rkp, rkb) = logs[0].recorded;
    let baseline = evaluate(logs, rkp, rkb, warmup)?;
    let mut freqs: Vec<f64> = best.per_frequency.iter().map(|x| x.0).collect();
    freqs.sort_by(f64::total_cmp);
    freqs.dedup_by(|a, b| a.total_cmp(b).is_eq());
    let best_per_frequency = freqs
        .iter()
        .filter_map(|&f| {
            scores
                .iter()
                .filter_map(|s| {
                    s.per_frequency
                        .iter()
                        .find(|x| x.0.total_cmp(&f).is_eq())
                        .map(|x| (s, x.1))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(s, v)| (f, s.k_p, s.k_b, v))
        })
        .collect();
    Ok(Tuning {
        grid: scores,
        grid_spec: grid,
        best,
        baseline,
        best_per_frequency,
        evaluations: total + refine,
    })
}

/// The gains as TOML the drone configuration can use.
/// Refuses to write anything non-finite.
pub fn gains_toml(t: &Tuning, logs: &[String]) -> Result<String> {
    let b = &t.best;
    let mut nums = vec![
        ("k_p", b.k_p),
        ("k_b", b.k_b),
        ("rms_roll", b.rms_roll),
        ("rms_pitch", b.rms_pitch),
        ("peak_roll", b.peak_roll),
        ("peak_pitch", b.peak_pitch),
        ("recorded objective", t.baseline.objective()),
    ];
    for (f, kp, kb, rms) in &t.best_per_frequency {
        nums.extend([
            ("per_frequency freq_hz", *f),
            ("per_frequency k_p", *kp),
            ("per_frequency k_b", *kb),
            ("per_frequency rms", *rms),
        ]);
    }
    if let Some((name, x)) = nums.iter().find(|(_, x)| !x.is_finite()) {
        no_score!("the tuning produced {name} = {x}: no gains file written");
    }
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
    Ok(s)
}
