//! Putting another FMU into a component of a system (`--use INSTANCE=FILE`, `--controller
//! FILE`) and naming variables by their aliases (`--map INSTANCE.NAME=VARIABLE` or a TOML
//! file), without editing the SSP file.
//!
//! Rules, for a swapped component:
//! - the controller is checked against the controller interface first
//!   (crate::controller_interface); its errors refuse the FMU;
//! - the system's parameter bindings that the new FMU does not have are left out (they belong
//!   to the FMU it replaces; the run says which);
//! - a connector (and its connections) whose variable the new FMU lacks is left out when it is
//!   an optional interface variable, and refused otherwise;
//! - an optional controller input that the FMU declares and the system does not connect is
//!   connected from its interface source, when the system has that instance.
//!
//! For any component with aliases, the connectors and connections name the FMU's variables
//! (interface name -> alias) before the system is loaded.

use std::path::{Path, PathBuf};

use marths_host::fmu::{describe, Description};
use marths_host::ssp::{Connection, Connector, SystemDescription};

pub use crate::alias_map::{parse_maps, AliasMap};
use crate::controller_interface::{self as interface, Aliases};
use crate::vmarths::instance;

/// Parse `--use INSTANCE=FILE` arguments.
pub fn parse_uses(uses: &[String]) -> Result<Vec<(String, PathBuf)>, String> {
    uses.iter()
        .map(|u| {
            u.split_once('=')
                .map(|(i, f)| (i.trim().to_string(), PathBuf::from(f.trim())))
                .filter(|(i, f)| !i.is_empty() && !f.as_os_str().is_empty())
                .ok_or_else(|| {
                    format!("--use {u:?}: expected INSTANCE=FILE.fmu (e.g. controller=my.fmu)")
                })
        })
        .collect()
}

/// The identity of a swapped-in FMU and what the swap changed.
#[derive(Clone, Debug)]
pub struct Swap {
    pub instance: String,
    pub description: Description,
    /// What was left out or added, one line each.
    pub notes: Vec<String>,
}

fn rename(connectors: &mut [Connector], aliases: &Aliases) {
    for c in connectors {
        c.name = interface::fmu_name(aliases, &c.name).to_string();
    }
}

fn rename_connections(conns: &mut [Connection], inst: &str, aliases: &Aliases) {
    for c in conns {
        if c.start_element == inst {
            c.start_connector = interface::fmu_name(aliases, &c.start_connector).to_string();
        }
        if c.end_element == inst {
            c.end_connector = interface::fmu_name(aliases, &c.end_connector).to_string();
        }
    }
}

/// Apply the aliases of every instance to `desc` (module doc).
pub fn apply_aliases(desc: &mut SystemDescription, aliases: &AliasMap) -> Result<(), String> {
    for (inst, a) in aliases {
        let Some(comp) = desc.components.iter_mut().find(|c| &c.name == inst) else {
            return Err(format!(
                "--map {inst}.*: the system has no instance {inst:?}; it has {}",
                names(desc)
            ));
        };
        if inst == instance::CONTROLLER {
            if let Some((_, message)) = interface::unknown_aliases(interface::CONTROLLER, a).first()
            {
                return Err(format!("--map {inst}.*: {message}"));
            }
        }
        rename(&mut comp.connectors, a);
        rename_connections(&mut desc.connections, inst, a);
    }
    Ok(())
}

fn names(desc: &SystemDescription) -> String {
    desc.components
        .iter()
        .map(|c| c.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Put `file` into component `inst` of `desc` (module doc). Call before
/// [`apply_aliases`]: the interface names of the system are matched through `aliases`.
pub fn swap(
    desc: &mut SystemDescription,
    inst: &str,
    file: &Path,
    aliases: &Aliases,
) -> Result<Swap, String> {
    let Some(ci) = desc.components.iter().position(|c| c.name == inst) else {
        return Err(format!(
            "--use {inst}=...: the system {} has no instance {inst:?}; it has {}",
            desc.file.display(),
            names(desc)
        ));
    };
    if !file.exists() {
        return Err(format!(
            "--use {inst}={}: no such file; give the path of an .fmu",
            file.display()
        ));
    }
    let file = std::path::absolute(file).unwrap_or_else(|_| file.to_path_buf());
    let d = describe(&file).map_err(|e| format!("--use {inst}: {e}"))?;
    let controller = inst == instance::CONTROLLER;
    let mut notes = Vec::new();
    if controller {
        let report = interface::check(&d, interface::CONTROLLER, aliases);
        if let Some(refusal) = report.refusal() {
            return Err(refusal);
        }
        notes.extend(report.warnings().map(|w| format!("{inst}: {}", w.message)));
    }
    let optional = |name: &str| {
        controller
            && interface::CONTROLLER
                .iter()
                .any(|s| s.name == name && !s.required)
    };
    let has = |name: &str| d.variable(interface::fmu_name(aliases, name)).is_some();
    let comp = &mut desc.components[ci];
    comp.source = file.clone();
    comp.parameters.retain(|(name, value)| {
        let keep = has(name);
        if !keep {
            notes.push(format!(
                "{inst}: the system's binding {name} = {value} is left out: {} has no variable {name}",
                file.display()
            ));
        }
        keep
    });
    let mut dropped = Vec::new();
    for c in &comp.connectors {
        if !has(&c.name) {
            if !optional(&c.name) {
                return Err(format!(
                    "--use {inst}={}: the system connects {inst}.{} but the FMU has no such variable; map it with --map {inst}.{}=VARIABLE or use another system",
                    file.display(),
                    c.name,
                    c.name
                ));
            }
            dropped.push(c.name.clone());
        }
    }
    comp.connectors.retain(|c| !dropped.contains(&c.name));
    desc.connections.retain(|c| {
        let gone = (c.end_element == inst && dropped.contains(&c.end_connector))
            || (c.start_element == inst && dropped.contains(&c.start_connector));
        if gone {
            notes.push(format!(
                "{inst}: connection {}.{} -> {}.{} left out (optional, not in the FMU)",
                c.start_element, c.start_connector, c.end_element, c.end_connector
            ));
        }
        !gone
    });
    if controller {
        connect_sources(desc, ci, &has, &mut notes);
    }
    Ok(Swap {
        instance: inst.to_string(),
        description: d,
        notes,
    })
}

/// Connect the optional controller inputs the FMU declares and the system leaves open from
/// their interface sources.
fn connect_sources(
    desc: &mut SystemDescription,
    ci: usize,
    has: &dyn Fn(&str) -> bool,
    notes: &mut Vec<String>,
) {
    let inst = desc.components[ci].name.clone();
    for s in interface::CONTROLLER {
        let Some((from, output)) = s.source else {
            continue;
        };
        let open = !desc
            .connections
            .iter()
            .any(|c| c.end_element == inst && c.end_connector == s.name);
        if has(s.name) && open && desc.components.iter().any(|c| c.name == from) {
            desc.components[ci].connectors.push(Connector {
                name: s.name.to_string(),
                kind: "input".into(),
                ty: None,
            });
            desc.connections.push(Connection {
                start_element: from.to_string(),
                start_connector: output.to_string(),
                end_element: inst.clone(),
                end_connector: s.name.to_string(),
            });
            notes.push(format!(
                "{inst}: {from}.{output} -> {inst}.{} connected",
                s.name
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uses_parse() {
        let u = parse_uses(&["controller=a/b.fmu".into()]).unwrap();
        assert_eq!(
            u,
            vec![("controller".to_string(), PathBuf::from("a/b.fmu"))]
        );
        for bad in ["controller", "=x.fmu", "controller="] {
            let e = parse_uses(&[bad.into()]).unwrap_err();
            assert!(e.contains("INSTANCE=FILE.fmu"), "{e}");
        }
    }
}
