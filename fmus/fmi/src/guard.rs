//! The entry guard every FMI entry point of both versions passes first, after the Reference
//! FMUs' `ASSERT_NOT_NULL` and state checks: the component must be a live instance of this
//! library (checked against the registry, so a NULL, foreign or already freed pointer is
//! refused instead of dereferenced) made by the instantiate function of the entry point's own
//! FMI version, and the safe logic then runs inside `catch_unwind`: a panic becomes
//! fmi2Error/fmi3Error (the instance moves to the error state), never an abort of the host.

use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::c_types::*;
use crate::instance::Instance;
use crate::model::Model;
use crate::registry::{self, Kind};
use crate::state_machine::{Call, State};

/// The text of a panic payload.
pub(crate) fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Whether `c` is a registered instance of this library (NULL is not).
pub(crate) fn registered(c: Fmi2Component) -> bool {
    !c.is_null() && registry::contains(c as usize, Kind::Instance)
}

/// A live instance of `c`, made by the FMI version of the entry point `name`; None (logged)
/// otherwise.
///
/// # Safety
/// `c` must be NULL or a pointer this layer returned (checked against the registry).
pub(crate) unsafe fn live<'a, M: Model>(
    c: Fmi2Component,
    name: &str,
) -> Option<&'a mut Instance<M>> {
    if !registered(c) {
        eprintln!("{name}: the component pointer is NULL, freed or not an instance of this FMU");
        return None;
    }
    // SAFETY: registered pointers are live Box<Instance<M>> of this library's one Model type.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    if !inst.version.owns(name) {
        inst.error(&format!(
            "{name}: this instance was made by {}Instantiate*; drive it with the {} functions",
            inst.version.prefix, inst.version.standard
        ));
        return None;
    }
    Some(inst)
}

/// Run `f` on a live instance under the panic guard.
///
/// # Safety
/// `c` must be NULL or a pointer this layer returned (checked against the registry).
pub unsafe fn with<M: Model>(
    c: Fmi2Component,
    name: &str,
    f: impl FnOnce(&mut Instance<M>) -> Fmi2Status,
) -> Fmi2Status {
    let Some(inst) = (unsafe { live::<M>(c, name) }) else {
        return FMI2_ERROR;
    };
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s,
        Err(p) => {
            inst.state = State::Error;
            inst.error(&format!(
                "{name}: internal error (panic: {}); the instance is in the error state, reset or free it",
                panic_text(&*p)
            ))
        }
    }
}

/// [`with`], once the instance's version allows `call` in its state (a refusal is logged and
/// returned; the state is unchanged).
///
/// # Safety
/// `c` must be NULL or a pointer this layer returned (checked against the registry).
pub unsafe fn with_allowed<M: Model>(
    c: Fmi2Component,
    call: Call,
    name: &str,
    f: impl FnOnce(&mut Instance<M>) -> Fmi2Status,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| match i.allow(call, name) {
            Ok(()) => f(i),
            Err(s) => s,
        })
    }
}

/// Run an instantiation under the panic guard: a panic is reported on stderr (there may be
/// no logger yet) and gives NULL.
pub(crate) fn guard_instantiate(name: &str, f: impl FnOnce() -> Fmi2Component) -> Fmi2Component {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| {
        eprintln!("{name}: internal error (panic: {})", panic_text(&*p));
        std::ptr::null_mut()
    })
}

/// The status of a call of the safe logic: OK, or the status its refusal returned.
pub(crate) fn status(r: Result<(), Fmi2Status>) -> Fmi2Status {
    match r {
        Ok(()) => FMI2_OK,
        Err(s) => s,
    }
}
