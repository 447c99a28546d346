//! The FMI 2.0 Co-Simulation C interface, shared by every model (after the Reference FMUs'
//! `fmi2Functions.c` / `cosimulation.c`): per-call state masks, NULL and value-reference
//! checks, a registry of live instances (so a freed or foreign pointer is an error, not a
//! crash), `catch_unwind` at every entry point, logging through the callback with `"%s"`.
//!
//! [`export_fmu!`](crate::export_fmu) turns a [`Model`] into the exported `fmi2*` symbols.
//!
//! | module | what |
//! |---|---|
//! | `abi` | status codes, callback struct, instance states, per-call state masks |
//! | `instance` | the instance, its logging and checks |
//! | `registry` | never-reused handles of live instances and FMU states; guarded entry |
//! | `calls` | the calls on an instance |
//! | `fmu_state` | FMU state get / set / serialise / validated deserialise |
//! | `export` | the [`export_fmu!`](crate::export_fmu) macro |

pub use crate::categories::LOG_CATEGORIES;
use crate::model::{Causality, Model, VarType, Variability};
use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::Mutex;

mod abi;
mod calls;
mod export;
mod fmu_state;
mod instance;
mod registry;

use abi::state::*;
pub use abi::*;
pub use calls::*;
pub use fmu_state::*;
pub use instance::*;
pub(crate) use registry::*;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Var;
    use std::path::PathBuf;

    /// A model whose step panics, to show the panic stays inside the FMU.
    #[derive(Clone)]
    struct Panicky;

    impl Model for Panicky {
        const IDENTIFIER: &'static str = "Panicky";
        const DESCRIPTION: &'static str = "test";
        const NOTES: &'static str = "";
        fn variables() -> &'static [Var] {
            static V: std::sync::OnceLock<Vec<Var>> = std::sync::OnceLock::new();
            V.get_or_init(|| vec![Var::output("y", None, false, "output")])
        }
        fn new() -> Self {
            Panicky
        }
        fn initialize(&mut self, _: f64, _: &mut [f64]) -> Result<(), String> {
            Ok(())
        }
        fn calculate(&mut self, _: f64, _: &mut [f64]) -> Result<(), String> {
            Ok(())
        }
        fn do_step(&mut self, _: f64, _: f64, _: &mut [f64]) -> Result<(), String> {
            panic!("deliberate test panic")
        }
        fn save(&self, _: &mut Vec<f64>) {}
        fn load(&mut self, _: &[f64], _: &[f64]) -> Result<(), String> {
            Ok(())
        }
    }

    #[test]
    fn a_panic_in_the_model_becomes_fatal_not_an_abort() {
        let cb = CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        let guid = CString::new(guid::<Panicky>()).unwrap();
        // SAFETY: valid strings and callbacks, as an importer passes them.
        let c = unsafe {
            instantiate::<Panicky>(
                c"p".as_ptr(),
                CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        assert_eq!(setup_experiment::<Panicky>(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(enter_initialization_mode::<Panicky>(c), OK);
        assert_eq!(exit_initialization_mode::<Panicky>(c), OK);
        assert_eq!(do_step::<Panicky>(c, 0.0, 0.1, 0), FATAL);
        // a fatal instance stays fatal; freeing it is still safe
        assert_eq!(do_step::<Panicky>(c, 0.0, 0.1, 0), FATAL);
        free_instance::<Panicky>(c);
        assert_eq!(do_step::<Panicky>(c, 0.0, 0.1, 0), ERROR);
    }

    #[test]
    fn resource_uris() {
        assert_eq!(
            parse_file_uri("file:///tmp/a%20b/resources"),
            Some(PathBuf::from("/tmp/a b/resources"))
        );
        assert_eq!(parse_file_uri("file:/tmp/x"), Some(PathBuf::from("/tmp/x")));
        assert_eq!(
            parse_file_uri("file://localhost/tmp/x"),
            Some(PathBuf::from("/tmp/x"))
        );
        assert_eq!(parse_file_uri("file://server/tmp/x"), None);
        assert_eq!(parse_file_uri("http://x/y"), None);
        assert_eq!(parse_file_uri("file:///bad%zz"), None);
    }
}
