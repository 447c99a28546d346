//! `/dev/i2c-N` through the Linux i2c-dev interface: one `I2C_RDWR` ioctl per transaction
//! (write, or write + repeated-start read), so no other bus master can interleave.

use crate::{I2cBus, ImuError};
use std::ffi::CString;

const I2C_RDWR: libc::c_ulong = 0x0707;
const I2C_M_RD: u16 = 0x0001;

#[repr(C)]
struct I2cMsg {
    addr: u16,
    flags: u16,
    len: u16,
    buf: *mut u8,
}

#[repr(C)]
struct I2cRdwrIoctlData {
    msgs: *mut I2cMsg,
    nmsgs: u32,
}

/// An open `/dev/i2c-N`.
pub struct LinuxI2c {
    fd: libc::c_int,
    path: String,
}

impl LinuxI2c {
    /// Opens the bus device, e.g. `/dev/i2c-1` on a Raspberry Pi.
    pub fn open(path: &str) -> Result<Self, ImuError> {
        let c = CString::new(path)
            .map_err(|_| ImuError::Bus(format!("{path:?}: path contains NUL")))?;
        // SAFETY: `c` is a valid NUL-terminated path; open has no other preconditions.
        let fd = unsafe { libc::open(c.as_ptr(), libc::O_RDWR | libc::O_CLOEXEC) };
        if fd < 0 {
            let e = std::io::Error::last_os_error();
            return Err(ImuError::Bus(format!(
                "cannot open {path}: {e} (is i2c enabled, and do you have access?)"
            )));
        }
        Ok(Self {
            fd,
            path: path.to_string(),
        })
    }

    fn transfer(&mut self, msgs: &mut [I2cMsg]) -> Result<(), ImuError> {
        let mut data = I2cRdwrIoctlData {
            msgs: msgs.as_mut_ptr(),
            nmsgs: msgs.len() as u32,
        };
        // SAFETY: `data` points to `msgs.len()` valid i2c_msg structs whose buffers are live
        // for the duration of the call with the lengths given; the fd is open.
        let r = unsafe { libc::ioctl(self.fd, I2C_RDWR as _, &mut data as *mut I2cRdwrIoctlData) };
        if r < 0 {
            let e = std::io::Error::last_os_error();
            return Err(ImuError::Bus(format!(
                "{}: transfer to 0x{:02X} failed: {e}",
                self.path, msgs[0].addr
            )));
        }
        Ok(())
    }
}

impl I2cBus for LinuxI2c {
    fn write(&mut self, addr: u8, data: &[u8]) -> Result<(), ImuError> {
        let mut buf = data.to_vec();
        let mut msgs = [I2cMsg {
            addr: addr as u16,
            flags: 0,
            len: buf.len() as u16,
            buf: buf.as_mut_ptr(),
        }];
        self.transfer(&mut msgs)
    }

    fn write_read(&mut self, addr: u8, wr: &[u8], rd: &mut [u8]) -> Result<(), ImuError> {
        let mut w = wr.to_vec();
        let mut msgs = [
            I2cMsg {
                addr: addr as u16,
                flags: 0,
                len: w.len() as u16,
                buf: w.as_mut_ptr(),
            },
            I2cMsg {
                addr: addr as u16,
                flags: I2C_M_RD,
                len: rd.len() as u16,
                buf: rd.as_mut_ptr(),
            },
        ];
        self.transfer(&mut msgs)
    }
}

impl Drop for LinuxI2c {
    fn drop(&mut self) {
        // SAFETY: `fd` was returned by open and is closed exactly once here.
        unsafe { libc::close(self.fd) };
    }
}
