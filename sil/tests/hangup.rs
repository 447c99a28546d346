//! The flight program in lockstep whose simulator goes away mid-tick (every pty's other end
//! closed while it waits for bytes the clock announced) ends at once with an error naming
//! the port, rather than spinning on a hung-up terminal.

use drone::board::Message;
use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
mod common;

/// A pty pair whose ends the flight program does not inherit (as the SIL's): closing them
/// here hangs the terminal up.
fn pty() -> (serialport::TTYPort, serialport::TTYPort, String) {
    use std::os::fd::AsRawFd;
    let (m, s) = serialport::TTYPort::pair().expect("a pseudo-terminal");
    for fd in [m.as_raw_fd(), s.as_raw_fd()] {
        // SAFETY: fcntl on a descriptor this process owns, setting only its close-on-exec flag.
        assert_eq!(
            unsafe { libc::fcntl(fd, libc::F_SETFD, libc::FD_CLOEXEC) },
            0
        );
    }
    let name = serialport::SerialPort::name(&s).expect("a pty name");
    (m, s, name)
}

#[test]
fn a_hung_up_simulator_ends_the_lockstep_flight_program_with_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let (mut imu, imu_s, imu_name) = pty();
    let (lidar, lidar_s, lidar_name) = pty();
    let (board, board_s, board_name) = pty();
    let cmd = sil::flight_command(&common::native_flight());
    let mut child = Command::new(&cmd[0])
        .args(&cmd[1..])
        .args(["--lockstep", "--imu", &format!("stream:{imu_name}")])
        .args(["--lidar", &lidar_name, "--board", &board_name, "--log"])
        .arg(dir.path().join("flight.csv"))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the clock announces 10 lidar bytes that never come; then the simulator is gone
    let sync = Message::Sync {
        t_us: 0,
        lidar_bytes: 10,
        board_bytes: 0,
        flow_bytes: 0,
        mocap_datagrams: 0,
    };
    // once the flight program has opened its ports (it says so; under qemu that takes a
    // while): the clock, then the simulator is gone
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
        {
            let _ = tx.send(line);
        }
    });
    let mut err = String::new();
    while !err.contains("disarmed") {
        match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(line) => err += &(line + "\n"),
            Err(_) => panic!("the flight program did not start: {err}"),
        }
    }
    imu.write_all(&sync.encode()).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    drop((imu, lidar, board, imu_s, lidar_s, board_s));
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(15) {
            child.kill().unwrap();
            panic!("the flight program still runs 15 s after the simulator hung up: {err}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    while let Ok(line) = rx.recv_timeout(Duration::from_secs(5)) {
        err += &(line + "\n");
    }
    assert!(!status.success(), "{err}");
    assert!(err.contains("hung up"), "{err}");
    // every row so far is kept: the log exists with its header
    assert!(dir.path().join("flight.csv").exists(), "{err}");
}

/// The processes whose parent is `ppid`.
fn children(ppid: u32) -> Vec<u32> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let stat = std::fs::read_to_string(e.path().join("stat")).unwrap_or_default();
        // pid (comm) state ppid ...: the fields after the command's closing parenthesis
        let rest = stat.rsplit(')').next().unwrap_or("");
        if rest.split_whitespace().nth(1) == Some(&ppid.to_string()) {
            out.push(pid);
        }
    }
    out
}

/// Whether `pid` still runs (a zombie does not).
fn alive(pid: u32) -> bool {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    let state = stat
        .rsplit(')')
        .next()
        .and_then(|r| r.split_whitespace().next());
    matches!(state, Some(s) if s != "Z" && s != "X")
}

/// The SIL killed outright (SIGKILL: no clean-up of its own) in the middle of a lockstep
/// flight: its terminals close with it, since the flight program inherits none of them, so
/// the flight program sees the hang-up and ends within seconds, not after its 20 s wait
/// for the clock.
#[test]
fn the_flight_program_does_not_outlive_a_killed_sil() {
    let dir = tempfile::tempdir().unwrap();
    let sil = std::path::Path::new(env!("CARGO_BIN_EXE_bicopter-sil"));
    let mut run = Command::new(sil)
        .args(["--lockstep", "--duration", "3600", "--out"])
        .arg(dir.path())
        .arg("--config")
        .arg(common::drone_dir().join("flight.toml"))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let flight = loop {
        if let Some(&c) = children(run.id()).first() {
            break c;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "no flight program started"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    // kill it in the middle of the flight: once the truth log has a second of rows
    let truth = dir.path().join("truth.csv");
    while std::fs::read_to_string(&truth).map_or(0, |t| t.lines().count()) < 100 {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the flight did not start"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        alive(flight),
        "the flight program ended before the SIL was killed"
    );
    run.kill().unwrap();
    run.wait().unwrap();
    let killed = Instant::now();
    while alive(flight) {
        if killed.elapsed() > Duration::from_secs(10) {
            // SAFETY: signalling a process this test started (through the SIL); no memory is involved.
            unsafe { libc::kill(flight as libc::pid_t, libc::SIGKILL) };
            panic!("the flight program still runs 10 s after the SIL was killed");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}
