//! The checks on an instance's outputs after each read, and the place a mid-run message names.
//!
//! Rule: a Real output that diverged (crate::divergence) or left its interlock range
//! (crate::interlock) stops the run, the instance's first such output named in the error; a
//! mid-run message names its instance as `FMU NAME (FILE) at WHEN`.

use super::wiring::Io;
use crate::divergence;
use crate::error::Error;
use crate::fmu::VarType;
use crate::interlock;
use crate::system::System;

/// Where a message is about: `FMU NAME (FILE) at WHEN`.
pub(super) fn site(sys: &System, i: usize, at: &str) -> String {
    format!(
        "FMU {} ({}) at {at}",
        sys.components[i].name,
        sys.components[i].fmu.source.display()
    )
}

/// The first Real output of instance `i` that diverged (crate::divergence) or tripped its
/// interlock (crate::interlock), as the message that stops the run; None when all are fine.
pub(super) fn check_outputs(
    sys: &System,
    i: usize,
    io: &Io,
    range: &[(f64, f64)],
    t: f64,
    at: &dyn Fn() -> String,
) -> Option<Error> {
    let j = io
        .real
        .iter()
        .zip(range)
        .position(|(&x, &r)| divergence::diverged(x) || interlock::trips(x, r))?;
    let c = &sys.components[i];
    let vr = io.out_real[j];
    let var = c.fmu.by_reference(vr, VarType::Real);
    let name = var.map_or_else(|| format!("with value reference {vr}"), |v| v.name.clone());
    let x = io.real[j];
    let at = site(sys, i, &at());
    let message = if divergence::diverged(x) {
        divergence::message(&at, &name, x)
    } else {
        let unit = var.and_then(|v| v.unit.clone()).unwrap_or_default();
        interlock::message(&at, &name, &unit, x, range[j])
    };
    Some(Error::Output {
        instance: c.name.clone(),
        variable: name,
        time: Some(t),
        value: x,
        message,
    })
}
