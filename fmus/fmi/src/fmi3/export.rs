//! [`export_fmi3!`](crate::export_fmi3): the FMI 3.0 C ABI of one [`Model`](crate::Model),
//! every function of `fmi3Functions.h` (hosts such as FMPy resolve them all when they load
//! the library), plus `marthsModelDescription3()`. [`export_fmu!`](crate::export_fmu) calls it
//! beside the FMI 2.0 functions (the names do not collide), so one binary serves both
//! descriptions. Functions that a capability flag declares unsupported return fmi3Error with
//! a message naming the flag ([`__fmi3_unsupported!`](crate::__fmi3_unsupported)).

/// Emit the FMI 3.0 symbols for the model type `M` of the enclosing
/// [`export_fmu!`](crate::export_fmu) (which defines the shared description cache).
#[doc(hidden)]
#[macro_export]
macro_rules! export_fmi3 {
    () => {
        mod __fmi3_export {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::__marths_fmu::{described, M, SHARED};
            use std::ffi::c_char;
            use $crate::ffi;
            use $crate::fmi3::c_types::*;
            use $crate::fmi3::ffi as ffi3;
            use $crate::state_machine::Call;

            /// The generated FMI 3.0 modelDescription.xml (NUL-terminated), or NULL if the
            /// table is inconsistent. For the packager: kept until the library is unloaded.
            #[no_mangle]
            pub extern "C" fn marthsModelDescription3() -> *const c_char {
                static XML: std::sync::OnceLock<
                    std::result::Result<std::sync::Arc<$crate::Described>, String>,
                > = std::sync::OnceLock::new();
                match std::panic::catch_unwind(|| XML.get_or_init(described)) {
                    Ok(Ok(d)) => d.xml3_c.as_ptr(),
                    Ok(Err(e)) => {
                        eprintln!("marthsModelDescription3: {e}");
                        std::ptr::null()
                    }
                    Err(_) => std::ptr::null(),
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                ffi3::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: Fmi3Instance,
                on: Fmi3Boolean,
                n: usize,
                cats: *const Fmi3String,
            ) -> Fmi3Status {
                unsafe { ffi::set_debug_logging::<M>(c, on, n, cats, "fmi3SetDebugLogging") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: Fmi3String,
                _token: Fmi3String,
                _res: Fmi3String,
                _visible: Fmi3Boolean,
                _logging: Fmi3Boolean,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
            ) -> Fmi3Instance {
                unsafe { ffi3::instantiate_other("fmi3InstantiateModelExchange", name, env, log) }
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
                unsafe {
                    ffi3::instantiate_co_simulation::<M>(
                        described(),
                        name,
                        token,
                        res,
                        logging,
                        event_mode_used,
                        n_required,
                        env,
                        log,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: Fmi3String,
                _token: Fmi3String,
                _res: Fmi3String,
                _visible: Fmi3Boolean,
                _logging: Fmi3Boolean,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
                _clock_update: Fmi3ClockUpdateCallback,
                _lock: Fmi3PreemptionCallback,
                _unlock: Fmi3PreemptionCallback,
            ) -> Fmi3Instance {
                unsafe {
                    ffi3::instantiate_other("fmi3InstantiateScheduledExecution", name, env, log)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
                unsafe { ffi::free_instance::<M>(c, "fmi3FreeInstance") };
                $crate::release_description(&SHARED);
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: Fmi3Instance,
                _tol_def: Fmi3Boolean,
                _tol: Fmi3Float64,
                start: Fmi3Float64,
                stop_def: Fmi3Boolean,
                stop: Fmi3Float64,
            ) -> Fmi3Status {
                unsafe { ffi3::enter_initialization_mode::<M>(c, start, stop_def, stop) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe {
                    ffi::simple::<M>(
                        c,
                        Call::ExitInitializationMode,
                        "fmi3ExitInitializationMode",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> Fmi3Status {
                unsafe { ffi::simple::<M>(c, Call::Terminate, "fmi3Terminate") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> Fmi3Status {
                unsafe { ffi::simple::<M>(c, Call::Reset, "fmi3Reset") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *mut Fmi3Float64,
                nv: usize,
            ) -> Fmi3Status {
                unsafe { ffi3::get_float64::<M>(c, vr, n, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *mut Fmi3Int32,
                nv: usize,
            ) -> Fmi3Status {
                unsafe { ffi::get::<M, Fmi3Int32>(c, vr, n, v, nv, "fmi3GetInt32") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *mut Fmi3Boolean,
                nv: usize,
            ) -> Fmi3Status {
                unsafe {
                    ffi::get::<M, ffi::CBool8>(
                        c,
                        vr,
                        n,
                        v as *mut ffi::CBool8,
                        nv,
                        "fmi3GetBoolean",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *mut Fmi3String,
                nv: usize,
            ) -> Fmi3Status {
                unsafe { ffi::get::<M, Fmi3String>(c, vr, n, v, nv, "fmi3GetString") }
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
                unsafe { ffi3::get_binary::<M>(c, vr, n, sizes, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *const Fmi3Float64,
                nv: usize,
            ) -> Fmi3Status {
                unsafe { ffi3::set_float64::<M>(c, vr, n, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *const Fmi3Int32,
                nv: usize,
            ) -> Fmi3Status {
                unsafe { ffi::set::<M, Fmi3Int32>(c, vr, n, v, nv, "fmi3SetInt32") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *const Fmi3Boolean,
                nv: usize,
            ) -> Fmi3Status {
                unsafe {
                    ffi::set::<M, ffi::CBool8>(
                        c,
                        vr,
                        n,
                        v as *const ffi::CBool8,
                        nv,
                        "fmi3SetBoolean",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                n: usize,
                v: *const Fmi3String,
                nv: usize,
            ) -> Fmi3Status {
                unsafe { ffi::set::<M, Fmi3String>(c, vr, n, v, nv, "fmi3SetString") }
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
                unsafe { ffi3::set_binary::<M>(c, vr, n, sizes, v, nv) }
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
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(
                c: Fmi3Instance,
                s: *mut Fmi3FmuState,
            ) -> Fmi3Status {
                unsafe { ffi::get_fmu_state::<M>(c, s, "fmi3GetFMUState") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(
                c: Fmi3Instance,
                s: Fmi3FmuState,
            ) -> Fmi3Status {
                unsafe { ffi::set_fmu_state::<M>(c, s, "fmi3SetFMUState") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(
                c: Fmi3Instance,
                s: *mut Fmi3FmuState,
            ) -> Fmi3Status {
                unsafe { ffi::free_fmu_state::<M>(c, s, "fmi3FreeFMUState") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: Fmi3Instance,
                s: Fmi3FmuState,
                size: *mut usize,
            ) -> Fmi3Status {
                unsafe { ffi::serialized_size::<M>(c, s, size, "fmi3SerializedFMUStateSize") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: Fmi3Instance,
                s: Fmi3FmuState,
                b: *mut Fmi3Byte,
                size: usize,
            ) -> Fmi3Status {
                unsafe {
                    ffi::serialize::<M>(
                        c,
                        s,
                        b,
                        size,
                        "fmi3SerializeFMUState",
                        "fmi3SerializedFMUStateSize",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: Fmi3Instance,
                b: *const Fmi3Byte,
                size: usize,
                s: *mut Fmi3FmuState,
            ) -> Fmi3Status {
                unsafe { ffi::deserialize::<M>(c, b, size, s, "fmi3DeserializeFMUState") }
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
                unsafe {
                    ffi3::do_step::<M>(
                        c,
                        t,
                        h,
                        event_handling_needed,
                        terminate_simulation,
                        early_return,
                        last_successful_time,
                    )
                }
            }
            $crate::__fmi3_unsupported! {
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

/// FMI 3.0 functions a capability flag declares unsupported: `name(argument types) => why`,
/// each an `extern "C"` symbol answering fmi3Error with "`name` is not supported: `why`".
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_unsupported {
    ($($name:ident($($arg:ty),* $(,)?) => $why:expr;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(c: Fmi3Instance, $(_: $arg),*) -> Fmi3Status {
                unsafe { ffi3::unsupported::<M>(c, stringify!($name), $why) }
            }
        )*
    };
}

/// fmi3Get/Set of the types the FMU has no variables of: `name(values type[, nValues]) =>
/// type name`, each refusing any value reference ([`crate::fmi3::ffi::absent_type`]).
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
                unsafe { ffi3::absent_type::<M>(c, vr, n, stringify!($name), $ty) }
            }
        )*
    };
}
