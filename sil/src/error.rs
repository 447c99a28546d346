//! What can stop a SIL run, typed (the binary reports it; tests match on it).
//!
//! Each message is whole, so no variant declares a `source`: `{}` and anyhow's `{:#}` print
//! the same line (a declared source would be printed twice).

use std::path::PathBuf;

/// Why a SIL run could not start, or stopped.
#[derive(Debug, thiserror::Error)]
pub enum SilError {
    /// A run setting out of its range, or settings that disagree; the message names them.
    #[error("{0}")]
    Setting(String),
    /// The flight configuration (its `[esc]` table, for the board's maps).
    #[error("flight configuration: {0}")]
    Config(drone::error::Error),
    /// The vehicle assembly refused the run's settings.
    #[error("vehicle: {0}")]
    Vehicle(vehicle::assembly::SetupError),
    /// The servo bus or another of the vehicle's links overflowed.
    #[error("vehicle link: {0}")]
    Link(vehicle::link::LinkFull),
    /// An output file or folder.
    #[error("cannot create {}: {error}", path.display())]
    Output {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The truth log could not be written.
    #[error("cannot write truth.csv: {0}")]
    Truth(csv::Error),
    /// A pseudo-terminal, the motion-capture socket or the clock stream.
    #[error("{what}: {error}")]
    Wire {
        /// Which.
        what: &'static str,
        /// Why.
        error: std::io::Error,
    },
    /// The flight program could not be started (or none was given).
    #[error("cannot start the flight program {program:?}: {error}")]
    Spawn {
        /// The program.
        program: String,
        /// Why.
        error: std::io::Error,
    },
    /// Lockstep: the flight program sent no command for 20 s.
    #[error("lockstep: no command from the flight program for 20 s at t = {t} s")]
    NoCommand {
        /// Simulated time (s).
        t: f64,
    },
    /// The flight program exited before the run's end.
    #[error("the flight program exited early ({status}): {stderr}")]
    ExitedEarly {
        /// Its exit status.
        status: std::process::ExitStatus,
        /// What it wrote to stderr.
        stderr: String,
    },
}

impl From<vehicle::assembly::SetupError> for SilError {
    fn from(e: vehicle::assembly::SetupError) -> Self {
        Self::Vehicle(e)
    }
}

impl From<vehicle::link::LinkFull> for SilError {
    fn from(e: vehicle::link::LinkFull) -> Self {
        Self::Link(e)
    }
}

impl From<csv::Error> for SilError {
    fn from(e: csv::Error) -> Self {
        Self::Truth(e)
    }
}

/// A SIL result.
pub type Result<T, E = SilError> = std::result::Result<T, E>;
