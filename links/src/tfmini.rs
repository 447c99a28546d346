//! Benewake TFmini-S UART frames (product manual SJ-PM-TFmini-S, sections 5.2-5.4):
//! `59 59 Dist_L Dist_H Strength_L Strength_H Temp_L Temp_H Checksum`, little endian,
//! checksum = low byte of the sum of bytes 0-7; distance in cm, temperature `T/8 - 256` C.
//! Invalid readings (the -1, -2, -4 sentinels, weak or saturated signal) are frames too:
//! the flight core classifies them (`controller::estimation::lidar::distance_m`).

use crate::crc::byte_sum;
use crate::{Codec, Reject, Scan, Scanner};

/// Bytes in a frame.
pub const FRAME_LEN: usize = 9;

/// One decoded frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frame {
    /// Raw distance (cm, or a sentinel).
    pub dist_cm: u16,
    /// Signal strength.
    pub strength: u16,
    /// Raw temperature (`T/8 - 256` deg C).
    pub temp_raw: u16,
}

impl Frame {
    /// The 9 bytes on the wire.
    pub fn encode(&self) -> [u8; FRAME_LEN] {
        let mut b = [0x59, 0x59, 0, 0, 0, 0, 0, 0, 0];
        b[2..4].copy_from_slice(&self.dist_cm.to_le_bytes());
        b[4..6].copy_from_slice(&self.strength.to_le_bytes());
        b[6..8].copy_from_slice(&self.temp_raw.to_le_bytes());
        b[8] = byte_sum(&b[..8]);
        b
    }

    /// Temperature (deg C).
    pub fn temperature(&self) -> f64 {
        self.temp_raw as f64 / 8.0 - 256.0
    }
}

/// The TFmini-S codec.
#[derive(Clone, Copy, Debug, Default)]
pub struct Tfmini;

impl Codec for Tfmini {
    type Frame<'a> = Frame;
    const SYNC: &'static [u8] = &[0x59, 0x59];
    const MAX_FRAME: usize = FRAME_LEN;

    fn scan(&self, b: &[u8]) -> Scan<Frame> {
        let Some(f) = b.get(..FRAME_LEN) else {
            return Scan::NeedMore;
        };
        if byte_sum(&f[..8]) != f[8] {
            return Scan::Reject(Reject::Checksum, 1);
        }
        Scan::Frame(
            FRAME_LEN,
            Frame {
                dist_cm: u16::from_le_bytes([f[2], f[3]]),
                strength: u16::from_le_bytes([f[4], f[5]]),
                temp_raw: u16::from_le_bytes([f[6], f[7]]),
            },
        )
    }
}

/// The lidar's stream (a buffer of 64 bytes: 100 Hz frames, read at 50 Hz).
pub type Parser = Scanner<Tfmini, 64>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manual_layout_and_checksum() {
        // 1.23 m, strength 500, 25 C (raw (25 + 256) * 8 = 2248)
        let f = Frame {
            dist_cm: 123,
            strength: 500,
            temp_raw: 2248,
        };
        // 0x59+0x59+0x7B+0xF4+0x01+0xC8+0x08 = 0x2F2
        assert_eq!(
            f.encode(),
            [0x59, 0x59, 0x7B, 0x00, 0xF4, 0x01, 0xC8, 0x08, 0xF2]
        );
        assert_eq!(f.temperature(), 25.0);
    }

    #[test]
    fn resyncs_through_garbage_bad_checksums_and_split_frames() {
        let good = Frame {
            dist_cm: 60,
            strength: 700,
            temp_raw: 2248,
        };
        let g = good.encode();
        let mut bad = g;
        bad[3] ^= 0x10;
        let mut stream = [0u8; 3 + 9 + 5 + 9];
        stream[..3].copy_from_slice(&[0x00, 0x59, 0x12]);
        stream[3..12].copy_from_slice(&bad);
        stream[12..17].copy_from_slice(&g[..5]); // cut short: a new header follows
        stream[17..].copy_from_slice(&g);
        let mut p = Parser::default();
        let mut n = 0;
        p.feed_frames(&stream, |f| {
            assert_eq!(f, good);
            n += 1
        });
        assert_eq!(n, 1);
        assert!(p.counters.bad_checksum >= 1 && p.counters.skipped > 0);
        for b in g {
            p.feed_frames(&[b], |f| {
                assert_eq!(f, good);
                n += 1
            });
        }
        assert_eq!(n, 2);
    }
}
