//! FMI 3.0 modelDescription.xml: the types ([`types`]), reading and writing, the
//! instantiation token, and the variables as the suite's typed values.
//!
//! - [`ModelDescription::to_xml`] writes with quick-xml's serde serializer;
//! - [`ModelDescription::from_xml`] reads any FMI 3.0 file (fmiVersion `3.x`);
//! - [`content_token`] derives instantiationToken from the content, as
//!   [`content_guid`](crate::content_guid) does the FMI 2.0 GUID;
//! - [`ModelDescription::variables`] lists each variable's name, value reference, type,
//!   causality, variability and start value;
//! - [`c_types`] holds the C typedefs of the FMI 3.0 headers.

pub mod c_types;
mod types;

pub use types::*;

use crate::{Error, Initial, Value, VarType, Variability};

impl ModelDescription {
    /// Parse an FMI 3.0 modelDescription.xml document; the error names the version found when
    /// it is not 3.x.
    pub fn from_xml(xml: &str) -> Result<ModelDescription, Error> {
        let md: ModelDescription =
            quick_xml::de::from_str(xml).map_err(|e| Error::Read3(e.to_string()))?;
        if !md.fmi_version.starts_with("3.") {
            return Err(Error::Read3(format!(
                "fmiVersion is {:?}; this reader takes FMI 3.0 files (FMI 2.0 ones are read by \
                 model_description::ModelDescription::from_xml)",
                md.fmi_version
            )));
        }
        Ok(md)
    }

    /// Serialize to a complete XML document (declaration included, two-space indentation).
    pub fn to_xml(&self) -> Result<String, Error> {
        crate::write_document(self)
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&ModelVariable> {
        self.model_variables
            .variables
            .iter()
            .find(|v| v.attributes().name == name)
    }

    /// The variable with this value reference.
    pub fn variable_by_vr(&self, vr: u32) -> Option<&ModelVariable> {
        self.model_variables
            .variables
            .iter()
            .find(|v| v.attributes().value_reference == vr)
    }

    /// Every variable as name, value reference, type, causality, variability, initial and
    /// start, in file order.
    pub fn variables(&self) -> impl Iterator<Item = VariableInfo<'_>> {
        self.model_variables
            .variables
            .iter()
            .map(ModelVariable::info)
    }
}

/// Set `instantiation_token` from the content: a name-based UUID (RFC 4122 version 5) of the
/// XML written with an empty token, so the same description always gets the same token and
/// any change a new one.
pub fn content_token(md: &mut ModelDescription) -> Result<(), Error> {
    md.instantiation_token.clear();
    md.instantiation_token = crate::content_uuid(&md.to_xml()?);
    Ok(())
}

/// One variable as a host uses it.
#[derive(Clone, Debug, PartialEq)]
pub struct VariableInfo<'a> {
    pub name: &'a str,
    pub value_reference: u32,
    /// The element name (`Float64`, `Int32`, `Binary`, `Clock` ...).
    pub type_name: &'static str,
    /// The suite's base type; None for the FMI 3.0 types it does not move (Float32, the
    /// 8-, 16- and 64-bit and unsigned integers, Enumeration, Clock).
    pub var_type: Option<VarType>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    /// The start value parsed as `var_type`: None without a start (or of a type the suite does
    /// not move), an error naming the text when it does not parse.
    pub start: Option<Result<Value, String>>,
    pub description: Option<&'a str>,
}

impl ModelVariable {
    /// The attributes, whatever the type.
    pub fn attributes(&self) -> &Variable {
        let (_, v) = self.parts();
        v
    }

    /// The attributes, whatever the type, to edit.
    pub fn attributes_mut(&mut self) -> &mut Variable {
        use ModelVariable as M;
        match self {
            M::Float32(v)
            | M::Float64(v)
            | M::Int8(v)
            | M::UInt8(v)
            | M::Int16(v)
            | M::UInt16(v)
            | M::Int32(v)
            | M::UInt32(v)
            | M::Int64(v)
            | M::UInt64(v)
            | M::Boolean(v)
            | M::String(v)
            | M::Binary(v)
            | M::Enumeration(v)
            | M::Clock(v) => v,
        }
    }

    /// The element name (the type as the standard spells it).
    pub fn type_name(&self) -> &'static str {
        self.parts().0
    }

    fn parts(&self) -> (&'static str, &Variable) {
        use ModelVariable as M;
        match self {
            M::Float32(v) => ("Float32", v),
            M::Float64(v) => ("Float64", v),
            M::Int8(v) => ("Int8", v),
            M::UInt8(v) => ("UInt8", v),
            M::Int16(v) => ("Int16", v),
            M::UInt16(v) => ("UInt16", v),
            M::Int32(v) => ("Int32", v),
            M::UInt32(v) => ("UInt32", v),
            M::Int64(v) => ("Int64", v),
            M::UInt64(v) => ("UInt64", v),
            M::Boolean(v) => ("Boolean", v),
            M::String(v) => ("String", v),
            M::Binary(v) => ("Binary", v),
            M::Enumeration(v) => ("Enumeration", v),
            M::Clock(v) => ("Clock", v),
        }
    }

    /// The variable of base type `ty` with these attributes (the suite's mapping: Real is
    /// Float64, Integer is Int32).
    pub fn new(ty: VarType, attributes: Variable) -> ModelVariable {
        match ty {
            VarType::Real => ModelVariable::Float64(attributes),
            VarType::Integer => ModelVariable::Int32(attributes),
            VarType::Boolean => ModelVariable::Boolean(attributes),
            VarType::String => ModelVariable::String(attributes),
            VarType::Binary => ModelVariable::Binary(attributes),
        }
    }

    /// The suite's base type of this variable, None for types it does not move.
    pub fn var_type(&self) -> Option<VarType> {
        match self {
            ModelVariable::Float64(_) => Some(VarType::Real),
            ModelVariable::Int32(_) => Some(VarType::Integer),
            ModelVariable::Boolean(_) => Some(VarType::Boolean),
            ModelVariable::String(_) => Some(VarType::String),
            ModelVariable::Binary(_) => Some(VarType::Binary),
            _ => None,
        }
    }

    /// Causality with the standard's default (local).
    pub fn causality(&self) -> Causality {
        self.attributes().causality.unwrap_or_default()
    }

    /// Variability with the standard's default (continuous for Float32/Float64, discrete
    /// otherwise).
    pub fn variability(&self) -> Variability {
        self.attributes().variability.unwrap_or(match self {
            ModelVariable::Float32(_) | ModelVariable::Float64(_) => Variability::Continuous,
            _ => Variability::Discrete,
        })
    }

    /// `initial` with the standard's defaults (FMI 3.0 section 2.4.7.5); None where the
    /// attribute is not allowed (inputs, independent, clocks).
    pub fn initial(&self) -> Option<Initial> {
        if let Some(i) = self.attributes().initial {
            return Some(i);
        }
        use Causality as C;
        match (self.causality(), self.variability()) {
            (C::Input | C::Independent, _) => None,
            _ if matches!(self, ModelVariable::Clock(_)) => None,
            (_, Variability::Constant) => Some(Initial::Exact),
            (C::Parameter | C::StructuralParameter, _) => Some(Initial::Exact),
            _ => Some(Initial::Calculated),
        }
    }

    /// The start value as the file writes it: the `start` attribute, or the first `<Start>`
    /// child of a String or Binary variable.
    pub fn start_text(&self) -> Option<&str> {
        let v = self.attributes();
        v.start
            .as_deref()
            .or_else(|| v.starts.first().map(|s| s.value.as_str()))
    }

    /// The start value as a typed value (see [`VariableInfo::start`]).
    pub fn start_value(&self) -> Option<Result<Value, String>> {
        let ty = self.var_type()?;
        let text = self.start_text()?;
        Some(Value::parse(ty, text).map_err(|e| {
            format!(
                "start value of {:?} (valueReference {}): {e}",
                self.attributes().name,
                self.attributes().value_reference
            )
        }))
    }

    /// This variable as a host uses it.
    pub fn info(&self) -> VariableInfo<'_> {
        let v = self.attributes();
        VariableInfo {
            name: &v.name,
            value_reference: v.value_reference,
            type_name: self.type_name(),
            var_type: self.var_type(),
            causality: self.causality(),
            variability: self.variability(),
            initial: self.initial(),
            start: self.start_value(),
            description: v.description.as_deref(),
        }
    }
}

impl Unknown {
    /// Parsed `dependencies` (value references): None = depends on everything, Some(empty) =
    /// on nothing.
    pub fn dependency_refs(&self) -> Option<Vec<u32>> {
        self.dependencies.as_ref().map(|d| {
            d.split_whitespace()
                .filter_map(|s| s.parse().ok())
                .collect()
        })
    }
}
