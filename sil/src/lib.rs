//! Software in the loop: the plant (eqs. 6-7, RKMK4, ground contact, motor lag and servo
//! rate limit) and the sensor models of the `vehicle` crate run on the host, in real time
//! or in lockstep, behind the real byte protocols on pseudo-terminals. With the realistic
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

use anyhow::{bail, Context, Result};
use controller::allocation::{forward, Actuators};
use controller::so3::{rot_x, Euler, Vec3};
use drone::board::{self, Message};
use drone::config::{Config, PositionSource};
use drone::mocap::{encode_pose, MocapPose, MocapSource};
use drone::msp::SensorFrame;
use drone::tfmini;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};
use vehicle::dynamics::{ActuatorModel, Input, Plant, RigidBodyState};
use vehicle::flow::{FlowConfig, FlowSensor, FlowTruth};
use vehicle::mocap::{MocapConfig, MocapModel, MocapSample};
use vehicle::profile::{DelayLine, Realistic, ServoModel, Unit};
use vehicle::sensors::{MagneticModel, Readings, SensorModel, SensorNoise, Truth};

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
    /// Left ESC pulse received from the flight program (us).
    pub esc_l_us: u16,
    /// Right ESC pulse (us).
    pub esc_r_us: u16,
    /// 1 while the board reports the motors armed.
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

/// The position source the SIL emulates (issue 10).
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
}

impl SilPosition {
    /// The sensor models' defaults for `source`, nothing cut.
    pub fn new(source: PositionSource) -> Self {
        Self {
            source,
            flow: FlowConfig::default(),
            mocap: MocapConfig::default(),
            flow_mount_m: 0.10,
            cut_at: None,
            bad_pose_at: None,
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
    /// Faults.
    pub faults: SilFaults,
    /// Sensor noise (LSM9DS1-like by default, gyro bias zero: see the README on estimator
    /// mode). Ignored with a realistic `profile`, which draws the unit's errors.
    pub noise: SensorNoise,
    /// The realistic vehicle profile (None: the ideal vehicle with `noise`, the former SIL).
    pub profile: Option<Realistic>,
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
    /// The first time (s) after a fault at which the board received motors-off.
    pub motors_off_at: Option<f64>,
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

static PTY_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(()); // TTYPort::pair is not thread-safe

fn pty() -> Result<(serialport::TTYPort, serialport::TTYPort, String)> {
    let _g = PTY_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (mut m, s) = serialport::TTYPort::pair().context("cannot create a pseudo-terminal")?;
    serialport::SerialPort::set_timeout(&mut m, Duration::from_millis(0)).ok();
    let name = serialport::SerialPort::name(&s).context("pty without a name")?;
    Ok((m, s, name))
}

fn sigint(child: &Child) {
    // SAFETY: sending a signal to our own child's pid has no memory-safety preconditions.
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGINT);
    }
}

/// Runs the SIL: spawns the flight binary on the three ptys, simulates (real time or
/// lockstep), stops the flight binary at the end, and writes `truth.csv`.
pub fn run(r: &SilRun) -> Result<SilSummary> {
    if !(r.duration.is_finite() && r.duration > 0.0 && r.duration <= 3600.0) {
        bail!("duration {} s: must be finite and in (0, 3600]", r.duration);
    }
    if !(r.arm_at.is_finite() && r.arm_at >= 0.0) {
        bail!("arm_at {} s: must be finite and >= 0", r.arm_at);
    }
    if let Some(p) = &r.profile {
        p.validate()
            .map_err(|e| anyhow::anyhow!("realistic profile: {e}"))?;
    }
    std::fs::create_dir_all(&r.out)
        .with_context(|| format!("cannot create {}", r.out.display()))?;
    let cfg = &r.config;
    let source = r
        .position
        .as_ref()
        .map_or(PositionSource::None, |p| p.source);
    if source != cfg.position.source {
        bail!(
            "the SIL emulates position source {:?} but the flight configuration has [position] source = {:?}",
            source.name(),
            cfg.position.source.name()
        );
    }
    if let Some(p) = &r.position {
        p.flow
            .validate()
            .map_err(|e| anyhow::anyhow!("flow model: {e}"))?;
        p.mocap
            .validate()
            .map_err(|e| anyhow::anyhow!("mocap model: {e}"))?;
        if !(p.flow_mount_m.is_finite() && (0.0..=1.0).contains(&p.flow_mount_m)) {
            bail!(
                "flow_mount_m {} m: must be finite and in [0, 1]",
                p.flow_mount_m
            );
        }
        for (n, v) in [("cut_at", p.cut_at), ("bad_pose_at", p.bad_pose_at)] {
            if let Some(x) = v {
                if !(x.is_finite() && x >= 0.0) {
                    bail!("{n} {x} s: must be finite and >= 0");
                }
            }
        }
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
    let truth_path = r.out.join("truth.csv");
    // streamed in place (flushed on every exit) so a stopped run keeps every row so far; the
    // header first, so a run that fails before its first row still leaves one
    let mut truth =
        csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(std::io::BufWriter::new(
                std::fs::File::create(&truth_path)
                    .with_context(|| format!("cannot create {}", truth_path.display()))?,
            ));
    truth.write_record(truth_header())?;
    truth.flush()?;
    let (mut imu_m, _imu_s, imu_path) = pty()?;
    let (mut lidar_m, _lidar_s, lidar_path) = pty()?;
    let (mut board_m, _board_s, board_path) = pty()?;
    // the position source: a fourth pty, or a UDP socket on loopback (the flight binds the
    // port picked here; the simulator sends only once the flight program has spoken)
    let mut flow_pty = None;
    let mut mocap_tx = None;
    let mut extra_args: Vec<String> = Vec::new();
    match source {
        PositionSource::None => {}
        PositionSource::Flow => {
            let (m, s, path) = pty()?;
            extra_args.extend(["--flow".to_string(), path]);
            flow_pty = Some((m, s));
        }
        PositionSource::Mocap => {
            let port = std::net::UdpSocket::bind("127.0.0.1:0")
                .and_then(|s| s.local_addr())
                .context("cannot pick a loopback UDP port")?
                .port();
            let tx = std::net::UdpSocket::bind("127.0.0.1:0")
                .context("cannot bind the motion-capture sender")?;
            let to: std::net::SocketAddr = ([127, 0, 0, 1], port).into();
            extra_args.extend(["--mocap".to_string(), to.to_string()]);
            mocap_tx = Some((tx, to));
        }
    }
    let flight_log = r.out.join("flight.csv");
    let (prog, lead) = r.flight.split_first().context("no flight program given")?;
    let mut cmd = Command::new(prog);
    cmd.args(lead)
        .args([
            "--imu",
            &format!("stream:{imu_path}"),
            "--lidar",
            &lidar_path,
            "--board",
            &board_path,
            "--log",
        ])
        .arg(&flight_log);
    if let Some(c) = &r.config_path {
        cmd.arg("--config").arg(c);
    }
    cmd.args(&extra_args);
    if r.lockstep {
        cmd.arg("--lockstep")
            .arg("--duration")
            .arg(format!("{}", r.duration));
    }
    let mut child = cmd
        .stderr(std::process::Stdio::piped())
        .spawn()
        .with_context(|| format!("cannot start the flight program {prog}"))?;

    let mut plant = Plant::new(cfg.vehicle, RigidBodyState::default());
    plant.ground = Some(0.0);
    plant.actuator_model = unit.actuators;
    plant.disturbance.drag = unit.drag;
    plant.settle();
    let servo: ServoModel = unit.servo;
    let mut sensors = SensorModel::new(
        cfg.vehicle.g,
        Vec3::zeros(),
        unit.noise,
        MagneticModel::default(),
        r.seed,
    );
    let mut rng = vehicle::rng::Rng::new(r.seed ^ 0xA5A5);
    let mut flow_sensor = match &r.position {
        Some(p) if p.source == PositionSource::Flow => Some(
            FlowSensor::new(p.flow, r.seed ^ 0xF10F)
                .map_err(|e| anyhow::anyhow!("flow model: {e}"))?,
        ),
        _ => None,
    };
    let mut mocap_model = match &r.position {
        Some(p) if p.source == PositionSource::Mocap => Some(
            MocapModel::new(p.mocap, r.seed ^ 0x30CA)
                .map_err(|e| anyhow::anyhow!("mocap model: {e}"))?,
        ),
        _ => None,
    };
    let flow_mount = r.position.as_ref().map_or(0.0, |p| p.flow_mount_m);
    let cut_at = r.position.as_ref().and_then(|p| p.cut_at);
    let bad_pose_at = r.position.as_ref().and_then(|p| p.bad_pose_at);
    let (mut flow_bytes, mut mocap_datagrams, mut bad_pose_sent) = (0u64, 0u64, false);
    let mut mocap_out: Vec<MocapSample> = Vec::new();
    let mut flight_spoke = false;
    let mut mocap_seq = 0u8;
    let mut parser = board::Parser::default();
    let mut msgs = Vec::new();
    let mut cmd_act = Actuators::default();
    // sensor latency and the servo bus: values released on the 1 ms grid after their delay
    let mut imu_line: DelayLine<Readings, 256> = DelayLine::default();
    let mut lidar_line: DelayLine<tfmini::Frame, 256> = DelayLine::default();
    let mut servo_line: DelayLine<[u16; 2], 256> = DelayLine::default();
    let mut servo_goal = [cfg.servos.units(0, 0.0), cfg.servos.units(1, 0.0)];
    let (mut esc, mut armed) = ([cfg.esc.stop_us; 2], false);
    let (mut was_armed, mut motors_off_at) = (false, None::<f64>);
    let fault_at = [
        r.faults.imu_stop_at,
        r.faults.lidar_stop_at,
        r.faults.heartbeat_stop_at,
        r.faults.lidar_invalid_at,
        cut_at,
    ]
    .into_iter()
    .flatten()
    .reduce(f64::min);
    let (mut max_tilt, mut seq) = (0.0f64, 0u32);
    let (mut lidar_bytes, mut board_bytes) = (0u64, 0u64);
    // the pilot's switch (on?, when it last moved) and the board's pre-arm display
    let (mut pilot, mut prearm) = ((false, f64::NEG_INFINITY), 1u8);
    let h = 1e-3;
    let start = Instant::now();
    let mut buf = [0u8; 1024];
    // lockstep: one clock message and one command per control tick, on the 1 ms grid
    let tick_steps = (cfg.vehicle.control_period() / h).round().max(1.0) as u64;
    if r.lockstep && ((tick_steps as f64) * h - cfg.vehicle.control_period()).abs() > 1e-9 {
        bail!(
            "lockstep needs a control period that is a whole number of ms; control_rate_hz = {} gives {} s",
            cfg.vehicle.control_rate_hz,
            cfg.vehicle.control_period()
        );
    }
    let mut n_steps = (r.duration / h).round() as u64;
    if r.lockstep {
        // end on a tick, where the flight program sees its duration reached
        n_steps = n_steps.div_ceil(tick_steps) * tick_steps;
    }
    let exited_early = |child: &mut Child, truth: &mut TruthWriter| -> Result<()> {
        if let Ok(Some(status)) = child.try_wait() {
            truth.flush()?;
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                let _ = e.read_to_string(&mut err);
            }
            bail!("the flight program exited early ({status}): {err}");
        }
        Ok(())
    };
    for k in 0..=n_steps {
        let t = k as f64 * h;
        if !r.lockstep {
            let el = start.elapsed().as_secs_f64();
            if el < t {
                std::thread::sleep(Duration::from_secs_f64(t - el));
            }
        }
        let s = plant.state;
        let e = Euler::from_rotation(&s.r);
        if s.xi.z > 0.05 {
            max_tilt = max_tilt.max(e.phi.abs().max(e.theta.abs()).to_degrees());
        }
        let past = |x: Option<f64>| x.is_some_and(|ft| t >= ft);
        // IMU at 200 Hz, delivered after its latency (+ jitter)
        if k % 5 == 0 {
            let w = forward(&plant.params, &plant.actuators);
            let j = Vec3::from(plant.params.inertia);
            let (mut omega, mut omega_dot, accel) = if plant.is_resting() {
                (Vec3::zeros(), Vec3::zeros(), Vec3::zeros())
            } else {
                (
                    s.omega,
                    (w.torque - s.omega.cross(&j.component_mul(&s.omega))).component_div(&j),
                    plant.acceleration(&s, &w.force),
                )
            };
            let mut rr = s.r;
            if let Some((a, b)) = r.faults.rock {
                if t >= a && t < b {
                    let wn = 2.0 * std::f64::consts::PI;
                    let amp = 6f64.to_radians();
                    rr = s.r * rot_x(amp * (wn * t).sin());
                    omega += Vec3::new(amp * wn * (wn * t).cos(), 0.0, 0.0);
                    omega_dot += Vec3::new(-amp * wn * wn * (wn * t).sin(), 0.0, 0.0);
                }
            }
            let rd = sensors.sample(
                &Truth {
                    r: rr,
                    omega,
                    omega_dot,
                    accel,
                },
                5e-3,
            );
            let jitter = unit.imu_jitter_s * rng.uniform();
            imu_line.push(t + unit.imu_latency_s + jitter, rd);
        }
        while let Some(rd) = imu_line.pop_due(t) {
            if !past(r.faults.imu_stop_at) {
                let f = |v: Vec3| [v.x as f32, v.y as f32, v.z as f32];
                let _ = imu_m.write_all(
                    &Message::Imu {
                        acc: f(rd.acc),
                        gyro: f(rd.gyro),
                        mag: f(rd.mag),
                    }
                    .encode(),
                );
            }
        }
        // lidar at 100 Hz, after its latency
        if k % 10 == 0 {
            let c = s.r[(2, 2)];
            let frame = if past(r.faults.lidar_invalid_at) || c < 0.5 {
                tfmini::Frame {
                    dist_cm: 0xFFFF,
                    strength: 40,
                    temp_raw: 2248,
                }
            } else {
                let hcm = ((s.xi.z.max(0.0) / c + 0.005 * rng.normal()) * 100.0)
                    .round()
                    .clamp(0.0, 1200.0);
                tfmini::Frame {
                    dist_cm: hcm as u16,
                    strength: 900,
                    temp_raw: 2248,
                }
            };
            lidar_line.push(t + unit.lidar_latency_s, frame);
        }
        while let Some(frame) = lidar_line.pop_due(t) {
            if !past(r.faults.lidar_stop_at) {
                lidar_bytes += write_counted(&mut lidar_m, &frame.encode());
            }
        }
        // the optical-flow + range module (MSP v2) on its pty
        if let (Some(fs), Some((m, _))) = (flow_sensor.as_mut(), flow_pty.as_mut()) {
            let truth = FlowTruth {
                r: s.r,
                omega: s.omega,
                v_world: s.v,
                height_m: s.xi.z.max(0.0) + flow_mount,
            };
            if let Some(reading) = fs.sample((t * 1e6).round() as u64, &truth) {
                if !past(cut_at) {
                    flow_bytes += write_counted(m, &msp_frames(&reading));
                }
            }
        }
        // motion capture over loopback UDP, once the flight program runs (it has bound)
        if let (Some(mm), Some((tx, to))) = (mocap_model.as_mut(), mocap_tx.as_ref()) {
            mm.step(t, s.xi, s.r, &mut mocap_out);
            let header = |seq: u8| mavlink::MavHeader {
                system_id: 1,
                component_id: 197,
                sequence: seq,
            };
            for smp in mocap_out.drain(..) {
                if !flight_spoke || past(cut_at) {
                    continue;
                }
                let mut position = smp.position;
                if past(bad_pose_at) && !bad_pose_sent {
                    position.x = f64::NAN;
                    bad_pose_sent = true;
                }
                let pose = MocapPose {
                    t_usec: (smp.t_capture * 1e6).round() as u64,
                    position,
                    attitude: Some(smp.r),
                    source: MocapSource::AttPosMocap,
                };
                mocap_seq = mocap_seq.wrapping_add(1);
                if tx
                    .send_to(&encode_pose(&pose, header(mocap_seq)), to)
                    .is_ok()
                {
                    mocap_datagrams += 1;
                }
            }
        }
        // board: status + heartbeat + arm switch at 50 Hz
        if k % 20 == 0 && !past(r.faults.heartbeat_stop_at) {
            seq += 1;
            let mut out = Message::Heartbeat { seq }.encode().to_vec();
            let pos = |i: usize, b: f64| cfg.servos.units(i, b);
            out.extend_from_slice(
                &Message::Status {
                    battery_mv: 22_200,
                    servo_pos: [
                        pos(0, plant.actuators.beta_l),
                        pos(1, plant.actuators.beta_r),
                    ],
                    servo_err: [0, 0],
                    esc_us: esc,
                }
                .encode(),
            );
            if t >= r.arm_at {
                // the pilot: switch on when the board shows "ready"; after a refusal (still
                // calibrating, or no arming within 0.5 s) off, and on again once ready.
                // Once the vehicle has flown the switch stays on (no re-arm after a failsafe).
                if !was_armed {
                    if pilot.0 && !armed && (prearm != 0 || t - pilot.1 > 0.5) {
                        pilot = (false, t);
                    } else if !pilot.0 && prearm == 0 && t - pilot.1 >= 0.1 {
                        pilot = (true, t);
                    }
                }
                out.extend_from_slice(&Message::ArmSwitch { arm: pilot.0 }.encode());
            }
            board_bytes += write_counted(&mut board_m, &out);
        }
        if k == n_steps {
            if r.lockstep {
                // the last clock: the flight program reaches its duration and stops
                let sync = Message::Sync {
                    t_us: (t * 1e6).round() as u64,
                    lidar_bytes,
                    board_bytes,
                    flow_bytes,
                    mocap_datagrams,
                };
                let _ = imu_m.write_all(&sync.encode());
            }
            break;
        }
        // actuator commands from the flight computer
        let mut got_command = false;
        if r.lockstep && k % tick_steps == 0 {
            let sync = Message::Sync {
                t_us: (t * 1e6).round() as u64,
                lidar_bytes,
                board_bytes,
                flow_bytes,
                mocap_datagrams,
            };
            imu_m
                .write_all(&sync.encode())
                .context("IMU stream write")?;
            let t_wait = Instant::now();
            while !got_command {
                if let Ok(n) = board_m.read(&mut buf) {
                    parser.feed_into(&buf[..n], &mut msgs);
                }
                got_command = msgs.iter().any(|m| matches!(m, Message::Actuators { .. }));
                if !got_command {
                    std::thread::sleep(Duration::from_micros(20));
                    exited_early(&mut child, &mut truth)?;
                    if t_wait.elapsed() > Duration::from_secs(20) {
                        let _ = child.kill();
                        bail!("lockstep: no command from the flight program for 20 s at t = {t} s");
                    }
                }
            }
        } else if let Ok(n) = board_m.read(&mut buf) {
            parser.feed_into(&buf[..n], &mut msgs);
        }
        flight_spoke |= !msgs.is_empty();
        for m in msgs.drain(..) {
            if let Message::PreArm { status } = m {
                prearm = status;
            }
            if let Message::Actuators {
                esc_us,
                servo,
                armed: a,
            } = m
            {
                esc = esc_us;
                armed = a;
                servo_line.push(t + unit.servo_bus_delay_s, servo);
                if a {
                    was_armed = true;
                } else if was_armed && motors_off_at.is_none() && fault_at.is_some_and(|ft| t >= ft)
                {
                    motors_off_at = Some(t);
                }
            }
        }
        while let Some(g) = servo_line.pop_due(t) {
            servo_goal = g;
        }
        let f = |i: usize| if armed { cfg.esc.thrust(esc[i]) } else { 0.0 };
        cmd_act = Actuators {
            f_l: f(0),
            f_r: f(1),
            beta_l: servo.target(cfg.servos.beta(0, servo_goal[0]), plant.actuators.beta_l),
            beta_r: servo.target(cfg.servos.beta(1, servo_goal[1]), plant.actuators.beta_r),
        };
        plant.step(&Input::Actuators(cmd_act), h);
        if k % 10 == 0 {
            let b = sensors.gyro_bias();
            let a = plant.actuators;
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
                esc_l_us: esc[0],
                esc_r_us: esc[1],
                armed: armed as u8,
                bias_x: b.x,
                bias_y: b.y,
                bias_z: b.z,
            })?;
        }
        if !r.lockstep {
            exited_early(&mut child, &mut truth)?;
        }
    }
    let _ = cmd_act;
    truth.flush()?;
    if !r.lockstep {
        sigint(&child);
    }
    let t_wait = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait()? {
            break Some(s);
        }
        // keep draining the board so the child's final stop commands are not blocked
        let _ = board_m.read(&mut buf);
        if t_wait.elapsed() > Duration::from_secs(10) {
            sigint(&child);
        }
        if t_wait.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            break child.wait().ok();
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    let s = plant.state;
    let b = sensors.gyro_bias();
    Ok(SilSummary {
        final_z: s.xi.z,
        max_tilt_deg: max_tilt,
        xy_drift: s.xi.xy().norm(),
        motors_off_at,
        fault_at,
        flight_exit: status.and_then(|s| s.code()),
        flight_stderr: err,
        gyro_bias: [b.x, b.y, b.z],
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Writes what the port takes (a full pty drops the rest, as a UART would); returns the
/// count, so that the lockstep totals are what was really sent.
fn write_counted(port: &mut serialport::TTYPort, bytes: &[u8]) -> u64 {
    let mut done = 0;
    while done < bytes.len() {
        match port.write(&bytes[done..]) {
            Ok(0) | Err(_) => break,
            Ok(n) => done += n,
        }
    }
    done as u64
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
