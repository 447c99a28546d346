//! Benewake TFmini-S UART frames (product manual SJ-PM-TFmini-S, sections 5.2-5.4):
//! `59 59 Dist_L Dist_H Strength_L Strength_H Temp_L Temp_H Checksum`, little endian,
//! checksum = low byte of the sum of bytes 0-7; distance in cm, temperature `T/8 - 256` C.
//! The parser resynchronises on `59 59` and counts bad frames. Invalid readings (the -1,
//! -2, -4 sentinels, weak or saturated signal) are classified by
//! `controller::estimation::lidar::distance_m`, never used as distances.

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
    pub fn encode(&self) -> [u8; 9] {
        let mut b = [0x59, 0x59, 0, 0, 0, 0, 0, 0, 0];
        b[2..4].copy_from_slice(&self.dist_cm.to_le_bytes());
        b[4..6].copy_from_slice(&self.strength.to_le_bytes());
        b[6..8].copy_from_slice(&self.temp_raw.to_le_bytes());
        b[8] = b[..8].iter().fold(0u8, |a, x| a.wrapping_add(*x));
        b
    }

    /// Temperature (deg C).
    pub fn temperature(&self) -> f64 {
        self.temp_raw as f64 / 8.0 - 256.0
    }

    /// Distance in metres, or why the reading is invalid.
    pub fn distance(&self) -> Result<f64, controller::estimation::lidar::LidarInvalid> {
        controller::estimation::lidar::distance_m(self.dist_cm, self.strength)
    }
}

/// Incremental frame parser. Linear in the bytes fed: it walks a cursor over its buffer
/// and drops the consumed prefix once per [`Parser::feed`] (what is left then is shorter
/// than a frame, so at most 9 bytes are moved per call).
#[derive(Default, Debug)]
pub struct Parser {
    buf: Vec<u8>,
    /// Frames with a bad checksum.
    pub bad_checksum: u64,
    /// Bytes skipped while resynchronising.
    pub skipped: u64,
    moved: u64,
}

impl Parser {
    /// Feeds bytes; returns the complete valid frames found.
    pub fn feed(&mut self, bytes: &[u8], out: &mut Vec<Frame>) {
        self.buf.extend_from_slice(bytes);
        let mut head = 0usize;
        loop {
            let b = &self.buf[head..];
            let Some(start) = b.windows(2).position(|w| w == [0x59, 0x59]) else {
                let keep = usize::from(b.last() == Some(&0x59));
                self.skipped += (b.len() - keep) as u64;
                head += b.len() - keep;
                break;
            };
            self.skipped += start as u64;
            head += start;
            let b = &self.buf[head..];
            if b.len() < 9 {
                break;
            }
            let f = &b[..9];
            let sum = f[..8].iter().fold(0u8, |a, x| a.wrapping_add(*x));
            if sum != f[8] {
                self.bad_checksum += 1;
                self.skipped += 1;
                head += 1;
                continue;
            }
            out.push(Frame {
                dist_cm: u16::from_le_bytes([f[2], f[3]]),
                strength: u16::from_le_bytes([f[4], f[5]]),
                temp_raw: u16::from_le_bytes([f[6], f[7]]),
            });
            head += 9;
        }
        self.moved += (self.buf.len() - head) as u64;
        self.buf.drain(..head);
    }

    /// Bytes moved inside the buffer so far (a work counter: at most 9 per `feed`).
    pub fn moved(&self) -> u64 {
        self.moved
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use controller::estimation::lidar::LidarInvalid;

    #[test]
    fn frame_bytes_checksum_and_fields() {
        // 1.23 m, strength 500, 25 C (raw (25 + 256) * 8 = 2248)
        let f = Frame {
            dist_cm: 123,
            strength: 500,
            temp_raw: 2248,
        };
        let b = f.encode();
        assert_eq!(b, [0x59, 0x59, 0x7B, 0x00, 0xF4, 0x01, 0xC8, 0x08, 0xF2]); // 0x59+0x59+0x7B+0xF4+0x01+0xC8+0x08 = 0x2F2
        assert_eq!(f.temperature(), 25.0);
        assert_eq!(f.distance(), Ok(1.23));
        assert_eq!(
            Frame {
                dist_cm: 0xFFFF,
                strength: 50,
                temp_raw: 0
            }
            .distance(),
            Err(LidarInvalid::WeakSignal)
        );
        assert_eq!(
            Frame {
                dist_cm: 0xFFFC,
                strength: 900,
                temp_raw: 0
            }
            .distance(),
            Err(LidarInvalid::AmbientSaturated)
        );
    }

    #[test]
    fn parser_resyncs_and_rejects_corrupted_and_truncated_frames() {
        let good = Frame {
            dist_cm: 60,
            strength: 700,
            temp_raw: 2248,
        }
        .encode();
        let mut bad = good;
        bad[3] ^= 0x10;
        let mut p = Parser::default();
        let mut out = Vec::new();
        let mut stream = vec![0x00, 0x59, 0x12];
        stream.extend_from_slice(&bad);
        stream.extend_from_slice(&good[..5]); // truncated: completes with the next bytes? no: a new header follows
        stream.extend_from_slice(&good);
        p.feed(&stream, &mut out);
        assert_eq!(
            out,
            vec![Frame {
                dist_cm: 60,
                strength: 700,
                temp_raw: 2248
            }]
        );
        assert!(p.bad_checksum >= 1 && p.skipped > 0);
        // split delivery of one frame
        let mut out = Vec::new();
        for b in good {
            p.feed(&[b], &mut out);
        }
        assert_eq!(out.len(), 1);
    }

    /// A 1 MB feed: before, every skipped byte shifted the buffer (`remove(0)`), quadratic
    /// (seconds for 1 MB). Now the work counter shows at most 9 bytes moved per feed.
    #[test]
    fn a_megabyte_feed_is_linear_and_loses_no_frame() {
        let good = Frame {
            dist_cm: 60,
            strength: 700,
            temp_raw: 2248,
        }
        .encode();
        let mut feed = Vec::new();
        let mut frames = 0;
        while feed.len() < 1 << 20 {
            // a run of 59 bytes: each 59 59 is a header with a bad checksum
            feed.extend_from_slice(&[0x59; 200]);
            feed.extend_from_slice(&[0x00; 8]);
            feed.extend_from_slice(&good);
            frames += 1;
        }
        let mut p = Parser::default();
        let mut out = Vec::new();
        p.feed(&feed, &mut out);
        assert_eq!(out.len(), frames);
        assert!(p.moved() <= 9, "moved {}", p.moved());
        let mut q = Parser::default();
        let mut out = Vec::new();
        let mut calls = 0u64;
        for c in feed.chunks(61) {
            q.feed(c, &mut out);
            calls += 1;
        }
        assert_eq!(out.len(), frames);
        assert!(q.moved() <= 9 * calls);
    }
}
