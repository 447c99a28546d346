//! MSP v2, as optical-flow + range modules (MicoAir MTF-01, Matek 3901-L0X) speak it to
//! INAV/Betaflight (docs/position-sensors.md has the facts and their sources).
//!
//! Frame: `'$' 'X' dir flags function_lo function_hi size_lo size_hi payload[size] crc`, with
//! `dir` one of `'<'` (to the flight controller; what the sensors send), `'>'` (reply) or `'!'`
//! (error reply), and `crc` the CRC-8/DVB-S2 of `flags .. payload`. All multi-byte fields are
//! little endian. A header with another direction byte is not a frame; one announcing more
//! than [`MAX_PAYLOAD`] is rejected as oversize.

use crate::crc::crc8_dvb_s2_slice;
use crate::{Bytes, Codec, Reject, Scan, Scanner};

/// Largest payload accepted. The sensor payloads are 5 and 9 bytes; 255 is the size above
/// which INAV switches MSP v1 to jumbo frames (`JUMBO_FRAME_SIZE_LIMIT` in `msp_serial.c`).
pub const MAX_PAYLOAD: usize = 255;
/// Bytes around the payload: `$ X dir flags fn fn size size` and the CRC.
pub const OVERHEAD: usize = 9;
/// The longest frame.
pub const MAX_FRAME: usize = MAX_PAYLOAD + OVERHEAD;

/// The third header byte.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// `'<'`: to the flight controller (requests and sensor pushes).
    ToFc,
    /// `'>'`: from the flight controller (replies).
    FromFc,
    /// `'!'`: an error reply.
    Error,
}

impl Direction {
    /// The byte on the wire.
    pub fn byte(self) -> u8 {
        match self {
            Direction::ToFc => b'<',
            Direction::FromFc => b'>',
            Direction::Error => b'!',
        }
    }

    /// The direction of a byte, if it is one.
    pub fn from_byte(b: u8) -> Option<Self> {
        match b {
            b'<' => Some(Direction::ToFc),
            b'>' => Some(Direction::FromFc),
            b'!' => Some(Direction::Error),
            _ => None,
        }
    }
}

/// One MSP v2 frame, its payload in the scanner's buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frame<'a> {
    /// Direction byte.
    pub direction: Direction,
    /// Flags (INAV: bit 0 `MSP_FLAG_DONT_REPLY`).
    pub flags: u8,
    /// Function code.
    pub function: u16,
    /// Payload (at most [`MAX_PAYLOAD`] bytes).
    pub payload: &'a [u8],
}

/// A payload longer than [`MAX_PAYLOAD`]: it has no frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PayloadTooLong(pub usize);

impl Frame<'_> {
    /// The bytes on the wire.
    pub fn encode(&self) -> Result<Bytes<MAX_FRAME>, PayloadTooLong> {
        let n = self.payload.len();
        if n > MAX_PAYLOAD {
            return Err(PayloadTooLong(n));
        }
        let mut b = Bytes::new();
        b.put(&[b'$', b'X', self.direction.byte(), self.flags]);
        b.put(&self.function.to_le_bytes());
        b.put(&(n as u16).to_le_bytes());
        b.put(self.payload);
        let crc = crc8_dvb_s2_slice(&b[3..]);
        b.put(&[crc]);
        Ok(b)
    }
}

/// The MSP v2 codec.
#[derive(Clone, Copy, Debug, Default)]
pub struct Msp;

impl Codec for Msp {
    type Frame<'a> = Frame<'a>;
    const SYNC: &'static [u8] = b"$X";
    const MAX_FRAME: usize = MAX_FRAME;

    fn scan<'a>(&self, b: &'a [u8]) -> Scan<Frame<'a>> {
        if b.len() < 8 {
            return Scan::NeedMore;
        }
        let Some(direction) = Direction::from_byte(b[2]) else {
            return Scan::Skip(1);
        };
        let size = u16::from_le_bytes([b[6], b[7]]) as usize;
        if size > MAX_PAYLOAD {
            return Scan::Reject(Reject::Oversize, 1);
        }
        if b.len() < size + OVERHEAD {
            return Scan::NeedMore;
        }
        if crc8_dvb_s2_slice(&b[3..8 + size]) != b[8 + size] {
            return Scan::Reject(Reject::Checksum, 1);
        }
        Scan::Frame(
            size + OVERHEAD,
            Frame {
                direction,
                flags: b[3],
                function: u16::from_le_bytes([b[4], b[5]]),
                payload: &b[8..8 + size],
            },
        )
    }
}

/// The flow module's stream (a buffer of two frames).
pub type Parser = Scanner<Msp, { 2 * MAX_FRAME }>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Found;

    #[test]
    fn frames_match_the_inav_wiki_sample() {
        // INAV wiki "MSP V2": MSP_IDENT request, "$X<\x00\x64\x00\x00\x00\x8F"
        let f = Frame {
            direction: Direction::ToFc,
            flags: 0,
            function: 100,
            payload: &[],
        };
        assert_eq!(&*f.encode().unwrap(), b"$X<\x00\x64\x00\x00\x00\x8F");
        let mut p = Parser::default();
        let mut n = 0;
        p.feed_frames(b"$X<\x00\x64\x00\x00\x00\x8F", |g| {
            assert_eq!(g, f);
            n += 1;
        });
        assert_eq!(n, 1);
    }

    #[test]
    fn oversize_bad_direction_and_bad_crc_are_told_apart() {
        let good = Frame {
            direction: Direction::ToFc,
            flags: 0,
            function: 0x1F01,
            payload: &[200, 1, 2, 3, 4],
        }
        .encode()
        .unwrap();
        let mut s = [0u8; 64];
        let mut n = 0;
        for part in [b"$Xq".as_slice(), b"$X<\x00\x01\x1F\x00\x01", &good, &good] {
            s[n..n + part.len()].copy_from_slice(part);
            n += part.len();
        }
        s[n - 1] ^= 1; // the second good frame's CRC
        let mut p = Parser::default();
        let (mut frames, mut bad, mut oversize) = (0, 0, 0);
        p.feed(&s[..n], |x| match x {
            Found::Frame(_) => frames += 1,
            Found::Rejected(Reject::Checksum, b) => {
                assert_eq!(b.len(), good.len());
                bad += 1
            }
            Found::Rejected(Reject::Oversize, _) => oversize += 1, // size 0x0100 = 256
            Found::Rejected(why, _) => panic!("{why:?}"),
        });
        assert_eq!((frames, bad, oversize), (1, 1, 1));
        assert_eq!(p.counters.frames, 1);
        let long = Frame {
            direction: Direction::ToFc,
            flags: 0,
            function: 1,
            payload: &[0; 256],
        };
        assert_eq!(long.encode(), Err(PayloadTooLong(256)));
    }
}
