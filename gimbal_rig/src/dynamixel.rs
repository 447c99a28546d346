//! Dynamixel Protocol 1.0 framing (ROBOTIS eManual, docs/hardware.md 1).
//!
//! Instruction `FF FF ID LEN INSTR P1..PN CHK` and status `FF FF ID LEN ERROR P1..PN CHK`,
//! `LEN = N + 2`, `CHK = !(ID + LEN + INSTR/ERROR + sum P)` (low byte). The same framing
//! serves the driver (building instructions, parsing status) and the simulated servo
//! (parsing instructions, building status). The parser resynchronises on `FF FF`.

use std::fmt;

/// Broadcast ID: every servo acts, none answers.
pub const BROADCAST: u8 = 0xFE;

/// Protocol 1.0 instructions the AX-12A supports (no SYNC READ or BULK READ on the AX).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Instruction {
    /// 0x01: answered even at status return level 0.
    Ping = 0x01,
    /// 0x02: address, length.
    Read = 0x02,
    /// 0x03: address, data.
    Write = 0x03,
    /// 0x04: address, data; executed at ACTION.
    RegWrite = 0x04,
    /// 0x05: executes a registered write.
    Action = 0x05,
    /// 0x06: restores the factory control table (ID and baud rate too).
    FactoryReset = 0x06,
    /// 0x83: address, length, then (ID, data) per servo; broadcast only.
    SyncWrite = 0x83,
}

impl Instruction {
    /// The instruction for a code, if it is one.
    pub fn from_code(c: u8) -> Option<Self> {
        Some(match c {
            0x01 => Self::Ping,
            0x02 => Self::Read,
            0x03 => Self::Write,
            0x04 => Self::RegWrite,
            0x05 => Self::Action,
            0x06 => Self::FactoryReset,
            0x83 => Self::SyncWrite,
            _ => return None,
        })
    }
}

/// The error byte of a status packet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ErrorBits(pub u8);

impl ErrorBits {
    /// Bit 0: input voltage out of range.
    pub const INPUT_VOLTAGE: u8 = 1 << 0;
    /// Bit 1: goal position outside the angle limits.
    pub const ANGLE_LIMIT: u8 = 1 << 1;
    /// Bit 2: temperature above the limit.
    pub const OVERHEATING: u8 = 1 << 2;
    /// Bit 3: instruction out of range.
    pub const RANGE: u8 = 1 << 3;
    /// Bit 4: checksum of the instruction wrong.
    pub const CHECKSUM: u8 = 1 << 4;
    /// Bit 5: load beyond the torque limit.
    pub const OVERLOAD: u8 = 1 << 5;
    /// Bit 6: undefined instruction, or ACTION without REG_WRITE.
    pub const INSTRUCTION: u8 = 1 << 6;

    const NAMES: [(u8, &'static str); 7] = [
        (Self::INPUT_VOLTAGE, "input voltage"),
        (Self::ANGLE_LIMIT, "angle limit"),
        (Self::OVERHEATING, "overheating"),
        (Self::RANGE, "range"),
        (Self::CHECKSUM, "checksum"),
        (Self::OVERLOAD, "overload"),
        (Self::INSTRUCTION, "instruction"),
    ];

    /// No error bit set.
    pub fn is_ok(self) -> bool {
        self.0 == 0
    }

    /// The names of the set bits.
    pub fn names(self) -> Vec<&'static str> {
        Self::NAMES
            .iter()
            .filter(|(b, _)| self.0 & b != 0)
            .map(|(_, n)| *n)
            .collect()
    }
}

impl fmt::Display for ErrorBits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_ok() {
            return f.write_str("no error");
        }
        f.write_str(&self.names().join(" + "))
    }
}

/// `!(sum of bytes)`, the Protocol 1.0 checksum over ID .. last parameter.
pub use links::crc::dynamixel_checksum as checksum;

/// A framed packet: `FF FF id (params.len() + 2) code params.. chk`. `code` is the
/// instruction (host to servo) or the error byte (servo to host). At most
/// `links::dynamixel::MAX_PARAMS` parameters (the callers send a handful).
pub fn frame(id: u8, code: u8, params: &[u8]) -> Vec<u8> {
    let p = links::dynamixel::Packet { id, code, params };
    p.encode().expect("at most 253 parameters").to_vec()
}

/// An instruction packet.
pub fn instruction(id: u8, instr: Instruction, params: &[u8]) -> Vec<u8> {
    frame(id, instr as u8, params)
}

/// A SYNC WRITE of `len` bytes at `addr` to several servos: `(id, data)` pairs.
pub fn sync_write(addr: u8, len: u8, entries: &[(u8, &[u8])]) -> Vec<u8> {
    let mut params = vec![addr, len];
    for (id, data) in entries {
        debug_assert_eq!(data.len(), len as usize);
        params.push(*id);
        params.extend_from_slice(data);
    }
    instruction(BROADCAST, Instruction::SyncWrite, &params)
}

/// A parsed packet.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Packet {
    /// Servo ID.
    pub id: u8,
    /// Instruction code or error byte.
    pub code: u8,
    /// Parameters.
    pub params: Vec<u8>,
}

/// What the parser found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Parsed {
    /// A complete, checksum-valid packet.
    Packet(Packet),
    /// A complete frame whose checksum is wrong (its ID given).
    BadChecksum(u8),
}

impl From<links::Found<'_, links::dynamixel::Packet<'_>>> for Parsed {
    fn from(x: links::Found<'_, links::dynamixel::Packet<'_>>) -> Self {
        match x {
            links::Found::Frame(p) => Parsed::Packet(Packet {
                id: p.id,
                code: p.code,
                params: p.params.to_vec(),
            }),
            // the codec rejects checksums only, with the whole candidate (at least 6 bytes on
            // a stream): the ID is its third byte; a cut datagram has none to name
            links::Found::Rejected(_, b) => {
                Parsed::BadChecksum(b.get(2).copied().unwrap_or(BROADCAST))
            }
        }
    }
}

/// Feed bytes, take packets: the link layer's Protocol 1.0 scanner (`links::dynamixel`:
/// resynchronising on `FF FF`, a bad checksum drops the frame's first byte and searches
/// again) with a queue of what it found, so that a feed of any length loses nothing.
#[derive(Default, Debug)]
pub struct Parser {
    scanner: links::dynamixel::Parser,
    found: std::collections::VecDeque<Parsed>,
}

impl Parser {
    /// Bytes moved by compaction so far (a work counter: at most the bytes fed, which the
    /// regression test asserts).
    pub fn moved(&self) -> u64 {
        self.scanner.counters.moved
    }

    /// Appends received bytes.
    pub fn feed(&mut self, bytes: &[u8]) {
        let found = &mut self.found;
        self.scanner.feed(bytes, |x| found.push_back(x.into()));
    }

    /// Bytes skipped while resynchronising so far.
    pub fn skipped(&self) -> u64 {
        self.scanner.counters.skipped
    }

    /// Drops everything pending.
    pub fn clear(&mut self) {
        self.scanner.clear();
        self.found.clear();
    }

    /// Bytes pending (an incomplete frame).
    pub fn pending(&self) -> usize {
        self.scanner.pending()
    }

    /// The next frame, `BadChecksum` for a corrupted one, or `None` when more bytes are
    /// needed.
    pub fn next_packet(&mut self) -> Option<Parsed> {
        self.found.pop_front()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Byte-exact vectors from the ROBOTIS Protocol 1.0 eManual (docs/hardware.md 1).
    #[test]
    fn manual_vectors() {
        // WRITE at 0x0C the bytes 0x64 0xAA
        assert_eq!(
            instruction(1, Instruction::Write, &[0x0C, 0x64, 0xAA]),
            [0xFF, 0xFF, 0x01, 0x05, 0x03, 0x0C, 0x64, 0xAA, 0xDC]
        );
        assert_eq!(
            instruction(1, Instruction::Ping, &[]),
            [0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB]
        );
        assert_eq!(frame(1, 0, &[]), [0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC]);
        assert_eq!(
            instruction(1, Instruction::Read, &[0x2B, 0x01]),
            [0xFF, 0xFF, 0x01, 0x04, 0x02, 0x2B, 0x01, 0xCC]
        );
        assert_eq!(
            frame(1, 0, &[0x20]),
            [0xFF, 0xFF, 0x01, 0x03, 0x00, 0x20, 0xDB]
        );
        // FF FF 01 02 24 D8: overload + overheating
        let mut p = Parser::default();
        p.feed(&[0xFF, 0xFF, 0x01, 0x02, 0x24, 0xD8]);
        let Some(Parsed::Packet(s)) = p.next_packet() else {
            panic!()
        };
        assert_eq!(ErrorBits(s.code).to_string(), "overheating + overload");
    }

    #[test]
    fn a_rejected_candidate_names_its_servo_when_it_can() {
        use links::{Found, Reject};
        let full = [0xFF, 0xFF, 0x03, 0x02, 0x00, 0x00];
        assert_eq!(
            Parsed::from(Found::Rejected(Reject::Checksum, &full)),
            Parsed::BadChecksum(3)
        );
        // a candidate cut before its ID (the end of a datagram) names no servo
        assert_eq!(
            Parsed::from(Found::Rejected(Reject::Truncated, &full[..2])),
            Parsed::BadChecksum(BROADCAST)
        );
    }

    #[test]
    fn sync_write_layout() {
        // LEN = (L + 1) n + 4
        let p = sync_write(30, 2, &[(1, &[0x00, 0x02]), (2, &[0xFF, 0x01])]);
        assert_eq!(p[2], BROADCAST);
        assert_eq!(p[3] as usize, (2 + 1) * 2 + 4);
        assert_eq!(p[4], 0x83);
        assert_eq!(&p[5..12], &[30, 2, 1, 0x00, 0x02, 2, 0xFF]);
    }

    #[test]
    fn parser_resyncs_through_garbage_and_rejects_bad_checksums() {
        let mut p = Parser::default();
        let good = frame(3, 0, &[0x10, 0x02]);
        let mut bad = good.clone();
        *bad.last_mut().unwrap() ^= 0x55;
        p.feed(&[0x12, 0xFF, 0x00, 0x34]);
        p.feed(&bad);
        p.feed(&[0xFF]);
        p.feed(&good);
        assert_eq!(p.next_packet(), Some(Parsed::BadChecksum(3)));
        let Some(Parsed::Packet(k)) = p.next_packet() else {
            panic!("expected the good packet")
        };
        assert_eq!((k.id, k.params.clone()), (3, vec![0x10, 0x02]));
        assert!(p.skipped() >= 4);
        assert_eq!(p.next_packet(), None);
        // split delivery
        for b in &good {
            p.feed(&[*b]);
        }
        assert!(matches!(p.next_packet(), Some(Parsed::Packet(_))));
    }

    /// A 1 MB feed: before, every skipped byte shifted the whole buffer (`remove(0)`), a
    /// quadratic cost (6-10 s). Now the work counter shows each byte moved at most once.
    #[test]
    fn a_megabyte_feed_is_linear_and_loses_no_frame() {
        let good = frame(1, 0, &[0x20, 0x02]);
        let mut feed = Vec::new();
        let mut state = 12345u32;
        let mut frames = 0;
        while feed.len() < 1 << 20 {
            // random garbage without FF, then a run of FF (the worst case of the old
            // resync: one `remove(0)` per byte); `FF FF 00 00` is a header of length 0,
            // skipped, so the valid frame after it is found intact
            for _ in 0..100 {
                state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
                feed.push(((state >> 16) as u8).min(0xFE));
            }
            feed.extend_from_slice(&[0xFF; 100]);
            feed.extend_from_slice(&[0x00, 0x00]);
            feed.extend_from_slice(&good);
            frames += 1;
        }
        let mut p = Parser::default();
        let mut got = 0;
        // one big feed, then drain; and the same in small pieces
        p.feed(&feed);
        while let Some(x) = p.next_packet() {
            if x == Parsed::Packet(Packet {
                id: 1,
                code: 0,
                params: vec![0x20, 0x02],
            }) {
                got += 1;
            }
        }
        assert_eq!(got, frames);
        assert!(p.moved() <= feed.len() as u64, "moved {} bytes", p.moved());
        let mut q = Parser::default();
        let mut got = 0;
        for chunk in feed.chunks(97) {
            q.feed(chunk);
            while let Some(x) = q.next_packet() {
                if matches!(x, Parsed::Packet(ref k) if k.id == 1 && k.params == [0x20, 0x02]) {
                    got += 1;
                }
            }
        }
        assert_eq!(got, frames);
        assert!(
            q.moved() <= 2 * feed.len() as u64,
            "moved {} bytes",
            q.moved()
        );
        assert!(q.pending() < 300);
    }
}
