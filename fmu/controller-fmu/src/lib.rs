//! The `BicopterController` FMU: every FMI 2.0 common and Co-Simulation function,
//! exported for the model in `fmu::models::controller`.
#![allow(clippy::missing_safety_doc)]
fmu::export_fmu!(fmu::models::controller::BicopterController);
