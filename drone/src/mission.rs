//! Mission files: the one mission format (`controller::flight::mission_file`, described in
//! docs/position-flight.md), read from disk here.

use anyhow::{bail, Context, Result};
use controller::flat::MAX_WAYPOINTS;
use controller::flight::mission_file;
pub use controller::flight::mission_file::{MAX_ALTITUDE_M, MAX_FILE_BYTES, MIN_ALTITUDE_M};
pub use controller::flight::Mission;
use controller::position::PositionGains;
use std::path::Path;

/// Parses and checks a mission against gravity `g` and the position law's limits.
pub fn from_toml_str(text: &str, g: f64, gains: &PositionGains) -> Result<Mission> {
    Ok(mission_file::from_toml_str(text, g, gains)?)
}

/// Reads and checks a mission file; errors name the file and the field. A file larger
/// than [`MAX_FILE_BYTES`] is refused before it is read.
pub fn load(path: &Path, g: f64, gains: &PositionGains) -> Result<Mission> {
    let size = std::fs::metadata(path)
        .with_context(|| format!("cannot read mission {}", path.display()))?
        .len();
    if size > MAX_FILE_BYTES as u64 {
        bail!(
            "mission {}: {size} bytes, more than a mission file's {MAX_FILE_BYTES} (at most {MAX_WAYPOINTS} waypoints)",
            path.display()
        );
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read mission {}", path.display()))?;
    from_toml_str(&text, g, gains).with_context(|| format!("in mission {}", path.display()))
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
