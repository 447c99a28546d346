//! The flight binary's I/O: the lidar and flight-board UARTs, the IMU (LSM9DS1 over I2C on
//! the Pi, or the SIL's sample stream on a pty), and the real-time 50 Hz loop on absolute
//! deadlines with a CSV log of every cycle.

use crate::board::{self, Message};
use crate::config::{Config, PositionSource};
use crate::error::{refuse, Error, Result};
use crate::flight::{Cause, FlightCore, Mode, PositionCounters};
use crate::log::Track;
pub use crate::log::{LogRow, LOG_COLUMNS};
use crate::mission::Mission;
use crate::mocap::{MocapCounters, MocapReceiver};
use crate::msp;
use crate::tfmini;
use crate::uart::Uart;
use std::io::{BufWriter, Read, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Where IMU samples come from.
pub enum ImuSource {
    /// The LSM9DS1 on an I2C bus (flight).
    I2c(Box<imu::Lsm9ds1<imu::DynI2c>>),
    /// Samples framed as `Message::Imu` on a serial port (the SIL; the only transport that
    /// differs from flight).
    Stream(Uart, Box<board::Parser>),
}

fn open_uart(path: &str, baud: u32, what: &str) -> Result<Uart> {
    Uart::open(path, baud).map_err(Error::port(format!(
        "cannot open the {what} port {path} (connected? permission: dialout group?)"
    )))
}

impl ImuSource {
    /// `i2c:/dev/i2c-1` or `stream:/dev/pts/N`.
    pub fn open(spec: &str) -> Result<Self> {
        if let Some(path) = spec.strip_prefix("i2c:") {
            let bus = imu::linux::open_dyn(path).map_err(Error::Imu)?;
            return Ok(ImuSource::I2c(Box::new(
                imu::Lsm9ds1::new(bus, imu::Config::default()).map_err(Error::Imu)?,
            )));
        }
        if let Some(path) = spec.strip_prefix("stream:") {
            return Ok(ImuSource::Stream(
                open_uart(path, 921_600, "IMU stream")?,
                Box::default(),
            ));
        }
        refuse!("--imu {spec:?}: use i2c:/dev/i2c-N (flight) or stream:/dev/pts/N (SIL)")
    }

    /// Reads the samples waiting (real time; the newest 64), for [`feed_samples`].
    fn poll(&mut self, buf: &mut [u8], msgs: &mut Vec<Message>) -> Result<Samples> {
        let mut samples: [[f64; 9]; 64] = [[0.0; 9]; 64];
        let mut n = 0;
        match self {
            ImuSource::I2c(dev) => {
                let r = dev.read().map_err(Error::Imu)?;
                samples[0] = flat(r.acc, r.gyro, r.mag);
                n = 1;
            }
            ImuSource::Stream(port, parser) => {
                drain(port, buf, |b| parser.feed_into(b, msgs))?;
                for m in msgs.drain(..) {
                    if let Message::Imu { acc, gyro, mag } = m {
                        if n == samples.len() {
                            // keep the newest, as the core's inbox does
                            samples.copy_within(1.., 0);
                            n -= 1;
                        }
                        samples[n] =
                            flat(acc.map(f64::from), gyro.map(f64::from), mag.map(f64::from));
                        n += 1;
                    }
                }
            }
        }
        Ok((samples, n))
    }
}

/// The IMU samples of one tick, waiting to be fed (the newest 64; the core dates them).
type Samples = ([[f64; 9]; 64], usize);

fn flat(acc: [f64; 3], gyro: [f64; 3], mag: [f64; 3]) -> [f64; 9] {
    [
        acc[0], acc[1], acc[2], gyro[0], gyro[1], gyro[2], mag[0], mag[1], mag[2],
    ]
}

/// Hands `samples` to the core (the tick dates them evenly over its interval).
fn feed_samples(core: &mut FlightCore, samples: &[[f64; 9]]) {
    for s in samples {
        core.on_imu_arrays([s[0], s[1], s[2]], [s[3], s[4], s[5]], [s[6], s[7], s[8]]);
    }
}

/// Reads what is waiting on a (non-blocking) port; returns the byte count.
fn drain(port: &mut Uart, buf: &mut [u8], mut f: impl FnMut(&[u8])) -> Result<u64> {
    let mut total = 0u64;
    loop {
        match port.read(buf) {
            Ok(0) => return Ok(total),
            Ok(n) => {
                f(&buf[..n]);
                total += n as u64;
                if n < buf.len() {
                    return Ok(total);
                }
            }
            Err(e)
                if e.kind() == std::io::ErrorKind::TimedOut
                    || e.kind() == std::io::ErrorKind::WouldBlock
                    || e.kind() == std::io::ErrorKind::Interrupted =>
            {
                return Ok(total)
            }
            Err(e) => return Err(Error::port("port read")(e)),
        }
    }
}

/// The open devices.
pub struct Ports {
    /// IMU.
    pub imu: ImuSource,
    lidar: Uart,
    lidar_parser: tfmini::Parser,
    board: Uart,
    board_parser: board::Parser,
    lidar_read: u64,
    board_read: u64,
    flow: Option<(Uart, msp::Parser)>,
    flow_read: u64,
    mocap: Option<MocapReceiver>,
    mocap_seen: MocapCounters,
    /// The ground station's link (`[telemetry]`), if enabled.
    pub telemetry: Option<crate::telemetry::Telemetry>,
}

impl Ports {
    /// Opens the IMU source, the TFmini-S (115200) and the flight board (115200).
    pub fn open(imu: &str, lidar: &str, board: &str) -> Result<Self> {
        Ok(Self {
            imu: ImuSource::open(imu)?,
            lidar: open_uart(lidar, 115_200, "lidar")?,
            lidar_parser: tfmini::Parser::default(),
            board: open_uart(board, 115_200, "flight board")?,
            board_parser: board::Parser::default(),
            lidar_read: 0,
            board_read: 0,
            flow: None,
            flow_read: 0,
            mocap: None,
            mocap_seen: MocapCounters::default(),
            telemetry: None,
        })
    }

    /// Opens the telemetry link of `cfg` if `[telemetry] enabled`, with the parameter table
    /// of `cfg` persisted next to `config_path` (the file it was read from, if any). Call
    /// before flying.
    pub fn open_telemetry(&mut self, cfg: &Config, config_path: Option<&Path>) -> Result<()> {
        if !cfg.telemetry.enabled {
            return Ok(());
        }
        let params =
            crate::params::Params::new(cfg.clone(), config_path.map(crate::params::overlay_path))?;
        let flow = (cfg.position.source == PositionSource::Flow)
            .then_some((cfg.position.flow_rate_hz, cfg.position.flow_counts_per_deg));
        let t = crate::telemetry::Telemetry::open(&cfg.telemetry, params, flow)?;
        if let Some(a) = t.local_addr() {
            eprintln!(
                "telemetry: MAVLink 2 to {} from {a} (system {})",
                cfg.telemetry.address, cfg.telemetry.system_id
            );
        }
        self.telemetry = Some(t);
        Ok(())
    }

    /// Opens the position source of `p`: the flow module's UART (`flow_port`, or `flow`
    /// if given) or the motion-capture socket (`mocap_bind`, or `mocap` if given). Nothing
    /// for `source = "none"`. Call before flying: the motors move only once every port is
    /// open.
    pub fn open_position(
        &mut self,
        p: &crate::config::Position,
        flow: Option<&str>,
        mocap: Option<&str>,
    ) -> Result<()> {
        match p.source {
            PositionSource::None => {}
            PositionSource::Flow => {
                let path = flow.unwrap_or(&p.flow_port);
                self.flow = Some((
                    open_uart(path, p.flow_baud, "optical-flow")?,
                    msp::Parser::default(),
                ));
            }
            PositionSource::Mocap => {
                let addr = mocap.unwrap_or(&p.mocap_bind);
                let socket = std::net::UdpSocket::bind(addr).map_err(Error::port(format!(
                    "cannot bind the motion-capture socket {addr}"
                )))?;
                let mut rx = MocapReceiver::from_socket(socket, p.mocap_pin()?)
                    .map_err(Error::port(format!("motion-capture socket {addr}")))?;
                if let Some(key) = &p.mocap_signing_key {
                    rx = rx.with_signing(
                        crate::mocap::SigningKey::load(key).map_err(Error::SigningKey)?,
                    );
                }
                self.mocap = Some(rx);
            }
        }
        Ok(())
    }
}

/// Lockstep: polls the motion-capture socket until `target` datagrams in total have arrived.
fn read_datagrams_to(rx: &mut MocapReceiver, target: u64, stop: &AtomicBool) -> Result<()> {
    let t0 = Instant::now();
    while rx.counters().datagrams < target {
        rx.poll(64).map_err(Error::port("motion-capture socket"))?;
        if rx.counters().datagrams >= target || stop.load(Ordering::Relaxed) {
            break;
        }
        if t0.elapsed() > Duration::from_millis(LOCKSTEP_TIMEOUT_MS as u64) {
            return Err(Error::Lockstep(format!(
                "the simulator sent {target} motion-capture datagrams, {} arrived",
                rx.counters().datagrams
            )));
        }
        std::thread::sleep(Duration::from_micros(50));
    }
    Ok(())
}

/// What a flight did.
#[derive(Clone, Debug)]
pub struct Summary {
    /// Cycles run.
    pub cycles: u64,
    /// Deadlines missed.
    pub overruns: u64,
    /// The mode at the end (before the final disarm).
    pub final_mode: Mode,
    /// Failsafes that fired, with their time.
    pub failsafes: Vec<(f64, Cause)>,
    /// Board link counters.
    pub board: links::Counters,
    /// Lidar frames with a bad checksum, invalid readings.
    pub lidar_errors: (u64, u64),
    /// Median compute time of a cycle (us): estimator + control + allocation + encoding.
    pub compute_us_p50: f64,
    /// Readings the core's inbox dropped (more in one tick than it holds).
    pub inbox_dropped: u64,
    /// Position control: source counters (`None` without a source).
    pub position: Option<PositionCounters>,
    /// Motion capture: datagrams, poses accepted, rejected by validation, from other
    /// senders, repeated, and the sender's clock resets.
    pub mocap: Option<MocapCounters>,
    /// Flow link: MSP frames with a bad CRC, oversize headers.
    pub flow_errors: Option<(u64, u64)>,
    /// When the position failsafe's descent started.
    pub position_failsafe_at: Option<f64>,
    /// When the vehicle landed (mission or failsafe) and stopped its motors.
    pub landed_at: Option<f64>,
}

/// How the loop keeps time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Clock {
    /// The Pi: absolute deadlines on the monotonic clock.
    RealTime,
    /// The SIL: simulated time carried by `Sync` messages on the IMU stream; each tick
    /// waits for the simulator's clock and data, and the simulator waits for the command.
    Lockstep,
}

/// Lockstep: no clock from the simulator for this long (wall time) is an error.
const LOCKSTEP_TIMEOUT_MS: i32 = 20_000;

/// Lockstep: a port that polls readable this many times in a row without giving a byte
/// has been hung up (a terminal whose other end closed polls readable for ever).
const HUNG_UP_POLLS: u32 = 100;

/// Counts readable polls that gave no byte; an error naming `port` once they reach
/// [`HUNG_UP_POLLS`], so that a hung-up simulator ends the flight program instead of
/// spinning on its terminal.
fn no_progress(idle: &mut u32, got: usize, port: &Uart) -> Result<()> {
    if got > 0 {
        *idle = 0;
        return Ok(());
    }
    *idle += 1;
    if *idle >= HUNG_UP_POLLS {
        return Err(Error::Lockstep(format!(
            "{} hung up (readable {HUNG_UP_POLLS} times without a byte)",
            port.path()
        )));
    }
    Ok(())
}

/// A lockstep clock message: the time and what the simulator had sent by then.
#[derive(Clone, Copy, Debug)]
struct SyncClock {
    t: f64,
    lidar_bytes: u64,
    board_bytes: u64,
    flow_bytes: u64,
    mocap_datagrams: u64,
}

/// Lockstep: reads the IMU stream until the clock reaches `deadline` (s); returns the
/// clock (its time and the totals the simulator had written to the other ports).
fn wait_clock(
    ports: &mut Ports,
    deadline: f64,
    buf: &mut [u8],
    msgs: &mut Vec<Message>,
    stop: &AtomicBool,
) -> Result<Option<(SyncClock, Samples)>> {
    let ImuSource::Stream(port, parser) = &mut ports.imu else {
        refuse!("lockstep needs the SIL's IMU stream (--imu stream:PATH)");
    };
    let mut samples: [[f64; 9]; 64] = [[0.0; 9]; 64];
    let mut n = 0;
    let mut clock = None;
    let mut pending: Vec<Message> = Vec::new();
    let mut idle = 0;
    loop {
        pending.append(msgs);
        let mut rest = Vec::new();
        for m in pending.drain(..) {
            if clock.is_some() {
                rest.push(m);
                continue;
            }
            match m {
                Message::Imu { acc, gyro, mag } if n < samples.len() => {
                    samples[n] = flat(acc.map(f64::from), gyro.map(f64::from), mag.map(f64::from));
                    n += 1;
                }
                Message::Sync {
                    t_us,
                    lidar_bytes,
                    board_bytes,
                    flow_bytes,
                    mocap_datagrams,
                } => {
                    let t = t_us as f64 * 1e-6;
                    if t + 1e-9 >= deadline {
                        clock = Some(SyncClock {
                            // the simulator's clock at this tick, in whole microseconds: the
                            // tick's own time `k T`, as every host computes it, when it is
                            // that (not its microsecond rounding, an ulp off)
                            t: if (t - deadline).abs() <= 1e-6 {
                                deadline
                            } else {
                                t
                            },
                            lidar_bytes,
                            board_bytes,
                            flow_bytes,
                            mocap_datagrams,
                        });
                    }
                }
                _ => {}
            }
        }
        if let Some(c) = clock {
            // keep what followed the clock for the next tick
            parser_push_back(msgs, rest);
            return Ok(Some((c, (samples, n))));
        }
        let mut waited = 0;
        while !port
            .wait_readable(100)
            .map_err(Error::port(format!("{} wait", port.path())))?
        {
            if stop.load(Ordering::Relaxed) {
                return Ok(None);
            }
            waited += 100;
            if waited >= LOCKSTEP_TIMEOUT_MS {
                return Err(Error::Lockstep(format!(
                    "no clock from the simulator for {} s",
                    LOCKSTEP_TIMEOUT_MS / 1000
                )));
            }
        }
        let got = drain(port, buf, |b| parser.feed_into(b, msgs))?;
        no_progress(&mut idle, got as usize, port)?;
    }
}

fn parser_push_back(msgs: &mut Vec<Message>, rest: Vec<Message>) {
    msgs.splice(0..0, rest);
}

/// Lockstep: reads `port` until `target` bytes in total have arrived.
fn read_exactly_to(
    port: &mut Uart,
    read: &mut u64,
    target: u64,
    buf: &mut [u8],
    stop: &AtomicBool,
    mut f: impl FnMut(&[u8]),
) -> Result<()> {
    let mut idle = 0;
    while *read < target {
        if stop.load(Ordering::Relaxed) {
            return Ok(());
        }
        let want = ((target - *read) as usize).min(buf.len());
        let mut waited = 0;
        while !port
            .wait_readable(100)
            .map_err(Error::port(format!("{} wait", port.path())))?
        {
            if stop.load(Ordering::Relaxed) {
                return Ok(());
            }
            waited += 100;
            if waited >= LOCKSTEP_TIMEOUT_MS {
                return Err(Error::Lockstep(format!(
                    "{} sent {} bytes, {} arrived",
                    port.path(),
                    target,
                    *read
                )));
            }
        }
        let got = match port.read(&mut buf[..want]) {
            Ok(n) => n,
            Err(e)
                if e.kind() == std::io::ErrorKind::WouldBlock
                    || e.kind() == std::io::ErrorKind::Interrupted =>
            {
                0
            }
            Err(e) => return Err(Error::port("port read")(e)),
        };
        f(&buf[..got]);
        *read += got as u64;
        no_progress(&mut idle, got, port)?;
    }
    Ok(())
}

/// What the ports delivered for one tick, waiting for the core.
#[derive(Default)]
struct Inbox {
    imu: Vec<Message>,
    board: Vec<Message>,
    lidar: Vec<tfmini::Frame>,
    flow: Vec<msp::Frame>,
}

/// Reads the sensors for the tick due at `deadline` (s from `start`): its time, whether it
/// overran, and the IMU samples; `None` when `stop` ended a lockstep wait. Real time sleeps
/// to the deadline and drains every port; lockstep waits for the simulator's clock and
/// then for exactly the bytes it had sent by then.
#[allow(clippy::too_many_arguments)]
fn read_tick(
    ports: &mut Ports,
    clock: Clock,
    start: Instant,
    deadline: f64,
    period: f64,
    inbox: &mut Inbox,
    buf: &mut [u8],
    stop: &AtomicBool,
) -> Result<Option<(f64, bool, Samples)>> {
    match clock {
        Clock::RealTime => {
            let el = start.elapsed().as_secs_f64();
            if el < deadline {
                std::thread::sleep(Duration::from_secs_f64(deadline - el));
            }
            let t = start.elapsed().as_secs_f64();
            let samples = ports.imu.poll(buf, &mut inbox.imu)?;
            ports.lidar_read += drain(&mut ports.lidar, buf, |b| {
                ports.lidar_parser.feed_into(b, &mut inbox.lidar)
            })?;
            ports.board_read += drain(&mut ports.board, buf, |b| {
                ports.board_parser.feed_into(b, &mut inbox.board)
            })?;
            // a position source that fails is dropped, not fatal: its fixes stop and the
            // failsafe lands the vehicle level (P15), where ending the flight would stop the
            // motors in the air
            if let Some((port, parser)) = ports.flow.as_mut() {
                match drain(port, buf, |b| parser.feed_into(b, &mut inbox.flow)) {
                    Ok(n) => ports.flow_read += n,
                    Err(e) => {
                        eprintln!("flow port failed ({e:#}); the position failsafe takes over");
                        ports.flow = None;
                    }
                }
            }
            if let Some(rx) = ports.mocap.as_mut() {
                if let Err(e) = rx.poll(64) {
                    eprintln!(
                        "motion-capture socket failed ({e}); the position failsafe takes over"
                    );
                    ports.mocap = None;
                }
            }
            Ok(Some((t, t - deadline > period, samples)))
        }
        Clock::Lockstep => {
            let Some((c, samples)) = wait_clock(ports, deadline, buf, &mut inbox.imu, stop)? else {
                return Ok(None);
            };
            let Ports {
                lidar,
                lidar_parser,
                lidar_read,
                board,
                board_parser,
                board_read,
                flow,
                flow_read,
                mocap,
                ..
            } = ports;
            read_exactly_to(lidar, lidar_read, c.lidar_bytes, buf, stop, |b| {
                lidar_parser.feed_into(b, &mut inbox.lidar)
            })?;
            read_exactly_to(board, board_read, c.board_bytes, buf, stop, |b| {
                board_parser.feed_into(b, &mut inbox.board)
            })?;
            if let Some((port, parser)) = flow.as_mut() {
                read_exactly_to(port, flow_read, c.flow_bytes, buf, stop, |b| {
                    parser.feed_into(b, &mut inbox.flow)
                })?;
            }
            if let Some(rx) = mocap.as_mut() {
                read_datagrams_to(rx, c.mocap_datagrams, stop)?;
            }
            Ok(Some((c.t, false, samples)))
        }
    }
}

/// Hands a tick's readings to the core (it dates them and takes them in its own order at
/// the tick): the lidar, the IMU samples, the position source, the board's messages; and
/// the harness's auto-arm once its delay is over.
fn feed_core(
    core: &mut FlightCore,
    ports: &mut Ports,
    inbox: &mut Inbox,
    samples: &[[f64; 9]],
    t: f64,
    auto_arm_after: Option<f64>,
) {
    for fr in inbox.lidar.drain(..) {
        core.on_lidar(&fr);
    }
    feed_samples(core, samples);
    for f in inbox.flow.drain(..) {
        if let (Some(tel), Ok(m)) = (ports.telemetry.as_mut(), msp::decode(&f.view())) {
            tel.on_flow(&m);
        }
        core.on_msp_frame(&f);
    }
    // a pose that arrived since the last tick (by arrival: the sender's clock is not
    // trusted), from the trusted sender
    if let Some(rx) = ports.mocap.as_ref() {
        let c = rx.counters();
        if c.accepted > ports.mocap_seen.accepted {
            if ports.mocap_seen.accepted == 0 {
                if let Some(s) = rx.trusted() {
                    eprintln!(
                        "motion capture: trusting {s}; poses from any other sender are rejected"
                    );
                }
            }
            if let Some(p) = rx.newest() {
                core.on_mocap(p.position);
            }
        }
        if c.foreign > 0 && ports.mocap_seen.foreign == 0 {
            if let Some(s) = rx.first_foreign() {
                eprintln!("motion capture: a pose from {s} rejected: not the trusted sender");
            }
        }
        if c.clock_resets > ports.mocap_seen.clock_resets {
            eprintln!("motion capture: the sender's clock stepped back; its poses are taken in arrival order");
        }
        ports.mocap_seen = c;
    }
    for m in inbox.board.drain(..) {
        if let Some(tel) = ports.telemetry.as_mut() {
            tel.on_board(&m);
        }
        core.on_board(&m);
    }
    core.set_auto_arm(auto_arm_after.is_some_and(|a| t >= a));
}

/// The core for a configuration and its position source, whose port must be open.
fn core_for(cfg: Config, mission: Option<Mission>, ports: &Ports) -> Result<FlightCore> {
    let source = cfg.position.source;
    if source == PositionSource::Flow && ports.flow.is_none() {
        refuse!("[position] source = \"flow\": the flow port is not open");
    }
    if source == PositionSource::Mocap && ports.mocap.is_none() {
        refuse!("[position] source = \"mocap\": the motion-capture socket is not open");
    }
    Ok(match (source, mission) {
        (PositionSource::None, _) => FlightCore::new(cfg)?,
        (_, Some(m)) => FlightCore::with_position(cfg, m)?,
        (s, None) => refuse!("[position] source = \"{}\" needs a mission", s.name()),
    })
}

/// Flies: the 50 Hz loop until `duration` (if given) or `stop`. Auto-arms after
/// `auto_arm_after` seconds if given (the SIL and bench tests; in flight the pilot's
/// switch arms through the board). `clock` chooses real time (the Pi) or the SIL's
/// lockstep; everything else is the same code path. With a position source
/// (`cfg.position.source`, its port opened by [`Ports::open_position`]) the `mission`
/// (loaded and checked beforehand) is flown. Whatever ends the loop (the end, a signal, a
/// port error), the motors are stopped and every row logged so far is kept.
#[allow(clippy::too_many_arguments)]
pub fn fly(
    cfg: Config,
    mission: Option<Mission>,
    ports: &mut Ports,
    log_path: &Path,
    duration: Option<f64>,
    auto_arm_after: Option<f64>,
    stop: &AtomicBool,
    clock: Clock,
) -> Result<Summary> {
    let period = cfg.vehicle.control_period();
    let source = cfg.position.source;
    let mut core = core_for(cfg, mission.clone(), ports)?;
    let f = std::fs::File::create(log_path).map_err(Error::port(format!(
        "cannot create log {}",
        log_path.display()
    )))?;
    let mut log = csv::Writer::from_writer(BufWriter::new(f));
    let start = Instant::now();
    let (mut t_clock, mut last_flush) = (0.0, 0.0);
    let mut inbox = Inbox::default();
    let mut buf = [0u8; 512];
    let (mut k, mut overruns) = (0u64, 0u64);
    let (mut track, mut compute) = (Track::default(), Vec::new());
    let mut final_mode = Mode::Disarmed;
    let result: Result<()> = (|| {
        loop {
            let deadline = k as f64 * period;
            let read = read_tick(
                ports, clock, start, deadline, period, &mut inbox, &mut buf, stop,
            )?;
            let Some((t, overrun, (samples, n_samples))) = read else {
                break;
            };
            t_clock = t;
            overruns += overrun as u64;
            if stop.load(Ordering::Relaxed) || duration.is_some_and(|d| t >= d) {
                break;
            }
            feed_core(
                &mut core,
                ports,
                &mut inbox,
                &samples[..n_samples],
                t,
                auto_arm_after,
            );
            // compute and command
            let c0 = Instant::now();
            let tick = core.tick(t);
            let command = core.message(&tick.command);
            let mut out = command.encode().to_vec();
            out.extend_from_slice(&core.heartbeat().encode());
            out.extend_from_slice(&core.prearm_message().encode());
            let compute_us = c0.elapsed().as_secs_f64() * 1e6;
            compute.push(compute_us);
            ports
                .board
                .write_all(&out)
                .map_err(Error::port("flight board write"))?;
            final_mode = tick.mode;
            let mut row = LogRow::of_tick(t, &tick, &command, overrun, compute_us);
            row.event = track.events(&tick, t);
            let changed = ports
                .telemetry
                .as_mut()
                .and_then(|tel| tel.tick(t, &tick, &row.event, source));
            log.serialize(row)?;
            if let Some((new, new_mission)) = changed {
                // a parameter set while disarmed: the core anew with it (its pre-arm
                // calibration starts again; an arm request that stands stays refused until
                // the switch is cycled)
                match core_for(new, new_mission, ports) {
                    Ok(c) => {
                        core = c.replacing(&core);
                        eprintln!("t = {t:7.3} s: parameters changed; the flight core restarted with them (recalibrating)");
                    }
                    Err(e) => eprintln!(
                        "t = {t:7.3} s: parameters changed but the core keeps its settings: {e}"
                    ),
                }
            }
            if t - last_flush > 1.0 {
                log.flush().map_err(Error::port("flight log flush"))?;
                last_flush = t;
            }
            k += 1;
        }
        Ok(())
    })();
    // whatever happened: motors stopped, log flushed
    let t_end = match clock {
        Clock::RealTime => start.elapsed().as_secs_f64(),
        Clock::Lockstep => t_clock,
    };
    stop_motors(&mut core, ports, &mut log, t_end)?;
    result?;
    compute.sort_by(f64::total_cmp);
    Ok(Summary {
        cycles: k,
        overruns,
        final_mode,
        failsafes: track.failsafes,
        board: ports.board_parser.counters,
        lidar_errors: (
            ports.lidar_parser.counters.bad_checksum,
            core.lidar_invalid(),
        ),
        compute_us_p50: compute.get(compute.len() / 2).copied().unwrap_or(0.0),
        inbox_dropped: core.inbox_dropped(),
        position: core.position_counters(),
        mocap: ports.mocap.as_ref().map(MocapReceiver::counters),
        flow_errors: ports
            .flow
            .as_ref()
            .map(|(_, p)| (p.counters.bad_checksum, p.counters.oversize)),
        position_failsafe_at: track.position_failsafe_at,
        landed_at: track.landed_at,
    })
}

/// The end of a flight: the core disarmed, its motors-off command sent three times, the
/// final row logged and the log flushed.
fn stop_motors(
    core: &mut FlightCore,
    ports: &mut Ports,
    log: &mut csv::Writer<BufWriter<std::fs::File>>,
    t_end: f64,
) -> Result<()> {
    core.shutdown();
    let stop = core.tick(t_end).command;
    let stop_cmd = core.message(&stop).encode();
    for _ in 0..3 {
        let _ = ports.board.write_all(&stop_cmd);
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = log.serialize(LogRow {
        t: t_end,
        mode: 2,
        cause: Cause::Signal as u8,
        event: "signal or end: motors stopped".into(),
        ..Default::default()
    });
    log.flush().map_err(Error::port("flight log flush"))?;
    Ok(())
}
