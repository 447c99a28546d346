//! `BicopterPlant`: the rigid-body dynamics of eqs. (6)-(7) integrated with RKMK4 in
//! `ceil(h / h_max)` equal sub-steps per communication step (the native simulator's rule),
//! with optional actuator models and seeded LSM9DS1-like sensor outputs.
//!
//! Outputs are functions of the state only (no direct feedthrough). `acc` is the specific
//! force at the end of the last step under the input held during it.
//!
//! As a Reference-FMUs model: `variables` (the value references and the variable table),
//! `model` (the state, initialisation, outputs and step) and `state` (the saved state).

mod model;
mod state;
mod variables;
pub use model::{BicopterPlant, HISTORY, H_MAX_RANGE, MAX_SUBSTEPS};
use model::{MAX_FLOW_US, STATE_LEN};
use variables::vr;
