//! MSP v2 frames: no panic; every frame returned has a payload within MAX_PAYLOAD and
//! re-encodes to bytes the parser gives back unchanged; typed decoding never panics; the
//! buffer keeps less than a frame and the work counters stay linear.
#![no_main]
use drone::msp::{Frame, Parser, MAX_PAYLOAD, OVERHEAD};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut p = Parser::default();
    let mut out: Vec<Frame> = Vec::new();
    let mut calls = 0u64;
    for chunk in data.chunks(7) {
        p.feed(chunk, &mut out);
        calls += 1;
    }
    assert!(p.pending() < MAX_PAYLOAD + OVERHEAD);
    assert!(p.moved() <= (MAX_PAYLOAD + OVERHEAD) as u64 * calls);
    assert!(p.work() <= (MAX_PAYLOAD + OVERHEAD) as u64 * data.len() as u64 + calls);
    for f in &out {
        assert!(f.payload.len() <= MAX_PAYLOAD);
        let bytes = f.encode().expect("a parsed frame re-encodes");
        let mut q = Parser::default();
        let mut again = Vec::new();
        q.feed(&bytes, &mut again);
        assert_eq!(again.as_slice(), std::slice::from_ref(f));
        if let Ok(m) = f.decode() {
            let _ = format!("{m:?}");
        }
    }
});
