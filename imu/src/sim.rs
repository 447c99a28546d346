//! A simulated LSM9DS1 at register level: two register files (accelerometer/gyro and
//! magnetometer) with the real WHO_AM_I values and control registers. The full-scale bits
//! the driver writes decide how values are quantised to int16 counts. Output registers
//! are refreshed from a sample source on each read of OUT_X_L_G, and one sample serves
//! the gyro, accelerometer and magnetometer reads that follow it.

use crate::{AxisMap, BusError, ACCEL_FS, AG_ADDR, G0, GYRO_FS, MAG_FS, M_ADDR};
use embedded_hal::i2c::{ErrorKind, ErrorType, I2c, NoAcknowledgeSource, Operation};

/// What the simulated part senses, in its own accelerometer axes: specific force (m/s^2),
/// rate (rad/s), field (gauss).
pub type Source = Box<dyn FnMut() -> ([f64; 3], [f64; 3], [f64; 3]) + Send>;

/// The simulated device (both parts) on its own bus.
pub struct SimLsm9ds1 {
    ag: [u8; 256],
    m: [u8; 256],
    source: Source,
    /// How the physical magnetometer axes relate to the accelerometer's (`mag_part =
    /// map.inverse().apply(mag_in_accel_axes)`); the driver's `mag_axes` must match it.
    pub mag_axes: AxisMap,
    /// After this many transactions the device stops answering (an unplugged cable).
    pub fail_after: Option<usize>,
    transactions: usize,
}

fn fs_scale(table: &[(u32, u8, f64)], code: u8) -> f64 {
    table
        .iter()
        .find(|t| t.1 == code)
        .map(|t| t.2)
        .unwrap_or(table[0].2)
}

fn counts(x: f64) -> [u8; 2] {
    (x.round().clamp(i16::MIN as f64, i16::MAX as f64) as i16).to_le_bytes()
}

impl SimLsm9ds1 {
    /// A device answering with samples from `source`.
    pub fn new(source: Source) -> Self {
        let mut ag = [0u8; 256];
        let mut m = [0u8; 256];
        ag[crate::WHO_AM_I as usize] = crate::WHO_AM_I_AG;
        m[crate::WHO_AM_I as usize] = crate::WHO_AM_I_M;
        m[crate::CTRL_REG3_M as usize] = 0x03; // power-down until configured, as the part
        Self {
            ag,
            m,
            source,
            mag_axes: crate::Config::default().mag_axes,
            fail_after: None,
            transactions: 0,
        }
    }

    /// A register of the accelerometer/gyroscope part.
    pub fn ag_register(&self, reg: u8) -> u8 {
        self.ag[reg as usize]
    }

    /// A register of the magnetometer part.
    pub fn m_register(&self, reg: u8) -> u8 {
        self.m[reg as usize]
    }

    fn refresh(&mut self) {
        let (acc, gyro, mag) = (self.source)();
        let xl = fs_scale(
            &ACCEL_FS,
            (self.ag[crate::CTRL_REG6_XL as usize] >> 3) & 0b11,
        ) * 1e-3
            * G0;
        let g = (fs_scale(&GYRO_FS, (self.ag[crate::CTRL_REG1_G as usize] >> 3) & 0b11) * 1e-3)
            .to_radians();
        let mg = fs_scale(&MAG_FS, (self.m[crate::CTRL_REG2_M as usize] >> 5) & 0b11) * 1e-3;
        let mag_part = self.mag_axes.inverse().apply(mag);
        for i in 0..3 {
            let a = crate::OUT_X_L_XL as usize + 2 * i;
            self.ag[a..a + 2].copy_from_slice(&counts(acc[i] / xl));
            let r = crate::OUT_X_L_G as usize + 2 * i;
            self.ag[r..r + 2].copy_from_slice(&counts(gyro[i] / g));
            let k = crate::OUT_X_L_M as usize + 2 * i;
            // in power-down (MD = 11 or 10) the magnetometer does not update
            if self.m[crate::CTRL_REG3_M as usize] & 0b11 == 0 {
                self.m[k..k + 2].copy_from_slice(&counts(mag_part[i] / mg));
            }
        }
    }

    fn tick(&mut self) -> Result<(), BusError> {
        self.transactions += 1;
        match self.fail_after {
            Some(n) if self.transactions > n => Err(BusError::new(
                ErrorKind::NoAcknowledge(NoAcknowledgeSource::Address),
                "simulated LSM9DS1: no acknowledge (device unplugged)",
            )),
            _ => Ok(()),
        }
    }

    fn regs(&mut self, addr: u8) -> Result<&mut [u8; 256], BusError> {
        match addr {
            AG_ADDR => Ok(&mut self.ag),
            M_ADDR => Ok(&mut self.m),
            other => Err(BusError::new(
                ErrorKind::NoAcknowledge(NoAcknowledgeSource::Address),
                format!("no device acknowledges at 0x{other:02X}"),
            )),
        }
    }

    /// A write: the register address, then values written from it on (the part
    /// auto-increments).
    fn write_regs(&mut self, addr: u8, data: &[u8]) -> Result<u8, BusError> {
        let (reg, vals) = data
            .split_first()
            .ok_or_else(|| BusError::new(ErrorKind::Other, "empty write"))?;
        let regs = self.regs(addr)?;
        for (k, v) in vals.iter().enumerate() {
            regs[((*reg as usize & 0x7F) + k) & 0xFF] = *v;
        }
        Ok(*reg)
    }

    /// A read after the register address `reg` (a repeated start).
    fn read_regs(&mut self, addr: u8, reg: u8, rd: &mut [u8]) -> Result<(), BusError> {
        if addr == AG_ADDR && reg == crate::OUT_X_L_G {
            self.refresh();
        }
        let regs = self.regs(addr)?;
        // the magnetometer auto-increments only with bit 7 set in the address
        let inc = addr == AG_ADDR || reg & crate::MAG_AUTO_INCREMENT != 0;
        let base = (reg & 0x7F) as usize;
        for (k, b) in rd.iter_mut().enumerate() {
            *b = regs[if inc { (base + k) & 0xFF } else { base }];
        }
        Ok(())
    }
}

impl ErrorType for SimLsm9ds1 {
    type Error = BusError;
}

/// The two transactions the part answers: a write (register address and values), and a
/// write of the register address followed by a read with a repeated start.
impl I2c for SimLsm9ds1 {
    fn transaction(&mut self, addr: u8, ops: &mut [Operation<'_>]) -> Result<(), BusError> {
        self.tick()?;
        let mut reg = None;
        for op in ops {
            match op {
                Operation::Write(data) => reg = Some(self.write_regs(addr, data)?),
                Operation::Read(buf) => {
                    let r = reg.ok_or_else(|| {
                        BusError::new(ErrorKind::Other, "a read without a register address")
                    })?;
                    self.read_regs(addr, r, buf)?;
                }
            }
        }
        Ok(())
    }
}
