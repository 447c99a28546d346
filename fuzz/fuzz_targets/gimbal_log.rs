//! The gimbal log reader (CSV by column name, settings comment, validation): no panic, and
//! a log it accepts is one the tuner accepts too (every required value finite, time
//! increasing, settings in range).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(log) = gimbal_rig::log::read_bytes(data, "fuzz.csv") {
        assert!(!log.rows.is_empty());
        assert!(log.rows.windows(2).all(|w| w[0].v[0] < w[1].v[0]));
        log.settings.validate().expect("accepted settings validate");
        gimbal_rig::tune::prepare(&log).expect("an accepted log prepares");
    }
});
