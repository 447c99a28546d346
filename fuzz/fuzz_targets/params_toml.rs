//! Vehicle parameters (`controller::params::Params::from_toml_str`): no panic; accepted
//! parameters round-trip through their TOML.
#![no_main]
use controller::params::Params;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(p) = Params::from_toml_str(text) {
        let again = Params::from_toml_str(&p.to_toml_string()).expect("round trip");
        assert_eq!(format!("{p:?}"), format!("{again:?}"));
    }
});
