//! TFmini-S frames: the link layer's properties (common.rs) in pieces of 7 bytes, and the
//! distance of every frame is classified without panicking.
#![no_main]
mod common;
use links::tfmini::{Tfmini, FRAME_LEN};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    common::check_stream::<Tfmini, 64>(data, 7, |f| {
        let _ = drone::tfmini::distance(f);
        let b = f.encode();
        assert_eq!(b.len(), FRAME_LEN);
        b.to_vec()
    });
});
