//! The variable table an FMU declares once: names, value references, causality, variability,
//! initial, start, unit and description. It is what the layer serves through fmi2Get/Set and
//! fmi3Get/Set and what generates both modelDescription.xml files (FMI 2.0 and 3.0), so
//! nothing is written twice.
//!
//! Value references are dense and unique across all types: variable `vr` is stored at index
//! `vr` of [`Values`](crate::Values). [`variables!`](crate::variables) numbers them in
//! declaration order; the layer checks the table again when it builds it.

pub use model_description::{Causality, Initial, Value, VarType, Variability};

use crate::handles::Handle;

/// One scalar variable of an FMU, built from its handle with chained setters:
/// `Var::of(SCALE).parameter().start(0.8).unit("1").doc("ground motion scale")` (what
/// [`variables!`](crate::variables) writes for `SCALE: Real = "scale".parameter()...`).
#[derive(Clone, Debug)]
pub struct Var {
    pub vr: u32,
    pub name: String,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` lets the standard's default apply for this causality/variability.
    pub initial: Option<Initial>,
    /// Start value; required for inputs and parameters, forbidden for calculated outputs.
    pub start: Option<Value>,
    pub unit: Option<String>,
    pub description: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Outputs: the inputs whose values at initialization the initial value is computed from
    /// (ModelStructure/InitialUnknowns lists these and every parameter).
    pub init_inputs: Vec<u32>,
    /// Binary: the MIME type of the bytes (FMI 3.0 `mimeType`; None: application/octet-stream).
    pub mime_type: Option<String>,
    /// Binary: the most bytes a value may have (FMI 3.0 `maxSize`; a longer set is refused).
    pub max_size: Option<usize>,
    /// An Integer parameter that names the value of a String parameter by number (its value
    /// reference and the names, 1 = the first; [`Var::number_of`]).
    pub number_of: Option<(u32, Vec<String>)>,
}

impl Var {
    /// The variable of a handle: its value reference, name and type (continuous if Real,
    /// else discrete; local until a causality is chosen).
    pub fn of<H: Handle>(h: H) -> Var {
        let ty = H::TYPE;
        Var {
            vr: h.vr(),
            name: h.name().to_string(),
            ty,
            causality: Causality::Local,
            variability: if ty == VarType::Real {
                Variability::Continuous
            } else {
                Variability::Discrete
            },
            initial: None,
            start: None,
            unit: None,
            description: String::new(),
            min: None,
            max: None,
            init_inputs: Vec::new(),
            mime_type: None,
            max_size: None,
            number_of: None,
        }
    }
    /// Apply a function of the FMU's own (a group of setters several variables share).
    pub fn with(self, f: impl FnOnce(Var) -> Var) -> Var {
        f(self)
    }
    /// Causality parameter, variability fixed (set before initialization ends).
    pub fn parameter(mut self) -> Var {
        self.causality = Causality::Parameter;
        self.variability = Variability::Fixed;
        self
    }
    /// Variability tunable: a parameter that may also be set between steps.
    pub fn tunable(mut self) -> Var {
        self.variability = Variability::Tunable;
        self
    }
    /// Causality input (a start value is required: [`Var::start`]).
    pub fn input(mut self) -> Var {
        self.causality = Causality::Input;
        self
    }
    /// Causality output, computed by the model.
    pub fn output(mut self) -> Var {
        self.causality = Causality::Output;
        self
    }
    /// Variability discrete (for Real outputs that change only at communication points).
    pub fn discrete(mut self) -> Var {
        self.variability = Variability::Discrete;
        self
    }
    /// Start value; its type must match the variable's.
    pub fn start(mut self, v: impl Into<Value>) -> Var {
        self.start = Some(v.into());
        self
    }
    /// Unit name (for example `m`, `rad`, `N`, `N.m`, `mm`, `V`, `m/s2`).
    pub fn unit(mut self, u: &str) -> Var {
        self.unit = Some(u.to_string());
        self
    }
    /// Human-readable description.
    pub fn doc(mut self, d: &str) -> Var {
        self.description = d.to_string();
        self
    }
    /// Explicit `initial` attribute.
    pub fn initial(mut self, i: Initial) -> Var {
        self.initial = Some(i);
        self
    }
    /// Lower bound (Real/Integer), written to modelDescription.xml and checked on set.
    pub fn min(mut self, v: f64) -> Var {
        self.min = Some(v);
        self
    }
    /// Upper bound (Real/Integer), written to modelDescription.xml and checked on set.
    pub fn max(mut self, v: f64) -> Var {
        self.max = Some(v);
        self
    }
    /// The MIME type of a Binary variable's bytes (`image/x-grey8`, ...).
    pub fn mime_type(mut self, m: &str) -> Var {
        self.mime_type = Some(m.to_string());
        self
    }
    /// The most bytes a Binary value may have; fmi3SetBinary refuses longer ones.
    pub fn max_size(mut self, n: usize) -> Var {
        self.max_size = Some(n);
        self
    }
    /// This Integer parameter is the String parameter `of` by number, for hosts whose SSP
    /// import binds no Strings (OMSimulator): k in 1..=n is `names[k - 1]`, 0 a value of `of`
    /// that is none of the names (a record file). The layer keeps the two in step: setting
    /// either sets both, the last set wins; the start is the number of `of`'s start. Sets the
    /// bounds [0, n] and the description (which lists the numbers: "1 = a, 2 = b").
    pub fn number_of(mut self, of: crate::Str, names: &[&str]) -> Var {
        let list: Vec<String> = names.iter().map(|n| n.to_string()).collect();
        let numbered: Vec<String> = list
            .iter()
            .enumerate()
            .map(|(k, n)| format!("{} = {n}", k + 1))
            .collect();
        self.description = format!(
            "{} as a number, for hosts that bind no String parameters (OMSimulator): {} (0: another value of {}); setting either sets both",
            of.name(),
            numbered.join(", "),
            of.name()
        );
        self.min = Some(0.0);
        self.max = Some(list.len() as f64);
        self.number_of = Some((of.vr(), list));
        self
    }
    /// An output's initial value is computed from these inputs, besides the parameters
    /// ([`Var::init_inputs`]).
    pub fn initially_from<H: Handle>(mut self, inputs: &[H]) -> Var {
        self.init_inputs = inputs.iter().map(|h| h.vr()).collect();
        self
    }
}
