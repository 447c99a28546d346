//! Regression tests of the FMU hardening, in process through the FMI 2.0 layer (the same
//! functions the cdylibs export): stale handles stay rejected, the plant's steps are
//! bounded, its outputs in Initialization Mode follow the parameters, and deserialised
//! states are validated. Each failed on the code before.

use fmu::fmi2::*;
use fmu::model::Model;
use fmu::models::plant::BicopterPlant;
use std::ffi::{c_uint, c_void, CString};

type P = BicopterPlant;

fn callbacks() -> CallbackFunctions {
    CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

fn new_instance(cb: &CallbackFunctions) -> *mut c_void {
    let guid = CString::new(guid::<P>()).unwrap();
    // SAFETY: valid NUL-terminated strings and a valid callbacks struct, as FMI requires.
    let c = unsafe {
        instantiate::<P>(
            c"plant".as_ptr(),
            CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

fn vr(name: &str) -> c_uint {
    P::variables()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}")) as c_uint
}

fn set(c: *mut c_void, name: &str, x: f64) -> Status {
    let r = [vr(name)];
    // SAFETY: one value reference and one value, as declared.
    unsafe { set_real::<P>(c, r.as_ptr(), 1, &x) }
}

fn get(c: *mut c_void, name: &str) -> f64 {
    let r = [vr(name)];
    let mut x = f64::NAN;
    // SAFETY: one value reference and room for one value.
    assert_eq!(
        unsafe { get_real::<P>(c, r.as_ptr(), 1, &mut x) },
        OK,
        "{name}"
    );
    x
}

#[test]
fn a_freed_handle_stays_rejected_after_its_memory_is_reused() {
    let cb = callbacks();
    let mut stale = Vec::new();
    for _ in 0..50 {
        let c = new_instance(&cb);
        assert_eq!(setup_experiment::<P>(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(enter_initialization_mode::<P>(c), OK);
        assert_eq!(exit_initialization_mode::<P>(c), OK);
        assert_eq!(do_step::<P>(c, 0.0, 0.01, 0), OK);
        free_instance::<P>(c);
        stale.push(c);
    }
    // a live instance now occupies the memory the freed ones had
    let live = new_instance(&cb);
    assert!(!stale.contains(&live), "a handle was handed out twice");
    assert_eq!(setup_experiment::<P>(live, 0, 0.0, 0.0, 0, 0.0), OK);
    assert_eq!(enter_initialization_mode::<P>(live), OK);
    assert_eq!(exit_initialization_mode::<P>(live), OK);
    for &c in &stale {
        assert_eq!(do_step::<P>(c, 0.0, 0.01, 0), ERROR);
        assert_eq!(terminate::<P>(c), ERROR);
        free_instance::<P>(c); // ignored
    }
    // the live one is untouched by the calls through stale handles
    assert_eq!(do_step::<P>(live, 0.0, 0.01, 0), OK);
    free_instance::<P>(live);
    assert_eq!(do_step::<P>(live, 0.01, 0.01, 0), ERROR);
}

#[test]
fn a_freed_fmu_state_stays_rejected() {
    let cb = callbacks();
    let c = new_instance(&cb);
    assert_eq!(setup_experiment::<P>(c, 0, 0.0, 0.0, 0, 0.0), OK);
    assert_eq!(enter_initialization_mode::<P>(c), OK);
    assert_eq!(exit_initialization_mode::<P>(c), OK);
    let mut freed = Vec::new();
    for _ in 0..20 {
        let mut s: *mut c_void = std::ptr::null_mut();
        // SAFETY: `s` is a valid out-pointer.
        assert_eq!(unsafe { get_fmu_state::<P>(c, &mut s) }, OK);
        let keep = s;
        // SAFETY: `s` is a valid pointer to the state handle.
        assert_eq!(unsafe { free_fmu_state::<P>(c, &mut s) }, OK);
        freed.push(keep);
    }
    let mut live: *mut c_void = std::ptr::null_mut();
    // SAFETY: valid out-pointer.
    assert_eq!(unsafe { get_fmu_state::<P>(c, &mut live) }, OK);
    assert!(!freed.contains(&live));
    for &s in &freed {
        assert_eq!(set_fmu_state::<P>(c, s), ERROR);
        assert_eq!(reset::<P>(c), OK);
        assert_eq!(setup_experiment::<P>(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(enter_initialization_mode::<P>(c), OK);
        assert_eq!(exit_initialization_mode::<P>(c), OK);
    }
    assert_eq!(set_fmu_state::<P>(c, live), OK);
    free_instance::<P>(c);
}

fn ready(cb: &CallbackFunctions) -> *mut c_void {
    let c = new_instance(cb);
    assert_eq!(setup_experiment::<P>(c, 0, 0.0, 0.0, 0, 0.0), OK);
    assert_eq!(enter_initialization_mode::<P>(c), OK);
    c
}

#[test]
fn the_plant_refuses_steps_it_cannot_bound() {
    let cb = callbacks();
    // h_max = 1e-300 (before: a step never returned)
    for bad in [1e-300, 0.0, 1.0, f64::MAX] {
        let c = ready(&cb);
        assert_eq!(set(c, "h_max", bad), OK);
        assert_eq!(exit_initialization_mode::<P>(c), ERROR, "h_max = {bad}");
        free_instance::<P>(c);
    }
    // a communication step of 1e6 s at h_max = 1 ms: 1e9 sub-steps, refused
    let c = ready(&cb);
    assert_eq!(exit_initialization_mode::<P>(c), OK);
    assert_eq!(do_step::<P>(c, 0.0, 1e6, 0), DISCARD);
    free_instance::<P>(c);
    // within the limit it runs: 500 000 sub-steps of 1e-6 s
    let c = ready(&cb);
    assert_eq!(set(c, "h_max", 1e-6), OK);
    assert_eq!(exit_initialization_mode::<P>(c), OK);
    assert_eq!(do_step::<P>(c, 0.0, 0.5, 0), OK);
    free_instance::<P>(c);
}

#[test]
fn outputs_in_initialization_mode_follow_the_parameters_set_so_far() {
    let cb = callbacks();
    let c = ready(&cb);
    // before any parameter: level, at the origin
    assert_eq!(get(c, "R[1,1]"), 1.0);
    let (phi, theta, psi) = (0.3, -0.2, 0.5);
    for (n, x) in [
        ("phi0", phi),
        ("theta0", theta),
        ("psi0", psi),
        ("xi0[3]", 2.0),
    ] {
        assert_eq!(set(c, n, x), OK);
    }
    let r = controller::so3::Euler::new(phi, theta, psi).to_rotation();
    for i in 0..3 {
        for j in 0..3 {
            let got = get(c, &format!("R[{},{}]", i + 1, j + 1));
            assert!((got - r[(i, j)]).abs() < 1e-15, "R[{i},{j}] = {got}");
        }
    }
    assert_eq!(get(c, "z"), 2.0);
    assert!((get(c, "phi") - phi).abs() < 1e-12);
    // accelerometer of the tilted vehicle at rest in free fall reads 0; lidar sees 2 m / cos
    let lidar = get(c, "lidar_h");
    assert!((lidar - 2.0 / r[(2, 2)]).abs() < 1e-12, "{lidar}");
    // and they equal what the master reads right after leaving Initialization Mode
    let before: Vec<f64> = (1..=3).map(|k| get(c, &format!("R[{k},{k}]"))).collect();
    assert_eq!(exit_initialization_mode::<P>(c), OK);
    let after: Vec<f64> = (1..=3).map(|k| get(c, &format!("R[{k},{k}]"))).collect();
    assert_eq!(before, after);
    free_instance::<P>(c);
}

/// A serialised state of a plant that has taken a step, and where its model data starts.
fn serialised(c: *mut c_void) -> (Vec<u8>, usize) {
    let mut s: *mut c_void = std::ptr::null_mut();
    // SAFETY: valid out-pointers and a buffer of the size the FMU reports.
    unsafe {
        assert_eq!(get_fmu_state::<P>(c, &mut s), OK);
        let mut n = 0usize;
        assert_eq!(serialized_fmu_state_size::<P>(c, s, &mut n), OK);
        let mut buf = vec![0u8; n];
        assert_eq!(
            serialize_fmu_state::<P>(c, s, buf.as_mut_ptr().cast(), n),
            OK
        );
        assert_eq!(free_fmu_state::<P>(c, &mut s), OK);
        let glen = u32::from_le_bytes(buf[12..16].try_into().unwrap()) as usize;
        let nvals = P::variables().len();
        (buf, 16 + glen + 8 * (7 + nvals))
    }
}

fn deserialise(c: *mut c_void, bytes: &[u8]) -> Status {
    let mut s: *mut c_void = std::ptr::null_mut();
    // SAFETY: `bytes` holds its length; `s` is a valid out-pointer.
    let st = unsafe { deserialize_fmu_state::<P>(c, bytes.as_ptr().cast(), bytes.len(), &mut s) };
    if st == OK {
        // SAFETY: `s` is the handle just returned.
        assert_eq!(unsafe { free_fmu_state::<P>(c, &mut s) }, OK);
    }
    st
}

#[test]
fn deserialised_states_are_validated() {
    let cb = callbacks();
    let fresh = || {
        let c = ready(&cb);
        assert_eq!(exit_initialization_mode::<P>(c), OK);
        assert_eq!(set(c, "f_l", 20.0), OK);
        assert_eq!(do_step::<P>(c, 0.0, 0.02, 0), OK);
        c
    };
    let c = fresh();
    let (good, data) = serialised(c);
    assert_eq!(deserialise(c, &good), OK);
    let put = |b: &mut Vec<u8>, index: usize, x: f64| {
        b[data + 8 * index..data + 8 * index + 8].copy_from_slice(&x.to_le_bytes());
    };
    let nvals = P::variables().len();
    let value_at = 16 + u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize + 8 * 6;
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("huge R entry", {
            let mut b = good.clone();
            put(&mut b, 6, 1e18);
            b
        }),
        ("R slightly off", {
            let mut b = good.clone();
            put(&mut b, 6, 1.0 + 1e-6);
            b
        }),
        ("NaN sensor reading", {
            let mut b = good.clone();
            put(&mut b, 30, f64::NAN);
            b
        }),
        ("infinite velocity", {
            let mut b = good.clone();
            put(&mut b, 3, f64::INFINITY);
            b
        }),
        ("bad lidar", {
            let mut b = good.clone();
            put(&mut b, 26, -0.5);
            b
        }),
        ("NaN variable value", {
            let mut b = good.clone();
            let at = value_at + 8 * vr("f_l") as usize;
            b[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
            b
        }),
        ("Boolean 0.5", {
            let mut b = good.clone();
            let at = value_at + 8 * vr("ground") as usize;
            b[at..at + 8].copy_from_slice(&0.5f64.to_le_bytes());
            b
        }),
        ("trailing number", {
            let mut b = good.clone();
            b.extend_from_slice(&0.0f64.to_le_bytes());
            b
        }),
        ("NaN variable count", {
            let mut b = good.clone();
            let at = value_at - 8;
            b[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
            b
        }),
    ];
    assert!(nvals > 0);
    for (what, b) in cases {
        let c = fresh();
        assert_eq!(deserialise(c, &b), ERROR, "{what} accepted");
        free_instance::<P>(c);
    }
    free_instance::<P>(c);
}

#[test]
fn a_state_saved_in_initialization_mode_restores_outputs_of_its_parameters() {
    let cb = callbacks();
    let c = ready(&cb);
    assert_eq!(set(c, "phi0", 0.3), OK);
    let r32 = get(c, "R[3,2]");
    assert!((r32 - 0.3f64.sin()).abs() < 1e-15);
    // through the bytes (the in-memory copy always kept the mode)
    let mut s: *mut c_void = std::ptr::null_mut();
    // SAFETY: valid out-pointers and a buffer of the size the FMU reports.
    let bytes = unsafe {
        assert_eq!(get_fmu_state::<P>(c, &mut s), OK);
        let mut n = 0usize;
        assert_eq!(serialized_fmu_state_size::<P>(c, s, &mut n), OK);
        let mut buf = vec![0u8; n];
        assert_eq!(
            serialize_fmu_state::<P>(c, s, buf.as_mut_ptr().cast(), n),
            OK
        );
        assert_eq!(free_fmu_state::<P>(c, &mut s), OK);
        buf
    };
    assert_eq!(set(c, "phi0", 0.0), OK);
    assert_eq!(get(c, "R[3,2]"), 0.0);
    // SAFETY: `bytes` holds its length; `s` is a valid out-pointer.
    let st = unsafe { deserialize_fmu_state::<P>(c, bytes.as_ptr().cast(), bytes.len(), &mut s) };
    assert_eq!(st, OK);
    // before: the restored plant reported the state of `new()` (R = I), not of phi0 = 0.3
    assert_eq!(set_fmu_state::<P>(c, s), OK);
    assert!((get(c, "R[3,2]") - r32).abs() < 1e-15);
    // and it still follows the parameters set after the restore
    assert_eq!(set(c, "phi0", -0.2), OK);
    assert!((get(c, "R[3,2]") - (-0.2f64).sin()).abs() < 1e-15);
    assert_eq!(exit_initialization_mode::<P>(c), OK);
    assert!((get(c, "R[3,2]") - (-0.2f64).sin()).abs() < 1e-15);
    // SAFETY: the live state handle.
    assert_eq!(unsafe { free_fmu_state::<P>(c, &mut s) }, OK);
    free_instance::<P>(c);
}
