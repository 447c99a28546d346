//! Wind on the realistic vehicle (`vehicle::wind`): a steady wind acts through the rotor
//! drag on the air-relative velocity, so the vehicle holds its position by leaning into it
//! at `atan(d |w| / g)`; a 60 s hold in a 5 m/s wind, with the optical flow and with motion
//! capture: after the take-off, which the wind carries downwind, the hold comes back; light
//! Dryden turbulence on top is flown with both sources. (Dryden turbulence's statistics are
//! tested in `vehicle::wind`; what moderate turbulence does to a hold is measured in
//! docs/realistic-profile.md, not bounded here.)

use controller::params::Params;
use sim::{run, PositionSource, RealisticSetup, Sample, Scenario};
use vehicle::wind::WindConfig;

const BIN: &str = env!("CARGO_BIN_EXE_bicopter-sim");

fn hold_in_wind(seed: u64, source: PositionSource, wind: WindConfig) -> Vec<Sample> {
    let mut r = RealisticSetup::new(seed);
    r.position.source = source;
    r.wind = wind;
    let mut s = Scenario::preset("position-hold")
        .unwrap()
        .on_realistic(r, true);
    s.duration = 60.0;
    let mut v = Vec::new();
    run(&Params::PAPER, &s, |x| v.push(*x)).unwrap();
    v
}

/// The largest horizontal distance from the take-off point once airborne, and from 40 s on
/// (m); the mean tilt of the thrust axis (deg) and its direction (rad) from 20 s on.
fn figures(v: &[Sample]) -> ([f64; 2], f64, f64) {
    let far = |from: f64| {
        v.iter()
            .filter(|x| x.state.xi.z > 0.3 && x.t >= from)
            .map(|x| x.state.xi.x.hypot(x.state.xi.y))
            .fold(0.0, f64::max)
    };
    let drift = [far(0.0), far(40.0)];
    let late: Vec<_> = v.iter().filter(|x| x.t >= 20.0).collect();
    let axis = late
        .iter()
        .map(|x| x.state.r.column(2).into_owned())
        .fold(controller::so3::Vec3::zeros(), |a, b| a + b)
        / late.len() as f64;
    let tilt = axis.x.hypot(axis.y).atan2(axis.z).to_degrees();
    (drift, tilt, axis.y.atan2(axis.x))
}

/// Light turbulence (MIL-F-8785C, W20 = 15 kt) on a 5 m/s wind, seeds 1-3: the hold is flown
/// to the end with either source, no failsafe. With the reference's acceleration alone as
/// the attitude estimator's compensation (E7 before the velocity's change), motion capture's
/// seed 2 ended in the failsafe's landing: the gusts' accelerations tilted the estimate.
#[test]
fn a_5_m_s_wind_with_light_turbulence_is_flown_with_both_sources() {
    let wind = WindConfig::parse("5,30", "light").unwrap();
    for source in [PositionSource::Flow, PositionSource::Mocap] {
        for seed in 1..=3 {
            let v = hold_in_wind(seed, source, wind);
            let ([drift, late], _, _) = figures(&v);
            eprintln!(
                "5 m/s wind, light turbulence, {source:?} seed {seed}: drift {drift:.3} m (take-off included), {late:.3} m from 40 s on"
            );
            assert!(
                v.iter().all(|x| x.position.unwrap().failsafe == 0),
                "{source:?} seed {seed}: a failsafe in light turbulence"
            );
            assert!(
                v.last().unwrap().state.xi.z > 0.3,
                "{source:?} seed {seed}: not flying"
            );
            assert!(
                late <= 1.0,
                "{source:?} seed {seed}: {late} m off after 40 s"
            );
        }
    }
}

#[test]
fn a_steady_5_m_s_wind_is_held_by_leaning_into_it() {
    let wind = WindConfig::parse("5,30", "none").unwrap();
    let drag = vehicle::profile::Realistic::default().drag[0];
    let lean = (drag * 5.0 / Params::PAPER.g).atan().to_degrees();
    for (source, seeds, bound) in [
        (PositionSource::Flow, 1..=5, 0.3),
        (PositionSource::Mocap, 1..=3, 0.1),
    ] {
        for seed in seeds {
            let v = hold_in_wind(seed, source, wind);
            let ([drift, late], tilt, dir) = figures(&v);
            eprintln!(
                "5 m/s wind, {source:?} seed {seed}: drift {drift:.3} m (take-off included), {late:.3} m from 40 s on, lean {tilt:.2} deg toward {:.0} deg (expected {lean:.2} deg toward -150 deg)",
                dir.to_degrees()
            );
            // the take-off in the wind carries the vehicle downwind (not bounded: the law
            // has no estimate of the wind); the hold comes back
            assert!(
                late <= bound,
                "{source:?} seed {seed}: {late} m from the take-off point after 40 s"
            );
            assert!(v.iter().all(|x| x.position.unwrap().failsafe == 0));
            // the thrust axis leans upwind (the wind blows toward 30 deg) by atan(d w / g)
            assert!((tilt - lean).abs() < 1.5, "lean {tilt} deg vs {lean}");
            let upwind = (30.0f64 - 180.0).to_radians();
            assert!(
                (dir - upwind).sin().abs() < 0.05 && (dir - upwind).cos() > 0.0,
                "{dir}"
            );
        }
    }
}

#[test]
fn wind_settings_are_checked_and_need_the_realistic_profile() {
    for (args, why) in [
        (
            &["position-hold", "--wind", "5"][..],
            "need --profile realistic",
        ),
        (
            &["position-hold", "--profile", "realistic", "--wind", "40"][..],
            "speed",
        ),
        (
            &[
                "position-hold",
                "--profile",
                "realistic",
                "--wind",
                "5,north",
            ][..],
            "direction",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let r = std::process::Command::new(BIN)
            .args(args)
            .arg("--out-dir")
            .arg(dir.path())
            .args(["-q", "--duration", "1"])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert!(
            !r.status.success() && stderr.contains(why),
            "{args:?}: {stderr}"
        );
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "{args:?} wrote a file"
        );
    }
}
