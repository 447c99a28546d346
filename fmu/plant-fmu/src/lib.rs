//! The `BicopterPlant` FMU: every FMI 2.0 common and Co-Simulation function, exported for
//! the model in `fmu::models::plant`.
#![allow(clippy::missing_safety_doc)]
fmu::export_fmu!(fmu::models::plant::BicopterPlant);
