//! FmuSpec -> FMI 2.0 modelDescription.xml (FMI 2.0 section 2.2), with the rules both versions
//! share ([`crate::describe`]): a `<ScalarVariable>` per variable FMI 2.0 has a type for (a
//! Binary variable is left out, and fmi2Get/Set refuse its value reference), ModelStructure by
//! 1-based index into that list, the capability flags of the layer (FMU state get/set and
//! serialization, nothing else), and the GUID from the content.

use model_description as md;

use super::{
    check_spec, default_experiment, effective_initial, generation_tool, initial_dependencies,
    is_initial_unknown, log_categories, unit_definitions, written_start,
};
use crate::model::FmuSpec;
use crate::variables::{Causality, Value, Var, VarType};

/// The FMI 2.0 variable of `v`; None for a Binary variable, which FMI 2.0 has no type for (an
/// FMI 2.0 description leaves it out, and fmi2Get/Set refuse its value reference).
fn scalar(v: &Var) -> Option<md::ScalarVariable> {
    let initial = effective_initial(v);
    let start = written_start(v);
    let kind = match v.ty {
        VarType::Real => md::VariableKind::Real(md::RealType {
            unit: v.unit.clone(),
            min: v.min,
            max: v.max,
            start: start.map(|s| match s {
                Value::Real(x) => x,
                _ => f64::NAN,
            }),
            ..Default::default()
        }),
        VarType::Integer => md::VariableKind::Integer(md::IntegerType {
            min: v.min.map(|x| x as i32),
            max: v.max.map(|x| x as i32),
            start: start.map(|s| match s {
                Value::Integer(x) => x,
                _ => 0,
            }),
            ..Default::default()
        }),
        VarType::Boolean => md::VariableKind::Boolean(md::BooleanType {
            start: start.map(|s| matches!(s, Value::Boolean(true))),
            ..Default::default()
        }),
        VarType::String => md::VariableKind::String(md::StringType {
            start: start.map(|s| match s {
                Value::String(x) => x,
                _ => String::new(),
            }),
            ..Default::default()
        }),
        VarType::Binary => return None,
    };
    Some(md::ScalarVariable {
        name: v.name.clone(),
        value_reference: v.vr,
        description: (!v.description.is_empty()).then(|| v.description.clone()),
        causality: v.causality,
        variability: Some(v.variability),
        initial: match v.causality {
            Causality::Input | Causality::Independent => None,
            _ => initial,
        },
        kind,
    })
}

/// The modelDescription of an FMU spec, GUID included.
pub fn model_description(spec: &FmuSpec) -> Result<md::ModelDescription, String> {
    check_spec(spec)?;
    // the variables FMI 2.0 has a type for, in table order (ModelStructure indexes these)
    let listed: Vec<&Var> = spec
        .variables
        .iter()
        .filter(|v| v.ty != VarType::Binary)
        .collect();
    let variables: Vec<md::ScalarVariable> = listed.iter().filter_map(|v| scalar(v)).collect();
    let unknown = |i: usize| md::Unknown {
        index: i as u32 + 1,
        dependencies: Some(String::new()),
        dependencies_kind: Some(String::new()),
    };
    let outputs: Vec<md::Unknown> = listed
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| unknown(i))
        .collect();
    // 1-based indices into the listed variables; the table is in value-reference order, so the
    // ascending references of `initial_dependencies` give ascending indices (a Binary
    // parameter has none and is left out)
    let index_of = |vr: u32| listed.iter().position(|w| w.vr == vr).map(|i| i as u32 + 1);
    let initial_unknowns: Vec<md::Unknown> = listed
        .iter()
        .enumerate()
        .filter(|(_, v)| is_initial_unknown(v))
        .map(|(i, v)| {
            let deps: Vec<u32> = initial_dependencies(spec, v)
                .into_iter()
                .filter_map(index_of)
                .collect();
            md::Unknown {
                index: i as u32 + 1,
                dependencies: Some(
                    deps.iter()
                        .map(u32::to_string)
                        .collect::<Vec<_>>()
                        .join(" "),
                ),
                dependencies_kind: None,
            }
        })
        .collect();
    let mut d = md::ModelDescription {
        fmi_version: "2.0".into(),
        model_name: spec.model_name.clone(),
        guid: String::new(),
        description: Some(spec.description.clone()),
        version: Some(spec.version.clone()),
        generation_tool: Some(generation_tool()),
        variable_naming_convention: Some("flat".into()),
        number_of_event_indicators: Some(0),
        co_simulation: Some(md::CoSimulation {
            model_identifier: spec.model_identifier.clone(),
            can_handle_variable_communication_step_size: spec.variable_step,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            ..Default::default()
        }),
        unit_definitions: unit_definitions(listed.iter().filter_map(|v| v.unit.as_deref())),
        log_categories: Some(log_categories()),
        default_experiment: Some(default_experiment(spec)),
        model_variables: md::ModelVariables { variables },
        model_structure: md::ModelStructure {
            outputs: (!outputs.is_empty()).then_some(md::Unknowns { unknowns: outputs }),
            derivatives: None,
            initial_unknowns: (!initial_unknowns.is_empty()).then_some(md::Unknowns {
                unknowns: initial_unknowns,
            }),
        },
        ..Default::default()
    };
    md::content_guid(&mut d).map_err(|e| e.to_string())?;
    Ok(d)
}
