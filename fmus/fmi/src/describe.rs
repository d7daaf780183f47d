//! FmuSpec -> modelDescription.xml: the one place the variable table becomes the FMI 2.0 XML
//! (the FMI 3.0 one, from the same table and the same helpers below, is
//! [`crate::fmi3::describe`]), and [`Described`], everything the layer derives from a table.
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

/// When a variable may be set (FMI 2.0 section 4.2.4's rules as `Instance::set` applies them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Settable {
    /// Inputs and tunable parameters: in every state that allows fmi2Set*.
    Always,
    /// Fixed parameters: before fmi2ExitInitializationMode only.
    BeforeInit,
    /// Outputs, locals, calculated parameters.
    Never,
}

/// What the per-call get/set checks need of one variable, packed in one small record (the
/// full [`Var`](crate::Var) is read only to word an error).
#[derive(Clone, Copy, Debug)]
pub struct Access {
    pub ty: VarType,
    pub settable: Settable,
    /// The declared range (infinite where none is declared).
    pub min: f64,
    pub max: f64,
}

impl Access {
    fn of(v: &Var) -> Access {
        Access {
            ty: v.ty,
            settable: match (v.causality, v.variability) {
                (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => {
                    Settable::Always
                }
                (Causality::Parameter, _) => Settable::BeforeInit,
                _ => Settable::Never,
            },
            min: v.min.unwrap_or(f64::NEG_INFINITY),
            max: v.max.unwrap_or(f64::INFINITY),
        }
    }
}

/// Check every [`Var::number_of`] pair (an Integer parameter naming a String parameter), give
/// each number the start that names its String's start, and return the partner of each value
/// reference.
fn number_the_strings(spec: &mut FmuSpec) -> Result<Vec<Option<u32>>, String> {
    let n = spec.variables.len();
    let mut partner = vec![None; n];
    let pairs: Vec<(usize, u32, Vec<String>)> = spec
        .variables
        .iter()
        .enumerate()
        .filter_map(|(i, v)| v.number_of.clone().map(|(s, names)| (i, s, names)))
        .collect();
    for (i, s, names) in pairs {
        let v = &spec.variables[i];
        let Some(sv) = spec.variables.iter().find(|w| w.vr == s) else {
            return Err(format!(
                "{}: numbers value reference {s}, which is no variable",
                v.name
            ));
        };
        if v.ty != VarType::Integer
            || v.causality != Causality::Parameter
            || sv.ty != VarType::String
            || sv.causality != Causality::Parameter
        {
            return Err(format!(
                "{}: number_of needs an Integer parameter naming a String parameter ({} is not)",
                v.name, sv.name
            ));
        }
        let start = match &sv.start {
            Some(Value::String(x)) => names.iter().position(|n| n == x).map_or(0, |k| k + 1),
            _ => 0,
        };
        let (vr, svr) = (v.vr as usize, sv.vr as usize);
        if vr >= n || svr >= n || partner[vr].is_some() || partner[svr].is_some() {
            return Err(format!("{}: a String has one number at most", v.name));
        }
        partner[vr] = Some(sv.vr);
        partner[svr] = Some(v.vr);
        spec.variables[i].start = Some(Value::Integer(start as i32));
    }
    Ok(partner)
}

/// A spec with everything the layer derives from it, built once per FMU type.
pub struct Described {
    pub spec: FmuSpec,
    pub xml: String,
    pub guid: String,
    /// NUL-terminated modelDescription.xml, served by `marthsModelDescription()`.
    pub xml_c: std::ffi::CString,
    /// The FMI 3.0 modelDescription.xml and its instantiationToken.
    pub xml3: String,
    pub token: String,
    /// NUL-terminated FMI 3.0 modelDescription.xml, served by `marthsModelDescription3()`.
    pub xml3_c: std::ffi::CString,
    /// Position in `spec.variables` of each value reference.
    by_vr: Vec<usize>,
    /// The access record of each value reference.
    access: Vec<Access>,
    /// The partner of each value reference that is half of a String parameter and its number
    /// ([`Var::number_of`]).
    partner: Vec<Option<u32>>,
}

impl Described {
    /// Describe a spec; an inconsistent table is a programming error caught by each FMU's tests.
    pub fn new(mut spec: FmuSpec) -> Result<Described, String> {
        let partner = number_the_strings(&mut spec)?;
        let d = model_description(&spec)?;
        let xml = d.to_xml().map_err(|e| e.to_string())?;
        let xml_c = std::ffi::CString::new(xml.clone()).map_err(|e| e.to_string())?;
        let d3 = crate::fmi3::describe::model_description(&spec)?;
        let xml3 = d3.to_xml().map_err(|e| e.to_string())?;
        let xml3_c = std::ffi::CString::new(xml3.clone()).map_err(|e| e.to_string())?;
        let mut by_vr = vec![0; spec.variables.len()];
        for (i, v) in spec.variables.iter().enumerate() {
            by_vr[v.vr as usize] = i;
        }
        let access = by_vr
            .iter()
            .map(|&i| Access::of(&spec.variables[i]))
            .collect();
        Ok(Described {
            spec,
            guid: d.guid,
            xml,
            xml_c,
            token: d3.instantiation_token,
            xml3,
            xml3_c,
            by_vr,
            access,
            partner,
        })
    }

    /// The other half of a String parameter and its number ([`Var::number_of`]), if `vr` is one.
    #[inline]
    pub fn partner(&self, vr: u32) -> Option<u32> {
        self.partner.get(vr as usize).copied().flatten()
    }

    /// The value of `partner(vr)` that goes with `value` of `vr`: the String of a number, the
    /// number of a String (0 for none of the names); None if `vr` has no partner.
    pub fn partner_value(&self, vr: u32, value: &Value) -> Option<(u32, Value)> {
        let other = self.partner(vr)?;
        let (numbered, names) = match (self.var(vr)?.number_of.as_ref(), value) {
            (Some((_, names)), Value::Integer(_)) => (true, names),
            (None, Value::String(_)) => (false, &self.var(other)?.number_of.as_ref()?.1),
            _ => return None,
        };
        Some(match value {
            Value::Integer(k) if numbered => {
                let k = usize::try_from(*k).ok().filter(|&k| k >= 1)?;
                (other, Value::String(names.get(k - 1)?.clone()))
            }
            Value::String(s) => {
                let k = names.iter().position(|n| n == s).map_or(0, |k| k + 1);
                (other, Value::Integer(k as i32))
            }
            _ => return None,
        })
    }

    /// The variable with value reference `vr`.
    /// The access record of value reference `vr`, if there is such a variable.
    #[inline]
    pub fn access(&self, vr: u32) -> Option<&Access> {
        self.access.get(vr as usize)
    }

    pub fn var(&self, vr: u32) -> Option<&Var> {
        self.by_vr
            .get(vr as usize)
            .map(|&i| &self.spec.variables[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Int, Str};

    const MODE: Str = Str::new(0, "mode");
    const MODE_ID: Int = Int::new(1, "mode_id");

    fn spec(start: &str) -> FmuSpec {
        FmuSpec::new(
            "numbered",
            "a String parameter and its number",
            vec![
                Var::of(MODE).parameter().start(start).doc("a or b"),
                Var::of(MODE_ID).parameter().number_of(MODE, &["a", "b"]),
            ],
        )
    }

    #[test]
    fn a_string_and_its_number_name_each_other() {
        let d = Described::new(spec("b")).unwrap();
        let n = d.var(1).unwrap();
        // the start names the String's start; the bounds and the description list the names
        assert_eq!(n.start, Some(Value::Integer(2)));
        assert_eq!((n.min, n.max), (Some(0.0), Some(2.0)));
        assert!(
            n.description
                .contains("1 = a, 2 = b (0: another value of mode)"),
            "{}",
            n.description
        );
        assert!(
            d.xml.contains("name=\"mode_id\""),
            "the FMI 2.0 description lists it"
        );
        assert!(
            d.xml3.contains("name=\"mode_id\""),
            "the FMI 3.0 description lists it"
        );
        assert_eq!((d.partner(0), d.partner(1)), (Some(1), Some(0)));
        assert_eq!(
            d.partner_value(1, &Value::Integer(1)),
            Some((0, Value::String("a".into())))
        );
        assert_eq!(
            d.partner_value(0, &Value::String("b".into())),
            Some((1, Value::Integer(2)))
        );
        assert_eq!(
            d.partner_value(0, &Value::String("file.csv".into())),
            Some((1, Value::Integer(0)))
        );
        // 0 (another value) leaves the String as it is
        assert_eq!(d.partner_value(1, &Value::Integer(0)), None);
        // a String that is none of the names starts as number 0
        assert_eq!(
            Described::new(spec("c")).unwrap().var(1).unwrap().start,
            Some(Value::Integer(0))
        );
    }

    #[test]
    fn a_number_of_anything_but_a_string_parameter_is_refused() {
        let x = Int::new(0, "x");
        let bad = FmuSpec::new(
            "numbered",
            "",
            vec![
                Var::of(x).parameter().start(0),
                Var::of(MODE_ID)
                    .parameter()
                    .number_of(Str::new(0, "x"), &["a"]),
            ],
        );
        let e = Described::new(bad).err().unwrap();
        assert!(
            e.contains("number_of needs an Integer parameter naming a String parameter"),
            "{e}"
        );
    }
}
