//! A system ready to run: the FMUs of an SSP description loaded and checked, connections
//! resolved to value references, parameter values typed, and the Gauss-Seidel order derived
//! from the connection graph (crate::execution_order).

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use model_description::{Causality, Variability};

use crate::error::Error;
use crate::execution_order::{self, Edge};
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
    pub fn load(desc: SystemDescription) -> Result<System, Error> {
        let file = desc.file.display().to_string();
        let mut cache: HashMap<PathBuf, Arc<Fmu>> = HashMap::new();
        let mut components = Vec::new();
        for c in &desc.components {
            if components.iter().any(|x: &Component| x.name == c.name) {
                return Err(Error::system(
                    &desc.file,
                    format!(
                        "{file}: two components are named {:?}; names must be unique",
                        c.name
                    ),
                ));
            }
            let key = std::fs::canonicalize(&c.source).unwrap_or_else(|_| c.source.clone());
            let fmu = match cache.get(&key) {
                Some(f) if !f.info.can_be_instantiated_only_once_per_process => f.clone(),
                _ => {
                    let f = Arc::new(
                        Fmu::load(&c.source)
                            .map_err(|e| e.context(format!("component {:?} of {file}", c.name)))?,
                    );
                    cache.insert(key, f.clone());
                    f
                }
            };
            for con in &c.connectors {
                let v = fmu.variable(&con.name).map_err(|e| {
                    Error::system(
                        &desc.file,
                        format!("{file}: connector {}.{}: {e}", c.name, con.name),
                    )
                })?;
                if let Some(t) = con.ty {
                    let vt = v.ty;
                    if t != vt {
                        return Err(Error::system(&desc.file, format!(
                            "{file}: connector {}.{} is declared {} but the FMU's variable is {}; fix the connector type",
                            c.name,
                            con.name,
                            t.name(),
                            vt.name()
                        )));
                    }
                }
            }
            let mut comp = Component {
                name: c.name.clone(),
                fmu,
                parameters: Vec::new(),
            };
            for (name, value) in &c.parameters {
                comp.set(name, value.clone()).map_err(|e| {
                    Error::system(
                        &desc.file,
                        format!("{file}: parameter binding of {}: {e}", c.name),
                    )
                })?;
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
                    Error::system(
                        &desc.file,
                        format!("{file}: connection {label}: there is no component {n:?}"),
                    )
                })
            };
            let (from, to) = (find(&con.start_element)?, find(&con.end_element)?);
            let (ff, tf) = (&components[from].fmu, &components[to].fmu);
            let sv = ff.variable(&con.start_connector).map_err(|e| {
                Error::system(&desc.file, format!("{file}: connection {label}: {e}"))
            })?;
            let ev = tf.variable(&con.end_connector).map_err(|e| {
                Error::system(&desc.file, format!("{file}: connection {label}: {e}"))
            })?;
            if sv.causality != Causality::Output {
                return Err(Error::system(&desc.file, format!(
                    "{file}: connection {label}: {}.{} is a {:?} variable, not an output; a connection starts at an output",
                    con.start_element, con.start_connector, sv.causality
                )));
            }
            if ev.causality != Causality::Input {
                return Err(Error::system(&desc.file, format!(
                    "{file}: connection {label}: {}.{} is a {:?} variable, not an input; a connection ends at an input",
                    con.end_element, con.end_connector, ev.causality
                )));
            }
            let (st, et) = (sv.ty, ev.ty);
            if st != et {
                return Err(Error::system(&desc.file, format!(
                    "{file}: connection {label}: type mismatch, {} output to {} input; connect variables of the same type",
                    st.name(),
                    et.name()
                )));
            }
            if let Some(prev) = links
                .iter()
                .find(|l| l.to == to && l.to_vr == ev.value_reference)
            {
                return Err(Error::system(
                    &desc.file,
                    format!(
                        "{file}: input {}.{} is connected twice ({} and {label})",
                        con.end_element, con.end_connector, prev.label
                    ),
                ));
            }
            links.push(Link {
                from,
                from_vr: sv.value_reference,
                to,
                to_vr: ev.value_reference,
                ty: st,
                direct: sv.depends_on_input,
                label,
            });
        }
        let names: Vec<&str> = components.iter().map(|c| c.name.as_str()).collect();
        let edges: Vec<Edge> = links
            .iter()
            .map(|l| Edge {
                from: l.from,
                to: l.to,
                direct: l.direct,
            })
            .collect();
        let order = execution_order::order(&names, &edges)
            .map_err(|e| Error::system(&desc.file, e.to_string()))?;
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

    /// A system of one FMU alone (as [`crate::simulate()`] runs an FMU), its instance named
    /// after its model identifier.
    pub fn single(path: &std::path::Path) -> Result<System, Error> {
        let fmu = Arc::new(Fmu::load(path)?);
        let name = fmu.model_identifier.clone();
        let de = fmu.info.default_experiment.clone().unwrap_or_default();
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
    pub fn component(&self, name: &str) -> Result<usize, Error> {
        self.components
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| Error::Instance {
                instance: name.to_string(),
                message: format!(
                    "system {} has no instance {name:?}; it has {}",
                    self.file.display(),
                    self.components
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }

    /// Apply `INSTANCE.VARIABLE=VALUE` (the value parsed by the variable's type); the error
    /// is an [`Error::StartValue`] that shows the assignment.
    pub fn set_text(&mut self, assignment: &str) -> Result<(), Error> {
        let fail =
            |instance: Option<&str>, variable: Option<&str>, message: String| Error::StartValue {
                assignment: assignment.to_string(),
                instance: instance.map(str::to_string),
                variable: variable.map(str::to_string),
                message,
            };
        let (lhs, value) = assignment
            .split_once('=')
            .ok_or_else(|| fail(None, None, "expected INSTANCE.VARIABLE=VALUE".to_string()))?;
        let (inst, var) = lhs.trim().split_once('.').ok_or_else(|| {
            fail(
                None,
                None,
                "expected INSTANCE.VARIABLE=VALUE (no instance name before a dot)".to_string(),
            )
        })?;
        let i = self
            .component(inst)
            .map_err(|e| fail(Some(inst), Some(var), e.to_string()))?;
        self.components[i]
            .set_text(var, value)
            .map_err(|e| fail(Some(inst), Some(var), e.to_string()))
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
        Value::parse(v.ty, v.start.as_deref()?).ok()
    }

    /// The String value `instance.variable` will start with (see [`System::value_of`]); None
    /// when there is no such variable or it is not a String.
    pub fn text_of(&self, instance: &str, variable: &str) -> Option<String> {
        match self.value_of(instance, variable)? {
            Value::String(s) => Some(s),
            _ => None,
        }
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
    pub fn set(&mut self, variable: &str, value: Value) -> Result<(), Error> {
        let v = self.fmu.variable(variable)?;
        let ty = v.ty;
        if !matches!(v.causality, Causality::Parameter | Causality::Input)
            || v.variability == Variability::Constant
        {
            return Err(Error::variable(
                &self.name,
                variable,
                format!(
                    "{}.{variable} is a {:?} {:?} variable; only parameters and inputs can be set",
                    self.name, v.variability, v.causality
                ),
            ));
        }
        let value = match (ty, value) {
            (VarType::Real, Value::Integer(i)) => Value::Real(i as f64),
            (t, v) if v.var_type() == t => v,
            (t, v) => {
                return Err(Error::variable(
                    &self.name,
                    variable,
                    format!(
                        "{}.{variable} is {}, the value {v} is {}",
                        self.name,
                        t.name(),
                        v.var_type().name()
                    ),
                ));
            }
        };
        let vr = v.value_reference;
        self.parameters.push((vr, variable.to_string(), value));
        Ok(())
    }

    /// Set from text, parsed as the variable's type.
    pub fn set_text(&mut self, variable: &str, text: &str) -> Result<(), Error> {
        let v = self.fmu.variable(variable)?;
        let value = Value::parse(v.ty, text).map_err(|e| {
            Error::variable(
                &self.name,
                variable,
                format!("{}.{variable}: {e}", self.name),
            )
        })?;
        self.set(variable, value)
    }
}
