//! Simulated AX-12A servos that speak Protocol 1.0: a control table per servo with the
//! manual's defaults, status return level and return delay, REG_WRITE/ACTION, SYNC WRITE,
//! error bits (angle limit, range, checksum, instruction, overload), and speed-limited
//! motion toward the goal. [`serve_pty`] puts them on a pseudo-terminal, where any
//! Dynamixel tool (or this crate's driver) can talk to them.
//!
//! Fault injection for tests and demos: a servo that stops answering, one that answers
//! garbage, one that reports overload, and occasional noise bursts before replies.

use crate::ax12::*;
use crate::dynamixel::{frame, ErrorBits, Instruction, Packet, Parsed, Parser, BROADCAST};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Faults a simulated servo can develop (times in simulated seconds).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Faults {
    /// From this time on the servo answers nothing.
    pub silent_after: Option<f64>,
    /// From this time on replies are garbage bytes.
    pub garbage_after: Option<f64>,
    /// From this time on the servo reports overload and drops torque (alarm shutdown).
    pub overload_after: Option<f64>,
    /// Every n-th reply is preceded by a few noise bytes (the parser must resync).
    pub noise_every: Option<u32>,
}

/// One simulated AX-12A.
#[derive(Clone, Debug)]
pub struct SimServo {
    /// Control table.
    pub table: [u8; TABLE_SIZE],
    /// Shaft position (units, continuous).
    pub pos: f64,
    /// Shaft speed (units/s).
    pub vel: f64,
    /// Shaft acceleration (units/s^2).
    pub acc: f64,
    registered: Option<(u8, Vec<u8>)>,
    /// Fault injection.
    pub faults: Faults,
    replies: u32,
    overloaded: bool,
}

/// The shaft follows its goal as a second-order system (natural frequency rad/s, damping),
/// with the speed limited to the moving speed (or the no-load speed). The goal is a
/// staircase at the host's loop rate; a second-order response keeps the shaft's
/// acceleration (which the IMU's lever arm turns into specific force) bounded.
const NATURAL_FREQ: f64 = 35.0;
const DAMPING: f64 = 0.9;

impl SimServo {
    /// A servo with factory defaults, ID `id`, resting at `pos` units.
    pub fn new(id: u8, pos: f64) -> Self {
        let mut t = [0u8; TABLE_SIZE];
        t[MODEL_NUMBER as usize..][..2].copy_from_slice(&AX12A_MODEL.to_le_bytes());
        t[FIRMWARE as usize] = 24;
        t[ID as usize] = id;
        t[BAUD_RATE as usize] = 1;
        t[RETURN_DELAY as usize] = 250;
        t[CCW_ANGLE_LIMIT as usize..][..2].copy_from_slice(&1023u16.to_le_bytes());
        t[TEMPERATURE_LIMIT as usize] = 70;
        t[12] = 60;
        t[13] = 140;
        t[MAX_TORQUE as usize..][..2].copy_from_slice(&1023u16.to_le_bytes());
        t[STATUS_RETURN_LEVEL as usize] = 2;
        t[17] = 36;
        t[ALARM_SHUTDOWN as usize] = 36;
        t[26] = 1;
        t[27] = 1;
        t[28] = 32;
        t[29] = 32;
        let p = pos.round().clamp(0.0, 1023.0) as u16;
        t[GOAL_POSITION as usize..][..2].copy_from_slice(&p.to_le_bytes());
        t[TORQUE_LIMIT as usize..][..2].copy_from_slice(&1023u16.to_le_bytes());
        t[PUNCH as usize] = 32;
        let mut s = Self {
            table: t,
            pos,
            vel: 0.0,
            acc: 0.0,
            registered: None,
            faults: Faults::default(),
            replies: 0,
            overloaded: false,
        };
        s.update_readouts();
        s
    }

    fn u16_at(&self, a: u8) -> u16 {
        u16::from_le_bytes([self.table[a as usize], self.table[a as usize + 1]])
    }

    fn set_u16(&mut self, a: u8, v: u16) {
        self.table[a as usize..][..2].copy_from_slice(&v.to_le_bytes());
    }

    /// Servo ID.
    pub fn id(&self) -> u8 {
        self.table[ID as usize]
    }

    /// Whether the torque is on.
    pub fn torque_enabled(&self) -> bool {
        self.table[TORQUE_ENABLE as usize] != 0
    }

    /// Shaft angle from the centre (rad), speed (rad/s), acceleration (rad/s^2).
    pub fn shaft(&self) -> (f64, f64, f64) {
        let k = DEG_PER_UNIT.to_radians();
        ((self.pos - CENTER) * k, self.vel * k, self.acc * k)
    }

    fn update_readouts(&mut self) {
        self.set_u16(PRESENT_POSITION, self.pos.round().clamp(0.0, 1023.0) as u16);
        let rpm = self.vel * DEG_PER_UNIT / 6.0;
        // positive units are counter-clockwise; bit 10 marks CW
        self.set_u16(
            PRESENT_SPEED,
            encode_signed_10bit((rpm / RPM_PER_SPEED_UNIT).round() as i32),
        );
        let load = (self.acc.abs() * 0.02).min(1023.0) as i32 * if self.acc < 0.0 { -1 } else { 1 };
        self.set_u16(PRESENT_LOAD, encode_signed_10bit(load));
        self.table[PRESENT_VOLTAGE as usize] = 120;
        self.table[PRESENT_TEMPERATURE as usize] = 35;
        self.table[MOVING as usize] =
            ((self.u16_at(GOAL_POSITION) as f64 - self.pos).abs() > 0.5) as u8;
    }

    /// Advances the motion by `dt` seconds.
    pub fn advance(&mut self, dt: f64) {
        let steps = (dt / 1e-3).ceil().max(1.0) as usize;
        let h = dt / steps as f64;
        let speed = self.u16_at(MOVING_SPEED) & 0x3FF;
        let rpm = if speed == 0 {
            NO_LOAD_RPM
        } else {
            (speed as f64 * RPM_PER_SPEED_UNIT).min(NO_LOAD_RPM)
        };
        let vmax = rpm * 6.0 / DEG_PER_UNIT;
        for _ in 0..steps {
            let a = if self.torque_enabled() {
                NATURAL_FREQ * NATURAL_FREQ * (self.u16_at(GOAL_POSITION) as f64 - self.pos)
                    - 2.0 * DAMPING * NATURAL_FREQ * self.vel
            } else {
                -2.0 * DAMPING * NATURAL_FREQ * self.vel // free: friction brings it to rest
            };
            let v_new = (self.vel + a * h).clamp(-vmax, vmax);
            self.acc = (v_new - self.vel) / h;
            self.vel = v_new;
            self.pos = (self.pos + self.vel * h).clamp(0.0, 1023.0);
        }
        self.update_readouts();
    }

    fn status(&mut self, error: u8, params: &[u8], now: f64) -> Option<Vec<u8>> {
        if self.faults.silent_after.is_some_and(|t| now >= t) {
            return None;
        }
        let mut error = error;
        if self.overloaded {
            error |= ErrorBits::OVERLOAD;
        }
        self.replies += 1;
        if self.faults.garbage_after.is_some_and(|t| now >= t) {
            // a plausible frame shape with a broken checksum and noise
            let mut g = frame(self.id(), error, params);
            let last = g.len() - 1;
            g[last] ^= 0x5A;
            g.insert(0, 0x3C);
            return Some(g);
        }
        let mut out = Vec::new();
        if self
            .faults
            .noise_every
            .is_some_and(|n| n > 0 && self.replies % n == 0)
        {
            out.extend_from_slice(&[0x00, 0xFF, 0x13, 0x37]);
        }
        out.extend(frame(self.id(), error, params));
        Some(out)
    }

    /// Handles one instruction addressed to this servo (or broadcast); returns the reply.
    pub fn handle(&mut self, p: &Packet, now: f64) -> Option<Vec<u8>> {
        if self.faults.overload_after.is_some_and(|t| now >= t) && !self.overloaded {
            self.overloaded = true;
            self.table[TORQUE_ENABLE as usize] = 0; // alarm shutdown
        }
        let broadcast = p.id == BROADCAST;
        let level = self.table[STATUS_RETURN_LEVEL as usize];
        let Some(instr) = Instruction::from_code(p.code) else {
            return if broadcast {
                None
            } else {
                self.status(ErrorBits::INSTRUCTION, &[], now)
            };
        };
        let answers = !broadcast
            && match instr {
                Instruction::Ping => true,
                Instruction::Read => level >= 1,
                _ => level >= 2,
            };
        let (err, params) = match instr {
            Instruction::Ping => (0, vec![]),
            Instruction::Read => match p.params.as_slice() {
                [addr, len] if (*addr as usize + *len as usize) <= TABLE_SIZE => {
                    (0, self.table[*addr as usize..][..*len as usize].to_vec())
                }
                _ => (ErrorBits::RANGE, vec![]),
            },
            Instruction::Write => (self.write(&p.params), vec![]),
            Instruction::RegWrite => {
                if p.params.is_empty() || p.params[0] as usize + p.params.len() - 1 > TABLE_SIZE {
                    (ErrorBits::RANGE, vec![])
                } else {
                    self.registered = Some((p.params[0], p.params[1..].to_vec()));
                    self.table[REGISTERED as usize] = 1;
                    (0, vec![])
                }
            }
            Instruction::Action => match self.registered.take() {
                Some((addr, data)) => {
                    self.table[REGISTERED as usize] = 0;
                    let mut params = vec![addr];
                    params.extend(data);
                    (self.write(&params), vec![])
                }
                None => (ErrorBits::INSTRUCTION, vec![]),
            },
            Instruction::FactoryReset => {
                // factory defaults, ID 1 included; the shaft stays where it is
                *self = SimServo {
                    faults: self.faults,
                    ..SimServo::new(1, self.pos)
                };
                (0, vec![])
            }
            Instruction::SyncWrite => {
                if let [addr, len, rest @ ..] = p.params.as_slice() {
                    let stride = *len as usize + 1;
                    for chunk in rest.chunks(stride) {
                        if chunk.len() == stride && chunk[0] == self.id() {
                            let mut params = vec![*addr];
                            params.extend_from_slice(&chunk[1..]);
                            let _ = self.write(&params);
                        }
                    }
                }
                (0, vec![])
            }
        };
        if answers {
            self.status(err, &params, now)
        } else {
            None
        }
    }

    /// A WRITE of `params = [addr, data..]`; returns the error bits.
    fn write(&mut self, params: &[u8]) -> u8 {
        let Some((&addr, data)) = params.split_first() else {
            return ErrorBits::RANGE;
        };
        let (a, n) = (addr as usize, data.len());
        if n == 0 || a + n > TABLE_SIZE {
            return ErrorBits::RANGE;
        }
        // read-only areas: model number, firmware, present values
        let ro = |i: usize| i <= 2 || (36..=46).contains(&i) && i != 44;
        if (a..a + n).any(ro) {
            return ErrorBits::RANGE;
        }
        let goal_touched = a <= GOAL_POSITION as usize + 1 && a + n > GOAL_POSITION as usize;
        let mut new = self.table;
        new[a..a + n].copy_from_slice(data);
        if goal_touched {
            let goal = u16::from_le_bytes([new[30], new[31]]);
            let (cw, ccw) = (
                u16::from_le_bytes([new[6], new[7]]),
                u16::from_le_bytes([new[8], new[9]]),
            );
            if goal > 1023 || goal < cw || goal > ccw {
                return ErrorBits::ANGLE_LIMIT;
            }
        }
        if self.overloaded && new[TORQUE_ENABLE as usize] != 0 {
            new[TORQUE_ENABLE as usize] = 0; // stays off until the overload clears
        }
        self.table = new;
        0
    }
}

/// Several servos on one simulated bus.
#[derive(Debug)]
pub struct SimBus {
    /// The servos.
    pub servos: Vec<SimServo>,
    parser: Parser,
    /// Simulated time (s).
    pub now: f64,
    /// Instructions with a bad checksum seen.
    pub checksum_errors: u64,
}

impl SimBus {
    /// `n` servos with IDs 1..=n at the centre.
    pub fn new(n: u8) -> Self {
        Self {
            servos: (1..=n).map(|id| SimServo::new(id, CENTER)).collect(),
            parser: Parser::default(),
            now: 0.0,
            checksum_errors: 0,
        }
    }

    /// Advances every servo's motion to time `t`.
    pub fn advance_to(&mut self, t: f64) {
        if t > self.now {
            let dt = t - self.now;
            for s in &mut self.servos {
                s.advance(dt);
            }
            self.now = t;
        }
    }

    /// The servo with `id`.
    pub fn servo(&self, id: u8) -> Option<&SimServo> {
        self.servos.iter().find(|s| s.id() == id)
    }

    /// Mutable access to the servo with `id`.
    pub fn servo_mut(&mut self, id: u8) -> Option<&mut SimServo> {
        self.servos.iter_mut().find(|s| s.id() == id)
    }

    /// Feeds host bytes; returns the replies (and the largest return delay among them).
    pub fn receive(&mut self, bytes: &[u8]) -> (Vec<u8>, Duration) {
        self.parser.feed(bytes);
        let mut out = Vec::new();
        let mut delay = Duration::ZERO;
        let now = self.now;
        while let Some(p) = self.parser.next_packet() {
            match p {
                Parsed::BadChecksum(id) => {
                    self.checksum_errors += 1;
                    if let Some(s) = self.servos.iter_mut().find(|s| s.id() == id) {
                        if let Some(r) = s.status(ErrorBits::CHECKSUM, &[], now) {
                            out.extend(r);
                        }
                    }
                }
                Parsed::Packet(pkt) => {
                    for s in self
                        .servos
                        .iter_mut()
                        .filter(|s| pkt.id == BROADCAST || s.id() == pkt.id)
                    {
                        if let Some(r) = s.handle(&pkt, now) {
                            delay = delay.max(Duration::from_micros(
                                2 * s.table[RETURN_DELAY as usize] as u64,
                            ));
                            out.extend(r);
                        }
                    }
                }
            }
        }
        (out, delay)
    }
}

/// An in-process port onto a shared [`SimBus`] (no pty, no thread): writes are handled at
/// once and replies wait to be read. For unit tests and fast simulated runs.
pub struct LoopbackPort {
    bus: Arc<Mutex<SimBus>>,
    pending: std::collections::VecDeque<u8>,
    clock: Option<Instant>,
}

impl LoopbackPort {
    /// A port onto `bus`. With `real_time`, servo motion follows the wall clock; without,
    /// the owner advances `bus.now` explicitly.
    pub fn new(bus: Arc<Mutex<SimBus>>, real_time: bool) -> Self {
        Self {
            bus,
            pending: Default::default(),
            clock: real_time.then(Instant::now),
        }
    }
}

impl embedded_io::ErrorType for LoopbackPort {
    type Error = std::io::Error;
}

impl embedded_io::Read for LoopbackPort {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pending.is_empty() {
            return Err(std::io::Error::new(std::io::ErrorKind::TimedOut, "no data"));
        }
        let n = buf.len().min(self.pending.len());
        for b in buf.iter_mut().take(n) {
            *b = self.pending.pop_front().expect("n <= len");
        }
        Ok(n)
    }
}

impl embedded_io::Write for LoopbackPort {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let mut bus = self.bus.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(c) = self.clock {
            bus.advance_to(c.elapsed().as_secs_f64());
        }
        let (reply, _) = bus.receive(buf);
        self.pending.extend(reply);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl crate::bus::Port for LoopbackPort {
    fn io_error(e: std::io::Error) -> std::io::Error {
        e
    }
    fn clear_input(&mut self) -> std::io::Result<()> {
        self.pending.clear();
        Ok(())
    }
    fn set_timeout(&mut self, _t: Duration) -> std::io::Result<()> {
        Ok(())
    }
}

/// Serves `bus` on the master side of a pseudo-terminal until `stop` is set: reads
/// instruction bytes, advances the servos on the wall clock, honours each servo's return
/// delay and writes the replies.
pub fn serve_pty(mut master: serialport::TTYPort, bus: Arc<Mutex<SimBus>>, stop: Arc<AtomicBool>) {
    let _ = serialport::SerialPort::set_timeout(&mut master, Duration::from_millis(2));
    let t0 = Instant::now();
    let mut buf = [0u8; 256];
    while !stop.load(Ordering::Relaxed) {
        let n = match master.read(&mut buf) {
            Ok(n) => n,
            Err(e)
                if e.kind() == std::io::ErrorKind::TimedOut
                    || e.kind() == std::io::ErrorKind::WouldBlock =>
            {
                bus.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .advance_to(t0.elapsed().as_secs_f64());
                continue;
            }
            Err(_) => break, // the other side closed
        };
        let (reply, delay) = {
            let mut b = bus.lock().unwrap_or_else(|e| e.into_inner());
            b.advance_to(t0.elapsed().as_secs_f64());
            b.receive(&buf[..n])
        };
        if !reply.is_empty() {
            if !delay.is_zero() {
                std::thread::sleep(delay);
            }
            if master.write_all(&reply).is_err() {
                break;
            }
        }
    }
}

/// Opens a pty pair, serves `bus` on its master in a thread, and returns the slave's path,
/// the slave itself (keep it alive) and the thread's stop flag.
pub fn spawn_pty(
    bus: Arc<Mutex<SimBus>>,
) -> std::io::Result<(
    String,
    serialport::TTYPort,
    Arc<AtomicBool>,
    std::thread::JoinHandle<()>,
)> {
    let (master, slave) = serialport::TTYPort::pair().map_err(std::io::Error::other)?;
    let path = serialport::SerialPort::name(&slave)
        .ok_or_else(|| std::io::Error::other("pty has no name"))?;
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let h = std::thread::Builder::new()
        .name("sim-servo-bus".into())
        .spawn(move || serve_pty(master, bus, s))?;
    Ok((path, slave, stop, h))
}
