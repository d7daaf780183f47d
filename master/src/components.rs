//! The FMU of every instance of a run (model, FMI version, GUID or token, file and its
//! SHA-256), as indices.json's `components` (crate::run_report) and report.html's FMU table
//! (crate::report) list them.

use marths_host::System;

/// One FMU instance of the run.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Component {
    pub name: String,
    pub model: String,
    pub fmi_version: String,
    /// FMI 2.0 guid, FMI 3.0 instantiationToken.
    pub guid: String,
    pub version: Option<String>,
    pub generation_tool: Option<String>,
    pub source: String,
    /// SHA-256 of the .fmu file (None for an unpacked directory).
    pub sha256: Option<String>,
    /// What it runs on besides its binary (a Python FMU: the interpreter).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runtime: Option<String>,
}

impl Component {
    /// The instances of a loaded system.
    pub fn of(sys: &System) -> Vec<Component> {
        sys.components
            .iter()
            .map(|c| Component {
                name: c.name.clone(),
                model: c.fmu.info.model_name.clone(),
                fmi_version: c.fmu.info.fmi_version.clone(),
                guid: c.fmu.info.token.clone(),
                version: c.fmu.info.version.clone(),
                generation_tool: c.fmu.info.generation_tool.clone(),
                source: c.fmu.source.display().to_string(),
                sha256: sha256(&c.fmu.source),
                runtime: c.fmu.runtime.clone(),
            })
            .collect()
    }
}

/// The SHA-256 of a file as hexadecimal digits; None for a directory or an unreadable file.
pub fn sha256(path: &std::path::Path) -> Option<String> {
    use sha2::Digest;
    let mut f = std::fs::File::open(path).ok().filter(|_| path.is_file())?;
    let mut h = sha2::Sha256::new();
    std::io::copy(&mut f, &mut h).ok()?;
    Some(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}
