//! The properties every codec of the link layer must keep, whatever the bytes: no panic;
//! every byte fed is framed, skipped or pending; less than a frame pending after a drain;
//! work and buffer moves linear in the bytes fed; and every frame found re-encodes to bytes
//! that scan back to exactly one frame.

use links::{Codec, Found, Scanner};

/// Feeds `data` in pieces of `chunk` bytes; `encode` re-encodes each frame found.
pub fn check_stream<C: Codec + Default, const N: usize>(
    data: &[u8],
    chunk: usize,
    mut encode: impl FnMut(&C::Frame<'_>) -> Vec<u8>,
) {
    let mut s: Scanner<C, N> = Scanner::default();
    let mut again = Vec::new();
    let mut calls = 0u64;
    for piece in data.chunks(chunk.max(1)) {
        s.feed(piece, |x| {
            if let Found::Frame(f) = x {
                again.push(encode(&f));
            }
        });
        calls += 1;
    }
    let c = s.counters;
    let (max, n) = (C::MAX_FRAME as u64, data.len() as u64);
    assert!(s.pending() < C::MAX_FRAME, "pending {}", s.pending());
    assert_eq!(c.framed + c.skipped + s.pending() as u64, n, "{c:?}");
    assert_eq!(c.frames as usize, again.len());
    // a refill moves less than a frame and takes at least N - MAX_FRAME bytes or a call's
    let refills = calls + n / (N as u64 - max + 1) + 1;
    assert!(c.moved <= max * refills, "{c:?}");
    assert!(c.work <= (max + 1) * n + max * refills, "{c:?}");
    for bytes in again {
        let mut q: Scanner<C, N> = Scanner::default();
        let mut frames = 0;
        q.feed(&bytes, |x| {
            assert!(matches!(x, Found::Frame(_)), "a re-encoded frame is rejected");
            frames += 1;
        });
        assert_eq!((frames, q.counters.skipped, q.pending()), (1, 0, 0));
    }
}
