//! Dynamixel Protocol 1.0 packets (the gimbal's servo bus): the link layer's properties
//! (common.rs), in pieces as long as the first byte's value (partial frames), every packet
//! re-framing with a valid checksum.
#![no_main]
mod common;
use libfuzzer_sys::fuzz_target;
use links::dynamixel::{Dynamixel, MAX_FRAME};

fuzz_target!(|data: &[u8]| {
    let cut = data.first().map_or(1, |b| (*b as usize).max(1));
    common::check_stream::<Dynamixel, { 2 * MAX_FRAME }>(data, cut, |k| {
        let f = gimbal_rig::dynamixel::frame(k.id, k.code, k.params);
        let sum = gimbal_rig::dynamixel::checksum(&f[2..f.len() - 1]);
        assert_eq!(sum, f[f.len() - 1]);
        f
    });
});
