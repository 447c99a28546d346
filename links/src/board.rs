//! The flight-board link: UART at 115200 between the Raspberry Pi and the microcontroller
//! board that drives the two ESCs (PWM) and the two AX-12A tilt servos. The protocol is
//! this project's (specified in docs/board-protocol.md):
//!
//! `AA 55 LEN TYPE PAYLOAD[LEN] CRC_L CRC_H`, with CRC-16/CCITT-FALSE over `LEN TYPE
//! PAYLOAD`. All multi-byte fields are little endian. A length above [`MAX_PAYLOAD`] or a
//! bad CRC rejects the header; a frame with a good CRC but an unknown type or a wrong length
//! for its type is malformed. The same codec serves both ends of the link.

use crate::crc::crc16_ccitt_false as crc16;
use crate::{Bytes, Codec, Reject, Scan, Scanner};

/// Start-of-frame bytes.
pub const SYNC: [u8; 2] = [0xAA, 0x55];
/// Largest payload.
pub const MAX_PAYLOAD: usize = 64;
/// The longest frame: sync, length, type, payload, CRC.
pub const MAX_FRAME: usize = MAX_PAYLOAD + 6;

/// Messages on the link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Message {
    /// 0x01, host to board: ESC pulse widths (us) and servo goal positions (AX units),
    /// `armed` (0/1): the board drives the ESCs only while armed and otherwise holds them
    /// at their minimum.
    Actuators {
        /// Left and right ESC pulse (us).
        esc_us: [u16; 2],
        /// Left and right servo goal (AX-12A units).
        servo: [u16; 2],
        /// Armed flag.
        armed: bool,
    },
    /// 0x02, both ways: a heartbeat with a counter.
    Heartbeat {
        /// Sequence number.
        seq: u32,
    },
    /// 0x03, board to host: the pilot's arm switch (from the RC receiver).
    ArmSwitch {
        /// Requested state.
        arm: bool,
    },
    /// 0x81, board to host: battery, servo positions and error bits, the ESC pulses applied.
    Status {
        /// Battery voltage (mV).
        battery_mv: u16,
        /// Servo present positions (units).
        servo_pos: [u16; 2],
        /// Servo error bits (Dynamixel status error byte).
        servo_err: [u8; 2],
        /// ESC pulses being output (us).
        esc_us: [u16; 2],
    },
    /// 0x04, host to board: the pre-arm state, 0 ready to arm, otherwise why arming is
    /// refused (1 calibrating, 2 moved during calibration, 3 gyro bias out of range,
    /// 4 accelerometer norm, 5 magnetic field anomalous, 6 degenerate, 7 non-finite);
    /// the board shows it to the pilot (LED, telemetry).
    PreArm {
        /// The code.
        status: u8,
    },
    /// 0x11, SIL only, lockstep: the simulated clock. Everything the simulator sent for
    /// times up to `t_us` precedes it on the IMU stream, and it had written `lidar_bytes` to
    /// the lidar port and `board_bytes` to the board port by then (totals since the start),
    /// so the flight program can wait for exactly those bytes before it ticks. With position
    /// control the simulator also counts the bytes written to the flow module's port and the
    /// motion-capture datagrams sent (40-byte payload; the 24-byte form has them zero).
    Sync {
        /// Simulated time (us).
        t_us: u64,
        /// Bytes written to the lidar port so far.
        lidar_bytes: u64,
        /// Bytes written to the board port so far.
        board_bytes: u64,
        /// Bytes written to the flow module's port so far.
        flow_bytes: u64,
        /// Motion-capture datagrams sent so far.
        mocap_datagrams: u64,
    },
    /// 0x10, SIL only: one IMU sample (specific force m/s^2, rate rad/s, field gauss, body
    /// axes) streamed on its own pty in place of the I2C bus.
    Imu {
        /// Accelerometer.
        acc: [f32; 3],
        /// Gyroscope.
        gyro: [f32; 3],
        /// Magnetometer.
        mag: [f32; 3],
    },
}

impl Message {
    fn type_code(&self) -> u8 {
        match self {
            Message::Actuators { .. } => 0x01,
            Message::Heartbeat { .. } => 0x02,
            Message::ArmSwitch { .. } => 0x03,
            Message::Status { .. } => 0x81,
            Message::Imu { .. } => 0x10,
            Message::PreArm { .. } => 0x04,
            Message::Sync { .. } => 0x11,
        }
    }

    fn payload(&self) -> Bytes<MAX_PAYLOAD> {
        let mut p = Bytes::new();
        match *self {
            Message::Actuators {
                esc_us,
                servo,
                armed,
            } => {
                for v in esc_us.iter().chain(servo.iter()) {
                    p.put(&v.to_le_bytes());
                }
                p.put(&[armed as u8]);
            }
            Message::Heartbeat { seq } => p.put(&seq.to_le_bytes()),
            Message::ArmSwitch { arm } => p.put(&[arm as u8]),
            Message::PreArm { status } => p.put(&[status]),
            Message::Sync {
                t_us,
                lidar_bytes,
                board_bytes,
                flow_bytes,
                mocap_datagrams,
            } => {
                for v in [t_us, lidar_bytes, board_bytes, flow_bytes, mocap_datagrams] {
                    p.put(&v.to_le_bytes());
                }
            }
            Message::Status {
                battery_mv,
                servo_pos,
                servo_err,
                esc_us,
            } => {
                p.put(&battery_mv.to_le_bytes());
                for v in servo_pos {
                    p.put(&v.to_le_bytes());
                }
                p.put(&servo_err);
                for v in esc_us {
                    p.put(&v.to_le_bytes());
                }
            }
            Message::Imu { acc, gyro, mag } => {
                for v in acc.iter().chain(gyro.iter()).chain(mag.iter()) {
                    p.put(&v.to_le_bytes());
                }
            }
        }
        p
    }

    /// The framed bytes.
    pub fn encode(&self) -> Bytes<MAX_FRAME> {
        let payload = self.payload();
        let mut f = Bytes::new();
        f.put(&SYNC);
        f.put(&[payload.len() as u8, self.type_code()]);
        f.put(&payload);
        let crc = crc16(&f[2..]);
        f.put(&crc.to_le_bytes());
        f
    }

    /// The message of a type and payload, if it is one.
    pub fn decode(ty: u8, p: &[u8]) -> Option<Message> {
        let u16at = |i: usize| u16::from_le_bytes([p[i], p[i + 1]]);
        let f32at = |i: usize| f32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
        Some(match (ty, p.len()) {
            (0x01, 9) => Message::Actuators {
                esc_us: [u16at(0), u16at(2)],
                servo: [u16at(4), u16at(6)],
                armed: p[8] != 0,
            },
            (0x02, 4) => Message::Heartbeat {
                seq: u32::from_le_bytes([p[0], p[1], p[2], p[3]]),
            },
            (0x03, 1) => Message::ArmSwitch { arm: p[0] != 0 },
            (0x04, 1) => Message::PreArm { status: p[0] },
            (0x11, 24) | (0x11, 40) => {
                let u64at = |i: usize| {
                    let mut b = [0u8; 8];
                    b.copy_from_slice(&p[i..i + 8]);
                    u64::from_le_bytes(b)
                };
                let long = p.len() == 40;
                Message::Sync {
                    t_us: u64at(0),
                    lidar_bytes: u64at(8),
                    board_bytes: u64at(16),
                    flow_bytes: if long { u64at(24) } else { 0 },
                    mocap_datagrams: if long { u64at(32) } else { 0 },
                }
            }
            (0x81, 12) => Message::Status {
                battery_mv: u16at(0),
                servo_pos: [u16at(2), u16at(4)],
                servo_err: [p[6], p[7]],
                esc_us: [u16at(8), u16at(10)],
            },
            (0x10, 36) => {
                let v = |k: usize| [f32at(k), f32at(k + 4), f32at(k + 8)];
                Message::Imu {
                    acc: v(0),
                    gyro: v(12),
                    mag: v(24),
                }
            }
            _ => return None,
        })
    }
}

/// The board link's codec (both ends).
#[derive(Clone, Copy, Debug, Default)]
pub struct Board;

impl Codec for Board {
    type Frame<'a> = Message;
    const SYNC: &'static [u8] = &SYNC;
    const MAX_FRAME: usize = MAX_FRAME;

    fn scan(&self, b: &[u8]) -> Scan<Message> {
        if b.len() < 4 {
            return Scan::NeedMore;
        }
        let len = b[2] as usize;
        if len > MAX_PAYLOAD {
            return Scan::Reject(Reject::Oversize, 2);
        }
        let total = 4 + len + 2;
        if b.len() < total {
            return Scan::NeedMore;
        }
        let crc = u16::from_le_bytes([b[total - 2], b[total - 1]]);
        if crc16(&b[2..total - 2]) != crc {
            return Scan::Reject(Reject::Checksum, 2);
        }
        match Message::decode(b[3], &b[4..4 + len]) {
            Some(m) => Scan::Frame(total, m),
            None => Scan::Reject(Reject::Malformed, total),
        }
    }
}

/// One end of the board link (a buffer of four frames).
pub type Parser = Scanner<Board, { 4 * MAX_FRAME }>;

#[cfg(test)]
mod tests {
    use super::*;

    fn feed_all(p: &mut Parser, bytes: &[u8], out: &mut [Option<Message>], n: &mut usize) {
        p.feed_frames(bytes, |m| {
            out[*n] = Some(m);
            *n += 1;
        });
    }

    #[test]
    fn every_message_round_trips() {
        let msgs = [
            Message::Actuators {
                esc_us: [1100, 1900],
                servo: [512, 600],
                armed: true,
            },
            Message::Heartbeat { seq: 0xDEADBEEF },
            Message::ArmSwitch { arm: true },
            Message::PreArm { status: 3 },
            Message::Status {
                battery_mv: 22_200,
                servo_pos: [500, 530],
                servo_err: [0, 0x20],
                esc_us: [1000, 1000],
            },
            Message::Sync {
                t_us: 1,
                lidar_bytes: 2,
                board_bytes: 3,
                flow_bytes: 4,
                mocap_datagrams: 5,
            },
            Message::Imu {
                acc: [0.1, -0.2, 9.8],
                gyro: [0.01, 0.02, 0.03],
                mag: [0.4, 0.0, -0.1],
            },
        ];
        let mut p = Parser::default();
        let mut out = [None; 8];
        let mut n = 0;
        for m in &msgs {
            feed_all(&mut p, &m.encode(), &mut out, &mut n);
        }
        assert_eq!(n, msgs.len());
        for (a, b) in out.iter().zip(&msgs) {
            assert_eq!(a.as_ref(), Some(b));
        }
        // byte layout of a heartbeat: AA 55 04 02 EF BE AD DE crc
        let hb = Message::Heartbeat { seq: 0xDEADBEEF }.encode();
        assert_eq!(&hb[..8], &[0xAA, 0x55, 0x04, 0x02, 0xEF, 0xBE, 0xAD, 0xDE]);
        assert_eq!(u16::from_le_bytes([hb[8], hb[9]]), crc16(&hb[2..8]));
    }

    #[test]
    fn corrupted_truncated_and_unknown_frames_are_rejected_and_counted() {
        let good = Message::Heartbeat { seq: 7 }.encode();
        let mut corrupt = [0u8; 10];
        corrupt.copy_from_slice(&good);
        corrupt[5] ^= 0x01;
        let mut unknown = [0xAA, 0x55, 1, 0x7E, 0, 0, 0];
        let c = crc16(&unknown[2..5]);
        unknown[5..].copy_from_slice(&c.to_le_bytes());
        let mut p = Parser::default();
        let mut out = [None; 4];
        let mut n = 0;
        for part in [&[0x13, 0xAA][..], &corrupt, &good[..6], &unknown, &good] {
            feed_all(&mut p, part, &mut out, &mut n);
        }
        assert_eq!(n, 1);
        assert_eq!(out[0], Some(Message::Heartbeat { seq: 7 }));
        // the corrupted one, and the truncated one swallowing the next bytes
        assert_eq!(p.counters.bad_checksum, 2);
        assert_eq!(p.counters.malformed, 1);
        assert!(p.counters.skipped > 0);
    }

    #[test]
    fn a_long_feed_is_linear_and_loses_no_frame() {
        let good = Message::Heartbeat { seq: 7 }.encode();
        let mut chunk = [0u8; 20 * 10 + 8 + 10];
        for k in 0..20 {
            // AA 55 headers with bad CRCs and impossible lengths
            chunk[10 * k..10 * k + 10]
                .copy_from_slice(&[0xAA, 0x55, 0x01, 0x02, 0x00, 0x00, 0x00, 0xAA, 0x55, 0xFF]);
        }
        chunk[208..].copy_from_slice(&good);
        let mut p = Parser::default();
        let mut frames = 0u64;
        let rounds = 5000u64;
        for _ in 0..rounds {
            p.feed_frames(&chunk, |m| {
                assert_eq!(m, Message::Heartbeat { seq: 7 });
                frames += 1
            });
        }
        assert_eq!(frames, rounds);
        let c = p.counters;
        assert!(c.bad_checksum > 0 && c.oversize > 0);
        let fed = rounds * chunk.len() as u64;
        assert!(c.work <= (MAX_FRAME as u64 + 1) * fed);
        assert!(c.moved <= fed, "moved {}", c.moved);
    }
}
