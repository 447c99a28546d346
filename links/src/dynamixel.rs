//! Dynamixel Protocol 1.0 framing (ROBOTIS eManual; docs/hardware.md has the facts).
//!
//! Instruction `FF FF ID LEN INSTR P1..PN CHK` and status `FF FF ID LEN ERROR P1..PN CHK`,
//! `LEN = N + 2`, `CHK = !(ID + LEN + INSTR/ERROR + sum P)` (low byte). The same codec
//! serves the driver (building instructions, reading status) and the simulated servo
//! (reading instructions, building status). A third `FF` shifts the header by one byte; a
//! length below 2 is not a frame.

use crate::crc::dynamixel_checksum as checksum;
use crate::{Bytes, Codec, Reject, Scan, Scanner};

/// The longest frame: `FF FF ID LEN` and `LEN` = 255 bytes.
pub const MAX_FRAME: usize = 4 + 255;
/// The most parameters a frame holds.
pub const MAX_PARAMS: usize = 255 - 2;

/// A packet, its parameters in the scanner's buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Packet<'a> {
    /// Servo ID.
    pub id: u8,
    /// Instruction code or error byte.
    pub code: u8,
    /// Parameters.
    pub params: &'a [u8],
}

impl Packet<'_> {
    /// The bytes on the wire, or `None` for more than [`MAX_PARAMS`] parameters.
    pub fn encode(&self) -> Option<Bytes<MAX_FRAME>> {
        if self.params.len() > MAX_PARAMS {
            return None;
        }
        let mut p = Bytes::new();
        p.put(&[
            0xFF,
            0xFF,
            self.id,
            (self.params.len() + 2) as u8,
            self.code,
        ]);
        p.put(self.params);
        let chk = checksum(&p[2..]);
        p.put(&[chk]);
        Some(p)
    }
}

/// The Protocol 1.0 codec.
#[derive(Clone, Copy, Debug, Default)]
pub struct Dynamixel;

impl Codec for Dynamixel {
    type Frame<'a> = Packet<'a>;
    const SYNC: &'static [u8] = &[0xFF, 0xFF];
    const MAX_FRAME: usize = MAX_FRAME;

    fn scan<'a>(&self, b: &'a [u8]) -> Scan<Packet<'a>> {
        if b.len() < 4 {
            return Scan::NeedMore;
        }
        if b[2] == 0xFF {
            return Scan::Skip(1);
        }
        let len = b[3] as usize;
        if len < 2 {
            return Scan::Skip(2);
        }
        let total = 4 + len;
        let Some(frame) = b.get(..total) else {
            return Scan::NeedMore;
        };
        if checksum(&frame[2..total - 1]) != frame[total - 1] {
            return Scan::Reject(Reject::Checksum, 1);
        }
        Scan::Frame(
            total,
            Packet {
                id: frame[2],
                code: frame[4],
                params: &frame[5..total - 1],
            },
        )
    }
}

/// One end of the servo bus (a buffer of two frames).
pub type Parser = Scanner<Dynamixel, { 2 * MAX_FRAME }>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Found;

    #[test]
    fn manual_ping_and_its_status() {
        // eManual 1.0: PING ID 1 is FF FF 01 02 01 FB; its status FF FF 01 02 00 FC
        let ping = Packet {
            id: 1,
            code: 1,
            params: &[],
        };
        assert_eq!(
            &*ping.encode().unwrap(),
            &[0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB]
        );
        let mut p = Parser::default();
        let mut got = None;
        p.feed_frames(&[0xFF, 0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC], |k| {
            got = Some((k.id, k.code, k.params.len()))
        });
        assert_eq!(got, Some((1, 0, 0)));
    }

    #[test]
    fn a_bad_checksum_is_shown_with_its_bytes() {
        let mut p = Parser::default();
        let mut ids = [0u8; 2];
        let mut n = 0;
        p.feed(
            &[0xFF, 0xFF, 0x07, 0x02, 0x00, 0x00, 0xFF, 0xFF, 0x01, 0x00],
            |x| {
                if let Found::Rejected(Reject::Checksum, b) = x {
                    ids[n] = b[2];
                    n += 1;
                }
            },
        );
        assert_eq!((n, ids[0]), (1, 7));
        // the length-0 header was skipped, not counted
        assert_eq!(p.counters.rejected(), 1);
    }
}
