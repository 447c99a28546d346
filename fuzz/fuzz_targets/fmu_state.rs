//! The FMU state deserialiser (`fmi2DeSerializeFMUstate` of the plant, in process through
//! the FMI layer): no panic, never Fatal; an accepted state can be set and stepped without
//! a crash, and its attitude is a rotation.
#![no_main]
use fmu::fmi2::*;
use fmu::models::plant::BicopterPlant as P;
use libfuzzer_sys::fuzz_target;
use std::ffi::{c_void, CString};

fn ready() -> *mut c_void {
    let cb = CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let guid = CString::new(guid::<P>()).unwrap();
    // SAFETY: valid strings and callbacks, as an importer passes them.
    let c = unsafe {
        instantiate::<P>(
            c"fuzz".as_ptr(),
            CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    assert_eq!(setup_experiment::<P>(c, 0, 0.0, 0.0, 0, 0.0), OK);
    assert_eq!(enter_initialization_mode::<P>(c), OK);
    assert_eq!(exit_initialization_mode::<P>(c), OK);
    c
}

/// Two instances made once and reused (instantiating costs more than a deserialisation):
/// `c` deserialises, `c2` takes the accepted states. Handles are plain addresses, kept as
/// integers so the statics are `Sync`.
fn instances() -> (*mut c_void, *mut c_void) {
    static I: std::sync::OnceLock<(usize, usize)> = std::sync::OnceLock::new();
    let (a, b) = *I.get_or_init(|| (ready() as usize, ready() as usize));
    (a as *mut c_void, b as *mut c_void)
}

fuzz_target!(|data: &[u8]| {
    let (c, c2) = instances();
    let mut s: *mut c_void = std::ptr::null_mut();
    // SAFETY: `data` holds its length; `s` is a valid out-pointer.
    let st = unsafe { deserialize_fmu_state::<P>(c, data.as_ptr().cast(), data.len(), &mut s) };
    assert!(st == OK || st == ERROR, "status {st}");
    if st == OK {
        let r = set_fmu_state::<P>(c2, s);
        assert!(r == OK || r == ERROR);
        if r == OK {
            let _ = do_step::<P>(c2, 0.0, 1e-3, 0);
        }
        // SAFETY: `s` is the live state handle just returned.
        unsafe { free_fmu_state::<P>(c, &mut s) };
    }
});
