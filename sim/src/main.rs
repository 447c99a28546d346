//! `bicopter-sim`: runs the paper's closed-loop scenarios natively and writes a CSV per run.
#![forbid(unsafe_code)]

use anyhow::{bail, Context, Result};
use clap::{Parser, ValueEnum};
use controller::control::AttitudeLaw;
use controller::flat::PositionReference;
use controller::flight::Mission;
use controller::params::Params;
use controller::reference::{PaperTrajectory, Trajectory};
use controller::so3::Euler;
use indicatif::{ProgressBar, ProgressStyle};
use sim::{law_name, run_to_csv, RealisticSetup, Scenario, Summary, SCENARIOS};
use std::path::PathBuf;

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum Law {
    /// The paper's geometric law, eq. (27).
    Geometric,
    /// The LMI baseline, eq. (42).
    Lmi,
}

const AFTER_HELP: &str = "\
SCENARIOS:
  track                fig. 4: attitude tracking of eq. (36) and altitude 0 -> 0.6 m, 60 s
  stabilise-geometric  figs. 5-7: geometric law from (pi/6, -pi/6, pi/6) to level, 15 s
  stabilise-lmi        figs. 5-7: LMI law from (pi/6, -pi/6, pi/6) to level, 15 s
  hover-drift          figs. 11-12: take-off to 0.6 m holding R_d = I from a 2 deg tilt; XY drifts
  almost-global        Proposition 2: 170 deg initial attitude error, torque applied directly
  position-hold        position control (docs/position-control.md): take off from a 2 deg tilt
                       and hold (0, 0, 0.6) m for 120 s
  position-step        position control: a 1 m step in x at t = 2 s from a hover at 0.6 m, 10 s
  figure-eight         position control: the 2 m x 1 m figure-eight, period 10 s (or
                       --eight-period), at 0.6 m, 40 s
  waypoints FILE       position control on a mission file, the flight binary's format
                       (docs/position-flight.md: take-off, hold, [[waypoint]]s, landing or a
                       figure-eight, relative to the take-off point), from the ground at the
                       origin; e.g. drone/missions/square.toml
  all                  every scenario above but waypoints
  campaign SPEC        a Monte Carlo campaign / gain sweep from a TOML spec (docs/campaigns.md);
                       `bicopter-sim campaign --help` for its options
  parameters           prints every parameter set's table (name, default, range, unit, meaning)
                       as markdown: docs/parameters.md

Each run writes OUT_DIR/<scenario>.csv (SI units, radians; columns t, x..z, v_*, R[i,j], Omega[i],
phi/theta/psi and their desired values, e_R, e_Omega, Psi, att_err, tau, F_z, f_l, f_r, beta_l,
beta_r, P_l, P_r, saturated, faults) and OUT_DIR/summary.json. The plant integrates with RKMK4 at
steps <= --h-max; the controller runs at --rate Hz with sample-and-hold in between.

EXAMPLES:
  bicopter-sim all --out-dir out/sim
  bicopter-sim track --phase-continuous --duration 30
  bicopter-sim stabilise-geometric --initial-euler-deg 45,-20,90 --controller lmi
  bicopter-sim hover-drift --profile realistic --seed 3 --duration 30
  bicopter-sim figure-eight --out-dir out/position
  bicopter-sim position-hold --profile realistic --duration 60 --seed 4
  bicopter-sim figure-eight --profile realistic --position-source mocap
  bicopter-sim position-hold --profile realistic --source-lost-at 20
  bicopter-sim waypoints drone/missions/square.toml
  bicopter-sim waypoints drone/missions/square.toml --profile realistic";

/// Native closed-loop simulation of the tilt-rotor bicopter (Vundela & Muralidharan 2024).
#[derive(Parser, Debug)]
#[command(version, after_help = AFTER_HELP)]
struct Cli {
    /// Scenario to run (see below), or `all`.
    scenario: String,
    /// The waypoint file of the `waypoints` scenario.
    file: Option<PathBuf>,
    /// Directory for the CSV logs and summary.json.
    #[arg(long, default_value = "out/sim")]
    out_dir: PathBuf,
    /// Attitude law (overrides the scenario's).
    #[arg(long, value_enum)]
    controller: Option<Law>,
    /// Simulated time in seconds (overrides the scenario's).
    #[arg(long)]
    duration: Option<f64>,
    /// Largest plant integration step in seconds.
    #[arg(long, default_value_t = 1e-3)]
    h_max: f64,
    /// Control-loop rate in Hz (overrides the parameter file; paper: 50).
    #[arg(long)]
    rate: Option<f64>,
    /// Parameter file (TOML or JSON, paper names: m, J, k_R, ...); defaults are the paper's.
    #[arg(long)]
    params: Option<PathBuf>,
    /// Use the phase-continuous variant of eq. (36), sin(omega (t - t_segment)).
    #[arg(long)]
    phase_continuous: bool,
    /// Desired altitude in metres (overrides the scenario's).
    #[arg(long)]
    z_d: Option<f64>,
    /// Initial roll,pitch,yaw in degrees (overrides the scenario's).
    #[arg(long, value_name = "PHI,THETA,PSI", allow_hyphen_values = true)]
    initial_euler_deg: Option<String>,
    /// Apply the requested wrench directly, bypassing allocation and actuator limits.
    #[arg(long)]
    direct_wrench: bool,
    /// Servo slew-rate limit in deg/s (0: none).
    #[arg(long, default_value_t = 0.0)]
    servo_rate_deg: f64,
    /// Motor thrust lag time constant in seconds (0: none).
    #[arg(long, default_value_t = 0.0)]
    motor_tau: f64,
    /// Vehicle profile: `paper` (the ideal model, the true state fed back) or `realistic`
    /// (docs/realistic-profile.md: a unit drawn from --seed with LSM9DS1 errors, latency,
    /// rotor drag, motor lag, AX-12A servos; the flight binary's estimator with its pre-arm
    /// calibration on the ground feeds the law). Realistic runs need a scenario that starts
    /// on the ground (track, hover-drift); the reference starts once the estimator is ready.
    #[arg(long, value_enum, default_value = "paper")]
    profile: Profile,
    /// Seed of the realistic unit and its noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Position source of a realistic position-control run: `flow` (optical flow + range
    /// module) or `mocap` (motion capture); see docs/position-control.md.
    #[arg(long, value_enum, default_value = "flow")]
    position_source: Source,
    /// Cut the position source this many seconds into the reference (realistic position
    /// runs): the failsafe lands the vehicle.
    #[arg(long, value_name = "SECONDS")]
    source_lost_at: Option<f64>,
    /// Realistic position runs: do not feed the profile's rotor drag forward (P10b);
    /// the law then meets it as an unknown disturbance.
    #[arg(long)]
    no_drag_ff: bool,
    /// Realistic position runs: do not tell the attitude estimator the commanded linear
    /// acceleration (it then reads the thrust axis as vertical while accelerating).
    #[arg(long)]
    no_acc_compensation: bool,
    /// Period of the `figure-eight` scenario in seconds, with a speed ramp of one period
    /// (default 10; the controller FMU's `eight_period`). A period whose peak acceleration
    /// needs more tilt than the position law allows is refused (with the default 25 deg
    /// limit, periods under about 4.9 s). The run's duration stays 40 s unless --duration.
    #[arg(long, value_name = "SECONDS")]
    eight_period: Option<f64>,
    /// Position scenarios: fly setpoints as given (a step as a step), without the shaping
    /// that turns a jump of the position or heading setpoint into a segment smooth to snap
    /// within the vehicle's limits (docs/position-control.md P17), for comparison.
    #[arg(long)]
    raw_setpoints: bool,
    /// Realistic profile: a steady wind of SPEED m/s blowing toward DIRECTION_DEG (heading,
    /// from +x toward +y; default 0), acting through the unit's rotor drag.
    #[arg(long, value_name = "SPEED[,DIRECTION_DEG]")]
    wind: Option<String>,
    /// Realistic profile: Dryden turbulence (MIL-F-8785C, low altitude) on top of the wind:
    /// none, light (W20 = 15 kt), moderate (30 kt) or severe (45 kt).
    #[arg(long, default_value = "none", value_parser = ["none", "light", "moderate", "severe"])]
    turbulence: String,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum Source {
    /// Optical flow + range module.
    Flow,
    /// Motion capture.
    Mocap,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum Profile {
    /// The paper's ideal vehicle.
    Paper,
    /// The realistic vehicle with the estimator in the loop.
    Realistic,
}

fn parse_euler_deg(s: &str) -> Result<Euler> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| {
            format!("--initial-euler-deg `{s}`: expected three numbers, e.g. 30,-30,30")
        })?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        bail!("--initial-euler-deg `{s}`: expected three finite numbers, e.g. 30,-30,30");
    }
    Ok(Euler::new(
        v[0].to_radians(),
        v[1].to_radians(),
        v[2].to_radians(),
    ))
}

fn configure(cli: &Cli, name: &str) -> Result<Scenario> {
    let mut s = match (name, &cli.file) {
        ("waypoints", Some(f)) => Scenario::waypoints(f)?,
        (_, Some(f)) => bail!(
            "unexpected argument {}: only the `waypoints` scenario takes a file",
            f.display()
        ),
        _ => Scenario::preset(name)?,
    };
    if s.position.is_some() && (cli.z_d.is_some() || cli.phase_continuous) {
        bail!("--z-d and --phase-continuous apply to the attitude scenarios, not to `{name}` (position control)");
    }
    if let Some(law) = cli.controller {
        s.law = match law {
            Law::Geometric => AttitudeLaw::Geometric,
            Law::Lmi => AttitudeLaw::Lmi,
        };
    }
    if let Some(d) = cli.duration {
        s.duration = d;
    }
    s.h_max = cli.h_max;
    if let Some(e) = &cli.initial_euler_deg {
        s.initial.r = parse_euler_deg(e)?.to_rotation();
    }
    s.direct_wrench |= cli.direct_wrench;
    for (name, v, hi) in [
        ("--servo-rate-deg", cli.servo_rate_deg, 5000.0),
        ("--motor-tau", cli.motor_tau, 1.0),
    ] {
        if !(v.is_finite() && (0.0..=hi).contains(&v)) {
            bail!("{name} {v}: must be finite and in [0, {hi}]");
        }
    }
    s.actuator_model.servo_rate_max = cli.servo_rate_deg.to_radians();
    s.actuator_model.motor_tau = cli.motor_tau;
    if let Some(period) = cli.eight_period {
        if name != "figure-eight" {
            bail!("--eight-period applies to the `figure-eight` scenario only, not to `{name}`");
        }
        let (lo, hi) = controller::flat::PERIOD_RANGE;
        if !(period.is_finite() && (lo..=hi).contains(&period)) {
            bail!("--eight-period {period}: must be finite and in [{lo}, {hi:e}] s");
        }
        let center = s.initial.xi;
        let m = s
            .position
            .as_mut()
            .expect("figure-eight is a position scenario");
        m.mission =
            Mission::from_reference(PositionReference::figure_eight_with_period(center, period));
    }
    if cli.raw_setpoints {
        match s.position.as_mut() {
            Some(m) => m.shaping.enabled = false,
            None if cli.scenario == "all" => {}
            None => bail!("--raw-setpoints applies to the position scenarios, not to `{name}`"),
        }
    }
    if cli.profile == Profile::Realistic {
        let mut r = RealisticSetup::new(cli.seed);
        r.position.source = match cli.position_source {
            Source::Flow => sim::PositionSource::Flow,
            Source::Mocap => sim::PositionSource::Mocap,
        };
        r.position.source_lost_at = cli.source_lost_at;
        r.position.acc_compensation = !cli.no_acc_compensation;
        r.wind =
            vehicle::wind::WindConfig::parse(cli.wind.as_deref().unwrap_or("0"), &cli.turbulence)
                .map_err(|e| anyhow::anyhow!("--wind / --turbulence: {e}"))?;
        s = s.on_realistic(r, !cli.no_drag_ff);
    } else if cli.wind.is_some() || cli.turbulence != "none" {
        bail!("--wind and --turbulence need --profile realistic: the wind acts through the realistic unit's rotor drag, which the paper's vehicle does not have");
    } else if cli.source_lost_at.is_some() {
        bail!("--source-lost-at needs --profile realistic and a position scenario");
    }
    if cli.phase_continuous || cli.z_d.is_some() {
        s.trajectory = match s.trajectory {
            Trajectory::Paper(p) => Trajectory::Paper(PaperTrajectory {
                phase_continuous: cli.phase_continuous,
                z_d: cli.z_d.unwrap_or(p.z_d),
                ..p
            }),
            Trajectory::Hover { z_d, psi_d } => Trajectory::Hover {
                z_d: cli.z_d.unwrap_or(z_d),
                psi_d,
            },
            Trajectory::Step { t_step, euler, z_d } => Trajectory::Step {
                t_step,
                euler,
                z_d: cli.z_d.unwrap_or(z_d),
            },
        };
        if cli.phase_continuous && !matches!(s.trajectory, Trajectory::Paper(_)) {
            bail!("--phase-continuous applies to the `track` scenario only");
        }
    }
    Ok(s)
}

fn print_summary(s: &Summary) {
    let settle = s
        .settle_time_1mrad
        .map(|t| format!("{t:.2} s"))
        .unwrap_or_else(|| "not settled".into());
    println!(
        "{:<20} {:<9} final att. err {:>9.2e} rad | settle(<1 mrad) {:>11} | RMS att. err {:>8.2e} rad | \
         z - z_d {:>9.2e} m | XY drift {:>7.3} m | saturated {:>4} | faults {}",
        s.scenario,
        s.law,
        s.final_attitude_error,
        settle,
        s.rms_attitude_error,
        s.final_altitude_error,
        s.final_xy_drift,
        s.saturated_samples,
        s.fault_samples
    );
}

/// `bicopter-sim campaign`: a Monte Carlo campaign or gain sweep (docs/campaigns.md).
#[derive(Parser, Debug)]
#[command(
    name = "bicopter-sim campaign",
    after_help = "Writes OUT/results.csv (one row per run: run_id, grid_point, draw, the resolved \
parameters, the metrics, error; appended and flushed row by row, so a rerun resumes), \
OUT/spec.toml and OUT/summary.json. Ctrl-C lets the runs in flight finish and keeps every row.\n\n\
EXAMPLES:\n  bicopter-sim campaign campaigns/robustness.toml --out out/campaign/robustness\n  \
bicopter-sim campaign campaigns/gains.toml --out out/campaign/gains --threads 2\n  \
bicopter-sim campaign campaigns/robustness.toml --plan-only --out out/plan"
)]
struct CampaignCli {
    /// The campaign spec (TOML).
    spec: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out/campaign")]
    out: PathBuf,
    /// Worker threads (0: every core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Stop after this many new runs (rerun to resume).
    #[arg(long)]
    max_runs: Option<u64>,
    /// Only validate the spec and write OUT/plan.csv + OUT/plan.json (the resolved parameters
    /// of every run, as the distributed engine scripts/campaign.py reads them).
    #[arg(long)]
    plan_only: bool,
    /// Only (re)write OUT/summary.json from OUT/results.csv (as the distributed engine does).
    #[arg(long, conflicts_with = "plan_only")]
    summary_only: bool,
    /// Run only the run ids A..B (A included, B not) and print their results rows to
    /// standard output, in run-id order and without a header, writing no file: a shard of the
    /// campaign, as `scripts/campaign.py --engine native` runs it on a Dask worker.
    #[arg(long, value_name = "A..B", conflicts_with_all = ["plan_only", "summary_only", "max_runs"])]
    runs: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// `A..B` as a range of run ids.
fn parse_runs(s: &str) -> Result<std::ops::Range<u64>> {
    let (a, b) = s
        .split_once("..")
        .with_context(|| format!("--runs {s}: give A..B (run ids, B excluded)"))?;
    let n = |x: &str| {
        x.trim()
            .parse::<u64>()
            .with_context(|| format!("--runs {s}: `{x}` is not a run id"))
    };
    Ok(n(a)?..n(b)?)
}

fn campaign_main(args: Vec<std::ffi::OsString>) -> Result<()> {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let cli = CampaignCli::parse_from(args);
    if cli.threads > 1024 {
        bail!("--threads {}: must be at most 1024", cli.threads);
    }
    let text = std::fs::read_to_string(&cli.spec)
        .with_context(|| format!("cannot read campaign spec {}", cli.spec.display()))?;
    let spec = sim::campaign::Spec::from_toml_str(&text)
        .with_context(|| format!("in {} (nothing was run)", cli.spec.display()))?;
    if cli.plan_only {
        sim::campaign::write_plan(&spec, &cli.out)?;
        eprintln!(
            "plan of {} runs in {}",
            spec.total_runs(),
            cli.out.join("plan.csv").display()
        );
        return Ok(());
    }
    if let Some(r) = &cli.runs {
        let rows = sim::campaign::run_rows(&spec, parse_runs(r)?, cli.threads)?;
        let mut w = csv::Writer::from_writer(std::io::stdout().lock());
        for row in rows {
            w.write_record(&row)
                .context("cannot write to standard output")?;
        }
        w.flush().context("cannot write to standard output")?;
        return Ok(());
    }
    if cli.summary_only {
        let path = cli.out.join("results.csv");
        let summary = sim::campaign::summarise_file(&spec, &path)?;
        sim::campaign::write_atomic(
            &cli.out.join("summary.json"),
            serde_json::to_string_pretty(&summary)?.as_bytes(),
        )?;
        return Ok(());
    }
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::Relaxed) {
            eprintln!("second interrupt: exiting now (completed rows are in results.csv)");
            std::process::exit(130);
        }
        eprintln!("interrupt: finishing the runs in flight (Ctrl-C again to exit now)");
    })
    .context("cannot install the Ctrl-C handler")?;
    let opts = sim::campaign::EngineOptions {
        threads: cli.threads,
        max_runs: cli.max_runs,
        progress: !cli.quiet,
    };
    let t0 = std::time::Instant::now();
    let r = sim::campaign::run_campaign(&spec, &text, &cli.out, &opts, &stop)?;
    let dt = t0.elapsed().as_secs_f64();
    // what ran this session, for the report (scripts/plot_campaign.py); --threads 0 is
    // every core
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let session = serde_json::json!({
        "engine": "native",
        "host": std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default().trim(),
        "threads": if cli.threads == 0 { cores } else { cli.threads },
        "cores": cores,
        "seconds": dt,
        "runs_now": r.completed,
        "resumed": r.resumed,
        "interrupted": r.interrupted,
    });
    sim::campaign::write_atomic(
        &cli.out.join("session.json"),
        serde_json::to_string_pretty(&session)?.as_bytes(),
    )?;
    eprintln!(
        "{} of {} runs done ({} resumed, {} now in {dt:.2} s, {:.0} runs/s) -> {}",
        r.resumed + r.completed,
        r.total,
        r.resumed,
        r.completed,
        r.completed as f64 / dt.max(1e-9),
        cli.out.join("results.csv").display()
    );
    if r.interrupted {
        eprintln!("interrupted: rerun the same command to resume");
        std::process::exit(130);
    }
    Ok(())
}

fn main() -> Result<()> {
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    if args.get(1).is_some_and(|a| a == "campaign") {
        let mut rest = vec![std::ffi::OsString::from("bicopter-sim campaign")];
        rest.extend(args.into_iter().skip(2));
        return campaign_main(rest);
    }
    if args.get(1).is_some_and(|a| a == "parameters") && args.len() == 2 {
        print!("{}", sim::parameters::markdown());
        return Ok(());
    }
    let cli = Cli::parse();
    let mut params = match &cli.params {
        Some(path) => sim::load_params(path)?,
        None => Params::PAPER,
    };
    if let Some(rate) = cli.rate {
        params.control_rate_hz = rate;
    }
    params
        .validate()
        .context("invalid parameters (check --rate and --params)")?;
    let names: Vec<&str> = if cli.scenario == "all" && cli.profile == Profile::Realistic {
        vec!["track", "hover-drift"]
    } else if cli.scenario == "all" {
        SCENARIOS.iter().map(|s| s.0).collect()
    } else {
        vec![cli.scenario.as_str()]
    };
    let scenarios: Vec<Scenario> = names
        .iter()
        .map(|n| configure(&cli, n))
        .collect::<Result<_>>()?;
    for s in &scenarios {
        sim::validate(&params, s).with_context(|| format!("scenario `{}`", s.name))?;
    }
    std::fs::create_dir_all(&cli.out_dir)
        .with_context(|| format!("cannot create {}", cli.out_dir.display()))?;

    let mut summaries = Vec::new();
    for s in &scenarios {
        let path = cli.out_dir.join(format!("{}.csv", s.name));
        let bar = if cli.quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new((s.duration * 1000.0) as u64)
        };
        bar.set_style(
            ProgressStyle::with_template("{prefix:>20} [{bar:40}] {msg} ({elapsed})")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(s.name.clone());
        let summary = run_to_csv(&params, s, &path, |t| {
            bar.set_position((t * 1000.0) as u64);
            bar.set_message(format!("t = {t:6.2} s"));
        })
        .with_context(|| format!("scenario `{}` ({})", s.name, law_name(s.law)))?;
        bar.finish_and_clear();
        print_summary(&summary);
        summaries.push(summary);
    }
    let summary_path = cli.out_dir.join("summary.json");
    std::fs::write(&summary_path, serde_json::to_string_pretty(&summaries)?)
        .with_context(|| format!("cannot write {}", summary_path.display()))?;
    eprintln!(
        "wrote {} run(s) to {}",
        summaries.len(),
        cli.out_dir.display()
    );
    Ok(())
}
