//! The hover-thrust estimate (P16 of `docs/position-control.md`) on the truth state: a plant
//! heavier or lighter than the law's model, flown from a hover and from the ground with the
//! shipped hold mission, each side by side with the estimate off; and a plant too heavy for
//! the law's thrust cap, which must end in a reported shortfall and a controlled landing.

use controller::flight::mission_file;
use controller::params::Params;
use controller::position::FailsafeConfig;
use sim::{run_ideal, Sample, Scenario};
use std::path::Path;

/// A hold at 0.6 m for `duration` s with a plant `factor` times the model's mass, from a
/// hover at 0.6 m or from the ground with `drone/missions/hold.toml` (take-off over 4 s,
/// with a ground at z = 0); the hover-thrust estimate on or off.
fn fly(factor: f64, from_ground: bool, estimate: bool, duration: f64) -> Vec<Sample> {
    let mut s = Scenario::preset("position-hold").unwrap();
    s.duration = duration;
    let pm = s.position.as_mut().unwrap();
    pm.gains.hover_estimator = estimate;
    if from_ground {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../drone/missions/hold.toml");
        pm.mission = mission_file::load(&path, Params::PAPER.g, &pm.gains).unwrap();
    } else {
        s.initial = Scenario::preset("position-step").unwrap().initial;
    }
    let mut truth = Params::PAPER;
    truth.m *= factor;
    let mut v = Vec::new();
    run_ideal(&truth, &Params::PAPER, &s, |x, _| v.push(*x)).unwrap();
    v
}

/// The lowest altitude after the vehicle first reached 0.5 m (`None`: it never did), and
/// the largest position error from 30 s on.
fn floors(v: &[Sample]) -> (Option<f64>, f64) {
    let first = v.iter().position(|x| x.state.xi.z >= 0.5);
    let low = first.map(|i| v[i..].iter().map(|x| x.state.xi.z).fold(f64::MAX, f64::min));
    let late = v
        .iter()
        .filter(|x| x.t >= 30.0)
        .map(|x| x.position.unwrap().e_x.norm())
        .fold(0.0, f64::max);
    (low, late)
}

/// Plant mass +20 % and -20 %: never below 0.3 m after first reaching 0.5 m, within 5 cm
/// by 30 s, the estimate at the true ratio. With the estimate off, the heavy plant released
/// in a hover sinks through the ground (the integral alone is too slow: 0.89 m of sag).
#[test]
fn a_mass_error_of_20_percent_is_flown_out_by_the_estimate() {
    for factor in [0.8, 1.2] {
        for from_ground in [false, true] {
            let v = fly(factor, from_ground, true, 40.0);
            let (low, late) = floors(&v);
            let low = low.expect("never reached 0.5 m");
            let ratio = v.last().unwrap().position.unwrap().hover_ratio;
            eprintln!(
                "mass x{factor}, from the ground {from_ground}: lowest {low:.3} m after 0.5 m, \
                 largest error from 30 s {late:.4} m, hover ratio {ratio:.4}"
            );
            assert!(
                low >= 0.3,
                "x{factor} ground {from_ground}: down to {low} m"
            );
            assert!(
                late <= 0.05,
                "x{factor} ground {from_ground}: {late} m after 30 s"
            );
            assert!(
                (ratio - factor).abs() < 0.005,
                "hover ratio {ratio} for x{factor}"
            );
            assert!(v.iter().all(|x| x.position.unwrap().failsafe == 0));
        }
    }
    let (low, _) = floors(&fly(1.2, false, false, 40.0));
    let low = low.unwrap();
    eprintln!("mass x1.2 from a hover, estimate off: lowest {low:.3} m");
    assert!(low < 0.0, "the estimate made no difference: {low} m");
}

/// Plant mass +35 % (the law's thrust cap, 1.3 m g, is below its weight): a reported thrust
/// shortfall and a controlled landing, never a free sink. From a hover: the descent starts
/// within 1 s, sinks no faster than 0.5 m/s (the failsafe's 0.3 m/s, flown with the
/// estimated mass), and the motors stop on landing. From the ground: the vehicle never
/// leaves it and the motors stop. With the estimate off the descent is flown with the
/// model's mass and the vehicle falls at 1 m/s.
#[test]
fn a_plant_too_heavy_for_the_cap_lands_under_control() {
    let landed_z = FailsafeConfig::default().landed_z;
    let sink = |v: &[Sample]| {
        v.iter()
            .filter(|x| x.state.xi.z > landed_z)
            .map(|x| -x.state.v.z)
            .fold(0.0, f64::max)
    };
    let v = fly(1.35, false, true, 10.0);
    let fs = |x: &Sample| x.position.unwrap().failsafe;
    let start = v.iter().find(|x| fs(x) == 1).expect("no shortfall descent");
    let landed = v.iter().find(|x| fs(x) == 2).expect("never landed");
    let worst = sink(&v[..v.iter().position(|x| fs(x) == 2).unwrap()]);
    eprintln!(
        "mass x1.35 from a hover: descent from {:.2} s at z = {:.3} m, landed at {:.2} s, fastest sink {worst:.3} m/s",
        start.t, start.state.xi.z, landed.t
    );
    assert!(start.t <= 1.0, "shortfall declared at {} s", start.t);
    assert!(worst <= 0.5, "sank at {worst} m/s");
    assert!(landed.control.allocation.actuators.f_l == 0.0);
    let ground = fly(1.35, true, true, 20.0);
    let top = ground.iter().map(|x| x.state.xi.z).fold(0.0, f64::max);
    let stop = ground
        .iter()
        .find(|x| fs(x) == 2)
        .expect("never stopped the motors");
    eprintln!(
        "mass x1.35 from the ground: highest {top:.4} m, motors stopped at {:.2} s",
        stop.t
    );
    assert!(top < landed_z, "left the ground to {top} m");
    let off = fly(1.35, false, false, 10.0);
    let i = off.iter().position(|x| fs(x) == 2).unwrap_or(off.len());
    let worst_off = sink(&off[..i]);
    eprintln!("mass x1.35 from a hover, estimate off: fastest sink {worst_off:.3} m/s");
    assert!(worst_off > 0.8, "{worst_off} m/s");
}
