//! `bicopter-sil`: the software-in-the-loop rig for `bicopter-flight`.

use anyhow::Result;
use clap::Parser;
use drone::config::Config;
use drone::sil::{flight_command, run, SilFaults, SilRun};
use std::path::PathBuf;

/// Runs the plant and sensors on the host behind the real byte protocols on pseudo-terminals
/// (TFmini-S, flight board, IMU stream), starts the flight program on them, and logs the truth.
#[derive(Parser, Debug)]
#[command(
    version,
    after_help = "EXAMPLES:\n  bicopter-sil --z-d 0.6 --out out/sil/case1\n  bicopter-sil --imu-stop-at 6 --out out/sil/imu-fault\n  bicopter-sil --out out/sil/arm -- qemu-aarch64 -L /usr/aarch64-linux-gnu target/aarch64-unknown-linux-gnu/release/bicopter-flight"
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
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output directory (truth.csv, flight.csv, config.toml).
    #[arg(long, default_value = "out/sil")]
    out: PathBuf,
    /// The flight program and its arguments (default: bicopter-flight next to this binary).
    #[arg(last = true)]
    flight: Vec<String>,
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let mut config = match &cli.config {
        Some(p) => Config::load(p)?,
        None => Config::default(),
    };
    if let Some(z) = cli.z_d {
        config.mission.z_d = z;
    }
    config.validate()?;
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
        faults: SilFaults {
            imu_stop_at: cli.imu_stop_at,
            lidar_stop_at: cli.lidar_stop_at,
            heartbeat_stop_at: cli.heartbeat_stop_at,
            lidar_invalid_at: cli.lidar_invalid_at,
        },
        noise: controller::estimation::sensors::SensorNoise {
            gyro_bias: [0.0; 3],
            ..Default::default()
        },
        seed: cli.seed,
        out: cli.out.clone(),
        flight,
        config_path: Some(cfg_path),
    };
    let s = run(&r)?;
    eprint!("{}", s.flight_stderr);
    println!(
        "final z {:.3} m, max tilt {:.2} deg, XY drift {:.3} m, fault at {:?} s, motors off at {:?} s, flight exit {:?}; logs in {}",
        s.final_z, s.max_tilt_deg, s.xy_drift, s.fault_at, s.motors_off_at, s.flight_exit, cli.out.display()
    );
    Ok(())
}
