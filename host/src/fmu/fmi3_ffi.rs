//! The table of FMI 3.0 co-simulation functions the host calls, resolved from an FMU binary
//! (FMI 3.0 sections 2.3 and 4: `fmi3FunctionTypes.h`), with the C types of
//! `model_description::fmi3::c_types`.
//!
//! The host has no event mode, no clocks and no intermediate update, so the table holds the
//! functions of the co-simulation life cycle without them: version, logging, instantiation,
//! initialization, Get/Set of Float64, Int32, Boolean, String and Binary, fmi3DoStep, FMU
//! state, terminate, reset, free. [`Functions::resolve`] names the first one missing.

use std::ffi::c_char;

use libloading::Library;

pub use model_description::fmi3::c_types::{
    status_name, Fmi3Binary as Binary, Fmi3Boolean as Boolean, Fmi3Byte as Byte,
    Fmi3Float64 as Float64, Fmi3FmuState as FmuState, Fmi3Instance as Instance,
    Fmi3InstanceEnvironment as InstanceEnvironment, Fmi3Int32 as Int32,
    Fmi3IntermediateUpdateCallback as IntermediateUpdateCallback,
    Fmi3LogMessageCallback as LogMessageCallback, Fmi3Status as Status, Fmi3String as FmiString,
    Fmi3ValueReference as ValueReference, FMI3_DISCARD as DISCARD, FMI3_ERROR as ERROR,
    FMI3_FATAL as FATAL, FMI3_OK as OK, FMI3_WARNING as WARNING,
};

type Vr = *const ValueReference;

super::ffi::functions! {
    "3.0";
    get_version: "fmi3GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi3SetDebugLogging" => fn(Instance, Boolean, usize, *const FmiString) -> Status;
    instantiate_co_simulation: "fmi3InstantiateCoSimulation" => fn(FmiString, FmiString, FmiString, Boolean, Boolean, Boolean, Boolean, Vr, usize, InstanceEnvironment, LogMessageCallback, IntermediateUpdateCallback) -> Instance;
    free_instance: "fmi3FreeInstance" => fn(Instance);
    enter_initialization_mode: "fmi3EnterInitializationMode" => fn(Instance, Boolean, Float64, Float64, Boolean, Float64) -> Status;
    exit_initialization_mode: "fmi3ExitInitializationMode" => fn(Instance) -> Status;
    terminate: "fmi3Terminate" => fn(Instance) -> Status;
    reset: "fmi3Reset" => fn(Instance) -> Status;
    get_float64: "fmi3GetFloat64" => fn(Instance, Vr, usize, *mut Float64, usize) -> Status;
    get_int32: "fmi3GetInt32" => fn(Instance, Vr, usize, *mut Int32, usize) -> Status;
    get_boolean: "fmi3GetBoolean" => fn(Instance, Vr, usize, *mut Boolean, usize) -> Status;
    get_string: "fmi3GetString" => fn(Instance, Vr, usize, *mut FmiString, usize) -> Status;
    get_binary: "fmi3GetBinary" => fn(Instance, Vr, usize, *mut usize, *mut Binary, usize) -> Status;
    set_float64: "fmi3SetFloat64" => fn(Instance, Vr, usize, *const Float64, usize) -> Status;
    set_int32: "fmi3SetInt32" => fn(Instance, Vr, usize, *const Int32, usize) -> Status;
    set_boolean: "fmi3SetBoolean" => fn(Instance, Vr, usize, *const Boolean, usize) -> Status;
    set_string: "fmi3SetString" => fn(Instance, Vr, usize, *const FmiString, usize) -> Status;
    set_binary: "fmi3SetBinary" => fn(Instance, Vr, usize, *const usize, *const Binary, usize) -> Status;
    do_step: "fmi3DoStep" => fn(Instance, Float64, Float64, Boolean, *mut Boolean, *mut Boolean, *mut Boolean, *mut Float64) -> Status;
    get_fmu_state: "fmi3GetFMUState" => fn(Instance, *mut FmuState) -> Status;
    set_fmu_state: "fmi3SetFMUState" => fn(Instance, FmuState) -> Status;
    free_fmu_state: "fmi3FreeFMUState" => fn(Instance, *mut FmuState) -> Status;
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize" => fn(Instance, FmuState, *mut usize) -> Status;
    serialize_fmu_state: "fmi3SerializeFMUState" => fn(Instance, FmuState, *mut Byte, usize) -> Status;
    deserialize_fmu_state: "fmi3DeserializeFMUState" => fn(Instance, *const Byte, usize, *mut FmuState) -> Status;
}
