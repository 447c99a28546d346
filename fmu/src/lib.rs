//! The bicopter's FMUs: the two models ([`models`]) over the FMI 2.0 layer of the `fmi`
//! crate (re-exported here: [`fmi2`], [`model`], [`xml`], [`export_fmu!`]).

pub use fmi::{categories, export_fmu, fmi2, model, xml};
pub mod vars;
pub mod models {
    //! The two FMUs.
    pub mod controller;
    pub mod null;
    pub mod plant;
}

/// The model identifiers, the cdylib each is built from, and its generators.
pub struct FmuInfo {
    /// `modelIdentifier`.
    pub identifier: &'static str,
    /// The Cargo package of its cdylib.
    pub package: &'static str,
    /// The library file Cargo writes (`lib<name>.so`).
    pub library: &'static str,
    /// `modelDescription.xml`.
    pub model_description: fn() -> String,
    /// `documentation/index.html`.
    pub documentation: fn() -> String,
}

/// Both FMUs.
pub const FMUS: [FmuInfo; 2] = [
    FmuInfo {
        identifier: "BicopterController",
        package: "bicopter-controller-fmu",
        library: "libbicopter_controller_fmu.so",
        model_description: xml::model_description::<models::controller::BicopterController>,
        documentation: xml::documentation::<models::controller::BicopterController>,
    },
    FmuInfo {
        identifier: "BicopterPlant",
        package: "bicopter-plant-fmu",
        library: "libbicopter_plant_fmu.so",
        model_description: xml::model_description::<models::plant::BicopterPlant>,
        documentation: xml::documentation::<models::plant::BicopterPlant>,
    },
];

/// Benchmark-only FMUs (packaged with `fmu-pack --bench`, never into `dist/` proper).
pub const BENCH_FMUS: [FmuInfo; 1] = [FmuInfo {
    identifier: "NullController",
    package: "bicopter-null-fmu",
    library: "libbicopter_null_fmu.so",
    model_description: xml::model_description::<models::null::NullController>,
    documentation: xml::documentation::<models::null::NullController>,
}];
