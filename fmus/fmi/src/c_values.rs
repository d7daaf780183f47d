//! The C representation of each base type both FMI versions pass to get and set: Float64/Real
//! and Int32/Integer are the same C types in both, a String is a `const char*`, and the
//! Booleans differ in size (fmi2Boolean is an `int`, fmi3Boolean a C `bool` of one byte). A
//! [`CValue`] turns one C value into a [`Value`] of its type and back; a [`CTruth`] is a
//! Boolean argument of either version as `bool`.

use crate::c_args::text;
use crate::c_types::*;
use crate::variables::{Value, VarType};

/// The C representation of one base type, for the generic get/set.
pub trait CValue: Copy {
    const TYPE: VarType;
    /// # Safety
    /// For strings: `self` is NULL or NUL-terminated.
    unsafe fn to_value(self) -> Option<Value>;
    /// The C value of a value of this type (strings are written by `get` itself).
    fn from_value(v: &Value) -> Self;
}

impl CValue for Fmi2Real {
    const TYPE: VarType = VarType::Real;
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Real(self))
    }
    fn from_value(v: &Value) -> Self {
        match v {
            Value::Real(x) => *x,
            _ => f64::NAN,
        }
    }
}

impl CValue for Fmi2Integer {
    const TYPE: VarType = VarType::Integer;
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Integer(self))
    }
    fn from_value(v: &Value) -> Self {
        match v {
            Value::Integer(x) => *x,
            _ => 0,
        }
    }
}

/// Booleans are passed as fmi2Boolean (int); this newtype keeps them apart from Integer.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct CBool(pub Fmi2Boolean);

impl CValue for CBool {
    const TYPE: VarType = VarType::Boolean;
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Boolean(self.0 != FMI2_FALSE))
    }
    fn from_value(v: &Value) -> Self {
        CBool(if matches!(v, Value::Boolean(true)) {
            FMI2_TRUE
        } else {
            FMI2_FALSE
        })
    }
}

/// An fmi3Boolean (C `bool`, one byte), read as a byte so that any non-zero byte is true
/// and no byte is an invalid Rust `bool`.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct CBool8(pub u8);

impl CValue for CBool8 {
    const TYPE: VarType = VarType::Boolean;
    unsafe fn to_value(self) -> Option<Value> {
        Some(Value::Boolean(self.0 != 0))
    }
    fn from_value(v: &Value) -> Self {
        CBool8(matches!(v, Value::Boolean(true)) as u8)
    }
}

impl CValue for Fmi2String {
    const TYPE: VarType = VarType::String;
    unsafe fn to_value(self) -> Option<Value> {
        // SAFETY: NULL or NUL-terminated, by the FMI calling convention.
        unsafe { text(self) }.map(|s| Value::String(s.to_string()))
    }
    fn from_value(_: &Value) -> Self {
        std::ptr::null()
    }
}

/// A Boolean argument of either version (fmi2Boolean: non-zero is true; fmi3Boolean) as
/// `bool`.
pub trait CTruth: Copy {
    fn truth(self) -> bool;
}

impl CTruth for Fmi2Boolean {
    fn truth(self) -> bool {
        self != FMI2_FALSE
    }
}

impl CTruth for bool {
    fn truth(self) -> bool {
        self
    }
}
