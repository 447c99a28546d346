//! The flight binary's I/O: the lidar and flight-board UARTs, the IMU (LSM9DS1 over I2C on
//! the Pi, or the SIL's sample stream on a pty), and the real-time 50 Hz loop on absolute
//! deadlines with a CSV log of every cycle.

use crate::board::{self, Message};
use crate::config::Config;
use crate::flight::{Cause, FlightCore, Mode};
use crate::tfmini;
use crate::uart::Uart;
use anyhow::{bail, Context, Result};
use std::io::{BufWriter, Read, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Where IMU samples come from.
pub enum ImuSource {
    /// The LSM9DS1 on an I2C bus (flight).
    I2c(Box<imu::Lsm9ds1<imu::linux::LinuxI2c>>),
    /// Samples framed as `Message::Imu` on a serial port (the SIL; the only transport that
    /// differs from flight).
    Stream(Uart, board::Parser),
}

fn open_uart(path: &str, baud: u32, what: &str) -> Result<Uart> {
    Uart::open(path, baud).with_context(|| {
        format!("cannot open the {what} port {path} (connected? permission: dialout group?)")
    })
}

impl ImuSource {
    /// `i2c:/dev/i2c-1` or `stream:/dev/pts/N`.
    pub fn open(spec: &str) -> Result<Self> {
        if let Some(path) = spec.strip_prefix("i2c:") {
            let bus = imu::linux::LinuxI2c::open(path)?;
            return Ok(ImuSource::I2c(Box::new(imu::Lsm9ds1::new(
                bus,
                imu::Config::default(),
            )?)));
        }
        if let Some(path) = spec.strip_prefix("stream:") {
            return Ok(ImuSource::Stream(
                open_uart(path, 921_600, "IMU stream")?,
                board::Parser::default(),
            ));
        }
        bail!("--imu {spec:?}: use i2c:/dev/i2c-N (flight) or stream:/dev/pts/N (SIL)")
    }

    fn poll(
        &mut self,
        core: &mut FlightCore,
        t: f64,
        buf: &mut [u8],
        msgs: &mut Vec<Message>,
    ) -> Result<()> {
        match self {
            ImuSource::I2c(dev) => {
                let r = dev.read()?;
                core.on_imu(r.acc, r.gyro, r.mag, t);
            }
            ImuSource::Stream(port, parser) => {
                drain(port, buf, |b| parser.feed(b, msgs))?;
                for m in msgs.drain(..) {
                    if let Message::Imu { acc, gyro, mag } = m {
                        core.on_imu(
                            acc.map(f64::from),
                            gyro.map(f64::from),
                            mag.map(f64::from),
                            t,
                        );
                    }
                }
            }
        }
        Ok(())
    }
}

/// Reads what is waiting on a (non-blocking) port.
fn drain(port: &mut Uart, buf: &mut [u8], mut f: impl FnMut(&[u8])) -> Result<()> {
    loop {
        match port.read(buf) {
            Ok(0) => return Ok(()),
            Ok(n) => {
                f(&buf[..n]);
                if n < buf.len() {
                    return Ok(());
                }
            }
            Err(e)
                if e.kind() == std::io::ErrorKind::TimedOut
                    || e.kind() == std::io::ErrorKind::WouldBlock
                    || e.kind() == std::io::ErrorKind::Interrupted =>
            {
                return Ok(())
            }
            Err(e) => return Err(e).context("port read"),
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
        })
    }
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
    pub board: board::LinkStats,
    /// Lidar frames with a bad checksum, invalid readings.
    pub lidar_errors: (u64, u64),
    /// Median compute time of a cycle (us): estimator + control + allocation + encoding.
    pub compute_us_p50: f64,
}

/// The log's columns.
pub const LOG_COLUMNS: &str = "t,mode,cause,roll,pitch,yaw,z_est,v_z_est,lidar_h,f_l,f_r,beta_l,beta_r,esc_l_us,esc_r_us,servo_l,servo_r,imu_age,lidar_age,hb_age,overrun,compute_us,event";

/// Flies: the 50 Hz loop until `duration` (if given) or `stop`. Auto-arms after
/// `auto_arm_after` seconds if given (the SIL and bench tests; in flight the pilot's
/// switch arms through the board).
pub fn fly(
    cfg: Config,
    ports: &mut Ports,
    log_path: &Path,
    duration: Option<f64>,
    auto_arm_after: Option<f64>,
    stop: &AtomicBool,
) -> Result<Summary> {
    let period = 1.0 / cfg.vehicle.control_rate_hz;
    let mut core = FlightCore::new(cfg);
    let f = std::fs::File::create(log_path)
        .with_context(|| format!("cannot create log {}", log_path.display()))?;
    let mut log = BufWriter::new(f);
    writeln!(log, "{LOG_COLUMNS}")?;
    let start = Instant::now();
    let mut buf = [0u8; 512];
    let mut msgs = Vec::new();
    let mut frames = Vec::new();
    let mut k: u64 = 0;
    let (mut overruns, mut failsafes, mut compute) = (0u64, Vec::new(), Vec::new());
    let mut last_flush = 0.0;
    let mut final_mode = Mode::Disarmed;
    let result: Result<()> = (|| {
        loop {
            let deadline = k as f64 * period;
            let el = start.elapsed().as_secs_f64();
            if el < deadline {
                std::thread::sleep(Duration::from_secs_f64(deadline - el));
            }
            let t = start.elapsed().as_secs_f64();
            let overrun = t - deadline > period;
            overruns += overrun as u64;
            if stop.load(Ordering::Relaxed) || duration.is_some_and(|d| t >= d) {
                break;
            }
            if auto_arm_after.is_some_and(|a| t >= a) {
                core.request_arm(true);
            }
            // sensors
            ports.imu.poll(&mut core, t, &mut buf, &mut msgs)?;
            drain(&mut ports.lidar, &mut buf, |b| {
                ports.lidar_parser.feed(b, &mut frames)
            })?;
            for fr in frames.drain(..) {
                core.on_lidar(&fr, t);
            }
            drain(&mut ports.board, &mut buf, |b| {
                ports.board_parser.feed(b, &mut msgs)
            })?;
            for m in msgs.drain(..) {
                core.on_board(&m, t);
            }
            // compute and command
            let c0 = Instant::now();
            let tick = core.tick(t);
            let mut out = tick.command.encode();
            out.extend(core.heartbeat().encode());
            let compute_us = c0.elapsed().as_secs_f64() * 1e6;
            compute.push(compute_us);
            ports.board.write_all(&out).context("flight board write")?;
            final_mode = tick.mode;
            let mut event = String::new();
            if let Some((from, to)) = tick.event {
                event = format!("{from:?} -> {to:?}");
                if let Mode::Failsafe(c) = to {
                    failsafes.push((t, c));
                    event = format!("FAILSAFE: {} (motors stopped)", c.name());
                }
                eprintln!("t = {t:7.3} s: {event}");
            }
            let cause = if let Mode::Failsafe(c) = tick.mode {
                c as u8
            } else {
                0
            };
            let (esc, servo) = match tick.command {
                Message::Actuators { esc_us, servo, .. } => (esc_us, servo),
                _ => ([0; 2], [0; 2]),
            };
            let a = tick.actuators;
            writeln!(
                log,
                "{t},{},{cause},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{compute_us:.1},{event}",
                tick.mode.code(), tick.euler[0], tick.euler[1], tick.euler[2], tick.z, tick.v_z, tick.lidar_h, a[0], a[1], a[2], a[3],
                esc[0], esc[1], servo[0], servo[1], tick.ages[0], tick.ages[1], tick.ages[2], overrun as u8
            )?;
            if t - last_flush > 1.0 {
                log.flush()?;
                last_flush = t;
            }
            k += 1;
        }
        Ok(())
    })();
    // whatever happened: motors stopped, log flushed
    core.shutdown();
    let stop_cmd = core.tick(start.elapsed().as_secs_f64()).command.encode();
    for _ in 0..3 {
        let _ = ports.board.write_all(&stop_cmd);
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = writeln!(
        log,
        "{},2,{},,,,,,,,,,,{},{},,,,,,,,signal or end: motors stopped",
        start.elapsed().as_secs_f64(),
        Cause::Signal as u8,
        0,
        0
    );
    log.flush()?;
    result?;
    compute.sort_by(f64::total_cmp);
    Ok(Summary {
        cycles: k,
        overruns,
        final_mode,
        failsafes,
        board: ports.board_parser.stats,
        lidar_errors: (ports.lidar_parser.bad_checksum, core.lidar_invalid),
        compute_us_p50: compute.get(compute.len() / 2).copied().unwrap_or(0.0),
    })
}
