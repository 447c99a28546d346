//! The FMI 2.0 ABI: status codes, the callback struct, the instance states and the
//! state masks of every call.

use super::*;

/// `fmi2Status`.
pub type Status = c_int;
/// `fmi2OK`.
pub const OK: Status = 0;
/// `fmi2Warning`.
pub const WARNING: Status = 1;
/// `fmi2Discard`.
pub const DISCARD: Status = 2;
/// `fmi2Error`.
pub const ERROR: Status = 3;
/// `fmi2Fatal`.
pub const FATAL: Status = 4;

/// `fmi2CoSimulation`.
pub const CO_SIMULATION: c_int = 1;

/// `fmi2StatusKind` values.
pub const DO_STEP_STATUS: c_int = 0;
/// See [`DO_STEP_STATUS`].
pub const PENDING_STATUS: c_int = 1;
/// See [`DO_STEP_STATUS`].
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
/// See [`DO_STEP_STATUS`].
pub const TERMINATED: c_int = 3;

/// The logger callback: `(env, instanceName, status, category, message, ...)`.
pub type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    /// Logger.
    pub logger: Option<Logger>,
    /// `calloc`-like allocator (unused: Rust allocates its own memory).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `free`-like deallocator (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Asynchronous step callback (unused: steps are synchronous).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    /// Passed back to the logger.
    pub component_environment: *mut c_void,
}

/// Instance states (bit flags, one per FMI 2.0 CS state).
pub mod state {
    /// After instantiate.
    pub const INSTANTIATED: u32 = 1 << 0;
    /// Between enter and exit initialisation mode.
    pub const INIT: u32 = 1 << 1;
    /// Ready for the next step.
    pub const STEP_COMPLETE: u32 = 1 << 2;
    /// A step failed (Discard).
    pub const STEP_FAILED: u32 = 1 << 3;
    /// After terminate.
    pub const ST_TERMINATED: u32 = 1 << 4;
    /// After an error.
    pub const ST_ERROR: u32 = 1 << 5;
    /// After a fatal error.
    pub const ST_FATAL: u32 = 1 << 6;
    /// Every state but ST_FATAL.
    pub const ANY: u32 =
        INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | ST_TERMINATED | ST_ERROR;
}

/// Which states each call is legal in.
pub mod mask {
    use super::state::*;
    /// `fmi2SetDebugLogging`.
    pub const SET_DEBUG_LOGGING: u32 = ANY;
    /// `fmi2SetupExperiment`.
    pub const SETUP_EXPERIMENT: u32 = INSTANTIATED;
    /// `fmi2EnterInitializationMode`.
    pub const ENTER_INIT: u32 = INSTANTIATED;
    /// `fmi2ExitInitializationMode`.
    pub const EXIT_INIT: u32 = INIT;
    /// `fmi2Terminate`.
    pub const TERMINATE: u32 = STEP_COMPLETE | STEP_FAILED;
    /// `fmi2Reset`.
    pub const RESET: u32 = ANY;
    /// `fmi2Get*`.
    pub const GET: u32 = INIT | STEP_COMPLETE | STEP_FAILED | ST_TERMINATED | ST_ERROR;
    /// `fmi2Set*`.
    pub const SET: u32 = INSTANTIATED | INIT | STEP_COMPLETE;
    /// FMU state functions.
    pub const FMU_STATE: u32 =
        INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | ST_TERMINATED | ST_ERROR;
    /// `fmi2DoStep`.
    pub const DO_STEP: u32 = STEP_COMPLETE;
    /// `fmi2Get*Status`.
    pub const GET_STATUS: u32 = STEP_COMPLETE | STEP_FAILED | ST_TERMINATED;
}

/// Relative tolerance for comparing communication points (FMPy's grid jitters by 1e-17).
pub const TIME_TOLERANCE: f64 = 1e-9;
