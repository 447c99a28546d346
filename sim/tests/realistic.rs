//! The realistic profile in the native simulator: the flight binary's estimator (with its
//! pre-arm calibration on the ground) feeds the law, on a unit with LSM9DS1 errors,
//! latency, rotor drag, motor lag and AX-12A servos.

use controller::params::Params;
use sim::{run, run_to_csv, RealisticSetup, Sample, Scenario};

fn realistic(name: &str, seed: u64, duration: f64) -> Scenario {
    let mut s = Scenario::preset(name).unwrap();
    s.realistic = Some(RealisticSetup::new(seed));
    s.duration = duration;
    s
}

/// Measured (seed 3), from 10 s after arming: altitude within 4.8 mm of 0.6 m (the whole-
/// microsecond ESC pulses of the board), tilt within 0.62 deg; the XY drift is printed.
#[test]
fn realistic_hover_holds_altitude_and_level_on_estimates() {
    let mut samples: Vec<Sample> = Vec::new();
    let s = run(&Params::PAPER, &realistic("hover-drift", 3, 30.0), |x| {
        samples.push(*x)
    })
    .unwrap();
    let t0 = samples
        .iter()
        .find(|x| x.estimate.unwrap().measured.is_some())
        .unwrap()
        .t;
    assert!(
        (t0 - 2.0).abs() < 0.05,
        "estimator ready at {t0} s (2 s calibration)"
    );
    let (mut dz, mut tilt) = (0.0f64, 0.0f64);
    for x in samples.iter().filter(|x| x.t > t0 + 10.0) {
        dz = dz.max((x.state.xi.z - 0.6).abs());
        let e = controller::so3::Euler::from_rotation(&x.state.r);
        tilt = tilt.max(e.phi.abs().max(e.theta.abs()));
        assert!(
            (x.state.xi.z - 0.6).abs() < 0.02,
            "z {} at {}",
            x.state.xi.z,
            x.t
        );
        let e = controller::so3::Euler::from_rotation(&x.state.r);
        assert!(e.phi.abs().max(e.theta.abs()) < 3f64.to_radians());
        // the calibrated bias is the unit's
        let est = x.estimate.unwrap();
        assert!((est.b_hat - est.gyro_bias).norm() < 0.01);
    }
    eprintln!(
        "realistic hover, seed 3, from 10 s after arming: |z - 0.6| <= {dz:.4} m, tilt <= {:.2} deg; XY drift {:.1} m",
        tilt.to_degrees(),
        s.final_xy_drift
    );
    assert!(
        s.final_xy_drift > 0.5,
        "position is not controlled; drift {}",
        s.final_xy_drift
    );
    // deterministic per seed
    let again = run(&Params::PAPER, &realistic("hover-drift", 3, 30.0), |_| {}).unwrap();
    assert_eq!(again.final_xy_drift, s.final_xy_drift);
}

/// A finding, not a tuning target: eq. (36) asks for up to 28 deg of roll held for seconds.
/// In thrust-driven flight the accelerometer reads along body z, so TRIAD says "level" and
/// eq. (46) pulls the estimate toward it: the estimated roll falls short of the truth and the
/// vehicle over-tilts. Measured (seed 3): 0.2 rad of roll error at 21 s of the reference;
/// the vehicle then loses its altitude and lands.
#[test]
fn sustained_tilt_defeats_the_accelerometer_correction() {
    let mut worst: f64 = 0.0;
    run(&Params::PAPER, &realistic("track", 3, 24.0), |x| {
        if let Some(m) = x.estimate.and_then(|e| e.measured) {
            let truth = controller::so3::Euler::from_rotation(&x.state.r).phi;
            let est = controller::so3::Euler::from_rotation(&m.r).phi;
            worst = worst.max((truth - est).abs());
        }
    })
    .unwrap();
    assert!(worst > 0.1, "roll estimate error only {worst} rad");
}

#[test]
fn scenarios_that_cannot_calibrate_on_the_ground_are_refused() {
    let e = run(
        &Params::PAPER,
        &realistic("stabilise-geometric", 1, 5.0),
        |_| {},
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("calibrates at rest on the ground"),
        "{e}"
    );
}

/// Bad input is refused before any file is touched: an earlier log survives.
#[test]
fn a_refused_run_leaves_the_previous_log_alone() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("track.csv");
    let mut s = Scenario::preset("track").unwrap();
    s.duration = 1.0;
    run_to_csv(&Params::PAPER, &s, &path, |_| {}).unwrap();
    let before = std::fs::read(&path).unwrap();
    for bad in [0.0, f64::NAN, 1e300] {
        s.duration = bad;
        assert!(run_to_csv(&Params::PAPER, &s, &path, |_| {}).is_err());
        assert_eq!(
            std::fs::read(&path).unwrap(),
            before,
            "duration {bad} touched the log"
        );
    }
    let mut p = Params::PAPER;
    p.control_rate_hz = 1e9;
    s.duration = 1.0;
    assert!(run_to_csv(&p, &s, &path, |_| {}).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), before);
}
