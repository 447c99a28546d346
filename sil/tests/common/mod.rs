//! Shared by the SIL tests: reading the logs by column name.

use std::path::Path;

/// `(t, value)` of the column `name` of a CSV log (rows too short for it are skipped).
#[allow(dead_code)] // not every test file uses it
pub fn column(path: &Path, name: &str) -> Vec<(f64, String)> {
    let mut r = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .unwrap();
    let k = r
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("{}: no column {name}", path.display()));
    r.records()
        .map(|rec| rec.unwrap())
        .filter(|rec| rec.len() > k)
        .map(|rec| (rec[0].parse().unwrap_or(f64::NAN), rec[k].to_string()))
        .collect()
}

/// [`column`] parsed as numbers (NaN where a field is empty).
#[allow(dead_code)] // not every test file uses it
pub fn numbers(path: &Path, name: &str) -> Vec<(f64, f64)> {
    column(path, name)
        .into_iter()
        .map(|(t, v)| (t, v.parse().unwrap_or(f64::NAN)))
        .collect()
}

/// The flight package's directory (its `flight.toml` and `missions/`).
#[allow(dead_code)] // not every test file uses it
pub fn drone_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../drone")
}

/// The native flight binary, built beside this package's `bicopter-sil` (a workspace
/// `cargo test` builds both); `BICOPTER_FLIGHT` overrides it (`sil::flight_command`).
#[allow(dead_code)] // not every test file uses it
pub fn native_flight() -> std::path::PathBuf {
    let p = Path::new(env!("CARGO_BIN_EXE_bicopter-sil")).with_file_name("bicopter-flight");
    assert!(
        std::env::var_os("BICOPTER_FLIGHT").is_some() || p.exists(),
        "{} is missing: build the flight binary first (cargo build --release -p drone), or set BICOPTER_FLIGHT",
        p.display()
    );
    p
}

/// A lockstep run of the realistic vehicle flying `config` (written to `out/config.toml`
/// for the flight program): the pilot arms at 1.2 s, no faults, the native flight binary
/// (or `BICOPTER_FLIGHT`).
#[allow(dead_code)] // not every test file uses it
pub fn realistic_lockstep(
    config: drone::config::Config,
    duration: f64,
    seed: u64,
    out: &Path,
    position: Option<sil::SilPosition>,
) -> sil::SilRun {
    std::fs::create_dir_all(out).unwrap();
    let cfg_path = out.join("config.toml");
    std::fs::write(&cfg_path, toml::to_string(&config).unwrap()).unwrap();
    sil::SilRun {
        config,
        duration,
        arm_at: 1.2,
        auto_arm: false,
        faults: sil::SilFaults::default(),
        noise: Default::default(),
        profile: Some(vehicle::profile::Realistic::default()),
        wind: Default::default(),
        gyro_bias: None,
        lockstep: true,
        seed,
        out: out.to_path_buf(),
        flight: sil::flight_command(&native_flight()),
        config_path: Some(cfg_path),
        position,
    }
}
