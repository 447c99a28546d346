//! A Dynamixel Protocol 1.0 bus master over any byte port: ping, read, write,
//! reg-write/action, sync-write; status parsing with resync, checksum check, timeouts,
//! retries with counters, and every error bit surfaced by name.

use crate::dynamixel::{self, ErrorBits, Instruction, Packet, Parsed, Parser, BROADCAST};
use std::fmt;
use std::io;
use std::time::{Duration, Instant};

/// A byte port on the embedded-io traits: a serial device or pseudo-terminal through
/// [`StdPort`], the in-process simulator, or any driver with an error type of its own.
/// `read` returns an error of kind `TimedOut` when nothing arrived within the timeout.
pub trait Port: embedded_io::Read + embedded_io::Write + Send {
    /// Drops bytes waiting in the input buffer.
    fn clear_input(&mut self) -> Result<(), Self::Error>;
    /// The read timeout per `read` call.
    fn set_timeout(&mut self, t: Duration) -> Result<(), Self::Error>;
    /// The port's error as the `std::io::Error` that [`DxlError::Io`] carries: by default
    /// one of the same kind with the error's debug text; ports whose errors are
    /// `std::io::Error` give theirs as they are, with the operating system's message.
    fn io_error(e: Self::Error) -> io::Error
    where
        Self: Sized,
    {
        io::Error::new(
            io::ErrorKind::from(embedded_io::Error::kind(&e)),
            format!("{e:?}"),
        )
    }
}

/// A port whose errors are `std::io::Error`, boxed: what the rig opens at run time
/// (hardware, pseudo-terminal or in-process simulator).
pub type DynPort = Box<dyn Port<Error = io::Error>>;

/// A `serialport` device (a USB adapter or a pseudo-terminal) as an embedded-io [`Port`]:
/// `WouldBlock` reads report `TimedOut`, a write of no bytes reports `WriteZero`.
pub struct StdPort(pub Box<dyn serialport::SerialPort>);

impl embedded_io::ErrorType for StdPort {
    type Error = io::Error;
}

impl embedded_io::Read for StdPort {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match io::Read::read(&mut self.0, buf) {
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                Err(io::Error::new(io::ErrorKind::TimedOut, e))
            }
            r => r,
        }
    }
}

impl embedded_io::Write for StdPort {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match io::Write::write(&mut self.0, buf) {
            Ok(0) if !buf.is_empty() => Err(io::ErrorKind::WriteZero.into()),
            r => r,
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        io::Write::flush(&mut self.0)
    }
}

impl Port for StdPort {
    fn io_error(e: io::Error) -> io::Error {
        e
    }
    fn clear_input(&mut self) -> io::Result<()> {
        self.0
            .clear(serialport::ClearBuffer::Input)
            .map_err(io::Error::other)
    }
    fn set_timeout(&mut self, t: Duration) -> io::Result<()> {
        self.0.set_timeout(t).map_err(io::Error::other)
    }
}

impl Port for DynPort {
    fn io_error(e: io::Error) -> io::Error {
        e
    }
    fn clear_input(&mut self) -> io::Result<()> {
        (**self).clear_input()
    }
    fn set_timeout(&mut self, t: Duration) -> io::Result<()> {
        (**self).set_timeout(t)
    }
}

/// Whether a read error only means "nothing yet".
fn is_idle<E: embedded_io::Error>(e: &E) -> bool {
    matches!(
        e.kind(),
        embedded_io::ErrorKind::TimedOut | embedded_io::ErrorKind::Interrupted
    )
}

/// Why a transaction failed.
#[derive(Debug)]
pub enum DxlError {
    /// No (complete) reply before the timeout, after all retries.
    Timeout {
        /// Servo ID.
        id: u8,
        /// Attempts made.
        attempts: u32,
    },
    /// Replies arrived but their checksums were wrong, after all retries.
    Garbled {
        /// Servo ID.
        id: u8,
        /// Attempts made.
        attempts: u32,
    },
    /// The servo answered with error bits set.
    Servo {
        /// Servo ID.
        id: u8,
        /// The bits.
        bits: ErrorBits,
    },
    /// A reply from the wrong ID or of the wrong length.
    BadReply(String),
    /// The port failed (device unplugged, permissions).
    Io(io::Error),
}

impl fmt::Display for DxlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DxlError::Timeout { id, attempts } => write!(f, "servo {id} stopped answering (no reply in {attempts} attempts)"),
            DxlError::Garbled { id, attempts } => write!(f, "servo {id}: garbled replies (bad checksums in {attempts} attempts; noise on the bus?)"),
            DxlError::Servo { id, bits } => write!(f, "servo {id} reports: {bits}"),
            DxlError::BadReply(s) => write!(f, "bad reply: {s}"),
            DxlError::Io(e) => write!(f, "serial port: {e}"),
        }
    }
}

impl std::error::Error for DxlError {}

impl From<io::Error> for DxlError {
    fn from(e: io::Error) -> Self {
        DxlError::Io(e)
    }
}

/// Counters of what happened on the bus.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BusStats {
    /// Instruction packets sent.
    pub sent: u64,
    /// Valid status packets received.
    pub received: u64,
    /// Attempts that timed out.
    pub timeouts: u64,
    /// Status frames with a bad checksum.
    pub checksum_errors: u64,
    /// Bytes skipped while resynchronising.
    pub skipped_bytes: u64,
    /// Retries made.
    pub retries: u64,
}

/// Bus settings.
#[derive(Clone, Copy, Debug)]
pub struct BusConfig {
    /// Time to wait for a status packet.
    pub timeout: Duration,
    /// Extra attempts after the first.
    pub retries: u32,
    /// The host's TX and RX are joined (half duplex without direction switching): read
    /// back and drop our own bytes after each write.
    pub discard_echo: bool,
}

impl Default for BusConfig {
    fn default() -> Self {
        Self {
            timeout: Duration::from_millis(20),
            retries: 2,
            discard_echo: false,
        }
    }
}

/// The bus master.
pub struct Bus<P: Port> {
    port: P,
    parser: Parser,
    /// Settings.
    pub config: BusConfig,
    /// Counters.
    pub stats: BusStats,
}

impl<P: Port> Bus<P> {
    /// A bus over `port`.
    pub fn new(mut port: P, config: BusConfig) -> Result<Self, DxlError> {
        port.set_timeout(Duration::from_millis(2))
            .map_err(P::io_error)?;
        Ok(Self {
            port,
            parser: Parser::default(),
            config,
            stats: BusStats::default(),
        })
    }

    /// The port.
    pub fn port_mut(&mut self) -> &mut P {
        &mut self.port
    }

    fn send(&mut self, packet: &[u8]) -> Result<(), DxlError> {
        let mut rest = packet;
        while !rest.is_empty() {
            match self.port.write(rest).map_err(P::io_error)? {
                0 => return Err(io::Error::from(io::ErrorKind::WriteZero).into()),
                n => rest = &rest[n..],
            }
        }
        self.port.flush().map_err(P::io_error)?;
        self.stats.sent += 1;
        if self.config.discard_echo {
            let mut echo = vec![0u8; packet.len()];
            let deadline = Instant::now() + self.config.timeout;
            let mut got = 0;
            while got < echo.len() && Instant::now() < deadline {
                match self.port.read(&mut echo[got..]) {
                    Ok(n) => got += n,
                    Err(e) if is_idle(&e) => {}
                    Err(e) => return Err(P::io_error(e).into()),
                }
            }
        }
        Ok(())
    }

    /// Waits for one status packet from `id`; `Ok(None)` on timeout, `Err` on I/O errors.
    fn receive(&mut self, id: u8) -> Result<Option<Result<Packet, ()>>, DxlError> {
        let deadline = Instant::now() + self.config.timeout;
        let mut buf = [0u8; 64];
        loop {
            while let Some(p) = self.parser.next_packet() {
                match p {
                    Parsed::BadChecksum(_) => {
                        self.stats.checksum_errors += 1;
                        self.sync_skipped();
                        return Ok(Some(Err(())));
                    }
                    Parsed::Packet(pkt) if pkt.id == id => {
                        self.sync_skipped();
                        self.stats.received += 1;
                        return Ok(Some(Ok(pkt)));
                    }
                    Parsed::Packet(_) => {} // another servo's late reply: skip
                }
            }
            self.sync_skipped();
            if Instant::now() >= deadline {
                return Ok(None);
            }
            match self.port.read(&mut buf) {
                Ok(0) => {}
                Ok(n) => self.parser.feed(&buf[..n]),
                Err(e) if is_idle(&e) => {}
                Err(e) => return Err(P::io_error(e).into()),
            }
        }
    }

    fn sync_skipped(&mut self) {
        self.stats.skipped_bytes = self.parser.skipped();
    }

    /// Sends an instruction and, unless it is broadcast, waits for its status, retrying
    /// on timeouts and bad checksums.
    pub fn transact(
        &mut self,
        id: u8,
        instr: Instruction,
        params: &[u8],
    ) -> Result<Option<Packet>, DxlError> {
        let packet = dynamixel::instruction(id, instr, params);
        if id == BROADCAST {
            self.send(&packet)?;
            return Ok(None);
        }
        let attempts = self.config.retries + 1;
        let mut garbled = 0;
        for attempt in 0..attempts {
            if attempt > 0 {
                self.stats.retries += 1;
                self.parser.clear();
                let _ = self.port.clear_input();
            }
            self.send(&packet)?;
            match self.receive(id)? {
                Some(Ok(pkt)) => {
                    let bits = ErrorBits(pkt.code);
                    if !bits.is_ok() {
                        return Err(DxlError::Servo { id, bits });
                    }
                    return Ok(Some(pkt));
                }
                Some(Err(())) => garbled += 1,
                None => self.stats.timeouts += 1,
            }
        }
        Err(if garbled * 2 >= attempts {
            DxlError::Garbled { id, attempts }
        } else {
            DxlError::Timeout { id, attempts }
        })
    }

    /// PING: whether servo `id` answers.
    pub fn ping(&mut self, id: u8) -> Result<(), DxlError> {
        self.transact(id, Instruction::Ping, &[]).map(|_| ())
    }

    /// READ `len` bytes at `addr`.
    pub fn read(&mut self, id: u8, addr: u8, len: u8) -> Result<Vec<u8>, DxlError> {
        let p = self
            .transact(id, Instruction::Read, &[addr, len])?
            .ok_or_else(|| DxlError::BadReply("READ to the broadcast ID".into()))?;
        if p.params.len() != len as usize {
            return Err(DxlError::BadReply(format!(
                "servo {id}: READ of {len} bytes at {addr} returned {}",
                p.params.len()
            )));
        }
        Ok(p.params)
    }

    /// READ a little-endian 16-bit value.
    pub fn read_u16(&mut self, id: u8, addr: u8) -> Result<u16, DxlError> {
        let b = self.read(id, addr, 2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    /// WRITE `data` at `addr`.
    pub fn write(&mut self, id: u8, addr: u8, data: &[u8]) -> Result<(), DxlError> {
        let mut params = vec![addr];
        params.extend_from_slice(data);
        self.transact(id, Instruction::Write, &params).map(|_| ())
    }

    /// WRITE a little-endian 16-bit value.
    pub fn write_u16(&mut self, id: u8, addr: u8, v: u16) -> Result<(), DxlError> {
        self.write(id, addr, &v.to_le_bytes())
    }

    /// REG_WRITE: stage `data` at `addr` until ACTION.
    pub fn reg_write(&mut self, id: u8, addr: u8, data: &[u8]) -> Result<(), DxlError> {
        let mut params = vec![addr];
        params.extend_from_slice(data);
        self.transact(id, Instruction::RegWrite, &params)
            .map(|_| ())
    }

    /// ACTION (usually broadcast): run the staged writes.
    pub fn action(&mut self, id: u8) -> Result<(), DxlError> {
        self.transact(id, Instruction::Action, &[]).map(|_| ())
    }

    /// SYNC WRITE of `len` bytes at `addr` (broadcast, no reply).
    pub fn sync_write(
        &mut self,
        addr: u8,
        len: u8,
        entries: &[(u8, &[u8])],
    ) -> Result<(), DxlError> {
        let packet = dynamixel::sync_write(addr, len, entries);
        self.send(&packet)
    }
}
