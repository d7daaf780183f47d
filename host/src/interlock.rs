//! The safety interlock on Real outputs: each one has an allowed range [lo, hi], the
//! [min, max] its FMU declares (its safe operating range: an actuator stroke, a force, a
//! command voltage; +/-inf where it declares none) narrowed by the [`Limit`]s that name it;
//! a finite value outside that range stops the run as a lab's interlock would stop the test.
//! (A value that is not finite is a divergence, crate::divergence, not an interlock.)

use model_description::Causality;
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::fmu::{Fmu, VarType};
use crate::system::System;

/// A user's interlock on one Real output: the run stops when it leaves [lo, hi].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limit {
    pub instance: String,
    pub variable: String,
    pub lo: f64,
    pub hi: f64,
}

/// The allowed range of each Real output of each instance of a system: `ranges[i][j]` is
/// that of the j-th of the value references `outputs[i]`.
pub struct Ranges(Vec<Vec<(f64, f64)>>);

impl Ranges {
    /// The declared ranges of `outputs[i]` (value references of instance i's Real outputs),
    /// narrowed by `limits`; an [`Error::Limit`] when a limit names no instance or no Real
    /// output.
    pub fn of(sys: &System, outputs: &[&[u32]], limits: &[Limit]) -> Result<Ranges, Error> {
        let fail = |l: &Limit, message: String| Error::Limit {
            instance: l.instance.clone(),
            variable: l.variable.clone(),
            message,
        };
        if let Some(l) = limits
            .iter()
            .find(|l| !sys.components.iter().any(|c| c.name == l.instance))
        {
            return Err(fail(
                l,
                format!("there is no instance {:?} in the system", l.instance),
            ));
        }
        let mut all = Vec::with_capacity(outputs.len());
        for (vrs, c) in outputs.iter().zip(&sys.components) {
            let mut ranges: Vec<(f64, f64)> =
                vrs.iter().map(|&vr| declared_range(&c.fmu, vr)).collect();
            for l in limits.iter().filter(|l| l.instance == c.name) {
                let vr = c
                    .fmu
                    .variables_with(Causality::Output)
                    .into_iter()
                    .find(|v| v.name == l.variable && v.ty == VarType::Real)
                    .map(|v| v.value_reference)
                    .ok_or_else(|| {
                        fail(l, format!("{} has no Real output {:?}", c.name, l.variable))
                    })?;
                if let Some(j) = vrs.iter().position(|&o| o == vr) {
                    let r = &mut ranges[j];
                    *r = (r.0.max(l.lo), r.1.min(l.hi));
                }
            }
            all.push(ranges);
        }
        Ok(Ranges(all))
    }

    /// The allowed ranges of instance `i`'s Real outputs.
    pub fn of_instance(&self, i: usize) -> &[(f64, f64)] {
        &self.0[i]
    }
}

/// Whether `x` is outside `[lo, hi]` (NaN is outside no range: it is a divergence).
pub fn trips(x: f64, (lo, hi): (f64, f64)) -> bool {
    x < lo || x > hi
}

/// The message of a tripped interlock; `at` names the FMU, the time and the step.
pub fn message(at: &str, name: &str, unit: &str, x: f64, (lo, hi): (f64, f64)) -> String {
    format!(
        "{at}: interlock: output {name} = {x} {unit} passed its limit [{lo}, {hi}] {unit}; the \
         run is stopped as a lab's interlock would stop the test"
    )
}

/// The [min, max] an FMU declares for the Real variable `vr` (its safe operating range).
fn declared_range(fmu: &Fmu, vr: u32) -> (f64, f64) {
    fmu.by_reference(vr, VarType::Real)
        .map_or((f64::NEG_INFINITY, f64::INFINITY), |v| {
            (
                v.min.unwrap_or(f64::NEG_INFINITY),
                v.max.unwrap_or(f64::INFINITY),
            )
        })
}
