//! The export macro: every `fmi2*` symbol of a model's cdylib.

/// Exports the FMI 2.0 common and Co-Simulation functions for model type `$m`.
#[macro_export]
macro_rules! export_fmu {
    ($m:ty) => {
        use std::ffi::{c_char, c_int, c_uint, c_void};
        use $crate::fmi2 as api;

        /// `fmi2GetTypesPlatform`.
        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
            c"default".as_ptr()
        }
        /// `fmi2GetVersion`.
        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const c_char {
            c"2.0".as_ptr()
        }
        /// `fmi2SetDebugLogging`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: *mut c_void,
            on: c_int,
            n: usize,
            cats: *const *const c_char,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::set_debug_logging::<$m>(c, on, n, cats) }
        }
        /// `fmi2Instantiate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Instantiate(
            name: *const c_char,
            ty: c_int,
            guid: *const c_char,
            resources: *const c_char,
            functions: *const api::CallbackFunctions,
            visible: c_int,
            logging_on: c_int,
        ) -> *mut c_void {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe {
                api::instantiate::<$m>(name, ty, guid, resources, functions, visible, logging_on)
            }
        }
        /// `fmi2FreeInstance`.
        #[no_mangle]
        pub extern "C" fn fmi2FreeInstance(c: *mut c_void) {
            api::free_instance::<$m>(c)
        }
        /// `fmi2SetupExperiment`.
        #[no_mangle]
        pub extern "C" fn fmi2SetupExperiment(
            c: *mut c_void,
            tol_defined: c_int,
            tol: f64,
            start: f64,
            stop_defined: c_int,
            stop: f64,
        ) -> c_int {
            api::setup_experiment::<$m>(c, tol_defined, tol, start, stop_defined, stop)
        }
        /// `fmi2EnterInitializationMode`.
        #[no_mangle]
        pub extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> c_int {
            api::enter_initialization_mode::<$m>(c)
        }
        /// `fmi2ExitInitializationMode`.
        #[no_mangle]
        pub extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> c_int {
            api::exit_initialization_mode::<$m>(c)
        }
        /// `fmi2Terminate`.
        #[no_mangle]
        pub extern "C" fn fmi2Terminate(c: *mut c_void) -> c_int {
            api::terminate::<$m>(c)
        }
        /// `fmi2Reset`.
        #[no_mangle]
        pub extern "C" fn fmi2Reset(c: *mut c_void) -> c_int {
            api::reset::<$m>(c)
        }
        /// `fmi2GetReal`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetReal(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *mut f64,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_real::<$m>(c, vr, n, v) }
        }
        /// `fmi2GetInteger`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *mut c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_integer::<$m>(c, vr, n, v) }
        }
        /// `fmi2GetBoolean`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *mut c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_boolean::<$m>(c, vr, n, v) }
        }
        /// `fmi2GetString`.
        #[no_mangle]
        pub extern "C" fn fmi2GetString(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            _v: *mut *const c_char,
        ) -> c_int {
            api::no_strings::<$m>(c, "fmi2GetString", vr, n)
        }
        /// `fmi2SetReal`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetReal(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *const f64,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::set_real::<$m>(c, vr, n, v) }
        }
        /// `fmi2SetInteger`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *const c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::set_integer::<$m>(c, vr, n, v) }
        }
        /// `fmi2SetBoolean`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            v: *const c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::set_boolean::<$m>(c, vr, n, v) }
        }
        /// `fmi2SetString`.
        #[no_mangle]
        pub extern "C" fn fmi2SetString(
            c: *mut c_void,
            vr: *const c_uint,
            n: usize,
            _v: *const *const c_char,
        ) -> c_int {
            api::no_strings::<$m>(c, "fmi2SetString", vr, n)
        }
        /// `fmi2GetFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_fmu_state::<$m>(c, s) }
        }
        /// `fmi2SetFMUstate`.
        #[no_mangle]
        pub extern "C" fn fmi2SetFMUstate(c: *mut c_void, s: *mut c_void) -> c_int {
            api::set_fmu_state::<$m>(c, s)
        }
        /// `fmi2FreeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::free_fmu_state::<$m>(c, s) }
        }
        /// `fmi2SerializedFMUstateSize`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: *mut c_void,
            s: *mut c_void,
            size: *mut usize,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::serialized_fmu_state_size::<$m>(c, s, size) }
        }
        /// `fmi2SerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: *mut c_void,
            s: *mut c_void,
            b: *mut c_char,
            size: usize,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::serialize_fmu_state::<$m>(c, s, b, size) }
        }
        /// `fmi2DeSerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: *mut c_void,
            b: *const c_char,
            size: usize,
            s: *mut *mut c_void,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::deserialize_fmu_state::<$m>(c, b, size, s) }
        }
        /// `fmi2GetDirectionalDerivative` (not provided).
        #[no_mangle]
        pub extern "C" fn fmi2GetDirectionalDerivative(
            c: *mut c_void,
            _u: *const c_uint,
            _nu: usize,
            _z: *const c_uint,
            _nz: usize,
            _dv: *const f64,
            _df: *mut f64,
        ) -> c_int {
            api::unsupported::<$m>(
                c,
                "fmi2GetDirectionalDerivative",
                "providesDirectionalDerivative=\"false\"",
            )
        }
        /// `fmi2SetRealInputDerivatives` (not provided).
        #[no_mangle]
        pub extern "C" fn fmi2SetRealInputDerivatives(
            c: *mut c_void,
            _vr: *const c_uint,
            _n: usize,
            _o: *const c_int,
            _v: *const f64,
        ) -> c_int {
            api::unsupported::<$m>(
                c,
                "fmi2SetRealInputDerivatives",
                "canInterpolateInputs=\"false\"",
            )
        }
        /// `fmi2GetRealOutputDerivatives` (not provided).
        #[no_mangle]
        pub extern "C" fn fmi2GetRealOutputDerivatives(
            c: *mut c_void,
            _vr: *const c_uint,
            _n: usize,
            _o: *const c_int,
            _v: *mut f64,
        ) -> c_int {
            api::unsupported::<$m>(
                c,
                "fmi2GetRealOutputDerivatives",
                "maxOutputDerivativeOrder=\"0\"",
            )
        }
        /// `fmi2DoStep`.
        #[no_mangle]
        pub extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, no_set_prior: c_int) -> c_int {
            api::do_step::<$m>(c, t, h, no_set_prior)
        }
        /// `fmi2CancelStep` (steps are synchronous).
        #[no_mangle]
        pub extern "C" fn fmi2CancelStep(c: *mut c_void) -> c_int {
            api::unsupported::<$m>(
                c,
                "fmi2CancelStep",
                "steps are synchronous, nothing to cancel",
            )
        }
        /// `fmi2GetStatus` (steps are synchronous).
        #[no_mangle]
        pub extern "C" fn fmi2GetStatus(c: *mut c_void, _k: c_int, _v: *mut c_int) -> c_int {
            api::unsupported::<$m>(c, "fmi2GetStatus", "steps are synchronous")
        }
        /// `fmi2GetRealStatus` (fmi2LastSuccessfulTime).
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, k: c_int, v: *mut f64) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_real_status::<$m>(c, k, v) }
        }
        /// `fmi2GetIntegerStatus` (none defined).
        #[no_mangle]
        pub extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _k: c_int, _v: *mut c_int) -> c_int {
            api::unsupported::<$m>(c, "fmi2GetIntegerStatus", "no integer status is defined")
        }
        /// `fmi2GetBooleanStatus` (fmi2Terminated).
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: *mut c_void,
            k: c_int,
            v: *mut c_int,
        ) -> c_int {
            // SAFETY: forwarded under the FMI argument contract.
            unsafe { api::get_boolean_status::<$m>(c, k, v) }
        }
        /// `fmi2GetStringStatus` (none defined).
        #[no_mangle]
        pub extern "C" fn fmi2GetStringStatus(
            c: *mut c_void,
            _k: c_int,
            _v: *mut *const c_char,
        ) -> c_int {
            api::unsupported::<$m>(c, "fmi2GetStringStatus", "no string status is defined")
        }
    };
}
