//! The FMI 2.0 calls on an instance: instantiation, initialisation, get/set, steps and
//! status queries.

use super::*;

/// # Safety
/// The pointers must be NULL or valid NUL-terminated strings / a valid callbacks struct,
/// as FMI 2.0 requires of the importer.
pub unsafe fn instantiate<M: Model>(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    guarded(std::ptr::null_mut(), || {
        if functions.is_null() {
            eprintln!(
                "{}: fmi2Instantiate: callback functions are NULL",
                M::IDENTIFIER
            );
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL and, per the caller's contract, a valid callbacks struct.
        let cb = unsafe { &*functions };
        let cstr = |p: *const c_char| -> Option<String> {
            if p.is_null() {
                None
            } else {
                // SAFETY: non-NULL and NUL-terminated per the caller's contract.
                Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
            }
        };
        let name = cstr(instance_name).unwrap_or_default();
        let mut inst = Instance::<M> {
            name: CString::new(name.clone()).unwrap_or_default(),
            logger: cb.logger,
            env: cb.component_environment,
            logging_on: logging_on != 0,
            enabled: [true; LOG_CATEGORIES.len()],
            state: INSTANTIATED,
            model: M::new(),
            values: M::variables()
                .iter()
                .map(|v| v.start.unwrap_or(0.0))
                .collect(),
            start_values: Vec::new(),
            start_model: M::new(),
            t0: 0.0,
            t: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            dirty: true,
            resources: None,
        };
        inst.start_values = inst.values.clone();
        if cb.logger.is_none() {
            eprintln!(
                "{}: fmi2Instantiate: no logger callback; messages go nowhere",
                M::IDENTIFIER
            );
        }
        if name.is_empty() {
            inst.log(
                ERROR,
                "logStatusError",
                "fmi2Instantiate: instance name is empty",
            );
            return std::ptr::null_mut();
        }
        if fmu_type != CO_SIMULATION {
            inst.log(
                ERROR,
                "logStatusError",
                &format!(
                    "fmi2Instantiate: {} supports Co-Simulation only (fmuType = {fmu_type})",
                    M::IDENTIFIER
                ),
            );
            return std::ptr::null_mut();
        }
        let want = guid::<M>();
        match cstr(fmu_guid) {
            Some(g) if g == want => {}
            got => {
                inst.log(
                    ERROR,
                    "logStatusError",
                    &format!("fmi2Instantiate: Wrong GUID {got:?}, this binary is {want}"),
                );
                return std::ptr::null_mut();
            }
        }
        match cstr(resource_location) {
            Some(uri) => match parse_file_uri(&uri) {
                Some(p) => inst.resources = Some(p),
                None => inst.log(
                    WARNING,
                    "logStatusWarning",
                    &format!("fmi2Instantiate: cannot parse resource location {uri:?}"),
                ),
            },
            None => inst.log(OK, "logEvents", "fmi2Instantiate: no resource location"),
        }
        inst.log(
            OK,
            "logEvents",
            &format!("fmi2Instantiate: {} {want}", M::IDENTIFIER),
        );
        let p = Box::into_raw(Box::new(inst)) as usize;
        registry_add(&LIVE, p)
    })
}

/// `fmi2FreeInstance`: NULL, unknown and already freed handles are ignored.
pub fn free_instance<M: Model>(c: *mut c_void) {
    guarded((), || {
        let Some(p) = registry_remove(&LIVE, c) else {
            return;
        };
        // SAFETY: the handle was live (just removed from the registry), so `p` is the
        // leaked `Box<Instance<M>>` from `instantiate`, freed exactly once here.
        let inst = unsafe { Box::from_raw(p as *mut Instance<M>) };
        inst.log(OK, "logEvents", "fmi2FreeInstance");
        drop(inst);
    })
}

/// # Safety
/// `categories` must point to `n` valid strings when `n > 0`.
pub unsafe fn set_debug_logging<M: Model>(
    c: *mut c_void,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    with::<M>(c, "fmi2SetDebugLogging", |inst| {
        if let Err(s) = inst.check("fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING) {
            return s;
        }
        inst.logging_on = on != 0;
        if n == 0 {
            inst.enabled = [true; LOG_CATEGORIES.len()];
            return OK;
        }
        if categories.is_null() {
            return inst.error("fmi2SetDebugLogging: categories is NULL");
        }
        inst.enabled = [false; LOG_CATEGORIES.len()];
        for k in 0..n {
            // SAFETY: `categories` has `n` entries per the caller's contract.
            let p = unsafe { *categories.add(k) };
            if p.is_null() {
                return inst.error("fmi2SetDebugLogging: a category is NULL");
            }
            // SAFETY: non-NULL, NUL-terminated per the caller's contract.
            let cat = unsafe { CStr::from_ptr(p) }.to_string_lossy();
            match Instance::<M>::category_index(&cat) {
                Some(i) => inst.enabled[i] = true,
                None => {
                    return inst.error(&format!(
                        "fmi2SetDebugLogging: unknown log category {cat:?}"
                    ))
                }
            }
        }
        OK
    })
}

/// `fmi2SetupExperiment`.
pub fn setup_experiment<M: Model>(
    c: *mut c_void,
    _tol_defined: c_int,
    _tol: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> Status {
    with::<M>(c, "fmi2SetupExperiment", |inst| {
        if let Err(s) = inst.check("fmi2SetupExperiment", mask::SETUP_EXPERIMENT) {
            return s;
        }
        if !start.is_finite() {
            return inst.error(&format!(
                "fmi2SetupExperiment: start time {start} is not finite"
            ));
        }
        if stop_defined != 0 && !(stop.is_finite() && stop >= start) {
            return inst.error(&format!(
                "fmi2SetupExperiment: stop time {stop} is before start {start} or not finite"
            ));
        }
        inst.t0 = start;
        inst.t = start;
        inst.last_successful_time = start;
        inst.stop_time = (stop_defined != 0).then_some(stop);
        OK
    })
}

/// `fmi2EnterInitializationMode`.
pub fn enter_initialization_mode<M: Model>(c: *mut c_void) -> Status {
    with::<M>(c, "fmi2EnterInitializationMode", |inst| {
        if let Err(s) = inst.check("fmi2EnterInitializationMode", mask::ENTER_INIT) {
            return s;
        }
        inst.state = INIT;
        inst.dirty = true;
        OK
    })
}

/// `fmi2ExitInitializationMode`: validates the parameters, initialises the model and
/// computes the outputs at the start time.
pub fn exit_initialization_mode<M: Model>(c: *mut c_void) -> Status {
    with::<M>(c, "fmi2ExitInitializationMode", |inst| {
        if let Err(s) = inst.check("fmi2ExitInitializationMode", mask::EXIT_INIT) {
            return s;
        }
        let t0 = inst.t0;
        if let Err(e) = inst.model.initialize(t0, &mut inst.values) {
            return inst.error(&format!("fmi2ExitInitializationMode: {e}"));
        }
        inst.state = STEP_COMPLETE;
        inst.dirty = true;
        if let Err(s) = inst.recompute() {
            return s;
        }
        inst.log(OK, "logEvents", &format!("initialised at t = {t0}"));
        OK
    })
}

/// `fmi2Terminate`.
pub fn terminate<M: Model>(c: *mut c_void) -> Status {
    with::<M>(c, "fmi2Terminate", |inst| {
        if let Err(s) = inst.check("fmi2Terminate", mask::TERMINATE) {
            return s;
        }
        inst.state = ST_TERMINATED;
        OK
    })
}

/// `fmi2Reset`: back to `Instantiated` with the start values.
pub fn reset<M: Model>(c: *mut c_void) -> Status {
    with::<M>(c, "fmi2Reset", |inst| {
        if let Err(s) = inst.check("fmi2Reset", mask::RESET) {
            return s;
        }
        inst.values = inst.start_values.clone();
        inst.model = inst.start_model.clone();
        inst.state = INSTANTIATED;
        inst.t0 = 0.0;
        inst.t = 0.0;
        inst.last_successful_time = 0.0;
        inst.stop_time = None;
        inst.dirty = true;
        inst.log(OK, "logEvents", "fmi2Reset: start values restored");
        OK
    })
}

pub(crate) fn expected(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
    }
}

/// Generic `fmi2Get*`: `read(index, value)` stores one value.
pub(crate) fn get<M: Model>(
    c: *mut c_void,
    call: &str,
    ty: VarType,
    vr: *const c_uint,
    n: usize,
    null_out: bool,
    mut write: impl FnMut(usize, f64),
) -> Status {
    with::<M>(c, call, |inst| {
        if let Err(s) = inst.check(call, mask::GET) {
            return s;
        }
        if n == 0 {
            return OK;
        }
        if vr.is_null() || null_out {
            return inst.error(&format!("{call}: vr or value array is NULL (nvr = {n})"));
        }
        if let Err(s) = inst.recompute() {
            return s;
        }
        let vars = M::variables();
        for k in 0..n {
            // SAFETY: `vr` has `n` entries per FMI; checked non-NULL above.
            let r = unsafe { *vr.add(k) } as usize;
            match vars.get(r) {
                Some(v) if v.ty == ty => write(k, inst.values[r]),
                Some(v) => {
                    return inst.error(&format!(
                        "{call}: value reference {r} is `{}`, a {} variable",
                        v.name,
                        expected(v.ty)
                    ))
                }
                None => return inst.error(&format!("{call}: unknown value reference {r}")),
            }
        }
        OK
    })
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn get_real<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut f64,
) -> Status {
    // SAFETY: `value` has `n` elements per the caller's contract; `get` checks NULL first.
    get::<M>(
        c,
        "fmi2GetReal",
        VarType::Real,
        vr,
        n,
        value.is_null(),
        |k, x| unsafe { *value.add(k) = x },
    )
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn get_integer<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut c_int,
) -> Status {
    // SAFETY: as for `get_real`.
    get::<M>(
        c,
        "fmi2GetInteger",
        VarType::Integer,
        vr,
        n,
        value.is_null(),
        |k, x| unsafe { *value.add(k) = x as c_int },
    )
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn get_boolean<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut c_int,
) -> Status {
    // SAFETY: as for `get_real`.
    get::<M>(
        c,
        "fmi2GetBoolean",
        VarType::Boolean,
        vr,
        n,
        value.is_null(),
        |k, x| unsafe { *value.add(k) = (x != 0.0) as c_int },
    )
}

/// Generic `fmi2Set*`.
pub(crate) fn set<M: Model>(
    c: *mut c_void,
    call: &str,
    ty: VarType,
    vr: *const c_uint,
    n: usize,
    null_in: bool,
    read: impl Fn(usize) -> f64,
) -> Status {
    with::<M>(c, call, |inst| {
        if let Err(s) = inst.check(call, mask::SET) {
            return s;
        }
        if n == 0 {
            return OK;
        }
        if vr.is_null() || null_in {
            return inst.error(&format!("{call}: vr or value array is NULL (nvr = {n})"));
        }
        let vars = M::variables();
        // validate everything first: a rejected call changes nothing
        let mut updates = Vec::with_capacity(n);
        for k in 0..n {
            // SAFETY: `vr` has `n` entries per FMI; checked non-NULL above.
            let r = unsafe { *vr.add(k) } as usize;
            let x = read(k);
            let Some(v) = vars.get(r) else {
                return inst.error(&format!("{call}: unknown value reference {r}"));
            };
            if v.ty != ty {
                return inst.error(&format!(
                    "{call}: value reference {r} is `{}`, a {} variable",
                    v.name,
                    expected(v.ty)
                ));
            }
            match v.causality {
                Causality::Output => return inst.error(&format!("{call}: `{}` is an output and cannot be set", v.name)),
                Causality::Parameter if v.variability == Variability::Fixed && inst.state == STEP_COMPLETE => {
                    return inst.error(&format!("{call}: `{}` is a fixed parameter; set it before fmi2ExitInitializationMode", v.name))
                }
                _ => {}
            }
            if !x.is_finite() {
                return inst.error(&format!("{call}: `{}` = {x} is not finite", v.name));
            }
            updates.push((r, x));
        }
        for (r, x) in updates {
            inst.values[r] = x;
        }
        inst.dirty = true;
        OK
    })
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn set_real<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const f64,
) -> Status {
    // SAFETY: `value` has `n` elements per the caller's contract; `set` checks NULL first.
    set::<M>(
        c,
        "fmi2SetReal",
        VarType::Real,
        vr,
        n,
        value.is_null(),
        |k| unsafe { *value.add(k) },
    )
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn set_integer<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const c_int,
) -> Status {
    // SAFETY: as for `set_real`.
    set::<M>(
        c,
        "fmi2SetInteger",
        VarType::Integer,
        vr,
        n,
        value.is_null(),
        |k| unsafe { *value.add(k) as f64 },
    )
}

/// # Safety
/// `vr` and `value` must hold `n` elements (FMI 2.0).
pub unsafe fn set_boolean<M: Model>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const c_int,
) -> Status {
    // SAFETY: as for `set_real`.
    set::<M>(
        c,
        "fmi2SetBoolean",
        VarType::Boolean,
        vr,
        n,
        value.is_null(),
        |k| unsafe { (*value.add(k) != 0) as u8 as f64 },
    )
}

/// `fmi2GetString` / `fmi2SetString`: these models have no String variables.
pub fn no_strings<M: Model>(c: *mut c_void, call: &str, vr: *const c_uint, n: usize) -> Status {
    with::<M>(c, call, |inst| {
        let allowed = if call.contains("Get") {
            mask::GET
        } else {
            mask::SET
        };
        if let Err(s) = inst.check(call, allowed) {
            return s;
        }
        if n == 0 {
            return OK;
        }
        let _ = vr;
        inst.error(&format!(
            "{call}: {} has no String variables ({n} value references given)",
            M::IDENTIFIER
        ))
    })
}

/// `fmi2DoStep`: advances from `t` to `t + h`.
pub fn do_step<M: Model>(c: *mut c_void, t: f64, h: f64, _no_set_prior: c_int) -> Status {
    with::<M>(c, "fmi2DoStep", |inst| {
        if let Err(s) = inst.check("fmi2DoStep", mask::DO_STEP) {
            return s;
        }
        if !(h.is_finite() && h > 0.0) {
            return inst.error(&format!(
                "fmi2DoStep: communication step size {h} must be positive and finite"
            ));
        }
        if !t.is_finite() {
            return inst.error(&format!(
                "fmi2DoStep: communication point {t} is not finite"
            ));
        }
        let scale = 1.0f64.max(inst.t.abs()).max(h);
        if (t - inst.t).abs() > TIME_TOLERANCE * scale {
            let now = inst.t;
            return inst.error(&format!(
                "fmi2DoStep: communication point {t} does not match the FMU's time {now}"
            ));
        }
        if let Some(stop) = inst.stop_time {
            if t + h > stop + TIME_TOLERANCE * scale {
                return inst.error(&format!(
                    "fmi2DoStep: step to {} would pass the stop time {stop}",
                    t + h
                ));
            }
        }
        // outputs at t must reflect the inputs set at t before the state advances
        if let Err(s) = inst.recompute() {
            return s;
        }
        let t_now = inst.t;
        if let Err(e) = inst.model.do_step(t_now, h, &mut inst.values) {
            inst.log(
                WARNING,
                "logStatusWarning",
                &format!("fmi2DoStep at t = {t_now}: {e}"),
            );
            inst.state = STEP_FAILED;
            return DISCARD;
        }
        inst.t = t_now + h;
        inst.last_successful_time = inst.t;
        inst.dirty = true;
        if let Err(s) = inst.recompute() {
            return s;
        }
        OK
    })
}

/// # Safety
/// `value` must be a valid pointer (FMI 2.0).
pub unsafe fn get_real_status<M: Model>(c: *mut c_void, kind: c_int, value: *mut f64) -> Status {
    with::<M>(c, "fmi2GetRealStatus", |inst| {
        if let Err(s) = inst.check("fmi2GetRealStatus", mask::GET_STATUS) {
            return s;
        }
        if value.is_null() {
            return inst.error("fmi2GetRealStatus: value is NULL");
        }
        if kind != LAST_SUCCESSFUL_TIME {
            return inst.error(&format!(
                "fmi2GetRealStatus: status kind {kind} is not fmi2LastSuccessfulTime"
            ));
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *value = inst.last_successful_time };
        OK
    })
}

/// # Safety
/// `value` must be a valid pointer (FMI 2.0).
pub unsafe fn get_boolean_status<M: Model>(
    c: *mut c_void,
    kind: c_int,
    value: *mut c_int,
) -> Status {
    with::<M>(c, "fmi2GetBooleanStatus", |inst| {
        if let Err(s) = inst.check("fmi2GetBooleanStatus", mask::GET_STATUS) {
            return s;
        }
        if value.is_null() {
            return inst.error("fmi2GetBooleanStatus: value is NULL");
        }
        if kind != TERMINATED {
            return inst.error(&format!(
                "fmi2GetBooleanStatus: status kind {kind} is not fmi2Terminated"
            ));
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *value = (inst.state == ST_TERMINATED) as c_int };
        OK
    })
}

/// Status queries these synchronous models do not support (`fmi2GetStatus`,
/// `fmi2GetIntegerStatus`, `fmi2GetStringStatus`), and other unsupported calls.
pub fn unsupported<M: Model>(c: *mut c_void, call: &str, why: &str) -> Status {
    with::<M>(c, call, |inst| {
        inst.error(&format!("{call}: not supported: {why}"))
    })
}
