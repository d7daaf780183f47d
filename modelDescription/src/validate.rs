//! Checks of a modelDescription against the FMI 2.0 rules (the ones `fmpy validate` applies,
//! section 2.2.7 of the standard, plus co-simulation ones). Each problem is a sentence.

use std::collections::{HashMap, HashSet};

use crate::{Causality, Initial, ModelDescription, Variability, VariableKind};

/// Legal (causality, variability, initial) combinations of FMI 2.0 table 2.2.7
/// (`None` = the attribute must be absent).
fn legal(c: Causality, v: Variability, i: Option<Initial>) -> bool {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    match (c, v) {
        (C::Parameter, V::Fixed | V::Tunable) => i == Some(I::Exact),
        (C::CalculatedParameter, V::Fixed | V::Tunable) => {
            matches!(i, Some(I::Calculated | I::Approx))
        }
        (C::Input, V::Discrete | V::Continuous) => i.is_none(),
        (C::Output, V::Constant) => i == Some(I::Exact),
        (C::Output, V::Discrete | V::Continuous) => i.is_some(),
        (C::Local, V::Constant) => i == Some(I::Exact),
        (C::Local, V::Fixed | V::Tunable) => matches!(i, Some(I::Calculated | I::Approx)),
        (C::Local, V::Discrete | V::Continuous) => i.is_some(),
        (C::Independent, V::Continuous) => i.is_none(),
        _ => false,
    }
}

/// All problems found; an empty list means the description is valid.
pub fn validate(md: &ModelDescription) -> Vec<String> {
    let mut problems = Vec::new();
    let vars = &md.model_variables.variables;
    if md.fmi_version != "2.0" {
        problems.push(format!(
            "fmiVersion must be \"2.0\", not {:?}",
            md.fmi_version
        ));
    }
    if md.guid.is_empty() {
        problems.push("the guid attribute is empty".into());
    }
    if md.co_simulation.is_none() {
        problems.push("there is no <CoSimulation> element".into());
    }
    let units: HashSet<&str> = md
        .unit_definitions
        .iter()
        .flat_map(|u| u.units.iter().map(|u| u.name.as_str()))
        .collect();
    let mut names = HashSet::new();
    let mut refs: HashMap<(&str, u32), &str> = HashMap::new();
    for v in vars {
        if !names.insert(v.name.as_str()) {
            problems.push(format!("variable name {:?} is not unique", v.name));
        }
        if v.name.is_empty() || v.name.chars().any(|c| c.is_control()) {
            problems.push(format!(
                "variable name {:?} is empty or has control characters",
                v.name
            ));
        }
        if let Some(other) = refs.insert((v.type_name(), v.value_reference), &v.name) {
            problems.push(format!(
                "variables {other:?} and {:?} share the {} value reference {}",
                v.name,
                v.type_name(),
                v.value_reference
            ));
        }
        let variability = v.variability();
        if !matches!(v.kind, VariableKind::Real(_)) && variability == Variability::Continuous {
            problems.push(format!("{:?} is not Real and cannot be continuous", v.name));
        }
        let initial = v.initial();
        if !legal(v.causality, variability, initial) {
            problems.push(format!(
                "{:?}: causality {:?}, variability {:?} and initial {:?} is not a legal combination",
                v.name, v.causality, variability, initial
            ));
        }
        let has_start = v.start().is_some();
        let needs_start = matches!(initial, Some(Initial::Exact | Initial::Approx))
            || v.causality == Causality::Input;
        if needs_start && !has_start {
            problems.push(format!("{:?} needs a start value", v.name));
        }
        if initial == Some(Initial::Calculated) && has_start {
            problems.push(format!(
                "{:?} has initial=\"calculated\" and must not have a start value",
                v.name
            ));
        }
        if let VariableKind::Real(r) = &v.kind {
            if let Some(u) = &r.unit {
                if !units.contains(u.as_str()) {
                    problems.push(format!(
                        "unit {u:?} of {:?} is not in UnitDefinitions",
                        v.name
                    ));
                }
            }
            if let (Some(lo), Some(hi)) = (r.min, r.max) {
                if lo > hi {
                    problems.push(format!("{:?}: min {lo} > max {hi}", v.name));
                }
            }
        }
    }
    let index_of = |i: u32| vars.get((i as usize).wrapping_sub(1));
    let listed = |u: &Option<crate::Unknowns>| -> Vec<u32> {
        u.iter()
            .flat_map(|u| u.unknowns.iter().map(|x| x.index))
            .collect()
    };
    let outputs: Vec<u32> = listed(&md.model_structure.outputs);
    for i in outputs
        .iter()
        .chain(listed(&md.model_structure.initial_unknowns).iter())
    {
        if index_of(*i).is_none() {
            problems.push(format!(
                "ModelStructure refers to index {i}, which is not a variable"
            ));
        }
    }
    let expected_outputs: HashSet<u32> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i as u32 + 1)
        .collect();
    if outputs.iter().copied().collect::<HashSet<_>>() != expected_outputs
        || outputs.len() != expected_outputs.len()
    {
        problems.push("ModelStructure/Outputs must list each output variable exactly once".into());
    }
    let expected_initial: HashSet<u32> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(v.initial(), Some(Initial::Approx | Initial::Calculated)))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, _)| i as u32 + 1)
        .collect();
    let initial: HashSet<u32> = listed(&md.model_structure.initial_unknowns)
        .into_iter()
        .collect();
    if initial != expected_initial {
        problems.push(
            "ModelStructure/InitialUnknowns must list exactly the outputs with initial approx or \
             calculated and the calculated parameters"
                .into(),
        );
    }
    problems
}
