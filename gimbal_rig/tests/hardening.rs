//! Regression tests of the hardening pass: one per defect class. Each of them failed (or,
//! for the unbounded loops, never returned) on the code before it.
//!
//! | class | test |
//! |---|---|
//! | panics on data (NaN `freq_hz`) | `a_nan_frequency_is_an_error_naming_the_column_not_a_panic` |
//! | exit 0 with garbage gains | `tune_refuses_logs_and_ranges_that_cannot_score_and_writes_nothing` |
//! | "RMS 0.000 deg" without samples | `a_run_shorter_than_the_warm_up_says_it_has_no_rms` |
//! | faults that do nothing | `fault_specs_that_would_do_nothing_are_rejected` |
//! | actuators before outputs | `an_output_that_cannot_be_created_moves_no_servo`, `a_start_up_failure_after_torque_on_switches_torque_off` |
//! | outputs before validation | `a_failed_report_leaves_no_folder_and_a_replay_error_is_an_error` |
//! | unbounded allocation | `a_huge_grid_is_refused_with_its_range` |
//! | validation gaps | `every_numeric_setting_and_flag_is_checked_with_its_range` |
//! | logs from another logger | `columns_in_any_order_extra_columns_and_no_settings_tune_the_same` |
//! | errors only as text (anyhow in the library) | `errors_are_typed_and_each_message_is_whole` |
//! | unbounded tick loop | `svg::tests` (unit) and `a_report_of_a_late_single_sample_segment_completes` |

use gimbal_rig::backend::{open_rig, BackendOptions, Rig};
use gimbal_rig::gimbal::Gimbal;
use gimbal_rig::log::{self, RunSettings};
use gimbal_rig::runner;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gimbal_rig"))
}

fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{cmd:?} failed: {err}");
    err
}

/// Runs and expects failure with a message (not a panic: exit code 1, not 101).
fn run_err(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(1), "{cmd:?}: {err}");
    assert!(!err.contains("panicked"), "{cmd:?}: {err}");
    err
}

/// A 12 s, two-frequency log from the simulated rig (simulated time).
fn good_log(dir: &Path) -> PathBuf {
    let p = dir.join("good.csv");
    run_ok(
        bin()
            .args(["run", "--fast", "--duration", "6", "--freq", "1,2", "--out"])
            .arg(&p),
    );
    p
}

fn lines(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

/// Writes a copy of `good` with `mutate` applied to its data rows (as fields); the settings
/// comment and header are kept.
fn mutated(
    dir: &Path,
    good: &Path,
    name: &str,
    mutate: impl Fn(usize, &mut Vec<String>),
) -> PathBuf {
    let mut out = Vec::new();
    let mut k = 0;
    for l in lines(good) {
        if l.starts_with('#') || l.starts_with("t,") {
            out.push(l);
            continue;
        }
        let mut f: Vec<String> = l.split(',').map(String::from).collect();
        mutate(k, &mut f);
        k += 1;
        out.push(f.join(","));
    }
    let p = dir.join(name);
    std::fs::write(&p, out.join("\n") + "\n").unwrap();
    p
}

#[test]
fn a_nan_frequency_is_an_error_naming_the_column_not_a_panic() {
    let d = tempfile::tempdir().unwrap();
    let good = good_log(d.path());
    let bad = mutated(d.path(), &good, "nanf.csv", |k, f| {
        if k == 700 {
            f[1] = "NaN".into();
        }
    });
    let e = run_err(
        bin()
            .arg("tune")
            .arg(&bad)
            .arg("--out")
            .arg(d.path().join("g.toml")),
    );
    assert!(e.contains("freq_hz") && e.contains("nanf.csv:"), "{e}");
    assert!(!d.path().join("g.toml").exists());
    let e = run_err(
        bin()
            .arg("report")
            .arg(&bad)
            .arg("--out")
            .arg(d.path().join("rep")),
    );
    assert!(e.contains("freq_hz"), "{e}");
    // the library path (a log built in code) is checked as well
    let mut lg = log::read(&good).unwrap();
    lg.rows[5].v[1] = f64::NAN;
    let err = gimbal_rig::tune::prepare(&lg).err().unwrap().to_string();
    assert!(err.contains("freq_hz"), "{err}");
}

#[test]
fn tune_refuses_logs_and_ranges_that_cannot_score_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let good = good_log(d.path());
    let out = d.path().join("gains.toml");
    let inf_t = mutated(d.path(), &good, "inf_t.csv", |k, f| {
        if k == 300 {
            f[0] = "inf".into();
        }
    });
    let nan_truth = mutated(d.path(), &good, "nan_truth.csv", |k, f| {
        if k == 300 {
            f[6] = "nan".into();
        }
    });
    for (log, extra, needle) in [
        (&inf_t, vec![], "column `t`"),
        (&nan_truth, vec![], "column `roll_true`"),
        (
            &good,
            vec!["--warmup", "100"],
            "no sample after the warm-up",
        ),
        (&good, vec!["--kb-range", "0.1,inf"], "--kb-range"),
        (&good, vec!["--kp-range", "0,10"], "--kp-range"),
        (&good, vec!["--warmup", "nan"], "--warmup"),
    ] {
        let e = run_err(
            bin()
                .arg("tune")
                .arg(log)
                .args(&extra)
                .arg("--out")
                .arg(&out),
        );
        assert!(e.contains(needle), "{extra:?}: {e}");
        assert!(!out.exists(), "{extra:?}: a gains file was written");
    }
    // and a good one still tunes, with finite numbers only
    run_ok(
        bin()
            .arg("tune")
            .arg(&good)
            .args(["--grid", "6", "--out"])
            .arg(&out),
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        !text.contains("inf") && !text.to_lowercase().contains("nan"),
        "{text}"
    );
}

#[test]
fn a_run_shorter_than_the_warm_up_says_it_has_no_rms() {
    let d = tempfile::tempdir().unwrap();
    let e = run_ok(
        bin()
            .args(["run", "--fast", "--duration", "2", "--freq", "1", "--out"])
            .arg(d.path().join("short.csv")),
    );
    assert!(e.contains("no sample after the 5 s warm-up"), "{e}");
    assert!(!e.contains("RMS roll error 0.000"), "{e}");
}

#[test]
fn fault_specs_that_would_do_nothing_are_rejected() {
    let d = tempfile::tempdir().unwrap();
    for f in [
        "noise:1/0",
        "silent:1@nan",
        "garbage:2@-3",
        "overload:1@inf",
    ] {
        let out = d.path().join("f.csv");
        let e = run_err(
            bin()
                .args(["run", "--fast", "--duration", "1", "--fault", f, "--out"])
                .arg(&out),
        );
        assert!(e.contains(f) && e.contains('['), "{f}: {e}");
        assert!(!out.exists(), "{f}: log created");
    }
}

fn fast_rig() -> Rig {
    let o = BackendOptions {
        baud: 1_000_000,
        fast: true,
        mag_axes: "-x,y,z".into(),
        imu_axes: "x,y,z".into(),
        ..Default::default()
    };
    open_rig(&o, &Gimbal::default()).unwrap()
}

fn settings_for(rig: &Rig) -> RunSettings {
    let mut s = RunSettings::fallback(vec![1.0], 2.0, 100.0);
    s.backend = rig.backend.clone();
    s.sim = rig.sim_cfg.clone();
    s
}

fn servo_states(rig: &Rig) -> Vec<(bool, f64)> {
    let b = rig.sim.as_ref().unwrap().bus.lock().unwrap();
    b.servos
        .iter()
        .map(|s| (s.torque_enabled(), s.pos))
        .collect()
}

#[test]
fn an_output_that_cannot_be_created_moves_no_servo() {
    let mut rig = fast_rig();
    let before = servo_states(&rig);
    let s = settings_for(&rig);
    let e = runner::start(&mut rig.bus, &s, Path::new("/proc/x.csv"))
        .err()
        .unwrap();
    assert!(format!("{e:#}").contains("/proc/x.csv"), "{e:#}");
    assert_eq!(rig.bus.stats.sent, 0, "a servo command was sent");
    assert_eq!(servo_states(&rig), before);
    // and the binary says so too
    let e = run_err(bin().args(["run", "--fast", "--duration", "1", "--out", "/proc/x.csv"]));
    assert!(e.contains("/proc/x.csv"), "{e}");
}

#[test]
fn a_start_up_failure_after_torque_on_switches_torque_off() {
    let o = BackendOptions {
        baud: 1_000_000,
        fast: true,
        faults: vec!["silent:2@0".into()],
        mag_axes: "-x,y,z".into(),
        imu_axes: "x,y,z".into(),
        ..Default::default()
    };
    let mut rig = open_rig(&o, &Gimbal::default()).unwrap();
    let d = tempfile::tempdir().unwrap();
    let s = settings_for(&rig);
    let e = runner::start(&mut rig.bus, &s, &d.path().join("x.csv"))
        .err()
        .unwrap();
    assert!(format!("{e:#}").contains("switched off"), "{e:#}");
    // servo 1 was enabled before servo 2 failed: it is off again
    assert!(servo_states(&rig).iter().all(|s| !s.0));
}

#[test]
fn a_failed_report_leaves_no_folder_and_a_replay_error_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let good = good_log(d.path());
    let rep = d.path().join("rep");
    let gains = d.path().join("g.toml");
    std::fs::write(&gains, "k_p = nan\nk_b = 0.1\n").unwrap();
    let e = run_err(
        bin()
            .arg("report")
            .arg(&good)
            .arg("--gains")
            .arg(&gains)
            .arg("--out")
            .arg(&rep),
    );
    assert!(e.contains("k_p") && e.contains("(0, 1000]"), "{e}");
    assert!(!rep.exists(), "report folder left behind");
    // zero accelerometer and magnetometer on the first sample: TRIAD cannot start
    let bad = mutated(d.path(), &good, "zero.csv", |k, f| {
        if k == 0 {
            for x in &mut f[8..11] {
                *x = "0".into();
            }
        }
    });
    let e = run_err(
        bin()
            .arg("report")
            .arg(&bad)
            .args(["--grid", "3", "--out"])
            .arg(&rep),
    );
    assert!(e.contains("sample 1") && e.contains("replay"), "{e}");
    assert!(!rep.exists(), "report folder left behind");
    assert!(std::fs::read_dir(d.path()).unwrap().all(|e| !e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .contains("tmp")));
    // a good report replaces the files of an existing folder
    std::fs::create_dir(&rep).unwrap();
    std::fs::write(rep.join("index.html"), "old").unwrap();
    run_ok(
        bin()
            .arg("report")
            .arg(&good)
            .args(["--grid", "3", "--out"])
            .arg(&rep),
    );
    assert!(std::fs::read_to_string(rep.join("index.html"))
        .unwrap()
        .contains("<svg"));
}

#[test]
fn a_huge_grid_is_refused_with_its_range() {
    let d = tempfile::tempdir().unwrap();
    let good = good_log(d.path());
    for cmd in ["tune", "report"] {
        let out = d.path().join("o");
        let e = run_err(
            bin()
                .arg(cmd)
                .arg(&good)
                .args(["--grid", "100000", "--out"])
                .arg(&out),
        );
        assert!(e.contains("--grid") && e.contains("[2, 200]"), "{cmd}: {e}");
        assert!(!out.exists());
    }
}

#[test]
fn every_numeric_setting_and_flag_is_checked_with_its_range() {
    let d = tempfile::tempdir().unwrap();
    let good = good_log(d.path());
    // the settings block of a log: cut-offs -5, 0, 1e308 Hz
    let mut lg = log::read(&good).unwrap();
    for (i, bad) in [-5.0, 0.0, 1e308].iter().enumerate() {
        let mut s = lg.settings.clone();
        let name = ["acc_cutoff_hz", "gyro_cutoff_hz", "mag_cutoff_hz"][i];
        *[
            &mut s.acc_cutoff_hz,
            &mut s.gyro_cutoff_hz,
            &mut s.mag_cutoff_hz,
        ][i] = Some(*bad);
        let e = s.validate().err().unwrap().to_string();
        assert!(e.contains(name) && e.contains("(0, 10000]"), "{e}");
    }
    lg.settings.k_b = f64::NAN;
    assert!(lg.settings.validate().is_err());
    // ... through the file: a settings comment with a bad cut-off is refused
    let text = std::fs::read_to_string(&good).unwrap();
    let bad = d.path().join("lp.csv");
    std::fs::write(
        &bad,
        text.replacen("\"acc_cutoff_hz\":10.0", "\"acc_cutoff_hz\":-5.0", 1),
    )
    .unwrap();
    let e = run_err(
        bin()
            .arg("tune")
            .arg(&bad)
            .arg("--out")
            .arg(d.path().join("g.toml")),
    );
    assert!(e.contains("acc_cutoff_hz"), "{e}");
    // a version 1 log's `lowpass_hz` is read as the three cut-offs
    let v1 = d.path().join("v1.csv");
    let old = text.replacen(
        "\"acc_cutoff_hz\":10.0,\"gyro_cutoff_hz\":40.0,\"mag_cutoff_hz\":10.0",
        "\"lowpass_hz\":[10.0,40.0,5.0]",
        1,
    );
    assert!(old.contains("lowpass_hz"), "{text}");
    std::fs::write(&v1, old).unwrap();
    let s = log::read(&v1).unwrap().settings;
    assert_eq!(
        (s.acc_cutoff_hz, s.gyro_cutoff_hz, s.mag_cutoff_hz),
        (Some(10.0), Some(40.0), Some(5.0))
    );
    // CLI flags
    let out = d.path().join("r.csv");
    for (args, needle) in [
        (vec!["--kp", "nan"], "--kp"),
        (vec!["--kb=-1"], "--kb"),
        (vec!["--rate", "1e9"], "--rate"),
        (vec!["--duration", "1e300"], "--duration"),
        (vec!["--freq", "1,nan"], "--freq[1]"),
        (vec!["--amplitude-deg", "inf"], "--amplitude-deg"),
        (vec!["--sim-gyro-bias", "0,nan,0"], "--sim-gyro-bias[1]"),
    ] {
        let e = run_err(
            bin()
                .args(["run", "--fast"])
                .args(&args)
                .arg("--out")
                .arg(&out),
        );
        assert!(e.contains(needle) && e.contains("must be"), "{args:?}: {e}");
        assert!(!out.exists());
    }
    let e = run_err(
        bin()
            .arg("filter")
            .arg(&good)
            .args(["--kp", "nan", "--kb", "0.1", "--out"])
            .arg(&out),
    );
    assert!(e.contains("--kp"), "{e}");
    // a simulator file
    let sim = d.path().join("sim.toml");
    std::fs::write(&sim, "[noise]\nacc_sigma = -1.0\n").unwrap();
    let e = run_err(
        bin()
            .args(["run", "--fast", "--sim"])
            .arg(&sim)
            .arg("--out")
            .arg(&out),
    );
    assert!(e.contains("acc_sigma") && e.contains("[0, 10]"), "{e}");
}

#[test]
fn columns_in_any_order_extra_columns_and_no_settings_tune_the_same() {
    let d = tempfile::tempdir().unwrap();
    let good = good_log(d.path());
    let ls = lines(&good);
    let header: Vec<&str> = ls
        .iter()
        .find(|l| l.starts_with("t,"))
        .unwrap()
        .split(',')
        .collect();
    // keep only the minimum column set, reversed, plus an extra column; no settings
    let keep: Vec<usize> = log::REQUIRED_COLUMNS
        .iter()
        .rev()
        .map(|c| header.iter().position(|h| h == c).unwrap())
        .collect();
    let mut out = vec![format!(
        "extra,{}",
        keep.iter()
            .map(|&i| header[i])
            .collect::<Vec<_>>()
            .join(",")
    )];
    for l in ls
        .iter()
        .filter(|l| !l.starts_with('#') && !l.starts_with("t,"))
    {
        let f: Vec<&str> = l.split(',').collect();
        out.push(format!(
            "x,{}",
            keep.iter().map(|&i| f[i]).collect::<Vec<_>>().join(",")
        ));
    }
    let other = d.path().join("other.csv");
    std::fs::write(&other, out.join("\n") + "\n").unwrap();
    let a = d.path().join("a.toml");
    let b = d.path().join("b.toml");
    run_ok(
        bin()
            .arg("tune")
            .arg(&good)
            .args(["--grid", "5", "--out"])
            .arg(&a),
    );
    let e = run_ok(
        bin()
            .arg("tune")
            .arg(&other)
            .args(["--grid", "5", "--out"])
            .arg(&b),
    );
    assert!(e.contains("warning") && e.contains("defaults"), "{e}");
    let ta: toml::Table = toml::from_str(&std::fs::read_to_string(&a).unwrap()).unwrap();
    let tb: toml::Table = toml::from_str(&std::fs::read_to_string(&b).unwrap()).unwrap();
    // the recorded run used the defaults the fallback assumes, so the tuning is the same
    assert_eq!(ta["k_p"], tb["k_p"]);
    assert_eq!(ta["k_b"], tb["k_b"]);
    // a missing required column is named
    let missing = d.path().join("missing.csv");
    std::fs::write(&missing, out.join("\n").replace("gyro_y", "gyro_q")).unwrap();
    let e = run_err(bin().arg("tune").arg(&missing).arg("--out").arg(&b));
    assert!(e.contains("missing columns: gyro_y"), "{e}");
}

#[test]
fn a_report_of_a_late_single_sample_segment_completes() {
    // the last sample at t > 3000 s, alone in its frequency segment: a one-point chart
    let d = tempfile::tempdir().unwrap();
    let good = good_log(d.path());
    let n = lines(&good).len();
    let late = mutated(d.path(), &good, "late.csv", |k, f| {
        let t: f64 = f[0].parse().unwrap();
        f[0] = format!("{}", t + 3000.0);
        if k + 4 == n {
            f[1] = "0.5".into();
        }
    });
    let rep = d.path().join("late");
    run_ok(
        bin()
            .arg("report")
            .arg(&late)
            .args(["--grid", "3", "--warmup", "1", "--out"])
            .arg(&rep),
    );
    assert!(std::fs::read_to_string(rep.join("index.html"))
        .unwrap()
        .contains("at 0.5 Hz"));
}

#[test]
fn errors_are_typed_and_each_message_is_whole() {
    use gimbal_rig::error::RigError;
    // a header from another logger: a log error naming the file and line
    let e = log::read_bytes(b"t,freq_hz\n0.0,1.0\n", "other.csv").unwrap_err();
    assert!(matches!(e, RigError::Log(_)), "{e:?}");
    assert!(
        e.to_string()
            .starts_with("other.csv:1: not a gimbal_rig log header"),
        "{e}"
    );
    // settings refused before the log is created: a setting, in the run settings
    let d = tempfile::tempdir().unwrap();
    let mut s = RunSettings::fallback(vec![1.0], 2.0, 100.0);
    s.axes = "sideways".into();
    let p = d.path().join("never.csv");
    let e = log::LogWriter::create(&p, &s).err().unwrap();
    match &e {
        RigError::In { place, error } => {
            assert_eq!(place, "run settings");
            assert!(matches!(**error, RigError::Setting(_)), "{error:?}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        e.to_string(),
        "run settings: axes = \"sideways\": must be both, outer or inner"
    );
    assert!(!p.exists(), "a refused log was created");
    // an unopenable file: the file, what was done, and the OS's reason, once
    let e = log::read(&d.path().join("absent.csv")).unwrap_err();
    assert!(matches!(e, RigError::File { .. }), "{e:?}");
    let m = e.to_string();
    assert!(
        m.contains("cannot open log") && m.contains("absent.csv"),
        "{m}"
    );
    assert_eq!(m.matches("No such file").count(), 1, "{m}");
}
