//! A SIL run's errors are typed (`sil::SilError`), each naming what is wrong: a setting out
//! of its range is refused before anything starts, and a flight program that cannot start
//! is named.
use drone::config::Config;
use sil::{run, SilError};
mod common;
use common::*;

#[test]
fn a_bad_setting_and_a_missing_flight_program_are_typed_errors() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = Config::default();
    let mut r = realistic_lockstep(cfg.clone(), -1.0, 1, &dir.path().join("a"), None);
    match run(&r) {
        Err(SilError::Setting(m)) => assert!(m.contains("duration"), "{m}"),
        other => panic!("{other:?}"),
    }
    // nothing was written for the refused run
    assert!(!dir.path().join("a").join("truth.csv").exists());
    r = realistic_lockstep(cfg, 1.0, 1, &dir.path().join("b"), None);
    r.flight = vec!["/nonexistent/bicopter-flight".into()];
    match run(&r) {
        Err(e @ SilError::Spawn { .. }) => {
            assert!(
                e.to_string().contains("/nonexistent/bicopter-flight"),
                "{e}"
            )
        }
        other => panic!("{other:?}"),
    }
}
