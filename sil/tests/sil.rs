//! Software-in-the-loop runs of `bicopter-flight`: by default the native build, and with
//! `BICOPTER_FLIGHT` / `BICOPTER_QEMU` set (as scripts/test.sh does) the aarch64 build under
//! qemu-aarch64. The paper's experiments (section 6.2.4: take-off to 0.6 m and to 0.4 m
//! holding R_d = I) and the failsafes (IMU, lidar, heartbeat, invalid lidar).

use drone::config::Config;
use sil::{flight_command, run, SilFaults, SilRun, SilSummary};
mod common;
use common::*;
use std::path::{Path, PathBuf};

fn config(z_d: f64) -> (Config, PathBuf) {
    let path = common::drone_dir().join("flight.toml");
    let mut c = Config::load(&path).unwrap();
    c.mission.z_d = z_d;
    (c, path)
}

fn sil(z_d: f64, duration: f64, faults: SilFaults, out: &Path) -> SilSummary {
    sil_run(z_d, duration, faults, out, false)
}

fn sil_run(z_d: f64, duration: f64, faults: SilFaults, out: &Path, lockstep: bool) -> SilSummary {
    let (cfg, _) = config(z_d);
    let cfg_path = out.join("config.toml");
    std::fs::create_dir_all(out).unwrap();
    std::fs::write(&cfg_path, toml::to_string(&cfg).unwrap()).unwrap();
    let r = SilRun {
        config: cfg,
        duration,
        arm_at: 1.2,
        auto_arm: false,
        faults,
        noise: vehicle::sensors::SensorNoise {
            gyro_bias: [0.0; 3],
            ..Default::default()
        },
        profile: None,
        wind: Default::default(),
        gyro_bias: None,
        lockstep,
        seed: 3,
        out: out.to_path_buf(),
        flight: flight_command(&common::native_flight()),
        config_path: Some(cfg_path),
        position: None,
    };
    run(&r).unwrap()
}

/// Real time (the Pi's clock). The pilot's switch is on from 1.2 s; the vehicle arms when
/// the 2 s pre-arm calibration is accepted (2.0 s). Measured (native and under
/// qemu-aarch64): the altitude settles to within 1 cm of z_d from 6 s after arming, roll and
/// pitch stay below 0.5 deg, XY drifts 0.5-2 m. Asserted: 3 cm, 2 deg, more than 0.2 m of drift.
fn takeoff(z_d: f64, name: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(name);
    let s = sil(z_d, 13.0, SilFaults::default(), &out);
    assert_eq!(s.flight_exit, Some(0), "{}", s.flight_stderr);
    // truth.csv reads back into its serde struct, every row, at 100 Hz
    let rows: Vec<sil::TruthRow> = csv::Reader::from_path(out.join("truth.csv"))
        .unwrap()
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap();
    assert!(rows.len() > 1200, "{} truth rows", rows.len());
    assert!(rows
        .windows(2)
        .all(|w| (w[1].t - w[0].t - 0.01).abs() < 1e-9));
    let z = column(&out.join("truth.csv"), "z");
    let settled: Vec<f64> = z
        .iter()
        .filter(|(t, _)| *t >= 8.0)
        .map(|(_, v)| v.parse::<f64>().unwrap())
        .collect();
    let worst = settled.iter().map(|v| (v - z_d).abs()).fold(0.0, f64::max);
    eprintln!(
        "{name}: altitude within {worst:.4} m from 8 s, tilt {:.2} deg, XY drift {:.2} m",
        s.max_tilt_deg, s.xy_drift
    );
    assert!(worst < 0.03, "altitude off by {worst} m after settling");
    assert!(s.max_tilt_deg < 2.0, "tilt {}", s.max_tilt_deg);
    assert!(
        s.xy_drift > 0.2,
        "no XY drift ({} m): position is not controlled, it should drift",
        s.xy_drift
    );
    // disarmed until the pilot's switch, armed after
    let mode = column(&out.join("flight.csv"), "mode");
    assert_eq!(mode.first().unwrap().1, "0");
    assert!(mode.iter().any(|(_, m)| m == "1"));
}

#[test]
fn case_1_takeoff_to_0_6_m_holding_level() {
    takeoff(0.6, "case1");
}

#[test]
fn case_2_takeoff_to_0_4_m_holding_level() {
    takeoff(0.4, "case2");
}

/// `period`: how often the faulted stream sends (s). Staleness counts from the last message
/// received, which left up to one period before the fault's onset.
fn failsafe(faults: SilFaults, cause: &str, code: &str, name: &str, period: f64) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(name);
    let s = sil(0.6, 8.0, faults, &out);
    assert_eq!(s.flight_exit, Some(3), "{}", s.flight_stderr);
    assert!(
        s.flight_stderr.contains(&format!("FAILSAFE: {cause}")),
        "{}",
        s.flight_stderr
    );
    // stale for more than 100 ms after the last message received (sent up to one period
    // before the fault), detected at the next 20 ms tick, then one frame to the board
    let latency = s.motors_off_at.expect("motors commanded off") - s.fault_at.unwrap();
    eprintln!("{name}: motors off {:.0} ms after the fault", latency * 1e3);
    assert!(
        (0.1 - period - 0.005..0.16).contains(&latency),
        "motors off {latency} s after the fault"
    );
    // the flight log says why
    let events = column(&out.join("flight.csv"), "event");
    assert!(
        events.iter().any(|(_, e)| e.contains(cause)),
        "no event naming {cause}"
    );
    let causes = column(&out.join("flight.csv"), "cause");
    assert!(causes.iter().any(|(_, c)| c == code));
    // and the motors stay stopped afterwards
    let esc = column(&out.join("truth.csv"), "esc_l_us");
    let after: Vec<&String> = esc
        .iter()
        .filter(|(t, _)| *t > s.motors_off_at.unwrap() + 0.05)
        .map(|(_, v)| v)
        .collect();
    assert!(
        !after.is_empty() && after.iter().all(|v| *v == "1000"),
        "ESC not at stop after the failsafe"
    );
}

#[test]
fn imu_stream_stopped_triggers_the_imu_failsafe() {
    failsafe(
        SilFaults {
            imu_stop_at: Some(6.0),
            ..Default::default()
        },
        "IMU stale",
        "1",
        "imu",
        0.005,
    );
}

#[test]
fn lidar_stopped_triggers_the_lidar_failsafe() {
    failsafe(
        SilFaults {
            lidar_stop_at: Some(6.0),
            ..Default::default()
        },
        "lidar stale",
        "2",
        "lidar",
        0.01,
    );
}

#[test]
fn board_heartbeat_lost_triggers_its_failsafe() {
    failsafe(
        SilFaults {
            heartbeat_stop_at: Some(6.0),
            ..Default::default()
        },
        "board heartbeat lost",
        "3",
        "heartbeat",
        0.02,
    );
}

#[test]
fn lidar_returning_only_invalid_readings_triggers_the_lidar_failsafe() {
    failsafe(
        SilFaults {
            lidar_invalid_at: Some(6.0),
            ..Default::default()
        },
        "lidar stale",
        "2",
        "invalid",
        0.01,
    );
}

/// `bicopter-sil` fails when the flight program does: one that outlives the run, ignores the
/// stop signal and exits 5, and one killed by a signal at start. (Before: exit 0.)
#[test]
fn the_sil_fails_when_the_flight_program_fails_or_is_killed() {
    let dir = tempfile::tempdir().unwrap();
    for (name, script, says) in [
        (
            "late",
            "trap '' INT; sleep 3; exit 5",
            "did not exit cleanly (Some(5))",
        ),
        ("killed", "kill -9 $$", "exited early"),
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_bicopter-sil"))
            .args(["--duration", "1", "--out"])
            .arg(dir.path().join(name))
            .args(["--", "/bin/sh", "-c", script])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains(says), "{name}: {err}");
        // the truth logged so far is kept: its header, and for the late failure every row
        let mut r = csv::Reader::from_path(dir.path().join(name).join("truth.csv")).unwrap();
        let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header, sil::truth_header());
        // the columns and their order, as plot_sil.py and earlier logs have them
        assert_eq!(
            header.join(","),
            "t,x,y,z,v_z,phi,theta,psi,f_l,f_r,beta_l,beta_r,esc_l_us,esc_r_us,armed,bias_x,bias_y,bias_z"
        );
        let rows: Vec<sil::TruthRow> = r.deserialize().collect::<Result<_, _>>().unwrap();
        if name == "late" {
            assert!(rows.len() >= 100, "{} rows", rows.len());
        }
    }
}

/// The flight program killed in the air (SIGKILL, as a crash ends it), in lockstep: the
/// board core, which the SIL runs in place of a board, stops the motors by itself 100 ms
/// after the last command it received, and keeps them stopped; the truth log shows it.
#[test]
fn the_board_core_stops_the_motors_100_ms_after_a_flight_program_killed_in_the_air() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("killed");
    let kill_at = 6.01;
    let faults = SilFaults {
        kill_flight_at: Some(kill_at),
        ..SilFaults::default()
    };
    let s = sil_run(0.6, 9.0, faults, &out, true);
    // killed: no exit code; its last command came at the tick before the kill
    assert_eq!(s.flight_exit, None, "{}", s.flight_stderr);
    let last = s.last_command_at.expect("commands before the kill");
    assert!(
        (kill_at - 0.02..kill_at).contains(&last),
        "last command {last}"
    );
    let off = s.motors_off_at.expect("the board stopped the motors");
    eprintln!(
        "killed at {kill_at} s: last command {last:.3} s, motors stopped {:.0} ms after it",
        (off - last) * 1e3
    );
    assert!(
        (0.1 - 1e-9..=0.1 + 0.005).contains(&(off - last)),
        "stopped {} s after the last command",
        off - last
    );
    assert_eq!(s.board_motors, sil::Motors::TimedOut);
    // the truth log: in the air at the kill, the pulses running until 100 ms after the last
    // command, the stop pulse from then on, and the thrust gone (30 ms motor lag)
    let truth = out.join("truth.csv");
    let z = numbers(&truth, "z");
    let z_kill = z.iter().find(|(t, _)| *t >= kill_at).unwrap().1;
    assert!(z_kill > 0.5, "z {z_kill} m at the kill");
    let esc = numbers(&truth, "esc_l_us");
    let armed = numbers(&truth, "armed");
    let f = numbers(&truth, "f_l");
    for ((t, e), ((_, a), (_, f))) in esc.iter().zip(armed.iter().zip(f.iter())) {
        if *t > 3.0 && *t < last + 0.1 - 1e-9 {
            assert!(*e > 1100.0 && *a == 1.0, "{t}: ESC {e} us, armed {a}");
        }
        if *t >= last + 0.1 - 1e-9 {
            assert!(*e == 1000.0 && *a == 0.0, "{t}: ESC {e} us, armed {a}");
        }
        if *t >= last + 0.4 {
            assert!(*f < 0.05, "{t}: thrust {f} N after the stop");
        }
    }
    assert!(esc.last().unwrap().0 > 8.9, "the truth log runs to the end");
}
