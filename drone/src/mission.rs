//! Mission files: the one mission format (`controller::flight::mission_file`, described in
//! docs/position-flight.md), read from disk here.

use controller::flight::mission_file::{self, MissionFileError};
pub use controller::flight::mission_file::{
    LoadError, MAX_ALTITUDE_M, MAX_FILE_BYTES, MIN_ALTITUDE_M,
};
pub use controller::flight::Mission;
use controller::position::PositionGains;
use std::path::Path;

/// Parses and checks a mission against gravity `g` and the position law's limits.
pub fn from_toml_str(
    text: &str,
    g: f64,
    gains: &PositionGains,
) -> Result<Mission, MissionFileError> {
    mission_file::from_toml_str(text, g, gains)
}

/// Reads and checks a mission file ([`mission_file::load`]); errors name the file and the
/// field. A file larger than [`MAX_FILE_BYTES`] is refused before it is read.
pub fn load(path: &Path, g: f64, gains: &PositionGains) -> Result<Mission, LoadError> {
    mission_file::load(path, g, gains)
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_file_too_large_is_refused_before_it_is_read() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.toml");
        std::fs::write(&path, "#".repeat(super::MAX_FILE_BYTES + 1)).unwrap();
        let gains = controller::position::PositionGains::default();
        let e = format!("{:#}", super::load(&path, 9.8, &gains).unwrap_err());
        assert!(e.contains("big.toml") && e.contains("bytes"), "{e}");
    }
}
