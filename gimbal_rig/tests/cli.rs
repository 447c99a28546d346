//! The `gimbal_rig` binary as users run it: run -> tune -> report on the simulated rig,
//! bad logs named by file and line, exit codes of faults, Ctrl-C on a real-time run.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gimbal_rig"))
}

fn ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{cmd:?} failed: {err}");
    err
}

#[test]
fn calibrate_run_tune_report_on_the_simulated_rig() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n);
    let msg = ok(bin()
        .args(["calibrate-mag", "--fast", "--out"])
        .arg(p("mag.toml")));
    assert!(msg.contains("hard iron"), "{msg}");
    ok(bin()
        .args(["run", "--fast", "--duration", "8", "--out"])
        .arg(p("run.csv"))
        .arg("--mag-cal")
        .arg(p("mag.toml")));
    let msg = ok(bin()
        .arg("tune")
        .arg(p("run.csv"))
        .args(["--grid", "10", "--out"])
        .arg(p("gains.toml")));
    assert!(msg.contains("tuned"), "{msg}");
    let gains = std::fs::read_to_string(p("gains.toml")).unwrap();
    assert!(gains.contains("k_p = ") && gains.contains("f_p_hz"));
    ok(bin()
        .arg("report")
        .arg(p("run.csv"))
        .arg("--gains")
        .arg(p("gains.toml"))
        .args(["--grid", "8", "--out"])
        .arg(p("report")));
    let html = std::fs::read_to_string(p("report").join("index.html")).unwrap();
    for needle in [
        "<svg",
        "roll at 1 Hz",
        "pitch at 2 Hz",
        "RMS error over the (k_p, k_b) grid",
        "Best gains per frequency",
        "Run settings",
        "mag_calibration",
    ] {
        assert!(html.contains(needle), "report lacks {needle:?}");
    }
    ok(bin()
        .arg("filter")
        .arg(p("run.csv"))
        .args(["--kp", "1.0", "--kb", "0.02", "--out"])
        .arg(p("est.csv")));
    assert_eq!(
        std::fs::read_to_string(p("est.csv"))
            .unwrap()
            .lines()
            .count(),
        2402
    );
}

fn write_bad(path: &Path, good: &Path, mutate: impl Fn(&mut Vec<String>)) {
    let mut lines: Vec<String> = std::fs::read_to_string(good)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    mutate(&mut lines);
    std::fs::write(path, lines.join("\n")).unwrap();
}

#[test]
fn malformed_and_truncated_logs_are_named_by_file_and_line() {
    let d = tempfile::tempdir().unwrap();
    let good = d.path().join("good.csv");
    ok(bin()
        .args(["run", "--fast", "--duration", "1", "--freq", "1", "--out"])
        .arg(&good));
    let trunc = d.path().join("trunc.csv");
    write_bad(&trunc, &good, |l| {
        let last = l.last_mut().unwrap();
        last.truncate(last.len() / 2);
    });
    for cmd in ["tune", "report"] {
        let out = bin()
            .arg(cmd)
            .arg(&trunc)
            .args(["--out"])
            .arg(d.path().join("x"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(
            err.contains("trunc.csv:104:") && err.contains("truncated"),
            "{cmd}: {err}"
        );
    }
    let bad = d.path().join("bad.csv");
    write_bad(&bad, &good, |l| {
        l[10] = l[10].replacen(',', ",oops,", 1).replacen(",", "", 1)
    });
    let out = bin()
        .arg("tune")
        .arg(&bad)
        .args(["--out"])
        .arg(d.path().join("x"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.csv:11:") && err.contains("not a number"),
        "{err}"
    );
    let out = bin()
        .arg("tune")
        .arg(d.path().join("missing.csv"))
        .args(["--out", "x"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.csv"));
}

#[test]
fn a_device_fault_exits_non_zero_with_a_message_and_a_complete_log() {
    let d = tempfile::tempdir().unwrap();
    let log = d.path().join("f.csv");
    let out = bin()
        .args([
            "run",
            "--fast",
            "--duration",
            "10",
            "--freq",
            "1",
            "--fault",
            "silent:2@4",
            "--out",
        ])
        .arg(&log)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("servo 2 stopped answering") && err.contains("servo torque disabled"),
        "{err}"
    );
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.ends_with('\n'));
    // header + the 400 cycles before the fault at t = 4 s
    assert_eq!(
        text.lines().filter(|l| !l.starts_with('#')).count(),
        1 + 400
    );
}

#[test]
fn ctrl_c_stops_a_real_time_run_safely() {
    let d = tempfile::tempdir().unwrap();
    let log = d.path().join("rt.csv");
    let child = bin()
        .args(["run", "--duration", "30", "--freq", "1", "--out"])
        .arg(&log)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(2500));
    // SIGINT, as Ctrl-C sends
    assert!(Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("stopped by Ctrl-C") && err.contains("servo torque disabled"),
        "{err}"
    );
    let text = std::fs::read_to_string(&log).unwrap();
    let rows = text.lines().filter(|l| !l.starts_with('#')).count() - 1;
    assert!(rows > 50, "{rows} rows");
    assert!(text.ends_with('\n'));
}

#[test]
fn serve_sim_prints_its_pty_path_and_speaks_protocol_1() {
    let mut child = bin()
        .arg("serve-sim")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stdout.take().unwrap()),
        &mut line,
    )
    .unwrap();
    let path = line.trim().to_string();
    assert!(path.starts_with("/dev/pts/"), "{path}");
    let port = serialport::new(&path, 1_000_000)
        .timeout(Duration::from_millis(2))
        .open()
        .unwrap();
    let mut bus = gimbal_rig::bus::Bus::new(
        gimbal_rig::bus::StdPort(port),
        gimbal_rig::bus::BusConfig {
            timeout: Duration::from_millis(50),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(bus.read_u16(2, gimbal_rig::ax12::MODEL_NUMBER).unwrap(), 12);
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(child.wait().unwrap().success());
}
