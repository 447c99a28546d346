//! MAVLink 2 message signing on the motion-capture link (mavlink.io, "Message Signing"): a
//! signed frame carries 13 bytes after its CRC, a link id, a 48-bit timestamp (10 us units
//! since 2015-01-01) and the first 6 bytes of
//! `SHA-256(secret_key || frame from STX to CRC || link_id || timestamp)`.
//!
//! With a key ([`Verifier`]) the receiver takes only frames whose signature is the key's,
//! and on each stream (link id, system id, component id) only timestamps that advance: a
//! replayed frame, or one signed without the key, is dropped and counted. A stream seen for
//! the first time may not start more than a minute before the newest timestamp accepted
//! (the specification's rule; the drone keeps no wall clock, so "now" is the newest
//! timestamp it has accepted). Unsigned frames are refused (the specification's
//! `allow_unsigned` off).

use links::mavlink::{Frame, SIGNATURE};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::Path;

/// Timestamp units in a minute (10 us each).
const MINUTE: u64 = 60 * 100_000;
/// The most streams remembered: a sender cycling link ids cannot grow the table without
/// bound (the oldest-started is forgotten, and its next frame counts as a new stream).
pub const MAX_STREAMS: usize = 256;

/// The 32-byte secret key shared with the motion-capture sender.
#[derive(Clone, PartialEq, Eq)]
pub struct SigningKey([u8; 32]);

impl std::fmt::Debug for SigningKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SigningKey(..)")
    }
}

/// Why a key file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    /// The file cannot be read.
    #[error("cannot read the signing key {path}: {error}")]
    Read {
        /// The file.
        path: String,
        /// Why (in the message: no error here declares a `source`).
        error: std::io::Error,
    },
    /// The file does not hold 64 hexadecimal digits.
    #[error("the signing key {path} must hold the 32-byte key as 64 hexadecimal digits (found {found} characters{what})")]
    Format {
        /// The file.
        path: String,
        /// How many characters it holds, blanks aside.
        found: usize,
        /// What else is wrong.
        what: &'static str,
    },
}

impl SigningKey {
    /// The key `bytes`.
    pub fn new(bytes: [u8; 32]) -> Self {
        Self(bytes)
    }

    /// A key from text: 64 hexadecimal digits (blanks and a trailing newline ignored);
    /// `path` names the file in the error.
    pub fn from_hex(text: &str, path: &str) -> Result<Self, KeyError> {
        let digits: Vec<u8> = text.bytes().filter(|b| !b.is_ascii_whitespace()).collect();
        let bad = |what| KeyError::Format {
            path: path.to_string(),
            found: digits.len(),
            what,
        };
        if digits.len() != 64 {
            return Err(bad(""));
        }
        let nibble = |b: u8| (b as char).to_digit(16).map(|d| d as u8);
        let mut key = [0u8; 32];
        for (k, pair) in key.iter_mut().zip(digits.chunks_exact(2)) {
            match (nibble(pair[0]), nibble(pair[1])) {
                (Some(hi), Some(lo)) => *k = hi << 4 | lo,
                _ => return Err(bad(", not all hexadecimal")),
            }
        }
        Ok(Self(key))
    }

    /// Reads a key file (at most 4 KiB are read).
    pub fn load(path: &Path) -> Result<Self, KeyError> {
        use std::io::Read;
        let name = path.display().to_string();
        let mut text = String::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(4096).read_to_string(&mut text))
            .map_err(|error| KeyError::Read {
                path: name.clone(),
                error,
            })?;
        Self::from_hex(&text, &name)
    }

    /// The signature of the frame bytes `signed` (STX to CRC) with `link_id` and
    /// `timestamp` (its 6 bytes, little-endian).
    pub fn signature(&self, signed: &[u8], link_id: u8, timestamp: &[u8]) -> [u8; 6] {
        let mut h = Sha256::new();
        h.update(self.0);
        h.update(signed);
        h.update([link_id]);
        h.update(timestamp);
        let d = h.finalize();
        let mut out = [0u8; 6];
        out.copy_from_slice(&d[..6]);
        out
    }
}

/// What the verifier says of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Signed with the key, its timestamp new on its stream.
    Accepted,
    /// Not signed.
    Unsigned,
    /// Signed, but not with the key (or altered).
    BadSignature,
    /// Signed with the key, its timestamp not after its stream's last (a replay), or a
    /// new stream more than a minute behind.
    Replayed,
}

/// The frames the verifier dropped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SigningCounters {
    /// Unsigned frames.
    pub unsigned: u64,
    /// Frames whose signature is not the key's.
    pub bad_signature: u64,
    /// Frames replayed (their timestamp not new on their stream).
    pub replayed: u64,
}

/// Checks signed frames against a key, keeping each stream's last timestamp.
#[derive(Clone, Debug)]
pub struct Verifier {
    key: SigningKey,
    /// (link id, system id, component id) -> last timestamp accepted.
    streams: HashMap<(u8, u8, u8), u64>,
    /// The newest timestamp accepted on any stream.
    newest: u64,
    /// What was dropped.
    pub counters: SigningCounters,
}

impl Verifier {
    /// A verifier with `key` and no stream yet.
    pub fn new(key: SigningKey) -> Self {
        Self {
            key,
            streams: HashMap::new(),
            newest: 0,
            counters: SigningCounters::default(),
        }
    }

    /// The verdict on `f` (counted unless accepted).
    pub fn check(&mut self, f: &Frame<'_>) -> Verdict {
        let v = self.verdict(f);
        match v {
            Verdict::Accepted => {}
            Verdict::Unsigned => self.counters.unsigned += 1,
            Verdict::BadSignature => self.counters.bad_signature += 1,
            Verdict::Replayed => self.counters.replayed += 1,
        }
        v
    }

    fn verdict(&mut self, f: &Frame<'_>) -> Verdict {
        let Some(sig) = f.signature else {
            return Verdict::Unsigned;
        };
        debug_assert_eq!(sig.len(), SIGNATURE);
        let (link_id, ts_bytes, value) = (sig[0], &sig[1..7], &sig[7..13]);
        if self.key.signature(f.signed, link_id, ts_bytes) != value {
            return Verdict::BadSignature;
        }
        let mut ts = [0u8; 8];
        ts[..6].copy_from_slice(ts_bytes);
        let ts = u64::from_le_bytes(ts);
        let stream = (link_id, f.system_id, f.component_id);
        let fresh = match self.streams.get(&stream) {
            Some(&last) => ts > last,
            None => ts + MINUTE >= self.newest,
        };
        if !fresh {
            return Verdict::Replayed;
        }
        if !self.streams.contains_key(&stream) && self.streams.len() >= MAX_STREAMS {
            // forget the stream with the oldest last timestamp
            if let Some(old) = self
                .streams
                .iter()
                .min_by_key(|(_, t)| **t)
                .map(|(k, _)| *k)
            {
                self.streams.remove(&old);
            }
        }
        self.streams.insert(stream, ts);
        self.newest = self.newest.max(ts);
        Verdict::Accepted
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::mocap::{decode_datagram_signed, tests::hdr};
    use mavlink::dialects::common::{MavMessage, ATT_POS_MOCAP_DATA};
    use mavlink::{MAVLinkV2MessageRaw, SigningConfig, SigningData};

    const KEY: [u8; 32] = [7; 32];

    /// The `mavlink` crate's own signing (an independent implementation of the
    /// specification) with `key` on link `link_id`; its timestamps increase from frame to
    /// frame.
    pub(crate) fn signer(key: [u8; 32], link_id: u8) -> SigningData {
        SigningData::from_config(SigningConfig::new(key, link_id, true, false))
    }

    /// A pose frame signed by `s`, at `x` (its timestamp `x` ms).
    pub(crate) fn signed_by(s: &SigningData, x: f32) -> Vec<u8> {
        let m = MavMessage::ATT_POS_MOCAP(ATT_POS_MOCAP_DATA {
            time_usec: (x * 1e3) as u64,
            q: [1.0, 0.0, 0.0, 0.0],
            x,
            y: 0.0,
            z: -1.0,
            ..Default::default()
        });
        let mut raw = MAVLinkV2MessageRaw::new();
        raw.serialize_message_for_signing(hdr(), &m);
        s.sign_message(&mut raw);
        raw.raw_bytes().to_vec()
    }

    fn decode(v: &mut Verifier, bytes: &[u8]) -> usize {
        let mut out = Vec::new();
        decode_datagram_signed(bytes, &mut out, Some(v));
        out.len()
    }

    #[test]
    fn a_frame_signed_with_the_key_is_taken_once_and_others_are_dropped_and_counted() {
        let mut v = Verifier::new(SigningKey::new(KEY));
        let (link3, link4, other) = (signer(KEY, 3), signer(KEY, 4), signer([8; 32], 3));
        let good = signed_by(&link3, 1.0);
        assert_eq!(decode(&mut v, &good), 1, "a frame the mavlink crate signed");
        // the same frame again: a replay
        assert_eq!(decode(&mut v, &good), 0);
        assert_eq!(v.counters.replayed, 1);
        // signed with another key
        assert_eq!(decode(&mut v, &signed_by(&other, 2.0)), 0);
        assert_eq!(v.counters.bad_signature, 1);
        // altered after signing (the CRC made right again: only the signature can tell)
        let mut altered = signed_by(&link3, 3.0);
        altered[10 + 8] ^= 0x40;
        let len = altered[1] as usize;
        let extra = (crate::mocap::MAVLINK2.crc_extra)(138).unwrap(); // ATT_POS_MOCAP
        let crc = links::crc::x25_accumulate(links::crc::x25(&altered[1..10 + len]), extra);
        altered[10 + len..12 + len].copy_from_slice(&crc.to_le_bytes());
        assert_eq!(decode(&mut v, &altered), 0);
        assert_eq!(v.counters.bad_signature, 2);
        // unsigned
        let unsigned = crate::mocap::encode(
            hdr(),
            &MavMessage::ATT_POS_MOCAP(ATT_POS_MOCAP_DATA {
                time_usec: 2,
                q: [1.0, 0.0, 0.0, 0.0],
                x: 0.0,
                y: 0.0,
                z: -1.0,
                ..Default::default()
            }),
        );
        assert_eq!(decode(&mut v, &unsigned), 0);
        assert_eq!(v.counters.unsigned, 1);
        // a later frame of the key's stream is taken; so is a new link's
        assert_eq!(decode(&mut v, &signed_by(&link3, 4.0)), 1);
        assert_eq!(decode(&mut v, &signed_by(&link4, 5.0)), 1);
        assert_eq!(
            v.counters,
            SigningCounters {
                unsigned: 1,
                bad_signature: 2,
                replayed: 1,
            }
        );
    }

    #[test]
    fn key_files_are_64_hex_digits() {
        let k = SigningKey::from_hex(&format!("{}\n", "0a".repeat(32)), "k").unwrap();
        assert_eq!(k, SigningKey::new([10; 32]));
        for bad in ["0a".repeat(31), "zz".repeat(32), String::new()] {
            let e = SigningKey::from_hex(&bad, "key.hex")
                .unwrap_err()
                .to_string();
            assert!(e.contains("key.hex") && e.contains("64 hexadecimal"), "{e}");
        }
        let e = SigningKey::load(Path::new("/nonexistent/key.hex")).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/key.hex"), "{e}");
    }
}
