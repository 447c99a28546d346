//! `bicopter-sil`: the software-in-the-loop rig for `bicopter-flight`.

use anyhow::{bail, Result};
use clap::Parser;
use drone::config::{Config, PositionSource};
use sil::{flight_command, run, SilFaults, SilPosition, SilRun};
use std::path::PathBuf;
use std::process::ExitCode;

/// Runs the plant and sensors on the host behind the real byte protocols on pseudo-terminals
/// (TFmini-S, flight board, IMU stream), starts the flight program on them, and logs the truth.
#[derive(Parser, Debug)]
#[command(
    version,
    after_help = "EXAMPLES:\n  bicopter-sil --z-d 0.6 --out out/sil/case1\n  bicopter-sil --profile realistic --lockstep --position flow --mission drone/missions/hold.toml --duration 75 --out out/sil/flow-hold\n  bicopter-sil --profile realistic --lockstep --position flow --mission drone/missions/hold.toml --position-cut-at 20 --out out/sil/flow-lost\n  bicopter-sil --imu-stop-at 6 --out out/sil/imu-fault\n  bicopter-sil --out out/sil/arm -- qemu-aarch64 -L /usr/aarch64-linux-gnu target/aarch64-unknown-linux-gnu/release/bicopter-flight"
)]
struct Cli {
    /// Flight configuration (also given to the flight program).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Desired altitude (m), overriding the configuration (paper: case 1 0.6, case 2 0.4).
    #[arg(long)]
    z_d: Option<f64>,
    /// Simulated time (s), real time.
    #[arg(long, default_value_t = 12.0)]
    duration: f64,
    /// The pilot arms at this time (s).
    #[arg(long, default_value_t = 1.2)]
    arm_at: f64,
    /// Instead of the pilot, the flight program arms itself from --arm-at on once its
    /// estimate is usable (its --auto-arm-after), as the native simulator arms.
    #[arg(long)]
    auto_arm: bool,
    /// Stop the IMU stream at T s.
    #[arg(long)]
    imu_stop_at: Option<f64>,
    /// Stop the lidar at T s.
    #[arg(long)]
    lidar_stop_at: Option<f64>,
    /// Stop the board heartbeat at T s.
    #[arg(long)]
    heartbeat_stop_at: Option<f64>,
    /// The lidar returns only invalid readings from T s.
    #[arg(long)]
    lidar_invalid_at: Option<f64>,
    /// Kill the flight program (SIGKILL, as a crash) at T s: the board core must stop the
    /// motors by itself within its 100 ms command timeout.
    #[arg(long)]
    kill_flight_at: Option<f64>,
    /// Noise seed (with the realistic profile it also draws the unit: its gyro turn-on bias
    /// and accelerometer errors).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Vehicle profile: `ideal` (no gyro bias, the former SIL) or `realistic` (LSM9DS1
    /// datasheet errors, latency, jitter, rotor drag, motor lag, AX-12A servos).
    #[arg(long, default_value = "ideal", value_parser = ["ideal", "realistic"])]
    profile: String,
    /// Advance on simulated time with the flight program (--lockstep there): deterministic
    /// per seed, a 60 s flight in seconds.
    #[arg(long)]
    lockstep: bool,
    /// Switch the flight program's pre-arm calibration off (to see what it prevents).
    #[arg(long)]
    no_calibration: bool,
    /// Rock the vehicle on the ground (+/-6 deg at 1 Hz) from A to B s: "A,B".
    #[arg(long, value_name = "A,B")]
    rock: Option<String>,
    /// Replace the unit's gyro turn-on bias (dps, per axis): "X,Y,Z".
    #[arg(long, value_name = "X,Y,Z")]
    gyro_bias_dps: Option<String>,
    /// Position control: emulate this position source, `flow` (an MSP v2
    /// optical-flow + range module on a fourth pty) or `mocap` (MAVLink ATT_POS_MOCAP over
    /// loopback UDP), and set the flight configuration's `[position] source` to it.
    #[arg(long, value_parser = ["flow", "mocap"])]
    position: Option<String>,
    /// With --profile realistic: a steady wind of SPEED m/s blowing toward DIRECTION_DEG
    /// (heading, from +x toward +y; default 0), acting through the unit's rotor drag.
    #[arg(long, value_name = "SPEED[,DIRECTION_DEG]")]
    wind: Option<String>,
    /// With --profile realistic: Dryden turbulence (MIL-F-8785C, low altitude) on top of the
    /// wind: none, light (W20 = 15 kt), moderate (30 kt) or severe (45 kt).
    #[arg(long, default_value = "none", value_parser = ["none", "light", "moderate", "severe"])]
    turbulence: String,
    /// The mission to fly with --position (sets `[position] mission`).
    #[arg(long)]
    mission: Option<PathBuf>,
    /// Cut the position source (flow frames or mocap datagrams) at T s: the failsafe test.
    #[arg(long)]
    position_cut_at: Option<f64>,
    /// Motion capture sends one pose with a NaN position at T s (the flight must reject it).
    #[arg(long)]
    mocap_bad_pose_at: Option<f64>,
    /// Watch the flight from a ground station: the flight program's MAVLink 2 telemetry and
    /// parameters (`[telemetry]`) go to HOST:PORT over UDP (QGroundControl and MAVProxy
    /// listen on 127.0.0.1:14550), from a port the system picks.
    #[arg(long, value_name = "HOST:PORT")]
    telemetry: Option<String>,
    /// Output directory (truth.csv, flight.csv, config.toml).
    #[arg(long, default_value = "out/sil")]
    out: PathBuf,
    /// The flight program and its arguments (default: bicopter-flight next to this binary).
    #[arg(last = true)]
    flight: Vec<String>,
}

fn floats<const N: usize>(s: &str, flag: &str, lo: f64, hi: f64) -> Result<[f64; N]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("{flag} {s:?}: expected {N} comma-separated numbers"))?;
    let Ok(a) = <[f64; N]>::try_from(v) else {
        bail!("{flag} {s:?}: expected {N} comma-separated numbers");
    };
    for x in a {
        if !(x.is_finite() && x >= lo && x <= hi) {
            bail!("{flag} {s:?}: each value must be finite and in [{lo}, {hi}]");
        }
    }
    Ok(a)
}

fn main() -> ExitCode {
    match run_cli() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run_cli() -> Result<ExitCode> {
    let cli = Cli::parse();
    for (name, v) in [
        ("--duration", Some(cli.duration)),
        ("--arm-at", Some(cli.arm_at)),
        ("--imu-stop-at", cli.imu_stop_at),
        ("--lidar-stop-at", cli.lidar_stop_at),
        ("--heartbeat-stop-at", cli.heartbeat_stop_at),
        ("--lidar-invalid-at", cli.lidar_invalid_at),
        ("--kill-flight-at", cli.kill_flight_at),
        ("--position-cut-at", cli.position_cut_at),
        ("--mocap-bad-pose-at", cli.mocap_bad_pose_at),
    ] {
        if let Some(x) = v {
            if !(x.is_finite() && (0.0..=3600.0).contains(&x)) {
                bail!("{name} {x}: must be finite and in [0, 3600] s");
            }
        }
    }
    if cli.duration <= 0.0 {
        bail!("--duration must be positive");
    }
    let rock = cli
        .rock
        .as_deref()
        .map(|s| floats::<2>(s, "--rock", 0.0, 3600.0).map(|[a, b]| (a, b)))
        .transpose()?;
    let gyro_bias = cli
        .gyro_bias_dps
        .as_deref()
        .map(|s| floats::<3>(s, "--gyro-bias-dps", -2000.0, 2000.0).map(|v| v.map(f64::to_radians)))
        .transpose()?;
    let mut config = match &cli.config {
        Some(p) => Config::load(p)?,
        None => Config::default(),
    };
    if let Some(z) = cli.z_d {
        config.mission.z_d = z;
    }
    if cli.no_calibration {
        config.calibration.enabled = false;
    }
    if let Some(a) = &cli.telemetry {
        a.parse::<std::net::SocketAddr>().map_err(|_| {
            anyhow::anyhow!("--telemetry {a:?}: expected HOST:PORT, e.g. 127.0.0.1:14550")
        })?;
        config.telemetry.enabled = true;
        config.telemetry.address = a.clone();
        config.telemetry.bind = "127.0.0.1:0".into();
    }
    let position = match cli.position.as_deref() {
        None => {
            if cli.mission.is_some() || cli.position_cut_at.is_some() {
                bail!("--mission and --position-cut-at need --position flow|mocap");
            }
            if config.position.source != PositionSource::None {
                bail!(
                    "the configuration has [position] source = {:?}: give --position to emulate it",
                    config.position.source.name()
                );
            }
            None
        }
        Some(name) => {
            let source = if name == "flow" {
                PositionSource::Flow
            } else {
                PositionSource::Mocap
            };
            config.position.source = source;
            if let Some(m) = &cli.mission {
                config.position.mission = Some(
                    std::fs::canonicalize(m)
                        .map_err(|e| anyhow::anyhow!("--mission {}: {e}", m.display()))?,
                );
            }
            if cli.mocap_bad_pose_at.is_some() && source != PositionSource::Mocap {
                bail!("--mocap-bad-pose-at needs --position mocap");
            }
            Some(SilPosition {
                cut_at: cli.position_cut_at,
                bad_pose_at: cli.mocap_bad_pose_at,
                ..SilPosition::new(source)
            })
        }
    };
    config.validate()?;
    // the mission, and every setting together and against it, as the flight program
    // checks them: before anything is written or started
    drone::flight::checked_core_config(&config, drone::flight::mission_of(&config)?)?;
    std::fs::create_dir_all(&cli.out)?;
    let cfg_path = cli.out.join("config.toml");
    std::fs::write(&cfg_path, toml::to_string(&config)?)?;
    let native = std::env::current_exe()?.with_file_name("bicopter-flight");
    let flight = if cli.flight.is_empty() {
        flight_command(&native)
    } else {
        cli.flight.clone()
    };
    let r = SilRun {
        config,
        duration: cli.duration,
        arm_at: cli.arm_at,
        auto_arm: cli.auto_arm,
        faults: SilFaults {
            imu_stop_at: cli.imu_stop_at,
            lidar_stop_at: cli.lidar_stop_at,
            heartbeat_stop_at: cli.heartbeat_stop_at,
            lidar_invalid_at: cli.lidar_invalid_at,
            kill_flight_at: cli.kill_flight_at,
            rock,
        },
        profile: (cli.profile == "realistic").then(vehicle::profile::Realistic::default),
        wind: vehicle::wind::WindConfig::parse(cli.wind.as_deref().unwrap_or("0"), &cli.turbulence)
            .map_err(|e| anyhow::anyhow!("--wind / --turbulence: {e}"))?,
        gyro_bias,
        lockstep: cli.lockstep,
        noise: vehicle::sensors::SensorNoise {
            gyro_bias: [0.0; 3],
            ..Default::default()
        },
        seed: cli.seed,
        out: cli.out.clone(),
        flight,
        config_path: Some(cfg_path),
        position,
    };
    for w in sil::warnings(&r) {
        eprintln!("warning: {w}");
    }
    let s = run(&r)?;
    eprint!("{}", s.flight_stderr);
    println!(
        "final z {:.3} m, max tilt {:.2} deg, XY drift {:.3} m, fault at {:?} s, motors off at {:?} s, flight exit {:?}; logs in {}",
        s.final_z, s.max_tilt_deg, s.xy_drift, s.fault_at, s.motors_off_at, s.flight_exit, cli.out.display()
    );
    println!(
        "board: last command at {:?} s, motors {:?} at the end",
        s.last_command_at, s.board_motors
    );
    println!(
        "true gyro bias ({:.4}, {:.4}, {:.4}) rad/s; {:.1} s simulated in {:.2} s wall",
        s.gyro_bias[0], s.gyro_bias[1], s.gyro_bias[2], cli.duration, s.wall_s
    );
    if let Some(k) = cli.kill_flight_at {
        // the flight program was killed on purpose: the run passes if the board stopped
        // the motors by itself within its command timeout of the last command
        let stopped = s.motors_off_at.zip(s.last_command_at);
        return Ok(match stopped {
            Some((off, last)) if off - last <= 0.1 + 1e-9 => {
                println!(
                    "killed at {k} s: the board stopped the motors at {off:.3} s, {:.0} ms after the last command",
                    (off - last) * 1e3
                );
                ExitCode::SUCCESS
            }
            None if s.board_motors != sil::Motors::Running => {
                println!("killed at {k} s: the motors had not run");
                ExitCode::SUCCESS
            }
            _ => {
                eprintln!("error: killed at {k} s, the board did not stop the motors within 100 ms of the last command (last command {:?} s, stopped {:?} s)", s.last_command_at, s.motors_off_at);
                ExitCode::FAILURE
            }
        });
    }
    // 0: clean exit, 3: the flight program reported a failsafe; anything else (a crash, a
    // kill, an error) is this run's failure too
    Ok(match s.flight_exit {
        Some(0) => ExitCode::SUCCESS,
        Some(3) => ExitCode::from(3),
        other => {
            eprintln!("error: the flight program did not exit cleanly ({other:?})");
            ExitCode::FAILURE
        }
    })
}
