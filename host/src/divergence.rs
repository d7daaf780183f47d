//! Divergence: a Real output that is NaN or infinite is not passed on to the inputs it feeds
//! (the response diverged); the run stops at the step that produced it.

/// Whether `x` is a diverged value (NaN or +/-inf).
pub fn diverged(x: f64) -> bool {
    !x.is_finite()
}

/// The message of a diverged output; `at` names the FMU, the time and the step.
pub fn message(at: &str, name: &str, x: f64) -> String {
    format!(
        "{at}: output {name} is {x}; the response diverged and a non-finite value is not passed \
         on (check the FMU's parameters and inputs)"
    )
}
