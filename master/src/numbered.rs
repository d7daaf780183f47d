//! String parameters with a number beside them (issue 29): the suite's FMUs declare, for each
//! String parameter that picks one of a few names (`mode`, `feedback`, `record`, `tracker`),
//! an Integer parameter `<name>_id` with the names numbered from 1 in its description
//! ("... : 1 = numerical, 2 = reference (0: another value of mode) ..."), so that SSP hosts
//! whose import binds no Strings (OMSimulator) can choose a mode. The FMUs keep the two in
//! step (setting either sets both, the last set wins); the master does the same with the
//! values it records, so `--set plant.mode=virtual`, `--set plant.mode_id=2`, a system that
//! binds either, and everything the run reads back (the report's settings, whether the camera
//! runs) agree.

use marths_host::fmu::Causality;
use marths_host::fmu::{Value, VarType};
use marths_host::System;

/// The suffix of the number of a String parameter.
pub const SUFFIX: &str = "_id";

/// The names a numbered parameter's description lists, in order (1 = the first): the
/// `k = name` items between the first ": " and " (0:". None when it lists none.
pub fn names_in(description: &str) -> Option<Vec<String>> {
    let list = description.split_once(": ")?.1;
    let list = list.split_once(" (0:")?.0;
    let mut names = Vec::new();
    for (k, item) in list.split(", ").enumerate() {
        let (number, name) = item.split_once(" = ")?;
        if number.trim().parse::<usize>().ok()? != k + 1 || name.is_empty() {
            return None;
        }
        names.push(name.to_string());
    }
    (!names.is_empty()).then_some(names)
}

/// The names numbered by `instance.<string>_id`, if the instance's FMU has such an Integer
/// parameter and `string` is a String parameter.
fn names_of(sys: &System, instance: &str, string: &str) -> Option<Vec<String>> {
    let c = sys.components.iter().find(|c| c.name == instance)?;
    let s = c.fmu.variable(string).ok()?;
    let n = c.fmu.variable(&format!("{string}{SUFFIX}")).ok()?;
    if s.ty != VarType::String || n.ty != VarType::Integer {
        return None;
    }
    names_in(n.description.as_deref()?)
}

/// After `instance.variable` was set: set its partner to match (the number of a String, the
/// String of a number k >= 1). Nothing for a variable without a partner.
pub fn follow(sys: &mut System, instance: &str, variable: &str) -> Result<(), String> {
    if let Some(names) = names_of(sys, instance, variable) {
        if let Some(Value::String(s)) = sys.value_of(instance, variable) {
            let k = names.iter().position(|n| *n == s).map_or(0, |k| k + 1);
            sys.set_text(&format!("{instance}.{variable}{SUFFIX}={k}"))
                .map_err(|e| e.to_string())?;
        }
    } else if let Some(string) = variable.strip_suffix(SUFFIX) {
        if let Some(names) = names_of(sys, instance, string) {
            if let Some(Value::Integer(k)) = sys.value_of(instance, variable) {
                if let Some(name) = usize::try_from(k)
                    .ok()
                    .filter(|&k| k >= 1)
                    .and_then(|k| names.get(k - 1))
                {
                    sys.set_text(&format!("{instance}.{string}={name}"))
                        .map_err(|e| e.to_string())?;
                }
            }
        }
    }
    Ok(())
}

/// Make the values a system's bindings gave agree: where a binding set the number of a String
/// (and not the String), the String follows; where it set the String, the number follows. A
/// system that binds both to different names is an error.
pub fn settle(sys: &mut System) -> Result<(), String> {
    let mut pairs = Vec::new();
    for c in &sys.components {
        for v in c.fmu.variables_with(Causality::Parameter) {
            if let Some(string) = v.name.strip_suffix(SUFFIX) {
                if let Some(names) = names_of(sys, &c.name, string) {
                    let bound = |name: &str| c.parameters.iter().any(|(_, n, _)| n == name);
                    pairs.push((
                        c.name.clone(),
                        string.to_string(),
                        names,
                        bound(string),
                        bound(&v.name),
                    ));
                }
            }
        }
    }
    for (inst, string, names, string_bound, number_bound) in pairs {
        let number = format!("{string}{SUFFIX}");
        match (string_bound, number_bound) {
            (true, true) => {
                let s = sys.text_of(&inst, &string).unwrap_or_default();
                let k = match sys.value_of(&inst, &number) {
                    Some(Value::Integer(k)) => k,
                    _ => 0,
                };
                let named = names
                    .iter()
                    .position(|n| *n == s)
                    .map_or(0, |i| i as i32 + 1);
                if named != k && k != 0 {
                    return Err(format!(
                        "the system binds {inst}.{string} = {s} and {inst}.{number} = {k} ({}), which name different values: bind one of them",
                        usize::try_from(k)
                            .ok()
                            .and_then(|k| k.checked_sub(1))
                            .and_then(|i| names.get(i))
                            .map_or("out of range", |n| n.as_str())
                    ));
                }
            }
            (true, false) => follow(sys, &inst, &string)?,
            (false, true) => follow(sys, &inst, &number)?,
            (false, false) => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::names_in;

    #[test]
    fn the_names_are_read_from_the_description_the_layer_writes() {
        let d = "mode as a number, for hosts that bind no String parameters (OMSimulator): 1 = numerical, 2 = reference (0: another value of mode); setting either sets both";
        assert_eq!(
            names_in(d),
            Some(vec!["numerical".to_string(), "reference".to_string()])
        );
        for not_a_list in [
            "a gain",
            "x: 1 = a, 3 = b (0: other)",
            "x: 1 = a, 2 = b",
            "x: one = a (0: other)",
        ] {
            assert_eq!(names_in(not_a_list), None, "{not_a_list}");
        }
    }
}
