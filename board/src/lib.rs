//! The flight board's firmware core: the board side of the link to the Raspberry Pi
//! (docs/board-protocol.md), the last line of defence between the flight program and the
//! motors.
//!
//! [`Board`] is the whole behaviour, a state machine with no I/O, no heap and no clock of its
//! own: the firmware hands it the bytes the Pi sent ([`Board::receive`]) and, from its main
//! loop or a timer, the time and the board's inputs ([`Board::tick`]); it answers with the
//! ESC pulses to output, the AX-12A SYNC WRITE to put on the servo bus, the report frames
//! for the Pi and whether the watchdog may be fed. [`hal::Hardware`] drives real pins and
//! UARTs through it with embedded-hal 1.0 and embedded-io; the C ABI (`flight-board-capi`)
//! wraps the same [`Board`] for a vendor project; the SIL runs it on the host in place of a
//! board.
//!
//! What it guarantees, whatever the Pi sends:
//! - **Command timeout.** The ESCs get their stop pulse once no valid actuator command
//!   (0x01) has arrived for [`Limits::timeout_us`] (100 ms), and stay stopped (latched) until
//!   the Pi sends a disarmed command: a flight program that dies or hangs in the air stops
//!   the motors within 100 ms of its last command.
//! - **Disarmed is stopped.** While the last command says `armed = 0`, both ESCs get the
//!   stop pulse whatever its pulse fields say.
//! - **The pilot's switch.** With an RC arm switch wired ([`Limits::arm_switch`]), the
//!   motors run only while it is on: off is the pilot's motor kill, wherever the Pi is.
//! - **Pulse limits.** A pulse is clamped to [stop, [`Limits::esc_max_us`]], a servo goal to
//!   its servo's [min, max] (counted in [`Counters::clamped`]).
//! - **Reports.** Every [`Limits::report_period_us`] (20 ms): heartbeat 0x02, status 0x81 (the
//!   battery, the servos' positions and errors, the pulses being output) and, with a switch,
//!   0x03.
//!
//! Frames are decoded with `links::board`, the codec the Pi uses.

#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod hal;

use links::board::{Message, Parser, MAX_FRAME};
use links::dynamixel;

/// The AX-12A's Goal Position register (2 bytes, little endian).
pub const GOAL_POSITION: u8 = 30;
/// Dynamixel Protocol 1.0 SYNC WRITE.
pub const SYNC_WRITE: u8 = 0x83;
/// The broadcast ID that SYNC WRITE is sent to.
pub const BROADCAST_ID: u8 = 0xFE;
/// The length of a SYNC WRITE of two goal positions: `FF FF FE LEN 83 1E 02` then
/// `ID lo hi` per servo, then the checksum.
pub const SERVO_PACKET_LEN: usize = 7 + 2 * 3 + 1;
/// The most bytes one report holds: heartbeat, status and arm switch.
pub const REPORT_MAX: usize = 3 * MAX_FRAME;

/// The board's settings, checked by [`Limits::validate`] before the board runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// The ESC pulse that stops the motors (us), output when disarmed, timed out or killed.
    pub esc_stop_us: u16,
    /// The highest ESC pulse ever output (us).
    pub esc_max_us: u16,
    /// Servo goal limits (AX-12A units, 0..=1023): left, right.
    pub servo_min: [u16; 2],
    /// Servo goal limits: left, right.
    pub servo_max: [u16; 2],
    /// The servos' Dynamixel IDs: left, right.
    pub servo_ids: [u8; 2],
    /// No valid command for this long (us) stops the motors (100 ms).
    pub timeout_us: u32,
    /// The period of the reports to the Pi (us; 20 ms, 50 Hz).
    pub report_period_us: u32,
    /// An RC arm switch is wired: it is reported (0x03) and the motors run only while it
    /// is on. Without one (a bench, or a flight program that arms itself) no 0x03 is sent.
    pub arm_switch: bool,
}

impl Default for Limits {
    /// The paper's vehicle: stop at 1000 us, at most 1900 us (its ESC table's top), the
    /// servos' whole range, IDs 1 and 2, 100 ms, 50 Hz, an arm switch.
    fn default() -> Self {
        Self {
            esc_stop_us: 1000,
            esc_max_us: 1900,
            servo_min: [0, 0],
            servo_max: [1023, 1023],
            servo_ids: [1, 2],
            timeout_us: 100_000,
            report_period_us: 20_000,
            arm_switch: true,
        }
    }
}

/// The ranges of [`Limits`]' fields.
pub mod range {
    /// ESC pulses (us).
    pub const ESC_US: (u16, u16) = (500, 2500);
    /// Servo goals (AX-12A units).
    pub const SERVO_UNITS: (u16, u16) = (0, 1023);
    /// Dynamixel IDs (0xFE is the broadcast ID).
    pub const SERVO_ID: (u8, u8) = (0, 253);
    /// The command timeout (us).
    pub const TIMEOUT_US: (u32, u32) = (20_000, 1_000_000);
    /// The report period (us).
    pub const REPORT_US: (u32, u32) = (5_000, 100_000);
}

/// A [`Limits`] field out of its range, or two that do not fit together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitsError {
    /// `esc_stop_us` or `esc_max_us` outside [`range::ESC_US`], or the maximum not above
    /// the stop pulse.
    Esc {
        /// The stop pulse.
        stop: u16,
        /// The maximum.
        max: u16,
    },
    /// A servo's min above its max, or either above 1023.
    Servo {
        /// 0 left, 1 right.
        servo: usize,
    },
    /// An ID above 253, or both the same.
    ServoIds,
    /// The timeout outside [`range::TIMEOUT_US`], or not above two report periods.
    Timeout(u32),
    /// The report period outside [`range::REPORT_US`].
    ReportPeriod(u32),
}

impl core::fmt::Display for LimitsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let (lo, hi) = range::ESC_US;
        match *self {
            LimitsError::Esc { stop, max } => write!(
                f,
                "esc_stop_us {stop} and esc_max_us {max}: both in [{lo}, {hi}] us, the maximum above the stop pulse"
            ),
            LimitsError::Servo { servo } => write!(
                f,
                "servo_min[{servo}] and servo_max[{servo}]: in [0, 1023] units, min <= max"
            ),
            LimitsError::ServoIds => write!(f, "servo_ids: two different IDs in [0, 253]"),
            LimitsError::Timeout(t) => write!(
                f,
                "timeout_us {t}: must be in [{}, {}] us and above two report periods",
                range::TIMEOUT_US.0,
                range::TIMEOUT_US.1
            ),
            LimitsError::ReportPeriod(p) => write!(
                f,
                "report_period_us {p}: must be in [{}, {}] us",
                range::REPORT_US.0,
                range::REPORT_US.1
            ),
        }
    }
}

impl core::error::Error for LimitsError {}

impl Limits {
    /// Checks every field in its range and the fields together.
    pub fn validate(&self) -> Result<(), LimitsError> {
        let (lo, hi) = range::ESC_US;
        let esc_ok = |v: u16| (lo..=hi).contains(&v);
        if !(esc_ok(self.esc_stop_us) && esc_ok(self.esc_max_us))
            || self.esc_max_us <= self.esc_stop_us
        {
            return Err(LimitsError::Esc {
                stop: self.esc_stop_us,
                max: self.esc_max_us,
            });
        }
        for servo in 0..2 {
            if self.servo_min[servo] > self.servo_max[servo]
                || self.servo_max[servo] > range::SERVO_UNITS.1
            {
                return Err(LimitsError::Servo { servo });
            }
        }
        let [a, b] = self.servo_ids;
        if a == b || a > range::SERVO_ID.1 || b > range::SERVO_ID.1 {
            return Err(LimitsError::ServoIds);
        }
        let (plo, phi) = range::REPORT_US;
        if !(plo..=phi).contains(&self.report_period_us) {
            return Err(LimitsError::ReportPeriod(self.report_period_us));
        }
        let (tlo, thi) = range::TIMEOUT_US;
        if !(tlo..=thi).contains(&self.timeout_us) || self.timeout_us <= 2 * self.report_period_us {
            return Err(LimitsError::Timeout(self.timeout_us));
        }
        Ok(())
    }
}

/// What the board reads at a tick besides the Pi's bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Inputs {
    /// The RC arm switch is on (ignored without [`Limits::arm_switch`]).
    pub arm_switch: bool,
    /// The battery voltage (mV).
    pub battery_mv: u16,
    /// The servos' present positions (units), as last read from the bus.
    pub servo_pos: [u16; 2],
    /// The servos' Dynamixel error bytes.
    pub servo_err: [u8; 2],
}

/// Why the motors are stopped, or that they run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Motors {
    /// No command yet, or the last one disarmed.
    #[default]
    Disarmed,
    /// Armed: the commanded pulses (clamped) are output.
    Running,
    /// No valid command for the timeout while armed; latched until a disarmed command.
    TimedOut,
    /// Armed by the Pi, but the pilot's switch is off.
    Killed,
}

/// What the firmware does after a tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// The ESC pulses to output (us): left, right.
    pub esc_us: [u16; 2],
    /// The motors' state.
    pub motors: Motors,
    /// The servo goals to forward (a new command arrived since the last tick), clamped.
    pub servo_goal: Option<[u16; 2]>,
    /// A report is due: the frames of [`Board::report`] go to the Pi.
    pub report_due: bool,
    /// The Pi's pre-arm state (0x04: 0 ready, 1 calibrating, else the refusal's code), for
    /// the board to show the pilot (an LED).
    pub prearm: u8,
    /// The loop is healthy: feed the watchdog (false on a tick whose time is before the
    /// previous tick's: a clock running backwards).
    pub feed_watchdog: bool,
}

/// Counters of what the board saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Valid actuator commands.
    pub commands: u64,
    /// Heartbeats from the Pi.
    pub heartbeats: u64,
    /// Command timeouts (each latched stop once).
    pub timeouts: u64,
    /// Pulses or goals clamped to their limits.
    pub clamped: u64,
    /// Ticks whose time was before the previous tick's.
    pub clock_backwards: u64,
    /// The link's own counters (frames, rejections, skipped bytes).
    pub link: links::Counters,
}

/// The last valid actuator command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Command {
    /// When it arrived (us).
    pub t_us: u64,
    /// Its ESC pulses (us), as received.
    pub esc_us: [u16; 2],
    /// Its servo goals (units), as received.
    pub servo: [u16; 2],
    /// Its armed flag.
    pub armed: bool,
}

/// The board's state machine ([module docs](crate)).
pub struct Board {
    limits: Limits,
    parser: Parser,
    last_cmd: Option<Command>,
    /// The servo goals of a command not yet forwarded.
    goal_pending: Option<[u16; 2]>,
    latched: bool,
    motors: Motors,
    esc_out: [u16; 2],
    prearm: u8,
    pi_seq: Option<u32>,
    seq: u32,
    next_report: u64,
    last_tick: u64,
    inputs: Inputs,
    counters: Counters,
}

impl Board {
    /// A board with the motors stopped, after the check of `limits`.
    pub fn new(limits: Limits) -> Result<Self, LimitsError> {
        limits.validate()?;
        Ok(Self {
            limits,
            parser: Parser::default(),
            last_cmd: None,
            goal_pending: None,
            latched: false,
            motors: Motors::Disarmed,
            esc_out: [limits.esc_stop_us; 2],
            prearm: 1,
            pi_seq: None,
            seq: 0,
            next_report: 0,
            last_tick: 0,
            inputs: Inputs::default(),
            counters: Counters::default(),
        })
    }

    /// The settings.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Bytes from the Pi's UART, received at `now_us`: every valid 0x01 refreshes the
    /// command (and its time), 0x04 the pre-arm state; anything else is counted and dropped.
    pub fn receive(&mut self, now_us: u64, bytes: &[u8]) {
        let Self {
            parser,
            last_cmd,
            goal_pending,
            latched,
            prearm,
            pi_seq,
            counters,
            limits,
            ..
        } = self;
        let timeout = limits.timeout_us as u64;
        parser.feed_frames(bytes, |m| match m {
            Message::Actuators {
                esc_us,
                servo,
                armed,
            } => {
                // an armed command that had already expired latches the stop, even when
                // no tick saw it expire (a pass that receives before it ticks)
                if let Some(c) = last_cmd.filter(|c| c.armed && !*latched) {
                    if now_us.saturating_sub(c.t_us) >= timeout {
                        *latched = true;
                        counters.timeouts += 1;
                    }
                }
                *last_cmd = Some(Command {
                    t_us: now_us,
                    esc_us,
                    servo,
                    armed,
                });
                *goal_pending = Some(servo);
                if !armed {
                    // the Pi has seen the stop: a new arming may start the motors again
                    *latched = false;
                }
                counters.commands += 1;
            }
            Message::Heartbeat { seq } => {
                *pi_seq = Some(seq);
                counters.heartbeats += 1;
            }
            Message::PreArm { status } => *prearm = status,
            _ => {}
        });
        self.counters.link = self.parser.counters;
    }

    /// The board at `now_us` (a monotonic clock; call it at least every millisecond or so,
    /// and at least once per report period): the motors' state and pulses, the goals to
    /// forward, whether a report is due.
    pub fn tick(&mut self, now_us: u64, inputs: Inputs) -> Outputs {
        let clock_ok = now_us >= self.last_tick;
        if !clock_ok {
            self.counters.clock_backwards += 1;
        }
        let now = now_us.max(self.last_tick);
        self.last_tick = now;
        self.inputs = inputs;
        let l = self.limits;
        let motors = match self.last_cmd {
            None => Motors::Disarmed,
            Some(c) if !c.armed => Motors::Disarmed,
            Some(c) => {
                if self.latched || now.saturating_sub(c.t_us) >= l.timeout_us as u64 {
                    if !self.latched {
                        self.latched = true;
                        self.counters.timeouts += 1;
                    }
                    Motors::TimedOut
                } else if l.arm_switch && !inputs.arm_switch {
                    Motors::Killed
                } else {
                    Motors::Running
                }
            }
        };
        self.motors = motors;
        self.esc_out = match (motors, self.last_cmd) {
            (Motors::Running, Some(c)) => {
                c.esc_us.map(|p| self.clamp(p, l.esc_stop_us, l.esc_max_us))
            }
            _ => [l.esc_stop_us; 2],
        };
        let goal = self.goal_pending.take().map(|g| {
            [
                self.clamp(g[0], l.servo_min[0], l.servo_max[0]),
                self.clamp(g[1], l.servo_min[1], l.servo_max[1]),
            ]
        });
        let report_due = now >= self.next_report;
        if report_due {
            self.next_report += l.report_period_us as u64;
            if self.next_report <= now {
                // after a stall, the next period from now
                self.next_report = now + l.report_period_us as u64;
            }
        }
        Outputs {
            esc_us: self.esc_out,
            motors,
            servo_goal: goal,
            report_due,
            prearm: self.prearm,
            feed_watchdog: clock_ok,
        }
    }

    fn clamp(&mut self, v: u16, lo: u16, hi: u16) -> u16 {
        let c = v.clamp(lo, hi);
        self.counters.clamped += u64::from(c != v);
        c
    }

    /// The report frames (heartbeat, status with the pulses being output, and with a
    /// switch the switch) into `out`; returns how many bytes. The heartbeat's counter goes
    /// up by one per report.
    pub fn report(&mut self, out: &mut [u8; REPORT_MAX]) -> usize {
        self.seq = self.seq.wrapping_add(1);
        let i = self.inputs;
        let mut n = 0;
        let mut put = |m: Message| {
            let f = m.encode();
            out[n..n + f.len()].copy_from_slice(&f);
            n += f.len();
        };
        put(Message::Heartbeat { seq: self.seq });
        put(Message::Status {
            battery_mv: i.battery_mv,
            servo_pos: i.servo_pos,
            servo_err: i.servo_err,
            esc_us: self.esc_out,
        });
        if self.limits.arm_switch {
            put(Message::ArmSwitch { arm: i.arm_switch });
        }
        n
    }

    /// The SYNC WRITE of two goal positions to the servos' IDs.
    pub fn servo_packet(&self, goal: [u16; 2]) -> links::Bytes<{ dynamixel::MAX_FRAME }> {
        let [a, b] = self.limits.servo_ids;
        let [ga, gb] = goal.map(u16::to_le_bytes);
        let params = [GOAL_POSITION, 2, a, ga[0], ga[1], b, gb[0], gb[1]];
        dynamixel::Packet {
            id: BROADCAST_ID,
            code: SYNC_WRITE,
            params: &params,
        }
        .encode()
        .expect("8 parameters are within a frame")
    }

    /// The motors' state at the last tick.
    pub fn motors(&self) -> Motors {
        self.motors
    }

    /// The ESC pulses output at the last tick (us).
    pub fn esc_us(&self) -> [u16; 2] {
        self.esc_out
    }

    /// The pre-arm state the Pi last sent (0 ready; 1 until it says otherwise).
    pub fn prearm(&self) -> u8 {
        self.prearm
    }

    /// The last valid actuator command, if any.
    pub fn last_command(&self) -> Option<Command> {
        self.last_cmd
    }

    /// The Pi's last heartbeat counter.
    pub fn pi_heartbeat(&self) -> Option<u32> {
        self.pi_seq
    }

    /// The counters.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
}

#[cfg(test)]
mod tests;
