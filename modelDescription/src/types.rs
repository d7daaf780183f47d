//! FMI 2.0 modelDescription.xml as Rust types (FMI 2.0.4 standard, section 2.2). The same types
//! write the suite's files (serde + quick-xml) and read any FMU's file back (the master).
//! Attributes are `@name` fields; unknown attributes and elements are ignored on reading, so
//! files of other tools (ModelExchange, TypeDefinitions, VendorAnnotations) load too. The root
//! element and the type elements are expanded from the definitions FMI 3.0's types share
//! (`elements.rs`); [`Causality`] is the one type of both versions.

use serde::{Deserialize, Serialize};

use crate::elements::{model_description, optional_attributes, unknown};

model_description! {
    /// `<fmiModelDescription>`: the root element.
    identifier: "@guid" guid,
    after_version: [],
    after_generation_tool: [],
    after_naming_convention: ["@numberOfEventIndicators" number_of_event_indicators: u32],
}

/// `<CoSimulation>`: model identifier and capability flags (all default false / 0).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs", default)]
    pub can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    pub max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously", default)]
    pub can_run_asynchronuously: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default)]
    pub can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
}

/// `<UnitDefinitions>`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// `<Unit name="m"><BaseUnit m="1"/></Unit>`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
}

/// SI base-unit exponents and factor/offset of a unit: value_SI = factor * value + offset.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BaseUnit {
    #[serde(rename = "@kg", default, skip_serializing_if = "is_zero")]
    pub kg: i32,
    #[serde(rename = "@m", default, skip_serializing_if = "is_zero")]
    pub m: i32,
    #[serde(rename = "@s", default, skip_serializing_if = "is_zero")]
    pub s: i32,
    #[serde(rename = "@A", default, skip_serializing_if = "is_zero")]
    pub a: i32,
    #[serde(rename = "@K", default, skip_serializing_if = "is_zero")]
    pub k: i32,
    #[serde(rename = "@mol", default, skip_serializing_if = "is_zero")]
    pub mol: i32,
    #[serde(rename = "@cd", default, skip_serializing_if = "is_zero")]
    pub cd: i32,
    #[serde(rename = "@rad", default, skip_serializing_if = "is_zero")]
    pub rad: i32,
    #[serde(rename = "@factor", default, skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
    #[serde(rename = "@offset", default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

fn is_zero(x: &i32) -> bool {
    *x == 0
}

/// `<LogCategories>`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LogCategories {
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// `<Category name=".." description=".."/>`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Category {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

optional_attributes! {
    /// `<DefaultExperiment>`.
    DefaultExperiment {
        "@startTime" start_time: f64,
        "@stopTime" stop_time: f64,
        "@tolerance" tolerance: f64,
        "@stepSize" step_size: f64,
    }
}

/// `<ModelVariables>`: the variables in order; `index` in ModelStructure is 1-based into this.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// `<ScalarVariable>` with exactly one type element.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    #[serde(rename = "@causality", default)]
    pub causality: Causality,
    #[serde(
        rename = "@variability",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variability: Option<Variability>,
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<Initial>,
    #[serde(rename = "$value")]
    pub kind: VariableKind,
}

impl ScalarVariable {
    /// Variability with the standard's default (continuous for Real, discrete otherwise).
    pub fn variability(&self) -> Variability {
        self.variability.unwrap_or(match self.kind {
            VariableKind::Real(_) => Variability::Continuous,
            _ => Variability::Discrete,
        })
    }

    /// `initial` with the standard's defaults (FMI 2.0 table in section 2.2.7); None where the
    /// attribute is not allowed (inputs, independent).
    pub fn initial(&self) -> Option<Initial> {
        if self.initial.is_some() {
            return self.initial;
        }
        use Causality as C;
        match (self.causality, self.variability()) {
            (C::Input, _) | (C::Independent, _) => None,
            (_, Variability::Constant) => Some(Initial::Exact),
            (C::Parameter, _) => Some(Initial::Exact),
            _ => Some(Initial::Calculated),
        }
    }

    /// The start value as text, if any (whatever the type).
    pub fn start(&self) -> Option<String> {
        match &self.kind {
            VariableKind::Real(r) => r.start.map(|x| x.to_string()),
            VariableKind::Integer(i) => i.start.map(|x| x.to_string()),
            VariableKind::Boolean(b) => b.start.map(|x| x.to_string()),
            VariableKind::String(s) => s.start.clone(),
            VariableKind::Enumeration(e) => e.start.map(|x| x.to_string()),
        }
    }

    /// The type name (`Real`, `Integer`, `Boolean`, `String`, `Enumeration`).
    pub fn type_name(&self) -> &'static str {
        match self.kind {
            VariableKind::Real(_) => "Real",
            VariableKind::Integer(_) => "Integer",
            VariableKind::Boolean(_) => "Boolean",
            VariableKind::String(_) => "String",
            VariableKind::Enumeration(_) => "Enumeration",
        }
    }
}

/// The type element of a ScalarVariable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum VariableKind {
    Real(RealType),
    Integer(IntegerType),
    Boolean(BooleanType),
    String(StringType),
    Enumeration(EnumerationType),
}

optional_attributes! {
    /// `<Real>` attributes.
    RealType {
        "@declaredType" declared_type: String,
        "@unit" unit: String,
        "@min" min: f64,
        "@max" max: f64,
        "@start" start: f64,
    }
}

optional_attributes! {
    /// `<Integer>` attributes.
    IntegerType {
        "@declaredType" declared_type: String,
        "@min" min: i32,
        "@max" max: i32,
        "@start" start: i32,
    }
}

optional_attributes! {
    /// `<Boolean>` attributes.
    BooleanType { "@declaredType" declared_type: String, "@start" start: bool }
}

optional_attributes! {
    /// `<String>` attributes.
    StringType { "@declaredType" declared_type: String, "@start" start: String }
}

/// `<Enumeration>` attributes (read only; the suite writes none).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnumerationType {
    #[serde(rename = "@declaredType", default)]
    pub declared_type: String,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// Causality, the one definition of both versions: FMI 2.0's values and FMI 3.0's
/// `structuralParameter` (a parameter that may change the structure, e.g. an array size,
/// settable in configuration mode), which an FMI 2.0 file must not use ([`validate`] refuses
/// it as an illegal combination).
///
/// [`validate`]: crate::validate::validate
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
    StructuralParameter,
}

impl Causality {
    /// The FMI 2.0 causality with the same meaning; a structural parameter is a parameter.
    pub fn fmi2(self) -> Causality {
        match self {
            Causality::StructuralParameter => Causality::Parameter,
            c => c,
        }
    }
}

/// FMI 2.0 variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 initial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// `<ModelStructure>`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelStructure {
    #[serde(rename = "Outputs", default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Unknowns>,
    #[serde(
        rename = "Derivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivatives: Option<Unknowns>,
    #[serde(
        rename = "InitialUnknowns",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub initial_unknowns: Option<Unknowns>,
}

/// A list of `<Unknown>` elements.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Unknowns {
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

unknown! {
    /// `<Unknown index=".." dependencies=".."/>`; `dependencies` absent means "depends on all",
    /// present and empty means "depends on none" (no direct feedthrough).
    "@index" index
}
