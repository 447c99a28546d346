//! Mission files (`drone::mission::from_toml_str`): no panic on any text,
//! and an accepted mission gives a finite reference over its whole path and after it.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let gains = controller::position::PositionGains::default();
    if let Ok(m) = drone::mission::from_toml_str(text, 9.8, &gains) {
        let d = m.path_duration();
        assert!(d.is_finite() && d >= 0.0, "path duration {d}");
        for k in 0..=16 {
            let t = d * k as f64 / 16.0;
            for t in [t, t + 30.0] {
                let r = m.at(t);
                let finite =
                    r.x.iter()
                        .chain(r.v.iter())
                        .chain(r.a.iter())
                        .all(|x| x.is_finite())
                        && r.psi.is_finite();
                assert!(finite, "non-finite reference at t = {t}: {r:?}");
            }
        }
        assert!(!m.points().is_empty());
    }
});
