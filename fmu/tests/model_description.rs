//! The checked-in modelDescription.xml files are exactly what the code generates, and
//! their structure follows the FMI 2.0 rules the validators check.

use fmu::model::{Causality, Model};
use fmu::models::{controller::BicopterController, plant::BicopterPlant};
use std::path::Path;

#[test]
fn checked_in_model_descriptions_match_the_code() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription");
    for f in &fmu::FMUS {
        let path = dir.join(format!("{}.xml", f.identifier));
        let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            on_disk == (f.model_description)(),
            "{} differs from the generated description: run scripts/build_fmus.sh and commit it",
            path.display()
        );
    }
}

fn structure<M: Model>() {
    let xml = fmu::xml::model_description::<M>();
    let vars = M::variables();
    // names unique; every output listed once in <Outputs> by its 1-based index
    // every unit a variable names is defined (FMPy refuses an undefined one)
    for v in vars {
        if let Some(u) = v.unit {
            assert!(
                fmu::model::UNITS.iter().any(|(n, _)| *n == u),
                "{}: unit {u} of `{}` is not in UNITS",
                M::IDENTIFIER,
                v.name
            );
            assert!(
                xml.contains(&format!("<Unit name=\"{u}\">")),
                "unit {u} not defined"
            );
        }
    }
    let mut names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), vars.len());
    let outputs = xml
        .split("<Outputs>")
        .nth(1)
        .unwrap()
        .split("</Outputs>")
        .next()
        .unwrap();
    for (i, v) in vars.iter().enumerate() {
        let tag = format!("<Unknown index=\"{}\"", i + 1);
        assert_eq!(
            outputs.contains(&tag),
            v.causality == Causality::Output,
            "{}",
            v.name
        );
        assert!(!v.description.is_empty(), "{} has no description", v.name);
        // outputs are calculated (no start); parameters and inputs have one
        assert_eq!(
            v.start.is_none(),
            v.causality == Causality::Output,
            "{}",
            v.name
        );
    }
    assert!(xml.contains(&format!("guid=\"{}\"", fmu::xml::guid_of::<M>())));
}

#[test]
fn model_structure_follows_fmi2_rules() {
    structure::<BicopterController>();
    structure::<BicopterPlant>();
    // the controller feeds through (outputs depend on inputs), the plant does not
    let c = fmu::xml::model_description::<BicopterController>();
    assert!(c.contains("dependenciesKind=\"dependent"));
    let p = fmu::xml::model_description::<BicopterPlant>();
    assert!(!p.contains("dependenciesKind") && p.contains("dependencies=\"\""));
}

#[test]
fn guid_changes_with_the_interface() {
    assert_ne!(
        fmu::xml::guid_of::<BicopterController>(),
        fmu::xml::guid_of::<BicopterPlant>()
    );
    assert_eq!(
        fmu::xml::guid_of::<BicopterPlant>(),
        fmu::xml::guid_of::<BicopterPlant>()
    );
}
