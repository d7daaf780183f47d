//! An FMU's description read without loading its binary: what a check of an FMU's interface
//! needs (its variables, its kinds, its platforms), for an FMU whose binary this machine cannot
//! load (another platform, a Python FMU without its interpreter) as well as for one it can.
//!
//! Kinds: an FMU is a co-simulation FMU when its description has a `<CoSimulation>` element
//! (FMI 2.0 section 4.3.1, FMI 3.0 section 4.2.1), a model-exchange FMU when it has a
//! `<ModelExchange>` element; the variables are the host's view of either version
//! (crate::fmu::variable).

use std::path::{Path, PathBuf};

use model_description::{fmi3, ModelDescription};

use super::variable::{self, Info, Variable};
use crate::error::Error;

/// What an FMU declares, read from its modelDescription.xml alone.
#[derive(Clone, Debug)]
pub struct Description {
    /// The `.fmu` file (or directory) it came from.
    pub source: PathBuf,
    pub info: Info,
    pub variables: Vec<Variable>,
    /// The CoSimulation modelIdentifier; None when the FMU has no `<CoSimulation>` element.
    pub co_simulation: Option<String>,
    /// Whether it has a `<ModelExchange>` element.
    pub model_exchange: bool,
    /// The folders of its `binaries/` (linux64, x86_64-windows, ...), sorted.
    pub platforms: Vec<String>,
}

impl Description {
    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

/// Read the description of the FMU at `path` (a `.fmu` archive or an unpacked directory).
pub fn describe(path: &Path) -> Result<Description, Error> {
    let what = path.display().to_string();
    let (unpacked, xml, version) = super::open(path)?;
    let model_exchange = xml.contains("<ModelExchange");
    let (info, variables, co_simulation) = if version.starts_with("3.") {
        let md = fmi3::ModelDescription::from_xml(&xml)
            .map_err(|e| Error::fmu(path, format!("FMU {what}: {e}")))?;
        let cs = md
            .co_simulation
            .as_ref()
            .map(|c| c.model_identifier.clone());
        let (info, vars) = variable::fmi3_view(&md);
        (info, vars, cs)
    } else {
        let md = ModelDescription::from_xml(&xml)
            .map_err(|e| Error::fmu(path, format!("FMU {what}: {e}")))?;
        let cs = md
            .co_simulation
            .as_ref()
            .map(|c| c.model_identifier.clone());
        let (info, vars) = variable::fmi2_view(&md);
        (info, vars, cs)
    };
    let platforms = super::binary_folders(unpacked.path());
    Ok(Description {
        source: path.to_path_buf(),
        info,
        variables,
        co_simulation,
        model_exchange,
        platforms,
    })
}
