//! What can stop the flight binary, typed: a setting refused before any port opens, a file,
//! a port, the IMU or the lockstep clock. The binary reports it (`anyhow` only there); tests
//! match on it.
//!
//! Each message is whole (it names the setting, file or port and says why), so no variant
//! declares a `source`: `{}` and anyhow's `{:#}` print the same line.

use std::path::PathBuf;

/// Why the flight program could not start, or stopped.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A setting out of its range, or settings that disagree; the message names the
    /// configuration's section and the setting.
    #[error("{0}")]
    Setting(String),
    /// A setting refused by its table row (`controller::field`), in a section of the flight
    /// configuration.
    #[error("{section} {error}")]
    Field {
        /// The section, e.g. `[position.gains]`.
        section: &'static str,
        /// The row, its value and its range.
        error: controller::field::FieldError,
    },
    /// A file that could not be read.
    #[error("cannot read {what} {}: {error}", path.display())]
    Read {
        /// What the file is (`config`, `gains`).
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// What is wrong inside a file (its syntax or one of its settings).
    #[error("in {what} {}: {error}", path.display())]
    In {
        /// What the file is (`config`, `gains`).
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// What is wrong.
        error: Box<Error>,
    },
    /// The ESC calibration table (`[esc]`).
    #[error("[esc] {0}")]
    Esc(controller::flight::board::EscError),
    /// The flight core refused its settings as a whole.
    #[error("flight settings: {0}")]
    Core(controller::flight::CoreError),
    /// The motion-capture signing key (`[position] mocap_signing_key`).
    #[error("[position] mocap_signing_key: {0}")]
    SigningKey(crate::mocap::KeyError),
    /// A port, the motion-capture socket or the log file: opening, reading or writing it.
    #[error("{what}: {error}")]
    Port {
        /// Which, and what was being done.
        what: String,
        /// Why.
        error: std::io::Error,
    },
    /// The IMU on the I2C bus.
    #[error("IMU: {0}")]
    Imu(imu::ImuError),
    /// The SIL's lockstep clock or one of its wires stopped short.
    #[error("lockstep: {0}")]
    Lockstep(String),
    /// The flight log could not be written.
    #[error("flight log: {0}")]
    Log(csv::Error),
}

impl Error {
    /// A port error: `what` names the port and what was being done.
    pub fn port(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> Self {
        move |error| Self::Port {
            what: what.into(),
            error,
        }
    }

    /// A table row's refusal, in `section` of the flight configuration.
    pub fn field(section: &'static str) -> impl FnOnce(controller::field::FieldError) -> Self {
        move |error| Self::Field { section, error }
    }

    /// This error, found in the `what` file `path`.
    pub fn in_file(self, what: &'static str, path: &std::path::Path) -> Self {
        Self::In {
            what,
            path: path.to_path_buf(),
            error: Box::new(self),
        }
    }
}

impl From<csv::Error> for Error {
    fn from(e: csv::Error) -> Self {
        Self::Log(e)
    }
}

/// A flight-binary result.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Refuses a setting: `return Err(Error::Setting(format!(..)))`.
macro_rules! refuse {
    ($($t:tt)*) => {
        return Err($crate::error::Error::Setting(format!($($t)*)))
    };
}
pub(crate) use refuse;
