//! The wire formats of the bicopter's links, each a [`Codec`] over one resynchronising
//! [`Scanner`] (no_std, no heap, fixed buffers):
//!
//! | module | link | sync | checksum |
//! | --- | --- | --- | --- |
//! | [`msp`] | optical-flow + range module (MSP v2) | `$X` | CRC-8/DVB-S2 |
//! | [`tfmini`] | Benewake TFmini-S lidar | `59 59` | sum of bytes |
//! | [`board`] | the flight board (this project's frames) | `AA 55` | CRC-16/CCITT-FALSE |
//! | [`dynamixel`] | AX-12A servos (Dynamixel Protocol 1.0) | `FF FF` | inverted sum |
//! | [`mavlink`] | motion capture (MAVLink v2 over UDP) | `FD` | X.25 with CRC_EXTRA |
//!
//! A codec looks at bytes that begin with its sync pattern and says whether they hold a
//! frame, need more bytes, or are not a frame (skip some bytes, and count why). The scanner
//! does the rest once for every format: it finds the sync pattern, keeps a partial one at
//! the end of the input, compacts its buffer, counts frames, rejections and skipped bytes,
//! and bounds its work. A stream goes through a [`Scanner`]; a datagram that is complete in
//! itself through [`scan_slice`].

#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod board;
pub mod crc;
pub mod dynamixel;
pub mod mavlink;
pub mod msp;
pub mod tfmini;

/// Encoded bytes in a fixed buffer: what the encoders return without a heap (it derefs
/// to `[u8]`).
#[derive(Clone, Copy)]
pub struct Bytes<const N: usize> {
    buf: [u8; N],
    len: usize,
}

impl<const N: usize> Bytes<N> {
    pub(crate) const fn new() -> Self {
        Self {
            buf: [0; N],
            len: 0,
        }
    }

    /// Appends bytes; the encoders size `N` for their largest frame, so this never runs out.
    pub(crate) fn put(&mut self, bytes: &[u8]) {
        self.buf[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
    }
}

impl<const N: usize> core::ops::Deref for Bytes<N> {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        &self.buf[..self.len]
    }
}

impl<const N: usize> core::fmt::Debug for Bytes<N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        core::fmt::Debug::fmt(&**self, f)
    }
}

impl<const N: usize> PartialEq for Bytes<N> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<const N: usize> Eq for Bytes<N> {}

/// What a codec makes of bytes that begin with its sync pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scan<F> {
    /// The candidate needs more bytes than there are (never for [`Codec::MAX_FRAME`] or
    /// more bytes).
    NeedMore,
    /// Not a frame and not an error either (a sync pattern inside other data): skip this
    /// many bytes (at least one) and search again.
    Skip(usize),
    /// A candidate frame that fails a check: count it, skip this many bytes (at least one)
    /// and search again.
    Reject(Reject, usize),
    /// A frame of this many bytes.
    Frame(usize, F),
}

/// Why a candidate frame is rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reject {
    /// Its checksum does not match.
    Checksum,
    /// It announces a length above the format's largest.
    Oversize,
    /// Its checksum matches but its content does not fit the format (unknown type, wrong
    /// length for its type).
    Malformed,
    /// The input ended inside it (datagrams only: a stream waits for the rest).
    Truncated,
}

/// A wire format.
pub trait Codec {
    /// A decoded frame; it may borrow the scanner's bytes.
    type Frame<'a>;
    /// The bytes a frame begins with.
    const SYNC: &'static [u8];
    /// The longest frame in bytes: a candidate of this many bytes is always decided.
    const MAX_FRAME: usize;
    /// Decides the candidate at the start of `b` (which begins with [`Codec::SYNC`]).
    fn scan<'a>(&self, b: &'a [u8]) -> Scan<Self::Frame<'a>>;
}

/// What the scanner found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Found<'a, F> {
    /// A valid frame.
    Frame(F),
    /// A rejected candidate, with the bytes from its start (at most [`Codec::MAX_FRAME`],
    /// as many as have arrived).
    Rejected(Reject, &'a [u8]),
}

/// Counters shared by every format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Valid frames.
    pub frames: u64,
    /// Candidates with a bad checksum.
    pub bad_checksum: u64,
    /// Candidates announcing a length above the format's largest.
    pub oversize: u64,
    /// Candidates with a good checksum whose content does not fit the format.
    pub malformed: u64,
    /// Candidates cut off by the end of a datagram.
    pub truncated: u64,
    /// Bytes of the valid frames.
    pub framed: u64,
    /// Bytes not part of a valid frame (skipped while resynchronising). Every byte fed is
    /// framed, skipped or pending: `framed + skipped + pending` is the total fed.
    pub skipped: u64,
    /// Bytes examined (searched for the sync pattern or handed to the codec): at most
    /// [`Codec::MAX_FRAME`] + 1 per byte fed, plus [`Codec::MAX_FRAME`] per call.
    pub work: u64,
    /// Bytes moved inside a scanner's buffer by compaction (less than
    /// [`Codec::MAX_FRAME`] per refill).
    pub moved: u64,
}

impl Counters {
    /// Every rejected candidate.
    pub fn rejected(&self) -> u64 {
        self.bad_checksum + self.oversize + self.malformed + self.truncated
    }

    fn count(&mut self, why: Reject) {
        match why {
            Reject::Checksum => self.bad_checksum += 1,
            Reject::Oversize => self.oversize += 1,
            Reject::Malformed => self.malformed += 1,
            Reject::Truncated => self.truncated += 1,
        }
    }
}

/// The length of the longest suffix of `b` that is a proper prefix of `sync` (a sync
/// pattern that may complete with the next bytes).
fn partial_sync(b: &[u8], sync: &[u8]) -> usize {
    (1..sync.len().min(b.len() + 1))
        .rev()
        .find(|&k| b.ends_with(&sync[..k]))
        .unwrap_or(0)
}

/// One step over `b`: the bytes consumed and what was found, or `None` when the rest needs
/// more bytes (`at_end`: there are no more, the input is a whole datagram).
fn step<'a, C: Codec>(
    codec: &C,
    b: &'a [u8],
    c: &mut Counters,
    at_end: bool,
) -> (usize, Option<Found<'a, C::Frame<'a>>>) {
    let sync = C::SYNC;
    let mut head = 0usize;
    loop {
        let rest = &b[head..];
        let Some(start) = rest.windows(sync.len()).position(|w| w == sync) else {
            let keep = if at_end { 0 } else { partial_sync(rest, sync) };
            c.work += rest.len() as u64;
            c.skipped += (rest.len() - keep) as u64;
            return (head + rest.len() - keep, None);
        };
        c.work += start as u64 + 1;
        c.skipped += start as u64;
        head += start;
        let cand = &b[head..];
        c.work += cand.len().min(C::MAX_FRAME) as u64;
        let (skip, why) = match codec.scan(cand) {
            Scan::Frame(n, f) => {
                let n = n.clamp(1, cand.len());
                c.frames += 1;
                c.framed += n as u64;
                return (head + n, Some(Found::Frame(f)));
            }
            Scan::NeedMore if !at_end && cand.len() < C::MAX_FRAME => return (head, None),
            // a codec that wants more than its largest frame would stall the stream
            Scan::NeedMore if !at_end => (1, Reject::Malformed),
            Scan::NeedMore => (1, Reject::Truncated),
            Scan::Skip(n) => {
                let n = n.clamp(1, cand.len());
                c.skipped += n as u64;
                head += n;
                continue;
            }
            Scan::Reject(why, n) => (n, why),
        };
        let skip = skip.clamp(1, cand.len());
        c.count(why);
        c.skipped += skip as u64;
        let shown = &cand[..cand.len().min(C::MAX_FRAME)];
        return (head + skip, Some(Found::Rejected(why, shown)));
    }
}

/// Scans a complete datagram: calls `f` for every frame and rejected candidate, in order,
/// and adds to `counters`. A candidate cut off by the end is [`Reject::Truncated`] and the
/// search goes on inside it.
pub fn scan_slice<C: Codec>(
    codec: &C,
    bytes: &[u8],
    counters: &mut Counters,
    mut f: impl FnMut(Found<'_, C::Frame<'_>>),
) {
    let mut head = 0;
    while head < bytes.len() {
        let (n, found) = step(codec, &bytes[head..], counters, true);
        head += n;
        match found {
            Some(x) => f(x),
            None => break,
        }
    }
}

/// An incremental scanner over a stream, with a buffer of `N` bytes (at least
/// [`Codec::MAX_FRAME`]). [`Scanner::feed`] takes any number of bytes and calls back for
/// what it finds; [`Scanner::push`] and [`Scanner::next`] are the same in two halves, for a
/// caller that pulls.
#[derive(Clone, Debug)]
pub struct Scanner<C: Codec, const N: usize> {
    codec: C,
    buf: [u8; N],
    head: usize,
    len: usize,
    /// The counters.
    pub counters: Counters,
}

impl<C: Codec + Default, const N: usize> Default for Scanner<C, N> {
    fn default() -> Self {
        Self::new(C::default())
    }
}

impl<C: Codec, const N: usize> Scanner<C, N> {
    /// A scanner for `codec`.
    pub fn new(codec: C) -> Self {
        const { assert!(N >= C::MAX_FRAME, "the buffer must hold the longest frame") };
        Self {
            codec,
            buf: [0; N],
            head: 0,
            len: 0,
            counters: Counters::default(),
        }
    }

    /// Copies as many of `bytes` into the buffer as fit and returns how many; drain it with
    /// [`Scanner::next`] before the next call. After a drain at least one byte fits.
    pub fn push(&mut self, bytes: &[u8]) -> usize {
        if self.head > 0 {
            self.buf.copy_within(self.head..self.len, 0);
            self.counters.moved += (self.len - self.head) as u64;
            self.len -= self.head;
            self.head = 0;
        }
        let n = bytes.len().min(N - self.len);
        self.buf[self.len..self.len + n].copy_from_slice(&bytes[..n]);
        self.len += n;
        n
    }

    /// The next frame or rejected candidate in the buffer, or `None` when the rest needs
    /// more bytes.
    #[allow(clippy::should_implement_trait)] // it lends from the buffer: not an Iterator
    pub fn next(&mut self) -> Option<Found<'_, C::Frame<'_>>> {
        let (n, found) = step(
            &self.codec,
            &self.buf[self.head..self.len],
            &mut self.counters,
            false,
        );
        self.head += n;
        found
    }

    /// Feeds `bytes` and calls `f` for every frame and rejected candidate, in order.
    pub fn feed(&mut self, mut bytes: &[u8], mut f: impl FnMut(Found<'_, C::Frame<'_>>)) {
        while !bytes.is_empty() {
            let n = self.push(bytes);
            bytes = &bytes[n..];
            while let Some(x) = self.next() {
                f(x);
            }
        }
    }

    /// Feeds `bytes` and calls `f` for every valid frame (rejections are counted only).
    pub fn feed_frames(&mut self, bytes: &[u8], mut f: impl FnMut(C::Frame<'_>)) {
        self.feed(bytes, |x| {
            if let Found::Frame(fr) = x {
                f(fr)
            }
        });
    }

    /// Feeds `bytes` and appends every valid frame to `out`, as `O` (a frame that borrows
    /// the buffer becomes an owned one there).
    #[cfg(feature = "alloc")]
    pub fn feed_into<O>(&mut self, bytes: &[u8], out: &mut alloc::vec::Vec<O>)
    where
        O: for<'a> From<C::Frame<'a>>,
    {
        self.feed_frames(bytes, |f| out.push(O::from(f)));
    }

    /// Bytes held waiting for the rest of a frame (less than [`Codec::MAX_FRAME`] after a
    /// drain).
    pub fn pending(&self) -> usize {
        self.len - self.head
    }

    /// Drops the bytes held.
    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }

    /// The codec.
    pub fn codec(&self) -> &C {
        &self.codec
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A toy format: `A B len payload[len] sum`, length at most 4.
    #[derive(Default)]
    struct Toy;
    impl Codec for Toy {
        type Frame<'a> = &'a [u8];
        const SYNC: &'static [u8] = b"AB";
        const MAX_FRAME: usize = 8;
        fn scan<'a>(&self, b: &'a [u8]) -> Scan<&'a [u8]> {
            let Some(&n) = b.get(2) else {
                return Scan::NeedMore;
            };
            let n = n as usize;
            if n > 4 {
                return Scan::Reject(Reject::Oversize, 1);
            }
            if b.len() < n + 4 {
                return Scan::NeedMore;
            }
            let sum = b[3..3 + n].iter().fold(0u8, |a, x| a.wrapping_add(*x));
            if sum != b[3 + n] {
                return Scan::Reject(Reject::Checksum, 1);
            }
            Scan::Frame(n + 4, &b[3..3 + n])
        }
    }

    #[test]
    fn partial_sync_keeps_what_may_complete() {
        assert_eq!(partial_sync(b"xxA", b"AB"), 1);
        assert_eq!(partial_sync(b"xxB", b"AB"), 0);
        assert_eq!(partial_sync(b"", b"AB"), 0);
        assert_eq!(partial_sync(b"xAB", b"ABC"), 2);
        assert_eq!(partial_sync(b"A", b"A"), 0);
    }

    #[test]
    fn frames_rejections_and_counters_whatever_the_chunking() {
        let stream: &[u8] = b"zzAB\x02\x01\x02\x03AB\x09AB\x01\x05\x06qAB\x01\x05\x05AB";
        for chunk in 1..stream.len() + 1 {
            let mut s: Scanner<Toy, 8> = Scanner::default();
            let mut frames = [[0u8; 4]; 4];
            let mut nf = 0;
            let mut rejected = [None; 4];
            let mut nr = 0;
            for c in stream.chunks(chunk) {
                s.feed(c, |x| match x {
                    Found::Frame(p) => {
                        frames[nf][..p.len()].copy_from_slice(p);
                        nf += 1;
                    }
                    Found::Rejected(why, _) => {
                        rejected[nr] = Some(why);
                        nr += 1;
                    }
                });
            }
            assert_eq!(nf, 2, "chunk {chunk}");
            assert_eq!(frames[0][..2], [1, 2]);
            assert_eq!(frames[1][..1], [5]);
            assert_eq!(
                rejected[..2],
                [Some(Reject::Oversize), Some(Reject::Checksum)]
            );
            let c = s.counters;
            assert_eq!((c.frames, c.oversize, c.bad_checksum), (2, 1, 1));
            // the trailing "AB" waits for its length byte
            assert_eq!(s.pending(), 2);
            assert_eq!(c.framed, 6 + 5);
            assert_eq!(
                c.framed + c.skipped + s.pending() as u64,
                stream.len() as u64
            );
        }
    }

    #[test]
    fn a_datagram_counts_a_cut_candidate_and_finds_frames_inside_it() {
        // a candidate announcing 4 bytes, cut short by a whole frame and the end
        let d: &[u8] = b"AB\x04AB\x00\x00";
        let mut c = Counters::default();
        let mut got = 0;
        scan_slice(&Toy, d, &mut c, |x| {
            if let Found::Frame(p) = x {
                assert!(p.is_empty());
                got += 1;
            }
        });
        assert_eq!(got, 1);
        assert_eq!((c.frames, c.truncated), (1, 1));
        assert_eq!(c.skipped, 3);
    }

    #[test]
    fn a_long_feed_is_linear_in_work_and_moves() {
        let mut s: Scanner<Toy, 32> = Scanner::default();
        let mut n = 0u64;
        let mut fed = 0u64;
        let mut calls = 0u64;
        for _ in 0..10_000 {
            let mut chunk = [b'A'; 20];
            chunk[17..].copy_from_slice(b"B\x00\x00");
            s.feed(&chunk, |x| n += matches!(x, Found::Frame(_)) as u64);
            fed += chunk.len() as u64;
            calls += 1;
        }
        assert_eq!(n, 10_000);
        let c = s.counters;
        assert!(c.work <= (Toy::MAX_FRAME as u64 + 1) * fed + Toy::MAX_FRAME as u64 * calls);
        assert!(c.moved < Toy::MAX_FRAME as u64 * calls);
    }
}
