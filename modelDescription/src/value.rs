//! Typed values of FMI 2.0 scalar variables, one set for the FMUs' export layer and the
//! master, and the rule for reading one from text (`--set NAME=VALUE`, SSP parameter values):
//! Real as a decimal number, Integer and Enumeration as an integer, Boolean as
//! `true`/`false`/`1`/`0`, String as is, Binary as hexadecimal digits (FMI 3.0's start
//! attribute of a Binary variable).

use serde::{Deserialize, Serialize};

use crate::{ScalarVariable, VariableKind};

/// The base type of a variable as the FMI C API moves it (fmi2Get/Set{Real, Integer,
/// Boolean, String}; Enumeration travels as Integer). `Binary` (a byte string) exists in
/// FMI 3.0 only (fmi3Get/SetBinary): an FMI 2.0 description leaves such variables out.
/// FMI 3.0 names the others Float64, Int32, Boolean and String.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Binary,
}

impl VarType {
    /// The type of a modelDescription variable.
    pub fn of(v: &ScalarVariable) -> VarType {
        match v.kind {
            VariableKind::Real(_) => VarType::Real,
            VariableKind::Integer(_) | VariableKind::Enumeration(_) => VarType::Integer,
            VariableKind::Boolean(_) => VarType::Boolean,
            VariableKind::String(_) => VarType::String,
        }
    }
    /// The type's name as the standard spells it.
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Binary => "Binary",
        }
    }
    /// The type's name in FMI 3.0 (`Float64`, `Int32`, `Boolean`, `String`, `Binary`).
    pub fn fmi3_name(self) -> &'static str {
        match self {
            VarType::Real => "Float64",
            VarType::Integer => "Int32",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Binary => "Binary",
        }
    }
}

/// One value of a scalar variable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
    /// A byte string (FMI 3.0 Binary).
    Binary(Vec<u8>),
}

impl Value {
    /// The base type of this value.
    pub fn var_type(&self) -> VarType {
        match self {
            Value::Real(_) => VarType::Real,
            Value::Integer(_) => VarType::Integer,
            Value::Boolean(_) => VarType::Boolean,
            Value::String(_) => VarType::String,
            Value::Binary(_) => VarType::Binary,
        }
    }

    /// The zero of a base type (the value of an output before the model writes one).
    pub fn zero(ty: VarType) -> Value {
        match ty {
            VarType::Real => Value::Real(0.0),
            VarType::Integer => Value::Integer(0),
            VarType::Boolean => Value::Boolean(false),
            VarType::String => Value::String(String::new()),
            VarType::Binary => Value::Binary(Vec::new()),
        }
    }

    /// Parse `text` as a value of type `ty`; the error says what was expected.
    pub fn parse(ty: VarType, text: &str) -> Result<Value, String> {
        let t = text.trim();
        match ty {
            VarType::Real => match t.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(Value::Real(x)),
                _ => Err(format!("{text:?} is not a finite Real number")),
            },
            VarType::Integer => t
                .parse::<i32>()
                .map(Value::Integer)
                .map_err(|_| format!("{text:?} is not an Integer (32-bit)")),
            VarType::Boolean => match t {
                "true" | "1" => Ok(Value::Boolean(true)),
                "false" | "0" => Ok(Value::Boolean(false)),
                _ => Err(format!("{text:?} is not a Boolean (true, false, 1 or 0)")),
            },
            VarType::String => Ok(Value::String(text.to_string())),
            VarType::Binary => parse_hex(t).map(Value::Binary).ok_or_else(|| {
                format!("{text:?} is not a Binary value (an even number of hexadecimal digits)")
            }),
        }
    }

    /// The value as a number for recording (Boolean as 0/1); None for strings and binaries.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Real(x) => Some(*x),
            Value::Integer(i) => Some(*i as f64),
            Value::Boolean(b) => Some(if *b { 1.0 } else { 0.0 }),
            Value::String(_) | Value::Binary(_) => None,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{b}"),
            Value::String(s) => f.write_str(s),
            Value::Binary(b) => f.write_str(&to_hex(b)),
        }
    }
}

/// Bytes as lower-case hexadecimal digits, two a byte (the text of an FMI 3.0 Binary start).
pub fn to_hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Hexadecimal digits (either case, an even number) as bytes; None if the text is not that.
pub fn parse_hex(text: &str) -> Option<Vec<u8>> {
    let digits = text.as_bytes();
    if !digits.len().is_multiple_of(2) {
        return None;
    }
    digits
        .chunks(2)
        .map(|pair| u8::from_str_radix(std::str::from_utf8(pair).ok()?, 16).ok())
        .collect()
}

impl From<f64> for Value {
    fn from(v: f64) -> Value {
        Value::Real(v)
    }
}
impl From<i32> for Value {
    fn from(v: i32) -> Value {
        Value::Integer(v)
    }
}
impl From<bool> for Value {
    fn from(v: bool) -> Value {
        Value::Boolean(v)
    }
}
impl From<&str> for Value {
    fn from(v: &str) -> Value {
        Value::String(v.to_string())
    }
}
impl From<Vec<u8>> for Value {
    fn from(v: Vec<u8>) -> Value {
        Value::Binary(v)
    }
}
impl From<String> for Value {
    fn from(v: String) -> Value {
        Value::String(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_each_type_and_rejects_bad_text() {
        assert_eq!(
            Value::parse(VarType::Real, " 0.8 ").unwrap(),
            Value::Real(0.8)
        );
        assert!(Value::parse(VarType::Real, "nan")
            .unwrap_err()
            .contains("finite"));
        assert_eq!(
            Value::parse(VarType::Integer, "3").unwrap(),
            Value::Integer(3)
        );
        assert!(Value::parse(VarType::Integer, "3.5").is_err());
        assert_eq!(
            Value::parse(VarType::Boolean, "1").unwrap(),
            Value::Boolean(true)
        );
        assert!(Value::parse(VarType::Boolean, "yes").is_err());
        assert_eq!(
            Value::parse(VarType::String, "kobe").unwrap(),
            Value::String("kobe".into())
        );
        assert_eq!(
            Value::parse(VarType::Binary, "00fF10").unwrap(),
            Value::Binary(vec![0, 255, 16])
        );
        assert!(Value::parse(VarType::Binary, "abc").is_err());
        assert!(Value::parse(VarType::Binary, "zz").is_err());
        assert_eq!(Value::Binary(vec![0, 255, 16]).to_string(), "00ff10");
    }
}
