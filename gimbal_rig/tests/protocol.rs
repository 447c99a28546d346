//! The Dynamixel driver against the simulated AX-12A: in process (a loopback port) and end
//! to end over a real pseudo-terminal pair opened by path.

use embedded_io::{Read, Write};
use gimbal_rig::ax12::{self, Ax12};
use gimbal_rig::bus::{Bus, BusConfig, DxlError, Port, StdPort};
use gimbal_rig::dynamixel::{ErrorBits, BROADCAST};
use gimbal_rig::simservo::{spawn_pty, LoopbackPort, SimBus};
use std::sync::{Arc, Mutex};
use std::time::Duration;

fn sim(n: u8) -> (Arc<Mutex<SimBus>>, Bus<LoopbackPort>) {
    let b = Arc::new(Mutex::new(SimBus::new(n)));
    let bus = Bus::new(LoopbackPort::new(b.clone(), false), BusConfig::default()).unwrap();
    (b, bus)
}

#[test]
fn ping_model_number_move_and_read_back() {
    let (sim, mut bus) = sim(2);
    bus.ping(1).unwrap();
    assert_eq!(bus.read_u16(1, ax12::MODEL_NUMBER).unwrap(), 12);
    Ax12::check(&mut bus, 2).unwrap();
    Ax12::torque(&mut bus, 1, true).unwrap();
    bus.write_u16(1, ax12::GOAL_POSITION, 600).unwrap();
    assert_eq!(bus.read_u16(1, ax12::GOAL_POSITION).unwrap(), 600);
    sim.lock().unwrap().advance_to(1.0);
    assert_eq!(Ax12::present_position(&mut bus, 1).unwrap(), 600);
    // servo 2 (torque off) did not move
    assert_eq!(Ax12::present_position(&mut bus, 2).unwrap(), 512);
    let h = Ax12::health(&mut bus, 1).unwrap();
    assert_eq!((h.voltage, h.temperature), (12.0, 35.0));
}

#[test]
fn sync_write_moves_several_servos_and_reg_write_waits_for_action() {
    let (sim, mut bus) = sim(2);
    for id in [1, 2] {
        Ax12::torque(&mut bus, id, true).unwrap();
    }
    Ax12::sync_goals(&mut bus, &[(1, 400), (2, 700)]).unwrap();
    sim.lock().unwrap().advance_to(1.0);
    assert_eq!(Ax12::present_position(&mut bus, 1).unwrap(), 400);
    assert_eq!(Ax12::present_position(&mut bus, 2).unwrap(), 700);
    bus.reg_write(1, ax12::GOAL_POSITION, &500u16.to_le_bytes())
        .unwrap();
    assert_eq!(bus.read(1, ax12::REGISTERED, 1).unwrap(), vec![1]);
    assert_eq!(bus.read_u16(1, ax12::GOAL_POSITION).unwrap(), 400);
    bus.action(BROADCAST).unwrap();
    assert_eq!(bus.read_u16(1, ax12::GOAL_POSITION).unwrap(), 500);
    // ACTION with nothing registered: instruction error, by name
    let e = bus.action(1).unwrap_err();
    assert!(
        matches!(e, DxlError::Servo { id: 1, bits } if bits.0 == ErrorBits::INSTRUCTION),
        "{e}"
    );
    assert!(e.to_string().contains("instruction"));
}

#[test]
fn error_bits_are_surfaced_by_name() {
    let (sim, mut bus) = sim(1);
    Ax12::set_angle_limits(&mut bus, 1, 400, 600).unwrap();
    let e = bus.write_u16(1, ax12::GOAL_POSITION, 700).unwrap_err();
    assert_eq!(e.to_string(), "servo 1 reports: angle limit");
    let e = bus.read(1, 45, 10).unwrap_err();
    assert!(e.to_string().contains("range"), "{e}");
    let e = bus.write(1, ax12::PRESENT_POSITION, &[0, 0]).unwrap_err();
    assert!(e.to_string().contains("range"), "{e}");
    sim.lock()
        .unwrap()
        .servo_mut(1)
        .unwrap()
        .faults
        .overload_after = Some(0.0);
    let e = bus.ping(1).unwrap_err();
    assert!(e.to_string().contains("overload"), "{e}");
    // alarm shutdown switched the torque off
    assert!(!sim.lock().unwrap().servo(1).unwrap().torque_enabled());
}

/// Flips a byte of every outgoing packet: the servo sees a bad checksum.
struct Corrupting(LoopbackPort);

impl embedded_io::ErrorType for Corrupting {
    type Error = std::io::Error;
}
impl embedded_io::Read for Corrupting {
    fn read(&mut self, b: &mut [u8]) -> std::io::Result<usize> {
        self.0.read(b)
    }
}
impl embedded_io::Write for Corrupting {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        let mut c = b.to_vec();
        if c.len() > 5 {
            c[5] ^= 0x01;
        }
        self.0.write(&c)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
impl Port for Corrupting {
    fn clear_input(&mut self) -> std::io::Result<()> {
        self.0.clear_input()
    }
    fn set_timeout(&mut self, t: Duration) -> std::io::Result<()> {
        self.0.set_timeout(t)
    }
}

#[test]
fn corrupted_instruction_gets_a_checksum_error_status() {
    let b = Arc::new(Mutex::new(SimBus::new(1)));
    let mut bus = Bus::new(
        Corrupting(LoopbackPort::new(b.clone(), false)),
        BusConfig::default(),
    )
    .unwrap();
    let e = bus.read(1, ax12::MODEL_NUMBER, 2).unwrap_err();
    assert_eq!(e.to_string(), "servo 1 reports: checksum");
    assert_eq!(b.lock().unwrap().checksum_errors, 1);
}

#[test]
fn silent_servo_times_out_after_retries_and_counts_them() {
    let (sim, mut bus) = sim(2);
    sim.lock()
        .unwrap()
        .servo_mut(2)
        .unwrap()
        .faults
        .silent_after = Some(0.0);
    bus.config.timeout = Duration::from_millis(5);
    let e = bus.ping(2).unwrap_err();
    assert!(matches!(e, DxlError::Timeout { id: 2, attempts: 3 }), "{e}");
    assert_eq!(
        e.to_string(),
        "servo 2 stopped answering (no reply in 3 attempts)"
    );
    assert_eq!((bus.stats.timeouts, bus.stats.retries), (3, 2));
    bus.ping(1).unwrap(); // the other servo is fine
}

#[test]
fn garbage_is_reported_and_noise_bursts_are_survived() {
    let (sim, mut bus) = sim(2);
    sim.lock()
        .unwrap()
        .servo_mut(1)
        .unwrap()
        .faults
        .garbage_after = Some(0.0);
    let e = bus.ping(1).unwrap_err();
    assert!(matches!(e, DxlError::Garbled { id: 1, .. }), "{e}");
    assert!(bus.stats.checksum_errors >= 2);
    sim.lock().unwrap().servo_mut(2).unwrap().faults.noise_every = Some(2);
    for _ in 0..10 {
        assert_eq!(bus.read_u16(2, ax12::MODEL_NUMBER).unwrap(), 12);
    }
    assert!(bus.stats.skipped_bytes > 0);
}

#[test]
fn status_return_level_one_answers_reads_but_not_writes() {
    let (_sim, mut bus) = sim(1);
    bus.write(1, ax12::STATUS_RETURN_LEVEL, &[1]).unwrap();
    bus.config.timeout = Duration::from_millis(5);
    assert!(matches!(
        bus.write(1, ax12::LED, &[1]),
        Err(DxlError::Timeout { .. })
    ));
    assert_eq!(bus.read(1, ax12::LED, 1).unwrap(), vec![1]); // the write did happen
}

static PTY: Mutex<()> = Mutex::new(()); // TTYPort::pair is not thread-safe

#[test]
fn end_to_end_over_a_pseudo_terminal_opened_by_path() {
    let _g = PTY.lock().unwrap();
    let sim = Arc::new(Mutex::new(SimBus::new(2)));
    let (path, _slave, stop, handle) = spawn_pty(sim.clone()).unwrap();
    let port = serialport::new(&path, 1_000_000)
        .timeout(Duration::from_millis(2))
        .open()
        .unwrap();
    let mut bus = Bus::new(
        StdPort(port),
        BusConfig {
            timeout: Duration::from_millis(50),
            ..BusConfig::default()
        },
    )
    .unwrap();
    bus.ping(1).unwrap();
    assert_eq!(bus.read_u16(2, ax12::MODEL_NUMBER).unwrap(), 12);
    // the factory return delay is 500 us; the replies still arrive
    assert_eq!(bus.read(1, ax12::RETURN_DELAY, 1).unwrap(), vec![250]);
    Ax12::torque(&mut bus, 1, true).unwrap();
    bus.write_u16(1, ax12::GOAL_POSITION, 300).unwrap();
    let t0 = std::time::Instant::now();
    let mut pos = 0;
    while t0.elapsed() < Duration::from_secs(2) {
        pos = Ax12::present_position(&mut bus, 1).unwrap();
        if pos == 300 {
            break;
        }
    }
    assert_eq!(pos, 300, "moved on the wall clock");
    let e = bus
        .write_u16(1, ax12::CW_ANGLE_LIMIT, 2000)
        .map(|_| ())
        .and_then(|_| bus.write_u16(1, ax12::GOAL_POSITION, 100))
        .unwrap_err();
    assert!(e.to_string().contains("angle limit"), "{e}");
    // a corrupted instruction on the wire: the servo answers with the checksum bit
    let mut bad = gimbal_rig::dynamixel::instruction(
        1,
        gimbal_rig::dynamixel::Instruction::Read,
        &[ax12::MODEL_NUMBER, 2],
    );
    let last = bad.len() - 1;
    bad[last] ^= 0xFF;
    bus.port_mut().write_all(&bad).unwrap();
    let mut reply = Vec::new();
    let t0 = std::time::Instant::now();
    while reply.len() < 6 && t0.elapsed() < Duration::from_secs(1) {
        let mut b = [0u8; 16];
        if let Ok(n) = bus.port_mut().read(&mut b) {
            reply.extend_from_slice(&b[..n]);
        }
    }
    assert_eq!(
        reply,
        gimbal_rig::dynamixel::frame(1, ErrorBits::CHECKSUM, &[])
    );
    sim.lock()
        .unwrap()
        .servo_mut(2)
        .unwrap()
        .faults
        .silent_after = Some(0.0);
    bus.config.timeout = Duration::from_millis(10);
    assert!(matches!(bus.ping(2), Err(DxlError::Timeout { id: 2, .. })));
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    handle.join().unwrap();
}

/// A port as a microcontroller's UART driver has it: embedded-io with an error type of its
/// own (here `embedded_io::ErrorKind`), a timeout that reads as `TimedOut`, and a cable
/// that comes out after a number of bytes.
struct Uart {
    inner: LoopbackPort,
    left: usize,
}

impl embedded_io::ErrorType for Uart {
    type Error = embedded_io::ErrorKind;
}
impl Read for Uart {
    fn read(&mut self, b: &mut [u8]) -> Result<usize, Self::Error> {
        self.inner
            .read(b)
            .map_err(|_| embedded_io::ErrorKind::TimedOut)
    }
}
impl Write for Uart {
    fn write(&mut self, b: &[u8]) -> Result<usize, Self::Error> {
        if self.left == 0 {
            return Err(embedded_io::ErrorKind::BrokenPipe);
        }
        // a UART takes what its FIFO holds: part of the packet at a time
        let n = b.len().min(self.left).min(4);
        self.left -= n;
        self.inner
            .write(&b[..n])
            .map_err(|_| embedded_io::ErrorKind::Other)
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}
impl Port for Uart {
    fn clear_input(&mut self) -> Result<(), Self::Error> {
        self.inner
            .clear_input()
            .map_err(|_| embedded_io::ErrorKind::Other)
    }
    fn set_timeout(&mut self, _t: Duration) -> Result<(), Self::Error> {
        Ok(())
    }
}

#[test]
fn the_bus_runs_on_any_embedded_io_port_and_names_its_errors() {
    let b = Arc::new(Mutex::new(SimBus::new(1)));
    let mut bus = Bus::new(
        Uart {
            inner: LoopbackPort::new(b.clone(), false),
            left: 100,
        },
        BusConfig::default(),
    )
    .unwrap();
    // a PING is 6 bytes, written 4 and 2: the servo answers only if the bus writes on
    // until the whole packet is out
    bus.ping(1).unwrap();
    assert_eq!(bus.read_u16(1, ax12::MODEL_NUMBER).unwrap(), 12);
    assert_eq!(bus.stats.retries, 0);
    // the cable comes out: the write error surfaces with its kind, not as a timeout
    bus.port_mut().left = 0;
    match bus.ping(1) {
        Err(DxlError::Io(e)) => assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe),
        other => panic!("expected the port's error, got {other:?}"),
    }
}
