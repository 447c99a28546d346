//! FMU states: get, set, free, serialise and (validated) deserialise.

use super::*;

/// `fmi2GetFMUstate`.
///
/// # Safety
/// `out` must be a valid pointer (FMI 2.0).
pub unsafe fn get_fmu_state<M: Model>(c: *mut c_void, out: *mut *mut c_void) -> Status {
    with::<M>(c, "fmi2GetFMUstate", |inst| {
        if let Err(s) = inst.check("fmi2GetFMUstate", mask::FMU_STATE) {
            return s;
        }
        if out.is_null() {
            return inst.error("fmi2GetFMUstate: FMUstate pointer is NULL");
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        let existing = unsafe { *out };
        let snapshot = Box::new(inst.clone());
        if let Some(p) = registry_get(&STATES, existing) {
            // overwrite a state the importer passes back in
            // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
            unsafe { *(p as *mut Instance<M>) = *snapshot };
            return OK;
        }
        let h = registry_add(&STATES, Box::into_raw(snapshot) as usize);
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *out = h };
        OK
    })
}

/// `fmi2SetFMUstate`.
pub fn set_fmu_state<M: Model>(c: *mut c_void, s: *mut c_void) -> Status {
    with::<M>(c, "fmi2SetFMUstate", |inst| {
        if let Err(st) = inst.check("fmi2SetFMUstate", mask::FMU_STATE) {
            return st;
        }
        let Some(p) = registry_get(&STATES, s) else {
            return inst.error("fmi2SetFMUstate: not a live FMU state of this FMU");
        };
        // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
        let saved = unsafe { &*(p as *const Instance<M>) };
        restore(inst, saved);
        OK
    })
}

pub(crate) fn restore<M: Model>(inst: &mut Instance<M>, saved: &Instance<M>) {
    // keep this instance's identity and logging, take the simulation state
    inst.state = saved.state;
    inst.model = saved.model.clone();
    inst.values = saved.values.clone();
    inst.t0 = saved.t0;
    inst.t = saved.t;
    inst.stop_time = saved.stop_time;
    inst.last_successful_time = saved.last_successful_time;
    inst.dirty = true;
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `s` must be NULL or a valid pointer (FMI 2.0).
pub unsafe fn free_fmu_state<M: Model>(c: *mut c_void, s: *mut *mut c_void) -> Status {
    with::<M>(c, "fmi2FreeFMUstate", |inst| {
        if s.is_null() {
            return OK;
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        let p = unsafe { *s };
        if p.is_null() {
            return OK;
        }
        let Some(obj) = registry_remove(&STATES, p) else {
            return inst.error("fmi2FreeFMUstate: not a live FMU state (already freed?)");
        };
        // SAFETY: it was live, so `obj` is a leaked `Box<Instance<M>>`, freed once here.
        drop(unsafe { Box::from_raw(obj as *mut Instance<M>) });
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *s = std::ptr::null_mut() };
        OK
    })
}

const MAGIC: &[u8; 8] = b"BICOFMU\0";
/// Version of the serialized state format.
pub const STATE_FORMAT_VERSION: u32 = 2;

pub(crate) fn serialize_state<M: Model>(s: &Instance<M>) -> Vec<u8> {
    let mut nums = vec![
        s.state as f64,
        s.t0,
        s.t,
        s.stop_time.unwrap_or(f64::NAN),
        s.last_successful_time,
        s.values.len() as f64,
    ];
    nums.extend_from_slice(&s.values);
    let mut model = Vec::new();
    s.model.save(&mut model);
    nums.push(model.len() as f64);
    nums.extend(model);
    let guid = guid::<M>();
    let mut out = Vec::with_capacity(16 + guid.len() + nums.len() * 8);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&STATE_FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    for x in nums {
        out.extend_from_slice(&x.to_le_bytes());
    }
    out
}

pub(crate) fn deserialize_state<M: Model>(
    bytes: &[u8],
    into: &mut Instance<M>,
) -> Result<(), String> {
    let take = |b: &[u8], at: usize, n: usize| {
        b.get(at..at + n)
            .ok_or_else(|| "truncated".to_string())
            .map(|s| s.to_vec())
    };
    if take(bytes, 0, 8)? != MAGIC {
        return Err("not a serialized state of this FMU (bad magic)".into());
    }
    let version = u32::from_le_bytes(take(bytes, 8, 4)?.try_into().expect("4 bytes"));
    if version != STATE_FORMAT_VERSION {
        return Err(format!(
            "state format version {version}, this binary reads {STATE_FORMAT_VERSION}"
        ));
    }
    let glen = u32::from_le_bytes(take(bytes, 12, 4)?.try_into().expect("4 bytes")) as usize;
    let g = String::from_utf8(take(bytes, 16, glen)?).map_err(|_| "bad GUID")?;
    if g != guid::<M>() {
        return Err(format!("state is from another model or version (GUID {g})"));
    }
    let body = &bytes[16 + glen..];
    if body.len() % 8 != 0 {
        return Err("truncated".into());
    }
    let nums: Vec<f64> = body
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    let at = |i: usize| nums.get(i).copied().ok_or_else(|| "truncated".to_string());
    let vars = M::variables();
    if at(5)? != vars.len() as f64 {
        return Err(format!(
            "variable count {} differs from this model's {}",
            at(5)?,
            vars.len()
        ));
    }
    let nvals = vars.len();
    let values = nums.get(6..6 + nvals).ok_or("truncated")?.to_vec();
    let mlen_f = at(6 + nvals)?;
    if mlen_f != nums.len() as f64 - (7 + nvals) as f64 {
        return Err(format!(
            "model data length {mlen_f} does not match the {} numbers present",
            nums.len() - (7 + nvals)
        ));
    }
    let model_data = &nums[7 + nvals..];
    for (name, x) in [
        ("t0", at(1)?),
        ("t", at(2)?),
        ("last successful time", at(4)?),
    ] {
        if !x.is_finite() {
            return Err(format!("state: {name} = {x} is not finite"));
        }
    }
    let stop = at(3)?;
    if stop.is_infinite() {
        return Err(format!("state: stop time = {stop} is not finite"));
    }
    for (v, x) in vars.iter().zip(&values) {
        let ok = match v.ty {
            VarType::Real => true,
            VarType::Integer => {
                x.fract() == 0.0 && (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(x)
            }
            VarType::Boolean => *x == 0.0 || *x == 1.0,
        };
        if !ok {
            return Err(format!(
                "state: `{}` = {x} is not a valid {}",
                v.name,
                expected(v.ty)
            ));
        }
    }
    M::validate_state(&values, model_data)?;
    let mut model = into.model.clone();
    model.load(&values, model_data)?;
    let state_f = at(0)?;
    let state = state_f as u32;
    if state_f != f64::from(state)
        || ![
            INSTANTIATED,
            INIT,
            STEP_COMPLETE,
            STEP_FAILED,
            ST_TERMINATED,
            ST_ERROR,
        ]
        .contains(&state)
    {
        return Err(format!("bad instance state {state}"));
    }
    into.state = state;
    into.t0 = at(1)?;
    into.t = at(2)?;
    let stop = at(3)?;
    into.stop_time = (!stop.is_nan()).then_some(stop);
    into.last_successful_time = at(4)?;
    into.values = values;
    into.model = model;
    into.dirty = true;
    Ok(())
}

/// # Safety
/// `s` must be a state from `fmi2GetFMUstate`; `size` a valid pointer.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: *mut c_void,
    s: *mut c_void,
    size: *mut usize,
) -> Status {
    with::<M>(c, "fmi2SerializedFMUstateSize", |inst| {
        let Some(p) = registry_get(&STATES, s).filter(|_| !size.is_null()) else {
            return inst.error("fmi2SerializedFMUstateSize: not a live FMU state, or size is NULL");
        };
        // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
        let st = unsafe { &*(p as *const Instance<M>) };
        if let Some(why) = st.model.serialization_refused() {
            return inst.error(&format!("fmi2SerializedFMUstateSize: {why}"));
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        unsafe { *size = serialize_state(st).len() };
        OK
    })
}

/// # Safety
/// `bytes` must have room for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: *mut c_void,
    s: *mut c_void,
    bytes: *mut c_char,
    size: usize,
) -> Status {
    with::<M>(c, "fmi2SerializeFMUstate", |inst| {
        let Some(p) = registry_get(&STATES, s).filter(|_| !bytes.is_null()) else {
            return inst.error("fmi2SerializeFMUstate: not a live FMU state, or buffer is NULL");
        };
        // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
        let st = unsafe { &*(p as *const Instance<M>) };
        if let Some(why) = st.model.serialization_refused() {
            return inst.error(&format!("fmi2SerializeFMUstate: {why}"));
        }
        let data = serialize_state(st);
        if data.len() > size {
            return inst.error(&format!(
                "fmi2SerializeFMUstate: buffer of {size} bytes is smaller than {}",
                data.len()
            ));
        }
        // SAFETY: `bytes` has room for `size >= data.len()` bytes per the caller's contract.
        unsafe { std::ptr::copy_nonoverlapping(data.as_ptr(), bytes as *mut u8, data.len()) };
        OK
    })
}

/// # Safety
/// `bytes` must hold `size` bytes; `out` must be a valid pointer.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: *mut c_void,
    bytes: *const c_char,
    size: usize,
    out: *mut *mut c_void,
) -> Status {
    with::<M>(c, "fmi2DeSerializeFMUstate", |inst| {
        if bytes.is_null() || out.is_null() {
            return inst.error("fmi2DeSerializeFMUstate: buffer or state pointer is NULL");
        }
        // SAFETY: `bytes` holds `size` bytes per the caller's contract.
        let data = unsafe { std::slice::from_raw_parts(bytes as *const u8, size) };
        let mut snapshot = inst.clone();
        if let Err(e) = deserialize_state(data, &mut snapshot) {
            return inst.error(&format!("fmi2DeSerializeFMUstate: {e}"));
        }
        // SAFETY: non-NULL, valid per the caller's contract.
        let existing = unsafe { *out };
        if let Some(p) = registry_get(&STATES, existing) {
            // SAFETY: the object of a live state handle is a leaked `Box<Instance<M>>`.
            unsafe { *(p as *mut Instance<M>) = snapshot };
        } else {
            let h = registry_add(&STATES, Box::into_raw(Box::new(snapshot)) as usize);
            // SAFETY: non-NULL, valid per the caller's contract.
            unsafe { *out = h };
        }
        OK
    })
}
