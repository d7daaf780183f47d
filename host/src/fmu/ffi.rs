//! FMI 2.0 C types and the table of co-simulation functions resolved from an FMU binary
//! (FMI 2.0 spec sections 2.1.2-2.1.9 and 4.2: `fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`).
//!
//! Every function of the FMI 2.0 co-simulation interface must be exported by a conforming
//! binary; [`Functions::resolve`] looks each one up and names the first one missing.

use std::ffi::{c_char, c_int, c_uint, c_void};

use libloading::Library;

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type FmuState = *mut c_void;
pub type ValueReference = c_uint;
pub type Real = f64;
pub type Integer = c_int;
pub type Boolean = c_int;
pub type FmiString = *const c_char;
pub type Status = c_int;

pub const FMI2_TRUE: Boolean = 1;
pub const FMI2_FALSE: Boolean = 0;
/// `fmi2CoSimulation` of `fmi2Type`.
pub const FMI2_COSIMULATION: c_int = 1;

/// fmi2Status values (section 2.1.3).
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
pub const PENDING: Status = 5;

/// Name of an fmi2Status value as the standard spells it.
pub fn status_name(s: Status) -> &'static str {
    match s {
        OK => "fmi2OK",
        WARNING => "fmi2Warning",
        DISCARD => "fmi2Discard",
        ERROR => "fmi2Error",
        FATAL => "fmi2Fatal",
        PENDING => "fmi2Pending",
        _ => "an invalid fmi2Status",
    }
}

/// The logger is variadic in C; Rust only calls it through this pointer type.
pub type CallbackLogger =
    unsafe extern "C" fn(ComponentEnvironment, FmiString, Status, FmiString, FmiString, ...);
pub type CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type StepFinished = unsafe extern "C" fn(ComponentEnvironment, Status);

/// `fmi2CallbackFunctions`; the FMU may keep a pointer to it for the instance's lifetime.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: CallbackLogger,
    pub allocate_memory: CallbackAllocateMemory,
    pub free_memory: CallbackFreeMemory,
    pub step_finished: Option<StepFinished>,
    pub component_environment: ComponentEnvironment,
}

macro_rules! functions {
    ($($field:ident: $sym:literal => fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The FMI 2.0 co-simulation functions of one binary. The pointers are valid while
        /// the [`Library`] they came from stays loaded (the owner keeps both together).
        #[allow(clippy::type_complexity)]
        pub struct Functions {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }
        impl Functions {
            /// Look up every function; the error names the first symbol missing.
            pub fn resolve(lib: &Library) -> Result<Functions, String> {
                // SAFETY: each symbol is read with the signature FMI 2.0 gives it; the
                // pointers are only used while `lib` is loaded (see the struct doc).
                unsafe {
                    Ok(Functions {
                        $($field: *lib
                            .get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                                concat!($sym, "\0").as_bytes(),
                            )
                            .map_err(|_| $sym.to_string())?,)*
                    })
                }
            }
        }
    };
}

functions! {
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
