//! The FMI 2.0 Co-Simulation layer, apart from any model (as the Reference FMUs keep
//! `fmi2Functions.c` apart from each `model.c`):
//!
//! | module | what |
//! |---|---|
//! | [`fmi2`] | the exported C interface: per-call state masks, NULL and value-reference checks, a registry of live handles, `catch_unwind` at every entry, logging through the callback; [`export_fmu!`] turns a [`model::Model`] into the `fmi2*` symbols |
//! | [`model`] | the `Model` trait a model implements and its variable table (`Var`: name, causality, variability, type, start, unit, description; the value reference is the index) |
//! | [`xml`] | `modelDescription.xml` and `documentation/index.html` generated from the table |
//! | [`categories`] | the log categories every FMU declares and logs under |
//!
//! The bicopter's models are in the `fmu` crate; each cdylib is one line, `export_fmu!`.

pub mod categories;
pub mod fmi2;
pub mod model;
pub mod xml;
