//! The flight-board link: UART at 115200 between the Raspberry Pi and the microcontroller
//! board that drives the two ESCs (PWM) and the two AX-12A tilt servos. The protocol is
//! this project's (specified in docs/board-protocol.md):
//!
//! `AA 55 LEN TYPE PAYLOAD[LEN] CRC_L CRC_H`, with CRC-16/CCITT-FALSE (poly 0x1021, init
//! 0xFFFF, no reflection, no final XOR) over `LEN TYPE PAYLOAD`. All multi-byte fields are
//! little endian. The parser resynchronises on `AA 55`; bad CRCs and impossible lengths are
//! rejected and counted.

/// Start-of-frame bytes.
pub const SYNC: [u8; 2] = [0xAA, 0x55];
/// Largest payload.
pub const MAX_PAYLOAD: usize = 64;

/// CRC-16/CCITT-FALSE.
pub fn crc16(data: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &b in data {
        crc ^= (b as u16) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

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

    fn payload(&self) -> Vec<u8> {
        let mut p = Vec::new();
        match *self {
            Message::Actuators {
                esc_us,
                servo,
                armed,
            } => {
                for v in esc_us.iter().chain(servo.iter()) {
                    p.extend_from_slice(&v.to_le_bytes());
                }
                p.push(armed as u8);
            }
            Message::Heartbeat { seq } => p.extend_from_slice(&seq.to_le_bytes()),
            Message::ArmSwitch { arm } => p.push(arm as u8),
            Message::PreArm { status } => p.push(status),
            Message::Sync {
                t_us,
                lidar_bytes,
                board_bytes,
                flow_bytes,
                mocap_datagrams,
            } => {
                for v in [t_us, lidar_bytes, board_bytes, flow_bytes, mocap_datagrams] {
                    p.extend_from_slice(&v.to_le_bytes());
                }
            }
            Message::Status {
                battery_mv,
                servo_pos,
                servo_err,
                esc_us,
            } => {
                p.extend_from_slice(&battery_mv.to_le_bytes());
                for v in servo_pos {
                    p.extend_from_slice(&v.to_le_bytes());
                }
                p.extend_from_slice(&servo_err);
                for v in esc_us {
                    p.extend_from_slice(&v.to_le_bytes());
                }
            }
            Message::Imu { acc, gyro, mag } => {
                for v in acc.iter().chain(gyro.iter()).chain(mag.iter()) {
                    p.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        p
    }

    /// The framed bytes.
    pub fn encode(&self) -> Vec<u8> {
        let payload = self.payload();
        let mut f = Vec::with_capacity(payload.len() + 6);
        f.extend_from_slice(&SYNC);
        f.push(payload.len() as u8);
        f.push(self.type_code());
        f.extend_from_slice(&payload);
        let crc = crc16(&f[2..]);
        f.extend_from_slice(&crc.to_le_bytes());
        f
    }

    fn decode(ty: u8, p: &[u8]) -> Option<Message> {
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

/// Counters of the parser.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Valid messages.
    pub messages: u64,
    /// Frames with a bad CRC.
    pub crc_errors: u64,
    /// Frames of an unknown type or a wrong length for their type.
    pub malformed: u64,
    /// Bytes skipped while resynchronising.
    pub skipped: u64,
}

/// Incremental link parser. Linear in the bytes fed: a cursor walks the buffer and the
/// consumed prefix is dropped once per [`Parser::feed`] (what is left then is shorter than
/// a frame, so at most `MAX_PAYLOAD + 6` bytes are moved per call).
#[derive(Default, Debug)]
pub struct Parser {
    buf: Vec<u8>,
    /// Counters.
    pub stats: LinkStats,
    moved: u64,
}

impl Parser {
    /// Feeds bytes; appends the valid messages found.
    pub fn feed(&mut self, bytes: &[u8], out: &mut Vec<Message>) {
        self.buf.extend_from_slice(bytes);
        let mut head = 0usize;
        loop {
            let b = &self.buf[head..];
            let Some(start) = b.windows(2).position(|w| w == SYNC) else {
                let keep = usize::from(b.last() == Some(&SYNC[0]));
                self.stats.skipped += (b.len() - keep) as u64;
                head += b.len() - keep;
                break;
            };
            self.stats.skipped += start as u64;
            head += start;
            let b = &self.buf[head..];
            if b.len() < 4 {
                break;
            }
            let len = b[2] as usize;
            if len > MAX_PAYLOAD {
                self.stats.malformed += 1;
                head += 2;
                continue;
            }
            let total = 4 + len + 2;
            if b.len() < total {
                break;
            }
            let crc = u16::from_le_bytes([b[total - 2], b[total - 1]]);
            if crc16(&b[2..total - 2]) != crc {
                self.stats.crc_errors += 1;
                head += 2;
                continue;
            }
            match Message::decode(b[3], &b[4..4 + len]) {
                Some(m) => {
                    self.stats.messages += 1;
                    out.push(m);
                }
                None => self.stats.malformed += 1,
            }
            head += total;
        }
        self.moved += (self.buf.len() - head) as u64;
        self.buf.drain(..head);
    }

    /// Bytes moved inside the buffer so far (a work counter: at most `MAX_PAYLOAD + 6` per
    /// `feed`).
    pub fn moved(&self) -> u64 {
        self.moved
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc16_ccitt_false_check_value() {
        // the catalogue check value of CRC-16/CCITT-FALSE
        assert_eq!(crc16(b"123456789"), 0x29B1);
        assert_eq!(crc16(b""), 0xFFFF);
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
            Message::Status {
                battery_mv: 22_200,
                servo_pos: [500, 530],
                servo_err: [0, 0x20],
                esc_us: [1000, 1000],
            },
            Message::Imu {
                acc: [0.1, -0.2, 9.8],
                gyro: [0.01, 0.02, 0.03],
                mag: [0.4, 0.0, -0.1],
            },
        ];
        let mut p = Parser::default();
        let mut out = Vec::new();
        for m in &msgs {
            p.feed(&m.encode(), &mut out);
        }
        assert_eq!(out, msgs);
        // byte layout of a heartbeat: AA 55 04 02 EF BE AD DE crc
        let hb = Message::Heartbeat { seq: 0xDEADBEEF }.encode();
        assert_eq!(&hb[..8], &[0xAA, 0x55, 0x04, 0x02, 0xEF, 0xBE, 0xAD, 0xDE]);
        assert_eq!(u16::from_le_bytes([hb[8], hb[9]]), crc16(&hb[2..8]));
    }

    #[test]
    fn corrupted_truncated_and_unknown_frames_are_rejected_and_counted() {
        let good = Message::Heartbeat { seq: 7 }.encode();
        let mut corrupt = good.clone();
        corrupt[5] ^= 0x01;
        let unknown = {
            let mut f = vec![0xAA, 0x55, 1, 0x7E, 0];
            let c = crc16(&f[2..]);
            f.extend_from_slice(&c.to_le_bytes());
            f
        };
        let mut p = Parser::default();
        let mut out = Vec::new();
        let mut stream = vec![0x13, 0xAA];
        stream.extend_from_slice(&corrupt);
        stream.extend_from_slice(&good[..6]); // truncated, then a new frame starts
        stream.extend_from_slice(&unknown);
        stream.extend_from_slice(&good);
        p.feed(&stream, &mut out);
        assert_eq!(out, vec![Message::Heartbeat { seq: 7 }]);
        assert_eq!(p.stats.crc_errors, 2); // the corrupted one, and the truncated one swallowing the next bytes
        assert_eq!(p.stats.malformed, 1);
        assert!(p.stats.skipped > 0);
    }

    /// A 1 MB feed: before, each resync drained the buffer's front (`drain(..2)` per bad
    /// header), quadratic. Now the work counter shows a bounded move per feed.
    #[test]
    fn a_megabyte_feed_is_linear_and_loses_no_frame() {
        let good = Message::Heartbeat { seq: 7 }.encode();
        let mut feed = Vec::new();
        let mut frames = 0;
        while feed.len() < 1 << 20 {
            // AA 55 headers with bad CRCs and impossible lengths
            for _ in 0..20 {
                feed.extend_from_slice(&[0xAA, 0x55, 0x01, 0x02, 0x00, 0x00, 0x00]);
                feed.extend_from_slice(&[0xAA, 0x55, 0xFF]);
            }
            feed.extend_from_slice(&[0x00; 8]);
            feed.extend_from_slice(&good);
            frames += 1;
        }
        let mut p = Parser::default();
        let mut out = Vec::new();
        p.feed(&feed, &mut out);
        assert_eq!(out.len(), frames);
        assert!(out.iter().all(|m| *m == Message::Heartbeat { seq: 7 }));
        assert!(p.moved() <= (MAX_PAYLOAD + 6) as u64, "moved {}", p.moved());
        assert!(p.stats.crc_errors > 0 && p.stats.malformed > 0);
        let mut q = Parser::default();
        let mut out = Vec::new();
        let mut calls = 0u64;
        for c in feed.chunks(33) {
            q.feed(c, &mut out);
            calls += 1;
        }
        assert_eq!(out.len(), frames);
        assert!(q.moved() <= (MAX_PAYLOAD + 6) as u64 * calls);
    }
}
