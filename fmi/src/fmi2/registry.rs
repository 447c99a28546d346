//! The registries of live instances and FMU states, and the guarded entry of every call.

use super::*;

/// A handle registry: handle -> the leaked `Box` it stands for.
///
/// A handle given to the master (an `fmi2Component` or an `fmi2FMUstate`) is not the
/// address of the object but of a small cell (a `u64` serial number) that is allocated for
/// it and **never freed**, so its address is never handed out again. A freed handle is
/// removed from the map and stays rejected for the life of the process, even after the
/// allocator reuses the object's memory for a new instance (before, the handle was the
/// object's address: after free + instantiate it usually equalled the new one and a
/// `fmi2DoStep` through the stale handle returned OK). The cost is bounded: 16 bytes per
/// instantiate or saved state, the cell and its entry in [`RETIRED`] (1 million
/// instantiations keep 16 MB).
pub(crate) type Registry = Mutex<Option<HashMap<usize, usize>>>;

pub(crate) static LIVE: Registry = Mutex::new(None);
pub(crate) static STATES: Registry = Mutex::new(None);
pub(crate) static SERIAL: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
/// The cells of freed handles: kept (never freed, never reused) and reachable, so a leak
/// checker sees retained memory, not a leak.
pub(crate) static RETIRED: Mutex<Vec<usize>> = Mutex::new(Vec::new());

/// Registers `target` and returns a fresh, never reused handle for it.
pub(crate) fn registry_add(set: &Registry, target: usize) -> *mut c_void {
    let cell: &'static mut u64 = Box::leak(Box::new(
        SERIAL.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
    ));
    let handle = cell as *mut u64 as usize;
    set.lock()
        .unwrap_or_else(|e| e.into_inner())
        .get_or_insert_with(HashMap::new)
        .insert(handle, target);
    handle as *mut c_void
}
/// The object behind a live handle.
pub(crate) fn registry_get(set: &Registry, handle: *mut c_void) -> Option<usize> {
    if handle.is_null() {
        return None;
    }
    set.lock()
        .unwrap_or_else(|e| e.into_inner())
        .as_ref()
        .and_then(|s| s.get(&(handle as usize)).copied())
}
/// Unregisters a handle; returns the object it stood for.
pub(crate) fn registry_remove(set: &Registry, handle: *mut c_void) -> Option<usize> {
    if handle.is_null() {
        return None;
    }
    let removed = set
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .as_mut()
        .and_then(|s| s.remove(&(handle as usize)));
    if removed.is_some() {
        RETIRED
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(handle as usize);
    }
    removed
}

/// Runs `f` on the live instance behind `c`; NULL, unknown or freed handles, panics and
/// fatal instances all become an error status without touching memory.
pub(crate) fn with<M: Model>(
    c: *mut c_void,
    call: &str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    let Some(p) = registry_get(&LIVE, c) else {
        eprintln!(
            "{}: {call}: instance handle is NULL or not a live instance",
            M::IDENTIFIER
        );
        return ERROR;
    };
    // SAFETY: `c` is a live handle, so `p` is the `Box<Instance<M>>` leaked by
    // `instantiate` and not yet freed; FMI gives one caller at a time per instance.
    let inst = unsafe { &mut *(p as *mut Instance<M>) };
    if inst.state == ST_FATAL {
        return FATAL;
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            inst.log(
                FATAL,
                "logStatusError",
                &format!("{call}: internal error (panic): {what}"),
            );
            inst.state = ST_FATAL;
            FATAL
        }
    }
}

/// Guards a call that has no instance (panics become a NULL / error result).
pub(crate) fn guarded<T>(fallback: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(fallback)
}
