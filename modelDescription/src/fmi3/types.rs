//! FMI 3.0 modelDescription.xml as Rust types (FMI 3.0 standard, section 2.4). The same types
//! write the suite's files (serde + quick-xml) and read any FMI 3.0 FMU's file back.
//! Attributes are `@name` fields; unknown attributes and elements (ModelExchange,
//! ScheduledExecution, TypeDefinitions, Annotations, Alias, DisplayUnit ...) are ignored on
//! reading, so files of other tools load too. Units, log categories, the default experiment
//! and [`Causality`] are the same as in FMI 2.0 and are those types; the root element is
//! generated from the definition both versions share (`elements.rs`).
//!
//! What differs from FMI 2.0: variables are elements named by their type (`<Float64>`,
//! `<Int32>`, `<Binary>` ...) with the value reference unique over all types; String and
//! Binary start values are `<Start value=".."/>` child elements (Binary as hexadecimal
//! digits); ModelStructure lists `<Output>`, `<ContinuousStateDerivative>` and
//! `<InitialUnknown>` by value reference, and `dependencies` are value references too.

use serde::{Deserialize, Serialize};

use crate::elements::{model_description, optional_attributes, unknown};
pub use crate::Causality;
use crate::{DefaultExperiment, Initial, LogCategories, UnitDefinitions, Variability};

model_description! {
    /// `<fmiModelDescription>`: the root element.
    identifier: "@instantiationToken" instantiation_token,
    after_version: ["@copyright" copyright: String],
    after_generation_tool: ["@generationDateAndTime" generation_date_and_time: String],
    after_naming_convention: [],
}

/// `<CoSimulation>`: model identifier and capability flags (the standard's defaults: false,
/// 0, absent).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canGetAndSetFMUState", default)]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUState", default)]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivatives", default)]
    pub provides_directional_derivatives: bool,
    #[serde(rename = "@providesAdjointDerivatives", default)]
    pub provides_adjoint_derivatives: bool,
    #[serde(rename = "@providesPerElementDependencies", default)]
    pub provides_per_element_dependencies: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(
        rename = "@fixedInternalStepSize",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub fixed_internal_step_size: Option<f64>,
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    pub max_output_derivative_order: u32,
    #[serde(rename = "@recommendedIntermediateInputSmoothness", default)]
    pub recommended_intermediate_input_smoothness: i32,
    #[serde(rename = "@providesIntermediateUpdate", default)]
    pub provides_intermediate_update: bool,
    #[serde(rename = "@mightReturnEarlyFromDoStep", default)]
    pub might_return_early_from_do_step: bool,
    #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate", default)]
    pub can_return_early_after_intermediate_update: bool,
    #[serde(rename = "@hasEventMode", default)]
    pub has_event_mode: bool,
    #[serde(rename = "@providesEvaluateDiscreteStates", default)]
    pub provides_evaluate_discrete_states: bool,
}

/// `<ModelVariables>`: the variables in file order, each an element named by its type.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "$value", default)]
    pub variables: Vec<ModelVariable>,
}

/// One variable element; the tag is the type. The suite writes Float64, Int32, Boolean,
/// String and Binary; the others are read so that any FMU's file loads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ModelVariable {
    Float32(Variable),
    Float64(Variable),
    Int8(Variable),
    UInt8(Variable),
    Int16(Variable),
    UInt16(Variable),
    Int32(Variable),
    UInt32(Variable),
    Int64(Variable),
    UInt64(Variable),
    Boolean(Variable),
    String(Variable),
    Binary(Variable),
    Enumeration(Variable),
    Clock(Variable),
}

/// The attributes and children of a variable element, whatever its type (an attribute a
/// type does not have stays `None`). Numbers other than the value reference are kept as text,
/// as the file writes them: a Float32, Int64 or UInt64 range, or an array's start list, reads
/// without loss.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Variable {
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
    #[serde(
        rename = "@causality",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub causality: Option<Causality>,
    #[serde(
        rename = "@variability",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variability: Option<Variability>,
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<Initial>,
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    #[serde(
        rename = "@displayUnit",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub display_unit: Option<String>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<String>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<String>,
    #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none")]
    pub nominal: Option<String>,
    /// The start of a numeric, Boolean or Enumeration variable (String and Binary use
    /// [`Variable::starts`]).
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
    /// The value reference of the variable this one is the derivative of.
    #[serde(
        rename = "@derivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivative: Option<u32>,
    /// Binary: the MIME type of the bytes (default `application/octet-stream`).
    #[serde(rename = "@mimeType", default, skip_serializing_if = "Option::is_none")]
    pub mime_type: Option<String>,
    /// Binary: the largest number of bytes a value has.
    #[serde(rename = "@maxSize", default, skip_serializing_if = "Option::is_none")]
    pub max_size: Option<u64>,
    /// Clock: how its interval is known (required on a Clock, absent elsewhere).
    #[serde(
        rename = "@intervalVariability",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub interval_variability: Option<String>,
    /// Array dimensions (the suite writes scalars only).
    #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
    pub dimensions: Vec<Dimension>,
    /// String and Binary start values, one element per array element.
    #[serde(rename = "Start", default, skip_serializing_if = "Vec::is_empty")]
    pub starts: Vec<Start>,
}

/// `<Start value=".."/>` of a String (the text) or Binary (hexadecimal digits) variable.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Start {
    #[serde(rename = "@value", default)]
    pub value: String,
}

optional_attributes! {
    /// `<Dimension start=".." valueReference=".."/>` of an array variable.
    Dimension { "@start" start: u64, "@valueReference" value_reference: u32 }
}

/// `<ModelStructure>`: the unknowns by value reference, in the schema's order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelStructure {
    #[serde(rename = "Output", default)]
    pub outputs: Vec<Unknown>,
    #[serde(rename = "ContinuousStateDerivative", default)]
    pub continuous_state_derivatives: Vec<Unknown>,
    #[serde(rename = "ClockedState", default)]
    pub clocked_states: Vec<Unknown>,
    #[serde(rename = "InitialUnknown", default)]
    pub initial_unknowns: Vec<Unknown>,
    #[serde(rename = "EventIndicator", default)]
    pub event_indicators: Vec<Unknown>,
}

unknown! {
    /// `<Output valueReference=".." dependencies=".."/>` and its siblings; `dependencies` absent
    /// means "depends on all", present and empty "depends on none" (no direct feedthrough).
    "@valueReference" value_reference
}
