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

#[test]
fn the_drag_feed_forward_on_a_vehicle_without_drag_is_warned_about() {
    use drone::config::PositionSource;
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = Config::load(&drone_dir().join("flight.toml")).unwrap();
    cfg.position.source = PositionSource::Flow;
    assert_eq!(
        cfg.position.gains.drag,
        [0.5, 0.5, 0.0],
        "flight.toml's feed-forward"
    );
    let pos = Some(sil::SilPosition::new(PositionSource::Flow));
    let mut r = realistic_lockstep(cfg, 1.0, 1, dir.path(), pos);
    // the realistic unit has the drag flight.toml feeds forward
    assert!(sil::warnings(&r).is_empty(), "{:?}", sil::warnings(&r));
    // the ideal vehicle has none: said, with the setting's name
    r.profile = None;
    let w = sil::warnings(&r);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("[position.gains] drag") && w[0].contains("ideal"),
        "{}",
        w[0]
    );
    r.config.position.gains.drag = [0.0; 3];
    assert!(sil::warnings(&r).is_empty());
    // without position control the feed-forward does not fly
    r.config.position.gains.drag = [0.5, 0.5, 0.0];
    r.config.position.source = PositionSource::None;
    r.position = None;
    assert!(sil::warnings(&r).is_empty());
}

#[test]
fn settings_that_disagree_are_refused_before_the_run_starts() {
    use drone::config::PositionSource;
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = Config::load(&drone_dir().join("flight.toml")).unwrap();
    cfg.position.source = PositionSource::Mocap;
    cfg.position.mission = Some(drone_dir().join("missions/hold.toml"));
    // each in range, but the position law may command 40 deg and the tilt failsafe is at
    // 45 deg: every gust would end in the failsafe
    cfg.position.gains.tilt_max = 40f64.to_radians();
    cfg.position.gains.max_thrust_to_weight = 1.4;
    cfg.position.gains.xy_error_max = 2.1;
    cfg.validate().unwrap();
    let out = dir.path().join("run");
    let pos = Some(sil::SilPosition::new(PositionSource::Mocap));
    let r = realistic_lockstep(cfg, 5.0, 1, &out, pos);
    match run(&r) {
        Err(SilError::Setting(m)) => assert!(m.contains("max_tilt_deg"), "{m}"),
        other => panic!("{other:?}"),
    }
    assert!(!out.join("truth.csv").exists());
}
