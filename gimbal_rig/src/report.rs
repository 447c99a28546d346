//! The HTML tuning report: estimate against ground truth per axis and frequency (the
//! layout of the paper's fig. 10), error over time, the RMS heat map over the
//! `(k_p, k_b)` grid, the best gains per frequency, and the run's settings.
//!
//! Everything is validated and computed before the output folder is touched; the files
//! are written into a temporary folder beside it, which is renamed to the output folder
//! on success (or, if the folder exists, each file is renamed into it). A failure leaves
//! no folder and no partial file behind. Replay errors are errors, never blank charts.

use crate::error::{refuse, Result, RigError};
use crate::log::Log;
use crate::svg::{heat_map, line_chart};
use crate::tune::{self, Grid, Tuning};
use controller::estimation::filter::{replay, Estimate};
use controller::so3::Euler;
use std::fmt::Write as _;
use std::path::Path;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Estimated roll and pitch over a log with `(k_p, k_b)`; a replay error names the log
/// and the sample.
/// One estimate of the log's rows: roll, pitch (rad) and the gyro-bias estimate.
type Est = (f64, f64, [f64; 3]);

fn estimates(log: &Log, k_p: f64, k_b: f64) -> Result<Vec<Est>> {
    let s = &log.settings;
    let cfg = s.estimator_config(k_p, k_b);
    let samples: Vec<_> = log
        .rows
        .iter()
        .map(|r| r.sample(s.mag_calibration.as_ref()))
        .collect();
    let mut out = vec![Estimate::default(); samples.len()];
    replay(&cfg, &samples, &mut out).map_err(|(i, e)| {
        RigError::Tune(format!(
            "{}: sample {}: replay with k_p = {k_p}, k_b = {k_b} failed: {e}",
            log.path.display(),
            i + 1
        ))
    })?;
    Ok(out
        .iter()
        .map(|e| {
            let eu = Euler::from_rotation(&e.r_hat);
            (eu.phi, eu.theta, [e.b_hat.x, e.b_hat.y, e.b_hat.z])
        })
        .collect())
}

/// Writes `files` (name, content) into `dir` atomically: a temporary folder beside `dir`
/// renamed to `dir`, or, when `dir` already exists, each file via a temporary file in it.
fn publish(dir: &Path, files: &[(&str, String)]) -> Result<()> {
    if dir.is_dir() {
        for (name, text) in files {
            crate::log::write_atomic(&dir.join(name), text.as_bytes())?;
        }
        return Ok(());
    }
    if dir.exists() {
        refuse!("{} exists and is not a folder", dir.display());
    }
    let parent = dir
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent)
        .map_err(|e| RigError::file(format!("cannot create {}", parent.display()), e))?;
    let base = dir
        .file_name()
        .ok_or_else(|| RigError::Setting(format!("{}: not a folder name", dir.display())))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(base);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = parent.join(tmp_name);
    let res = (|| -> Result<()> {
        std::fs::create_dir(&tmp)
            .map_err(|e| RigError::file(format!("cannot create {}", tmp.display()), e))?;
        for (name, text) in files {
            let p = tmp.join(name);
            std::fs::write(&p, text)
                .map_err(|e| RigError::file(format!("cannot write {}", p.display()), e))?;
        }
        std::fs::rename(&tmp, dir).map_err(|e| {
            RigError::file(
                format!("cannot rename {} to {}", tmp.display(), dir.display()),
                e,
            )
        })
    })();
    if res.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    res
}

/// Writes `DIR/index.html` and `DIR/summary.json` for `log` with the tuned gains
/// `gains` (or the best of a fresh grid when `None`). Returns the tuning used.
pub fn write(
    log: &Log,
    gains: Option<(f64, f64)>,
    dir: &Path,
    grid: Grid,
    warmup: f64,
) -> Result<Tuning> {
    if let Some((kp, kb)) = gains {
        crate::limits::open_closed("gains k_p", kp, crate::limits::K_P)?;
        crate::limits::closed("gains k_b", kb, crate::limits::K_B)?;
    }
    let prepared = vec![tune::prepare(log)?];
    let tuning = tune::tune(&prepared, grid, warmup, &|_, _| {})?;
    let (kp, kb) = gains.unwrap_or((tuning.best.k_p, tuning.best.k_b));
    let tuned = tune::evaluate(&prepared, kp, kb, warmup)?;
    let s = &log.settings;
    let est_rec = estimates(log, s.k_p, s.k_b)?;
    let est_tuned = estimates(log, kp, kb)?;

    let mut h = String::new();
    let _ = write!(h, "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>gimbal_rig report</title><style>body{{font-family:sans-serif;max-width:80em;margin:1.5em auto}}table{{border-collapse:collapse;margin:0.5em 0}}td,th{{border:1px solid #ccc;padding:2px 8px;text-align:left}}h2{{margin-top:1.5em}}</style></head><body>");
    let _ = write!(h, "<h1>Complementary filter tuning report</h1><p>Log <code>{}</code>, {} samples, started {}. Gimbal ground truth is the servos' present positions; the filter is eq. (46) of Vundela &amp; Muralidharan (2024) after TRIAD (eqs. 43-44).</p>", esc(&log.path.display().to_string()), log.rows.len(), esc(&s.started));
    let deg = |x: f64| format!("{:.3}", x.to_degrees());
    let _ = write!(h, "<h2>Result</h2><table><tr><th>gains</th><th>k_p (rad/s)</th><th>k_b</th><th>f_p = k_p/2&pi; (Hz)</th><th>RMS roll (deg)</th><th>RMS pitch (deg)</th><th>peak roll (deg)</th><th>peak pitch (deg)</th></tr>");
    for (name, sc) in [
        ("recorded (live)", &tuning.baseline),
        (
            if gains.is_some() {
                "tuned (from file)"
            } else {
                "tuned (grid + refinement)"
            },
            &tuned,
        ),
    ] {
        let _ = write!(h, "<tr><td>{name}</td><td>{:.4}</td><td>{:.5}</td><td>{:.3}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>", sc.k_p, sc.k_b, sc.k_p / (2.0 * std::f64::consts::PI), deg(sc.rms_roll), deg(sc.rms_pitch), deg(sc.peak_roll), deg(sc.peak_pitch));
    }
    let _ = write!(
        h,
        "</table><p>The first {warmup} s are left out of the scores (bias settling).</p>"
    );

    segment_charts(&mut h, log, &est_rec, &est_tuned);
    error_charts(&mut h, log, &est_tuned);
    grid_section(&mut h, &tuning, (kp, kb));
    let _ = write!(h, "</table><h2>Run settings</h2><table>");
    let settings_toml = toml::to_string(s).unwrap_or_default();
    for line in settings_toml.lines().filter(|l| !l.trim().is_empty()) {
        let _ = write!(h, "<tr><td><code>{}</code></td></tr>", esc(line));
    }
    let _ = write!(h, "</table></body></html>");
    let summary = serde_json::json!({
        "log": log.path.display().to_string(),
        "recorded": tuning.baseline,
        "tuned": tuned,
        "best_per_frequency": tuning.best_per_frequency,
    });
    publish(
        dir,
        &[
            ("index.html", h),
            (
                "summary.json",
                serde_json::to_string_pretty(&summary)
                    .map_err(|e| RigError::file("summary.json", e))?,
            ),
        ],
    )?;
    Ok(tuning)
}

/// The per-frequency charts of the estimate against the ground truth (fig. 10 layout).
fn segment_charts(h: &mut String, log: &Log, est_rec: &[Est], est_tuned: &[Est]) {
    let s = &log.settings;
    let _ = write!(
        *h,
        "<h2>Estimate against ground truth (fig. 10 layout)</h2>"
    );
    // rows grouped by frequency in one pass: at most MAX_FREQUENCIES groups (the reader's
    // and `prepare`'s bound), in order of first appearance
    let mut groups: Vec<(f64, Vec<usize>)> = Vec::new();
    for (i, r) in log.rows.iter().enumerate() {
        let f = r.get("freq_hz");
        match groups.iter_mut().find(|g| g.0.total_cmp(&f).is_eq()) {
            Some(g) => g.1.push(i),
            None => groups.push((f, vec![i])),
        }
    }
    for (f, idx) in groups {
        let f = &f;
        // plot at most the last 5 periods of the segment (a static segment, f = 0: all)
        let t_end = idx.last().map(|&i| log.rows[i].v[0]).unwrap_or(0.0);
        let t_start = idx.first().map(|&i| log.rows[i].v[0]).unwrap_or(0.0);
        let span = if *f > 0.0 { 5.0 / f } else { f64::INFINITY }.min(t_end - t_start);
        let sel: Vec<usize> = idx
            .into_iter()
            .filter(|&i| log.rows[i].v[0] >= t_end - span)
            .collect();
        for (axis, col, k) in [
            ("roll", "roll_true", 0usize),
            ("pitch", "pitch_true", 1usize),
        ] {
            let truth: Vec<(f64, f64)> = sel
                .iter()
                .map(|&i| (log.rows[i].v[0], log.rows[i].get(col).to_degrees()))
                .collect();
            let pick = |e: &[Est]| -> Vec<(f64, f64)> {
                sel.iter()
                    .filter(|&&i| i < e.len())
                    .map(|&i| {
                        (
                            log.rows[i].v[0],
                            if k == 0 { e[i].0 } else { e[i].1 }.to_degrees(),
                        )
                    })
                    .collect()
            };
            let chart = line_chart(
                &format!("{axis} at {f} Hz, +/-{} deg", s.amplitude_deg),
                "t (s)",
                &format!("{axis} (deg)"),
                &[
                    ("ground truth", "#000", truth),
                    ("estimate, recorded gains", "#d62728", pick(est_rec)),
                    ("estimate, tuned gains", "#1f77b4", pick(est_tuned)),
                ],
            );
            h.push_str(&chart);
        }
    }
}

/// The error and gyro-bias charts of the tuned gains.
fn error_charts(h: &mut String, log: &Log, est_tuned: &[Est]) {
    let _ = write!(*h, "<h2>Error over time (tuned gains)</h2>");
    let err = |k: usize| -> Vec<(f64, f64)> {
        log.rows
            .iter()
            .zip(est_tuned)
            .map(|(r, e)| {
                (
                    r.v[0],
                    (if k == 0 {
                        e.0 - r.get("roll_true")
                    } else {
                        e.1 - r.get("pitch_true")
                    })
                    .to_degrees(),
                )
            })
            .collect()
    };
    h.push_str(&line_chart(
        "estimation error",
        "t (s)",
        "error (deg)",
        &[("roll", "#d62728", err(0)), ("pitch", "#1f77b4", err(1))],
    ));
    let bias: Vec<Vec<(f64, f64)>> = (0..3)
        .map(|k| {
            log.rows
                .iter()
                .zip(est_tuned)
                .map(|(r, e)| (r.v[0], e.2[k]))
                .collect()
        })
        .collect();
    h.push_str(&line_chart(
        "gyro-bias estimate (tuned gains)",
        "t (s)",
        "b_hat (rad/s)",
        &[
            ("x", "#d62728", bias[0].clone()),
            ("y", "#2ca02c", bias[1].clone()),
            ("z", "#1f77b4", bias[2].clone()),
        ],
    ));
}

/// The RMS error over the grid and the best gains per frequency.
fn grid_section(h: &mut String, tuning: &Tuning, (kp, kb): (f64, f64)) {
    let deg = |x: f64| format!("{:.3}", x.to_degrees());
    let _ = write!(*h, "<h2>RMS error over the (k_p, k_b) grid</h2>");
    let n = tuning.grid_spec.n;
    let xs: Vec<f64> = (0..n).map(|i| tuning.grid[i].k_p).collect();
    let ys: Vec<f64> = (0..n).map(|j| tuning.grid[j * n].k_b).collect();
    let values: Vec<Vec<f64>> = (0..n)
        .map(|j| (0..n).map(|i| tuning.grid[j * n + i].objective()).collect())
        .collect();
    h.push_str(&heat_map(
        "sqrt((RMS roll^2 + RMS pitch^2)/2), red: tuned",
        "k_p (rad/s)",
        "k_b",
        &xs,
        &ys,
        &values,
        Some((kp, kb)),
    ));

    let _ = write!(*h, "<h2>Best gains per frequency (grid)</h2><table><tr><th>frequency (Hz)</th><th>k_p</th><th>k_b</th><th>f_p (Hz)</th><th>RMS (deg)</th></tr>");
    for (f, p, b, r) in &tuning.best_per_frequency {
        let _ = write!(
            *h,
            "<tr><td>{f}</td><td>{p:.4}</td><td>{b:.5}</td><td>{:.3}</td><td>{}</td></tr>",
            p / (2.0 * std::f64::consts::PI),
            deg(*r)
        );
    }
}
