//! FmuSpec -> modelDescription.xml of both versions, from the same table and the same rules:
//! here the rules they share (which variables are listed, `initial`, start values, units, log
//! categories, the default experiment, initial dependencies, the table's consistency);
//! [`fmi2`] and [`fmi3`] spell them in each version's XML; [`crate::described`] holds both.
//!
//! Rules applied (FMI 2.0 section 2.2.7/2.2.8, FMI 3.0 section 2.4): `initial` is written
//! explicitly except for inputs; start values only where initial is exact/approx and for
//! inputs; every output appears once in the ModelStructure's outputs with `dependencies=""`
//! (the layer recomputes outputs only in initialization and DoStep, so no output changes when
//! an input is set: no direct feedthrough); the initial unknowns are the outputs with initial
//! approx/calculated and the calculated parameters, each depending on every parameter and on
//! the inputs its variable declares (`Var::initially_from`: the inputs initialization reads
//! for it). Units come from a table of SI exponents; the identifiers (GUID,
//! instantiationToken) from the content.

pub mod fmi2;
pub mod fmi3;

use std::collections::BTreeSet;

use model_description as md;

pub use fmi2::model_description;

use crate::model::FmuSpec;
use crate::variables::{Causality, Initial, Value, Var, Variability};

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
        "rad/s2" => (0, 0, -2, 1, None),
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
