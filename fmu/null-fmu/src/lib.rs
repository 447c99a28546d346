//! The `NullController` benchmark FMU: the controller's interface, no computation.
#![allow(clippy::missing_safety_doc)]
fmu::export_fmu!(fmu::models::null::NullController);
