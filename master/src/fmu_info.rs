//! `marths info FMU`: what an FMU declares, as `fmpy info` prints it: its model, FMI version,
//! GUID or instantiationToken, generation tool, kinds (co-simulation, model exchange), the
//! capabilities a host acts on, its platforms, its default experiment and a table of its
//! variables (name, causality, type, unit, start, description). Read from modelDescription.xml
//! alone (marths_host::fmu::describe): the binary is not loaded, so an FMU for another
//! platform, or a Python FMU without its interpreter, can be inspected too.

use std::path::Path;

use marths_host::fmu::describe;

/// The text of `marths info` for the FMU at `path`.
pub fn text(path: &Path) -> Result<String, String> {
    let d = describe(path)?;
    let i = &d.info;
    let opt = |v: &Option<String>| v.clone().unwrap_or_else(|| "-".into());
    let num = |v: Option<f64>| v.map_or("-".to_string(), |x| x.to_string());
    let de = i.default_experiment.clone().unwrap_or_default();
    let mut kinds = Vec::new();
    if let Some(id) = &d.co_simulation {
        kinds.push(format!("Co-Simulation (modelIdentifier {id})"));
    }
    if d.model_exchange {
        kinds.push("Model Exchange".to_string());
    }
    let mut s = format!(
        "Model Info\n\n  FMI Version        {}\n  Model Name         {}\n  GUID / token       {}\n  Version            {}\n  Generation Tool    {}\n  Kinds              {}\n  Platforms          {}\n  Capabilities       canGetAndSetFMUstate {}, canSerializeFMUstate {}, canBeInstantiatedOnlyOncePerProcess {}\n\nDefault Experiment\n\n  Start Time         {}\n  Stop Time          {}\n  Tolerance          {}\n  Step Size          {}\n\nVariables ({})\n\n",
        i.fmi_version,
        i.model_name,
        i.token,
        opt(&i.version),
        opt(&i.generation_tool),
        if kinds.is_empty() { "none".to_string() } else { kinds.join(", ") },
        if d.platforms.is_empty() { "none (a source-only FMU)".to_string() } else { d.platforms.join(", ") },
        i.can_get_and_set_fmu_state,
        i.can_serialize_fmu_state,
        i.can_be_instantiated_only_once_per_process,
        num(de.start_time),
        num(de.stop_time),
        num(de.tolerance),
        num(de.step_size),
        d.variables.len()
    );
    s += &format!(
        "  {:<24} {:<11} {:<8} {:<6} {:<14} {}\n",
        "Name", "Causality", "Type", "Unit", "Start", "Description"
    );
    for v in &d.variables {
        let mut start = opt(&v.start);
        if start.len() > 14 {
            start.truncate(11);
            start += "...";
        }
        s += &format!(
            "  {:<24} {:<11} {:<8} {:<6} {:<14} {}\n",
            v.name,
            format!("{:?}", v.causality).to_lowercase(),
            v.ty.name(),
            opt(&v.unit),
            start,
            opt(&v.description)
        );
    }
    Ok(s)
}
