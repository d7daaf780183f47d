//! The aliases by which a system names an FMU's variables: interface name -> FMU variable
//! name per instance, given as `--map INSTANCE.NAME=VARIABLE` or a TOML file
//! (crate::component_swap applies them to a system, crate::controller_interface checks a
//! controller with them).

use std::collections::BTreeMap;

/// Interface name -> FMU variable name, for the variables an FMU names otherwise.
pub type Aliases = BTreeMap<String, String>;

/// The aliases of each instance (instance -> interface name -> FMU variable).
pub type AliasMap = BTreeMap<String, Aliases>;

/// Parse `--map` arguments: `INSTANCE.NAME=VARIABLE`, or the path of a TOML file whose tables
/// are instances and whose keys are names (`[controller]` / `u1 = "u[1]"`).
pub fn parse_maps(maps: &[String]) -> Result<AliasMap, String> {
    let mut out = AliasMap::new();
    for m in maps {
        if let Some((lhs, var)) = m.split_once('=') {
            let (inst, name) = lhs.trim().split_once('.').ok_or_else(|| {
                format!("--map {m:?}: expected INSTANCE.NAME=VARIABLE (e.g. controller.u1=u[1]) or a TOML file")
            })?;
            out.entry(inst.to_string())
                .or_default()
                .insert(name.to_string(), var.trim().to_string());
            continue;
        }
        let text = std::fs::read_to_string(m)
            .map_err(|e| format!("--map {m}: cannot read the mapping file ({e}); give a TOML file or INSTANCE.NAME=VARIABLE"))?;
        let table: BTreeMap<String, BTreeMap<String, String>> = toml::from_str(&text)
            .map_err(|e| format!("--map {m}: not a mapping file ({e}); expected tables of names, e.g. [controller] u1 = \"u[1]\""))?;
        for (inst, names) in table {
            out.entry(inst).or_default().extend(names);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_parse_from_pairs_and_files() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("map.toml");
        std::fs::write(&f, "[controller]\nu1 = \"u[1]\"\nu2 = \"u[2]\"\n").unwrap();
        let m =
            parse_maps(&["controller.x_target=ref[1]".into(), f.display().to_string()]).unwrap();
        let c = &m["controller"];
        assert_eq!(c["u1"], "u[1]");
        assert_eq!(c["u2"], "u[2]");
        assert_eq!(c["x_target"], "ref[1]");
        let e = parse_maps(&["u1=u[1]".into()]).unwrap_err();
        assert!(e.contains("INSTANCE.NAME=VARIABLE"), "{e}");
        let e = parse_maps(&["/no/such/map.toml".into()]).unwrap_err();
        assert!(e.contains("cannot read the mapping file"), "{e}");
    }
}
