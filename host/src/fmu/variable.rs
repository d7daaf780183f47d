//! The host's view of an FMU's variables and of its description, the same for FMI 2.0 and
//! FMI 3.0: each variable as (name, value reference, [`VarType`], causality, variability,
//! start, unit, range), and the few description attributes the host acts on ([`Info`]).
//!
//! Mapping rules: FMI 2.0 `Real`/`Integer`/`Enumeration`/`Boolean`/`String` become `Real`,
//! `Integer`, `Integer`, `Boolean`, `String`; FMI 3.0 `Float64`/`Int32`/`Boolean`/`String`/
//! `Binary` become `Real`, `Integer`, `Boolean`, `String`, `Binary`, and a 3.0
//! `structuralParameter` is a `parameter`. An output "depends on an input" when its
//! ModelStructure entry lists an input among its dependencies (2.0: 1-based indices into
//! ModelVariables; 3.0: value references).

use model_description::{
    fmi3, Causality, DefaultExperiment, ModelDescription, ScalarVariable, Variability, VariableKind,
};

use super::VarType;

/// One variable of an FMU, whatever its FMI version.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// The start value as text (Binary: hexadecimal digits), if any.
    pub start: Option<String>,
    pub unit: Option<String>,
    /// The description attribute, if any.
    pub description: Option<String>,
    /// The declared range of a Real variable.
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// An output whose ModelStructure entry names an input among its dependencies.
    pub depends_on_input: bool,
}

/// What the host reads from an FMU's description besides its variables.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Info {
    /// `fmiVersion` as the file gives it.
    pub fmi_version: String,
    pub model_name: String,
    /// FMI 2.0 `guid`, FMI 3.0 `instantiationToken`.
    pub token: String,
    pub version: Option<String>,
    pub generation_tool: Option<String>,
    pub default_experiment: Option<DefaultExperiment>,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
}

impl Variable {
    /// The view of an FMI 2.0 ScalarVariable; `depends_on_input` is filled in by
    /// [`fmi2_view`].
    fn of_fmi2(v: &ScalarVariable) -> Variable {
        let (unit, min, max) = match &v.kind {
            VariableKind::Real(r) => (r.unit.clone(), r.min, r.max),
            _ => (None, None, None),
        };
        Variable {
            name: v.name.clone(),
            value_reference: v.value_reference,
            ty: VarType::of(v),
            causality: v.causality,
            variability: v.variability(),
            start: v.start(),
            unit,
            description: v.description.clone(),
            min,
            max,
            depends_on_input: false,
        }
    }
}

/// The [`Info`] of a description `md` of either version, its token in the field `token`
/// (the attributes have the same names in FMI 2.0 and 3.0 but for guid/instantiationToken).
macro_rules! info {
    ($md:ident, $token:ident) => {{
        let cs = $md.co_simulation.clone().unwrap_or_default();
        Info {
            fmi_version: $md.fmi_version.clone(),
            model_name: $md.model_name.clone(),
            token: $md.$token.clone(),
            version: $md.version.clone(),
            generation_tool: $md.generation_tool.clone(),
            default_experiment: $md.default_experiment.clone(),
            can_be_instantiated_only_once_per_process: cs.can_be_instantiated_only_once_per_process,
            can_get_and_set_fmu_state: cs.can_get_and_set_fmu_state,
            can_serialize_fmu_state: cs.can_serialize_fmu_state,
        }
    }};
}

/// The host's view of an FMI 2.0 description (module doc).
pub fn fmi2_view(md: &ModelDescription) -> (Info, Vec<Variable>) {
    let info = info!(md, guid);
    let all = &md.model_variables.variables;
    let mut vars: Vec<Variable> = all.iter().map(Variable::of_fmi2).collect();
    if let Some(outs) = &md.model_structure.outputs {
        for u in &outs.unknowns {
            let deps = u.dependency_indices().unwrap_or_default();
            let on_input = deps.iter().any(|&d| {
                all.get((d as usize).wrapping_sub(1))
                    .is_some_and(|v| v.causality == Causality::Input)
            });
            if let Some(v) = vars.get_mut((u.index as usize).wrapping_sub(1)) {
                v.depends_on_input |= on_input;
            }
        }
    }
    (info, vars)
}

/// The host's view of an FMI 3.0 description (module doc). Variables of types the host does
/// not move (Float32, the 8-, 16-, 64-bit and unsigned integers, Enumeration, Clock) and
/// arrays (a `<Dimension>`) are left out: a connection or a start value naming one is refused as
/// naming no variable.
pub fn fmi3_view(md: &fmi3::ModelDescription) -> (Info, Vec<Variable>) {
    let info = info!(md, instantiation_token);
    let inputs: Vec<u32> = md
        .model_variables
        .variables
        .iter()
        .filter(|v| v.causality() == fmi3::Causality::Input)
        .map(|v| v.attributes().value_reference)
        .collect();
    let on_input = |vr: u32| {
        md.model_structure
            .outputs
            .iter()
            .filter(|u| u.value_reference == vr)
            .any(|u| {
                u.dependency_refs()
                    .unwrap_or_default()
                    .iter()
                    .any(|d| inputs.contains(d))
            })
    };
    let vars = md
        .model_variables
        .variables
        .iter()
        .filter(|v| v.attributes().dimensions.is_empty())
        .filter_map(|v| {
            let ty = v.var_type()?;
            let a = v.attributes();
            let number = |t: &Option<String>| t.as_deref().and_then(|t| t.trim().parse().ok());
            let real = ty == VarType::Real;
            Some(Variable {
                name: a.name.clone(),
                value_reference: a.value_reference,
                ty,
                causality: v.causality().fmi2(),
                variability: v.variability(),
                start: v.start_text().map(str::to_string),
                unit: a.unit.clone().filter(|_| real),
                description: a.description.clone(),
                min: number(&a.min).filter(|_| real),
                max: number(&a.max).filter(|_| real),
                depends_on_input: on_input(a.value_reference),
            })
        })
        .collect();
    (info, vars)
}
