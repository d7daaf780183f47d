//! A system ready to run: the FMUs of an SSP description loaded and checked, connections
//! resolved to value references, parameter values typed, and the Gauss-Seidel order derived
//! from the connection graph.
//!
//! Ordering rule (see [`order`]): strongly connected groups of components run in topological
//! order of the connection graph; inside a group (a feedback loop) the order follows the
//! connections depth-first from the component listed first in the .ssd, so the loop
//! structure -> controller -> plant runs in that order and the plant's outputs reach the
//! structure one step later (explicit coupling). A connection whose source output declares
//! direct feedthrough (ModelStructure/Outputs lists an input among its `dependencies`) must
//! run forward; a loop made only of such connections is an algebraic loop this fixed-step
//! master cannot order, and is refused. Outputs without a `dependencies` attribute are taken
//! as computed by fmi2DoStep (no direct feedthrough at a communication point): the master
//! always sets inputs, steps, then reads outputs.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use model_description::{Causality, Variability};

use crate::fmu::{Fmu, Value, VarType};
use crate::ssp::SystemDescription;

/// One component of a loaded system.
pub struct Component {
    pub name: String,
    pub fmu: Arc<Fmu>,
    /// Values to set before initialization: (value reference, variable name, value).
    pub parameters: Vec<(u32, String, Value)>,
}

/// A resolved connection `from.output -> to.input`.
#[derive(Clone, Debug)]
pub struct Link {
    pub from: usize,
    pub from_vr: u32,
    pub to: usize,
    pub to_vr: u32,
    pub ty: VarType,
    /// Whether the source output declares direct feedthrough from an input.
    pub direct: bool,
    pub label: String,
}

/// A loaded, checked system.
pub struct System {
    pub name: String,
    pub file: PathBuf,
    pub components: Vec<Component>,
    pub links: Vec<Link>,
    /// Execution order (indices into `components`).
    pub order: Vec<usize>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    _unpacked: Option<tempfile::TempDir>,
}

impl System {
    /// Load every FMU of `desc` (once per file; twice if the FMU can be instantiated only once
    /// per process), check connectors and connections, and order the components.
    pub fn load(desc: SystemDescription) -> Result<System, String> {
        let file = desc.file.display().to_string();
        let mut cache: HashMap<PathBuf, Arc<Fmu>> = HashMap::new();
        let mut components = Vec::new();
        for c in &desc.components {
            if components.iter().any(|x: &Component| x.name == c.name) {
                return Err(format!(
                    "{file}: two components are named {:?}; names must be unique",
                    c.name
                ));
            }
            let key = std::fs::canonicalize(&c.source).unwrap_or_else(|_| c.source.clone());
            let fmu = match cache.get(&key) {
                Some(f)
                    if !f
                        .description
                        .co_simulation
                        .as_ref()
                        .is_some_and(|cs| cs.can_be_instantiated_only_once_per_process) =>
                {
                    f.clone()
                }
                _ => {
                    let f = Arc::new(
                        Fmu::load(&c.source)
                            .map_err(|e| format!("component {:?} of {file}: {e}", c.name))?,
                    );
                    cache.insert(key, f.clone());
                    f
                }
            };
            for con in &c.connectors {
                let v = fmu
                    .variable(&con.name)
                    .map_err(|e| format!("{file}: connector {}.{}: {e}", c.name, con.name))?;
                if let Some(t) = con.ty {
                    let vt = VarType::of(v);
                    if t != vt {
                        return Err(format!(
                            "{file}: connector {}.{} is declared {} but the FMU's variable is {}; fix the connector type",
                            c.name,
                            con.name,
                            t.name(),
                            vt.name()
                        ));
                    }
                }
            }
            let mut comp = Component {
                name: c.name.clone(),
                fmu,
                parameters: Vec::new(),
            };
            for (name, value) in &c.parameters {
                comp.set(name, value.clone())
                    .map_err(|e| format!("{file}: parameter binding of {}: {e}", c.name))?;
            }
            components.push(comp);
        }
        let index: HashMap<&str, usize> = components
            .iter()
            .enumerate()
            .map(|(i, c)| (c.name.as_str(), i))
            .collect();
        let mut links: Vec<Link> = Vec::new();
        for con in &desc.connections {
            let label = format!(
                "{}.{} -> {}.{}",
                con.start_element, con.start_connector, con.end_element, con.end_connector
            );
            let find = |n: &str| {
                index.get(n).copied().ok_or_else(|| {
                    format!("{file}: connection {label}: there is no component {n:?}")
                })
            };
            let (from, to) = (find(&con.start_element)?, find(&con.end_element)?);
            let (ff, tf) = (&components[from].fmu, &components[to].fmu);
            let sv = ff
                .variable(&con.start_connector)
                .map_err(|e| format!("{file}: connection {label}: {e}"))?;
            let ev = tf
                .variable(&con.end_connector)
                .map_err(|e| format!("{file}: connection {label}: {e}"))?;
            if sv.causality != Causality::Output {
                return Err(format!(
                    "{file}: connection {label}: {}.{} is a {:?} variable, not an output; a connection starts at an output",
                    con.start_element, con.start_connector, sv.causality
                ));
            }
            if ev.causality != Causality::Input {
                return Err(format!(
                    "{file}: connection {label}: {}.{} is a {:?} variable, not an input; a connection ends at an input",
                    con.end_element, con.end_connector, ev.causality
                ));
            }
            let (st, et) = (VarType::of(sv), VarType::of(ev));
            if st != et {
                return Err(format!(
                    "{file}: connection {label}: type mismatch, {} output to {} input; connect variables of the same type",
                    st.name(),
                    et.name()
                ));
            }
            if let Some(prev) = links
                .iter()
                .find(|l| l.to == to && l.to_vr == ev.value_reference)
            {
                return Err(format!(
                    "{file}: input {}.{} is connected twice ({} and {label})",
                    con.end_element, con.end_connector, prev.label
                ));
            }
            links.push(Link {
                from,
                from_vr: sv.value_reference,
                to,
                to_vr: ev.value_reference,
                ty: st,
                direct: feedthrough(ff, &con.start_connector),
                label,
            });
        }
        let names: Vec<&str> = components.iter().map(|c| c.name.as_str()).collect();
        let order = order(&names, &links)?;
        Ok(System {
            name: desc.name,
            file: desc.file,
            components,
            links,
            order,
            start_time: desc.start_time,
            stop_time: desc.stop_time,
            _unpacked: desc.unpacked,
        })
    }

    /// A system of one FMU alone (`marths simulate`), its instance named after its model
    /// identifier.
    pub fn single(path: &std::path::Path) -> Result<System, String> {
        let fmu = Arc::new(Fmu::load(path)?);
        let name = fmu.model_identifier.clone();
        let de = fmu
            .description
            .default_experiment
            .clone()
            .unwrap_or_default();
        Ok(System {
            name: name.clone(),
            file: path.to_path_buf(),
            components: vec![Component {
                name,
                fmu,
                parameters: Vec::new(),
            }],
            links: Vec::new(),
            order: vec![0],
            start_time: de.start_time,
            stop_time: de.stop_time,
            _unpacked: None,
        })
    }

    /// The component with this name; the error lists those that exist.
    pub fn component(&self, name: &str) -> Result<usize, String> {
        self.components
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| {
                format!(
                    "system {} has no instance {name:?}; it has {}",
                    self.file.display(),
                    self.components
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
    }

    /// Apply `INSTANCE.VARIABLE=VALUE` (the value parsed by the variable's type).
    pub fn set_text(&mut self, assignment: &str) -> Result<(), String> {
        let (lhs, value) = assignment
            .split_once('=')
            .ok_or_else(|| format!("--set {assignment:?}: expected INSTANCE.VARIABLE=VALUE"))?;
        let (inst, var) = lhs
            .trim()
            .split_once('.')
            .ok_or_else(|| format!("--set {assignment:?}: expected INSTANCE.VARIABLE=VALUE (no instance name before a dot)"))?;
        let i = self.component(inst)?;
        self.components[i]
            .set_text(var, value)
            .map_err(|e| format!("--set {assignment}: {e}"))
    }

    /// Whether `instance` exists and has `variable`.
    pub fn has(&self, instance: &str, variable: &str) -> bool {
        self.components
            .iter()
            .any(|c| c.name == instance && c.fmu.index_of(variable).is_some())
    }

    /// The value `instance.variable` will start with: the last value set, or the FMU's start.
    pub fn value_of(&self, instance: &str, variable: &str) -> Option<Value> {
        let c = self.components.iter().find(|c| c.name == instance)?;
        if let Some((_, _, v)) = c.parameters.iter().rev().find(|(_, n, _)| n == variable) {
            return Some(v.clone());
        }
        let v = c.fmu.variable(variable).ok()?;
        Value::parse(VarType::of(v), &v.start()?).ok()
    }

    /// Names of the components in execution order.
    pub fn order_names(&self) -> Vec<&str> {
        self.order
            .iter()
            .map(|&i| self.components[i].name.as_str())
            .collect()
    }
}

impl Component {
    /// Set a parameter (or an input's start value) before initialization.
    pub fn set(&mut self, variable: &str, value: Value) -> Result<(), String> {
        let v = self.fmu.variable(variable)?;
        let ty = VarType::of(v);
        if !matches!(v.causality, Causality::Parameter | Causality::Input)
            || v.variability() == Variability::Constant
        {
            return Err(format!(
                "{}.{variable} is a {:?} {:?} variable; only parameters and inputs can be set",
                self.name,
                v.variability(),
                v.causality
            ));
        }
        let value = match (ty, value) {
            (VarType::Real, Value::Integer(i)) => Value::Real(i as f64),
            (t, v) if v.var_type() == t => v,
            (t, v) => {
                return Err(format!(
                    "{}.{variable} is {}, the value {v} is {}",
                    self.name,
                    t.name(),
                    v.var_type().name()
                ));
            }
        };
        let vr = v.value_reference;
        self.parameters.push((vr, variable.to_string(), value));
        Ok(())
    }

    /// Set from text, parsed as the variable's type.
    pub fn set_text(&mut self, variable: &str, text: &str) -> Result<(), String> {
        let v = self.fmu.variable(variable)?;
        let value = Value::parse(VarType::of(v), text)
            .map_err(|e| format!("{}.{variable}: {e}", self.name))?;
        self.set(variable, value)
    }
}

/// Whether output `name` of `fmu` declares a direct dependency on one of its inputs.
fn feedthrough(fmu: &Fmu, name: &str) -> bool {
    let Some(index) = fmu.index_of(name) else {
        return false;
    };
    let vars = &fmu.description.model_variables.variables;
    let Some(outs) = &fmu.description.model_structure.outputs else {
        return false;
    };
    outs.unknowns
        .iter()
        .filter(|u| u.index as usize == index + 1)
        .any(|u| {
            u.dependency_indices().is_some_and(|deps| {
                deps.iter().any(|&d| {
                    vars.get((d as usize).wrapping_sub(1))
                        .is_some_and(|v| v.causality == Causality::Input)
                })
            })
        })
}

/// The execution order (see the module doc); an error names the components of an
/// algebraic loop.
pub fn order(names: &[&str], links: &[Link]) -> Result<Vec<usize>, String> {
    let n = names.len();
    let mut succ: Vec<Vec<usize>> = vec![Vec::new(); n];
    for l in links {
        if l.from != l.to && !succ[l.from].contains(&l.to) {
            succ[l.from].push(l.to);
        }
    }
    for s in &mut succ {
        s.sort_unstable();
    }
    let scc = tarjan(n, &succ);
    // Topological order of the groups, lowest first-listed member first among the ready ones.
    let groups = scc.iter().copied().max().map_or(0, |m| m + 1);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); groups];
    for (i, &g) in scc.iter().enumerate() {
        members[g].push(i);
    }
    let mut indeg = vec![0usize; groups];
    let mut gsucc: Vec<Vec<usize>> = vec![Vec::new(); groups];
    for (i, s) in succ.iter().enumerate() {
        for &j in s {
            let (a, b) = (scc[i], scc[j]);
            if a != b && !gsucc[a].contains(&b) {
                gsucc[a].push(b);
                indeg[b] += 1;
            }
        }
    }
    let mut ready: Vec<usize> = (0..groups).filter(|&g| indeg[g] == 0).collect();
    let mut result = Vec::with_capacity(n);
    while !ready.is_empty() {
        ready.sort_by_key(|&g| std::cmp::Reverse(members[g][0]));
        let g = ready.pop().unwrap_or_default();
        result.extend(order_group(&members[g], &succ, links, names)?);
        for &h in &gsucc[g] {
            indeg[h] -= 1;
            if indeg[h] == 0 {
                ready.push(h);
            }
        }
    }
    Ok(result)
}

/// Order one strongly connected group: depth-first preorder from its first-listed member,
/// then a stable topological sort of its direct-feedthrough connections.
fn order_group(
    members: &[usize],
    succ: &[Vec<usize>],
    links: &[Link],
    names: &[&str],
) -> Result<Vec<usize>, String> {
    if members.len() == 1 {
        let i = members[0];
        if links.iter().any(|l| l.from == i && l.to == i && l.direct) {
            return Err(format!(
                "algebraic loop: {} feeds its own direct-feedthrough output back to an input; the fixed-step master cannot order it (break the loop with an FMU without direct feedthrough)",
                names[i]
            ));
        }
        return Ok(vec![i]);
    }
    let mut pre: Vec<usize> = Vec::new();
    let mut stack = vec![members[0]];
    while let Some(i) = stack.pop() {
        if pre.contains(&i) {
            continue;
        }
        pre.push(i);
        for &j in succ[i].iter().rev() {
            if members.contains(&j) && !pre.contains(&j) {
                stack.push(j);
            }
        }
    }
    let direct: Vec<(usize, usize)> = links
        .iter()
        .filter(|l| l.direct && members.contains(&l.from) && members.contains(&l.to))
        .map(|l| (l.from, l.to))
        .collect();
    let mut indeg: HashMap<usize, usize> = members.iter().map(|&m| (m, 0)).collect();
    for &(_, b) in &direct {
        *indeg.get_mut(&b).unwrap_or(&mut 0) += 1;
    }
    let mut done = Vec::new();
    let mut left: Vec<usize> = pre.clone();
    while !left.is_empty() {
        let Some(pos) = left.iter().position(|m| indeg[m] == 0) else {
            let names: Vec<&str> = left.iter().map(|&i| names[i]).collect();
            return Err(format!(
                "algebraic loop among {}: every connection around it comes from an output with direct feedthrough (ModelStructure dependencies); the fixed-step master cannot order it (break the loop with an FMU without direct feedthrough)",
                names.join(", ")
            ));
        };
        let m = left.remove(pos);
        for &(a, b) in &direct {
            if a == m {
                if let Some(d) = indeg.get_mut(&b) {
                    *d -= 1;
                }
            }
        }
        done.push(m);
    }
    Ok(done)
}

/// Strongly connected components (Tarjan); returns the group number of each node.
fn tarjan(n: usize, succ: &[Vec<usize>]) -> Vec<usize> {
    struct St<'a> {
        succ: &'a [Vec<usize>],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        group: Vec<usize>,
        groups: usize,
    }
    fn visit(s: &mut St, v: usize) {
        s.index[v] = Some(s.next);
        s.low[v] = s.next;
        s.next += 1;
        s.stack.push(v);
        s.on[v] = true;
        for k in 0..s.succ[v].len() {
            let w = s.succ[v][k];
            match s.index[w] {
                None => {
                    visit(s, w);
                    s.low[v] = s.low[v].min(s.low[w]);
                }
                Some(iw) if s.on[w] => s.low[v] = s.low[v].min(iw),
                _ => {}
            }
        }
        if Some(s.low[v]) == s.index[v] {
            while let Some(w) = s.stack.pop() {
                s.on[w] = false;
                s.group[w] = s.groups;
                if w == v {
                    break;
                }
            }
            s.groups += 1;
        }
    }
    let mut s = St {
        succ,
        index: vec![None; n],
        low: vec![0; n],
        on: vec![false; n],
        stack: vec![],
        next: 0,
        group: vec![0; n],
        groups: 0,
    };
    for v in 0..n {
        if s.index[v].is_none() {
            visit(&mut s, v);
        }
    }
    s.group
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(from: usize, to: usize, direct: bool) -> Link {
        Link {
            from,
            from_vr: 0,
            to,
            to_vr: 0,
            ty: VarType::Real,
            direct,
            label: format!("{from}->{to}"),
        }
    }

    #[test]
    fn orders_the_rths_loop_along_the_connections() {
        // listed: structure, reference, plant, controller; loop s -> c -> p -> s, p -> c
        let names = ["structure", "reference", "plant", "controller"];
        let links = [
            link(0, 3, false),
            link(3, 2, false),
            link(2, 0, false),
            link(2, 3, false),
        ];
        let o = order(&names, &links).unwrap();
        let got: Vec<&str> = o.iter().map(|&i| names[i]).collect();
        assert_eq!(got, ["structure", "controller", "plant", "reference"]);
    }

    #[test]
    fn feeds_forward_chains_in_topological_order() {
        let names = ["c", "b", "a"];
        let links = [link(2, 1, false), link(1, 0, false)];
        assert_eq!(order(&names, &links).unwrap(), vec![2, 1, 0]);
    }

    #[test]
    fn direct_feedthrough_runs_forward_and_a_direct_loop_is_refused() {
        // loop a -> b -> a; b -> a is direct, so b must run before a
        let names = ["a", "b"];
        assert_eq!(
            order(&names, &[link(0, 1, false), link(1, 0, true)]).unwrap(),
            vec![1, 0]
        );
        let e = order(&names, &[link(0, 1, true), link(1, 0, true)]).unwrap_err();
        assert!(e.contains("algebraic loop among a, b"), "{e}");
        assert!(order(&["x"], &[link(0, 0, true)])
            .unwrap_err()
            .contains("algebraic loop"));
    }
}
