//! Dynamixel Protocol 1.0 status packets: the driver's resynchronising parser. Properties:
//! no panic; every packet it returns re-frames to bytes with a valid checksum; at most one
//! frame (259 bytes) stays pending after the input is drained; the work counter is linear.
#![no_main]
use gimbal_rig::dynamixel::{checksum, frame, Parsed, Parser};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut p = Parser::default();
    // the input in two feeds split at its first byte's value: exercises partial frames
    let cut = data.first().map_or(0, |b| (*b as usize).min(data.len()));
    for part in [&data[..cut], &data[cut..]] {
        p.feed(part);
        while let Some(x) = p.next_packet() {
            if let Parsed::Packet(k) = x {
                let f = frame(k.id, k.code, &k.params);
                assert_eq!(checksum(&f[2..f.len() - 1]), f[f.len() - 1]);
            }
        }
    }
    assert!(p.pending() <= 259, "pending {}", p.pending());
    assert!(p.moved() <= 2 * data.len() as u64 + 520);
});
