//! A check of the declared initial dependencies against the model's code, for the FMUs' tests:
//! ModelStructure/InitialUnknowns says which inputs each initial output is computed from
//! ([`crate::Var::initially_from`]); a host builds its initialization graph from it, so an
//! undeclared dependency hides an algebraic loop and a spurious one reports a loop that is not
//! there.
//!
//! The rule tested: initialize the model with every input at its start value, then once per
//! Real input with that input moved (by `1e-3 (1 + |start|)`, kept inside min/max); every
//! output whose initial value changes must list that input.

use crate::model::{Context, Model, Values};
use crate::variables::{Causality, Value, VarType};

/// The (output, input) pairs of `M`, with the parameters `configure` sets, where the output's
/// initial value follows the input but does not declare it; empty when the declarations are
/// true. An error of initialization is returned as is.
pub fn undeclared_initial_dependencies<M: Model>(
    ctx: &Context,
    configure: &dyn Fn(&mut Values),
) -> crate::Result<Vec<(String, String)>> {
    let spec = M::spec();
    let fresh = || {
        let mut v = Values::from_spec(&spec);
        configure(&mut v);
        v
    };
    let initial = |vars: &mut Values| -> crate::Result<()> { M::build(vars, ctx).map(|_| ()) };
    let mut base = fresh();
    initial(&mut base)?;
    let mut undeclared = Vec::new();
    for input in spec
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input && v.ty == VarType::Real)
    {
        let Some(&Value::Real(start)) = base.get(input.vr) else {
            continue;
        };
        let mut moved = start + 1e-3 * (1.0 + start.abs());
        if input.max.is_some_and(|max| moved > max) {
            moved = start - 1e-3 * (1.0 + start.abs());
        }
        let mut vars = fresh();
        vars.put(input.vr, Value::Real(moved));
        initial(&mut vars)?;
        for out in spec
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
        {
            if vars.get(out.vr) != base.get(out.vr) && !out.init_inputs.contains(&input.vr) {
                undeclared.push((out.name.clone(), input.name.clone()));
            }
        }
    }
    Ok(undeclared)
}
