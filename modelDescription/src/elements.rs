//! The element definitions FMI 2.0's and FMI 3.0's modelDescription.xml share, each written
//! once as a macro that both versions' types modules expand: the root element
//! `<fmiModelDescription>` (the same attributes and children in the same order, but for the
//! description's identifier and the attributes only one version has; the children's types are
//! the expanding module's), and an element of optional attributes only (a variable's type
//! element), each attribute `@name`, absent when `None`, and a ModelStructure entry (an
//! unknown with its dependencies, keyed by index in FMI 2.0 and by value reference in FMI 3.0).
//! Field order is the order written.

/// `<fmiModelDescription>` of the expanding module: `identifier: "@guid" guid` (FMI 2.0) or
/// `"@instantiationToken" instantiation_token` (FMI 3.0), then the optional attributes only
/// the version has, after `version`, after `generationTool` and after
/// `variableNamingConvention`. The children are the module's `CoSimulation`,
/// `ModelVariables`, `ModelStructure` and the shared `UnitDefinitions`, `LogCategories`,
/// `DefaultExperiment`.
macro_rules! model_description {
    (
        $(#[$meta:meta])*
        identifier: $id_name:literal $id:ident,
        after_version: [$($n1:literal $f1:ident: $t1:ty),* $(,)?],
        after_generation_tool: [$($n2:literal $f2:ident: $t2:ty),* $(,)?],
        after_naming_convention: [$($n3:literal $f3:ident: $t3:ty),* $(,)?] $(,)?
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        #[serde(rename = "fmiModelDescription")]
        pub struct ModelDescription {
            #[serde(rename = "@fmiVersion")]
            pub fmi_version: String,
            #[serde(rename = "@modelName")]
            pub model_name: String,
            #[serde(rename = $id_name)]
            pub $id: String,
            #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
            pub description: Option<String>,
            #[serde(rename = "@author", default, skip_serializing_if = "Option::is_none")]
            pub author: Option<String>,
            #[serde(rename = "@version", default, skip_serializing_if = "Option::is_none")]
            pub version: Option<String>,
            $(
                #[serde(rename = $n1, default, skip_serializing_if = "Option::is_none")]
                pub $f1: Option<$t1>,
            )*
            #[serde(rename = "@license", default, skip_serializing_if = "Option::is_none")]
            pub license: Option<String>,
            #[serde(rename = "@generationTool", default, skip_serializing_if = "Option::is_none")]
            pub generation_tool: Option<String>,
            $(
                #[serde(rename = $n2, default, skip_serializing_if = "Option::is_none")]
                pub $f2: Option<$t2>,
            )*
            #[serde(
                rename = "@variableNamingConvention",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            pub variable_naming_convention: Option<String>,
            $(
                #[serde(rename = $n3, default, skip_serializing_if = "Option::is_none")]
                pub $f3: Option<$t3>,
            )*
            #[serde(rename = "CoSimulation", default, skip_serializing_if = "Option::is_none")]
            pub co_simulation: Option<CoSimulation>,
            #[serde(rename = "UnitDefinitions", default, skip_serializing_if = "Option::is_none")]
            pub unit_definitions: Option<UnitDefinitions>,
            #[serde(rename = "LogCategories", default, skip_serializing_if = "Option::is_none")]
            pub log_categories: Option<LogCategories>,
            #[serde(rename = "DefaultExperiment", default, skip_serializing_if = "Option::is_none")]
            pub default_experiment: Option<DefaultExperiment>,
            #[serde(rename = "ModelVariables", default)]
            pub model_variables: ModelVariables,
            #[serde(rename = "ModelStructure", default)]
            pub model_structure: ModelStructure,
        }
    };
}
pub(crate) use model_description;

/// An element of optional attributes: `Name { "@attribute" field: Type, ... }`, each field an
/// `Option` that is left out when `None`.
macro_rules! optional_attributes {
    ($(#[$meta:meta])* $name:ident { $($attr:literal $field:ident: $ty:ty),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        pub struct $name {
            $(
                #[serde(rename = $attr, default, skip_serializing_if = "Option::is_none")]
                pub $field: Option<$ty>,
            )*
        }
    };
}
pub(crate) use optional_attributes;

/// A ModelStructure entry `Unknown` keyed by `"@index" index` (FMI 2.0) or `"@valueReference"
/// value_reference` (FMI 3.0), with `dependencies` (absent: depends on all; present and empty:
/// on none, no direct feedthrough) and `dependenciesKind`.
macro_rules! unknown {
    ($(#[$meta:meta])* $key_name:literal $key:ident) => {
        $(#[$meta])*
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        pub struct Unknown {
            #[serde(rename = $key_name)]
            pub $key: u32,
            #[serde(rename = "@dependencies", default, skip_serializing_if = "Option::is_none")]
            pub dependencies: Option<String>,
            #[serde(rename = "@dependenciesKind", default, skip_serializing_if = "Option::is_none")]
            pub dependencies_kind: Option<String>,
        }
    };
}
pub(crate) use unknown;
