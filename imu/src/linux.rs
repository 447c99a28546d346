//! `/dev/i2c-N` on Linux (the Raspberry Pi's `/dev/i2c-1`) through linux-embedded-hal's
//! `I2cdev`: each write-read is one i2c-dev `I2C_RDWR` transaction with a repeated start, so
//! no other bus master can interleave. The ioctl and its `unsafe` are linux-embedded-hal's
//! (and i2cdev's); this crate has none.

use crate::{BusError, DynI2c, Error};
use embedded_hal::i2c::ErrorKind;
pub use linux_embedded_hal::I2cdev;

/// Opens the bus device, e.g. `/dev/i2c-1` on a Raspberry Pi.
pub fn open(path: &str) -> Result<I2cdev, Error<BusError>> {
    I2cdev::new(path).map_err(|e| {
        Error::Bus(BusError::new(
            ErrorKind::Other,
            format!("cannot open {path}: {e} (is i2c enabled, and do you have access?)"),
        ))
    })
}

/// Opens the bus device behind [`DynI2c`], its errors naming the device.
pub fn open_dyn(path: &str) -> Result<DynI2c, Error<BusError>> {
    Ok(DynI2c::new(Named {
        bus: open(path)?,
        path: path.to_string(),
    }))
}

/// A bus whose errors say which device they came from.
struct Named {
    bus: I2cdev,
    path: String,
}

impl embedded_hal::i2c::ErrorType for Named {
    type Error = BusError;
}

impl embedded_hal::i2c::I2c for Named {
    fn transaction(
        &mut self,
        address: u8,
        operations: &mut [embedded_hal::i2c::Operation<'_>],
    ) -> Result<(), BusError> {
        use embedded_hal::i2c::Error as _;
        self.bus.transaction(address, operations).map_err(|e| {
            BusError::new(
                e.kind(),
                format!("{}: transfer to 0x{address:02X} failed: {e}", self.path),
            )
        })
    }
}
