//! MSP v2 frames (the flow module's link): the link layer's properties (common.rs) in
//! pieces of 7 bytes, and typed decoding of every frame never panics.
#![no_main]
mod common;
use links::msp::{Msp, MAX_FRAME, MAX_PAYLOAD};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    common::check_stream::<Msp, { 2 * MAX_FRAME }>(data, 7, |f| {
        assert!(f.payload.len() <= MAX_PAYLOAD);
        if let Ok(m) = drone::msp::decode(f) {
            let _ = format!("{m:?}");
        }
        f.encode().expect("a parsed frame re-encodes").to_vec()
    });
});
