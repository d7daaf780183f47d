//! The C side of FMI 3.0's own functions, as generic `unsafe fn`s over a [`Model`] that
//! [`export_fmi3!`](crate::export_fmi3) wraps in `#[no_mangle] extern "C"` symbols; what FMI
//! 3.0 shares with 2.0 (the registry and panic guard, get/set of Float64, Int32, Boolean and
//! String, the FMU-state functions) is [`crate::ffi`]'s, called with the fmi3 function's name.
//!
//! Here: instantiation (instantiationToken, resourcePath as a directory path, eventModeUsed
//! refused since `hasEventMode` is false, the intermediateUpdate callback unused since
//! `providesIntermediateUpdate` is false), fmi3EnterInitializationMode with the experiment's
//! times, the independent variable `time` (read by fmi3GetFloat64, never set), Binary values,
//! the types the FMU has no variables of, fmi3DoStep with its four outputs, and the refusal of
//! every function a capability flag declares unsupported.

use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use model_description::fmi3::c_types::*;

use crate::describe::Described;
use crate::ffi::{
    arrays, check_identity, get_values, guard_instantiate, not_supported, register, slice, status,
    text, with,
};
use crate::fmi3::describe::time_vr;
use crate::fmi3::state_machine::FMI3;
use crate::logger::Logger;
use crate::model::Model;
use crate::state_machine::Call;
use crate::variables::{Value, VarType};

pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// fmi3InstantiateCoSimulation.
///
/// # Safety
/// Pointer arguments must be NULL or valid as FMI 3.0 defines them.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    d: Result<std::sync::Arc<Described>, String>,
    instance_name: Fmi3String,
    token: Fmi3String,
    resource_path: Fmi3String,
    logging_on: bool,
    event_mode_used: bool,
    n_required_intermediate: usize,
    env: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    const NAME: &str = "fmi3InstantiateCoSimulation";
    guard_instantiate(NAME, || {
        let logger = Logger::fmi3(log_message, env, logging_on);
        // SAFETY: NULL or NUL-terminated.
        let Some(name) = (unsafe { text(instance_name) }) else {
            logger.log_error("?", &format!("{NAME}: instanceName is NULL or not UTF-8"));
            return std::ptr::null_mut();
        };
        let fail = |m: &str| {
            logger.log_error(name, &format!("{NAME}: {m}"));
            std::ptr::null_mut()
        };
        let d = match d {
            Ok(d) => d,
            Err(e) => return fail(&e),
        };
        // SAFETY: NULL or NUL-terminated.
        if let Err(e) = unsafe { check_identity(token, &d.token, "instantiationToken") } {
            return fail(&e);
        }
        if event_mode_used {
            return fail(
                "eventModeUsed is true, but this FMU has no Event Mode (hasEventMode = false); \
                 instantiate with eventModeUsed = false",
            );
        }
        if n_required_intermediate > 0 {
            return fail(&format!(
                "{n_required_intermediate} requiredIntermediateVariables given, but this FMU has \
                 no intermediate update (providesIntermediateUpdate = false, no variable with \
                 intermediateUpdate = true); pass none"
            ));
        }
        // FMI 3.0: an absolute directory path (with a trailing separator), not a URI
        // SAFETY: NULL or NUL-terminated.
        let resource_dir = match unsafe { text(resource_path) } {
            None | Some("") => None,
            Some(p) => Some(PathBuf::from(p)),
        };
        register::<M>(d, name, resource_dir, logger.clone(), &FMI3)
    })
}

/// fmi3InstantiateModelExchange / fmi3InstantiateScheduledExecution: NULL, with the reason
/// logged (the FMU is Co-Simulation only).
///
/// # Safety
/// Pointer arguments must be NULL or valid as FMI 3.0 defines them.
pub unsafe fn instantiate_other(
    function: &str,
    instance_name: Fmi3String,
    env: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or NUL-terminated.
        let name = unsafe { text(instance_name) }.unwrap_or("?");
        Logger::fmi3(log_message, env, true).log_error(
            name,
            &format!(
                "{function}: this FMU is Co-Simulation only (its modelDescription.xml has a \
                 <CoSimulation> element and no other); use fmi3InstantiateCoSimulation"
            ),
        );
    }));
    std::ptr::null_mut()
}

/// fmi3EnterInitializationMode: the experiment's start (and stop) time, then Initialization
/// Mode. The tolerance is not used (a Co-Simulation FMU may ignore it): the models' steps are
/// exact or fixed.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: Fmi3Instance,
    start: f64,
    stop_defined: bool,
    stop: f64,
) -> Fmi3Status {
    const NAME: &str = "fmi3EnterInitializationMode";
    unsafe {
        with::<M>(c, NAME, |i| {
            status(i.enter_initialization_at(start, stop_defined.then_some(stop), NAME))
        })
    }
}

/// fmi3GetFloat64: the table's Float64 variables and the independent variable `time` (the
/// current communication point).
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: usize,
    out: *mut f64,
    n_values: usize,
) -> Fmi3Status {
    const NAME: &str = "fmi3GetFloat64";
    unsafe {
        with::<M>(c, NAME, |i| {
            let (vrs, out) = match arrays(i, vr, n, out, n_values, NAME) {
                Ok(a) => a,
                Err(s) => return s,
            };
            let time = time_vr(&i.d.spec);
            if !vrs.contains(&time) {
                return get_values(i, vrs, out, NAME);
            }
            if let Err(s) = i.allow(Call::Get, NAME) {
                return s;
            }
            for (o, &vr) in out.iter_mut().zip(vrs) {
                if vr == time {
                    *o = i.time;
                    continue;
                }
                let s = get_values(i, &[vr], std::slice::from_mut(o), NAME);
                if s != FMI3_OK {
                    return s;
                }
            }
            FMI3_OK
        })
    }
}

/// fmi3SetFloat64: as the shared set, with `time` refused by name.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: usize,
    values: *const f64,
    n_values: usize,
) -> Fmi3Status {
    const NAME: &str = "fmi3SetFloat64";
    unsafe {
        with::<M>(c, NAME, |i| {
            let (vrs, vals) = match arrays(i, vr, n, values as *mut f64, n_values, NAME) {
                Ok(a) => a,
                Err(s) => return s,
            };
            let time = time_vr(&i.d.spec);
            if vrs.contains(&time) {
                return i.error(&format!(
                    "{NAME}: value reference {time} is the independent variable time, which only \
                     fmi3DoStep advances"
                ));
            }
            status(i.set(vrs, |k| Some(Value::Real(vals[k])), NAME))
        })
    }
}

/// fmi3GetBinary: the sizes and pointers to copies of the bytes, valid until the next call on
/// this instance.
///
/// # Safety
/// FMI 3.0 pointer rules: `vr` has `n` elements, `sizes` and `out` `n_values`.
pub unsafe fn get_binary<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: usize,
    sizes: *mut usize,
    out: *mut Fmi3Binary,
    n_values: usize,
) -> Fmi3Status {
    const NAME: &str = "fmi3GetBinary";
    unsafe {
        with::<M>(c, NAME, |i| {
            let (vrs, out) = match arrays(i, vr, n, out, n_values, NAME) {
                Ok(a) => a,
                Err(s) => return s,
            };
            let Some(sizes) = crate::ffi::slice_mut(sizes, n) else {
                return i.error(&format!("{NAME}: valueSizes is NULL with nvr = {n}"));
            };
            let mut buffers = std::mem::take(&mut i.binaries);
            let values = match i.get(vrs, VarType::Binary, NAME) {
                Ok(v) => v,
                Err(s) => {
                    i.binaries = buffers;
                    return s;
                }
            };
            buffers.resize_with(vrs.len(), Vec::new);
            for (b, &vr) in buffers.iter_mut().zip(vrs) {
                b.clear();
                if let Some(Value::Binary(bytes)) = values.get(vr) {
                    b.extend_from_slice(bytes);
                }
            }
            for ((o, size), b) in out.iter_mut().zip(sizes.iter_mut()).zip(&buffers) {
                *o = b.as_ptr();
                *size = b.len();
            }
            i.binaries = buffers;
            FMI3_OK
        })
    }
}

/// fmi3SetBinary: each value is `sizes[k]` bytes at `values[k]` (NULL only when the size is 0).
///
/// # Safety
/// FMI 3.0 pointer rules: `vr` has `n` elements, `sizes` and `values` `n_values`, each value
/// `sizes[k]` bytes.
pub unsafe fn set_binary<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: usize,
    sizes: *const usize,
    values: *const Fmi3Binary,
    n_values: usize,
) -> Fmi3Status {
    const NAME: &str = "fmi3SetBinary";
    unsafe {
        with::<M>(c, NAME, |i| {
            let (vrs, vals) = match arrays(i, vr, n, values as *mut Fmi3Binary, n_values, NAME) {
                Ok(a) => a,
                Err(s) => return s,
            };
            let Some(sizes) = slice(sizes, n) else {
                return i.error(&format!("{NAME}: valueSizes is NULL with nvr = {n}"));
            };
            // SAFETY: the host passes sizes[k] readable bytes at vals[k] (slice checks NULL)
            let bytes = |k: usize| slice(vals[k], sizes[k]).map(|b| Value::Binary(b.to_vec()));
            status(i.set(vrs, bytes, NAME))
        })
    }
}

/// fmi3Get/Set of a type this FMU has no variables of (Float32, the 8-, 16- and 64-bit and
/// unsigned integers, Clock): nothing to do for no value references, else fmi3Error naming
/// what the first reference is.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn absent_type<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: usize,
    name: &str,
    type_name: &str,
) -> Fmi3Status {
    unsafe {
        with::<M>(c, name, |i| {
            if let Err(s) = i.alive(name) {
                return s;
            }
            if n == 0 {
                return FMI3_OK;
            }
            let what = match slice(vr, n).map(|v| v[0]) {
                None => "vr is NULL".to_string(),
                Some(r) if r == time_vr(&i.d.spec) => format!("value reference {r} is Float64"),
                Some(r) => match i.d.var(r) {
                    Some(v) => {
                        format!("value reference {r} ({:?}) is {}", v.name, v.ty.fmi3_name())
                    }
                    None => format!("value reference {r} is unknown"),
                },
            };
            i.error(&format!(
                "{name}: this FMU has no {type_name} variables ({what}); its variables are \
                 Float64, Int32, Boolean, String and Binary"
            ))
        })
    }
}

/// fmi3DoStep from `t` by `h`: OK with eventHandlingNeeded, terminateSimulation and
/// earlyReturn false and lastSuccessfulTime t + h; a discarded step leaves the FMU as before
/// (Step Mode, lastSuccessfulTime t).
///
/// # Safety
/// FMI 3.0 pointer rules: the four outputs point to writable values.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: Fmi3Instance,
    t: f64,
    h: f64,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    const NAME: &str = "fmi3DoStep";
    unsafe {
        with::<M>(c, NAME, |i| {
            if event_handling_needed.is_null()
                || terminate_simulation.is_null()
                || early_return.is_null()
                || last_successful_time.is_null()
            {
                return i.error(&format!(
                    "{NAME}: eventHandlingNeeded, terminateSimulation, earlyReturn and \
                     lastSuccessfulTime must not be NULL"
                ));
            }
            let s = status(i.do_step(t, h, NAME));
            *event_handling_needed = false;
            *terminate_simulation = false;
            *early_return = false;
            *last_successful_time = i.time;
            s
        })
    }
}

/// A function a capability flag (or the missing Event Mode) declares unsupported: fmi3Error
/// in every state, with a message naming the flag.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn unsupported<M: Model>(c: Fmi3Instance, name: &str, why: &str) -> Fmi3Status {
    unsafe {
        with::<M>(c, name, |i| match i.alive(name) {
            Ok(()) => not_supported(i, name, why),
            Err(s) => s,
        })
    }
}
