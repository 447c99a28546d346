//! The flow + range module in the FMUs: the plant's flow outputs (the noiseless
//! truth in profile 0, `vehicle::flow::FlowSensor` at 100 Hz in profile 1) and their part
//! of the saved state; the controller's position control in estimator mode, whose FMU
//! state is copied by fmi2Get/SetFMUstate but has no serialised form yet.

use fmu::fmi2::*;
use fmu::model::Model;
use fmu::models::controller::BicopterController;
use fmu::models::plant::BicopterPlant;
use std::ffi::{c_uint, c_void, CString};

use fmu::model::index_by_name as index;

fn values<M: Model>(changes: &[(&str, f64)]) -> Vec<f64> {
    let ix = index::<M>();
    let mut v = fmu::model::start_values::<M>();
    for (n, x) in changes {
        v[ix[*n]] = *x;
    }
    v
}

const FLOW: [&str; 6] = [
    "flow_rate[1]",
    "flow_rate[2]",
    "flow_quality",
    "flow_range",
    "flow_valid",
    "flow_time",
];

fn flow(v: &[f64]) -> Vec<f64> {
    let ix = index::<BicopterPlant>();
    FLOW.iter().map(|n| v[ix[*n]]).collect()
}

#[test]
fn ideal_plant_outputs_the_true_flow() {
    // level at 2 m, 1 m/s forward and 0.5 m/s left, rolling at 0.1 rad/s:
    // flow = (Omega_x + v_y / r, Omega_y - v_x / r) = (0.35, -0.5) rad/s
    let mut v = values::<BicopterPlant>(&[
        ("xi0[3]", 2.0),
        ("v0[1]", 1.0),
        ("v0[2]", 0.5),
        ("Omega0[1]", 0.1),
    ]);
    let mut p = BicopterPlant::new();
    p.initialize(0.0, &mut v).unwrap();
    p.calculate(0.0, &mut v).unwrap();
    let f = flow(&v);
    assert!(
        (f[0] - 0.35).abs() < 1e-12 && (f[1] + 0.5).abs() < 1e-12,
        "{f:?}"
    );
    assert_eq!(&f[2..], &[255.0, 2.0, 1.0, 0.0]);
    // upside down: the axis misses the ground
    let mut v = values::<BicopterPlant>(&[("xi0[3]", 2.0), ("phi0", 3.0)]);
    p.initialize(0.0, &mut v).unwrap();
    p.calculate(0.0, &mut v).unwrap();
    assert_eq!(flow(&v), [0.0, 0.0, 0.0, -1.0, 0.0, 0.0]);
}

fn realistic_at_1m(seed: f64) -> (BicopterPlant, Vec<f64>) {
    let mut v = values::<BicopterPlant>(&[
        ("profile", 1.0),
        ("seed", seed),
        ("xi0[3]", 1.0),
        ("f_l", 23.0),
        ("f_r", 23.0),
    ]);
    let mut p = BicopterPlant::new();
    p.initialize(0.0, &mut v).unwrap();
    (p, v)
}

#[test]
fn realistic_plant_samples_the_flow_module_at_100_hz_and_saves_it() {
    let h = 0.005;
    let (mut a, mut va) = realistic_at_1m(4.0);
    let mut times = Vec::new();
    for k in 0..40 {
        a.do_step(k as f64 * h, h, &mut va).unwrap();
        a.calculate((k + 1) as f64 * h, &mut va).unwrap();
        let f = flow(&va);
        assert_eq!(f[4], 1.0, "valid at about 1 m: {f:?}");
        // the module's range: the height and its mount on the legs
        let range = 1.0 + vehicle::assembly::FLOW_MOUNT_M;
        assert!(f[2] == 255.0 && (f[3] - range).abs() < 0.1, "{f:?}");
        times.push(f[5]);
    }
    // held between samples: a new one every other 5 ms step
    times.dedup();
    assert_eq!(times.len(), 21, "{times:?}"); // 0, 0.01, .., 0.2 s
    let mut data = Vec::new();
    a.save(&mut data);
    BicopterPlant::validate_state(&va, &data).unwrap();
    let mut b = BicopterPlant::new();
    let mut vb = va.clone();
    b.load(&vb.clone(), &data).unwrap();
    let mut rates = Vec::new();
    for k in 40..80 {
        let t = k as f64 * h;
        a.do_step(t, h, &mut va).unwrap();
        b.do_step(t, h, &mut vb).unwrap();
        a.calculate(t + h, &mut va).unwrap();
        b.calculate(t + h, &mut vb).unwrap();
        assert_eq!(flow(&va), flow(&vb), "step {k}");
        rates.push(flow(&va)[0]);
    }
    rates.dedup();
    assert!(rates.len() > 10, "noisy flow: {rates:?}");
    // the flow block (after 46 numbers) is validated
    for (at, bad) in [
        (46 + 3, 300.0),
        (46 + 4, -0.5),
        (46 + 5, 2.0),
        (46 + 7, 0.0),
        (46 + 14, -1.0),
    ] {
        let mut d = data.clone();
        d[at] = bad;
        let err = BicopterPlant::validate_state(&va, &d).unwrap_err();
        assert!(err.contains("flow"), "{at}: {err}");
    }
    // a profile-0 state has no flow module
    let mut v0 = va.clone();
    v0[index::<BicopterPlant>()["profile"]] = 0.0;
    let err = BicopterPlant::validate_state(&v0, &data).unwrap_err();
    assert!(err.contains("profile"), "{err}");
}

type C = BicopterController;

fn callbacks() -> CallbackFunctions {
    CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

#[test]
fn estimated_position_mode_serialises_its_state_and_refuses_corrupt_bytes() {
    let cb = callbacks();
    let guid = CString::new(guid::<C>()).unwrap();
    // SAFETY: valid NUL-terminated strings and a valid callbacks struct, as FMI requires.
    let c = unsafe {
        instantiate::<C>(
            c"controller".as_ptr(),
            CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    assert_eq!(setup_experiment::<C>(c, 0, 0.0, 0.0, 0, 0.0), OK);
    assert_eq!(enter_initialization_mode::<C>(c), OK);
    let ix = index::<C>();
    let refs = [ix["reference"] as c_uint];
    // SAFETY: one value reference and one value.
    assert_eq!(unsafe { set_integer::<C>(c, refs.as_ptr(), 1, &4) }, OK);
    let refs = [ix["use_estimator"] as c_uint];
    // SAFETY: one value reference and one value.
    assert_eq!(unsafe { set_boolean::<C>(c, refs.as_ptr(), 1, &1) }, OK);
    assert_eq!(exit_initialization_mode::<C>(c), OK);
    for k in 0..4 {
        assert_eq!(do_step::<C>(c, k as f64 * 0.005, 0.005, 1), OK);
    }
    let mut s: *mut c_void = std::ptr::null_mut();
    // SAFETY: a valid out pointer.
    assert_eq!(unsafe { get_fmu_state::<C>(c, &mut s) }, OK);
    let mut size = 0usize;
    // SAFETY: a live state and a valid out pointer.
    assert_eq!(
        unsafe { serialized_fmu_state_size::<C>(c, s, &mut size) },
        OK
    );
    let mut bytes = vec![0u8; size];
    // SAFETY: `bytes` has room for `size` bytes.
    assert_eq!(
        unsafe { serialize_fmu_state::<C>(c, s, bytes.as_mut_ptr() as *mut _, size) },
        OK
    );
    // the bytes restore into a state of the same instance, and that state re-serialises to them
    let mut r: *mut c_void = std::ptr::null_mut();
    // SAFETY: `bytes` holds `size` bytes; a valid out pointer.
    assert_eq!(
        unsafe { deserialize_fmu_state::<C>(c, bytes.as_ptr() as *const _, size, &mut r) },
        OK
    );
    assert_eq!(set_fmu_state::<C>(c, r), OK);
    let mut again = vec![0u8; size];
    // SAFETY: a live state; `again` has room for `size` bytes.
    assert_eq!(
        unsafe { serialize_fmu_state::<C>(c, r, again.as_mut_ptr() as *mut _, size) },
        OK
    );
    assert_eq!(bytes, again);
    // SAFETY: live state handles.
    assert_eq!(unsafe { free_fmu_state::<C>(c, &mut s) }, OK);
    // SAFETY: a live state handle.
    assert_eq!(unsafe { free_fmu_state::<C>(c, &mut r) }, OK);
    free_instance::<C>(c);
    // a truncated position-estimation block is refused on restore
    let v = values::<C>(&[("reference", 4.0), ("use_estimator", 1.0)]);
    let err = C::validate_state(&v, &[0.0; 8]).unwrap_err();
    assert!(err.contains("controller state"), "{err}");
}
