//! [`export_fmi3!`](crate::export_fmi3): the FMI 3.0 C ABI of one [`Model`], every function of
//! `fmi3Functions.h` (hosts such as FMPy resolve them all when they load the library), plus
//! `marthsModelDescription3()`, as the Reference FMUs' `fmi3Functions.c` over
//! `cosimulation.c`: each symbol only converts its C arguments (the log callback to a logger,
//! fmi3Boolean to `bool` or [`CBool8`](crate::c_values::CBool8), stopTimeDefined to an
//! `Option`) and calls the version-independent core with its own name.
//! [`export_fmu!`](crate::export_fmu) calls it beside the FMI 2.0 functions (the names do not
//! collide), so one binary serves both descriptions. Model Exchange and Scheduled Execution
//! instantiate to NULL (the FMU is Co-Simulation only); the types the FMU has no variables of
//! and the functions a capability flag declares unsupported return fmi3Error with a message
//! naming the flag.

use std::ffi::c_char;
use std::path::PathBuf;
use std::sync::Arc;

use model_description::fmi3::c_types::*;

use crate::c_args::text;
use crate::described::Described;
use crate::fmi3::state_machine::FMI3;
use crate::life_cycle::{self, check_identity};
use crate::logger::Logger;
use crate::model::Model;

/// fmi3GetVersion.
pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// fmi3InstantiateCoSimulation: the instantiationToken must be this binary's, eventModeUsed
/// is refused since `hasEventMode` is false, requiredIntermediateVariables since
/// `providesIntermediateUpdate` is false (the intermediateUpdate callback is unused), and
/// resourcePath is a directory path, not a URI.
///
/// # Safety
/// Pointer arguments must be NULL or valid as FMI 3.0 defines them.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    d: Result<Arc<Described>, String>,
    instance_name: Fmi3String,
    token: Fmi3String,
    resource_path: Fmi3String,
    logging_on: bool,
    event_mode_used: bool,
    n_required_intermediate: usize,
    env: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    let logger = || Some(Logger::fmi3(log_message, env, logging_on));
    let checks = |d: &Described| {
        // SAFETY: NULL or NUL-terminated.
        unsafe { check_identity(token, &d.token, "instantiationToken") }?;
        if event_mode_used {
            return Err(
                "eventModeUsed is true, but this FMU has no Event Mode (hasEventMode = false); \
                 instantiate with eventModeUsed = false"
                    .into(),
            );
        }
        if n_required_intermediate > 0 {
            return Err(format!(
                "{n_required_intermediate} requiredIntermediateVariables given, but this FMU has \
                 no intermediate update (providesIntermediateUpdate = false, no variable with \
                 intermediateUpdate = true); pass none"
            ));
        }
        Ok(())
    };
    // FMI 3.0: an absolute directory path (with a trailing separator), not a URI
    // SAFETY: NULL or NUL-terminated.
    let resource_dir = || match unsafe { text(resource_path) } {
        None | Some("") => Ok(None),
        Some(p) => Ok(Some(PathBuf::from(p))),
    };
    const NAME: &str = "fmi3InstantiateCoSimulation";
    unsafe {
        life_cycle::instantiate::<M>(NAME, &FMI3, d, logger, instance_name, checks, resource_dir)
    }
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
    let why = format!(
        "{function}: this FMU is Co-Simulation only (its modelDescription.xml has a \
         <CoSimulation> element and no other); use fmi3InstantiateCoSimulation"
    );
    let logger = || Logger::fmi3(log_message, env, true);
    unsafe { life_cycle::refuse_instantiation(instance_name, logger, &why) }
}

/// Emit the FMI 3.0 symbols for the model type `M` of the enclosing
/// [`export_fmu!`](crate::export_fmu) (which defines the shared description cache).
#[doc(hidden)]
#[macro_export]
macro_rules! export_fmi3 {
    () => {
        mod __fmi3_export {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::__marths_fmu::{described, M};
            use std::ffi::c_char;
            use $crate::fmi3::c_types::*;
            use $crate::fmi3::export as fmi3;
            use $crate::{c_values, life_cycle, stepping};

            /// The generated FMI 3.0 modelDescription.xml (NUL-terminated), or NULL if the
            /// table is inconsistent. For the packager: kept until the library is unloaded.
            #[no_mangle]
            pub extern "C" fn marthsModelDescription3() -> *const c_char {
                $crate::served_description(described, "marthsModelDescription3", |d| &d.xml3_c)
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                fmi3::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: Fmi3Instance,
                on: Fmi3Boolean,
                n: usize,
                cats: *const Fmi3String,
            ) -> Fmi3Status {
                unsafe { life_cycle::set_debug_logging::<M>(c, on, n, cats, "fmi3SetDebugLogging") }
            }
            $crate::__fmi3_refused_instantiations! {
                fmi3InstantiateModelExchange();
                fmi3InstantiateScheduledExecution(
                    Fmi3ClockUpdateCallback, Fmi3PreemptionCallback, Fmi3PreemptionCallback
                );
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: Fmi3String,
                token: Fmi3String,
                res: Fmi3String,
                _visible: Fmi3Boolean,
                logging: Fmi3Boolean,
                event_mode_used: Fmi3Boolean,
                _early_return_allowed: Fmi3Boolean,
                _required: *const Fmi3ValueReference,
                n_required: usize,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
                _intermediate_update: Fmi3IntermediateUpdateCallback,
            ) -> Fmi3Instance {
                let (d, mode) = (described(), event_mode_used);
                unsafe {
                    fmi3::instantiate_co_simulation::<M>(
                        d, name, token, res, logging, mode, n_required, env, log,
                    )
                }
            }
            $crate::__free_instance!(fmi3FreeInstance(Fmi3Instance));
            $crate::__experiment! {
                fmi3EnterInitializationMode(Fmi3Instance, Fmi3Boolean, Fmi3Float64) -> Fmi3Status =>
                    enter_initialization_at
            }
            $crate::__transitions! {
                Fmi3Instance, Fmi3Status;
                fmi3ExitInitializationMode => ExitInitializationMode;
                fmi3Terminate => Terminate;
                fmi3Reset => Reset;
            }
            $crate::__fmi3_values! {
                fmi3GetFloat64, fmi3SetFloat64: Fmi3Float64 as Fmi3Float64;
                fmi3GetInt32, fmi3SetInt32: Fmi3Int32 as Fmi3Int32;
                fmi3GetBoolean, fmi3SetBoolean: Fmi3Boolean as c_values::CBool8;
                fmi3GetString, fmi3SetString: Fmi3String as Fmi3String;
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                sizes: *mut usize,
                v: *mut Fmi3Binary,
                nv: usize,
            ) -> Fmi3Status {
                let name = "fmi3GetBinary";
                unsafe { $crate::values::get_binary::<M>(c, vr, n, sizes, v, nv, name) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                sizes: *const usize,
                v: *const Fmi3Binary,
                nv: usize,
            ) -> Fmi3Status {
                let name = "fmi3SetBinary";
                unsafe { $crate::values::set_binary::<M>(c, vr, n, sizes, v, nv, name) }
            }
            $crate::__fmi3_absent_types! {
                fmi3GetFloat32(*mut Fmi3Float32, usize) => "Float32";
                fmi3GetInt8(*mut Fmi3Int8, usize) => "Int8";
                fmi3GetUInt8(*mut Fmi3UInt8, usize) => "UInt8";
                fmi3GetInt16(*mut Fmi3Int16, usize) => "Int16";
                fmi3GetUInt16(*mut Fmi3UInt16, usize) => "UInt16";
                fmi3GetUInt32(*mut Fmi3UInt32, usize) => "UInt32";
                fmi3GetInt64(*mut Fmi3Int64, usize) => "Int64";
                fmi3GetUInt64(*mut Fmi3UInt64, usize) => "UInt64";
                fmi3GetClock(*mut Fmi3Clock) => "Clock";
                fmi3SetFloat32(*const Fmi3Float32, usize) => "Float32";
                fmi3SetInt8(*const Fmi3Int8, usize) => "Int8";
                fmi3SetUInt8(*const Fmi3UInt8, usize) => "UInt8";
                fmi3SetInt16(*const Fmi3Int16, usize) => "Int16";
                fmi3SetUInt16(*const Fmi3UInt16, usize) => "UInt16";
                fmi3SetUInt32(*const Fmi3UInt32, usize) => "UInt32";
                fmi3SetInt64(*const Fmi3Int64, usize) => "Int64";
                fmi3SetUInt64(*const Fmi3UInt64, usize) => "UInt64";
                fmi3SetClock(*const Fmi3Clock) => "Clock";
            }
            $crate::__fmu_states! {
                Fmi3Instance, Fmi3Status, Fmi3FmuState, Fmi3Byte;
                fmi3GetFMUState, fmi3SetFMUState, fmi3FreeFMUState, fmi3SerializedFMUStateSize,
                fmi3SerializeFMUState, fmi3DeserializeFMUState
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: Fmi3Instance,
                t: Fmi3Float64,
                h: Fmi3Float64,
                _no_set_fmu_state_prior: Fmi3Boolean,
                event_handling_needed: *mut Fmi3Boolean,
                terminate_simulation: *mut Fmi3Boolean,
                early_return: *mut Fmi3Boolean,
                last_successful_time: *mut Fmi3Float64,
            ) -> Fmi3Status {
                let (e, term, early) = (event_handling_needed, terminate_simulation, early_return);
                let (last, name) = (last_successful_time, "fmi3DoStep");
                unsafe { stepping::do_step_reporting::<M>(c, t, h, e, term, early, last, name) }
            }
            $crate::__unsupported_calls! {
                Fmi3Instance, Fmi3Status;
                fmi3EnterEventMode() =>
                    "hasEventMode is false (this FMU has no Event Mode)";
                fmi3EnterStepMode() =>
                    concat!(
                        "it leaves Event Mode, which this FMU does not have (hasEventMode is false); ",
                        "fmi3ExitInitializationMode enters Step Mode"
                    );
                fmi3GetNumberOfVariableDependencies(Fmi3ValueReference, *mut usize) =>
                    concat!(
                        "providesPerElementDependencies is false; ModelStructure in ",
                        "modelDescription.xml lists the dependencies"
                    );
                fmi3GetVariableDependencies(
                    Fmi3ValueReference, *mut usize, *mut Fmi3ValueReference, *mut usize,
                    *mut Fmi3DependencyKind, usize
                ) =>
                    concat!(
                        "providesPerElementDependencies is false; ModelStructure in ",
                        "modelDescription.xml lists the dependencies"
                    );
                fmi3GetDirectionalDerivative(
                    *const Fmi3ValueReference, usize, *const Fmi3ValueReference, usize,
                    *const Fmi3Float64, usize, *mut Fmi3Float64, usize
                ) => "providesDirectionalDerivatives is false";
                fmi3GetAdjointDerivative(
                    *const Fmi3ValueReference, usize, *const Fmi3ValueReference, usize,
                    *const Fmi3Float64, usize, *mut Fmi3Float64, usize
                ) => "providesAdjointDerivatives is false";
                fmi3EnterConfigurationMode() =>
                    "this FMU has no structural parameters (no Configuration Mode)";
                fmi3ExitConfigurationMode() =>
                    "this FMU has no structural parameters (no Configuration Mode)";
                fmi3GetIntervalDecimal(
                    *const Fmi3ValueReference, usize, *mut Fmi3Float64, *mut Fmi3IntervalQualifier
                ) => "this FMU has no Clocks";
                fmi3GetIntervalFraction(
                    *const Fmi3ValueReference, usize, *mut Fmi3UInt64, *mut Fmi3UInt64,
                    *mut Fmi3IntervalQualifier
                ) => "this FMU has no Clocks";
                fmi3GetShiftDecimal(*const Fmi3ValueReference, usize, *mut Fmi3Float64) =>
                    "this FMU has no Clocks";
                fmi3GetShiftFraction(
                    *const Fmi3ValueReference, usize, *mut Fmi3UInt64, *mut Fmi3UInt64
                ) => "this FMU has no Clocks";
                fmi3SetIntervalDecimal(*const Fmi3ValueReference, usize, *const Fmi3Float64) =>
                    "this FMU has no Clocks";
                fmi3SetIntervalFraction(
                    *const Fmi3ValueReference, usize, *const Fmi3UInt64, *const Fmi3UInt64
                ) => "this FMU has no Clocks";
                fmi3SetShiftDecimal(*const Fmi3ValueReference, usize, *const Fmi3Float64) =>
                    "this FMU has no Clocks";
                fmi3SetShiftFraction(
                    *const Fmi3ValueReference, usize, *const Fmi3UInt64, *const Fmi3UInt64
                ) => "this FMU has no Clocks";
                fmi3EvaluateDiscreteStates() => "providesEvaluateDiscreteStates is false";
                fmi3UpdateDiscreteStates(
                    *mut Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Boolean,
                    *mut Fmi3Boolean, *mut Fmi3Float64
                ) => "hasEventMode is false (discrete states are updated in Event Mode)";
                fmi3EnterContinuousTimeMode() =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3CompletedIntegratorStep(Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Boolean) =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3SetTime(Fmi3Float64) =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3SetContinuousStates(*const Fmi3Float64, usize) =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3GetContinuousStateDerivatives(*mut Fmi3Float64, usize) =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3GetEventIndicators(*mut Fmi3Float64, usize) =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3GetContinuousStates(*mut Fmi3Float64, usize) =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3GetNominalsOfContinuousStates(*mut Fmi3Float64, usize) =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3GetNumberOfEventIndicators(*mut usize) =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3GetNumberOfContinuousStates(*mut usize) =>
                    "Model Exchange: this FMU is Co-Simulation only (no <ModelExchange> element)";
                fmi3GetOutputDerivatives(
                    *const Fmi3ValueReference, usize, *const Fmi3Int32, *mut Fmi3Float64, usize
                ) => "maxOutputDerivativeOrder is 0";
                fmi3ActivateModelPartition(Fmi3ValueReference, Fmi3Float64) =>
                    concat!(
                        "Scheduled Execution: this FMU is Co-Simulation only (no ",
                        "<ScheduledExecution> element)"
                    );
            }
        }
    };
}

/// fmi3Get/Set of the four base types both versions have: `get, set: C type as the core's
/// type;`, each pair converting the values array to the core's
/// [`CValue`](crate::c_values::CValue) (fmi3Boolean as [`CBool8`](crate::c_values::CBool8));
/// FMI 3.0 passes nValues beside nValueReferences.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_values {
    ($($get:ident, $set:ident: $c:ty as $t:ty;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $get(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *mut $c,
                nv: usize,
            ) -> Fmi3Status {
                unsafe { $crate::values::get::<M, $t>(c, vr, n, v.cast(), nv, stringify!($get)) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn $set(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *const $c,
                nv: usize,
            ) -> Fmi3Status {
                unsafe { $crate::values::set::<M, $t>(c, vr, n, v.cast(), nv, stringify!($set)) }
            }
        )*
    };
}

/// fmi3Get/Set of the types the FMU has no variables of: `name(values type[, nValues]) =>
/// type name`, each refusing any value reference ([`crate::values::absent_type`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_absent_types {
    ($($name:ident($($arg:ty),*) => $ty:expr;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                $(_: $arg),*
            ) -> Fmi3Status {
                unsafe { $crate::values::absent_type::<M>(c, vr, n, stringify!($name), $ty) }
            }
        )*
    };
}

/// fmi3InstantiateModelExchange and fmi3InstantiateScheduledExecution: `name(the arguments
/// after the seven both share);`, each NULL with the reason logged ([`instantiate_other`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_refused_instantiations {
    ($($name:ident($($arg:ty),* $(,)?);)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(
                name: Fmi3String,
                _token: Fmi3String,
                _res: Fmi3String,
                _visible: Fmi3Boolean,
                _logging: Fmi3Boolean,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
                $(_: $arg),*
            ) -> Fmi3Instance {
                let function = stringify!($name);
                unsafe { $crate::fmi3::export::instantiate_other(function, name, env, log) }
            }
        )*
    };
}
