//! Position control on the truth state in the native simulator: the figures the README
//! states, disturbance rejection by the integral, the F_x feed-forward, waypoints.

use controller::flat::PositionReference;
use controller::params::Params;
use controller::position::PositionGains;
use controller::so3::Vec3;
use sim::{run, run_ideal, PositionMode, PositionSource, RealisticSetup, Sample, Scenario};

fn samples(s: &Scenario) -> Vec<Sample> {
    let mut v = Vec::new();
    run(&Params::PAPER, s, |x| v.push(*x)).unwrap();
    v
}

fn err(x: &Sample) -> f64 {
    x.position.unwrap().e_x.norm()
}

fn rms(v: &[Sample], from: f64) -> f64 {
    let e: Vec<f64> = v.iter().filter(|x| x.t >= from).map(err).collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

/// Measured: 1.9 mm after 10 s; the attitude-only law drifts 10.3 m
/// in the same 120 s from the same 2 deg tilt.
#[test]
fn hold_at_0_6_m_for_120_s_within_2_cm() {
    let s = Scenario::preset("position-hold").unwrap();
    assert_eq!(s.duration, 120.0);
    let v = samples(&s);
    assert_eq!(v.last().unwrap().t, 120.0);
    let worst = v
        .iter()
        .filter(|x| x.t >= 10.0)
        .map(err)
        .fold(0.0, f64::max);
    eprintln!("ideal hold: largest error {worst:.5} m from 10 s on");
    assert!(worst < 0.02, "hold error {worst} m after take-off");
    assert!(v.iter().all(|x| x.control.allocation.saturation.is_none()));
    // without position control (hover-drift: the paper's attitude and altitude laws)
    let mut drift = Scenario::preset("hover-drift").unwrap();
    drift.duration = 120.0;
    let d = run(&Params::PAPER, &drift, |_| {}).unwrap();
    assert!(d.final_xy_drift > 1.0, "drift {}", d.final_xy_drift);
}

/// The raw step (shaping off; the shaped one is in `tests/shaping.rs`). Measured: 5.8 cm
/// of overshoot, within 5 cm from 2.0 s after the step on.
#[test]
fn one_metre_step_settles_to_5_cm_within_4_s_without_saturation() {
    let mut s = Scenario::preset("position-step").unwrap();
    s.position.as_mut().unwrap().shaping.enabled = false;
    let v = samples(&s);
    let t_step = 2.0;
    let after: Vec<&Sample> = v.iter().filter(|x| x.t >= t_step).collect();
    assert!(err(after[0]) > 0.99, "the step is 1 m");
    let last_out = after
        .iter()
        .filter(|x| err(x) > 0.05)
        .map(|x| x.t)
        .fold(t_step, f64::max);
    let overshoot = after
        .iter()
        .map(|x| x.state.xi.x - x.position.unwrap().x_d.x)
        .fold(0.0, f64::max);
    eprintln!(
        "1 m step: {overshoot:.4} m of overshoot, within 5 cm {:.2} s after the step",
        last_out - t_step
    );
    assert!(
        last_out - t_step < 4.0,
        "last outside 5 cm at {} s after the step",
        last_out - t_step
    );
    let sat = v
        .iter()
        .filter(|x| !x.control.allocation.saturation.is_none())
        .count();
    assert_eq!(sat, 0, "allocator saturated in {sat} samples");
    // the tilt limit bounds the commanded attitude
    let tilt = v
        .iter()
        .map(|x| x.desired.attitude.r_d[(2, 2)].acos())
        .fold(0.0, f64::max);
    assert!(tilt <= s.position.unwrap().gains.tilt_max + 1e-9, "{tilt}");
}

/// (P10c) Released 8 m from its hold, the shaping off (as a gust leaves it): the law acts on
/// a horizontal error at most `xy_error_max` = 1.5 m long, so the vehicle comes back at
/// about `k_x 1.5 / k_v` = 2 m/s and stops at the reference; without the limit it comes back
/// at full tilt, faster, and overshoots further. Measured: 2.14 m/s and 6.2 cm past the
/// reference; without the limit 5.50 m/s and 1.30 m.
#[test]
fn a_vehicle_far_from_its_reference_comes_back_at_a_bounded_speed() {
    let fly = |limit: f64| {
        let mut s = Scenario::preset("position-step").unwrap();
        s.initial.xi.x = 8.0;
        s.duration = 15.0;
        let mut pm = PositionMode::new(PositionReference::Hold {
            x: Vec3::new(0.0, 0.0, sim::HOVER_Z),
            psi: 0.0,
        });
        pm.shaping.enabled = false;
        pm.gains.xy_error_max = limit;
        s.position = Some(pm);
        let v = samples(&s);
        let speed = v.iter().map(|x| x.state.v.x.abs()).fold(0.0, f64::max);
        let overshoot = v.iter().map(|x| -x.state.xi.x).fold(0.0, f64::max);
        let end = v.last().unwrap().state.xi;
        eprintln!("released 8 m off, xy_error_max {limit} m: peak speed {speed:.3} m/s, overshoot {overshoot:.4} m, at 15 s {:.4} m off", end.x.hypot(end.y));
        (speed, overshoot, end.x.hypot(end.y))
    };
    let (speed, overshoot, end) = fly(1.5);
    let k = PositionGains::DEFAULT;
    let bound = k.k_x[0] * 1.5 / k.k_v[0];
    assert!(
        speed < 1.1 * bound && speed > 0.9 * bound,
        "peak speed {speed} m/s against {bound}"
    );
    assert!(
        overshoot < 0.08 && end < 0.01,
        "overshoot {overshoot} m, {end} m off at the end"
    );
    let (speed_free, overshoot_free, _) = fly(0.0);
    assert!(
        speed_free > 1.5 * speed,
        "{speed_free} m/s without the limit"
    );
    assert!(
        overshoot_free > 10.0 * overshoot,
        "{overshoot_free} m without the limit"
    );
}

/// Measured: RMS 0.12 mm over the three loops after the ramp (the law's flat feed-forward on
/// the ideal plant).
#[test]
fn figure_eight_is_tracked_within_5_cm_rms() {
    let s = Scenario::preset("figure-eight").unwrap();
    let v = samples(&s);
    let r = rms(&v, 10.0);
    assert!(r < 0.05, "RMS {r} m");
    // it really flies the 2 m x 1 m figure
    let xs: Vec<f64> = v
        .iter()
        .filter(|x| x.t >= 10.0)
        .map(|x| x.state.xi.x)
        .collect();
    let ys: Vec<f64> = v
        .iter()
        .filter(|x| x.t >= 10.0)
        .map(|x| x.state.xi.y)
        .collect();
    let span = |a: &[f64]| {
        a.iter().cloned().fold(f64::MIN, f64::max) - a.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!((span(&xs) - 2.0).abs() < 0.02 && (span(&ys) - 1.0).abs() < 0.02);
    assert!(v.iter().all(|x| x.control.allocation.saturation.is_none()));
}

/// A 10 % heavier vehicle than the law believes, in a 2 N side wind: the integral and the
/// hover-thrust estimate (P16) take the steady error out. Without either the errors stay
/// at F / (m k_x) and dm g / (m k_z); with the estimate alone the vertical error is gone
/// and the side error is F / (m_true k_x).
#[test]
fn integral_and_hover_estimate_reject_mass_error_and_wind() {
    let mut s = Scenario::preset("position-hold").unwrap();
    s.duration = 60.0;
    s.disturbance.force_inertial = Vec3::new(0.0, 2.0, 0.0);
    let mut truth = Params::PAPER;
    truth.m *= 1.1;
    let final_err = |k_i: bool, hover: bool| {
        let mut s = s.clone();
        let g = &mut s.position.as_mut().unwrap().gains;
        if !k_i {
            g.k_i = [0.0; 3];
        }
        g.hover_estimator = hover;
        let mut last = None;
        run_ideal(&truth, &Params::PAPER, &s, |x, _| last = Some(*x)).unwrap();
        let p = last.unwrap().position.unwrap();
        (p.e_x, p.hover_ratio)
    };
    for hover in [true, false] {
        let (with, _) = final_err(true, hover);
        assert!(
            with.norm() < 0.005,
            "with the integral (hover estimate {hover}): {with}"
        );
    }
    // steady state without the integral: m k_x e_y = F and m (g - k_z e_z) = m_true g
    let m = Params::PAPER.m;
    let ey = 2.0 / m / 4.0;
    let ez = -(truth.m - m) * Params::PAPER.g / m / 2.5;
    let (neither, _) = final_err(false, false);
    assert!(
        (neither.y - ey).abs() < 0.01 * ey.abs(),
        "{neither} vs {ey}"
    );
    assert!(
        (neither.z - ez).abs() < 0.02 * ez.abs(),
        "{neither} vs {ez}"
    );
    // with the estimate the law's force is theta m (...): the side error is F / (m_true k_x)
    let (estimate, ratio) = final_err(false, true);
    let ey_true = 2.0 / truth.m / 4.0;
    assert!(
        (estimate.y - ey_true).abs() < 0.01 * ey_true,
        "{estimate} vs {ey_true}"
    );
    assert!(estimate.z.abs() < 0.002, "{estimate}");
    assert!((ratio - 1.1).abs() < 0.002, "hover ratio {ratio}");
}

/// The reference's own pitch torque makes a body-x force F_x = tau_2 / l_p (eq. 12); the law
/// feeds it forward (P11). On a figure-eight flown fast enough to need it, leaving it out
/// makes the tracking error larger.
#[test]
fn fx_feedforward_reduces_the_tracking_error() {
    let mut s = Scenario::preset("figure-eight").unwrap();
    s.position = Some(PositionMode::new(PositionReference::FigureEight {
        center: Vec3::new(0.0, 0.0, sim::HOVER_Z),
        a_x: 1.0,
        a_y: 0.5,
        period: 5.0,
        ramp: 5.0,
        psi: 0.0,
    }));
    s.duration = 25.0;
    let with = rms(&samples(&s), 5.0);
    s.position.as_mut().unwrap().gains.fx_feedforward = false;
    let without = rms(&samples(&s), 5.0);
    eprintln!(
        "figure-eight 2 m x 1 m, 5 s: RMS {with} m with F_x feed-forward, {without} m without"
    );
    assert!(without > 2.0 * with, "{with} vs {without}");
}

/// `bicopter-sim figure-eight --eight-period` flies the figure in that period (the
/// controller FMU's `eight_period`), and refuses a period its tilt limit cannot fly, or on
/// another scenario, before anything is written.
#[test]
fn the_figure_eight_period_is_an_option_checked_before_running() {
    let dir = tempfile::tempdir().unwrap();
    let refused = dir.path().join("refused");
    let sim = |args: &[&str], out: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_bicopter-sim"))
            .args(args)
            .arg("--out-dir")
            .arg(out)
            .arg("-q")
            .env_remove("RUST_BACKTRACE")
            .output()
            .unwrap()
    };
    let out = sim(
        &["figure-eight", "--eight-period", "5", "--duration", "7.5"],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let want = PositionReference::figure_eight_with_period(Vec3::new(0.0, 0.0, sim::HOVER_Z), 5.0);
    let mut rd = csv::Reader::from_path(dir.path().join("figure-eight.csv")).unwrap();
    let h = rd.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let (t, x_d, y_d) = (col("t"), col("x_d"), col("y_d"));
    let mut rows = 0;
    for r in rd.records() {
        let r = r.unwrap();
        let f = want.at(r[t].parse().unwrap());
        assert_eq!(r[x_d].parse::<f64>().unwrap(), f.x.x);
        assert_eq!(r[y_d].parse::<f64>().unwrap(), f.x.y);
        rows += 1;
    }
    assert_eq!(rows, 376);
    for (args, why) in [
        (&["figure-eight", "--eight-period", "2"][..], "infeasible"),
        (&["figure-eight", "--eight-period", "0.1"][..], "[0.5, 1e4]"),
        (&["figure-eight", "--eight-period", "nan"][..], "finite"),
        (
            &["track", "--eight-period", "5"][..],
            "`figure-eight` scenario only",
        ),
    ] {
        let out = sim(args, &refused);
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        assert!(e.contains(why), "{args:?}: {e}");
    }
    assert!(!refused.exists());
}

#[test]
fn waypoints_are_reached_in_order_and_bad_files_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("square.toml");
    std::fs::write(
        &path,
        "[[waypoint]]\nx = [0, 0, 0]\nhold = 1\n\
         [[waypoint]]\nx = [0, 0, 1]\ntime = 3\nhold = 1\n\
         [[waypoint]]\nx = [2, 0, 1]\ntime = 4\nhold = 1\npsi_deg = 90\n\
         [[waypoint]]\nx = [2, 2, 1]\ntime = 4\nhold = 1\n\
         [[waypoint]]\nx = [0, 0, 0.5]\ntime = 5\n",
    )
    .unwrap();
    let s = Scenario::waypoints(&path).unwrap();
    let v = samples(&s);
    let at = |t: f64| v.iter().find(|x| (x.t - t).abs() < 1e-9).unwrap();
    // at the end of each hold the vehicle is on the waypoint
    for (t, p) in [
        (5.0, [0.0, 0.0, 1.0]),
        (10.0, [2.0, 0.0, 1.0]),
        (15.0, [2.0, 2.0, 1.0]),
    ] {
        let e = (at(t).state.xi - Vec3::from(p)).norm();
        assert!(e < 0.05, "{e} m off waypoint {p:?} at {t} s");
    }
    assert!((v.last().unwrap().state.xi - Vec3::new(0.0, 0.0, 0.5)).norm() < 0.02);
    assert!(v.iter().all(|x| x.control.allocation.saturation.is_none()));
    let rms_all = rms(&v, 0.0);
    eprintln!("waypoint square: RMS tracking error {rms_all} m");
    assert!(rms_all < 0.05);
    // an infeasible file: 20 m in 1 s
    std::fs::write(
        &path,
        "[[waypoint]]\nx = [0, 0, 0]\n[[waypoint]]\nx = [20, 0, 1]\ntime = 1\n",
    )
    .unwrap();
    let e = format!("{:#}", Scenario::waypoints(&path).unwrap_err());
    assert!(e.contains("infeasible") && e.contains("square.toml"), "{e}");
    std::fs::write(&path, "[[waypoint]]\nx = [0, 0, nan]\n").unwrap();
    let e = format!("{:#}", Scenario::waypoints(&path).unwrap_err());
    assert!(e.contains("[[waypoint]] 1:"), "{e}");
}

#[test]
fn references_beyond_the_tilt_limit_are_refused_before_running() {
    let mut s = Scenario::preset("figure-eight").unwrap();
    s.position = Some(PositionMode::new(PositionReference::FigureEight {
        center: Vec3::new(0.0, 0.0, 1.0),
        a_x: 5.0,
        a_y: 5.0,
        period: 4.0,
        ramp: 4.0,
        psi: 0.0,
    }));
    let e = format!("{:#}", run(&Params::PAPER, &s, |_| {}).unwrap_err());
    assert!(e.contains("tilt limit"), "{e}");
    let mut s = Scenario::preset("position-hold").unwrap();
    s.position.as_mut().unwrap().gains.k_x[0] = f64::NAN;
    let e = format!("{:#}", run(&Params::PAPER, &s, |_| {}).unwrap_err());
    assert!(e.contains("k_x[1]"), "{e}");
}

/// The realistic vehicle (docs/realistic-profile.md) with the flight binary's estimator, the
/// position filter and a position source; the vehicle calibrates on the ground first.
fn realistic(name: &str, seed: u64, duration: f64, source: PositionSource) -> Scenario {
    let mut r = RealisticSetup::new(seed);
    r.position.source = source;
    let mut s = Scenario::preset(name).unwrap().on_realistic(r, true);
    s.duration = duration;
    s
}

fn rms_xy(v: &[Sample], from: f64) -> f64 {
    let e: Vec<f64> = v
        .iter()
        .filter(|x| x.t >= from)
        .map(|x| {
            let p = x.position.unwrap();
            (x.state.xi.x - p.x_d.x).hypot(x.state.xi.y - p.x_d.y)
        })
        .collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

/// Largest horizontal distance of the true position from the take-off point once the
/// estimator is ready, and the time the estimator became ready.
fn drift(v: &[Sample]) -> (f64, f64) {
    let t0 = v
        .iter()
        .find(|x| x.estimate.unwrap().measured.is_some())
        .unwrap()
        .t;
    let d = v
        .iter()
        .filter(|x| x.t >= t0)
        .map(|x| x.state.xi.x.hypot(x.state.xi.y))
        .fold(0.0, f64::max);
    (d, t0)
}

/// Measured over seeds 1-20: the drift of the 60 s holds is 0.083-0.222 m with optical
/// flow (the position is the integral of a measured velocity: a random walk), 1.9-3.7 cm
/// with motion capture (seeds 1-5). Without position control the same vehicle drifts metres
/// (`sim/tests/realistic.rs`: 5.7 m in 30 s for seed 3; the SIL: 201 m in 90 s).
#[test]
fn realistic_hold_drifts_at_most_0_3_m_in_60_s_with_flow_over_20_seeds() {
    let (mut worst, mut best): (f64, f64) = (0.0, f64::INFINITY);
    for seed in 1..=20 {
        let mut v = Vec::new();
        let s = realistic("position-hold", seed, 60.0, PositionSource::Flow);
        run(&Params::PAPER, &s, |x| v.push(*x)).unwrap();
        let (d, t0) = drift(&v);
        assert!(v.last().unwrap().t >= t0 + 60.0 - 1e-9);
        let z_end = v.last().unwrap().state.xi.z;
        assert!((z_end - 0.6).abs() < 0.05, "seed {seed}: z {z_end}");
        assert!(d <= 0.3, "seed {seed}: drift {d} m");
        worst = worst.max(d);
        best = best.min(d);
        // the failsafe never fired
        assert!(v.iter().all(|x| x.position.unwrap().failsafe == 0));
    }
    eprintln!("flow hold, 20 seeds: drift {best:.4}-{worst:.4} m");
    for seed in 1..=5 {
        let mut v = Vec::new();
        let s = realistic("position-hold", seed, 60.0, PositionSource::Mocap);
        run(&Params::PAPER, &s, |x| v.push(*x)).unwrap();
        let (d, _) = drift(&v);
        eprintln!("mocap hold, seed {seed}: drift {d:.4} m");
        assert!(d <= 0.05, "mocap seed {seed}: drift {d} m");
    }
}

/// Measured (seeds 1-5): RMS 3.3-9.7 cm with flow, 0.64-0.84 cm with motion capture, after the ramp
/// (the ideal plant: 0.12 mm). Two things make the difference on the realistic vehicle, each
/// switched off in turn here:
/// - the attitude estimator told the vehicle's acceleration (E7,
///   `StateEstimator::set_linear_acceleration`): without it TRIAD reads the thrust axis as
///   vertical while the vehicle accelerates, the estimate shows half the true tilt, and the
///   vehicle over-tilts: 19.6 cm RMS with motion capture (seed 1);
/// - the drag feed-forward (P10b) with the profile's nominal drag: 7.3 cm without.
#[test]
fn realistic_figure_eight_is_tracked_with_flow_and_with_mocap() {
    let run_rms = |s: &Scenario| {
        let mut v = Vec::new();
        run(&Params::PAPER, s, |x| v.push(*x)).unwrap();
        let (_, t0) = drift(&v);
        assert!(v.iter().all(|x| x.control.allocation.saturation.is_none()));
        rms_xy(&v, t0 + 10.0)
    };
    for (source, bound) in [(PositionSource::Flow, 0.12), (PositionSource::Mocap, 0.02)] {
        for seed in 1..=5 {
            let rms = run_rms(&realistic("figure-eight", seed, 40.0, source));
            eprintln!("{source:?} seed {seed}: figure-eight RMS {rms:.4} m");
            assert!(rms < bound, "{source:?} seed {seed}: RMS {rms} m");
        }
    }
    let full = run_rms(&realistic("figure-eight", 1, 40.0, PositionSource::Mocap));
    let mut no_comp = realistic("figure-eight", 1, 40.0, PositionSource::Mocap);
    no_comp
        .realistic
        .as_mut()
        .unwrap()
        .position
        .acc_compensation = false;
    let no_comp = run_rms(&no_comp);
    let mut no_drag = realistic("figure-eight", 1, 40.0, PositionSource::Mocap);
    no_drag.position.as_mut().unwrap().gains.drag = [0.0; 3];
    let no_drag = run_rms(&no_drag);
    eprintln!("mocap seed 1: RMS {full:.4} m; {no_comp:.4} m without the acceleration compensation; {no_drag:.4} m without the drag feed-forward");
    assert!(no_comp > 3.0 * full && no_drag > 3.0 * full);
}

/// The flow cut 20 s into a hold: the failsafe declares the loss after its 0.5 s timeout,
/// descends level at 0.3 m/s and stops the motors on the ground; it stays landed.
#[test]
fn flow_lost_mid_flight_leads_to_a_controlled_descent_and_a_landing() {
    let mut s = realistic("position-hold", 1, 40.0, PositionSource::Flow);
    s.realistic.as_mut().unwrap().position.source_lost_at = Some(20.0);
    let mut v = Vec::new();
    run(&Params::PAPER, &s, |x| v.push(*x)).unwrap();
    let (_, t0) = drift(&v);
    let fs = |x: &Sample| x.position.unwrap().failsafe;
    let t_desc = v.iter().find(|x| fs(x) == 1).unwrap().t - t0;
    assert!(
        (20.0..=20.6).contains(&t_desc),
        "loss declared {t_desc} s into the reference"
    );
    let landed = v.iter().find(|x| fs(x) == 2).unwrap();
    // a controlled descent: 0.6 m at 0.3 m/s is 2 s, no faster than the reference allows
    assert!(
        landed.t - t0 - t_desc >= 1.8,
        "landed after {}",
        landed.t - t0 - t_desc
    );
    let descent: Vec<&Sample> = v.iter().filter(|x| fs(x) == 1).collect();
    let max_sink = descent.iter().map(|x| -x.state.v.z).fold(0.0, f64::max);
    assert!(max_sink < 0.6, "sink rate {max_sink} m/s");
    let max_tilt = descent
        .iter()
        .map(|x| x.state.r[(2, 2)].acos())
        .fold(0.0, f64::max);
    assert!(
        max_tilt < 5f64.to_radians(),
        "tilt {max_tilt} rad in the descent"
    );
    for x in v.iter().filter(|x| x.t >= landed.t) {
        assert_eq!(fs(x), 2);
        assert_eq!(x.control.allocation.actuators.f_l, 0.0);
        assert!(x.state.xi.z < 0.06);
    }
}

/// The flight binary's mission file on the realistic vehicle with the flow module: the
/// slow take-off (0.8 m in 4 s) has flow fixes from the ground, because the module sits on
/// the vehicle's legs (`FLOW_MOUNT_M`; with no mount the failsafe landed it 0.5 s after
/// arming, 0.9 mm up); the square is flown and the mission, not the failsafe, lands it.
#[test]
fn the_shipped_mission_file_flies_on_the_realistic_vehicle_with_flow() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../drone/missions/square.toml");
    let mut r = RealisticSetup::new(1);
    r.position.source = PositionSource::Flow;
    let s = Scenario::waypoints(&path).unwrap().on_realistic(r, true);
    let mut v = Vec::new();
    run(&Params::PAPER, &s, |x| v.push(*x)).unwrap();
    let z_max = v.iter().map(|x| x.state.xi.z).fold(0.0, f64::max);
    assert!((z_max - 0.8).abs() < 0.05, "climbed to {z_max} m");
    // the corners are reached: within 0.3 m of (1, 1) at some point
    let corner = v
        .iter()
        .map(|x| (x.state.xi.x - 1.0).hypot(x.state.xi.y - 1.0))
        .fold(f64::INFINITY, f64::min);
    assert!(corner < 0.3, "closest to the corner (1, 1): {corner} m");
    // no source failsafe: the phase goes from tracking to landed only at the path's end
    let first_landed = v
        .iter()
        .find(|x| x.position.unwrap().failsafe != 0)
        .unwrap();
    assert!(first_landed.t > 30.0, "landed at {} s", first_landed.t);
    assert!(first_landed.state.xi.z < 0.06);
    let last = v.last().unwrap();
    assert!(last.state.xi.z < 0.01 && last.control.allocation.actuators.f_l == 0.0);
}

#[test]
fn the_shipped_mission_file_flies() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../drone/missions/square.toml");
    let s = Scenario::waypoints(&path).unwrap();
    let v = samples(&s);
    assert!(
        v.last().unwrap().state.xi.norm() < 0.02,
        "lands at the take-off point"
    );
    assert!(rms(&v, 0.0) < 0.01);
}

/// The stuck-module check does not fire on a working module: the native loop's flow flights
/// (a hold and the figure-eight, whose legs roll and pitch the vehicle; seeds 1 to 3),
/// replayed through a flight core, count no frame of a stuck module.
#[test]
fn a_working_flow_module_is_never_judged_stuck() {
    use controller::flight::FlightCore;
    for seed in 1..=3 {
        for (name, duration) in [("position-hold", 30.0), ("figure-eight", 40.0)] {
            let s = realistic(name, seed, duration, PositionSource::Flow);
            let (_, events, _) = sim::realistic::record(&Params::PAPER, &s, |_| {}).unwrap();
            let cfg = sim::realistic::core_config(&Params::PAPER, &s, &s.realistic.unwrap());
            let mut core = FlightCore::new(cfg).unwrap();
            for e in &events {
                core.apply(e);
            }
            let c = core.position_counters().unwrap();
            assert!(
                c.flow_frames > 2000 && c.fixes > 1000,
                "{name} {seed}: {c:?}"
            );
            assert_eq!(c.flow_stuck, 0, "{name} {seed}: {c:?}");
        }
    }
}
