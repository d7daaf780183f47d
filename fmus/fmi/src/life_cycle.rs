//! The life-cycle entries of both FMI versions, after the Reference FMUs' `cosimulation.c`
//! under `fmi2Functions.c` / `fmi3Functions.c`: instantiation (the instance name, the
//! description's identifier, the version's own checks, the resources directory, then a
//! registered instance of the version's rules), freeing, debug logging, the experiment's times,
//! and the transitions Enter/ExitInitializationMode, Terminate and Reset. What the versions
//! spell differently (the callbacks, fmuGUID or instantiationToken, a resource URI or a
//! directory path) the shims in `fmi2/` and `fmi3/` convert before they call in.

use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::Arc;

use crate::c_args::{slice, text};
use crate::c_types::*;
use crate::described::Described;
use crate::guard::{guard_instantiate, live, registered, status, with, with_allowed};
use crate::instance::Instance;
use crate::logger::{Logger, CATEGORIES};
use crate::model::{Context, Model};
use crate::registry::{self, Kind};
use crate::state_machine::Call;
use crate::version::Version;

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
fn register<M: Model>(
    d: Arc<Described>,
    name: &str,
    resource_dir: Option<PathBuf>,
    logger: Logger,
    version: &'static Version,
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

/// An instantiation by `function` (fmi2Instantiate, fmi3InstantiateCoSimulation) under the
/// panic guard: the logger from the host's callbacks (None: they are unusable, reported by
/// `logger`), the instance name, the description, the version's `checks` of its arguments
/// (the identifier among them), the resources directory; then a registered instance of
/// `version`'s rules. Every refusal is logged and gives NULL.
///
/// # Safety
/// `instance_name` is NULL or NUL-terminated.
pub unsafe fn instantiate<M: Model>(
    function: &str,
    version: &'static Version,
    d: Result<Arc<Described>, String>,
    logger: impl FnOnce() -> Option<Logger>,
    instance_name: *const c_char,
    checks: impl FnOnce(&Described) -> Result<(), String>,
    resource_dir: impl FnOnce() -> Result<Option<PathBuf>, String>,
) -> Fmi2Component {
    guard_instantiate(function, || {
        let Some(logger) = logger() else {
            return std::ptr::null_mut();
        };
        // SAFETY: NULL or NUL-terminated.
        let Some(name) = (unsafe { text(instance_name) }) else {
            logger.log_error(
                "?",
                &format!("{function}: instanceName is NULL or not UTF-8"),
            );
            return std::ptr::null_mut();
        };
        let fail = |m: &str| {
            logger.log_error(name, &format!("{function}: {m}"));
            std::ptr::null_mut()
        };
        let d = match d {
            Ok(d) => d,
            Err(e) => return fail(&e),
        };
        if let Err(e) = checks(&d) {
            return fail(&e);
        }
        match resource_dir() {
            Ok(dir) => register::<M>(d, name, dir, logger.clone(), version),
            Err(e) => fail(&e),
        }
    })
}

/// An instantiation of an interface type the FMU does not have (FMI 3.0's Model Exchange and
/// Scheduled Execution): NULL, with `why` logged under the instance's name.
///
/// # Safety
/// `instance_name` is NULL or NUL-terminated.
pub unsafe fn refuse_instantiation(
    instance_name: *const c_char,
    logger: impl FnOnce() -> Logger,
    why: &str,
) -> Fmi2Component {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or NUL-terminated.
        let name = unsafe { text(instance_name) }.unwrap_or("?");
        logger().log_error(name, why);
    }));
    std::ptr::null_mut()
}

/// fmi2FreeInstance / fmi3FreeInstance.
///
/// # Safety
/// `c` must be NULL or a pointer this layer returned.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component, name: &str) {
    if !registered(c) {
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

/// fmi2SetDebugLogging / fmi3SetDebugLogging: `on` with the `n` categories (none: all).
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
        with_allowed::<M>(c, Call::SetDebugLogging, name, |i| {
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

/// fmi2SetupExperiment: the experiment's start and stop time, in the instantiated state.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    start: f64,
    stop: Option<f64>,
    name: &str,
) -> Fmi2Status {
    unsafe { with::<M>(c, name, |i| status(i.setup_experiment(start, stop))) }
}

/// fmi3EnterInitializationMode: the experiment's start (and stop) time, then Initialization
/// Mode. The tolerance is not used (a Co-Simulation FMU may ignore it): the models' steps are
/// exact or fixed.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn enter_initialization_at<M: Model>(
    c: Fmi2Component,
    start: f64,
    stop: Option<f64>,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            status(i.enter_initialization_at(start, stop, name))
        })
    }
}

/// fmi2EnterInitializationMode, Exit, Terminate, Reset (and fmi3's Exit, Terminate, Reset):
/// `call` names which.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn transition<M: Model>(c: Fmi2Component, call: Call, name: &str) -> Fmi2Status {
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

/// The `extern "C"` symbols of the state transitions without arguments, for either version's
/// shim: `name => Call;` ([`transition`]). The instance and status types are the first two
/// arguments; the model type `M` is the enclosing shim's.
#[doc(hidden)]
#[macro_export]
macro_rules! __transitions {
    ($inst:ty, $status:ty; $($name:ident => $call:ident;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(c: $inst) -> $status {
                let call = $crate::state_machine::Call::$call;
                unsafe { $crate::life_cycle::transition::<M>(c, call, stringify!($name)) }
            }
        )*
    };
}

/// The `extern "C"` symbol of a version's experiment setup (fmi2SetupExperiment,
/// fmi3EnterInitializationMode: tolerance, start and stop time): `name(instance, Boolean,
/// Real types) -> status => core function`; the tolerance is not used (a Co-Simulation FMU may
/// ignore it), stopTimeDefined makes the stop time an `Option`.
#[doc(hidden)]
#[macro_export]
macro_rules! __experiment {
    ($name:ident($inst:ty, $boolean:ty, $real:ty) -> $status:ty => $core:ident) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: $inst,
            _tolerance_defined: $boolean,
            _tolerance: $real,
            start: $real,
            stop_defined: $boolean,
            stop: $real,
        ) -> $status {
            let stop = $crate::c_values::CTruth::truth(stop_defined).then_some(stop);
            unsafe { $crate::life_cycle::$core::<M>(c, start, stop, stringify!($name)) }
        }
    };
}

/// The `extern "C"` symbol of a version's FreeInstance: `name(instance type)`; once no instance
/// holds the shared description, its cache lets go too ([`crate::release_description`]). The
/// model type `M` and the cache `SHARED` are the enclosing [`export_fmu!`](crate::export_fmu)'s.
#[doc(hidden)]
#[macro_export]
macro_rules! __free_instance {
    ($name:ident($inst:ty)) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: $inst) {
            unsafe { $crate::life_cycle::free_instance::<M>(c, stringify!($name)) };
            $crate::release_description(&super::__marths_fmu::SHARED);
        }
    };
}
