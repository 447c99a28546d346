//! Software in the loop: the simulated vehicle of `vehicle::assembly` (the native realistic
//! loop's and the plant FMU's: eqs. 6-7, RKMK4, ground contact, motor lag and servo rate
//! limit, the sensor models and their links), stepped on the IMU's 5 ms grid, runs on the
//! host, in real time or in lockstep, behind the real byte protocols on pseudo-terminals.
//! With the realistic
//! profile the vehicle is one unit drawn from the seed: LSM9DS1 datasheet errors (gyro
//! turn-on bias up to 30 dps), sensor latency and jitter, rotor drag, motor lag and AX-12A
//! servos (resolution, deadband, speed, bus delay).
//!
//! Lockstep: at each control tick the simulator writes the sensor data up to that time,
//! then a `Sync` clock message on the IMU stream, and waits for the flight program's
//! command before it advances; the flight program (`--lockstep`) ticks on that clock. A
//! 60 s flight takes seconds and is deterministic per seed. The TFmini-S frames come at 100 Hz
//! and the flight-board link runs at 50 Hz (status + heartbeat + the pilot's arm switch;
//! actuator commands in). IMU samples come at 200 Hz as `Message::Imu` on a third pty, the
//! only transport that differs from flight (I2C). The flight binary is a child process,
//! native or the aarch64 build under qemu-aarch64.

mod board;
mod error;
mod sim;
mod wires;
pub use error::{Result, SilError};
pub use flight_board::Motors;

/// Refuses a run setting: `return Err(SilError::Setting(format!(..)))`.
macro_rules! refuse {
    ($($t:tt)*) => {
        return Err(SilError::Setting(format!($($t)*)))
    };
}

use board::BoardSide;
use controller::so3::Euler;
use drone::config::{Config, PositionSource};
use drone::msp::SensorFrame;
use sim::{first_fault, past, SimVehicle};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use vehicle::dynamics::ActuatorModel;
use vehicle::flow::FlowConfig;
use vehicle::mocap::MocapConfig;
use vehicle::profile::{Realistic, Unit};
use vehicle::sensors::SensorNoise;
use wires::Wires;

/// One row of `truth.csv`: the plant's state at a 100 Hz instant (SI units, radians),
/// written with the csv crate; readers find the columns by name.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TruthRow {
    /// Time (s).
    pub t: f64,
    /// Position x (m, world frame).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Altitude z (m, up).
    pub z: f64,
    /// Vertical velocity (m/s).
    pub v_z: f64,
    /// Roll (rad, ZYX Euler).
    pub phi: f64,
    /// Pitch (rad).
    pub theta: f64,
    /// Yaw (rad).
    pub psi: f64,
    /// Left rotor thrust as the motor delivers it (N).
    pub f_l: f64,
    /// Right rotor thrust (N).
    pub f_r: f64,
    /// Left tilt as the servo holds it (rad).
    pub beta_l: f64,
    /// Right tilt (rad).
    pub beta_r: f64,
    /// Left ESC pulse the board outputs (us).
    pub esc_l_us: u16,
    /// Right ESC pulse (us).
    pub esc_r_us: u16,
    /// 1 while the board lets the motors run (armed, commanded within its timeout, the
    /// pilot's switch on).
    pub armed: u8,
    /// The unit's true gyro bias x (rad/s).
    pub bias_x: f64,
    /// Gyro bias y (rad/s).
    pub bias_y: f64,
    /// Gyro bias z (rad/s).
    pub bias_z: f64,
}

type TruthWriter = csv::Writer<std::io::BufWriter<std::fs::File>>;

/// The columns of `truth.csv`, in order: [`TruthRow`]'s fields.
pub fn truth_header() -> Vec<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // serialising a flat struct of numbers to memory cannot fail; the names need no quoting
    w.serialize(TruthRow::default()).expect("in-memory CSV");
    let text = String::from_utf8(w.into_inner().expect("in-memory CSV")).unwrap_or_default();
    let first = text.lines().next().unwrap_or_default();
    first.split(',').map(String::from).collect()
}

/// The position source the SIL emulates.
#[derive(Clone, Debug)]
pub struct SilPosition {
    /// `Flow`: an MSP v2 optical-flow + range module on a fourth pty; `Mocap`: motion
    /// capture as MAVLink ATT_POS_MOCAP over loopback UDP.
    pub source: PositionSource,
    /// The flow module's model (seeded from the run's seed).
    pub flow: FlowConfig,
    /// The motion-capture model (seeded from the run's seed).
    pub mocap: MocapConfig,
    /// Height of the flow module above the ground with the vehicle standing on it (m): the
    /// range it reads on the ground.
    pub flow_mount_m: f64,
    /// The source stops at this time (s): no more flow frames or datagrams.
    pub cut_at: Option<f64>,
    /// Motion capture sends one pose with a NaN position at this time (s).
    pub bad_pose_at: Option<f64>,
    /// An attacker on the position link from this time (s) on: a relay between the
    /// simulated module or motion capture and the flight program that replaces each frame
    /// or datagram one for one (so that lockstep's byte and datagram counts stay right).
    pub attack: Option<(f64, Attack)>,
}

/// What the relay of [`SilPosition::attack`] puts on the link in place of the real thing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Attack {
    /// Motion capture: a second sender (MAVLink system 2) in place of the real one, its
    /// poses the real ones shifted in x by a ramp of this many m/s.
    MocapSpoof(f64),
    /// Motion capture: the first datagram stamped `u64::MAX` (the sender's clock far
    /// ahead), the stream as it was after it.
    MocapFarFuture,
    /// Flow module: the range reads this many millimetres at full quality.
    FlowRangeMm(i32),
    /// Flow module: zero motion at full quality (a stuck module).
    FlowStuck,
}

impl SilPosition {
    /// The sensor models' defaults for `source`, nothing cut.
    pub fn new(source: PositionSource) -> Self {
        Self {
            source,
            flow: FlowConfig::default(),
            mocap: MocapConfig::default(),
            flow_mount_m: vehicle::assembly::FLOW_MOUNT_M,
            cut_at: None,
            bad_pose_at: None,
            attack: None,
        }
    }
}

/// Faults to inject (times in seconds since the start).
#[derive(Clone, Copy, Debug, Default)]
pub struct SilFaults {
    /// The IMU stream stops.
    pub imu_stop_at: Option<f64>,
    /// The lidar stops sending.
    pub lidar_stop_at: Option<f64>,
    /// The board stops sending heartbeats and status.
    pub heartbeat_stop_at: Option<f64>,
    /// The lidar sends only invalid readings (weak signal, dist = -1).
    pub lidar_invalid_at: Option<f64>,
    /// Someone rocks the vehicle on the ground (+/-6 deg at 1 Hz about x) over this window (s).
    pub rock: Option<(f64, f64)>,
    /// The flight program is killed (SIGKILL, as a crash ends it) at this time (s); the
    /// board core, left without commands, must stop the motors by itself.
    pub kill_flight_at: Option<f64>,
}

/// A SIL run.
#[derive(Clone, Debug)]
pub struct SilRun {
    /// Flight configuration (the SIL inverts its ESC table and servo mapping).
    pub config: Config,
    /// Duration (s).
    pub duration: f64,
    /// The pilot reaches for the arm switch at this time (s) and puts it on once the board
    /// shows "ready" (cycling it after a refusal). The paper's take-off starts at 1.2 s.
    pub arm_at: f64,
    /// Instead of the pilot, the flight program arms itself from `arm_at` on, once its
    /// estimate is usable (`--auto-arm-after`: the native simulator's and the FMU's
    /// arming); the board's switch stays off.
    pub auto_arm: bool,
    /// Faults.
    pub faults: SilFaults,
    /// Sensor noise (LSM9DS1-like by default, gyro bias zero: see the README on estimator
    /// mode). Ignored with a realistic `profile`, which draws the unit's errors.
    pub noise: SensorNoise,
    /// The realistic vehicle profile (None: the ideal vehicle with `noise`, the former SIL).
    pub profile: Option<Realistic>,
    /// The wind (steady and Dryden turbulence, `vehicle::wind`), through the realistic
    /// unit's rotor drag: only with a realistic `profile`.
    pub wind: vehicle::wind::WindConfig,
    /// Replace the unit's gyro turn-on bias (rad/s), e.g. to exceed the datasheet range.
    pub gyro_bias: Option<[f64; 3]>,
    /// Lockstep (simulated time) instead of real time.
    pub lockstep: bool,
    /// Seed.
    pub seed: u64,
    /// Output directory: truth.csv (the plant), flight.csv (the flight binary's log).
    pub out: PathBuf,
    /// The flight program and its leading arguments (e.g. `qemu-aarch64 -L /usr/aarch64-linux-gnu path/bicopter-flight`).
    pub flight: Vec<String>,
    /// Flight configuration file handed to the flight binary (None: its defaults).
    pub config_path: Option<PathBuf>,
    /// The position source to emulate (None: none, the paper's setup). The flight
    /// configuration's `[position] source` must match.
    pub position: Option<SilPosition>,
}

/// What the SIL observed.
#[derive(Clone, Debug)]
pub struct SilSummary {
    /// Final altitude (m).
    pub final_z: f64,
    /// Largest roll or pitch after take-off (deg).
    pub max_tilt_deg: f64,
    /// Horizontal distance from the start at the end (m).
    pub xy_drift: f64,
    /// The first time (s) after a fault at which the board's ESC outputs stopped (a
    /// disarmed command, or the board's own command timeout).
    pub motors_off_at: Option<f64>,
    /// The time (s) of the last valid actuator command the board received.
    pub last_command_at: Option<f64>,
    /// The board's motors state at the end.
    pub board_motors: flight_board::Motors,
    /// The time the first fault was injected.
    pub fault_at: Option<f64>,
    /// The flight binary's exit code.
    pub flight_exit: Option<i32>,
    /// The flight binary's stderr.
    pub flight_stderr: String,
    /// The unit's true gyro bias at the end (rad/s).
    pub gyro_bias: [f64; 3],
    /// Wall time of the run (s).
    pub wall_s: f64,
}

/// What in a run's settings is allowed but likely not meant, for the binary to say before
/// the run: the flight configuration's drag feed-forward (P10b) against the simulated unit's
/// rotor drag. The ideal vehicle has none, so `drone/flight.toml`'s 0.5 1/s (the realistic
/// profile's, for the real vehicle) pushes it along the reference velocity by that much.
pub fn warnings(r: &SilRun) -> Vec<String> {
    let mut out = Vec::new();
    let ff = r.config.position.gains.drag;
    let plant = r.profile.as_ref().map_or([0.0; 3], |p| p.drag);
    let flies_position = r.position.is_some() && r.config.position.source != PositionSource::None;
    if flies_position && ff.iter().zip(plant).any(|(f, d)| (f - d).abs() > 0.05) {
        out.push(format!(
            "[position.gains] drag = {ff:?} 1/s is fed forward, but the simulated {} vehicle's rotor drag is {plant:?} 1/s: the vehicle is pushed along the reference velocity by the difference (set drag to the plant's to fly the law alone)",
            if r.profile.is_some() { "realistic" } else { "ideal" }
        ));
    }
    out
}

/// Checks a run's settings together before anything starts; returns the unit it flies and
/// its position source.
fn validate(r: &SilRun) -> Result<(Unit, PositionSource)> {
    if !r.wind.is_calm() && r.profile.is_none() {
        refuse!("a wind needs the realistic profile: it acts through the unit's rotor drag, which the ideal vehicle does not have");
    }
    r.wind
        .validate()
        .map_err(|e| SilError::Setting(e.to_string()))?;
    if !(r.duration.is_finite() && r.duration > 0.0 && r.duration <= 3600.0) {
        refuse!("duration {} s: must be finite and in (0, 3600]", r.duration);
    }
    if !(r.arm_at.is_finite() && r.arm_at >= 0.0) {
        refuse!("arm_at {} s: must be finite and >= 0", r.arm_at);
    }
    if let Some(p) = &r.profile {
        p.validate()
            .map_err(|e| SilError::Setting(format!("realistic profile: {e}")))?;
    }
    let cfg = &r.config;
    // every flight setting together and against the mission, as the flight program checks
    // them before it opens a port: refused here, before the SIL writes or starts anything
    drone::flight::mission_of(cfg)
        .and_then(|m| drone::flight::checked_core_config(cfg, m))
        .map_err(|e| SilError::Setting(e.to_string()))?;
    let source = r
        .position
        .as_ref()
        .map_or(PositionSource::None, |p| p.source);
    if source != cfg.position.source {
        refuse!(
            "the SIL emulates position source {:?} but the flight configuration has [position] source = {:?}",
            source.name(),
            cfg.position.source.name()
        );
    }
    if let Some(p) = &r.position {
        p.flow
            .validate()
            .map_err(|e| SilError::Setting(format!("flow model: {e}")))?;
        p.mocap
            .validate()
            .map_err(|e| SilError::Setting(format!("mocap model: {e}")))?;
        if !(p.flow_mount_m.is_finite() && (0.0..=1.0).contains(&p.flow_mount_m)) {
            refuse!(
                "flow_mount_m {} m: must be finite and in [0, 1]",
                p.flow_mount_m
            );
        }
        for (n, v) in [("cut_at", p.cut_at), ("bad_pose_at", p.bad_pose_at)] {
            if let Some(x) = v {
                if !(x.is_finite() && x >= 0.0) {
                    refuse!("{n} {x} s: must be finite and >= 0");
                }
            }
        }
    }
    // lockstep: one clock message and one command per control tick, on the 5 ms grid
    if r.lockstep && (tick_steps(cfg) as f64 * STEP - cfg.vehicle.control_period()).abs() > 1e-9 {
        refuse!(
            "lockstep needs a control period that is a whole number of 5 ms steps (the IMU period); control_rate_hz = {} gives {} s",
            cfg.vehicle.control_rate_hz,
            cfg.vehicle.control_period()
        );
    }
    let unit = match &r.profile {
        Some(p) => {
            let mut u = p.unit(cfg.vehicle.g, r.seed);
            if let Some(b) = r.gyro_bias {
                u.noise.gyro_bias = b;
            }
            u
        }
        None => Unit {
            noise: SensorNoise {
                gyro_bias: r.gyro_bias.unwrap_or(r.noise.gyro_bias),
                ..r.noise
            },
            actuators: ActuatorModel {
                servo_tau: 0.02,
                servo_rate_max: 5.0,
                motor_tau: 0.03,
            },
            ..Unit::ideal()
        },
    };
    Ok((unit, source))
}

/// The SIL's time step (s): the IMU period, the vehicle's step (its plant in 1 ms RKMK4
/// sub-steps), as in the native realistic loop.
const STEP: f64 = 5e-3;
/// Steps between truth rows (100 Hz).
const TRUTH_STEPS: u64 = 2;

/// Steps of [`STEP`] in a control period (at least one).
fn tick_steps(cfg: &Config) -> u64 {
    (cfg.vehicle.control_period() / STEP).round().max(1.0) as u64
}

/// Runs the SIL: spawns the flight binary on the three ptys, simulates (real time or
/// lockstep), stops the flight binary at the end, and writes `truth.csv` (streamed and
/// flushed whatever ends the run, so a stopped run keeps every row so far).
pub fn run(r: &SilRun) -> Result<SilSummary> {
    let (unit, source) = validate(r)?;
    std::fs::create_dir_all(&r.out).map_err(|error| SilError::Output {
        path: r.out.clone(),
        error,
    })?;
    let cfg = &r.config;
    let truth_path = r.out.join("truth.csv");
    // the header first, so a run that fails before its first row still leaves one
    let mut truth =
        csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(std::io::BufWriter::new(
                std::fs::File::create(&truth_path).map_err(|error| SilError::Output {
                    path: truth_path.clone(),
                    error,
                })?,
            ));
    truth.write_record(truth_header())?;
    truth.flush().map_err(csv::Error::from)?;
    let mut sim = SimVehicle::new(r, cfg, unit)?;
    let mut wires = Wires::open(r, source)?;
    let mut board = BoardSide::new(cfg.board().map_err(SilError::Config)?, !r.auto_arm)
        .map_err(|e| SilError::Setting(format!("the board's limits: {e}")))?;
    let start = Instant::now();
    let mut max_tilt = 0.0f64;
    let looped = fly(
        r,
        &mut wires,
        &mut sim,
        &mut board,
        &mut truth,
        &mut max_tilt,
        start,
    );
    if looped.is_err() {
        // the run failed (the flight program exited or stopped answering): do not leave it
        let _ = wires.child.kill();
        let _ = wires.child.wait();
    }
    truth.flush().map_err(csv::Error::from)?;
    looped?;
    let (flight_exit, flight_stderr) = wires.finish(r.lockstep)?;
    let s = sim.vehicle.plant.state;
    let b = sim.vehicle.sensors.gyro_bias();
    Ok(SilSummary {
        final_z: s.xi.z,
        max_tilt_deg: max_tilt,
        xy_drift: s.xi.xy().norm(),
        motors_off_at: board.motors_off_at,
        last_command_at: board.last_command_at(),
        board_motors: board.motors(),
        fault_at: first_fault(&r.faults, r.position.as_ref().and_then(|p| p.cut_at)),
        flight_exit,
        flight_stderr,
        gyro_bias: [b.x, b.y, b.z],
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The simulation loop on the 5 ms grid: what arrived during the last step out (IMU,
/// lidar, the position source), the board's frames at 50 Hz, in lockstep the clock and a
/// wait for the command of every tick, a truth row at 100 Hz, then the vehicle's step
/// under the board's actuators.
fn fly(
    r: &SilRun,
    wires: &mut Wires,
    sim: &mut SimVehicle,
    board: &mut BoardSide,
    truth: &mut TruthWriter,
    max_tilt: &mut f64,
    start: Instant,
) -> Result<()> {
    let cfg = &r.config;
    let cut_at = r.position.as_ref().and_then(|p| p.cut_at);
    let bad_pose_at = r.position.as_ref().and_then(|p| p.bad_pose_at);
    let attack = r.position.as_ref().and_then(|p| p.attack);
    let mut far_future_sent = false;
    let fault_at = first_fault(&r.faults, cut_at);
    let tick_steps = tick_steps(cfg);
    let mut n_steps = (r.duration / STEP).round() as u64;
    if r.lockstep {
        // end on a tick, where the flight program sees its duration reached
        n_steps = n_steps.div_ceil(tick_steps) * tick_steps;
    }
    let (mut from_flight, mut bytes, mut bad_pose_sent) = (Vec::new(), Vec::new(), false);
    let mut killed = false;
    for k in 0..=n_steps {
        let t = k as f64 * STEP;
        if !r.lockstep {
            let el = start.elapsed().as_secs_f64();
            if el < t {
                std::thread::sleep(Duration::from_secs_f64(t - el));
            }
        }
        let s = sim.vehicle.plant.state;
        let e = Euler::from_rotation(&s.r);
        if s.xi.z > 0.05 {
            *max_tilt = max_tilt.max(e.phi.abs().max(e.theta.abs()).to_degrees());
        }
        bytes.clear();
        sim.imu(&mut bytes);
        if !past(r.faults.imu_stop_at, t) {
            wires.imu(&bytes);
        }
        bytes.clear();
        sim.lidar(past(r.faults.lidar_invalid_at, t), &mut bytes);
        if !past(r.faults.lidar_stop_at, t) {
            wires.lidar(&bytes);
        }
        // the optical-flow + range module (MSP v2) on its pty
        if let Some(mut reading) = sim.flow_reading() {
            if !past(cut_at, t) {
                match attack.filter(|(at, _)| t >= *at).map(|a| a.1) {
                    Some(Attack::FlowRangeMm(mm)) => {
                        reading.distance_mm = mm;
                        reading.range_quality = 255;
                    }
                    Some(Attack::FlowStuck) => {
                        (reading.motion_x, reading.motion_y) = (0, 0);
                        reading.flow_quality = 255;
                    }
                    _ => {}
                }
                wires.flow(&msp_frames(&reading));
            }
        }
        // motion capture over loopback UDP, once the flight program runs (it has bound)
        if sim.has_mocap() && wires.flight_spoke && !past(cut_at, t) {
            for mut pose in sim.mocap() {
                if past(bad_pose_at, t) && !bad_pose_sent {
                    pose.position.x = f64::NAN;
                    bad_pose_sent = true;
                }
                let mut system_id = 1;
                match attack.filter(|(at, _)| t >= *at) {
                    Some((at, Attack::MocapSpoof(ramp))) => {
                        pose.position.x += ramp * (t - at);
                        system_id = 2;
                    }
                    Some((_, Attack::MocapFarFuture)) if !far_future_sent => {
                        pose.t_usec = u64::MAX;
                        far_future_sent = true;
                    }
                    _ => {}
                }
                wires.mocap(&pose, system_id);
            }
        }
        if past(r.faults.kill_flight_at, t) && !killed {
            wires.kill_flight();
            killed = true;
        }
        // the board core: its reports (status, heartbeat, arm switch at 50 Hz) out
        let pilot_at = (!r.auto_arm).then_some(r.arm_at);
        let out = board.before_command(t, pilot_at, &sim.vehicle.plant);
        let board_tx = !past(r.faults.heartbeat_stop_at, t);
        if board_tx {
            wires.board(&out);
        }
        if k == n_steps {
            if r.lockstep && !killed {
                // the last clock: the flight program reaches its duration and stops
                let _ = wires.sync(t);
            }
            return Ok(());
        }
        // actuator commands from the flight computer, into the board core
        from_flight.clear();
        if r.lockstep && k % tick_steps == 0 && !killed {
            wires.sync(t)?;
            wires.wait_command(t, &mut from_flight)?;
        } else if !killed {
            wires.read_board(&mut from_flight);
        }
        let out = board.after_command(t, &from_flight, fault_at);
        if board_tx {
            wires.board(&out);
        }
        if k % TRUTH_STEPS == 0 {
            let b = sim.vehicle.sensors.gyro_bias();
            let a = sim.vehicle.plant.actuators;
            truth.serialize(TruthRow {
                t,
                x: s.xi.x,
                y: s.xi.y,
                z: s.xi.z,
                v_z: s.v.z,
                phi: e.phi,
                theta: e.theta,
                psi: e.psi,
                f_l: a.f_l,
                f_r: a.f_r,
                beta_l: a.beta_l,
                beta_r: a.beta_r,
                esc_l_us: board.esc_us()[0],
                esc_r_us: board.esc_us()[1],
                armed: board.running() as u8,
                bias_x: b.x,
                bias_y: b.y,
                bias_z: b.z,
            })?;
        }
        sim.step(t, STEP, board.actuators())?;
        if !r.lockstep && !killed {
            wires.exited_early()?;
        }
    }
    Ok(())
}

/// The bytes a flow + range module sends for one simulated reading: the optical-flow frame
/// then the rangefinder frame (both `'<'`, flags 0).
pub fn msp_frames(reading: &vehicle::flow::FlowReading) -> Vec<u8> {
    let mut b = drone::msp::OpticalFlow {
        quality: reading.flow_quality,
        motion_x: reading.motion_x,
        motion_y: reading.motion_y,
    }
    .frame()
    .encode()
    .unwrap_or_default();
    b.extend(
        drone::msp::Rangefinder {
            quality: reading.range_quality,
            distance_mm: reading.distance_mm,
        }
        .frame()
        .encode()
        .unwrap_or_default(),
    );
    b
}

/// The flight program to run: `BICOPTER_FLIGHT` (with `BICOPTER_QEMU` before it, e.g.
/// `qemu-aarch64 -L /usr/aarch64-linux-gnu`), or the native binary next to this one.
pub fn flight_command(native: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::env::var("BICOPTER_QEMU")
        .ok()
        .map(|q| q.split_whitespace().map(String::from).collect())
        .unwrap_or_default();
    v.push(std::env::var("BICOPTER_FLIGHT").unwrap_or_else(|_| native.display().to_string()));
    v
}
