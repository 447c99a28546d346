//! The flight-board link (AA 55 LEN TYPE PAYLOAD CRC16): no panic, every message returned
//! re-encodes to a frame that parses back to itself, bounded work per feed.
#![no_main]
use drone::board::{Parser, MAX_PAYLOAD};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut p = Parser::default();
    let mut out = Vec::new();
    let mut calls = 0u64;
    for chunk in data.chunks(13) {
        p.feed(chunk, &mut out);
        calls += 1;
    }
    assert!(p.moved() <= (MAX_PAYLOAD as u64 + 6) * calls);
    for m in &out {
        let mut q = Parser::default();
        let mut back = Vec::new();
        q.feed(&m.encode(), &mut back);
        // NaN floats compare unequal: compare the encodings
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].encode(), m.encode());
    }
});
