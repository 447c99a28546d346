//! The SIL's wires to the flight program: three pseudo-terminals (IMU stream, lidar, board)
//! and the position source's (a fourth pty, or loopback UDP), with the byte totals that the
//! lockstep clock carries, and the flight program as a child process.

use crate::SilRun;
use crate::{Result, SilError};
use drone::board::{self, Message};
use drone::config::PositionSource;
use std::io::{Read, Write};
use std::net::{SocketAddr, UdpSocket};
use std::os::fd::AsRawFd;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

type Pty = serialport::TTYPort;

static PTY_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(()); // TTYPort::pair is not thread-safe

/// A pty pair, both ends closed on exec: the flight program opens its end by name and
/// inherits neither, so that if the simulator dies its terminals hang up and the flight
/// program stops, rather than holding them open itself and waiting out its time-out.
fn pty() -> Result<(Pty, Pty, String)> {
    let _g = PTY_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let wire = |what| move |error| SilError::Wire { what, error };
    let (mut m, s) = Pty::pair()
        .map_err(std::io::Error::from)
        .map_err(wire("cannot create a pseudo-terminal"))?;
    for fd in [m.as_raw_fd(), s.as_raw_fd()] {
        // SAFETY: fcntl on a descriptor this process owns, setting only its close-on-exec flag.
        if unsafe { libc::fcntl(fd, libc::F_SETFD, libc::FD_CLOEXEC) } != 0 {
            return Err(wire("cannot set close-on-exec on a pseudo-terminal")(
                std::io::Error::last_os_error(),
            ));
        }
    }
    serialport::SerialPort::set_timeout(&mut m, Duration::from_millis(0)).ok();
    let name = serialport::SerialPort::name(&s).ok_or_else(|| {
        wire("a pseudo-terminal without a name")(std::io::ErrorKind::NotFound.into())
    })?;
    Ok((m, s, name))
}

fn sigint(child: &Child) {
    // SAFETY: sending a signal to our own child's pid has no memory-safety preconditions.
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGINT);
    }
}

/// Writes what the port takes (a full pty drops the rest, as a UART would); returns the
/// count, so that the lockstep totals are what was really sent.
fn write_counted(port: &mut Pty, bytes: &[u8]) -> u64 {
    let mut done = 0;
    while done < bytes.len() {
        match port.write(&bytes[done..]) {
            Ok(0) | Err(_) => break,
            Ok(n) => done += n,
        }
    }
    done as u64
}

/// The wires and the flight program at their other end.
pub(crate) struct Wires {
    imu: Pty,
    lidar: Pty,
    board: Pty,
    // the slave sides stay open for the run
    _slaves: Vec<Pty>,
    flow: Option<Pty>,
    mocap: Option<(UdpSocket, SocketAddr)>,
    mocap_seq: u8,
    /// Bytes written so far, per port, and datagrams sent: the lockstep clock's totals.
    lidar_bytes: u64,
    board_bytes: u64,
    flow_bytes: u64,
    mocap_datagrams: u64,
    /// Whether the flight program has sent anything (it has bound its mocap socket).
    pub flight_spoke: bool,
    parser: board::Parser,
    buf: [u8; 1024],
    pub child: Child,
}

impl Wires {
    /// Opens the wires for `source` and starts the flight program on them, logging to
    /// `r.out/flight.csv`.
    pub fn open(r: &SilRun, source: PositionSource) -> Result<Self> {
        let (imu, imu_s, imu_path) = pty()?;
        let (lidar, lidar_s, lidar_path) = pty()?;
        let (board, board_s, board_path) = pty()?;
        let mut slaves = vec![imu_s, lidar_s, board_s];
        // the position source: a fourth pty, or a UDP socket on loopback (the flight binds
        // the port picked here; the simulator sends only once the flight program has spoken)
        let (mut flow, mut mocap) = (None, None);
        let mut extra_args: Vec<String> = Vec::new();
        match source {
            PositionSource::None => {}
            PositionSource::Flow => {
                let (m, s, path) = pty()?;
                extra_args.extend(["--flow".to_string(), path]);
                flow = Some(m);
                slaves.push(s);
            }
            PositionSource::Mocap => {
                let wire = |what| move |error| SilError::Wire { what, error };
                let port = UdpSocket::bind("127.0.0.1:0")
                    .and_then(|s| s.local_addr())
                    .map_err(wire("cannot pick a loopback UDP port"))?
                    .port();
                let tx = UdpSocket::bind("127.0.0.1:0")
                    .map_err(wire("cannot bind the motion-capture sender"))?;
                let to: SocketAddr = ([127, 0, 0, 1], port).into();
                extra_args.extend(["--mocap".to_string(), to.to_string()]);
                mocap = Some((tx, to));
            }
        }
        let (prog, lead) = r.flight.split_first().ok_or_else(|| SilError::Spawn {
            program: String::new(),
            error: std::io::Error::new(std::io::ErrorKind::InvalidInput, "no program given"),
        })?;
        let mut cmd = Command::new(prog);
        cmd.args(lead)
            .args([
                "--imu",
                &format!("stream:{imu_path}"),
                "--lidar",
                &lidar_path,
                "--board",
                &board_path,
                "--log",
            ])
            .arg(r.out.join("flight.csv"));
        if let Some(c) = &r.config_path {
            cmd.arg("--config").arg(c);
        }
        cmd.args(&extra_args);
        if r.auto_arm {
            cmd.arg("--auto-arm-after").arg(format!("{}", r.arm_at));
        }
        if r.lockstep {
            cmd.arg("--lockstep")
                .arg("--duration")
                .arg(format!("{}", r.duration));
        }
        let child = cmd
            .stderr(std::process::Stdio::piped())
            .spawn()
            .map_err(|error| SilError::Spawn {
                program: prog.clone(),
                error,
            })?;
        Ok(Self {
            imu,
            lidar,
            board,
            _slaves: slaves,
            flow,
            mocap,
            mocap_seq: 0,
            lidar_bytes: 0,
            board_bytes: 0,
            flow_bytes: 0,
            mocap_datagrams: 0,
            flight_spoke: false,
            parser: board::Parser::default(),
            buf: [0; 1024],
            child,
        })
    }

    /// IMU stream frames (uncounted: the clock follows them on the same stream).
    pub fn imu(&mut self, bytes: &[u8]) {
        let _ = self.imu.write_all(bytes);
    }

    pub fn lidar(&mut self, bytes: &[u8]) {
        self.lidar_bytes += write_counted(&mut self.lidar, bytes);
    }

    pub fn board(&mut self, bytes: &[u8]) {
        self.board_bytes += write_counted(&mut self.board, bytes);
    }

    pub fn flow(&mut self, bytes: &[u8]) {
        if let Some(m) = self.flow.as_mut() {
            self.flow_bytes += write_counted(m, bytes);
        }
    }

    /// Sends a motion-capture datagram from MAVLink system `system_id` (numbered in turn).
    pub fn mocap(&mut self, pose: &drone::mocap::MocapPose, system_id: u8) {
        if let Some((tx, to)) = self.mocap.as_ref() {
            self.mocap_seq = self.mocap_seq.wrapping_add(1);
            if tx
                .send_to(
                    &crate::sim::mocap_datagram(pose, system_id, self.mocap_seq),
                    to,
                )
                .is_ok()
            {
                self.mocap_datagrams += 1;
            }
        }
    }

    /// The lockstep clock at `t`: everything sent for times up to `t` precedes it.
    pub fn sync(&mut self, t: f64) -> Result<()> {
        let sync = Message::Sync {
            t_us: (t * 1e6).round() as u64,
            lidar_bytes: self.lidar_bytes,
            board_bytes: self.board_bytes,
            flow_bytes: self.flow_bytes,
            mocap_datagrams: self.mocap_datagrams,
        };
        self.imu
            .write_all(&sync.encode())
            .map_err(|error| SilError::Wire {
                what: "the IMU stream (its clock message)",
                error,
            })
    }

    /// Appends what the flight program sent to the board to `bytes`; returns whether an
    /// actuator command was among it (the link is watched as a bus analyser would: the
    /// board's own decoding is the board core's).
    pub fn read_board(&mut self, bytes: &mut Vec<u8>) -> bool {
        let mut command = false;
        if let Ok(n) = self.board.read(&mut self.buf) {
            bytes.extend_from_slice(&self.buf[..n]);
            self.parser.feed_frames(&self.buf[..n], |m| {
                command |= matches!(m, Message::Actuators { .. });
            });
            self.flight_spoke |= n > 0;
        }
        command
    }

    /// Lockstep: waits for the flight program's actuator command of this tick (at `t`),
    /// appending what it sent to `bytes`.
    pub fn wait_command(&mut self, t: f64, bytes: &mut Vec<u8>) -> Result<()> {
        let t_wait = Instant::now();
        loop {
            if self.read_board(bytes) {
                return Ok(());
            }
            std::thread::sleep(Duration::from_micros(20));
            self.exited_early()?;
            if t_wait.elapsed() > Duration::from_secs(20) {
                let _ = self.child.kill();
                return Err(SilError::NoCommand { t });
            }
        }
    }

    /// Kills the flight program (SIGKILL), as a crash would end it; its wires stay open.
    pub fn kill_flight(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// An error if the flight program has exited, with its stderr.
    pub fn exited_early(&mut self) -> Result<()> {
        if let Ok(Some(status)) = self.child.try_wait() {
            return Err(SilError::ExitedEarly {
                status,
                stderr: self.stderr(),
            });
        }
        Ok(())
    }

    fn stderr(&mut self) -> String {
        let mut err = String::new();
        if let Some(mut e) = self.child.stderr.take() {
            let _ = e.read_to_string(&mut err);
        }
        err
    }

    /// Ends the flight program (SIGINT in real time; in lockstep it stops at its duration),
    /// draining the board meanwhile so that its final stop commands are not blocked; SIGINT
    /// again after 10 s and a kill after 20 s. Returns its exit code and stderr.
    pub fn finish(&mut self, lockstep: bool) -> Result<(Option<i32>, String)> {
        if !lockstep {
            sigint(&self.child);
        }
        let t_wait = Instant::now();
        let status = loop {
            if let Some(s) = self.child.try_wait().map_err(|error| SilError::Wire {
                what: "waiting for the flight program",
                error,
            })? {
                break Some(s);
            }
            let _ = self.board.read(&mut self.buf);
            if t_wait.elapsed() > Duration::from_secs(10) {
                sigint(&self.child);
            }
            if t_wait.elapsed() > Duration::from_secs(20) {
                let _ = self.child.kill();
                break self.child.wait().ok();
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        Ok((status.and_then(|s| s.code()), self.stderr()))
    }
}
