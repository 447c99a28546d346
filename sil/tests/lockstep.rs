//! Lockstep SIL with the realistic vehicle profile: the flight binary (the aarch64 build
//! under qemu-aarch64 when `BICOPTER_FLIGHT` / `BICOPTER_QEMU` are set, as scripts/test.sh
//! does) advances on the simulator's clock. Each seed is one unit: LSM9DS1 gyro turn-on bias
//! up to 30 dps, accelerometer offset and scale error, latency and jitter, rotor drag, motor
//! lag, AX-12A servos.

use drone::config::Config;
use sil::{run, SilFaults, SilRun, SilSummary};
mod common;
use common::*;
use std::path::Path;

fn sil(
    seed: u64,
    duration: f64,
    calibrate: bool,
    faults: SilFaults,
    bias: Option<[f64; 3]>,
    out: &Path,
) -> SilSummary {
    let path = common::drone_dir().join("flight.toml");
    let mut cfg = Config::load(&path).unwrap();
    cfg.calibration.enabled = calibrate;
    let r = SilRun {
        faults,
        gyro_bias: bias,
        ..realistic_lockstep(cfg, duration, seed, out, None)
    };
    run(&r).unwrap()
}

/// Take-off to 0.6 m and a 30 s hover, 20 units. Measured here: altitude within 5 mm of
/// 0.6 m from 10 s on, tilt 0.40-1.28 deg, XY drift 1.7-9.6 m over 40 s, median 7.0 m
/// (position is not controlled).
/// Asserted: no failsafe, tilt below 3 deg, altitude within 5 cm after settling.
#[test]
fn realistic_hover_20_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let mut drifts = Vec::new();
    for seed in 1..=20 {
        let out = dir.path().join(format!("seed{seed}"));
        let s = sil(seed, 40.0, true, SilFaults::default(), None, &out);
        assert_eq!(s.flight_exit, Some(0), "seed {seed}: {}", s.flight_stderr);
        assert!(
            !s.flight_stderr.contains("FAILSAFE"),
            "seed {seed}: {}",
            s.flight_stderr
        );
        assert!(
            s.flight_stderr.contains("calibrated: gyro bias"),
            "seed {seed}"
        );
        // at the supported rates no tick brings more readings than the core's inbox holds
        assert!(
            s.flight_stderr.contains("; 0 readings dropped"),
            "seed {seed}: {}",
            s.flight_stderr
        );
        assert!(
            s.max_tilt_deg < 3.0,
            "seed {seed}: tilt {} deg",
            s.max_tilt_deg
        );
        let z = numbers(&out.join("truth.csv"), "z");
        let worst = z
            .iter()
            .filter(|(t, _)| *t >= 10.0)
            .map(|(_, v)| (v - 0.6).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 0.05,
            "seed {seed}: altitude off by {worst} m after settling"
        );
        // the calibrated bias is the unit's true bias
        let b = numbers(&out.join("flight.csv"), "b_hat_x");
        let b_end = b.iter().rev().find(|(_, v)| v.is_finite()).unwrap().1;
        assert!(
            (b_end - s.gyro_bias[0]).abs() < 0.01,
            "seed {seed}: bias {b_end} vs {}",
            s.gyro_bias[0]
        );
        eprintln!(
            "seed {seed}: tilt {:.2} deg, worst altitude error {:.3} m, XY drift {:.2} m, wall {:.2} s",
            s.max_tilt_deg, worst, s.xy_drift, s.wall_s
        );
        drifts.push(s.xy_drift);
    }
    drifts.sort_by(f64::total_cmp);
    eprintln!(
        "XY drift over 20 seeds: min {:.2} m, median {:.2} m, max {:.2} m",
        drifts[0], drifts[10], drifts[19]
    );
}

/// The same unit without the pre-arm calibration: the turn-on gyro bias goes into the
/// attitude, the vehicle tilts until the accelerometer's correction balances it. Measured
/// (seed 3, bias (3.9, -8.5, 7.8) dps): 17.8 deg of tilt, 83 m of drift in 35 s.
#[test]
fn without_calibration_the_gyro_bias_tilts_the_vehicle() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nocal");
    let s = sil(3, 35.0, false, SilFaults::default(), None, &out);
    assert!(s.max_tilt_deg > 5.0, "tilt only {} deg", s.max_tilt_deg);
    let phi = numbers(&out.join("truth.csv"), "phi");
    let theta = numbers(&out.join("truth.csv"), "theta");
    let first = phi
        .iter()
        .zip(&theta)
        .find(|((_, p), (_, q))| p.abs().max(q.abs()).to_degrees() > 5.0)
        .map(|((t, _), _)| *t)
        .unwrap();
    eprintln!(
        "no calibration: tilt {:.1} deg, beyond 5 deg at t = {first:.2} s, XY drift {:.1} m",
        s.max_tilt_deg, s.xy_drift
    );
    // and with it, the same unit stays level
    let out = dir.path().join("cal");
    let c = sil(3, 35.0, true, SilFaults::default(), None, &out);
    assert!(c.max_tilt_deg < 3.0 && c.xy_drift < s.xy_drift);
}

/// Rocked on the ground during the first windows: calibration refused (moved), the board
/// shows the refusal (code 2), and the pilot, who switches on once the board shows ready,
/// arms only after the vehicle has been still for a window.
#[test]
fn moved_during_calibration_refuses_to_arm_until_still() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rock");
    let faults = SilFaults {
        rock: Some((0.0, 5.0)),
        ..Default::default()
    };
    let s = sil(5, 12.0, true, faults, None, &out);
    assert_eq!(s.flight_exit, Some(0), "{}", s.flight_stderr);
    let log = out.join("flight.csv");
    let events = column(&log, "event");
    let refused = events
        .iter()
        .find(|(_, e)| e.contains("calibration refused: moved during calibration"))
        .expect("no refusal logged");
    assert!(refused.0 <= 5.1);
    let prearm = column(&log, "prearm");
    assert!(
        prearm.iter().any(|(_, c)| c == "2"),
        "prearm code 2 never reported"
    );
    let mode = numbers(&log, "mode");
    let armed_at = mode.iter().find(|(_, m)| *m == 1.0).expect("never armed").0;
    assert!(armed_at > 5.0, "armed at {armed_at} s while being moved");
}

/// A gyro bias of 45 dps, beyond the LSM9DS1's 30 dps: arming is refused for the whole run.
#[test]
fn gyro_bias_outside_the_datasheet_range_refuses_to_arm() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bias");
    let b = 45f64.to_radians();
    let s = sil(
        6,
        8.0,
        true,
        SilFaults::default(),
        Some([b, 0.0, 0.0]),
        &out,
    );
    assert_eq!(s.flight_exit, Some(0), "{}", s.flight_stderr);
    let log = out.join("flight.csv");
    let events = column(&log, "event");
    assert!(events
        .iter()
        .any(|(_, e)| e.contains("gyro bias 45.0 dps outside the datasheet range")));
    assert!(column(&log, "prearm").iter().any(|(_, c)| c == "3"));
    assert!(
        numbers(&log, "mode").iter().all(|(_, m)| *m != 1.0),
        "armed with a 45 dps bias"
    );
    assert!(s.final_z.abs() < 1e-9);
}

/// Lockstep is deterministic per seed: the same run twice gives the same truth, byte for byte.
#[test]
fn lockstep_is_deterministic_per_seed() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    sil(9, 10.0, true, SilFaults::default(), None, &a);
    sil(9, 10.0, true, SilFaults::default(), None, &b);
    let ta = std::fs::read(a.join("truth.csv")).unwrap();
    let tb = std::fs::read(b.join("truth.csv")).unwrap();
    assert!(
        ta.len() > 1000 && ta == tb,
        "truth differs between two runs of seed 9"
    );
}

/// Lockstep follows the configured control rate and ends on a tick whatever the duration.
#[test]
fn lockstep_at_100_hz_with_a_duration_off_the_tick_grid() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r100");
    let path = common::drone_dir().join("flight.toml");
    let mut cfg = Config::load(&path).unwrap();
    cfg.vehicle.control_rate_hz = 100.0;
    let s = run(&realistic_lockstep(cfg, 6.013, 2, &out, None)).unwrap();
    assert_eq!(s.flight_exit, Some(0), "{}", s.flight_stderr);
    assert!(
        s.wall_s < 8.0,
        "the flight program did not stop on its own: {} s",
        s.wall_s
    );
    let t = numbers(&out.join("flight.csv"), "t");
    let dt = t[2].0 - t[1].0;
    assert!((dt - 0.01).abs() < 1e-9, "tick {dt} s");
    assert!(s.final_z > 0.3, "did not fly: z {}", s.final_z);
}

/// The SIL's vehicle is the native realistic loop's (`vehicle::assembly`): the same seed
/// draws the same unit and the same streams, though the two fly different code around it
/// (the flight binary over its wires; the core in process). Bit for bit at every shared
/// instant:
/// - the true gyro bias (the IMU stream's random walk, drawn sample by sample whatever the
///   motion);
/// - on the ground, where both rest at z = 0, the lidar reading the flight code holds at
///   each tick (the links' noise and jitter stream, whole centimetres).
#[test]
fn the_sil_flies_the_native_loops_unit_sample_for_sample() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("unit");
    let seed = 9;
    sil(seed, 6.0, true, SilFaults::default(), None, &out);
    let mut scenario = sim::Scenario::preset("hover-drift")
        .unwrap()
        .on_realistic(sim::RealisticSetup::new(seed), true);
    scenario.duration = 2.0;
    let ms = |t: f64| (t * 1e3).round() as i64;
    let mut bias = std::collections::BTreeMap::new();
    let (_, events, ticks) =
        sim::realistic::record(&controller::params::Params::PAPER, &scenario, |s| {
            let b = s.estimate.unwrap().gyro_bias;
            bias.insert(ms(s.t), [b.x, b.y, b.z]);
        })
        .unwrap();
    let tick_times = events.iter().filter_map(|e| match e {
        controller::flight::Event::Tick(t) => Some(*t),
        _ => None,
    });
    let on_ground: std::collections::BTreeMap<i64, f64> = tick_times
        .zip(&ticks)
        .filter(|(_, k)| k.mode == controller::flight::Mode::Disarmed)
        .map(|(t, k)| (ms(t), k.lidar_h))
        .collect();
    let truth = out.join("truth.csv");
    let columns: Vec<_> = ["bias_x", "bias_y", "bias_z"]
        .iter()
        .map(|c| numbers(&truth, c))
        .collect();
    let mut shared = 0;
    for (k, &(t, x)) in columns[0].iter().enumerate() {
        if let Some(b) = bias.get(&ms(t)) {
            assert_eq!(
                [x, columns[1][k].1, columns[2][k].1],
                *b,
                "true gyro bias at {t} s"
            );
            shared += 1;
        }
    }
    assert!(shared > 200, "{shared} instants shared");
    let flight = out.join("flight.csv");
    let mode = numbers(&flight, "mode");
    let mut compared = 0;
    for (k, (t, h)) in numbers(&flight, "lidar_h").into_iter().enumerate() {
        if let (0.0, Some(&native)) = (mode[k].1, on_ground.get(&ms(t))) {
            assert_eq!(h, native, "lidar reading held at {t} s");
            compared += 1;
        }
    }
    assert!(compared > 50, "{compared} ground ticks compared");
}

/// The SIL's truth is the native realistic loop's, to rounding: the same seed flies the
/// same trajectory through the flight binary over its wires (lockstep, arming itself as
/// the native loop does) and through the core in process. What lies between the two is the
/// same code: the core dates what arrived at the tick that takes it (as the flight binary
/// reads its ports), the vehicle passes every command through the board's ESC pulses and
/// servo units (the SIL's board does it from the wire's frames), and the IMU's readings
/// are f32 in both (the stream carries them so). The one transport delay, the servo bus,
/// is the vehicle's in both. Compared at every tick both logged: position, velocity and
/// attitude through the take-off and the hover.
#[test]
fn the_sil_flies_the_native_loops_truth_to_rounding() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("truth");
    std::fs::create_dir_all(&out).unwrap();
    let seed = 5;
    let cfg = Config::load(&common::drone_dir().join("flight.toml")).unwrap();
    // the native loop's hover on the same unit, level on the ground as the SIL starts
    let mut scenario = sim::Scenario::preset("hover-drift")
        .unwrap()
        .on_realistic(sim::RealisticSetup::new(seed), true);
    scenario.initial = Default::default();
    scenario.duration = 8.0;
    let params = controller::params::Params::PAPER;
    let native_core = sim::realistic::core_config(&params, &scenario, &scenario.realistic.unwrap());
    assert_eq!(
        drone::flight::checked_core_config(&cfg, None).unwrap(),
        native_core,
        "the flight configuration must be the native loop's settings"
    );
    let mut native = std::collections::BTreeMap::new();
    let mut t_arm = None;
    sim::run(&params, &scenario, |s| {
        native.insert(ms(s.t), s.state);
        if t_arm.is_none() && s.control.allocation.actuators.f_l > 0.0 {
            t_arm = Some(s.t);
        }
    })
    .unwrap();
    let t_arm = t_arm.expect("the native loop flew");
    let r = SilRun {
        arm_at: 0.0,
        auto_arm: true,
        ..realistic_lockstep(cfg, t_arm + 8.0, seed, &out, None)
    };
    let s = run(&r).unwrap();
    assert_eq!(s.flight_exit, Some(0), "{}", s.flight_stderr);
    let (compared, flying) = same_truth(&out.join("truth.csv"), &native, f64::INFINITY);
    assert!(
        compared > 300 && flying > 200,
        "{compared} ticks compared, {flying} flying"
    );
}

/// The optical-flow module's frames cross an MSP v2 pty and are decoded by the flight
/// binary's parser; the native loop hands the same raw counts in.
#[test]
fn the_sil_flies_the_native_loops_flow_mission_truth_to_rounding() {
    mission_truth(drone::config::PositionSource::Flow, Default::default());
}

/// The same in a 4 m/s wind with light Dryden turbulence (`--wind 4,60 --turbulence
/// light`): both hosts fly one wind field, drawn from the run's seed by the one vehicle
/// assembly.
#[test]
fn the_sil_flies_the_native_loops_mission_in_a_gusty_wind_truth_to_rounding() {
    let wind = vehicle::wind::WindConfig::parse("4,60", "light").unwrap();
    mission_truth(drone::config::PositionSource::Mocap, wind);
}

/// The motion capture's poses cross loopback UDP as MAVLink ATT_POS_MOCAP datagrams and
/// pass the flight binary's trust rule; the native loop hands the same f32 positions in.
/// (It matched once the motion-capture model kept its clock in whole microseconds: a
/// capture due exactly at a step fell on either side of it, the native loop's clock being
/// a sum of steps and the SIL's `k h`.)
#[test]
fn the_sil_flies_the_native_loops_mocap_mission_truth_to_rounding() {
    mission_truth(drone::config::PositionSource::Mocap, Default::default());
}

/// The same mission file, unit and seed flown with a position source by the flight binary
/// over its wires (lockstep, auto-armed as the native loop arms) and by the native
/// realistic loop (`bicopter-sim waypoints FILE --profile realistic`): the truth
/// trajectories agree to rounding through the take-off, the square and the landing, until
/// the landing stops the motors (measured: bit for bit).
fn mission_truth(source: drone::config::PositionSource, wind: vehicle::wind::WindConfig) {
    use sim::{PositionSource as SimSource, RealisticSetup, Scenario};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mission-truth");
    std::fs::create_dir_all(&out).unwrap();
    let seed = 3;
    let mission = common::drone_dir().join("missions/square.toml");
    let mut r = RealisticSetup::new(seed);
    r.position.source = match source {
        drone::config::PositionSource::Mocap => SimSource::Mocap,
        _ => SimSource::Flow,
    };
    r.wind = wind;
    let scenario = Scenario::waypoints(&mission).unwrap().on_realistic(r, true);
    let params = controller::params::Params::PAPER;
    let native_core = sim::realistic::core_config(&params, &scenario, &r);
    let mut cfg = Config::load(&common::drone_dir().join("flight.toml")).unwrap();
    cfg.position.source = source;
    cfg.position.mission = Some(mission.clone());
    cfg.validate().unwrap();
    let flight_mission = drone::mission::load(&mission, params.g, &cfg.position.gains).unwrap();
    assert_eq!(
        drone::flight::checked_core_config(&cfg, Some(flight_mission)).unwrap(),
        native_core,
        "the flight configuration must be the native loop's settings"
    );
    let mut native = std::collections::BTreeMap::new();
    let (mut t_arm, mut t_landed) = (None, None);
    sim::run(&params, &scenario, |s| {
        native.insert(ms(s.t), s.state);
        if t_arm.is_none() && s.control.allocation.actuators.f_l > 0.0 {
            t_arm = Some(s.t);
        }
        if t_landed.is_none() && s.position.is_some_and(|p| p.failsafe != 0) {
            t_landed = Some(s.t);
        }
    })
    .unwrap();
    let t_arm = t_arm.expect("the native loop flew");
    // the comparison ends where the mission's landing stops the motors: then the flight
    // binary ends its flight, and the SIL's board, not the core, holds the actuators
    let t_landed = t_landed.expect("the mission landed");
    let mut pos = sil::SilPosition::new(source);
    pos.flow = r.position.flow;
    pos.mocap = r.position.mocap;
    let run_cfg = sil::SilRun {
        arm_at: 0.0,
        auto_arm: true,
        wind,
        // the whole mission: take-off, the square, the landing
        ..realistic_lockstep(cfg, t_arm + 37.0, seed, &out, Some(pos))
    };
    let s = run(&run_cfg).unwrap();
    assert_eq!(s.flight_exit, Some(0), "{}", s.flight_stderr);
    let (compared, flying) = same_truth(&out.join("truth.csv"), &native, t_landed);
    assert!(
        compared > 1800 && flying > 1400,
        "{compared} ticks compared, {flying} flying"
    );
}

/// A simulation time as the key of a tick (ms).
fn ms(t: f64) -> i64 {
    (t * 1e3).round() as i64
}

/// Compares the SIL's `truth.csv` with the native loop's states (by [`ms`]) up to `until`
/// (s): position, vertical velocity and attitude within 1e-9 at every tick both have;
/// returns the ticks compared and those flying (above 0.3 m), and prints the largest
/// difference.
fn same_truth(
    truth: &Path,
    native: &std::collections::BTreeMap<i64, vehicle::dynamics::RigidBodyState>,
    until: f64,
) -> (usize, usize) {
    let cols: Vec<Vec<(f64, f64)>> = ["x", "y", "z", "v_z", "phi", "theta", "psi"]
        .iter()
        .map(|c| numbers(truth, c))
        .collect();
    let (mut compared, mut flying, mut worst) = (0, 0, 0.0f64);
    for (k, &(t, x)) in cols[0].iter().enumerate() {
        let Some(st) = native.get(&ms(t)).filter(|_| t <= until) else {
            continue;
        };
        let e = controller::so3::Euler::from_rotation(&st.r);
        let want = [st.xi.x, st.xi.y, st.xi.z, st.v.z, e.phi, e.theta, e.psi];
        let got = std::iter::once(x).chain(cols[1..].iter().map(|c| c[k].1));
        for (i, (g, w)) in got.zip(want).enumerate() {
            let d = (g - w).abs();
            worst = worst.max(d);
            assert!(d <= 1e-9, "column {i} at {t} s: SIL {g}, native {w}");
        }
        compared += 1;
        flying += (st.xi.z > 0.3) as usize;
    }
    println!("{compared} ticks ({flying} flying): largest difference {worst:e}");
    (compared, flying)
}
