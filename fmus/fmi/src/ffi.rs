//! The C side: every fmi2* function as a generic `unsafe fn` over a [`Model`], which
//! [`export_fmu!`](crate::export_fmu) wraps in `#[no_mangle] extern "C"` symbols.
//!
//! Each entry point (1) checks the component against the registry of live instances, so a
//! NULL, foreign or already freed pointer is refused instead of dereferenced, (2) checks pointer
//! arguments for NULL, (3) runs the safe logic of `instance.rs` inside `catch_unwind`: a panic
//! becomes fmi2Error (the instance moves to the error state), never an abort of the host.

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::c_types::*;
use crate::describe::Described;
use crate::instance::{decode_snapshot, encode_snapshot, Instance, Snapshot};
use crate::logger::{Logger, CATEGORIES};
use crate::model::{Context, Model};
use crate::registry::{self, Kind};
use crate::state_machine::{Call, State};
use crate::variables::{Value, VarType};

/// The text of a panic payload.
fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Run `f` on a live instance under the panic guard.
///
/// # Safety
/// `c` must be NULL or a pointer this layer returned (checked against the registry).
unsafe fn with<M: Model>(
    c: Fmi2Component,
    name: &str,
    f: impl FnOnce(&mut Instance<M>) -> Fmi2Status,
) -> Fmi2Status {
    if c.is_null() || !registry::contains(c as usize, Kind::Instance) {
        eprintln!("{name}: the component pointer is NULL, freed or not an instance of this FMU");
        return FMI2_ERROR;
    }
    // SAFETY: registered pointers are live Box<Instance<M>> of this library's one Model type.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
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

fn status(r: Result<(), Fmi2Status>) -> Fmi2Status {
    match r {
        Ok(()) => FMI2_OK,
        Err(s) => s,
    }
}

/// A slice from a C array; NULL with n > 0 is an error (logged by the caller).
///
/// # Safety
/// `p` must point to `n` valid elements when non-NULL.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the host guarantees n elements behind p (FMI 2.0 calling convention).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// `p` must point to `n` writable elements when non-NULL.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as above, writable.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// # Safety
/// `s` must be NULL or a NUL-terminated string.
unsafe fn text<'a>(s: *const c_char) -> Option<&'a str> {
    // SAFETY: checked for NULL; the host passes NUL-terminated strings.
    (!s.is_null())
        .then(|| unsafe { CStr::from_ptr(s) }.to_str().ok())
        .flatten()
}

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate.
///
/// # Safety
/// Pointer arguments must be NULL or valid as FMI 2.0 defines them.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    d: Result<std::sync::Arc<Described>, String>,
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            eprintln!("fmi2Instantiate: the callback functions pointer is NULL");
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL, points to the host's fmi2CallbackFunctions.
        let f = unsafe { &*functions };
        let logger = Logger::new(f.logger, f.component_environment, logging_on != FMI2_FALSE);
        // SAFETY: NULL or NUL-terminated.
        let Some(name) = (unsafe { text(instance_name) }) else {
            logger.log_error("?", "fmi2Instantiate: instanceName is NULL or not UTF-8");
            return std::ptr::null_mut();
        };
        let fail = |m: &str| {
            logger.log_error(name, &format!("fmi2Instantiate: {m}"));
            std::ptr::null_mut()
        };
        let d = match d {
            Ok(d) => d,
            Err(e) => return fail(&e),
        };
        if fmu_type != FMI2_CO_SIMULATION {
            return fail("this FMU supports co-simulation only (fmuType must be fmi2CoSimulation)");
        }
        // SAFETY: NULL or NUL-terminated.
        match unsafe { text(guid) } {
            None => return fail("fmuGUID is NULL"),
            Some(g) if g != d.guid => {
                return fail(&format!(
                    "fmuGUID {g} does not match this binary's {}; the modelDescription.xml and the \
                     binary come from different builds: repackage the FMU",
                    d.guid
                ))
            }
            _ => {}
        }
        // SAFETY: NULL or NUL-terminated.
        let resource_dir = match unsafe { text(resource_location) } {
            None | Some("") => None,
            Some(loc) => match crate::uri::resource_dir(loc) {
                Ok(p) => Some(p),
                Err(e) => return fail(&e),
            },
        };
        let ctx = Context {
            instance_name: name.to_string(),
            resource_dir,
            start_time: 0.0,
            logger: logger.clone(),
        };
        let p = Box::into_raw(Box::new(Instance::<M>::new(d, ctx)));
        registry::insert(p as usize, Kind::Instance);
        p as Fmi2Component
    }));
    r.unwrap_or_else(|p| {
        eprintln!(
            "fmi2Instantiate: internal error (panic: {})",
            panic_text(&*p)
        );
        std::ptr::null_mut()
    })
}

/// fmi2FreeInstance.
///
/// # Safety
/// `c` must be NULL or a pointer this layer returned.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    if c.is_null() || !registry::remove(c as usize, Kind::Instance) {
        eprintln!("fmi2FreeInstance: the component is NULL or was already freed; ignored");
        return;
    }
    // SAFETY: it was registered, so it is a Box<Instance<M>> not yet freed.
    let b = unsafe { Box::from_raw(c as *mut Instance<M>) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(b)));
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetDebugLogging", |i| {
            if let Err(s) = i.allow(Call::SetDebugLogging, "fmi2SetDebugLogging") {
                return s;
            }
            let Some(cats) = slice(categories, n) else {
                return i.error("fmi2SetDebugLogging: nCategories > 0 but categories is NULL");
            };
            let mut enabled = Vec::new();
            for &p in cats {
                // a NULL entry is skipped
                let Some(cat) = text(p) else { continue };
                if !CATEGORIES.iter().any(|(n, _)| *n == cat) {
                    return i.error(&format!(
                        "fmi2SetDebugLogging: unknown log category {cat:?}; known: {}",
                        CATEGORIES
                            .iter()
                            .map(|c| c.0)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
                enabled.push(cat.to_string());
            }
            i.ctx.logger.debug = on != FMI2_FALSE;
            i.ctx.logger.enabled = enabled;
            FMI2_OK
        })
    }
}

/// fmi2SetupExperiment.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start: Fmi2Real,
    stop_defined: Fmi2Boolean,
    stop: Fmi2Real,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetupExperiment", |i| {
            status(i.setup_experiment(start, (stop_defined != FMI2_FALSE).then_some(stop)))
        })
    }
}

/// fmi2EnterInitializationMode / Exit / Terminate / Reset.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn simple<M: Model>(c: Fmi2Component, call: Call) -> Fmi2Status {
    let name = match call {
        Call::EnterInitializationMode => "fmi2EnterInitializationMode",
        Call::ExitInitializationMode => "fmi2ExitInitializationMode",
        Call::Terminate => "fmi2Terminate",
        _ => "fmi2Reset",
    };
    unsafe {
        with::<M>(c, name, |i| {
            status(match call {
                Call::EnterInitializationMode => i.enter_initialization(),
                Call::ExitInitializationMode => i.exit_initialization(),
                Call::Terminate => i.terminate(),
                _ => i.reset(),
            })
        })
    }
}

/// The C representation of one base type, for the generic get/set.
pub trait CValue: Copy {
    const TYPE: VarType;
    const GET: &'static str;
    const SET: &'static str;
    /// # Safety
    /// For strings: `self` is NULL or NUL-terminated.
    unsafe fn to_value(self) -> Option<Value>;
}
impl CValue for Fmi2Real {
    const TYPE: VarType = VarType::Real;
    const GET: &'static str = "fmi2GetReal";
    const SET: &'static str = "fmi2SetReal";
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Real(self))
    }
}
impl CValue for Fmi2Integer {
    const TYPE: VarType = VarType::Integer;
    const GET: &'static str = "fmi2GetInteger";
    const SET: &'static str = "fmi2SetInteger";
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Integer(self))
    }
}
/// Booleans are passed as fmi2Boolean (int); this newtype keeps them apart from Integer.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct CBool(pub Fmi2Boolean);
impl CValue for CBool {
    const TYPE: VarType = VarType::Boolean;
    const GET: &'static str = "fmi2GetBoolean";
    const SET: &'static str = "fmi2SetBoolean";
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Boolean(self.0 != FMI2_FALSE))
    }
}
impl CValue for Fmi2String {
    const TYPE: VarType = VarType::String;
    const GET: &'static str = "fmi2GetString";
    const SET: &'static str = "fmi2SetString";
    unsafe fn to_value(self) -> Option<Value> {
        // SAFETY: NULL or NUL-terminated, by the FMI calling convention.
        unsafe { text(self) }.map(|s| Value::String(s.to_string()))
    }
}

/// fmi2Get{Real,Integer,Boolean,String}.
///
/// # Safety
/// FMI 2.0 pointer rules: `vr` and `out` have `n` elements.
pub unsafe fn get<M: Model, T: CValue>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    out: *mut T,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, T::GET, |i| {
            let (Some(vrs), Some(out)) = (slice(vr, n), slice_mut(out, n)) else {
                return i.error(&format!("{}: vr or value is NULL with nvr = {n}", T::GET));
            };
            let values = match i.get(vrs, T::TYPE, T::GET) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if T::TYPE != VarType::String {
                for (o, &vr) in out.iter_mut().zip(vrs) {
                    // write through the concrete type of T (the types were checked by get)
                    let dst = o as *mut T;
                    match values.get(vr) {
                        Some(Value::Real(x)) => *(dst as *mut Fmi2Real) = *x,
                        Some(Value::Integer(x)) => *(dst as *mut Fmi2Integer) = *x,
                        Some(Value::Boolean(b)) => {
                            *(dst as *mut Fmi2Boolean) = if *b { FMI2_TRUE } else { FMI2_FALSE }
                        }
                        _ => {}
                    }
                }
                return FMI2_OK;
            }
            let texts: Vec<CString> = vrs
                .iter()
                .map(|&vr| match values.get(vr) {
                    Some(Value::String(s)) => {
                        CString::new(s.replace('\0', "")).expect("NULs removed")
                    }
                    _ => CString::default(),
                })
                .collect();
            i.strings = texts;
            for (o, cs) in out.iter_mut().zip(&i.strings) {
                *(o as *mut T as *mut Fmi2String) = cs.as_ptr();
            }
            FMI2_OK
        })
    }
}

/// fmi2Set{Real,Integer,Boolean,String}.
///
/// # Safety
/// FMI 2.0 pointer rules: `vr` and `values` have `n` elements.
pub unsafe fn set<M: Model, T: CValue>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    values: *const T,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, T::SET, |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, n), slice(values, n)) else {
                return i.error(&format!("{}: vr or value is NULL with nvr = {n}", T::SET));
            };
            status(i.set(vrs, |k| vals[k].to_value(), T::SET))
        })
    }
}

/// fmi2DoStep.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn do_step<M: Model>(c: Fmi2Component, t: Fmi2Real, h: Fmi2Real) -> Fmi2Status {
    unsafe { with::<M>(c, "fmi2DoStep", |i| status(i.do_step(t, h))) }
}

/// fmi2GetFMUstate: allocate a snapshot, or overwrite the one `*state` points to.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetFMUstate", |i| {
            if state.is_null() {
                return i.error("fmi2GetFMUstate: FMUstate is NULL");
            }
            let snap = match i.snapshot() {
                Ok(s) => s,
                Err(s) => return s,
            };
            let old = *state;
            if !old.is_null() && registry::contains(old as usize, Kind::State) {
                *(old as *mut Snapshot) = snap;
            } else {
                let p = Box::into_raw(Box::new(snap));
                registry::insert(p as usize, Kind::State);
                *state = p as Fmi2FmuState;
            }
            FMI2_OK
        })
    }
}

/// A live snapshot pointer, or an error message.
unsafe fn snapshot_ref<'a>(p: Fmi2FmuState) -> Result<&'a Snapshot, &'static str> {
    if p.is_null() || !registry::contains(p as usize, Kind::State) {
        Err("the FMU state is NULL, freed or not made by this FMU")
    } else {
        // SAFETY: registered snapshot pointers are live Box<Snapshot>.
        Ok(unsafe { &*(p as *const Snapshot) })
    }
}

/// fmi2SetFMUstate.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetFMUstate", |i| match snapshot_ref(state) {
            Ok(s) => {
                let s = s.clone();
                status(i.restore(&s))
            }
            Err(e) => i.error(&format!("fmi2SetFMUstate: {e}")),
        })
    }
}

/// fmi2FreeFMUstate.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    unsafe {
        with::<M>(c, "fmi2FreeFMUstate", |i| {
            if let Err(s) = i.allow(Call::FreeFmuState, "fmi2FreeFMUstate") {
                return s;
            }
            if state.is_null() {
                return i.error("fmi2FreeFMUstate: FMUstate is NULL");
            }
            let p = *state;
            if p.is_null() {
                return FMI2_OK; // freeing NULL is a no-op
            }
            if !registry::remove(p as usize, Kind::State) {
                return i.error(
                    "fmi2FreeFMUstate: the FMU state was already freed or not made by this FMU",
                );
            }
            drop(Box::from_raw(p as *mut Snapshot));
            *state = std::ptr::null_mut();
            FMI2_OK
        })
    }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn serialized_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializedFMUstateSize", |i| {
            if let Err(s) = i.allow(Call::SerializedFmuStateSize, "fmi2SerializedFMUstateSize") {
                return s;
            }
            if size.is_null() {
                return i.error("fmi2SerializedFMUstateSize: size is NULL");
            }
            match snapshot_ref(state)
                .map_err(String::from)
                .and_then(encode_snapshot)
            {
                Ok(b) => {
                    *size = b.len();
                    FMI2_OK
                }
                Err(e) => i.error(&format!("fmi2SerializedFMUstateSize: {e}")),
            }
        })
    }
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// FMI 2.0 pointer rules: `bytes` has `size` writable bytes.
pub unsafe fn serialize<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializeFMUstate", |i| {
            if let Err(s) = i.allow(Call::SerializeFmuState, "fmi2SerializeFMUstate") {
                return s;
            }
            let b = match snapshot_ref(state)
                .map_err(String::from)
                .and_then(encode_snapshot)
            {
                Ok(b) => b,
                Err(e) => return i.error(&format!("fmi2SerializeFMUstate: {e}")),
            };
            if b.len() != size {
                return i.error(&format!(
                    "fmi2SerializeFMUstate: size {size} differs from fmi2SerializedFMUstateSize {}",
                    b.len()
                ));
            }
            let Some(out) = slice_mut(bytes as *mut u8, size) else {
                return i.error("fmi2SerializeFMUstate: serializedState is NULL");
            };
            out.copy_from_slice(&b);
            FMI2_OK
        })
    }
}

/// fmi2DeSerializeFMUstate.
///
/// # Safety
/// FMI 2.0 pointer rules: `bytes` has `size` bytes.
pub unsafe fn deserialize<M: Model>(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, "fmi2DeSerializeFMUstate", |i| {
            if let Err(s) = i.allow(Call::DeSerializeFmuState, "fmi2DeSerializeFMUstate") {
                return s;
            }
            let (Some(b), false) = (slice(bytes as *const u8, size), state.is_null()) else {
                return i.error("fmi2DeSerializeFMUstate: serializedState or FMUstate is NULL");
            };
            match decode_snapshot(b) {
                Ok(s) if s.guid != i.d.guid => i.error(
                    "fmi2DeSerializeFMUstate: the state belongs to another FMU (GUID differs)",
                ),
                Ok(s) => {
                    let p = Box::into_raw(Box::new(s));
                    registry::insert(p as usize, Kind::State);
                    *state = p as Fmi2FmuState;
                    FMI2_OK
                }
                Err(e) => i.error(&format!("fmi2DeSerializeFMUstate: {e}")),
            }
        })
    }
}

/// A function the capability flags declare unsupported: fmi2Error with a message.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn unsupported<M: Model>(
    c: Fmi2Component,
    call: Call,
    name: &str,
    why: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if let Err(s) = i.allow(call, name) {
                return s;
            }
            i.error(&format!("{name} is not supported: {why}"))
        })
    }
}

/// fmi2GetStatus and the typed variants: `kind` answered for what the standard defines.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_status<M: Model, T>(
    c: Fmi2Component,
    name: &str,
    kind: Fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>, Fmi2StatusKind) -> Option<T>,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if let Err(s) = i.allow(Call::GetStatus, name) {
                return s;
            }
            if value.is_null() {
                return i.error(&format!("{name}: value is NULL"));
            }
            match answer(i, kind) {
                Some(v) => {
                    *value = v;
                    FMI2_OK
                }
                None => {
                    let msg = format!("{name}: status kind {kind} is not defined for this call (fmi2DoStep never returns fmi2Pending)");
                    i.ctx.logger.log_error(&i.ctx.instance_name, &msg);
                    FMI2_DISCARD
                }
            }
        })
    }
}
