//! FmuSpec -> modelDescription.xml: the one place the variable table becomes the FMI 2.0 XML,
//! and the rules both versions' descriptions share (the FMI 3.0 one, from the same table and
//! the same helpers below, is [`crate::fmi3::describe`]; [`crate::described`] holds both).
//!
//! Rules applied (FMI 2.0 section 2.2.7/2.2.8): `initial` is written explicitly except for
//! inputs; start values only where initial is exact/approx and for inputs; every output appears
//! once in ModelStructure/Outputs with `dependencies=""` (the layer recomputes outputs only in
//! initialization and fmi2DoStep, so no output changes when an input is set: no direct
//! feedthrough); InitialUnknowns holds the outputs with initial approx/calculated and the
//! calculated parameters, each depending on every parameter and on the inputs its variable
//! declares (`Var::initially_from`: the inputs initialization reads for it). Units come from a table of SI exponents; the GUID from the content.

use std::collections::BTreeSet;

use model_description as md;

use crate::model::FmuSpec;
use crate::variables::{Causality, Initial, Value, Var, VarType, Variability};

/// SI base-unit exponents (kg, m, s, rad) and factor of the units the suite uses.
fn base_unit(name: &str) -> Option<md::BaseUnit> {
    let (kg, m, s, rad, factor) = match name {
        "m" => (0, 1, 0, 0, None),
        "mm" => (0, 1, 0, 0, Some(1e-3)),
        "s" => (0, 0, 1, 0, None),
        "Hz" => (0, 0, -1, 0, None),
        "rad" => (0, 0, 0, 1, None),
        "kg" => (1, 0, 0, 0, None),
        "N" => (1, 1, -2, 0, None),
        "N.m" => (1, 2, -2, 0, None),
        "m/s" => (0, 1, -1, 0, None),
        "m/s2" => (0, 1, -2, 0, None),
        "rad/s" => (0, 0, -1, 1, None),
        "1/s" => (0, 0, -1, 0, None),
        "mm2" => (0, 2, 0, 0, Some(1e-6)),
        "mm/s" => (0, 1, -1, 0, Some(1e-3)),
        "kg/m3" => (1, -3, 0, 0, None),
        "N/m" => (1, 0, -2, 0, None),
        "V" => {
            return Some(md::BaseUnit {
                kg: 1,
                m: 2,
                s: -3,
                a: -1,
                ..Default::default()
            })
        }
        "1" | "px" => (0, 0, 0, 0, None),
        _ => return None,
    };
    Some(md::BaseUnit {
        kg,
        m,
        s,
        rad,
        factor,
        ..Default::default()
    })
}

/// The `initial` the layer uses for a variable: explicit, else the standard's default.
pub fn effective_initial(v: &Var) -> Option<Initial> {
    if let Some(i) = v.initial {
        return Some(i);
    }
    match (v.causality, v.variability) {
        (Causality::Input, _) | (Causality::Independent, _) => None,
        (_, Variability::Constant) | (Causality::Parameter, _) => Some(Initial::Exact),
        _ => Some(Initial::Calculated),
    }
}

/// The start value a description writes for `v`: where initial is exact or approx and for
/// inputs (the zero of the type where the table gives none), else none.
pub fn written_start(v: &Var) -> Option<Value> {
    let with_start = matches!(effective_initial(v), Some(Initial::Exact | Initial::Approx))
        || v.causality == Causality::Input;
    with_start.then(|| v.start.clone().unwrap_or_else(|| Value::zero(v.ty)))
}

/// Whether `v` is an initial unknown: an output with initial approx or calculated, or a
/// calculated parameter.
pub fn is_initial_unknown(v: &Var) -> bool {
    (v.causality == Causality::Output
        && matches!(
            effective_initial(v),
            Some(Initial::Approx | Initial::Calculated)
        ))
        || v.causality == Causality::CalculatedParameter
}

/// The value references an initial unknown depends on, ascending: every parameter and the
/// inputs its variable declares (`Var::initially_from`).
pub fn initial_dependencies(spec: &FmuSpec, v: &Var) -> Vec<u32> {
    let mut deps: Vec<u32> = spec
        .variables
        .iter()
        .filter(|w| w.causality == Causality::Parameter)
        .map(|w| w.vr)
        .chain(v.init_inputs.iter().copied())
        .collect();
    deps.sort_unstable();
    deps.dedup();
    deps
}

/// `<UnitDefinitions>` of the units named, in name order, None if there are none.
pub fn unit_definitions<'a>(names: impl Iterator<Item = &'a str>) -> Option<md::UnitDefinitions> {
    let units: BTreeSet<String> = names.map(str::to_string).collect();
    (!units.is_empty()).then(|| md::UnitDefinitions {
        units: units
            .iter()
            .map(|u| md::Unit {
                name: u.clone(),
                base_unit: base_unit(u),
            })
            .collect(),
    })
}

/// `<LogCategories>`: the layer's categories.
pub fn log_categories() -> md::LogCategories {
    md::LogCategories {
        categories: crate::logger::CATEGORIES
            .iter()
            .map(|(n, d)| md::Category {
                name: n.to_string(),
                description: Some(d.to_string()),
            })
            .collect(),
    }
}

/// `<DefaultExperiment>` of a spec.
pub fn default_experiment(spec: &FmuSpec) -> md::DefaultExperiment {
    md::DefaultExperiment {
        start_time: Some(spec.default_start),
        stop_time: Some(spec.default_stop),
        tolerance: None,
        step_size: Some(spec.default_step),
    }
}

/// The generationTool attribute.
pub fn generation_tool() -> String {
    format!("marths {}", env!("CARGO_PKG_VERSION"))
}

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

/// Check the table: dense unique value references, start types that match, unique names.
pub fn check_spec(spec: &FmuSpec) -> Result<(), String> {
    let mut seen = vec![false; spec.variables.len()];
    let mut names = BTreeSet::new();
    for v in &spec.variables {
        let i = v.vr as usize;
        if i >= seen.len() || seen[i] {
            return Err(format!(
                "{}: value reference {} of {:?} is not unique in 0..{}",
                spec.model_identifier,
                v.vr,
                v.name,
                seen.len()
            ));
        }
        seen[i] = true;
        if !names.insert(v.name.as_str()) {
            return Err(format!(
                "{}: variable name {:?} twice",
                spec.model_identifier, v.name
            ));
        }
        for &i in &v.init_inputs {
            let is_input = spec
                .variables
                .iter()
                .any(|w| w.vr == i && w.causality == Causality::Input);
            if v.causality != Causality::Output || !is_input {
                return Err(format!(
                    "{}: {:?} is initially computed from value reference {i}, which must be an \
                     input (and {:?} an output)",
                    spec.model_identifier, v.name, v.name
                ));
            }
        }
        if let Some(s) = &v.start {
            if s.var_type() != v.ty {
                return Err(format!(
                    "{}: start of {:?} is not {:?}",
                    spec.model_identifier, v.name, v.ty
                ));
            }
        }
        if let Some(u) = &v.unit {
            if base_unit(u).is_none() {
                return Err(format!(
                    "{}: unit {u:?} of {:?} is not in the unit table",
                    spec.model_identifier, v.name
                ));
            }
        }
    }
    Ok(())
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
