//! What can stop a simulation, a campaign or a log read, typed: a setting refused before
//! anything runs, a run that failed part-way, a file, a mission file, the parameters, or the
//! simulated vehicle. The binaries report it (`anyhow` only there); tests match on it.
//!
//! Each message is whole (it names the setting or the file and says why), so no variant
//! declares a `source`: `{}` and anyhow's `{:#}` print the same line.

use controller::flight::mission_file::LoadError;
use controller::params::ParamError;

/// Why a run, a campaign or a log read could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A scenario, a setting or a campaign spec out of its range, or settings that disagree.
    #[error("{0}")]
    Setting(String),
    /// A run that failed part-way (the plant's state or the law's output not finite).
    #[error("{0}")]
    Run(String),
    /// The parameters (of the plant or of the law) out of their ranges.
    #[error("invalid parameters: {0}")]
    Params(ParamError),
    /// A mission file that cannot be flown (its message names the file).
    #[error("{0}")]
    Mission(LoadError),
    /// The simulated vehicle refused the run's settings.
    #[error("vehicle: {0}")]
    Vehicle(vehicle::assembly::SetupError),
    /// One of the simulated vehicle's links overflowed.
    #[error("vehicle link: {0}")]
    Link(vehicle::link::LinkFull),
    /// A file or a text: opening, reading, parsing, writing or renaming it.
    #[error("{what}: {error}")]
    File {
        /// What was being done, naming the file.
        what: String,
        /// Why.
        error: Box<dyn std::error::Error + Send + Sync>,
    },
    /// An error found in a place (a file, a run, a part of a spec).
    #[error("{place}: {error}")]
    In {
        /// Where.
        place: String,
        /// What is wrong.
        error: Box<SimError>,
    },
}

impl SimError {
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

    /// The innermost error (past every [`SimError::In`]).
    pub fn innermost(&self) -> &SimError {
        match self {
            Self::In { error, .. } => error.innermost(),
            e => e,
        }
    }
}

impl From<LoadError> for SimError {
    fn from(e: LoadError) -> Self {
        Self::Mission(e)
    }
}

impl From<vehicle::assembly::SetupError> for SimError {
    fn from(e: vehicle::assembly::SetupError) -> Self {
        Self::Vehicle(e)
    }
}

impl From<vehicle::link::LinkFull> for SimError {
    fn from(e: vehicle::link::LinkFull) -> Self {
        Self::Link(e)
    }
}

/// A simulation result.
pub type Result<T, E = SimError> = std::result::Result<T, E>;

/// Says where an error happened, the way the crate's call sites read: on a [`SimError`] it
/// places it ([`SimError::within`]); on a file's or a format's error it makes a
/// [`SimError::File`].
pub(crate) trait Context<T> {
    /// With a fixed text.
    fn context(self, what: &str) -> Result<T>;
    /// With a text made only on error.
    fn with_context<S: Into<String>>(self, what: impl FnOnce() -> S) -> Result<T>;
}

impl<T> Context<T> for Result<T> {
    fn context(self, what: &str) -> Result<T> {
        self.map_err(|e| e.within(what))
    }
    fn with_context<S: Into<String>>(self, what: impl FnOnce() -> S) -> Result<T> {
        self.map_err(|e| e.within(what()))
    }
}

macro_rules! file_context {
    ($($e:ty),*) => {$(
        impl<T> Context<T> for std::result::Result<T, $e> {
            fn context(self, what: &str) -> Result<T> {
                self.map_err(|e| SimError::file(what, e))
            }
            fn with_context<S: Into<String>>(self, what: impl FnOnce() -> S) -> Result<T> {
                self.map_err(|e| SimError::file(what(), e))
            }
        }
    )*};
}
file_context!(
    std::io::Error,
    csv::Error,
    toml::de::Error,
    serde_json::Error,
    controller::params::ConfigError,
    rayon::ThreadPoolBuildError
);

/// Refuses a setting: `return Err(SimError::Setting(format!(..)))`.
macro_rules! refuse {
    ($($t:tt)*) => {
        return Err($crate::error::SimError::Setting(format!($($t)*)))
    };
}
pub(crate) use refuse;

/// Fails a run part-way: `return Err(SimError::Run(format!(..)))`.
macro_rules! fail {
    ($($t:tt)*) => {
        return Err($crate::error::SimError::Run(format!($($t)*)))
    };
}
pub(crate) use fail;
