//! What can stop a SIL run, typed (the binary reports it; tests match on it).

use std::path::PathBuf;

/// Why a SIL run could not start, or stopped.
#[derive(Debug, thiserror::Error)]
pub enum SilError {
    /// A run setting out of its range, or settings that disagree; the message names them.
    #[error("{0}")]
    Setting(String),
    /// The flight configuration's board maps (its `[esc]` table).
    #[error("flight configuration: {0}")]
    Config(String),
    /// The vehicle assembly refused the run's settings.
    #[error("vehicle: {0}")]
    Vehicle(#[from] vehicle::assembly::SetupError),
    /// The servo bus or another of the vehicle's links overflowed.
    #[error("vehicle link: {0}")]
    Link(#[from] vehicle::link::LinkFull),
    /// An output file or folder.
    #[error("cannot create {path}: {source}")]
    Output {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The truth log could not be written.
    #[error("cannot write truth.csv: {0}")]
    Truth(#[from] csv::Error),
    /// A pseudo-terminal, the motion-capture socket or the clock stream.
    #[error("{what}: {source}")]
    Wire {
        /// Which.
        what: &'static str,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The flight program could not be started (or none was given).
    #[error("cannot start the flight program {program:?}: {source}")]
    Spawn {
        /// The program.
        program: String,
        /// Why.
        #[source]
        source: std::io::Error,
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

/// A SIL result.
pub type Result<T, E = SilError> = std::result::Result<T, E>;
