//! `bicopter-flight`: the 50 Hz sensing-estimation-control-allocation loop of the paper's
//! fig. 2, for the drone's Raspberry Pi.

use anyhow::Result;
use clap::Parser;
use drone::config::{Config, PositionSource};
use drone::io::{fly, Clock, Ports};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Bicopter flight loop (Vundela & Muralidharan 2024): LSM9DS1 + TFmini-S -> TRIAD +
/// complementary filter -> geometric attitude + altitude control -> allocation -> flight board.
#[derive(Parser, Debug)]
#[command(
    version,
    after_help = "The vehicle starts disarmed. It arms on the pilot's switch (sent by the flight board), or with\n--auto-arm-after S, and only with fresh IMU, lidar and heartbeat, a finite estimate and a\nnear-level attitude. A failsafe stops the motors and says why on stderr and in the log.\nSIGINT/SIGTERM disarm before exit.\n\nON THE PI:\n  bicopter-flight --config flight.toml --imu i2c:/dev/i2c-1 --lidar /dev/ttyAMA1 --board /dev/ttyAMA0 --log flight.csv\n\nPOSITION CONTROL (docs/position-flight.md): [position] source = \"flow\" (MSP v2 module on flow_port) or\n\"mocap\" (MAVLink on mocap_bind) with mission = \"missions/hold.toml\"; the mission is checked before any port opens.\nOn source loss: level descent, landing, motors off (logged; exit code 3)."
)]
struct Cli {
    /// Configuration (TOML: [vehicle], [estimator] k_p/k_b, [esc] table, [servos], [failsafe], [mission], [position]).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Filter gains from `gimbal_rig tune` (its GAINS.toml), overriding [estimator].
    #[arg(long)]
    gains: Option<PathBuf>,
    /// IMU: i2c:/dev/i2c-N (LSM9DS1) or stream:PATH (SIL).
    #[arg(long, default_value = "i2c:/dev/i2c-1")]
    imu: String,
    /// TFmini-S serial port.
    #[arg(long, default_value = "/dev/ttyAMA1")]
    lidar: String,
    /// Flight-board serial port.
    #[arg(long, default_value = "/dev/ttyAMA0")]
    board: String,
    /// Log (CSV, one row per cycle).
    #[arg(long, default_value = "flight.csv")]
    log: PathBuf,
    /// Stop after this many seconds.
    #[arg(long)]
    duration: Option<f64>,
    /// Arm automatically after this many seconds (tests; in flight use the pilot's switch).
    #[arg(long)]
    auto_arm_after: Option<f64>,
    /// SIL only: keep time by the simulator's clock on the IMU stream (lockstep) instead of
    /// real time. Same loop, same code path; a 60 s flight takes seconds.
    #[arg(long)]
    lockstep: bool,
    /// Optical-flow module serial port, overriding [position] flow_port.
    #[arg(long)]
    flow: Option<String>,
    /// Motion-capture UDP address to bind, overriding [position] mocap_bind.
    #[arg(long)]
    mocap: Option<String>,
    /// Print the MAVLink parameter table of the configuration (name, type, value, setting;
    /// docs/telemetry.md) and exit.
    #[arg(long)]
    params: bool,
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    let mut cfg = match &cli.config {
        Some(p) => Config::load(p)?,
        None => {
            let c = Config::default();
            c.validate()?;
            c
        }
    };
    if let Some(g) = &cli.gains {
        cfg.apply_gains(g)?;
    }
    if cli.params {
        use std::io::Write as _;
        let table = drone::params::Params::new(cfg, None)?;
        let mut out = std::io::stdout().lock();
        for p in table.all() {
            let kind = format!("{:?}", p.kind);
            // a closed pipe (`| head`) ends the listing
            let line = format!("{:<16} {kind:<5} {:<12} {}", p.name, p.value, p.setting());
            if writeln!(out, "{line}").is_err() {
                break;
            }
        }
        return Ok(ExitCode::SUCCESS);
    }
    for (name, v) in [
        ("--duration", cli.duration),
        ("--auto-arm-after", cli.auto_arm_after),
    ] {
        if let Some(x) = v {
            if !(x.is_finite() && (0.0..=86_400.0).contains(&x)) {
                anyhow::bail!("{name} {x}: must be finite and in [0, 86400] s");
            }
        }
    }
    if cli.lockstep && !cli.imu.starts_with("stream:") {
        anyhow::bail!("--lockstep needs the SIL's IMU stream (--imu stream:PATH)");
    }
    // the mission is read and checked before any port opens: a bad file moves nothing
    let mission = drone::flight::mission_of(&cfg)?;
    // every setting together and against the mission, before any port opens
    drone::flight::checked_core_config(&cfg, mission.clone())?;
    if cli.flow.is_some() && cfg.position.source != PositionSource::Flow {
        anyhow::bail!("--flow needs [position] source = \"flow\"");
    }
    if cli.mocap.is_some() && cfg.position.source != PositionSource::Mocap {
        anyhow::bail!("--mocap needs [position] source = \"mocap\"");
    }
    if let Some(a) = &cli.mocap {
        a.parse::<std::net::SocketAddr>()
            .map_err(|_| anyhow::anyhow!("--mocap {a:?}: expected host:port"))?;
    }
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    ctrlc::set_handler(move || s.store(true, Ordering::Relaxed))?;
    let mut ports = Ports::open(&cli.imu, &cli.lidar, &cli.board)?;
    ports.open_position(&cfg.position, cli.flow.as_deref(), cli.mocap.as_deref())?;
    ports.open_telemetry(&cfg, cli.config.as_deref())?;
    match &mission {
        None => eprintln!(
            "bicopter-flight: {} Hz loop, hover at z_d = {} m; disarmed",
            cfg.vehicle.control_rate_hz, cfg.mission.z_d
        ),
        Some(m) => eprintln!(
            "bicopter-flight: {} Hz loop, position control from {}, mission of {} waypoints over {:.1} s{}; disarmed",
            cfg.vehicle.control_rate_hz,
            cfg.position.source.name(),
            m.points().len(),
            m.path_duration(),
            if m.lands() { ", landing" } else { "" }
        ),
    }
    let sum = fly(
        cfg,
        mission,
        &mut ports,
        &cli.log,
        cli.duration,
        cli.auto_arm_after,
        &stop,
        if cli.lockstep {
            Clock::Lockstep
        } else {
            Clock::RealTime
        },
    )?;
    eprintln!(
        "{} cycles, {} overruns, compute p50 {:.1} us, board link: {} messages, {} CRC errors, {} malformed; lidar: {} bad frames, {} invalid readings; {} readings dropped (more in a tick than the core holds); motors stopped",
        sum.cycles, sum.overruns, sum.compute_us_p50, sum.board.frames, sum.board.bad_checksum, sum.board.malformed + sum.board.oversize, sum.lidar_errors.0, sum.lidar_errors.1, sum.inbox_dropped
    );
    for (t, c) in &sum.failsafes {
        eprintln!("failsafe at t = {t:.3} s: {}", c.name());
    }
    if let Some(p) = &sum.position {
        eprintln!(
            "position: {} fixes accepted, {} rejected; flow: {} frames, {} below the quality gate, {} invalid ranges, {} ranges the lidar contradicts, {} frames of a stuck module{}",
            p.fixes,
            p.fixes_rejected,
            p.flow_frames,
            p.flow_low_quality,
            p.range_invalid,
            p.range_implausible,
            p.flow_stuck,
            sum.flow_errors
                .map_or(String::new(), |(c, o)| format!(", {c} bad CRC, {o} oversize")),
        );
    }
    if let Some(m) = sum.mocap {
        eprintln!(
            "mocap: {} datagrams, {} poses accepted, {} rejected, {} from other senders, {} repeated, {} sender clock resets; signing: {} unsigned, {} bad signatures, {} replayed frames dropped",
            m.datagrams, m.accepted, m.rejected, m.foreign, m.duplicates, m.clock_resets, m.unsigned, m.bad_signature, m.replayed
        );
    }
    if let Some(c) = ports.telemetry.as_ref().map(|t| t.counters()) {
        eprintln!(
            "telemetry: {} datagrams sent, {} dropped; {} frames from the ground station, {} dropped beyond the per-tick budget; {} parameters set, {} refused",
            c.sent, c.dropped, c.received, c.frames_dropped, c.params_set, c.params_refused
        );
    }
    if let Some(t) = sum.position_failsafe_at {
        eprintln!("position failsafe at t = {t:.3} s");
    }
    if let Some(t) = sum.landed_at {
        eprintln!("landed at t = {t:.3} s, motors stopped");
    }
    Ok(
        if sum.failsafes.is_empty() && sum.position_failsafe_at.is_none() {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(3)
        },
    )
}
