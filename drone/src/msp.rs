#![forbid(unsafe_code)]

//! MSP v2 over UART, as optical-flow + range modules (MicoAir MTF-01, Matek 3901-L0X) speak it
//! to INAV/Betaflight (docs/position-sensors.md has the facts and their sources).
//!
//! Frame: `'$' 'X' dir flags function_lo function_hi size_lo size_hi payload[size] crc`, with
//! `dir` one of `'<'` (to the flight controller; what the sensors send), `'>'` (reply) or `'!'`
//! (error reply), and `crc` the CRC-8/DVB-S2 (poly 0xD5, init 0, no reflection, no final XOR)
//! of `flags .. payload`. All multi-byte fields are little endian.
//!
//! The sensors send two functions:
//! - `MSP2_SENSOR_RANGEFINDER` (0x1F01): `quality u8, distance_mm i32` (negative: out of range);
//! - `MSP2_SENSOR_OPTIC_FLOW` (0x1F02): `quality u8, motion_x i32, motion_y i32`.
//!
//! [`Parser`] resynchronises on `$X`, rejects payloads above [`MAX_PAYLOAD`] and bad CRCs,
//! counts both, and is linear in the bytes fed. [`flow_rates_body`] turns the raw motion into
//! body angular flow rates as INAV does, [`body_velocity_from_flow`] inverts the flow model
//! to a body velocity.

use controller::so3::Vec3;

/// MSP2_SENSOR_RANGEFINDER (INAV `msp_protocol_v2_sensor.h`).
pub const MSP2_SENSOR_RANGEFINDER: u16 = 0x1F01;
/// MSP2_SENSOR_OPTIC_FLOW (INAV `msp_protocol_v2_sensor.h`).
pub const MSP2_SENSOR_OPTIC_FLOW: u16 = 0x1F02;

/// The framing is the link layer's (`links::msp`: the codec, its scanner and counters).
pub use links::crc::{crc8_dvb_s2, crc8_dvb_s2_slice};
pub use links::msp::{Direction, Parser, MAX_PAYLOAD, OVERHEAD};

/// One MSP v2 frame that owns its payload (a [`links::msp::Frame`] outlives the parser's
/// buffer as this).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    /// Direction byte.
    pub direction: Direction,
    /// Flags (INAV: bit 0 `MSP_FLAG_DONT_REPLY`).
    pub flags: u8,
    /// Function code.
    pub function: u16,
    /// Payload (at most [`MAX_PAYLOAD`] bytes).
    pub payload: Vec<u8>,
}

/// Why a frame or a message cannot be encoded or decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MspError {
    /// The payload is longer than [`MAX_PAYLOAD`].
    PayloadTooLong {
        /// Its length.
        len: usize,
    },
    /// The payload length does not match the function's layout.
    WrongLength {
        /// The function.
        function: u16,
        /// Bytes the layout has.
        expected: usize,
        /// Bytes received.
        got: usize,
    },
    /// A function this module does not decode.
    UnknownFunction(u16),
}

impl core::fmt::Display for MspError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            MspError::PayloadTooLong { len } => {
                write!(f, "MSP payload of {len} bytes exceeds {MAX_PAYLOAD}")
            }
            MspError::WrongLength {
                function,
                expected,
                got,
            } => write!(
                f,
                "MSP function {function:#06x}: payload of {got} bytes, its layout has {expected}"
            ),
            MspError::UnknownFunction(fun) => write!(f, "unknown MSP function {fun:#06x}"),
        }
    }
}

impl std::error::Error for MspError {}

impl Frame {
    /// A sensor push (`'<'`, flags 0).
    pub fn to_fc(function: u16, payload: Vec<u8>) -> Self {
        Self {
            direction: Direction::ToFc,
            flags: 0,
            function,
            payload,
        }
    }

    /// The frame as the link layer sees it.
    pub fn view(&self) -> links::msp::Frame<'_> {
        links::msp::Frame {
            direction: self.direction,
            flags: self.flags,
            function: self.function,
            payload: &self.payload,
        }
    }

    /// The bytes on the wire.
    pub fn encode(&self) -> Result<Vec<u8>, MspError> {
        match self.view().encode() {
            Ok(b) => Ok(b.to_vec()),
            Err(links::msp::PayloadTooLong(len)) => Err(MspError::PayloadTooLong { len }),
        }
    }

    /// The typed message, or why not.
    pub fn decode(&self) -> Result<Message, MspError> {
        decode(&self.view())
    }
}

impl From<links::msp::Frame<'_>> for Frame {
    fn from(f: links::msp::Frame<'_>) -> Self {
        Self {
            direction: f.direction,
            flags: f.flags,
            function: f.function,
            payload: f.payload.to_vec(),
        }
    }
}

/// The typed message of a frame, or why not.
pub fn decode(f: &links::msp::Frame<'_>) -> Result<Message, MspError> {
    let p = f.payload;
    let need = |expected: usize| {
        if p.len() == expected {
            Ok(())
        } else {
            Err(MspError::WrongLength {
                function: f.function,
                expected,
                got: p.len(),
            })
        }
    };
    let i32_at = |i: usize| i32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
    match f.function {
        MSP2_SENSOR_RANGEFINDER => {
            need(5)?;
            Ok(Message::Rangefinder(Rangefinder {
                quality: p[0],
                distance_mm: i32_at(1),
            }))
        }
        MSP2_SENSOR_OPTIC_FLOW => {
            need(9)?;
            Ok(Message::OpticalFlow(OpticalFlow {
                quality: p[0],
                motion_x: i32_at(1),
                motion_y: i32_at(5),
            }))
        }
        f => Err(MspError::UnknownFunction(f)),
    }
}

/// The messages decoded here: the flight core's readings of the flow module, and the
/// conversions the core applies to them (one home, `controller::flight::flow`).
pub use controller::flight::flow::{
    flow_counts, flow_rates_body, FlowInvalid, FlowQualityGate, OpticalFlow, RangeInvalid,
    Rangefinder, INAV_DEFAULT_OPFLOW_SCALE,
};
pub use controller::flight::FlowMessage as Message;

/// The wire side of the flow module's readings: their payloads and frames.
pub trait SensorFrame {
    /// The payload bytes.
    fn payload_bytes(&self) -> Vec<u8>;
    /// The MSP v2 function.
    fn function(&self) -> u16;
    /// The frame a sensor sends.
    fn frame(&self) -> Frame {
        Frame::to_fc(self.function(), self.payload_bytes())
    }
}

impl SensorFrame for Rangefinder {
    fn payload_bytes(&self) -> Vec<u8> {
        let mut b = vec![self.quality];
        b.extend_from_slice(&self.distance_mm.to_le_bytes());
        b
    }
    fn function(&self) -> u16 {
        MSP2_SENSOR_RANGEFINDER
    }
}

impl SensorFrame for OpticalFlow {
    fn payload_bytes(&self) -> Vec<u8> {
        let mut b = vec![self.quality];
        b.extend_from_slice(&self.motion_x.to_le_bytes());
        b.extend_from_slice(&self.motion_y.to_le_bytes());
        b
    }
    fn function(&self) -> u16 {
        MSP2_SENSOR_OPTIC_FLOW
    }
}

/// Body velocity (m/s, FLU x and y) from flow rates (rad/s, [`flow_rates_body`]), the
/// gyro's body rates averaged over the same interval (rad/s, FLU) and the range along the
/// sensor axis (m): `v_x = -(rate_y - omega_y) r`, `v_y = (rate_x - omega_x) r`, INAV's
/// `estimationCalculateCorrection_XY_FLOW` with this project's frame. The mathematics is the
/// controller's (`controller::estimation::position::flow_body_velocity`, eq. E5 of
/// docs/position-control.md); this is its name on the sensor side.
pub fn body_velocity_from_flow(rate: [f64; 2], gyro: Vec3, range_m: f64) -> [f64; 2] {
    controller::estimation::position::flow_body_velocity(rate, &gyro, range_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frames a parser finds in `bytes`.
    fn frames(p: &mut Parser, bytes: &[u8]) -> Vec<Frame> {
        let mut out = Vec::new();
        p.feed_frames(bytes, |f| out.push(Frame::from(f)));
        out
    }

    /// Reproducible noise bytes (xorshift64*).
    fn noise_bytes(seed: u64, n: usize) -> Vec<u8> {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        (0..n)
            .map(|_| {
                x ^= x >> 12;
                x ^= x << 25;
                x ^= x >> 27;
                (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 56) as u8
            })
            .collect()
    }

    /// The two sample frames of INAV's wiki page "MSP V2" (section "Sample Message"):
    /// MSP_IDENT as a v2 request, and the "Hello flying world" reply (function 0x4242, flags
    /// 0xA5, 18-byte payload).
    #[test]
    fn frames_match_the_inav_wiki_samples() {
        let ident = [0x24, 0x58, 0x3c, 0x00, 0x64, 0x00, 0x00, 0x00, 0x8f];
        assert_eq!(Frame::to_fc(0x0064, vec![]).encode().unwrap(), ident);
        let hello = Frame {
            direction: Direction::FromFc,
            flags: 0xA5,
            function: 0x4242,
            payload: b"Hello flying world".to_vec(),
        };
        let mut want = vec![0x24, 0x58, 0x3e, 0xa5, 0x42, 0x42, 0x12, 0x00];
        want.extend_from_slice(b"Hello flying world");
        want.push(0x82);
        assert_eq!(hello.encode().unwrap(), want);
        let mut p = Parser::default();
        let out = frames(&mut p, &[&ident[..], &want[..]].concat());
        assert_eq!(out, vec![Frame::to_fc(0x0064, vec![]), hello]);
    }

    /// Exact bytes of the two sensor frames.
    #[test]
    fn sensor_frames_encode_to_exact_bytes_and_decode_back() {
        let r = Rangefinder {
            quality: 255,
            distance_mm: 1234,
        };
        let b = r.frame().encode().unwrap();
        let body = [0x00, 0x01, 0x1F, 0x05, 0x00, 0xFF, 0xD2, 0x04, 0x00, 0x00];
        let crc = body.iter().fold(0, |c, &x| crc8_dvb_s2(c, x));
        let mut want = vec![0x24, 0x58, 0x3C];
        want.extend_from_slice(&body);
        want.push(crc);
        assert_eq!(b, want);
        let f = OpticalFlow {
            quality: 200,
            motion_x: -3,
            motion_y: 70000,
        };
        let b2 = f.frame().encode().unwrap();
        let body2 = [
            0x00, 0x02, 0x1F, 0x09, 0x00, 0xC8, 0xFD, 0xFF, 0xFF, 0xFF, 0x70, 0x11, 0x01, 0x00,
        ];
        let crc2 = body2.iter().fold(0, |c, &x| crc8_dvb_s2(c, x));
        let mut want2 = vec![0x24, 0x58, 0x3C];
        want2.extend_from_slice(&body2);
        want2.push(crc2);
        assert_eq!(b2, want2);

        let mut p = Parser::default();
        let out = frames(&mut p, &[b.clone(), b2.clone()].concat());
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].decode(), Ok(Message::Rangefinder(r)));
        assert_eq!(out[1].decode(), Ok(Message::OpticalFlow(f)));
        assert_eq!(r.distance_m(), Ok(1.234));
        assert_eq!(
            Rangefinder {
                quality: 0,
                distance_mm: 500
            }
            .distance_m(),
            Err(RangeInvalid::ZeroQuality)
        );
        assert_eq!(
            Rangefinder {
                quality: 255,
                distance_mm: -1
            }
            .distance_m(),
            Err(RangeInvalid::OutOfRange)
        );
        assert_eq!(f.quality_percent(), 78);
    }

    #[test]
    fn decode_errors_name_the_problem() {
        let short = Frame::to_fc(MSP2_SENSOR_OPTIC_FLOW, vec![1, 2, 3]);
        assert_eq!(
            short.decode(),
            Err(MspError::WrongLength {
                function: MSP2_SENSOR_OPTIC_FLOW,
                expected: 9,
                got: 3
            })
        );
        let msg = short.decode().unwrap_err().to_string();
        assert!(
            msg.contains("0x1f02") && msg.contains('9') && msg.contains('3'),
            "{msg}"
        );
        assert_eq!(
            Frame::to_fc(MSP2_SENSOR_RANGEFINDER, vec![0; 9]).decode(),
            Err(MspError::WrongLength {
                function: MSP2_SENSOR_RANGEFINDER,
                expected: 5,
                got: 9
            })
        );
        assert_eq!(
            Frame::to_fc(0x1F03, vec![]).decode(),
            Err(MspError::UnknownFunction(0x1F03))
        );
        assert_eq!(
            Frame::to_fc(1, vec![0; 256]).encode(),
            Err(MspError::PayloadTooLong { len: 256 })
        );
        assert!(Frame::to_fc(1, vec![0; 255]).encode().is_ok());
    }

    #[test]
    fn garbage_truncation_bad_crc_and_oversize_then_resync() {
        let good = OpticalFlow {
            quality: 255,
            motion_x: 5,
            motion_y: -7,
        }
        .frame()
        .encode()
        .unwrap();
        let range = Rangefinder {
            quality: 100,
            distance_mm: 800,
        }
        .frame()
        .encode()
        .unwrap();
        let mut bad = good.clone();
        bad[10] ^= 0x01; // payload bit flip
                         // oversize header: $X< flags, function, size 0x0100 = 256
        let oversize = [b'$', b'X', b'<', 0, 0x02, 0x1F, 0x00, 0x01, 0xAA];
        let mut stream = vec![0x00, b'$', 0x13, b'$', b'X', b'?'];
        stream.extend_from_slice(&bad);
        stream.extend_from_slice(&oversize);
        stream.extend_from_slice(&good[..7]); // truncated, then a good frame
        stream.extend_from_slice(&range);
        stream.extend_from_slice(&[0xFF, 0x24]);
        stream.extend_from_slice(&good);
        let mut p = Parser::default();
        let out = frames(&mut p, &stream);
        let msgs: Vec<_> = out.iter().map(|f| f.decode().unwrap()).collect();
        assert_eq!(msgs.len(), 2, "{msgs:?}");
        assert!(matches!(msgs[0], Message::Rangefinder(r) if r.distance_mm == 800));
        assert!(matches!(msgs[1], Message::OpticalFlow(f) if f.motion_y == -7));
        let c = p.counters;
        assert!(c.bad_checksum >= 1, "bad crc {}", c.bad_checksum);
        // the oversize header, and the truncated frame whose size field runs into the next
        // frame's '$' (size 0x2409)
        assert_eq!(c.oversize, 2);
        assert!(c.skipped > 0);
        assert_eq!(p.pending(), 0);
        // byte by byte delivery of one frame
        let n: usize = good.iter().map(|&x| frames(&mut p, &[x]).len()).sum();
        assert_eq!(n, 1);
        // a frame cut at the end waits for its tail
        assert!(frames(&mut p, &good[..12]).is_empty() && p.pending() == 12);
        assert_eq!(frames(&mut p, &good[12..]).len(), 1);
    }

    /// A 1 MB feed of adversarial garbage (runs of `$X<` headers with large sizes and
    /// near-valid frames) between good frames: no frame lost, bounded moves and work.
    #[test]
    fn a_megabyte_feed_is_linear_and_loses_no_frame() {
        let good = OpticalFlow {
            quality: 255,
            motion_x: 1,
            motion_y: 2,
        }
        .frame()
        .encode()
        .unwrap();
        let mut feed = Vec::new();
        let mut n_frames = 0;
        let mut k = 0u32;
        while feed.len() < 1 << 20 {
            for _ in 0..20 {
                feed.extend_from_slice(b"$X<");
                feed.push(k as u8);
            }
            feed.extend_from_slice(&[b'$'; 50]);
            feed.extend_from_slice(&[b'$', b'X', b'>', 0, 0, 0, 0xFF, 0xFF]); // oversize
            feed.extend_from_slice(&good);
            n_frames += 1;
            k = k.wrapping_add(1);
        }
        let max = (MAX_PAYLOAD + OVERHEAD) as u64;
        let mut p = Parser::default();
        assert_eq!(frames(&mut p, &feed).len(), n_frames);
        let c = p.counters;
        assert!(c.moved <= feed.len() as u64, "moved {}", c.moved);
        assert!(c.work <= (max + 1) * feed.len() as u64, "work {}", c.work);
        let mut q = Parser::default();
        let mut calls = 0u64;
        let mut n = 0;
        for c in feed.chunks(61) {
            n += frames(&mut q, c).len();
            calls += 1;
        }
        assert_eq!(n, n_frames);
        assert!(q.counters.moved <= max * calls);
        // random bytes: within the bound, and no frame invented by chance more than rarely
        let noise = noise_bytes(1, 1 << 20);
        let mut z = Parser::default();
        assert!(frames(&mut z, &noise).len() <= 1);
        assert!(z.counters.work <= (max + 1) * noise.len() as u64);
        // the worst case: back-to-back 8-byte headers announcing 255 bytes, each one a CRC of
        // 260 bytes that fails; no frame invented
        let mut worst = Vec::new();
        while worst.len() < 1 << 17 {
            worst.extend_from_slice(&[b'$', b'X', b'<', 0, 0, 0, 0xFF, 0x00]);
        }
        let mut w = Parser::default();
        assert!(frames(&mut w, &worst).is_empty());
        let n = worst.len() as u64;
        assert!(w.counters.work <= (max + 1) * n);
        assert_eq!(w.counters.bad_checksum, n / 8 - 32); // the last 32 headers wait for their payload
    }
}
