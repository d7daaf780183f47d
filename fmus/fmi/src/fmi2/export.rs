//! [`export_fmi2!`](crate::export_fmi2): the FMI 2.0 C ABI of one [`Model`], every function of
//! `fmi2Functions.h` plus `marthsModelDescription()`, as the Reference FMUs'
//! `fmi2Functions.c` over `cosimulation.c`: each symbol only converts its C arguments
//! (fmi2Boolean to `bool`, the callback struct to a logger, the resource URI to a directory,
//! stopTimeDefined to an `Option`) and calls the version-independent core with its own name.
//! Functions the capability flags declare unsupported answer fmi2Error after FMI 2.0's state
//! check.

use std::ffi::c_char;
use std::sync::Arc;

use crate::c_args::text;
use crate::c_types::*;
use crate::described::Described;
use crate::fmi2::state_machine::FMI2;
use crate::life_cycle::{self, check_identity};
use crate::logger::Logger;
use crate::model::Model;

/// fmi2GetTypesPlatform.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate: the callbacks become the logger, fmuType must be fmi2CoSimulation, the
/// fmuGUID must be this binary's, and fmuResourceLocation is a `file:` URI.
///
/// # Safety
/// Pointer arguments must be NULL or valid as FMI 2.0 defines them.
pub unsafe fn instantiate<M: Model>(
    d: Result<Arc<Described>, String>,
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    const NAME: &str = "fmi2Instantiate";
    let logger = || {
        if functions.is_null() {
            eprintln!("{NAME}: the callback functions pointer is NULL");
            return None;
        }
        // SAFETY: non-NULL, points to the host's fmi2CallbackFunctions.
        let f = unsafe { &*functions };
        Some(Logger::new(
            f.logger,
            f.component_environment,
            logging_on != FMI2_FALSE,
        ))
    };
    let checks = |d: &Described| {
        if fmu_type != FMI2_CO_SIMULATION {
            return Err(
                "this FMU supports co-simulation only (fmuType must be fmi2CoSimulation)".into(),
            );
        }
        // SAFETY: NULL or NUL-terminated.
        unsafe { check_identity(guid, &d.guid, "fmuGUID") }
    };
    // SAFETY: NULL or NUL-terminated.
    let resource_dir = || match unsafe { text(resource_location) } {
        None | Some("") => Ok(None),
        Some(loc) => crate::uri::resource_dir(loc).map(Some),
    };
    unsafe {
        life_cycle::instantiate::<M>(NAME, &FMI2, d, logger, instance_name, checks, resource_dir)
    }
}

/// Emit the FMI 2.0 symbols for the model type `M` of the enclosing
/// [`export_fmu!`](crate::export_fmu) (which defines the shared description cache).
#[doc(hidden)]
#[macro_export]
macro_rules! export_fmi2 {
    () => {
        mod __fmi2_export {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::__marths_fmu::{described, M};
            use std::ffi::c_char;
            use $crate::c_types::*;
            use $crate::fmi2::export as fmi2;
            use $crate::state_machine::Call;
            use $crate::{c_values, fmu_state, life_cycle, stepping};

            /// The generated modelDescription.xml (NUL-terminated), or NULL if the table is
            /// inconsistent. For the packager: the text is kept until the library is unloaded.
            #[no_mangle]
            pub extern "C" fn marthsModelDescription() -> *const c_char {
                $crate::served_description(described, "marthsModelDescription", |d| &d.xml_c)
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                fmi2::get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                fmi2::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Fmi2Component,
                on: Fmi2Boolean,
                n: usize,
                cats: *const Fmi2String,
            ) -> Fmi2Status {
                let (on, name) = (c_values::CTruth::truth(on), "fmi2SetDebugLogging");
                unsafe { life_cycle::set_debug_logging::<M>(c, on, n, cats, name) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: Fmi2String,
                ty: Fmi2Type,
                guid: Fmi2String,
                res: Fmi2String,
                f: *const Fmi2CallbackFunctions,
                _visible: Fmi2Boolean,
                logging: Fmi2Boolean,
            ) -> Fmi2Component {
                unsafe { fmi2::instantiate::<M>(described(), name, ty, guid, res, f, logging) }
            }
            $crate::__free_instance!(fmi2FreeInstance(Fmi2Component));
            $crate::__experiment! {
                fmi2SetupExperiment(Fmi2Component, Fmi2Boolean, Fmi2Real) -> Fmi2Status =>
                    setup_experiment
            }
            $crate::__transitions! {
                Fmi2Component, Fmi2Status;
                fmi2EnterInitializationMode => EnterInitializationMode;
                fmi2ExitInitializationMode => ExitInitializationMode;
                fmi2Terminate => Terminate;
                fmi2Reset => Reset;
            }
            $crate::__fmi2_values! {
                fmi2GetReal, fmi2SetReal: Fmi2Real as Fmi2Real;
                fmi2GetInteger, fmi2SetInteger: Fmi2Integer as Fmi2Integer;
                fmi2GetBoolean, fmi2SetBoolean: Fmi2Boolean as c_values::CBool;
                fmi2GetString, fmi2SetString: Fmi2String as Fmi2String;
            }
            $crate::__fmu_states! {
                Fmi2Component, Fmi2Status, Fmi2FmuState, Fmi2Byte;
                fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate, fmi2SerializedFMUstateSize,
                fmi2SerializeFMUstate, fmi2DeSerializeFMUstate
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: Fmi2Component,
                t: Fmi2Real,
                h: Fmi2Real,
                _no_prior: Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe { stepping::do_step::<M>(c, t, h, "fmi2DoStep") }
            }
            $crate::__fmi2_status! {
                fmi2GetStatus(Fmi2Status) => |i, k| {
                    (k == FMI2_DO_STEP_STATUS).then_some(i.last_step_status())
                };
                fmi2GetRealStatus(Fmi2Real) => |i, k| {
                    (k == FMI2_LAST_SUCCESSFUL_TIME).then_some(i.time())
                };
                fmi2GetIntegerStatus(Fmi2Integer) => |_, _| None;
                fmi2GetBooleanStatus(Fmi2Boolean) => |i, k| {
                    (k == FMI2_TERMINATED).then_some(i.is_terminated() as Fmi2Boolean)
                };
                fmi2GetStringStatus(Fmi2String) => |_, k| {
                    (k == FMI2_PENDING_STATUS).then_some(c"no asynchronous step is pending".as_ptr())
                };
            }
            $crate::__unsupported_calls! {
                Fmi2Component, Fmi2Status;
                fmi2GetDirectionalDerivative(
                    *const Fmi2ValueReference, usize, *const Fmi2ValueReference, usize,
                    *const Fmi2Real, *mut Fmi2Real
                ) as GetDirectionalDerivative => "providesDirectionalDerivative is false";
                fmi2SetRealInputDerivatives(
                    *const Fmi2ValueReference, usize, *const Fmi2Integer, *const Fmi2Real
                ) as SetRealInputDerivatives => "canInterpolateInputs is false";
                fmi2GetRealOutputDerivatives(
                    *const Fmi2ValueReference, usize, *const Fmi2Integer, *mut Fmi2Real
                ) as GetRealOutputDerivatives => "maxOutputDerivativeOrder is 0";
                fmi2CancelStep() as CancelStep =>
                    "fmi2DoStep is synchronous (canRunAsynchronuously is false)";
            }
        }
    };
}

/// fmi2Get/Set of the four base types: `get, set: C type as the core's type;`, each pair
/// converting the values array to the core's [`CValue`](crate::c_values::CValue) (fmi2Boolean
/// as [`CBool`](crate::c_values::CBool)); FMI 2.0 passes one count for references and values.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_values {
    ($($get:ident, $set:ident: $c:ty as $t:ty;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $get(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut $c,
            ) -> Fmi2Status {
                unsafe { $crate::values::get::<M, $t>(c, vr, n, v.cast(), n, stringify!($get)) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn $set(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const $c,
            ) -> Fmi2Status {
                unsafe { $crate::values::set::<M, $t>(c, vr, n, v.cast(), n, stringify!($set)) }
            }
        )*
    };
}

/// fmi2GetStatus and its typed variants: `name(value type) => answer`, the answer a closure of
/// the instance and the status kind ([`stepping::get_status`](crate::stepping::get_status)).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_status {
    ($($name:ident($t:ty) => $answer:expr;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut $t,
            ) -> Fmi2Status {
                unsafe { $crate::stepping::get_status::<M, $t>(c, stringify!($name), k, v, $answer) }
            }
        )*
    };
}
