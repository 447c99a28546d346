//! The parameter table of the shipped configuration: names, types, sets and the overlay.

use super::*;
use crate::config::Config;

fn shipped() -> Config {
    Config::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("flight.toml")).unwrap()
}

#[test]
fn every_number_and_flag_has_a_unique_name_of_at_most_16_characters() {
    let p = Params::new(shipped(), None).unwrap();
    let names: Vec<&str> = p.all().iter().map(|x| x.name.as_str()).collect();
    for n in &names {
        assert!(
            n.len() <= MAX_NAME && !n.is_empty(),
            "{n}: {} characters",
            n.len()
        );
        assert!(
            n.chars()
                .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_'),
            "{n}"
        );
    }
    let mut sorted = names.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len(), "two parameters share a name");
    // the sections are all there, and the values are the configuration's
    let get = |n: &str| p.find(n).unwrap_or_else(|| panic!("no {n}")).1.clone();
    assert_eq!(get("EST_K_P").value, 0.5);
    assert_eq!(get("EST_K_P").setting(), "[estimator] k_p");
    assert_eq!(get("M").value, 4.7);
    assert_eq!(get("K_R_2").value, 7.0);
    assert_eq!(get("K_R_2").setting(), "[vehicle] k_R[2]");
    assert_eq!(get("ESC_TABLE_7_2").value, 1900.0);
    assert_eq!(get("ESC_STOP_US").kind, Kind::Int);
    assert_eq!(get("POS_ACC_COMP").kind, Kind::Flag);
    assert_eq!(get("FS_STALE_S").value, 0.1);
    for prefix in [
        "EST_", "ESC_", "SRV_", "FS_", "MIS_", "LID_", "CAL_", "POS_", "PG_", "PF_", "PFS_",
        "PSH_", "TEL_",
    ] {
        assert!(
            names.iter().any(|n| n.starts_with(prefix)),
            "no {prefix} parameter"
        );
    }
    eprintln!("{} parameters", names.len());
}

#[test]
fn a_set_is_checked_persisted_and_read_back_at_the_next_start() {
    let dir = tempfile::tempdir().unwrap();
    let cfg_path = dir.path().join("flight.toml");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("flight.toml"),
        &cfg_path,
    )
    .unwrap();
    let overlay = overlay_path(&cfg_path);
    assert_eq!(overlay, dir.path().join("flight.params.toml"));
    let mut p = Params::new(Config::load(&cfg_path).unwrap(), Some(overlay.clone())).unwrap();
    // the f32 a station sends for 0.7 is taken as 0.7, in force now
    let Applied::Now(now) = p.set("EST_K_P", 0.7).unwrap() else {
        panic!("the estimator's gain is in force at once")
    };
    assert_eq!(now.0.estimator.k_p, 0.7);
    assert_eq!(p.running().estimator.k_p, 0.7);
    assert_eq!(p.find("EST_K_P").unwrap().1.value, 0.7);
    // an element of an array: the whole array goes to the overlay
    p.set("K_R_2", 8.0).unwrap();
    let text = std::fs::read_to_string(&overlay).unwrap();
    assert!(
        text.contains("k_p = 0.7") && text.contains("k_R = [6.0, 8.0, 6.0]"),
        "{text}"
    );
    let again = Config::load(&cfg_path).unwrap();
    assert_eq!(
        (again.estimator.k_p, again.vehicle.k_r),
        (0.7, [6.0, 8.0, 6.0])
    );
    // refused by name: out of its range, a flag that is not 0 or 1, an unknown name
    for (name, v, says) in [
        ("EST_K_P", -1.0, "EST_K_P ([estimator] k_p) = -1"),
        ("POS_ACC_COMP", 2.0, "must be 0 or 1"),
        ("ESC_STOP_US", 1000.5, "whole number"),
        ("NO_SUCH", 1.0, "no such parameter"),
    ] {
        let e = p.set(name, v).unwrap_err().to_string();
        assert!(e.contains(says) && e.contains("refused"), "{name}: {e}");
    }
    // a value each check passes alone but the settings together refuse: the ESC stop pulse
    // above the table's first pulse
    let e = p.set("ESC_STOP_US", 1150.0).unwrap_err().to_string();
    assert!(e.contains("ESC_STOP_US") && e.contains("refused"), "{e}");
    // nothing refused reached the file
    assert_eq!(Config::load(&cfg_path).unwrap().estimator.k_p, 0.7);
    assert_eq!(Config::load(&cfg_path).unwrap().esc.stop_us, 1000);
    // the loop's rate is read at start: stored and persisted, not in force now
    assert!(matches!(
        p.set("CTRL_RATE_HZ", 100.0).unwrap(),
        Applied::AtRestart
    ));
    assert_eq!(
        (
            p.config().vehicle.control_rate_hz,
            p.running().vehicle.control_rate_hz
        ),
        (100.0, 50.0)
    );
    assert!(matches!(
        p.set("TEL_STATUS_HZ", 1.0).unwrap(),
        Applied::AtRestart
    ));
    // a later set in force now keeps the running rate
    let Applied::Now(now) = p.set("EST_K_B", 0.02).unwrap() else {
        panic!("in force now")
    };
    assert_eq!(
        (now.0.vehicle.control_rate_hz, now.0.estimator.k_b),
        (50.0, 0.02)
    );
    assert_eq!(
        Config::load(&cfg_path).unwrap().vehicle.control_rate_hz,
        100.0
    );
    // no temporary file is left beside the overlay
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn decimals_of_f32_values_are_the_shortest() {
    assert_eq!(decimal(0.1), 0.1);
    assert_eq!(decimal(0.015), 0.015);
    assert_eq!(decimal(4.7), 4.7);
    assert_eq!(decimal(1e-7), 1e-7);
}
