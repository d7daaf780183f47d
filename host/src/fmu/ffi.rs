//! FMI 2.0 C types and the table of co-simulation functions resolved from an FMU binary
//! (FMI 2.0 spec sections 2.1.2-2.1.9 and 4.2: `fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`).
//!
//! Every function of the FMI 2.0 co-simulation interface must be exported by a conforming
//! binary; [`Functions::resolve`] looks each one up and names the first one missing.

use std::ffi::{c_char, c_int};

use libloading::Library;

/// The C typedefs of the FMI 2.0 headers, one set shared with the FMUs' export layer (the
/// loader's short names).
pub use model_description::c_types::{
    status_name, Fmi2Boolean as Boolean, Fmi2CallbackFunctions as CallbackFunctions,
    Fmi2CallbackLogger as CallbackLogger, Fmi2Component as Component,
    Fmi2ComponentEnvironment as ComponentEnvironment, Fmi2FmuState as FmuState,
    Fmi2Integer as Integer, Fmi2Real as Real, Fmi2Status as Status, Fmi2String as FmiString,
    Fmi2ValueReference as ValueReference, FMI2_CO_SIMULATION as FMI2_COSIMULATION,
    FMI2_DISCARD as DISCARD, FMI2_ERROR as ERROR, FMI2_FALSE, FMI2_FATAL as FATAL, FMI2_OK as OK,
    FMI2_PENDING as PENDING, FMI2_TRUE, FMI2_WARNING as WARNING,
};

/// A struct `Functions` of the listed C functions and its `resolve(&Library)`, which looks
/// every symbol up and names the first one missing (one macro for FMI 2.0 here and FMI 3.0
/// in `fmi3_ffi.rs`).
macro_rules! functions {
    ($version:literal; $($field:ident: $sym:literal => fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        #[doc = concat!("The FMI ", $version, " co-simulation functions of one binary. The pointers are valid while")]
        /// the [`Library`] they came from stays loaded (the owner keeps both together).
        #[allow(clippy::type_complexity)]
        #[derive(Clone, Copy)]
        pub struct Functions {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }
        impl Functions {
            /// Look up every function; the error is the first symbol missing.
            pub fn resolve(lib: &Library) -> Result<Functions, &'static str> {
                // SAFETY: each symbol is read with the signature the standard gives it; the
                // pointers are only used while `lib` is loaded (see the struct doc).
                unsafe {
                    Ok(Functions {
                        $($field: *lib
                            .get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                                concat!($sym, "\0").as_bytes(),
                            )
                            .map_err(|_| $sym)?,)*
                    })
                }
            }
        }
    };
}

pub(super) use functions;

functions! {
    "2.0";
    get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" => fn(Component, Boolean, usize, *const FmiString) -> Status;
    instantiate: "fmi2Instantiate" => fn(FmiString, c_int, FmiString, FmiString, *const CallbackFunctions, Boolean, Boolean) -> Component;
    free_instance: "fmi2FreeInstance" => fn(Component);
    setup_experiment: "fmi2SetupExperiment" => fn(Component, Boolean, Real, Real, Boolean, Real) -> Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Component) -> Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Component) -> Status;
    terminate: "fmi2Terminate" => fn(Component) -> Status;
    reset: "fmi2Reset" => fn(Component) -> Status;
    get_real: "fmi2GetReal" => fn(Component, *const ValueReference, usize, *mut Real) -> Status;
    get_integer: "fmi2GetInteger" => fn(Component, *const ValueReference, usize, *mut Integer) -> Status;
    get_boolean: "fmi2GetBoolean" => fn(Component, *const ValueReference, usize, *mut Boolean) -> Status;
    get_string: "fmi2GetString" => fn(Component, *const ValueReference, usize, *mut FmiString) -> Status;
    set_real: "fmi2SetReal" => fn(Component, *const ValueReference, usize, *const Real) -> Status;
    set_integer: "fmi2SetInteger" => fn(Component, *const ValueReference, usize, *const Integer) -> Status;
    set_boolean: "fmi2SetBoolean" => fn(Component, *const ValueReference, usize, *const Boolean) -> Status;
    set_string: "fmi2SetString" => fn(Component, *const ValueReference, usize, *const FmiString) -> Status;
    get_fmu_state: "fmi2GetFMUstate" => fn(Component, *mut FmuState) -> Status;
    set_fmu_state: "fmi2SetFMUstate" => fn(Component, FmuState) -> Status;
    free_fmu_state: "fmi2FreeFMUstate" => fn(Component, *mut FmuState) -> Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => fn(Component, FmuState, *mut usize) -> Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" => fn(Component, FmuState, *mut c_char, usize) -> Status;
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => fn(Component, *const c_char, usize, *mut FmuState) -> Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(Component, *const ValueReference, usize, *const ValueReference, usize, *const Real, *mut Real) -> Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(Component, *const ValueReference, usize, *const Integer, *const Real) -> Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(Component, *const ValueReference, usize, *const Integer, *mut Real) -> Status;
    do_step: "fmi2DoStep" => fn(Component, Real, Real, Boolean) -> Status;
    cancel_step: "fmi2CancelStep" => fn(Component) -> Status;
    get_status: "fmi2GetStatus" => fn(Component, c_int, *mut Status) -> Status;
    get_real_status: "fmi2GetRealStatus" => fn(Component, c_int, *mut Real) -> Status;
    get_integer_status: "fmi2GetIntegerStatus" => fn(Component, c_int, *mut Integer) -> Status;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(Component, c_int, *mut Boolean) -> Status;
    get_string_status: "fmi2GetStringStatus" => fn(Component, c_int, *mut FmiString) -> Status;
}
