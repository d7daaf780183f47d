//! Parameters set for one run of the loop only: the plant's parameters are put back as they
//! were after it (plant.trial for a trial, plant.events_file for the nominal trial's events,
//! plant.tracker for `--compare-tracker`'s rerun), whether the run succeeded or not.

use marths_host::System;

/// Run `f` on `sys` and put the parameters of component `plant` (None: no plant, nothing to
/// keep) back as they were before it, whatever `f` set.
pub fn kept<T>(sys: &mut System, plant: Option<usize>, f: impl FnOnce(&mut System) -> T) -> T {
    let saved = plant.map(|p| (p, sys.components[p].parameters.clone()));
    let out = f(sys);
    if let Some((p, parameters)) = saved {
        sys.components[p].parameters = parameters;
    }
    out
}
