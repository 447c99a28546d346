//! MAVLink v2 framing (the motion-capture link; the messages themselves are decoded by the
//! `mavlink` crate in the flight binary).
//!
//! `FD len incompat compat seq sysid compid msgid[3] payload[len] crc[2] (signature[13])`:
//! the CRC is X.25 over `len .. payload` and the message's CRC_EXTRA byte, which the codec
//! asks of its dialect; bit 0 of `incompat` announces the signature. A frame whose CRC does
//! not match (or whose message the dialect does not know) is rejected; MAVLink v1 frames
//! (`FE`) are not looked for.

use crate::crc::{x25, x25_accumulate};
use crate::{Codec, Reject, Scan};

/// Start byte.
pub const STX_V2: u8 = 0xFD;
/// Header bytes before the payload.
pub const HEADER: usize = 10;
/// Signature bytes after the CRC, when `incompat` bit 0 is set.
pub const SIGNATURE: usize = 13;
/// The longest frame.
pub const MAX_FRAME: usize = HEADER + 255 + 2 + SIGNATURE;

/// A frame, its payload in the scanned bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frame<'a> {
    /// Sequence number.
    pub seq: u8,
    /// Sender's system.
    pub system_id: u8,
    /// Sender's component.
    pub component_id: u8,
    /// Message id (24 bits).
    pub msgid: u32,
    /// Payload (trailing zeros may be cut, as MAVLink 2 senders do).
    pub payload: &'a [u8],
    /// The frame from its start byte to its CRC: what a signature signs.
    pub signed: &'a [u8],
    /// The signature ([`SIGNATURE`] bytes: link id, 48-bit timestamp, 48-bit value), when
    /// `incompat` bit 0 announces one.
    pub signature: Option<&'a [u8]>,
}

/// The MAVLink v2 codec over a dialect's CRC_EXTRA table (`None`: a message the dialect
/// does not know).
#[derive(Clone, Copy, Debug)]
pub struct Mavlink2 {
    /// The CRC_EXTRA byte of a message id.
    pub crc_extra: fn(u32) -> Option<u8>,
}

impl Codec for Mavlink2 {
    type Frame<'a> = Frame<'a>;
    const SYNC: &'static [u8] = &[STX_V2];
    const MAX_FRAME: usize = MAX_FRAME;

    fn scan<'a>(&self, b: &'a [u8]) -> Scan<Frame<'a>> {
        if b.len() < HEADER + 2 {
            return Scan::NeedMore;
        }
        let len = b[1] as usize;
        let signed = b[2] & 0x01 != 0;
        let total = HEADER + len + 2 + if signed { SIGNATURE } else { 0 };
        if b.len() < total {
            return Scan::NeedMore;
        }
        let msgid = u32::from_le_bytes([b[7], b[8], b[9], 0]);
        let Some(extra) = (self.crc_extra)(msgid) else {
            return Scan::Reject(Reject::Checksum, 1);
        };
        let crc = x25_accumulate(x25(&b[1..HEADER + len]), extra);
        if crc != u16::from_le_bytes([b[HEADER + len], b[HEADER + len + 1]]) {
            return Scan::Reject(Reject::Checksum, 1);
        }
        Scan::Frame(
            total,
            Frame {
                seq: b[4],
                system_id: b[5],
                component_id: b[6],
                msgid,
                payload: &b[HEADER..HEADER + len],
                signed: &b[..HEADER + len + 2],
                signature: signed.then(|| &b[HEADER + len + 2..total]),
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{scan_slice, Counters, Found};

    fn extra(msgid: u32) -> Option<u8> {
        // HEARTBEAT's CRC_EXTRA (common.xml)
        (msgid == 0).then_some(50)
    }

    /// A HEARTBEAT frame built by hand from the MAVLink 2 serialisation rules.
    fn heartbeat(seq: u8) -> [u8; 21] {
        let mut f = [0u8; 21];
        f[..HEADER].copy_from_slice(&[0xFD, 9, 0, 0, seq, 1, 1, 0, 0, 0]);
        // custom_mode u32, type 2 (quadrotor), autopilot 12 (PX4), base_mode, status, version 3
        f[HEADER..HEADER + 9].copy_from_slice(&[0, 0, 0, 0, 2, 12, 0, 4, 3]);
        let crc = x25_accumulate(x25(&f[1..19]), 50);
        f[19..].copy_from_slice(&crc.to_le_bytes());
        f
    }

    #[test]
    fn frames_unknown_messages_and_garbage_in_one_datagram() {
        let mut d = [0u8; 64];
        d[0] = 0x13;
        d[1..22].copy_from_slice(&heartbeat(7));
        let mut other = heartbeat(8);
        other[7] = 1; // SYS_STATUS id, unknown to this table
        d[22..43].copy_from_slice(&other);
        d[43..64].copy_from_slice(&heartbeat(9));
        d[63] ^= 0xFF; // the last CRC
        let mut c = Counters::default();
        let mut seqs = [0u8; 3];
        let mut n = 0;
        scan_slice(&Mavlink2 { crc_extra: extra }, &d, &mut c, |x| {
            if let Found::Frame(f) = x {
                assert_eq!((f.msgid, f.payload.len()), (0, 9));
                seqs[n] = f.seq;
                n += 1;
            }
        });
        assert_eq!((n, seqs[0]), (1, 7));
        assert_eq!(c.frames, 1);
        assert_eq!(c.bad_checksum, 2);
    }
}
