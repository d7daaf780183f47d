//! The C side: every fmi2* function as a generic `unsafe fn` over a [`Model`], which
//! [`export_fmu!`](crate::export_fmu) wraps in `#[no_mangle] extern "C"` symbols; the parts
//! FMI 3.0 shares (the guard, get/set of the types both have, FMU states) take the calling
//! function's `name`, so `fmi3/ffi.rs` adds only what FMI 3.0 has of its own.
//!
//! Each entry point (1) checks the component against the registry of live instances, so a
//! NULL, foreign or already freed pointer is refused instead of dereferenced, and that the
//! instance was made by its FMI version's instantiate function, (2) checks pointer
//! arguments for NULL, (3) runs the safe logic of `instance.rs` inside `catch_unwind`: a panic
//! becomes fmi2Error/fmi3Error (the instance moves to the error state), never an abort of the
//! host.

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::c_types::*;
use crate::describe::Described;
use crate::instance::{decode_snapshot, encode_snapshot, Instance, Snapshot};
use crate::logger::{Logger, CATEGORIES};
use crate::model::{Context, Model};
use crate::registry::{self, Kind};
use crate::state_machine::{Call, State, FMI2};
use crate::variables::{Value, VarType};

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

/// A live instance of `c`, made by the FMI version of the entry point `name`; None (logged)
/// otherwise.
///
/// # Safety
/// `c` must be NULL or a pointer this layer returned (checked against the registry).
unsafe fn live<'a, M: Model>(c: Fmi2Component, name: &str) -> Option<&'a mut Instance<M>> {
    if c.is_null() || !registry::contains(c as usize, Kind::Instance) {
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
pub(crate) unsafe fn with<M: Model>(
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

pub(crate) fn status(r: Result<(), Fmi2Status>) -> Fmi2Status {
    match r {
        Ok(()) => FMI2_OK,
        Err(s) => s,
    }
}

/// A slice from a C array; NULL with n > 0 is an error (logged by the caller).
///
/// # Safety
/// `p` must point to `n` valid elements when non-NULL.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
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
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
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
pub(crate) unsafe fn text<'a>(s: *const c_char) -> Option<&'a str> {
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

/// Run an instantiation under the panic guard: a panic is reported on stderr (there may be
/// no logger yet) and gives NULL.
pub(crate) fn guard_instantiate(name: &str, f: impl FnOnce() -> Fmi2Component) -> Fmi2Component {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| {
        eprintln!("{name}: internal error (panic: {})", panic_text(&*p));
        std::ptr::null_mut()
    })
}

/// The description's identifier the host passed (`what`: fmuGUID, instantiationToken) against
/// this binary's; the error names the remedy.
///
/// # Safety
/// `given` is NULL or NUL-terminated.
pub(crate) unsafe fn check_identity(
    given: *const c_char,
    expected: &str,
    what: &str,
) -> Result<(), String> {
    // SAFETY: NULL or NUL-terminated.
    match unsafe { text(given) } {
        None => Err(format!("{what} is NULL")),
        Some(g) if g != expected => Err(format!(
            "{what} {g} does not match this binary's {expected}; the modelDescription.xml and the \
             binary come from different builds: repackage the FMU"
        )),
        _ => Ok(()),
    }
}

/// A new instance of `version`'s functions, registered: the end of every instantiation.
pub(crate) fn register<M: Model>(
    d: std::sync::Arc<Described>,
    name: &str,
    resource_dir: Option<std::path::PathBuf>,
    logger: Logger,
    version: &'static crate::version::Version,
) -> Fmi2Component {
    let ctx = Context {
        instance_name: name.to_string(),
        resource_dir,
        start_time: 0.0,
        logger,
    };
    let p = Box::into_raw(Box::new(Instance::<M>::new(d, ctx, version)));
    registry::insert(p as usize, Kind::Instance);
    p as Fmi2Component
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
    guard_instantiate("fmi2Instantiate", || {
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
        if let Err(e) = unsafe { check_identity(guid, &d.guid, "fmuGUID") } {
            return fail(&e);
        }
        // SAFETY: NULL or NUL-terminated.
        let resource_dir = match unsafe { text(resource_location) } {
            None | Some("") => None,
            Some(loc) => match crate::uri::resource_dir(loc) {
                Ok(p) => Some(p),
                Err(e) => return fail(&e),
            },
        };
        register::<M>(d, name, resource_dir, logger.clone(), &FMI2)
    })
}

/// fmi2FreeInstance / fmi3FreeInstance.
///
/// # Safety
/// `c` must be NULL or a pointer this layer returned.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component, name: &str) {
    if c.is_null() || !registry::contains(c as usize, Kind::Instance) {
        eprintln!("{name}: the component is NULL or was already freed; ignored");
        return;
    }
    // SAFETY: registered, so a live instance; an instance of the other FMI version is kept
    if unsafe { live::<M>(c, name) }.is_none() || !registry::remove(c as usize, Kind::Instance) {
        return;
    }
    // SAFETY: it was registered, so it is a Box<Instance<M>> not yet freed.
    let b = unsafe { Box::from_raw(c as *mut Instance<M>) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(b)));
}

/// fmi2SetDebugLogging / fmi3SetDebugLogging.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    on: bool,
    n: usize,
    categories: *const Fmi2String,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if let Err(s) = i.allow(Call::SetDebugLogging, name) {
                return s;
            }
            let Some(cats) = slice(categories, n) else {
                return i.error(&format!("{name}: nCategories > 0 but categories is NULL"));
            };
            let mut enabled = Vec::new();
            for &p in cats {
                // a NULL entry is skipped
                let Some(cat) = text(p) else { continue };
                if !CATEGORIES.iter().any(|(n, _)| *n == cat) {
                    return i.error(&format!(
                        "{name}: unknown log category {cat:?}; known: {}",
                        CATEGORIES
                            .iter()
                            .map(|c| c.0)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
                enabled.push(cat.to_string());
            }
            i.ctx.logger.debug = on;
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

/// fmi2EnterInitializationMode / Exit / Terminate / Reset (and fmi3's Exit, Terminate,
/// Reset): `call` names which.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn simple<M: Model>(c: Fmi2Component, call: Call, name: &str) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            status(match call {
                Call::EnterInitializationMode => i.enter_initialization(name),
                Call::ExitInitializationMode => i.exit_initialization(name),
                Call::Terminate => i.terminate(name),
                _ => i.reset(name),
            })
        })
    }
}

/// The C representation of one base type, for the generic get/set (FMI 2.0 and 3.0 share
/// Float64/Real, Int32/Integer and String; their Booleans differ in size).
pub trait CValue: Copy {
    const TYPE: VarType;
    /// # Safety
    /// For strings: `self` is NULL or NUL-terminated.
    unsafe fn to_value(self) -> Option<Value>;
    /// The C value of a value of this type (strings are written by `get` itself).
    fn from_value(v: &Value) -> Self;
}
impl CValue for Fmi2Real {
    const TYPE: VarType = VarType::Real;
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Real(self))
    }
    fn from_value(v: &Value) -> Self {
        match v {
            Value::Real(x) => *x,
            _ => f64::NAN,
        }
    }
}
impl CValue for Fmi2Integer {
    const TYPE: VarType = VarType::Integer;
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Integer(self))
    }
    fn from_value(v: &Value) -> Self {
        match v {
            Value::Integer(x) => *x,
            _ => 0,
        }
    }
}
/// Booleans are passed as fmi2Boolean (int); this newtype keeps them apart from Integer.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct CBool(pub Fmi2Boolean);
impl CValue for CBool {
    const TYPE: VarType = VarType::Boolean;
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Boolean(self.0 != FMI2_FALSE))
    }
    fn from_value(v: &Value) -> Self {
        CBool(if matches!(v, Value::Boolean(true)) {
            FMI2_TRUE
        } else {
            FMI2_FALSE
        })
    }
}
/// An fmi3Boolean (C `bool`, one byte), read as a byte so that any non-zero byte is true
/// and no byte is an invalid Rust `bool`.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct CBool8(pub u8);
impl CValue for CBool8 {
    const TYPE: VarType = VarType::Boolean;
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Boolean(self.0 != 0))
    }
    fn from_value(v: &Value) -> Self {
        CBool8(matches!(v, Value::Boolean(true)) as u8)
    }
}
impl CValue for Fmi2String {
    const TYPE: VarType = VarType::String;
    unsafe fn to_value(self) -> Option<Value> {
        // SAFETY: NULL or NUL-terminated, by the FMI calling convention.
        unsafe { text(self) }.map(|s| Value::String(s.to_string()))
    }
    fn from_value(_: &Value) -> Self {
        std::ptr::null()
    }
}

/// The values array of a get or set must have one element per value reference: every
/// variable of these FMUs is a scalar (FMI 3.0's nValues; FMI 2.0 passes nvr).
pub(crate) fn check_n_values<M: Model>(
    i: &Instance<M>,
    name: &str,
    nvr: usize,
    n_values: usize,
) -> Result<(), Fmi2Status> {
    if n_values == nvr {
        Ok(())
    } else {
        Err(i.error(&format!(
            "{name}: nValues = {n_values} but nValueReferences = {nvr}; every variable of this \
             FMU is a scalar, so they must be equal"
        )))
    }
}

/// The value references and values of a get or set as slices: one value per reference
/// ([`check_n_values`]), neither NULL when there are any.
///
/// # Safety
/// `vr` has `n` elements, `values` `n_values`, where not NULL.
pub(crate) unsafe fn arrays<'a, M: Model, T>(
    i: &Instance<M>,
    vr: *const Fmi2ValueReference,
    n: usize,
    values: *mut T,
    n_values: usize,
    name: &str,
) -> Result<(&'a [u32], &'a mut [T]), Fmi2Status> {
    // a fatal instance answers fatal whatever the arguments (before any of them is read)
    i.alive(name)?;
    check_n_values(i, name, n, n_values)?;
    // SAFETY: as the caller guarantees
    match unsafe { (slice(vr, n), slice_mut(values, n)) } {
        (Some(vrs), Some(vals)) => Ok((vrs, vals)),
        _ => Err(i.error(&format!("{name}: vr or value is NULL with nvr = {n}"))),
    }
}

/// The values of `vrs` into `out` (strings: pointers to the instance's buffers, valid until
/// the next call).
pub(crate) fn get_values<M: Model, T: CValue>(
    i: &mut Instance<M>,
    vrs: &[u32],
    out: &mut [T],
    name: &str,
) -> Fmi2Status {
    let values = match i.get(vrs, T::TYPE, name) {
        Ok(v) => v,
        Err(s) => return s,
    };
    if T::TYPE != VarType::String {
        for (o, &vr) in out.iter_mut().zip(vrs) {
            // the types were checked by get
            if let Some(v) = values.get(vr) {
                *o = T::from_value(v);
            }
        }
        return FMI2_OK;
    }
    let texts: Vec<CString> = vrs
        .iter()
        .map(|&vr| match values.get(vr) {
            Some(Value::String(s)) => CString::new(s.replace('\0', "")).expect("NULs removed"),
            _ => CString::default(),
        })
        .collect();
    i.strings = texts;
    for (o, cs) in out.iter_mut().zip(&i.strings) {
        // SAFETY: T is the C string pointer type when TYPE is String
        unsafe { *(o as *mut T as *mut Fmi2String) = cs.as_ptr() };
    }
    FMI2_OK
}

/// fmi2Get{Real,Integer,Boolean,String}, fmi3Get{Float64,Int32,Boolean,String}.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules: `vr` has `n` elements, `out` `n_values`.
pub unsafe fn get<M: Model, T: CValue>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    out: *mut T,
    n_values: usize,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| match arrays(i, vr, n, out, n_values, name) {
            Ok((vrs, out)) => get_values(i, vrs, out, name),
            Err(s) => s,
        })
    }
}

/// fmi2Set{Real,Integer,Boolean,String}, fmi3Set{Float64,Int32,Boolean,String}.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules: `vr` has `n` elements, `values` `n_values`.
pub unsafe fn set<M: Model, T: CValue>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    values: *const T,
    n_values: usize,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            match arrays(i, vr, n, values as *mut T, n_values, name) {
                Ok((vrs, vals)) => status(i.set(vrs, |k| vals[k].to_value(), name)),
                Err(s) => s,
            }
        })
    }
}

/// fmi2DoStep.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn do_step<M: Model>(c: Fmi2Component, t: Fmi2Real, h: Fmi2Real) -> Fmi2Status {
    unsafe { with::<M>(c, "fmi2DoStep", |i| status(i.do_step(t, h, "fmi2DoStep"))) }
}

/// fmi2GetFMUstate / fmi3GetFMUState: allocate a snapshot, or overwrite the one `*state`
/// points to.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if state.is_null() {
                return i.error(&format!("{name}: FMUstate is NULL"));
            }
            let snap = match i.snapshot(name) {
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

/// fmi2SetFMUstate / fmi3SetFMUState.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| match snapshot_ref(state) {
            Ok(s) => {
                let s = s.clone();
                status(i.restore(&s, name))
            }
            Err(e) => i.error(&format!("{name}: {e}")),
        })
    }
}

/// fmi2FreeFMUstate / fmi3FreeFMUState.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if let Err(s) = i.allow(Call::FreeFmuState, name) {
                return s;
            }
            if state.is_null() {
                return i.error(&format!("{name}: FMUstate is NULL"));
            }
            let p = *state;
            if p.is_null() {
                return FMI2_OK; // freeing NULL is a no-op
            }
            if !registry::remove(p as usize, Kind::State) {
                return i.error(&format!(
                    "{name}: the FMU state was already freed or not made by this FMU"
                ));
            }
            drop(Box::from_raw(p as *mut Snapshot));
            *state = std::ptr::null_mut();
            FMI2_OK
        })
    }
}

/// fmi2SerializedFMUstateSize / fmi3SerializedFMUStateSize.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn serialized_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if let Err(s) = i.allow(Call::SerializedFmuStateSize, name) {
                return s;
            }
            if size.is_null() {
                return i.error(&format!("{name}: size is NULL"));
            }
            match snapshot_ref(state)
                .map_err(String::from)
                .and_then(encode_snapshot)
            {
                Ok(b) => {
                    *size = b.len();
                    FMI2_OK
                }
                Err(e) => i.error(&format!("{name}: {e}")),
            }
        })
    }
}

/// fmi2SerializeFMUstate / fmi3SerializeFMUState.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules: `bytes` has `size` writable bytes.
pub unsafe fn serialize<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut u8,
    size: usize,
    name: &str,
    size_function: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if let Err(s) = i.allow(Call::SerializeFmuState, name) {
                return s;
            }
            let b = match snapshot_ref(state)
                .map_err(String::from)
                .and_then(encode_snapshot)
            {
                Ok(b) => b,
                Err(e) => return i.error(&format!("{name}: {e}")),
            };
            if b.len() != size {
                return i.error(&format!(
                    "{name}: size {size} differs from {size_function} {}",
                    b.len()
                ));
            }
            let Some(out) = slice_mut(bytes, size) else {
                return i.error(&format!("{name}: serializedState is NULL"));
            };
            out.copy_from_slice(&b);
            FMI2_OK
        })
    }
}

/// fmi2DeSerializeFMUstate / fmi3DeserializeFMUState.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules: `bytes` has `size` bytes.
pub unsafe fn deserialize<M: Model>(
    c: Fmi2Component,
    bytes: *const u8,
    size: usize,
    state: *mut Fmi2FmuState,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if let Err(s) = i.allow(Call::DeSerializeFmuState, name) {
                return s;
            }
            let (Some(b), false) = (slice(bytes, size), state.is_null()) else {
                return i.error(&format!("{name}: serializedState or FMUstate is NULL"));
            };
            match decode_snapshot(b) {
                Ok(s) if s.guid != i.id() => i.foreign_state(name),
                Ok(s) => {
                    let p = Box::into_raw(Box::new(s));
                    registry::insert(p as usize, Kind::State);
                    *state = p as Fmi2FmuState;
                    FMI2_OK
                }
                Err(e) => i.error(&format!("{name}: {e}")),
            }
        })
    }
}

/// A function the capability flags declare unsupported: fmi2Error with a message (after the
/// state check, which FMI 2.0's table has for it).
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
            not_supported(i, name, why)
        })
    }
}

/// The refusal of a function the FMU does not provide, naming the capability that says so.
pub(crate) fn not_supported<M: Model>(i: &Instance<M>, name: &str, why: &str) -> Fmi2Status {
    i.error(&format!("{name} is not supported: {why}"))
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
