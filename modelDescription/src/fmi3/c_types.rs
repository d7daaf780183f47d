//! The C types of fmi3PlatformTypes.h and fmi3FunctionTypes.h (FMI 3.0), one set for both
//! sides of the C API: the FMUs' export layer and a host's loader. Enumerations of the headers
//! (fmi3Status, fmi3DependencyKind, fmi3IntervalQualifier) are `int` with named constants, so a
//! value the other side passes is never an invalid Rust enum. fmi3Boolean is C `bool` (one
//! byte), not an `int` as fmi2Boolean: arrays of it are read byte by byte.

use std::ffi::{c_char, c_int, c_void};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3InstanceEnvironment = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3ValueReference = u32;
pub type Fmi3Float32 = f32;
pub type Fmi3Float64 = f64;
pub type Fmi3Int8 = i8;
pub type Fmi3UInt8 = u8;
pub type Fmi3Int16 = i16;
pub type Fmi3UInt16 = u16;
pub type Fmi3Int32 = i32;
pub type Fmi3UInt32 = u32;
pub type Fmi3Int64 = i64;
pub type Fmi3UInt64 = u64;
pub type Fmi3Boolean = bool;
pub type Fmi3Char = c_char;
pub type Fmi3String = *const c_char;
pub type Fmi3Byte = u8;
pub type Fmi3Binary = *const u8;
pub type Fmi3Clock = bool;

/// fmi3Status.
pub type Fmi3Status = c_int;
pub const FMI3_OK: Fmi3Status = 0;
pub const FMI3_WARNING: Fmi3Status = 1;
pub const FMI3_DISCARD: Fmi3Status = 2;
pub const FMI3_ERROR: Fmi3Status = 3;
pub const FMI3_FATAL: Fmi3Status = 4;

/// Name of an fmi3Status value as the standard spells it.
pub fn status_name(s: Fmi3Status) -> &'static str {
    match s {
        FMI3_OK => "fmi3OK",
        FMI3_WARNING => "fmi3Warning",
        FMI3_DISCARD => "fmi3Discard",
        FMI3_ERROR => "fmi3Error",
        FMI3_FATAL => "fmi3Fatal",
        _ => "an invalid fmi3Status",
    }
}

/// fmi3DependencyKind.
pub type Fmi3DependencyKind = c_int;
pub const FMI3_INDEPENDENT: Fmi3DependencyKind = 0;
pub const FMI3_CONSTANT: Fmi3DependencyKind = 1;
pub const FMI3_FIXED: Fmi3DependencyKind = 2;
pub const FMI3_TUNABLE: Fmi3DependencyKind = 3;
pub const FMI3_DISCRETE: Fmi3DependencyKind = 4;
pub const FMI3_DEPENDENT: Fmi3DependencyKind = 5;

/// fmi3IntervalQualifier.
pub type Fmi3IntervalQualifier = c_int;

/// fmi3LogMessageCallback: not variadic; the message is shown as it is (a `#` in it escapes
/// `#<valueReference>#` references, so a literal `#` is written `##`).
pub type Fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String)>;

/// fmi3IntermediateUpdateCallback.
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        Fmi3InstanceEnvironment,
        Fmi3Float64,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ),
>;
/// fmi3ClockUpdateCallback.
pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>;
/// fmi3LockPreemptionCallback and fmi3UnlockPreemptionCallback.
pub type Fmi3PreemptionCallback = Option<unsafe extern "C" fn()>;
