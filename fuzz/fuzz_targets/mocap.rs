//! Motion-capture datagrams (MAVLink v2) from several senders: no panic; every accepted
//! pose is finite, within the position bound, and has a rotation matrix; and only one
//! sender's poses are ever taken (the trusted one), each pose counted exactly once as
//! taken, foreign or repeated; with a signing key, the frames taken are a subset of those
//! decoded, the others counted.
#![no_main]
use drone::mocap::{
    decode_datagram_ids, decode_datagram_signed, MocapTrust, Sender, SigningKey, SourcePin,
    Verifier, MAX_POSITION_M,
};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // the first byte pins (or not) a system id; then datagrams, each led by a byte that
    // chooses its sender's port (its system and component ids are the frame's)
    let Some((&pin, mut rest)) = data.split_first() else {
        return;
    };
    let mut trust = MocapTrust::new(SourcePin {
        system_id: (pin & 1 == 1).then_some(pin >> 1),
        ..Default::default()
    });
    let (mut valid, mut taken_from) = (0u64, None);
    let mut verifier = Verifier::new(SigningKey::new([0x42; 32]));
    while let Some((&who, tail)) = rest.split_first() {
        let len = tail.len().min(64 + (who as usize & 0x3F) * 4);
        let (datagram, next) = tail.split_at(len);
        rest = next;
        let mut out = Vec::new();
        let st = decode_datagram_ids(datagram, &mut out);
        assert!(st.frames as usize <= datagram.len() / 12);
        // with a signing key (odd pins): what is taken is a subset, and each frame the
        // verifier saw is counted or taken
        if pin & 1 == 1 {
            let mut signed = Vec::new();
            let before = verifier.counters;
            let s2 = decode_datagram_signed(datagram, &mut signed, Some(&mut verifier));
            assert_eq!((s2.frames, s2.bad_crc, s2.skipped), (st.frames, st.bad_crc, st.skipped));
            let c = verifier.counters;
            let dropped = (c.unsigned - before.unsigned)
                + (c.bad_signature - before.bad_signature)
                + (c.replayed - before.replayed);
            assert!(signed.len() as u64 + dropped <= st.frames, "{st:?} {c:?}");
            assert!(signed.len() <= out.len());
        }
        for ((system_id, component_id), p) in out {
            let Ok(p) = p else { continue };
            assert!(p
                .position
                .iter()
                .all(|v| v.is_finite() && v.abs() <= MAX_POSITION_M));
            if let Some(r) = p.attitude {
                let e = (r.transpose() * r - controller::so3::Mat3::identity()).norm();
                assert!(e < 1e-6, "not a rotation: {e}");
            }
            valid += 1;
            let sender = Sender {
                addr: ([127, 0, 0, 1], 14550 + (who >> 6) as u16).into(),
                system_id,
                component_id,
            };
            if trust.offer(sender, p).is_some() {
                assert_eq!(*taken_from.get_or_insert(sender), sender, "two senders taken");
            }
        }
    }
    let c = trust.counters;
    assert_eq!(c.accepted + c.foreign + c.duplicates, valid);
});
