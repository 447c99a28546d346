//! Motion-capture datagrams (MAVLink v2): no panic; every accepted pose is finite, within
//! the position bound, and has a rotation matrix.
#![no_main]
use drone::mocap::{decode_datagram, MAX_POSITION_M};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut out = Vec::new();
    let st = decode_datagram(data, &mut out);
    assert!(st.frames as usize <= data.len() / 12);
    for p in out.into_iter().flatten() {
        assert!(p
            .position
            .iter()
            .all(|v| v.is_finite() && v.abs() <= MAX_POSITION_M));
        if let Some(r) = p.attitude {
            let e = (r.transpose() * r - controller::so3::Mat3::identity()).norm();
            assert!(e < 1e-6, "not a rotation: {e}");
        }
    }
});
