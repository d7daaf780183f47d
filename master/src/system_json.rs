//! `marths system FILE`: what the host makes of an SSP system, as JSON: its components (name,
//! FMU file, model, FMI version, parameter bindings), connections and execution order.

use std::path::Path;

use marths_host::System;

/// The system of the .ssd or .ssp `file` as pretty-printed JSON (a newline at the end).
pub fn json(file: &Path) -> Result<String, String> {
    let sys = System::load(marths_host::ssp::read(file)?)?;
    let comps: Vec<serde_json::Value> = sys
        .components
        .iter()
        .map(|c| {
            let params: serde_json::Map<String, serde_json::Value> = c
                .parameters
                .iter()
                .map(|(_, n, v)| (n.clone(), serde_json::Value::String(v.to_string())))
                .collect();
            serde_json::json!({
                "name": c.name,
                "source": c.fmu.source.display().to_string(),
                "model": c.fmu.info.model_name,
                "fmiVersion": c.fmu.info.fmi_version,
                "parameters": params,
            })
        })
        .collect();
    let links: Vec<String> = sys.links.iter().map(|l| l.label.clone()).collect();
    let json = serde_json::json!({
        "name": sys.name,
        "components": comps,
        "connections": links,
        "order": sys.order_names(),
    });
    Ok(serde_json::to_string_pretty(&json).map_err(|e| e.to_string())? + "\n")
}
