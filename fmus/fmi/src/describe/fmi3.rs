//! FmuSpec -> FMI 3.0 modelDescription.xml, from the same table and rules as the FMI 2.0 one
//! ([`crate::describe`]: initial, start values, units, initial dependencies).
//!
//! What FMI 3.0 adds or spells otherwise: Real is `<Float64>`, Integer `<Int32>`, and Binary
//! variables are listed (`<Binary>`, start as hexadecimal digits in a `<Start>` child, as a
//! String's start; `mimeType`, `maxSize`); the independent variable `time` is declared (FMI
//! 3.0 requires exactly one), with the value reference after the table's ([`time_vr`]);
//! ModelStructure lists `<Output>` and `<InitialUnknown>` by value reference, each output with
//! `dependencies=""` (no direct feedthrough, as in FMI 2.0); `canGetAndSetFMUState`,
//! `canSerializeFMUState` are true, every other capability flag false (no Event Mode, no
//! intermediate update, no early return, no derivatives). The instantiationToken is a UUID
//! v5 of the content, as the FMI 2.0 GUID.

use model_description as md;
use model_description::fmi3;

use super::{
    check_spec, default_experiment, effective_initial, generation_tool, initial_dependencies,
    is_initial_unknown, log_categories, unit_definitions, written_start,
};
use crate::model::FmuSpec;
use crate::variables::{Causality, Value, Var, VarType, Variability};

/// The value reference of the independent variable `time`: one past the table's.
pub fn time_vr(spec: &FmuSpec) -> u32 {
    spec.variables.len() as u32
}

/// The FMI 3.0 variable element of `v`.
fn variable(v: &Var) -> fmi3::ModelVariable {
    let start = written_start(v);
    // numbers, Booleans: the start attribute; String and Binary: a <Start> child
    let (attribute, child) = match start {
        Some(Value::String(s)) => (None, Some(s)),
        Some(Value::Binary(b)) => (None, Some(md::to_hex(&b))),
        Some(other) => (Some(other.to_string()), None),
        None => (None, None),
    };
    let bound = |x: Option<f64>| {
        x.map(|x| match v.ty {
            VarType::Integer => (x as i32).to_string(),
            _ => x.to_string(),
        })
    };
    fmi3::ModelVariable::new(
        v.ty,
        fmi3::Variable {
            name: v.name.clone(),
            value_reference: v.vr,
            description: (!v.description.is_empty()).then(|| v.description.clone()),
            causality: Some(v.causality),
            variability: Some(v.variability),
            initial: match v.causality {
                Causality::Input | Causality::Independent => None,
                _ => effective_initial(v),
            },
            unit: v.unit.clone(),
            min: bound(v.min),
            max: bound(v.max),
            start: attribute,
            starts: child
                .map(|value| vec![fmi3::Start { value }])
                .unwrap_or_default(),
            mime_type: v.mime_type.clone(),
            max_size: v.max_size.map(|n| n as u64),
            ..Default::default()
        },
    )
}

/// The FMI 3.0 modelDescription of an FMU spec, instantiationToken included.
pub fn model_description(spec: &FmuSpec) -> Result<fmi3::ModelDescription, String> {
    check_spec(spec)?;
    let time = fmi3::ModelVariable::Float64(fmi3::Variable {
        name: "time".into(),
        value_reference: time_vr(spec),
        description: Some("simulation time".into()),
        causality: Some(fmi3::Causality::Independent),
        variability: Some(Variability::Continuous),
        unit: Some("s".into()),
        ..Default::default()
    });
    let variables = std::iter::once(time)
        .chain(spec.variables.iter().map(variable))
        .collect();
    let outputs = spec
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| fmi3::Unknown {
            value_reference: v.vr,
            dependencies: Some(String::new()),
            dependencies_kind: Some(String::new()),
        })
        .collect();
    let initial_unknowns = spec
        .variables
        .iter()
        .filter(|v| is_initial_unknown(v))
        .map(|v| fmi3::Unknown {
            value_reference: v.vr,
            dependencies: Some(
                initial_dependencies(spec, v)
                    .iter()
                    .map(u32::to_string)
                    .collect::<Vec<_>>()
                    .join(" "),
            ),
            dependencies_kind: None,
        })
        .collect();
    let mut d = fmi3::ModelDescription {
        fmi_version: "3.0".into(),
        model_name: spec.model_name.clone(),
        instantiation_token: String::new(),
        description: Some(spec.description.clone()),
        version: Some(spec.version.clone()),
        generation_tool: Some(generation_tool()),
        variable_naming_convention: Some("flat".into()),
        co_simulation: Some(fmi3::CoSimulation {
            model_identifier: spec.model_identifier.clone(),
            can_handle_variable_communication_step_size: spec.variable_step,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            ..Default::default()
        }),
        unit_definitions: unit_definitions(
            spec.variables
                .iter()
                .filter_map(|v| v.unit.as_deref())
                .chain(["s"]),
        ),
        log_categories: Some(log_categories()),
        default_experiment: Some(default_experiment(spec)),
        model_variables: fmi3::ModelVariables { variables },
        model_structure: fmi3::ModelStructure {
            outputs,
            initial_unknowns,
            ..Default::default()
        },
        ..Default::default()
    };
    fmi3::content_token(&mut d).map_err(|e| e.to_string())?;
    Ok(d)
}
