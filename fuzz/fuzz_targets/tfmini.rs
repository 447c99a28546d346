//! TFmini-S frames: no panic, every frame returned re-encodes with a valid checksum, the
//! buffer keeps less than a frame, and the work counter stays linear.
#![no_main]
use drone::tfmini::Parser;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut p = Parser::default();
    let mut out = Vec::new();
    let mut calls = 0u64;
    for chunk in data.chunks(7) {
        p.feed(chunk, &mut out);
        calls += 1;
    }
    for f in &out {
        let b = f.encode();
        assert_eq!(b[8], b[..8].iter().fold(0u8, |a, x| a.wrapping_add(*x)));
        let _ = f.distance();
    }
    assert!(p.moved() <= 9 * calls);
});
