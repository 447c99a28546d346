//! `bicopter-estimate`: the attitude estimator of the control crate on CSV files. It runs
//! TRIAD, a filter replay and a replay benchmark, so that other tools (the Python
//! cross-checks, the numpy baseline) can drive the Rust code.
#![forbid(unsafe_code)]

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use controller::estimation::filter::{
    replay, Discretisation, Estimate, EstimatorConfig, FilterGains, ImuSample,
};
use controller::estimation::triad;
use controller::so3::{Euler, Vec3};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Attitude estimation (TRIAD + passive complementary filter, eqs. 43-46) on CSV files.
#[derive(Parser, Debug)]
#[command(version)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// TRIAD on each row: reads acc_x..z, mag_x..z; writes R[i,j] (row-major), or an
    /// `error` column naming why a row has no estimate.
    Triad {
        /// Input CSV with columns acc_x, acc_y, acc_z, mag_x, mag_y, mag_z.
        input: PathBuf,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
    },
    /// Runs the filter over a log: reads t, acc_x..z, gyro_x..z, mag_x..z; writes t,
    /// R_hat[i,j], bias_x..z, roll_est, pitch_est, yaw_est.
    Replay {
        /// Input CSV.
        input: PathBuf,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        cfg: FilterArgs,
    },
    /// Times the replay in-process (parsing excluded): prints samples and seconds per replay.
    BenchReplay {
        /// Input CSV (as for `replay`).
        input: PathBuf,
        /// Replays to time; the median is reported.
        #[arg(long, default_value_t = 21)]
        repeat: usize,
        #[command(flatten)]
        cfg: FilterArgs,
    },
}

#[derive(clap::Args, Debug)]
struct FilterArgs {
    /// Attitude gain k_p (rad/s); paper: 1.6 pi.
    #[arg(long, default_value_t = FilterGains::PAPER.k_p)]
    kp: f64,
    /// Bias gain k_b; paper: 0.05.
    #[arg(long, default_value_t = 0.05)]
    kb: f64,
    /// No low-pass filtering of the raw vectors.
    #[arg(long)]
    no_lowpass: bool,
    /// Propagate with the gyro, then correct (instead of eq. 46 as written).
    #[arg(long)]
    predict_correct: bool,
}

impl FilterArgs {
    fn config(&self) -> Result<EstimatorConfig> {
        if !(self.kp.is_finite() && self.kp > 0.0) {
            bail!("--kp must be positive, got {}", self.kp);
        }
        if !(self.kb.is_finite() && self.kb >= 0.0) {
            bail!("--kb must be non-negative, got {}", self.kb);
        }
        let mut c = EstimatorConfig {
            k_p: self.kp,
            k_b: self.kb,
            ..EstimatorConfig::default()
        };
        if self.no_lowpass {
            c.acc_cutoff_hz = None;
            c.gyro_cutoff_hz = None;
            c.mag_cutoff_hz = None;
        }
        if self.predict_correct {
            c.discretisation = Discretisation::PredictCorrect;
        }
        Ok(c)
    }
}

/// Reads the named columns of a CSV as floats, naming file and line on errors.
fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>> {
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_path(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let header = r
        .headers()
        .with_context(|| format!("{}: no header row", path.display()))?
        .clone();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| {
            header
                .iter()
                .position(|h| h == *n)
                .with_context(|| format!("{}: missing column `{n}`", path.display()))
        })
        .collect::<Result<_>>()?;
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.with_context(|| format!("{}: malformed CSV", path.display()))?;
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        let row = idx
            .iter()
            .zip(names)
            .map(|(&i, n)| {
                let f = rec
                    .get(i)
                    .with_context(|| format!("{}:{line}: missing field `{n}`", path.display()))?;
                f.trim().parse::<f64>().with_context(|| {
                    format!(
                        "{}:{line}: column `{n}`: not a number: {f:?}",
                        path.display()
                    )
                })
            })
            .collect::<Result<Vec<f64>>>()?;
        rows.push(row);
    }
    Ok(rows)
}

fn read_samples(path: &Path) -> Result<Vec<ImuSample>> {
    let cols = [
        "t", "acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z", "mag_x", "mag_y", "mag_z",
    ];
    Ok(read_columns(path, &cols)?
        .into_iter()
        .map(|r| ImuSample {
            t: r[0],
            acc: Vec3::new(r[1], r[2], r[3]),
            gyro: Vec3::new(r[4], r[5], r[6]),
            mag: Vec3::new(r[7], r[8], r[9]),
        })
        .collect())
}

fn rotation_header() -> Vec<String> {
    let mut h = Vec::new();
    for i in 1..=3 {
        for j in 1..=3 {
            h.push(format!("R[{i},{j}]"));
        }
    }
    h
}

fn run_replay(
    cfg: &EstimatorConfig,
    samples: &[ImuSample],
    out: &mut [Estimate],
    path: &Path,
) -> Result<()> {
    replay(cfg, samples, out)
        .map_err(|(i, e)| anyhow::anyhow!("{}: data row {}: {e}", path.display(), i + 1))?;
    Ok(())
}

fn main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Triad { input, out } => {
            let rows = read_columns(
                &input,
                &["acc_x", "acc_y", "acc_z", "mag_x", "mag_y", "mag_z"],
            )?;
            let mut w = csv::Writer::from_path(&out)
                .with_context(|| format!("cannot write {}", out.display()))?;
            let mut h = rotation_header();
            h.push("error".into());
            w.write_record(&h)?;
            for r in rows {
                match triad(&Vec3::new(r[0], r[1], r[2]), &Vec3::new(r[3], r[4], r[5])) {
                    Ok(m) => {
                        let mut rec: Vec<String> =
                            (0..9).map(|k| m[(k / 3, k % 3)].to_string()).collect();
                        rec.push(String::new());
                        w.write_record(&rec)?;
                    }
                    Err(e) => {
                        let mut rec = vec![String::new(); 9];
                        rec.push(e.to_string());
                        w.write_record(&rec)?;
                    }
                }
            }
            w.flush()?;
        }
        Cmd::Replay { input, out, cfg } => {
            let cfg = cfg.config()?;
            let samples = read_samples(&input)?;
            let mut est = vec![Estimate::default(); samples.len()];
            run_replay(&cfg, &samples, &mut est, &input)?;
            let mut w = csv::Writer::from_path(&out)
                .with_context(|| format!("cannot write {}", out.display()))?;
            let mut h = vec!["t".to_string()];
            h.extend(
                rotation_header()
                    .into_iter()
                    .map(|s| s.replace('R', "R_hat")),
            );
            h.extend(
                [
                    "bias_x",
                    "bias_y",
                    "bias_z",
                    "roll_est",
                    "pitch_est",
                    "yaw_est",
                ]
                .map(String::from),
            );
            w.write_record(&h)?;
            for e in &est {
                let eu = Euler::from_rotation(&e.r_hat);
                let mut v = vec![e.t];
                v.extend((0..9).map(|k| e.r_hat[(k / 3, k % 3)]));
                v.extend(e.b_hat.iter());
                v.extend([eu.phi, eu.theta, eu.psi]);
                w.write_record(v.iter().map(|x| x.to_string()))?;
            }
            w.flush()?;
        }
        Cmd::BenchReplay { input, repeat, cfg } => {
            let cfg = cfg.config()?;
            let samples = read_samples(&input)?;
            let mut est = vec![Estimate::default(); samples.len()];
            let mut times = Vec::with_capacity(repeat.max(1));
            for _ in 0..repeat.max(1) {
                let t0 = Instant::now();
                run_replay(&cfg, &samples, &mut est, &input)?;
                times.push(t0.elapsed().as_secs_f64());
                std::hint::black_box(&est);
            }
            times.sort_by(f64::total_cmp);
            println!(
                "{{\"samples\": {}, \"seconds_per_replay\": {:e}, \"repeat\": {}}}",
                samples.len(),
                times[times.len() / 2],
                times.len()
            );
        }
    }
    Ok(())
}
