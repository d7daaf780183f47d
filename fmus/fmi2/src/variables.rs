//! The variable table an FMU declares once: names, value references, causality, variability,
//! initial, start, unit and description. It is what the layer serves through fmi2Get/Set and
//! what generates modelDescription.xml, so nothing is written twice.
//!
//! Value references are dense and unique across all types: variable `vr` is stored at index
//! `vr` of [`Values`](crate::Values). The layer checks this when it builds the table.

use serde::{Deserialize, Serialize};

/// FMI 2.0 base type of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

/// FMI 2.0 causality (section 2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// FMI 2.0 variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial` attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// A value of one of the four FMI 2.0 base types.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    /// The base type of this value.
    pub fn var_type(&self) -> VarType {
        match self {
            Value::Real(_) => VarType::Real,
            Value::Integer(_) => VarType::Integer,
            Value::Boolean(_) => VarType::Boolean,
            Value::String(_) => VarType::String,
        }
    }

    /// The zero of a base type (used for outputs, which carry no start value).
    pub fn zero(ty: VarType) -> Value {
        match ty {
            VarType::Real => Value::Real(0.0),
            VarType::Integer => Value::Integer(0),
            VarType::Boolean => Value::Boolean(false),
            VarType::String => Value::String(String::new()),
        }
    }
}

/// One scalar variable of an FMU, built with the constructors and chained setters:
/// `Var::real(3, "scale").parameter().start(0.8).unit("1").doc("ground motion scale")`.
#[derive(Clone, Debug)]
pub struct Var {
    pub vr: u32,
    pub name: String,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` lets the standard's default apply for this causality/variability.
    pub initial: Option<Initial>,
    /// Start value; required for inputs and parameters, forbidden for calculated outputs.
    pub start: Option<Value>,
    pub unit: Option<String>,
    pub description: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Outputs: the inputs whose values at initialization the initial value is computed from
    /// (ModelStructure/InitialUnknowns lists these and every parameter).
    pub init_inputs: Vec<u32>,
}

impl Var {
    fn new(vr: u32, name: &str, ty: VarType) -> Var {
        Var {
            vr,
            name: name.to_string(),
            ty,
            causality: Causality::Local,
            variability: if ty == VarType::Real {
                Variability::Continuous
            } else {
                Variability::Discrete
            },
            initial: None,
            start: None,
            unit: None,
            description: String::new(),
            min: None,
            max: None,
            init_inputs: Vec::new(),
        }
    }
    /// A Real variable (continuous, local until a causality is chosen).
    pub fn real(vr: u32, name: &str) -> Var {
        Var::new(vr, name, VarType::Real)
    }
    /// An Integer variable.
    pub fn integer(vr: u32, name: &str) -> Var {
        Var::new(vr, name, VarType::Integer)
    }
    /// A Boolean variable.
    pub fn boolean(vr: u32, name: &str) -> Var {
        Var::new(vr, name, VarType::Boolean)
    }
    /// A String variable.
    pub fn string(vr: u32, name: &str) -> Var {
        Var::new(vr, name, VarType::String)
    }
    /// Causality parameter, variability fixed (set before initialization ends).
    pub fn parameter(mut self) -> Var {
        self.causality = Causality::Parameter;
        self.variability = Variability::Fixed;
        self
    }
    /// Variability tunable: a parameter that may also be set between steps.
    pub fn tunable(mut self) -> Var {
        self.variability = Variability::Tunable;
        self
    }
    /// Causality input (a start value is required: [`Var::start`]).
    pub fn input(mut self) -> Var {
        self.causality = Causality::Input;
        self
    }
    /// Causality output, computed by the model.
    pub fn output(mut self) -> Var {
        self.causality = Causality::Output;
        self
    }
    /// Variability discrete (for Real outputs that change only at communication points).
    pub fn discrete(mut self) -> Var {
        self.variability = Variability::Discrete;
        self
    }
    /// Start value; its type must match the variable's.
    pub fn start(mut self, v: impl Into<Value>) -> Var {
        self.start = Some(v.into());
        self
    }
    /// Unit name (for example `m`, `rad`, `N`, `N.m`, `mm`, `V`, `m/s2`).
    pub fn unit(mut self, u: &str) -> Var {
        self.unit = Some(u.to_string());
        self
    }
    /// Human-readable description.
    pub fn doc(mut self, d: &str) -> Var {
        self.description = d.to_string();
        self
    }
    /// Explicit `initial` attribute.
    pub fn initial(mut self, i: Initial) -> Var {
        self.initial = Some(i);
        self
    }
    /// Lower bound (Real/Integer), written to modelDescription.xml and checked on set.
    pub fn min(mut self, v: f64) -> Var {
        self.min = Some(v);
        self
    }
    /// Upper bound (Real/Integer), written to modelDescription.xml and checked on set.
    pub fn max(mut self, v: f64) -> Var {
        self.max = Some(v);
        self
    }
    /// An output's initial value is computed from these inputs (value references), besides the
    /// parameters ([`Var::init_inputs`]).
    pub fn initially_from(mut self, inputs: &[u32]) -> Var {
        self.init_inputs = inputs.to_vec();
        self
    }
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
impl From<String> for Value {
    fn from(v: String) -> Value {
        Value::String(v)
    }
}
