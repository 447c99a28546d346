//! The flight-board link (AA 55 LEN TYPE PAYLOAD CRC16): the link layer's properties
//! (common.rs) in pieces of 13 bytes, every message re-encoding to a frame that scans back.
#![no_main]
mod common;
use links::board::{Board, MAX_FRAME};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    common::check_stream::<Board, { 4 * MAX_FRAME }>(data, 13, |m| m.encode().to_vec());
});
