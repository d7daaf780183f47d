//! The one Co-Simulation export layer of the marths FMUs, FMI 2.0 and FMI 3.0 from the same
//! model.
//!
//! An FMU crate declares its variables once with [`variables!`] (typed handles and the
//! variable table), implements the safe [`Model`] trait (its physics, built at initialization)
//! and calls [`export_fmu!`] once; this crate holds every `unsafe` and `extern "C"` of the suite:
//! all fmi2* and fmi3* functions, the co-simulation state machines, logging, the panic guard and
//! FMU state (de)serialization, after the Modelica Association's Reference FMUs
//! (`fmi2Functions.c`, `fmi3Functions.c`). The FMI 2.0 side is the crate's top-level modules;
//! the FMI 3.0 side is [`fmi3`], which adds only what 3.0 has of its own ([`version`] says
//! what differs in the shared instance logic).

pub mod declare;
pub mod describe;
pub mod ffi;
pub mod fmi3;
pub mod handles;
pub mod initial_dependencies;
pub mod instance;
pub mod logger;
pub mod model;
pub mod registry;
pub mod state;
pub mod state_machine;
pub mod uri;
pub mod variables;
pub mod version;

/// The C typedefs of the FMI 2.0 headers, shared with the master's loader.
pub use model_description::c_types;

pub use describe::Described;
pub use handles::{Bin, Bool, Handle, Int, Real, Str};
pub use model::{Context, Error, FmuSpec, Model, Result, Severity, Values};
pub use variables::{Causality, Initial, Value, Var, VarType, Variability};

/// The [`Described`] of a model, shared by its live instances: built at the first
/// fmi2Instantiate, dropped with the last fmi2FreeInstance (so unloading the library leaks
/// nothing). An error is an inconsistent variable table, reported by fmi2Instantiate.
pub fn shared_description<M: Model>(
    cache: &'static std::sync::Mutex<std::sync::Weak<Described>>,
) -> std::result::Result<std::sync::Arc<Described>, String> {
    let mut weak = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(d) = weak.upgrade() {
        return Ok(d);
    }
    let d = std::sync::Arc::new(Described::new(M::spec())?);
    *weak = std::sync::Arc::downgrade(&d);
    Ok(d)
}

/// After an instance is freed: once no instance holds the description, drop the cache's weak
/// reference too, which releases the Arc's allocation.
pub fn release_description(cache: &'static std::sync::Mutex<std::sync::Weak<Described>>) {
    let mut weak = cache.lock().unwrap_or_else(|e| e.into_inner());
    if weak.strong_count() == 0 {
        *weak = std::sync::Weak::new();
    }
}

/// Emit the FMI 2.0 and the FMI 3.0 Co-Simulation C ABI (every fmi2* and fmi3* function of
/// the standards) for one [`Model`] type, plus `marthsModelDescription()` and
/// `marthsModelDescription3()`, which return the generated modelDescription.xml of each
/// version (the packager reads them from the built library). Instances of both versions share
/// one description of the model.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        mod __marths_fmu {
            #[allow(unused_imports)]
            use super::*;
            pub type M = $model;

            /// The description shared by the live instances of both FMI versions.
            pub static SHARED: std::sync::Mutex<std::sync::Weak<$crate::Described>> =
                std::sync::Mutex::new(std::sync::Weak::new());
            pub fn described() -> std::result::Result<std::sync::Arc<$crate::Described>, String> {
                $crate::shared_description::<M>(&SHARED)
            }
        }
        $crate::export_fmi3!();
        mod __fmi2_export {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::__marths_fmu::{described, M, SHARED};
            use std::ffi::c_char;
            use $crate::c_types::*;
            use $crate::ffi;
            use $crate::state_machine::Call;

            /// The generated modelDescription.xml (NUL-terminated), or NULL if the table is
            /// inconsistent. For the packager: the text is kept until the library is unloaded.
            #[no_mangle]
            pub extern "C" fn marthsModelDescription() -> *const c_char {
                static XML: std::sync::OnceLock<
                    std::result::Result<std::sync::Arc<$crate::Described>, String>,
                > = std::sync::OnceLock::new();
                match std::panic::catch_unwind(|| XML.get_or_init(described)) {
                    Ok(Ok(d)) => d.xml_c.as_ptr(),
                    Ok(Err(e)) => {
                        eprintln!("marthsModelDescription: {e}");
                        std::ptr::null()
                    }
                    Err(_) => std::ptr::null(),
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Fmi2Component,
                on: Fmi2Boolean,
                n: usize,
                cats: *const Fmi2String,
            ) -> Fmi2Status {
                unsafe {
                    ffi::set_debug_logging::<M>(c, on != FMI2_FALSE, n, cats, "fmi2SetDebugLogging")
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: Fmi2String,
                ty: Fmi2Type,
                guid: Fmi2String,
                res: Fmi2String,
                f: *const Fmi2CallbackFunctions,
                visible: Fmi2Boolean,
                logging: Fmi2Boolean,
            ) -> Fmi2Component {
                unsafe {
                    ffi::instantiate::<M>(described(), name, ty, guid, res, f, visible, logging)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
                unsafe { ffi::free_instance::<M>(c, "fmi2FreeInstance") };
                $crate::release_description(&SHARED);
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: Fmi2Component,
                tol_def: Fmi2Boolean,
                tol: Fmi2Real,
                start: Fmi2Real,
                stop_def: Fmi2Boolean,
                stop: Fmi2Real,
            ) -> Fmi2Status {
                unsafe { ffi::setup_experiment::<M>(c, tol_def, tol, start, stop_def, stop) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
                unsafe {
                    ffi::simple::<M>(
                        c,
                        Call::EnterInitializationMode,
                        "fmi2EnterInitializationMode",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
                unsafe {
                    ffi::simple::<M>(
                        c,
                        Call::ExitInitializationMode,
                        "fmi2ExitInitializationMode",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
                unsafe { ffi::simple::<M>(c, Call::Terminate, "fmi2Terminate") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
                unsafe { ffi::simple::<M>(c, Call::Reset, "fmi2Reset") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Real,
            ) -> Fmi2Status {
                unsafe { ffi::get::<M, Fmi2Real>(c, vr, n, v, n, "fmi2GetReal") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Integer,
            ) -> Fmi2Status {
                unsafe { ffi::get::<M, Fmi2Integer>(c, vr, n, v, n, "fmi2GetInteger") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe {
                    ffi::get::<M, ffi::CBool>(c, vr, n, v as *mut ffi::CBool, n, "fmi2GetBoolean")
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2String,
            ) -> Fmi2Status {
                unsafe { ffi::get::<M, Fmi2String>(c, vr, n, v, n, "fmi2GetString") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Real,
            ) -> Fmi2Status {
                unsafe { ffi::set::<M, Fmi2Real>(c, vr, n, v, n, "fmi2SetReal") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Integer,
            ) -> Fmi2Status {
                unsafe { ffi::set::<M, Fmi2Integer>(c, vr, n, v, n, "fmi2SetInteger") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe {
                    ffi::set::<M, ffi::CBool>(c, vr, n, v as *const ffi::CBool, n, "fmi2SetBoolean")
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2String,
            ) -> Fmi2Status {
                unsafe { ffi::set::<M, Fmi2String>(c, vr, n, v, n, "fmi2SetString") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: Fmi2Component,
                s: *mut Fmi2FmuState,
            ) -> Fmi2Status {
                unsafe { ffi::get_fmu_state::<M>(c, s, "fmi2GetFMUstate") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: Fmi2Component,
                s: Fmi2FmuState,
            ) -> Fmi2Status {
                unsafe { ffi::set_fmu_state::<M>(c, s, "fmi2SetFMUstate") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: Fmi2Component,
                s: *mut Fmi2FmuState,
            ) -> Fmi2Status {
                unsafe { ffi::free_fmu_state::<M>(c, s, "fmi2FreeFMUstate") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Fmi2Component,
                s: Fmi2FmuState,
                size: *mut usize,
            ) -> Fmi2Status {
                unsafe { ffi::serialized_size::<M>(c, s, size, "fmi2SerializedFMUstateSize") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Fmi2Component,
                s: Fmi2FmuState,
                b: *mut Fmi2Byte,
                size: usize,
            ) -> Fmi2Status {
                unsafe {
                    ffi::serialize::<M>(
                        c,
                        s,
                        b as *mut u8,
                        size,
                        "fmi2SerializeFMUstate",
                        "fmi2SerializedFMUstateSize",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Fmi2Component,
                b: *const Fmi2Byte,
                size: usize,
                s: *mut Fmi2FmuState,
            ) -> Fmi2Status {
                unsafe {
                    ffi::deserialize::<M>(c, b as *const u8, size, s, "fmi2DeSerializeFMUstate")
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Fmi2Component,
                _u: *const Fmi2ValueReference,
                _nu: usize,
                _k: *const Fmi2ValueReference,
                _nk: usize,
                _dk: *const Fmi2Real,
                _du: *mut Fmi2Real,
            ) -> Fmi2Status {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        Call::GetDirectionalDerivative,
                        "fmi2GetDirectionalDerivative",
                        "providesDirectionalDerivative is false",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: Fmi2Component,
                _vr: *const Fmi2ValueReference,
                _n: usize,
                _o: *const Fmi2Integer,
                _v: *const Fmi2Real,
            ) -> Fmi2Status {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        Call::SetRealInputDerivatives,
                        "fmi2SetRealInputDerivatives",
                        "canInterpolateInputs is false",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: Fmi2Component,
                _vr: *const Fmi2ValueReference,
                _n: usize,
                _o: *const Fmi2Integer,
                _v: *mut Fmi2Real,
            ) -> Fmi2Status {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        Call::GetRealOutputDerivatives,
                        "fmi2GetRealOutputDerivatives",
                        "maxOutputDerivativeOrder is 0",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: Fmi2Component,
                t: Fmi2Real,
                h: Fmi2Real,
                _no_prior: Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe { ffi::do_step::<M>(c, t, h) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        Call::CancelStep,
                        "fmi2CancelStep",
                        "fmi2DoStep is synchronous (canRunAsynchronuously is false)",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Status,
            ) -> Fmi2Status {
                unsafe {
                    ffi::get_status::<M, Fmi2Status>(c, "fmi2GetStatus", k, v, |i, k| {
                        (k == FMI2_DO_STEP_STATUS).then_some(i.last_step_status())
                    })
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Real,
            ) -> Fmi2Status {
                unsafe {
                    ffi::get_status::<M, Fmi2Real>(c, "fmi2GetRealStatus", k, v, |i, k| {
                        (k == FMI2_LAST_SUCCESSFUL_TIME).then_some(i.time())
                    })
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Integer,
            ) -> Fmi2Status {
                unsafe {
                    ffi::get_status::<M, Fmi2Integer>(c, "fmi2GetIntegerStatus", k, v, |_, _| None)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe {
                    ffi::get_status::<M, Fmi2Boolean>(c, "fmi2GetBooleanStatus", k, v, |i, k| {
                        (k == FMI2_TERMINATED).then_some(i.is_terminated() as Fmi2Boolean)
                    })
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2String,
            ) -> Fmi2Status {
                unsafe {
                    ffi::get_status::<M, Fmi2String>(c, "fmi2GetStringStatus", k, v, |_, k| {
                        (k == FMI2_PENDING_STATUS)
                            .then_some(c"no asynchronous step is pending".as_ptr())
                    })
                }
            }
        }
    };
}
