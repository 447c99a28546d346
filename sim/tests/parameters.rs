//! `docs/parameters.md` is the parameter tables the code checks against, as
//! `bicopter-sim parameters` prints them.

#[test]
fn the_parameter_doc_is_the_tables() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/parameters.md");
    let generated = sim::parameters::markdown();
    let doc = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        doc == generated,
        "docs/parameters.md differs from the tables: run `cargo run --release -p sim --bin bicopter-sim -- parameters > docs/parameters.md`"
    );
}

/// Every row's default is inside its own range, no set names a row twice, and the defaults
/// pass the sets' own checks, the rules between fields included.
#[test]
fn every_default_lies_in_its_range() {
    sim::parameters::check_defaults().unwrap();
    controller::flight::CoreConfig::default()
        .validate()
        .unwrap();
    controller::position::PositionGains::DEFAULT
        .validate(&controller::params::Params::PAPER)
        .unwrap();
    controller::estimation::position::PositionFilterConfig::default()
        .validate()
        .unwrap();
    vehicle::profile::Realistic::default().validate().unwrap();
    // a default outside its row is caught
    let mut bad = controller::params::Params::PAPER.values();
    bad[0] = -1.0;
    assert!(controller::params::Params::from_values(bad)
        .validate()
        .is_err());
}
