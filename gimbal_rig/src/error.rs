//! What can stop the gimbal rig, typed: a setting or option refused before anything moves, a
//! log that is not one, a file, the servo bus, the IMU, or a tuning that cannot score. The
//! binary reports it (`anyhow` only there); tests match on it.
//!
//! Each message is whole (it names the option, `FILE:LINE` or the file, and says why), so no
//! variant declares a `source`: `{}` and anyhow's `{:#}` print the same line.

use crate::bus::DxlError;

/// Why a rig run, a tuning or a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// A setting or command-line option out of its range, or options that disagree.
    #[error("{0}")]
    Setting(String),
    /// A log (or its settings) that cannot be read as one: `FILE:LINE: what`.
    #[error("{0}")]
    Log(String),
    /// A tuning or a report that cannot score (no sample, a replay that diverged).
    #[error("{0}")]
    Tune(String),
    /// A file or device: opening, reading, writing or renaming it, or its format.
    #[error("{what}: {error}")]
    File {
        /// What was being done, naming the file.
        what: String,
        /// Why.
        error: Box<dyn std::error::Error + Send + Sync>,
    },
    /// An error found in a place (a file, a log, the run settings).
    #[error("{place}: {error}")]
    In {
        /// Where.
        place: String,
        /// What is wrong.
        error: Box<RigError>,
    },
    /// The servo bus.
    #[error("servo bus: {0}")]
    Bus(DxlError),
    /// The servo bus failed while the servos were being prepared (limits, speed, torque on);
    /// the rig then switched their torque off, or could not confirm it.
    #[error("preparing the servos: {error}; torque {}", if *torque_off { "switched off" } else { "NOT confirmed off: check the servos" })]
    Prepare {
        /// Why.
        error: DxlError,
        /// The torque-off command was acknowledged.
        torque_off: bool,
    },
    /// The IMU.
    #[error("IMU: {0}")]
    Imu(imu::ImuError),
}

impl RigError {
    /// A file error: `what` names the file and what was being done.
    pub fn file(
        what: impl Into<String>,
        error: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        Self::File {
            what: what.into(),
            error: error.into(),
        }
    }

    /// This error, found in `place`.
    pub fn within(self, place: impl Into<String>) -> Self {
        Self::In {
            place: place.into(),
            error: Box::new(self),
        }
    }
}

impl From<DxlError> for RigError {
    fn from(e: DxlError) -> Self {
        Self::Bus(e)
    }
}

impl From<imu::ImuError> for RigError {
    fn from(e: imu::ImuError) -> Self {
        Self::Imu(e)
    }
}

/// A gimbal-rig result.
pub type Result<T, E = RigError> = std::result::Result<T, E>;

/// Refuses a setting: `return Err(RigError::Setting(format!(..)))`.
macro_rules! refuse {
    ($($t:tt)*) => {
        return Err($crate::error::RigError::Setting(format!($($t)*)))
    };
}
pub(crate) use refuse;

/// Refuses a log: `return Err(RigError::Log(format!(..)))`.
macro_rules! bad_log {
    ($($t:tt)*) => {
        return Err($crate::error::RigError::Log(format!($($t)*)))
    };
}
pub(crate) use bad_log;

/// Refuses a tuning that cannot score: `return Err(RigError::Tune(format!(..)))`.
macro_rules! no_score {
    ($($t:tt)*) => {
        return Err($crate::error::RigError::Tune(format!($($t)*)))
    };
}
pub(crate) use no_score;
