//! LSM9DS1 9-axis IMU driver (accelerometer + gyroscope at one I2C address, magnetometer
//! at another), shared by the gimbal rig and the flight binary.
//!
//! - [`Lsm9ds1`] works over any embedded-hal 1.0 [`I2c`] bus: WHO_AM_I checks, output data
//!   rate and full-scale configuration, burst reads of the three vectors, conversion to SI
//!   (m/s^2, rad/s) and gauss, and a configurable signed axis permutation for the
//!   magnetometer (the sources disagree on its axes; docs/hardware.md 2) and for the whole
//!   IMU-to-body mounting. Its errors are [`Error<E>`], `E` the bus's own.
//! - [`linux::open`]: `/dev/i2c-N` on the Pi through linux-embedded-hal's `I2cdev` (the
//!   i2c-dev `I2C_RDWR` ioctl, one transaction per write-read).
//! - [`sim::SimLsm9ds1`]: a register-level simulated device on its own simulated bus.
//! - [`DynI2c`]: any of them behind one type ([`BusError`] for the errors), for a program
//!   that picks its bus at run time.
//!
//! Register facts: ST datasheet DocID025715, SparkFun_LSM9DS1_Arduino_Library.

#![forbid(unsafe_code)]

#[cfg(target_os = "linux")]
pub mod linux;
pub mod sim;

pub use embedded_hal::i2c::I2c;
use embedded_hal::i2c::{ErrorKind, ErrorType, Operation};
use std::fmt;

/// Accelerometer/gyroscope I2C address (SparkFun default; 0x6A with SDO_AG low).
pub const AG_ADDR: u8 = 0x6B;
/// Magnetometer I2C address (SparkFun default; 0x1C with SDO_M low).
pub const M_ADDR: u8 = 0x1E;
/// WHO_AM_I register (both parts).
pub const WHO_AM_I: u8 = 0x0F;
/// WHO_AM_I value of the accelerometer/gyroscope.
pub const WHO_AM_I_AG: u8 = 0x68;
/// WHO_AM_I value of the magnetometer.
pub const WHO_AM_I_M: u8 = 0x3D;
/// CTRL_REG1_G: ODR_G[7:5] FS_G[4:3] BW_G[1:0].
pub const CTRL_REG1_G: u8 = 0x10;
/// OUT_X_L_G: gyro X, Y, Z as int16 little endian.
pub const OUT_X_L_G: u8 = 0x18;
/// CTRL_REG6_XL: ODR_XL[7:5] FS_XL[4:3].
pub const CTRL_REG6_XL: u8 = 0x20;
/// CTRL_REG8: BDU (bit 6), IF_ADD_INC (bit 2).
pub const CTRL_REG8: u8 = 0x22;
/// OUT_X_L_XL: accelerometer X, Y, Z as int16 little endian.
pub const OUT_X_L_XL: u8 = 0x28;
/// CTRL_REG1_M: TEMP_COMP OM[6:5] DO[4:2].
pub const CTRL_REG1_M: u8 = 0x20;
/// CTRL_REG2_M: FS[6:5].
pub const CTRL_REG2_M: u8 = 0x21;
/// CTRL_REG3_M: MD[1:0] (00 continuous).
pub const CTRL_REG3_M: u8 = 0x22;
/// CTRL_REG4_M: OMZ[3:2].
pub const CTRL_REG4_M: u8 = 0x23;
/// OUT_X_L_M: magnetometer X, Y, Z as int16 little endian.
pub const OUT_X_L_M: u8 = 0x28;
/// Auto-increment flag ORed into the magnetometer's register address for burst reads.
pub const MAG_AUTO_INCREMENT: u8 = 0x80;

/// Standard gravity used to convert g to m/s^2.
pub const G0: f64 = 9.806_65;

/// Driver errors; `E` is the bus's error.
#[derive(Debug)]
pub enum Error<E> {
    /// The bus transaction failed (device gone, cable unplugged, permission).
    Bus(E),
    /// A part answered with the wrong WHO_AM_I value.
    WrongDevice {
        /// Which part.
        part: &'static str,
        /// Its address.
        addr: u8,
        /// Expected value.
        expected: u8,
        /// What it said.
        found: u8,
    },
    /// A configuration value is not one the part supports.
    Config(String),
}

impl<E: fmt::Display> fmt::Display for Error<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Bus(e) => write!(f, "I2C: {e}"),
            Error::WrongDevice { part, addr, expected, found } => write!(
                f,
                "LSM9DS1 {part} at 0x{addr:02X}: WHO_AM_I = 0x{found:02X}, expected 0x{expected:02X} (wrong address or not an LSM9DS1)"
            ),
            Error::Config(e) => write!(f, "LSM9DS1 configuration: {e}"),
        }
    }
}

impl<E: fmt::Debug + fmt::Display> std::error::Error for Error<E> {}

/// A bus error of any bus: its embedded-hal kind and its own words.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BusError {
    /// What kind of failure.
    pub kind: ErrorKind,
    /// The bus's message.
    pub message: String,
}

impl BusError {
    /// An error of `kind` saying `message`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }
}

impl fmt::Display for BusError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for BusError {}

impl embedded_hal::i2c::Error for BusError {
    fn kind(&self) -> ErrorKind {
        self.kind
    }
}

/// The driver over a bus chosen at run time.
pub type ImuError = Error<BusError>;

/// Any [`I2c`] bus behind one type, its errors as [`BusError`].
pub struct DynI2c(Box<dyn I2c<Error = BusError> + Send>);

struct Erased<B>(B);

impl<B: I2c> ErrorType for Erased<B> {
    type Error = BusError;
}

fn erase<E: embedded_hal::i2c::Error + fmt::Display>(e: E) -> BusError {
    BusError::new(e.kind(), e.to_string())
}

impl<B: I2c> I2c for Erased<B>
where
    B::Error: fmt::Display,
{
    fn transaction(
        &mut self,
        address: u8,
        operations: &mut [Operation<'_>],
    ) -> Result<(), BusError> {
        self.0.transaction(address, operations).map_err(erase)
    }
    fn write(&mut self, address: u8, write: &[u8]) -> Result<(), BusError> {
        self.0.write(address, write).map_err(erase)
    }
    fn write_read(&mut self, address: u8, write: &[u8], read: &mut [u8]) -> Result<(), BusError> {
        self.0.write_read(address, write, read).map_err(erase)
    }
}

impl DynI2c {
    /// `bus` behind the one type.
    pub fn new<B>(bus: B) -> Self
    where
        B: I2c + Send + 'static,
        B::Error: fmt::Display,
    {
        Self(Box::new(Erased(bus)))
    }
}

impl ErrorType for DynI2c {
    type Error = BusError;
}

impl I2c for DynI2c {
    fn transaction(
        &mut self,
        address: u8,
        operations: &mut [Operation<'_>],
    ) -> Result<(), BusError> {
        self.0.transaction(address, operations)
    }
    fn write(&mut self, address: u8, write: &[u8]) -> Result<(), BusError> {
        self.0.write(address, write)
    }
    fn write_read(&mut self, address: u8, write: &[u8], read: &mut [u8]) -> Result<(), BusError> {
        self.0.write_read(address, write, read)
    }
}

/// A signed axis permutation: output axis `i` is `sign[i] * input[axis[i]]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AxisMap {
    /// Source axis of each output axis.
    pub axis: [usize; 3],
    /// Sign of each output axis.
    pub sign: [i8; 3],
}

impl AxisMap {
    /// The identity mapping.
    pub const IDENTITY: AxisMap = AxisMap {
        axis: [0, 1, 2],
        sign: [1, 1, 1],
    };

    /// Parses `"x,y,z"`-style specifications such as `"-x,y,z"` or `"-y,-x,z"`.
    pub fn parse(s: &str) -> Result<AxisMap, ImuError> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let bad = || {
            Error::Config(format!(
                "axis map {s:?}: expected three of x, y, z with optional signs, e.g. \"-x,y,z\""
            ))
        };
        if parts.len() != 3 {
            return Err(bad());
        }
        let mut m = AxisMap::IDENTITY;
        let mut seen = [false; 3];
        for (i, p) in parts.iter().enumerate() {
            let (sign, name) = match p.strip_prefix('-') {
                Some(n) => (-1, n),
                None => (1, p.strip_prefix('+').unwrap_or(p)),
            };
            let a = match name {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                _ => return Err(bad()),
            };
            if seen[a] {
                return Err(bad());
            }
            seen[a] = true;
            m.axis[i] = a;
            m.sign[i] = sign;
        }
        Ok(m)
    }

    /// Applies the mapping.
    pub fn apply(&self, v: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| self.sign[i] as f64 * v[self.axis[i]])
    }

    /// The mapping's inverse (`inverse().apply(apply(v)) == v`).
    pub fn inverse(&self) -> AxisMap {
        let mut m = AxisMap::IDENTITY;
        for i in 0..3 {
            m.axis[self.axis[i]] = i;
            m.sign[self.axis[i]] = self.sign[i];
        }
        m
    }
}

impl fmt::Display for AxisMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names = ["x", "y", "z"];
        let parts: Vec<String> = (0..3)
            .map(|i| {
                format!(
                    "{}{}",
                    if self.sign[i] < 0 { "-" } else { "" },
                    names[self.axis[i]]
                )
            })
            .collect();
        f.write_str(&parts.join(","))
    }
}

/// Accelerometer full scale (g).
pub const ACCEL_FS: [(u32, u8, f64); 4] = [
    (2, 0b00, 0.061),
    (4, 0b10, 0.122),
    (8, 0b11, 0.244),
    (16, 0b01, 0.732),
];
/// Gyroscope full scale (dps), code, mdps/LSB.
pub const GYRO_FS: [(u32, u8, f64); 3] = [(245, 0b00, 8.75), (500, 0b01, 17.5), (2000, 0b11, 70.0)];
/// Magnetometer full scale (gauss), code, mgauss/LSB.
pub const MAG_FS: [(u32, u8, f64); 4] = [
    (4, 0b00, 0.14),
    (8, 0b01, 0.29),
    (12, 0b10, 0.43),
    (16, 0b11, 0.58),
];
/// Accelerometer/gyro output data rates (Hz) for ODR codes 1..6 (gyro; accel has 10/50 at 1, 2).
pub const AG_ODR_HZ: [f64; 6] = [14.9, 59.5, 119.0, 238.0, 476.0, 952.0];
/// Magnetometer output data rates (Hz) for DO codes 0..7.
pub const MAG_ODR_HZ: [f64; 8] = [0.625, 1.25, 2.5, 5.0, 10.0, 20.0, 40.0, 80.0];

/// Driver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Accelerometer/gyroscope address.
    pub ag_addr: u8,
    /// Magnetometer address.
    pub m_addr: u8,
    /// Accelerometer full scale (2, 4, 8 or 16 g).
    pub accel_fs_g: u32,
    /// Gyroscope full scale (245, 500 or 2000 dps).
    pub gyro_fs_dps: u32,
    /// Magnetometer full scale (4, 8, 12 or 16 gauss).
    pub mag_fs_gauss: u32,
    /// Accelerometer/gyro ODR code 1..=6 (14.9 .. 952 Hz).
    pub ag_odr: u8,
    /// Magnetometer DO code 0..=7 (0.625 .. 80 Hz).
    pub mag_odr: u8,
    /// Magnetometer axes in accelerometer axes.
    pub mag_axes: AxisMap,
    /// Accelerometer/gyro axes in body axes (the mounting), applied to all three sensors.
    pub body_axes: AxisMap,
}

impl Default for Config {
    /// +/-4 g, 500 dps, 4 gauss, 238 Hz accelerometer/gyro, 80 Hz magnetometer; the
    /// magnetometer's x axis opposite the accelerometer's (PX4's reading, hardware.md 2).
    fn default() -> Self {
        Self {
            ag_addr: AG_ADDR,
            m_addr: M_ADDR,
            accel_fs_g: 4,
            gyro_fs_dps: 500,
            mag_fs_gauss: 4,
            ag_odr: 4,
            mag_odr: 7,
            mag_axes: AxisMap {
                axis: [0, 1, 2],
                sign: [-1, 1, 1],
            },
            body_axes: AxisMap::IDENTITY,
        }
    }
}

fn lookup<E>(table: &[(u32, u8, f64)], v: u32, what: &str) -> Result<(u8, f64), Error<E>> {
    table
        .iter()
        .find(|(fs, _, _)| *fs == v)
        .map(|(_, c, s)| (*c, *s))
        .ok_or_else(|| {
            let opts: Vec<String> = table.iter().map(|t| t.0.to_string()).collect();
            Error::Config(format!(
                "{what} full scale {v} not supported (choose {})",
                opts.join(", ")
            ))
        })
}

/// One reading in SI units (magnetometer in gauss), body axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// Specific force (m/s^2).
    pub acc: [f64; 3],
    /// Angular rate (rad/s).
    pub gyro: [f64; 3],
    /// Magnetic field (gauss).
    pub mag: [f64; 3],
}

/// Raw counts `(acc, gyro, mag)` as read from the output registers.
pub type RawCounts = ([f64; 3], [f64; 3], [f64; 3]);

/// The LSM9DS1 driver over any embedded-hal 1.0 [`I2c`] bus.
pub struct Lsm9ds1<B: I2c> {
    bus: B,
    cfg: Config,
    accel_scale: f64,
    gyro_scale: f64,
    mag_scale: f64,
}

fn le3(b: &[u8; 6]) -> [f64; 3] {
    [0, 1, 2].map(|i| i16::from_le_bytes([b[2 * i], b[2 * i + 1]]) as f64)
}

impl<B: I2c> Lsm9ds1<B> {
    /// Checks both WHO_AM_I registers and configures the part.
    pub fn new(mut bus: B, cfg: Config) -> Result<Self, Error<B::Error>> {
        let (xl_code, xl_mg) = lookup(&ACCEL_FS, cfg.accel_fs_g, "accelerometer")?;
        let (g_code, g_mdps) = lookup(&GYRO_FS, cfg.gyro_fs_dps, "gyroscope")?;
        let (m_code, m_mgauss) = lookup(&MAG_FS, cfg.mag_fs_gauss, "magnetometer")?;
        if !(1..=6).contains(&cfg.ag_odr) {
            return Err(Error::Config(format!(
                "accelerometer/gyro ODR code {} (use 1..=6)",
                cfg.ag_odr
            )));
        }
        if cfg.mag_odr > 7 {
            return Err(Error::Config(format!(
                "magnetometer ODR code {} (use 0..=7)",
                cfg.mag_odr
            )));
        }
        for (part, addr, expected) in [
            ("accelerometer/gyroscope", cfg.ag_addr, WHO_AM_I_AG),
            ("magnetometer", cfg.m_addr, WHO_AM_I_M),
        ] {
            let mut id = [0u8];
            bus.write_read(addr, &[WHO_AM_I], &mut id)
                .map_err(Error::Bus)?;
            if id[0] != expected {
                return Err(Error::WrongDevice {
                    part,
                    addr,
                    expected,
                    found: id[0],
                });
            }
        }
        for (addr, reg, value) in [
            (cfg.ag_addr, CTRL_REG8, 0x44), // BDU + IF_ADD_INC
            (cfg.ag_addr, CTRL_REG1_G, (cfg.ag_odr << 5) | (g_code << 3)),
            (
                cfg.ag_addr,
                CTRL_REG6_XL,
                (cfg.ag_odr << 5) | (xl_code << 3),
            ),
            // temperature compensation, ultra-high performance
            (
                cfg.m_addr,
                CTRL_REG1_M,
                0x80 | (0b11 << 5) | (cfg.mag_odr << 2),
            ),
            (cfg.m_addr, CTRL_REG2_M, m_code << 5),
            (cfg.m_addr, CTRL_REG3_M, 0x00), // continuous conversion
            (cfg.m_addr, CTRL_REG4_M, 0b11 << 2), // z ultra-high performance
        ] {
            bus.write(addr, &[reg, value]).map_err(Error::Bus)?;
        }
        Ok(Self {
            bus,
            cfg,
            accel_scale: xl_mg * 1e-3 * G0,
            gyro_scale: (g_mdps * 1e-3).to_radians(),
            mag_scale: m_mgauss * 1e-3,
        })
    }

    /// The settings.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// The raw int16 counts `(acc, gyro, mag)` in the part's own axes.
    pub fn read_raw(&mut self) -> Result<RawCounts, Error<B::Error>> {
        let (mut a, mut g, mut m) = ([0u8; 6], [0u8; 6], [0u8; 6]);
        let (ag, mag) = (self.cfg.ag_addr, self.cfg.m_addr);
        let bus = &mut self.bus;
        bus.write_read(ag, &[OUT_X_L_G], &mut g)
            .map_err(Error::Bus)?;
        bus.write_read(ag, &[OUT_X_L_XL], &mut a)
            .map_err(Error::Bus)?;
        bus.write_read(mag, &[OUT_X_L_M | MAG_AUTO_INCREMENT], &mut m)
            .map_err(Error::Bus)?;
        Ok((le3(&a), le3(&g), le3(&m)))
    }

    /// One reading in SI units, in body axes.
    pub fn read(&mut self) -> Result<Reading, Error<B::Error>> {
        let (a, g, m) = self.read_raw()?;
        let b = &self.cfg.body_axes;
        Ok(Reading {
            acc: b.apply(a.map(|x| x * self.accel_scale)),
            gyro: b.apply(g.map(|x| x * self.gyro_scale)),
            mag: b.apply(self.cfg.mag_axes.apply(m.map(|x| x * self.mag_scale))),
        })
    }

    /// Gives the bus back.
    pub fn release(self) -> B {
        self.bus
    }
}

/// Counts per unit: accelerometer LSB per (m/s^2), gyro LSB per (rad/s), mag LSB per gauss.
pub fn sensitivities(cfg: &Config) -> Result<(f64, f64, f64), ImuError> {
    let (_, xl) = lookup(&ACCEL_FS, cfg.accel_fs_g, "accelerometer")?;
    let (_, g) = lookup(&GYRO_FS, cfg.gyro_fs_dps, "gyroscope")?;
    let (_, m) = lookup(&MAG_FS, cfg.mag_fs_gauss, "magnetometer")?;
    Ok((
        1.0 / (xl * 1e-3 * G0),
        1.0 / (g * 1e-3).to_radians(),
        1.0 / (m * 1e-3),
    ))
}
