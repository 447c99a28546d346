//! Position control in lockstep SIL with the realistic vehicle profile: the flight
//! binary (the aarch64 build under qemu-aarch64 when `BICOPTER_FLIGHT` / `BICOPTER_QEMU` are
//! set, as scripts/test.sh does) flies a TOML mission with its position estimated from an
//! emulated MSP v2 optical-flow + range module on a pty, or from motion capture as MAVLink
//! ATT_POS_MOCAP over loopback UDP. Each seed is one unit (gyro turn-on bias, accelerometer
//! errors, latency, rotor drag, motor lag, AX-12A servos) and one noise realisation of the
//! flow / mocap models. Truth comes from the SIL's truth.csv.

use drone::config::{Config, PositionSource};
use sil::{flight_command, run, SilPosition, SilSummary};
mod common;
use common::*;
use std::path::{Path, PathBuf};

fn manifest() -> std::path::PathBuf {
    common::drone_dir()
}

fn mission(name: &str) -> PathBuf {
    manifest().join("missions").join(name)
}

fn sil(seed: u64, duration: f64, pos: SilPosition, mission: &Path, out: &Path) -> SilSummary {
    let mut cfg = Config::load(&manifest().join("flight.toml")).unwrap();
    cfg.position.source = pos.source;
    cfg.position.mission = Some(mission.to_path_buf());
    cfg.validate().unwrap();
    run(&realistic_lockstep(cfg, duration, seed, out, Some(pos))).unwrap()
}

/// When the vehicle armed (the mission's clock starts there).
fn armed_at(out: &Path) -> f64 {
    numbers(&out.join("flight.csv"), "mode")
        .iter()
        .find(|(_, m)| *m == 1.0)
        .expect("never armed")
        .0
}

/// Largest true horizontal distance from the take-off point over `[a, b]` (s), and the
/// altitude range there.
fn hold_figures(out: &Path, a: f64, b: f64) -> (f64, f64, f64) {
    let truth = out.join("truth.csv");
    let x = numbers(&truth, "x");
    let y = numbers(&truth, "y");
    let z = numbers(&truth, "z");
    let (x0, y0) = (x[0].1, y[0].1);
    let mut worst: f64 = 0.0;
    let (mut zlo, mut zhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for ((t, xv), ((_, yv), (_, zv))) in x.iter().zip(y.iter().zip(&z)) {
        if *t >= a && *t <= b {
            worst = worst.max((xv - x0).hypot(yv - y0));
            zlo = zlo.min(*zv);
            zhi = zhi.max(*zv);
        }
    }
    (worst, zlo, zhi)
}

/// RMS and largest distance between the true position and the logged reference
/// (flight.csv `x_d`, `y_d`) from `from` s on.
fn tracking_error(out: &Path, from: f64) -> (f64, f64) {
    let truth = out.join("truth.csv");
    let key = |t: f64| (t * 1000.0).round() as i64;
    let tx: std::collections::HashMap<i64, (f64, f64)> = numbers(&truth, "x")
        .into_iter()
        .zip(numbers(&truth, "y"))
        .map(|((t, x), (_, y))| (key(t), (x, y)))
        .collect();
    let log = out.join("flight.csv");
    let (mut sum, mut n, mut worst) = (0.0, 0usize, 0.0f64);
    for ((t, xd), (_, yd)) in numbers(&log, "x_d").into_iter().zip(numbers(&log, "y_d")) {
        if t < from || !xd.is_finite() {
            continue;
        }
        if let Some((x, y)) = tx.get(&key(t)) {
            let e2 = (x - xd).powi(2) + (y - yd).powi(2);
            sum += e2;
            n += 1;
            worst = worst.max(e2.sqrt());
        }
    }
    assert!(n > 100, "only {n} samples to compare");
    ((sum / n as f64).sqrt(), worst)
}

fn hold_20_seeds(source: PositionSource, bound: f64, name: &str) -> Vec<f64> {
    let dir = tempfile::tempdir().unwrap();
    let mut drifts = Vec::new();
    for seed in 1..=20 {
        let out = dir.path().join(format!("{name}{seed}"));
        let s = sil(
            seed,
            72.0,
            SilPosition::new(source),
            &mission("hold.toml"),
            &out,
        );
        assert_eq!(s.flight_exit, Some(0), "seed {seed}: {}", s.flight_stderr);
        assert!(
            !s.flight_stderr.contains("FAILSAFE"),
            "seed {seed}: {}",
            s.flight_stderr
        );
        assert!(
            s.flight_stderr.contains("LANDED: mission complete"),
            "seed {seed}: {}",
            s.flight_stderr
        );
        // hold: from the end of the 4 s climb for 60 s
        let t0 = armed_at(&out) + 4.0;
        let (drift, zlo, zhi) = hold_figures(&out, t0, t0 + 60.0);
        eprintln!(
            "{name} seed {seed}: hold drift {drift:.3} m, z in [{zlo:.3}, {zhi:.3}] m, tilt {:.2} deg, final z {:.3} m, wall {:.2} s",
            s.max_tilt_deg, s.final_z, s.wall_s
        );
        assert!(
            drift <= bound,
            "seed {seed}: horizontal drift {drift} m over the 60 s hold"
        );
        assert!(
            zlo > 0.55 && zhi < 0.65,
            "seed {seed}: altitude in [{zlo}, {zhi}]"
        );
        // landed at the end, motors off
        assert!(s.final_z < 0.02, "seed {seed}: final z {}", s.final_z);
        let armed = numbers(&out.join("truth.csv"), "armed");
        assert_eq!(armed.last().unwrap().1, 0.0, "seed {seed}: motors still on");
        drifts.push(drift);
    }
    drifts.sort_by(f64::total_cmp);
    eprintln!(
        "{name}: 60 s hold drift over 20 seeds: min {:.3} m, median {:.3} m, max {:.3} m",
        drifts[0], drifts[10], drifts[19]
    );
    drifts
}

/// Optical flow: take-off to 0.6 m, a 60 s hold over the take-off point, landing; 20 seeds.
/// Measured (native and the aarch64 build under qemu give the same figures: lockstep is
/// deterministic per seed): largest true horizontal distance from the take-off point over
/// the hold 0.074-0.212 m, median 0.130 m (the flow's random walk: the position is the
/// integral of a measured velocity); altitude within 9 mm of 0.6 m. Asserted: 0.3 m.
#[test]
fn flow_hold_60_s_20_seeds() {
    hold_20_seeds(PositionSource::Flow, 0.3, "flow");
}

/// Motion capture over loopback UDP (10 ms latency, 2 ms jitter, 1 % dropouts in bursts):
/// the same mission, 20 seeds. Measured: largest horizontal distance over the hold
/// 11-34 mm, median 23 mm (the largest just after the climb, from the take-off transient;
/// the estimate is within 2 mm of the truth). Asserted: 5 cm.
#[test]
fn mocap_hold_60_s_20_seeds() {
    hold_20_seeds(PositionSource::Mocap, 0.05, "mocap");
}

/// The figure-eight (2 m x 1 m, period 10 s, one period of ramp) about the take-off
/// point after a 5 s hold, flown for 4 loops, with the acceleration-compensated attitude
/// (E7) and the nominal rotor-drag feed-forward (P10b) of flight.toml. Measured RMS of the
/// true position against the reference over the loops after the ramp (seeds 1-3): flow
/// 5.0-11.3 cm (worst 16.7 cm; the flow estimate's drift), motion capture 0.6-0.7 cm (worst
/// 1.2 cm); tilt 5.1-6.2 deg. Asserted: 25 cm and 3 cm, tilt below 10 deg, no failsafe.
#[test]
fn figure_eight_tracked_with_flow_and_mocap() {
    let dir = tempfile::tempdir().unwrap();
    for (source, bound) in [(PositionSource::Flow, 0.25), (PositionSource::Mocap, 0.03)] {
        for seed in 1..=3 {
            let out = dir.path().join(format!("f8-{}-{seed}", source.name()));
            let s = sil(
                seed,
                60.0,
                SilPosition::new(source),
                &mission("figure-eight.toml"),
                &out,
            );
            assert_eq!(s.flight_exit, Some(0), "{}", s.flight_stderr);
            assert!(s.max_tilt_deg < 10.0, "tilt {}", s.max_tilt_deg);
            // the loops start 9 s after arming; the ramp takes one period
            let (rms, worst) = tracking_error(&out, armed_at(&out) + 19.0);
            eprintln!(
                "figure-eight, {} seed {seed}: RMS {rms:.3} m, worst {worst:.3} m, tilt {:.2} deg",
                source.name(),
                s.max_tilt_deg
            );
            assert!(rms <= bound, "{} seed {seed}: RMS {rms} m", source.name());
        }
    }
}

/// The flow stops at 20 s in the hold: the failsafe declares the source lost after its
/// 0.5 s timeout, descends level at 0.3 m/s and stops the motors on the ground, each step
/// logged. Measured (seed 1): lost at 20.52 s, landed at 22.44 s, tilt below 1 deg.
#[test]
fn flow_lost_mid_flight_descends_level_and_lands() {
    let dir = tempfile::tempdir().unwrap();
    for seed in [1, 2] {
        let out = dir.path().join(format!("lost{seed}"));
        let pos = SilPosition {
            cut_at: Some(20.0),
            ..SilPosition::new(PositionSource::Flow)
        };
        let s = sil(seed, 35.0, pos, &mission("hold.toml"), &out);
        // the flight program reports the failsafe in its exit code
        assert_eq!(s.flight_exit, Some(3), "{}", s.flight_stderr);
        let log = out.join("flight.csv");
        let events = column(&log, "event");
        let lost = events
            .iter()
            .find(|(_, e)| e.contains("POSITION FAILSAFE"))
            .expect("no position failsafe logged")
            .0;
        let landed = events
            .iter()
            .find(|(_, e)| e.contains("LANDED after the failsafe's descent"))
            .expect("no landing logged")
            .0;
        assert!((20.4..21.0).contains(&lost), "lost at {lost}");
        // 0.6 m at 0.3 m/s, plus settling
        assert!(
            landed > lost + 1.5 && landed < lost + 4.0,
            "landed at {landed}"
        );
        // the phase column: descent, then landed by the failsafe
        let phase = numbers(&log, "pos_phase");
        assert!(phase.iter().any(|(t, p)| *p == 2.0 && *t > lost - 0.01));
        assert_eq!(
            phase.iter().rev().find(|(_, p)| p.is_finite()).unwrap().1,
            3.0
        );
        // motors off at the landing and after; the vehicle on the ground, level throughout
        assert!(s.motors_off_at.is_some_and(|t| (t - landed).abs() < 0.1));
        let truth = out.join("truth.csv");
        let z = numbers(&truth, "z");
        let z_at = |t: f64| z.iter().find(|(tt, _)| *tt >= t).unwrap().1;
        assert!(z_at(landed) < 0.1, "z {} at the landing", z_at(landed));
        for ((t, esc), (_, f)) in numbers(&truth, "esc_l_us")
            .into_iter()
            .zip(numbers(&truth, "f_r"))
        {
            if t > landed + 0.1 {
                assert_eq!(esc, 1000.0, "ESC pulse at {t} s after the landing");
            }
            if t > landed + 1.0 {
                assert!(f < 0.05, "thrust {f} N at {t} s after the landing");
            }
        }
        let phi = numbers(&truth, "phi");
        let theta = numbers(&truth, "theta");
        for ((t, p), (_, q)) in phi.iter().zip(&theta) {
            if *t > lost && *t < landed {
                assert!(
                    p.abs().max(q.abs()).to_degrees() < 3.0,
                    "tilted at {t} s in the descent"
                );
            }
        }
        eprintln!(
            "flow lost (seed {seed}): failsafe at {lost:.2} s, landed at {landed:.2} s, final z {:.3} m",
            s.final_z
        );
    }
}

/// A pose with a NaN position in the motion-capture stream is rejected and counted; the
/// flight goes on (no failsafe, the hold unaffected).
#[test]
fn a_non_finite_mocap_pose_is_rejected_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nan");
    let pos = SilPosition {
        bad_pose_at: Some(15.0),
        ..SilPosition::new(PositionSource::Mocap)
    };
    let s = sil(4, 30.0, pos, &mission("hold.toml"), &out);
    assert_eq!(s.flight_exit, Some(0), "{}", s.flight_stderr);
    assert!(
        s.flight_stderr
            .contains("poses accepted, 1 rejected, 0 from other senders"),
        "{}",
        s.flight_stderr
    );
    assert!(
        s.flight_stderr
            .contains("motion capture: trusting 127.0.0.1:"),
        "{}",
        s.flight_stderr
    );
    let (drift, _, _) = hold_figures(&out, 8.0, 30.0);
    assert!(drift < 0.03, "drift {drift}");
}

/// Lockstep stays deterministic per seed with the flow pty and the motion-capture
/// datagrams in the clock message: the same run twice gives the same truth, byte for byte.
#[test]
fn position_lockstep_is_deterministic_per_seed() {
    let dir = tempfile::tempdir().unwrap();
    for source in [PositionSource::Flow, PositionSource::Mocap] {
        let run_once = |name: &str| {
            let out = dir.path().join(format!("{}-{name}", source.name()));
            sil(
                7,
                15.0,
                SilPosition::new(source),
                &mission("square.toml"),
                &out,
            );
            std::fs::read(out.join("truth.csv")).unwrap()
        };
        let (a, b) = (run_once("a"), run_once("b"));
        assert!(
            a.len() > 1000 && a == b,
            "{}: truth differs between two runs",
            source.name()
        );
    }
}

/// An infeasible mission is refused by the flight binary before it opens a port (the
/// ports here do not exist: the error is the mission's), with the reason; so is a bad
/// `[position]` value.
#[test]
fn an_infeasible_mission_is_refused_before_anything_moves() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "[mission]\ntakeoff_z = 0.6\n\n[[waypoint]]\nx = [20.0, 0.0, 0.6]\ntime = 2.0\n",
    )
    .unwrap();
    let cfg = dir.path().join("flight.toml");
    let run_flight = |cfg_text: &str| {
        std::fs::write(&cfg, cfg_text).unwrap();
        let cmd = flight_command(&common::native_flight());
        let out = std::process::Command::new(&cmd[0])
            .args(&cmd[1..])
            .arg("--config")
            .arg(&cfg)
            .args([
                "--imu",
                "stream:/nonexistent/imu",
                "--lidar",
                "/nonexistent/lidar",
            ])
            .args([
                "--board",
                "/nonexistent/board",
                "--flow",
                "/nonexistent/flow",
            ])
            .arg("--log")
            .arg(dir.path().join("log.csv"))
            .output()
            .unwrap();
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    let e = run_flight(&format!(
        "[position]\nsource = \"flow\"\nmission = {:?}\n",
        bad.display().to_string()
    ));
    assert!(e.contains("infeasible") && e.contains("bad.toml"), "{e}");
    assert!(!e.contains("cannot open"), "opened a port first: {e}");
    assert!(!dir.path().join("log.csv").exists());
    let e = run_flight(
        "[position]\nsource = \"flow\"\nmission = \"hold.toml\"\nmocap_latency_s = nan\n",
    );
    assert!(e.contains("[position] `mocap_latency_s`"), "{e}");
    let e = run_flight("[position]\nsource = \"flow\"\n");
    assert!(e.contains("needs a mission"), "{e}");
    // settings in range that disagree with the mission or each other, refused before any
    // port opens: a tilt failsafe at 3 deg on the figure-eight (which may tilt 25 deg)
    // would stop the motors in the air; so would landing from a metre
    let eight = common::drone_dir().join("missions/figure-eight.toml");
    for (extra, says) in [
        (
            "[failsafe]\nmax_tilt_deg = 3.0\narm_max_tilt_deg = 3.0\n",
            "[failsafe]",
        ),
        (
            "[position.failsafe]\nlanded_z = 1.0\n",
            "[position.failsafe]",
        ),
    ] {
        let e = run_flight(&format!(
            "[position]\nsource = \"flow\"\nmission = {:?}\n\n{extra}",
            eight.display().to_string()
        ));
        let field = extra.lines().nth(1).unwrap().split(' ').next().unwrap();
        assert!(e.contains(says) && e.contains(field), "{extra}: {e}");
        assert!(!e.contains("cannot open"), "opened a port first: {e}");
        assert!(!dir.path().join("log.csv").exists());
    }
}

/// The flight program's summary number before `what` (e.g. "from other senders").
fn summary_count(stderr: &str, what: &str) -> u64 {
    let at = stderr
        .find(what)
        .unwrap_or_else(|| panic!("no `{what}` in {stderr}"));
    stderr[..at]
        .split_whitespace()
        .last()
        .and_then(|n| n.trim_end_matches(',').parse().ok())
        .unwrap_or_else(|| panic!("no count before `{what}` in {stderr}"))
}

/// Attacks through a relay between the SIL and the flight program, which replaces each
/// datagram or frame one for one from 12 s on, in the hold: the vehicle is neither steered
/// nor left to drift in silence. A second motion-capture sender ramping the pose away is
/// rejected as foreign and the real stream's loss lands the vehicle where it was; one
/// datagram stamped `u64::MAX` does not shut the real stream out; a flow range of 1 mm, and a
/// flow module stuck at zero motion, are refused and counted and the source's failsafe lands
/// the vehicle.
#[test]
fn attacks_on_the_position_link_neither_steer_nor_drift_the_vehicle() {
    use sil::Attack;
    let dir = tempfile::tempdir().unwrap();
    for (name, source, attack) in [
        ("spoof", PositionSource::Mocap, Attack::MocapSpoof(0.5)),
        ("future", PositionSource::Mocap, Attack::MocapFarFuture),
        ("range", PositionSource::Flow, Attack::FlowRangeMm(1)),
        ("stuck", PositionSource::Flow, Attack::FlowStuck),
    ] {
        let out = dir.path().join(name);
        let pos = SilPosition {
            attack: Some((12.0, attack)),
            ..SilPosition::new(source)
        };
        let file = if attack == Attack::FlowStuck {
            // its legs roll and pitch the vehicle: what judges the module against the gyro
            "square.toml"
        } else {
            "hold.toml"
        };
        let s = sil(5, 30.0, pos, &mission(file), &out);
        let err = &s.flight_stderr;
        let (drift, _, _) = hold_figures(&out, 8.0, 30.0);
        eprintln!("{name}: exit {:?}, drift {drift:.3} m", s.flight_exit);
        for l in err
            .lines()
            .filter(|l| l.contains("STUCK") || l.contains("FAILSAFE"))
        {
            eprintln!("  {l}");
        }
        match attack {
            Attack::MocapFarFuture => {
                assert_eq!(s.flight_exit, Some(0), "{err}");
                assert!(drift < 0.05, "{name}: drift {drift}");
            }
            _ => {
                // the source's failsafe: a level descent and a landing, exit code 3
                assert_eq!(s.flight_exit, Some(3), "{name}: {err}");
                assert!(err.contains("POSITION FAILSAFE"), "{name}: {err}");
                assert!(s.final_z < 0.1, "{name}: final z {}", s.final_z);
                // the hold's own drift and the descent's (level, without position
                // control): 0.19 m and 0.32 m for seed 5; steered by the ramp it would be
                // 9 m, left to the 1 mm range 4.1 m (before)
                if attack != Attack::FlowStuck {
                    assert!(drift < 0.5, "{name}: drift {drift}");
                }
            }
        }
        match attack {
            Attack::MocapSpoof(_) => assert!(summary_count(err, "from other senders") > 100),
            Attack::FlowRangeMm(_) => {
                assert!(summary_count(err, "ranges the lidar contradicts") > 100)
            }
            Attack::FlowStuck => {
                assert!(summary_count(err, "frames of a stuck module") > 0, "{err}");
                assert!(err.contains("FLOW MODULE STUCK"), "{err}");
            }
            Attack::MocapFarFuture => {}
        }
    }
}
