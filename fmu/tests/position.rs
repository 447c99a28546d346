//! BicopterController's position modes: reference 3 (flat reference from the
//! inputs) and 4 (the built-in figure-eight), through the FMI 2.0 layer the cdylib exports
//! and through the model directly: zero error at hover gives `m g` and no torque, bad
//! position gains are refused with the parameter's name, and the position integral is part
//! of the FMU state, validated when a state is restored.

use controller::estimation::position::POSITION_STATE_LEN;
use controller::flight::CORE_POSITION_AT;
use controller::params::Params;
use fmu::fmi2::*;
use fmu::model::Model;
use fmu::models::controller::BicopterController;
use std::ffi::{c_uint, c_void, CString};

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

fn vr(name: &str) -> c_uint {
    C::variables()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}")) as c_uint
}

fn set(c: *mut c_void, name: &str, x: f64) {
    let r = [vr(name)];
    // SAFETY: one value reference and one value, as declared.
    assert_eq!(unsafe { set_real::<C>(c, r.as_ptr(), 1, &x) }, OK, "{name}");
}

fn set_int(c: *mut c_void, name: &str, x: i32) {
    let r = [vr(name)];
    // SAFETY: one value reference and one value, as declared.
    assert_eq!(
        unsafe { set_integer::<C>(c, r.as_ptr(), 1, &x) },
        OK,
        "{name}"
    );
}

fn get(c: *mut c_void, name: &str) -> f64 {
    let r = [vr(name)];
    let mut x = f64::NAN;
    // SAFETY: one value reference and room for one value.
    assert_eq!(
        unsafe { get_real::<C>(c, r.as_ptr(), 1, &mut x) },
        OK,
        "{name}"
    );
    x
}

fn get_int(c: *mut c_void, name: &str) -> i32 {
    let r = [vr(name)];
    let mut x = -1;
    // SAFETY: one value reference and room for one value.
    assert_eq!(
        unsafe { get_integer::<C>(c, r.as_ptr(), 1, &mut x) },
        OK,
        "{name}"
    );
    x
}

/// An instance in Initialization Mode with `reference` set.
fn instance(cb: &CallbackFunctions, reference: i32) -> *mut c_void {
    let guid = CString::new(guid::<C>()).unwrap();
    // SAFETY: valid NUL-terminated strings and a valid callbacks struct, as FMI requires.
    let c = unsafe {
        instantiate::<C>(
            c"controller".as_ptr(),
            CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    assert_eq!(setup_experiment::<C>(c, 0, 0.0, 0.0, 0, 0.0), OK);
    set_int(c, "reference", reference);
    assert_eq!(enter_initialization_mode::<C>(c), OK);
    c
}

fn set3(c: *mut c_void, base: &str, x: [f64; 3]) {
    for (i, xi) in x.iter().enumerate() {
        set(c, &format!("{base}[{}]", i + 1), *xi);
    }
}

fn get3(c: *mut c_void, base: &str) -> [f64; 3] {
    [1, 2, 3].map(|i| get(c, &format!("{base}[{i}]")))
}

/// Checks the hover command: `F_z = m g`, half the weight per rotor, no tilt, no torque.
fn assert_hover(c: *mut c_void, tol: f64) {
    let p = Params::PAPER;
    let w = p.m * p.g;
    assert!(
        (get(c, "F_z") - w).abs() <= tol * w,
        "F_z {}",
        get(c, "F_z")
    );
    for side in ["f_l", "f_r"] {
        assert!((get(c, side) - w / 2.0).abs() <= tol * w, "{side}");
    }
    for name in ["beta_l", "beta_r", "tau[1]", "tau[2]", "tau[3]"] {
        assert!(get(c, name).abs() <= tol, "{name} = {}", get(c, name));
    }
    assert_eq!(get3(c, "e_x"), [0.0; 3]);
    assert_eq!(get_int(c, "force_limit"), 0);
    assert_eq!(get_int(c, "saturation_bits"), 0);
}

#[test]
fn zero_error_at_hover_gives_m_g_thrust_and_zero_torque() {
    let cb = callbacks();
    // reference 3: the flat reference from the inputs, away from the origin
    let c = instance(&cb, 3);
    let x = [1.0, -2.0, 0.6];
    set3(c, "xi", x);
    set3(c, "x_d", x);
    // the command is consistent in Initialization Mode already (libcosim reads it there)
    assert_hover(c, 0.0);
    assert_eq!(exit_initialization_mode::<C>(c), OK);
    for k in 0..50 {
        assert_hover(c, 0.0);
        assert_eq!(get3(c, "xi_d"), x);
        assert_eq!(do_step::<C>(c, k as f64 * 0.02, 0.02, 1), OK);
    }
    // the integral stays zero at zero error
    assert_eq!(get3(c, "int_e_x"), [0.0; 3]);
    // a position error tilts the thrust toward the target: 10 cm short in x
    set(c, "xi[1]", 0.9);
    assert_eq!(do_step::<C>(c, 1.0, 0.02, 1), OK);
    let e = get3(c, "e_x");
    assert!(
        (e[0] + 0.1).abs() < 1e-12 && e[1] == 0.0 && e[2] == 0.0,
        "{e:?}"
    );
    assert!(
        get(c, "theta_d") > 0.0,
        "pitch forward (NWU: +theta moves +x)"
    );
    free_instance::<C>(c);

    // reference 4: the figure-eight starts at rest at its centre after a smooth ramp
    let c = instance(&cb, 4);
    set3(c, "xi", [0.0, 0.0, 0.6]);
    assert_eq!(exit_initialization_mode::<C>(c), OK);
    assert_hover(c, 1e-12);
    assert_eq!(get3(c, "xi_d"), [0.0, 0.0, 0.6]);
    free_instance::<C>(c);
}

/// The parameter values as the model sees them: start values, then `changes`.
fn values(changes: &[(&str, f64)]) -> Vec<f64> {
    let mut v: Vec<f64> = C::variables()
        .iter()
        .map(|x| x.start.unwrap_or(0.0))
        .collect();
    for (name, x) in changes {
        v[vr(name) as usize] = *x;
    }
    v
}

#[test]
fn bad_position_gains_are_refused_with_the_parameter_name() {
    for (name, bad) in [
        ("position.gains.k_x[2]", 0.0),
        ("position.gains.k_v[1]", -1.0),
        ("position.gains.k_v[3]", 1e3),
        ("position.gains.k_i[3]", 101.0),
        ("position.gains.i_max", 6.0),
        ("position.gains.i_zone", -0.1),
        ("position.gains.tilt_max", 1.2),
        ("position.gains.min_thrust_to_weight", 0.99),
        ("position.gains.max_thrust_to_weight", 2.0),
        ("eight_center[1]", 1e9),
    ] {
        for reference in [3, 4] {
            if name.starts_with("eight_center") && reference == 3 {
                continue; // only the figure-eight has a centre
            }
            let mut v = values(&[("reference", reference as f64), (name, bad)]);
            let err = C::new().initialize(0.0, &mut v).unwrap_err();
            assert!(err.contains(&format!("`{name}`")), "{name}: {err}");
            // through the FMI layer: Initialization Mode is not left
            let cb = callbacks();
            let c = instance(&cb, reference);
            set(c, name, bad);
            assert_eq!(exit_initialization_mode::<C>(c), ERROR, "{name}");
            free_instance::<C>(c);
        }
    }
    // the altitude-law modes do not use them (a campaign varying m keeps working)
    let mut v = values(&[("reference", 2.0), ("position.gains.k_x[2]", 0.0)]);
    assert!(C::new().initialize(0.0, &mut v).is_ok());
    // the drag feed-forward, in every position mode
    for reference in [3.0, 4.0] {
        for (name, bad) in [
            ("position.gains.drag[1]", -0.1),
            ("position.gains.drag[3]", 6.0),
            ("position.gains.drag[2]", f64::NAN),
        ] {
            let mut v = values(&[("reference", reference), (name, bad)]);
            let err = C::new().initialize(0.0, &mut v).unwrap_err();
            assert!(err.contains(&format!("`{name}`")), "{name}: {err}");
        }
    }
    // in estimator mode (the flow inputs): the filter's start and the failsafe
    let mut v = values(&[("reference", 3.0), ("use_estimator", 1.0)]);
    assert!(C::new().initialize(0.0, &mut v).is_ok());
    for (name, bad) in [
        ("start_x", f64::NAN),
        ("start_y", 1e5),
        ("position.failsafe.timeout_s", 0.0),
        ("position.failsafe.descent_rate", 5.0),
        ("position.failsafe.landed_z", -1.0),
        ("flow_rate_hz", 0.5),
        ("flow_counts_per_deg", f64::INFINITY),
    ] {
        let mut v = values(&[("reference", 4.0), ("use_estimator", 1.0), (name, bad)]);
        let err = C::new().initialize(0.0, &mut v).unwrap_err();
        assert!(err.contains(&format!("`{name}`")), "{name}: {err}");
        assert!(!err.contains("parameter parameter"), "{name}: {err}");
        // without the estimator they are not used
        let mut v = values(&[("reference", 4.0), (name, bad)]);
        assert!(C::new().initialize(0.0, &mut v).is_ok(), "{name}");
    }
    // the shaping's limits are read in either mode
    for (name, bad) in [
        ("position.shaping.margin", 0.0),
        ("position.shaping.servo_rate_max", f64::NAN),
    ] {
        for estimator in [0.0, 1.0] {
            let mut v = values(&[
                ("reference", 4.0),
                ("use_estimator", estimator),
                (name, bad),
            ]);
            let err = C::new().initialize(0.0, &mut v).unwrap_err();
            assert!(err.contains(&format!("`{name}`")), "{name}: {err}");
        }
    }
    let mut v = values(&[("reference", 5.0)]);
    let err = C::new().initialize(0.0, &mut v).unwrap_err();
    assert!(err.contains("`reference` = 5"), "{err}");
}

#[test]
fn the_position_integral_is_saved_restored_and_validated() {
    // hold 5 cm off the reference at rest, flown as given (not shaped): the integral grows
    // (velocity error within i_zone)
    let mut v = values(&[
        ("reference", 3.0),
        ("x_d[3]", 0.6),
        ("xi[3]", 0.6),
        ("position.shaping.enabled", 0.0),
    ]);
    v[vr("xi[1]") as usize] = 0.05;
    let mut a = C::new();
    a.initialize(0.0, &mut v).unwrap();
    let period = 0.02;
    for k in 0..25 {
        let t = k as f64 * period;
        a.calculate(t, &mut v).unwrap();
        // a second evaluation at the same instant (the master set inputs again) does not
        // integrate twice
        a.calculate(t, &mut v).unwrap();
        a.do_step(t, period, &mut v).unwrap();
    }
    let i = v[vr("int_e_x[1]") as usize];
    assert!((i - 25.0 * 0.05 * period).abs() < 1e-12, "integral {i}");
    let mut data = Vec::new();
    a.save(&mut data);
    C::validate_state(&v, &data).unwrap();
    // restored into a fresh instance, both continue identically
    let mut b = C::new();
    b.load(&v, &data).unwrap();
    let mut w = v.clone();
    for k in 25..60 {
        let t = k as f64 * period;
        a.calculate(t, &mut v).unwrap();
        b.calculate(t, &mut w).unwrap();
        a.do_step(t, period, &mut v).unwrap();
        b.do_step(t, period, &mut w).unwrap();
    }
    assert_eq!(v, w);
    // an integral beyond the anti-windup clamp (k_i i <= i_max: |i| <= 5 m s) or not
    // finite is refused, by validation and by load: the law's integral in the flight core's
    // state, after the FMU's six numbers and the position filter's state
    let at = 6 + CORE_POSITION_AT + POSITION_STATE_LEN;
    assert_eq!(data[at], i, "the integral's place in the state");
    for (k, bad, why) in [
        (0, 10.0, "position integral"),
        (1, -6.0, "position integral"),
        (2, f64::NAN, "not finite"),
    ] {
        let mut d = data.clone();
        d[at + k] = bad;
        let err = C::validate_state(&v, &d).unwrap_err();
        assert!(err.contains(why), "{err}");
        assert!(C::new().load(&v, &d).is_err());
    }
    // a state without the flight core is refused once initialised
    for n in [6, 7, data.len() - 1] {
        let err = C::validate_state(&v, &data[..n]).unwrap_err();
        assert!(err.contains("does not match"), "{n}: {err}");
    }
}
