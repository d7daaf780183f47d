//! Fixed-step co-simulation of a [`System`] (FMI 2.0 section 4.2.2, the master's loop).
//!
//! Communication points t_n = t0 + n h (computed, never accumulated), n = 0..N with
//! N = floor((t_stop - t0) / h + 1e-9). Initialization: fmi2SetupExperiment(t0, t_stop),
//! parameters and input start values set, fmi2EnterInitializationMode and
//! fmi2ExitInitializationMode on every instance in execution order, outputs read at t0.
//! Each step:
//! - Gauss-Seidel (default): for each instance in execution order, set its connected inputs
//!   from the latest outputs, fmi2DoStep(t_n, h), read its outputs; an upstream instance's new
//!   outputs reach a downstream one in the same step, a feedback connection one step later.
//! - Jacobi: set every instance's inputs from the outputs at t_n, step all, read all.
//!
//! One row is recorded at t0 and after every step: time, then every Real/Integer/Boolean
//! output of every component in .ssd order and variable order (Boolean as 0/1). A failing
//! call stops the run; the rows recorded so far are kept and the error says which instance,
//! which call, at what time.
//!
//! A paced run ([`Config::pace`]) waits for each step's wall-clock release (crate::pacing) with
//! the rights of crate::realtime_rights held from instantiation to the end of the loop, and
//! reports its
//! deadlines (crate::deadline_report); the values it computes are those of an unpaced run.

use std::time::Instant;

use model_description::Causality;

use crate::deadline_report::DeadlineReport;
use crate::fmu::instance::CallError;
use crate::fmu::{Instance, VarType};
use crate::monotonic_clock::MonotonicClock;
use crate::pacing::{Next, OnOverrun, Pacer};
use crate::realtime_rights;
pub use crate::recording::Recording;
use crate::system::System;

/// How results columns are named.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Naming {
    /// `INSTANCE.VARIABLE` (systems).
    Prefixed,
    /// `VARIABLE` (a single FMU, as `fmpy simulate` writes).
    Plain,
}

/// Settings of one simulation run.
pub struct Config<'a> {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub jacobi: bool,
    /// Pace the steps to the wall clock (None: as fast as they go).
    pub pace: Option<Pace<'a>>,
    pub naming: Naming,
    /// Print the FMUs' warnings and errors to stderr as they come.
    pub echo_log: bool,
    /// Called after each step with the number of steps done.
    pub progress: Option<&'a (dyn Fn(u64) + Sync)>,
    /// Interlock limits set by the user, on top of the ranges the FMUs declare.
    pub limits: &'a [Limit],
}

/// A user's interlock on one Real output: the run stops when it leaves [lo, hi]
/// (`--limit plant.load1=25000` is symmetric, `--limit plant.load1=-1000:25000` is not).
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    pub instance: String,
    pub variable: String,
    pub lo: f64,
    pub hi: f64,
}

impl Limit {
    /// Parse `INSTANCE.OUTPUT=MAX` (|value| <= MAX) or `INSTANCE.OUTPUT=MIN:MAX`.
    pub fn parse(text: &str) -> Result<Limit, String> {
        let bad = |why: &str| {
            format!("--limit {text:?}: {why}; write INSTANCE.OUTPUT=MAX or INSTANCE.OUTPUT=MIN:MAX")
        };
        let (name, range) = text.split_once('=').ok_or_else(|| bad("no '='"))?;
        let (instance, variable) = name
            .split_once('.')
            .ok_or_else(|| bad("no INSTANCE. before the output"))?;
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| !x.is_nan())
                .ok_or_else(|| bad("not a number"))
        };
        let (lo, hi) = match range.split_once(':') {
            Some((a, b)) => (num(a)?, num(b)?),
            None => {
                let m = num(range)?;
                (-m.abs(), m.abs())
            }
        };
        if lo > hi {
            return Err(bad("MIN is above MAX"));
        }
        Ok(Limit {
            instance: instance.to_string(),
            variable: variable.to_string(),
            lo,
            hi,
        })
    }
}

/// How a paced run is paced (crate::pacing).
#[derive(Clone, Copy)]
pub struct Pace<'a> {
    /// Real-time factor target (1 = wall clock).
    pub rtf: f64,
    pub on_overrun: OnOverrun,
    /// Spin before each deadline [ns] (crate::monotonic_clock).
    pub spin_ns: u64,
    /// SCHED_FIFO priority and CPU asked for the loop thread.
    pub rights: realtime_rights::Request,
    /// Called every 256 steps with (steps done, deadlines missed, worst release lateness [us]).
    pub live: Option<&'a (dyn Fn(u64, u64, f64) + Sync)>,
}

/// The deadline report of a paced run.
pub type Pacing = DeadlineReport;

/// What a run produced: the rows up to the end or to the failing step.
pub struct Outcome {
    pub recording: Recording,
    /// The mid-run error, if the run stopped early.
    pub error: Option<String>,
    pub wall_s: f64,
    pub steps: u64,
    pub pacing: Option<Pacing>,
}

/// Number of steps of a run from `start` to `stop` with step `h`.
pub fn step_count(start: f64, stop: f64, h: f64) -> u64 {
    (((stop - start) / h) + 1e-9).floor().max(0.0) as u64
}

/// Values moved for one instance: which outputs to read, which inputs to set from where.
#[derive(Default)]
struct Io {
    out_real: Vec<u32>,
    out_int: Vec<u32>,
    out_bool: Vec<u32>,
    out_str: Vec<u32>,
    real: Vec<f64>,
    /// declared [min, max] of each Real output (the FMU's safe range; +/-inf if none)
    real_range: Vec<(f64, f64)>,
    int: Vec<i32>,
    boolean: Vec<bool>,
    string: Vec<String>,
    /// connected inputs per type
    in_real: Inputs,
    in_int: Inputs,
    in_bool: Inputs,
    in_str: Inputs,
    /// recorded outputs: (type, slot)
    rec: Vec<(VarType, usize)>,
}

/// The connected inputs of one type of an instance: set in one call with `vrs`, the values
/// taken from `from` = (source instance, slot in the source's output vector), in order.
#[derive(Default)]
struct Inputs {
    vrs: Vec<u32>,
    from: Vec<(usize, usize)>,
}

impl Inputs {
    fn push(&mut self, vr: u32, source: usize, slot: usize) {
        self.vrs.push(vr);
        self.from.push((source, slot));
    }
}

fn slot(list: &mut Vec<u32>, vr: u32) -> usize {
    match list.iter().position(|&v| v == vr) {
        Some(i) => i,
        None => {
            list.push(vr);
            list.len() - 1
        }
    }
}

fn call_error(sys: &System, i: usize, e: CallError, at: &str) -> String {
    format!(
        "FMU {} ({}) at {at}: {e}",
        sys.components[i].name,
        sys.components[i].fmu.source.display()
    )
}

/// Run `sys` with `cfg`. An error before the first step (instantiation, parameters,
/// initialization) is `Err`; an error while stepping ends the run with `Outcome::error`.
pub fn run(sys: &System, cfg: &Config) -> Result<Outcome, String> {
    run_recycling(sys, cfg, Vec::new())
}

/// [`run`], recording into `buffer` (the `data` of an earlier recording no longer needed):
/// its memory is already mapped, so a run of trials does not pay the page faults of a fresh
/// allocation each time.
pub fn run_recycling(sys: &System, cfg: &Config, buffer: Vec<f64>) -> Result<Outcome, String> {
    if cfg.step.is_nan() || cfg.step <= 0.0 || !cfg.step.is_finite() {
        return Err(format!("step size {} must be a positive number", cfg.step));
    }
    if cfg.stop.is_nan() || cfg.start.is_nan() || cfg.stop < cfg.start {
        return Err(format!(
            "stop time {} is before start time {}",
            cfg.stop, cfg.start
        ));
    }
    if let Some(l) = cfg
        .limits
        .iter()
        .find(|l| !sys.components.iter().any(|c| c.name == l.instance))
    {
        return Err(format!(
            "--limit {}.{}: there is no instance {:?} in the system",
            l.instance, l.variable, l.instance
        ));
    }
    let n = sys.components.len();
    let mut io: Vec<Io> = (0..n).map(|_| Io::default()).collect();
    let mut columns = vec!["time".to_string()];
    for (i, c) in sys.components.iter().enumerate() {
        for v in c.fmu.variables_with(Causality::Output) {
            let ty = VarType::of(v);
            let vr = v.value_reference;
            let io = &mut io[i];
            let s = match ty {
                VarType::Real => slot(&mut io.out_real, vr),
                VarType::Integer => slot(&mut io.out_int, vr),
                VarType::Boolean => slot(&mut io.out_bool, vr),
                VarType::String => {
                    slot(&mut io.out_str, vr);
                    continue;
                }
            };
            io.rec.push((ty, s));
            columns.push(match cfg.naming {
                Naming::Prefixed => format!("{}.{}", c.name, v.name),
                Naming::Plain => v.name.clone(),
            });
        }
    }
    for l in &sys.links {
        let s = match l.ty {
            VarType::Real => slot(&mut io[l.from].out_real, l.from_vr),
            VarType::Integer => slot(&mut io[l.from].out_int, l.from_vr),
            VarType::Boolean => slot(&mut io[l.from].out_bool, l.from_vr),
            VarType::String => slot(&mut io[l.from].out_str, l.from_vr),
        };
        let target = &mut io[l.to];
        match l.ty {
            VarType::Real => target.in_real.push(l.to_vr, l.from, s),
            VarType::Integer => target.in_int.push(l.to_vr, l.from, s),
            VarType::Boolean => target.in_bool.push(l.to_vr, l.from, s),
            VarType::String => target.in_str.push(l.to_vr, l.from, s),
        }
    }
    for (x, c) in io.iter_mut().zip(&sys.components) {
        x.real_range = x
            .out_real
            .iter()
            .map(|&vr| declared_range(&c.fmu.description, vr))
            .collect();
        for l in cfg.limits.iter().filter(|l| l.instance == c.name) {
            let vr = c
                .fmu
                .description
                .variables_with(Causality::Output)
                .find(|v| v.name == l.variable && VarType::of(v) == VarType::Real)
                .map(|v| v.value_reference)
                .ok_or_else(|| {
                    format!(
                        "--limit {}.{}: {} has no Real output {:?}",
                        l.instance, l.variable, c.name, l.variable
                    )
                })?;
            if let Some(j) = x.out_real.iter().position(|&o| o == vr) {
                let r = &mut x.real_range[j];
                *r = (r.0.max(l.lo), r.1.min(l.hi));
            }
        }
        x.real = vec![0.0; x.out_real.len()];
        x.int = vec![0; x.out_int.len()];
        x.boolean = vec![false; x.out_bool.len()];
        x.string = vec![String::new(); x.out_str.len()];
    }

    let period_ns = match &cfg.pace {
        Some(p) => Some(crate::pacing::period_ns(cfg.step, p.rtf)?),
        None => None,
    };
    if let Some(p) = &cfg.pace {
        realtime_rights::check(&p.rights)?;
    }
    // memory and priority before the FMUs start their threads (which inherit the priority),
    // the pinning when the loop starts (crate::realtime_rights); all held until the run returns
    let mut granted = cfg.pace.as_ref().map(|p| {
        realtime_rights::acquire(&realtime_rights::Request {
            cpu: None,
            ..p.rights
        })
    });

    // Instantiate in .ssd order, initialize in execution order.
    let mut inst: Vec<Instance> = Vec::with_capacity(n);
    for c in &sys.components {
        let mut i = Instance::new(c.fmu.clone(), &c.name, cfg.echo_log, false)?;
        let at = "setup";
        i.setup_experiment(cfg.start, Some(cfg.stop))
            .map_err(|e| format!("instance {:?}: {e} ({at})", c.name))?;
        for (vr, name, value) in &c.parameters {
            i.set_value(*vr, value)
                .map_err(|e| format!("instance {:?}: setting {name} = {value}: {e}", c.name))?;
        }
        inst.push(i);
    }
    let t0 = format!("initialization (t = {} s)", cfg.start);
    for &i in &sys.order {
        inst[i]
            .enter_initialization_mode()
            .map_err(|e| call_error(sys, i, e, &t0))?;
    }
    for &i in &sys.order {
        inst[i]
            .exit_initialization_mode()
            .map_err(|e| call_error(sys, i, e, &t0))?;
    }
    for &i in &sys.order {
        read_outputs(&mut inst[i], &mut io[i]).map_err(|e| call_error(sys, i, e, &t0))?;
        if let Some(e) = non_finite(sys, i, &io[i], &|| t0.clone()) {
            return Err(e);
        }
    }

    let steps = step_count(cfg.start, cfg.stop, cfg.step);
    let mut rec = Recording::reusing(buffer, columns, steps as usize + 1);
    record(&mut rec, cfg.start, &io);
    if let Some(g) = granted.as_mut() {
        g.pin(cfg.pace.as_ref().and_then(|p| p.rights.cpu));
    }
    let begin = Instant::now();
    let mut pacer = cfg.pace.as_ref().zip(period_ns).map(|(p, period)| {
        Pacer::start(
            MonotonicClock::new(p.spin_ns),
            period,
            cfg.start,
            cfg.step,
            steps,
            p.on_overrun,
        )
    });
    let mut error = None;
    let mut done = 0;
    let mut scratch = Scratch::default();
    'steps: for k in 0..steps {
        let t = cfg.start + k as f64 * cfg.step;
        let at = || format!("t = {t} s (step {k}, h = {} s)", cfg.step);
        if cfg.jacobi {
            for &i in &sys.order {
                if let Err(e) = set_inputs(&mut inst[i], &io, i, &mut scratch) {
                    error = Some(call_error(sys, i, e, &at()));
                    break 'steps;
                }
            }
            for &i in &sys.order {
                if let Err(e) = inst[i].do_step(t, cfg.step) {
                    error = Some(call_error(sys, i, e, &at()));
                    break 'steps;
                }
            }
            for &i in &sys.order {
                if let Err(e) = read_outputs(&mut inst[i], &mut io[i]) {
                    error = Some(call_error(sys, i, e, &at()));
                    break 'steps;
                }
                if let Some(e) = non_finite(sys, i, &io[i], &at) {
                    error = Some(e);
                    break 'steps;
                }
            }
        } else {
            for &i in &sys.order {
                let r = set_inputs(&mut inst[i], &io, i, &mut scratch)
                    .and_then(|_| inst[i].do_step(t, cfg.step))
                    .and_then(|_| read_outputs(&mut inst[i], &mut io[i]));
                if let Err(e) = r {
                    error = Some(call_error(sys, i, e, &at()));
                    break 'steps;
                }
                if let Some(e) = non_finite(sys, i, &io[i], &at) {
                    error = Some(e);
                    break 'steps;
                }
            }
        }
        done = k + 1;
        record(&mut rec, cfg.start + done as f64 * cfg.step, &io);
        if let Some(p) = cfg.progress {
            p(done);
        }
        if let Some(p) = pacer.as_mut() {
            if let Next::Stop(m) = p.end_step(k) {
                error = Some(format!(
                    "deadline missed at step {} (t = {} s): it ended {:.1} us after its \
                     deadline (period {:.4} us); the run is stopped as --on-overrun stop asks \
                     (--on-overrun continue counts the misses and goes on)",
                    m.step,
                    m.time_s,
                    m.late_us,
                    p.period() * 1e-3
                ));
                break 'steps;
            }
            if let Some(live) = cfg.pace.as_ref().and_then(|c| c.live) {
                if done.is_multiple_of(256) {
                    live(done, p.missed, p.worst_lateness as f64 * 1e-3);
                }
            }
        }
    }
    let pacing = cfg.pace.as_ref().zip(pacer).map(|(c, p)| {
        DeadlineReport::of(
            &p,
            0,
            cfg.step,
            c.rtf,
            c.on_overrun,
            c.spin_ns as f64 * 1e-3,
            granted
                .as_ref()
                .map(|g| g.rights.clone())
                .unwrap_or_default(),
        )
    });
    drop(granted);
    if let Some(e) = error.as_mut() {
        e.push_str(&format!(
            "\nthe run stopped; {} rows up to t = {} s are kept",
            rec.rows(),
            cfg.start + done as f64 * cfg.step
        ));
    }
    Ok(Outcome {
        recording: rec,
        error,
        wall_s: begin.elapsed().as_secs_f64(),
        steps: done,
        pacing,
    })
}

/// The [min, max] an FMU declares for the Real variable `vr` (its safe operating range).
fn declared_range(md: &model_description::ModelDescription, vr: u32) -> (f64, f64) {
    md.model_variables
        .variables
        .iter()
        .find_map(|v| match &v.kind {
            model_description::VariableKind::Real(r) if v.value_reference == vr => Some((
                r.min.unwrap_or(f64::NEG_INFINITY),
                r.max.unwrap_or(f64::INFINITY),
            )),
            _ => None,
        })
        .unwrap_or((f64::NEG_INFINITY, f64::INFINITY))
}

/// The safety interlock on the outputs of instance `i`: an error if a Real output is NaN or
/// infinite (it is not passed on: the response diverged) or leaves the [min, max] its FMU
/// declares (an actuator stroke, a force, a command voltage past its limit), naming the
/// output, its value, the limit, the time and the step.
fn non_finite(sys: &System, i: usize, io: &Io, at: &dyn Fn() -> String) -> Option<String> {
    let j = io
        .real
        .iter()
        .zip(&io.real_range)
        .position(|(x, (lo, hi))| !x.is_finite() || x < lo || x > hi)?;
    let c = &sys.components[i];
    let vr = io.out_real[j];
    let var = c
        .fmu
        .description
        .model_variables
        .variables
        .iter()
        .find(|v| v.value_reference == vr && VarType::of(v) == VarType::Real);
    let name = var.map_or_else(|| format!("with value reference {vr}"), |v| v.name.clone());
    let unit = var
        .and_then(|v| match &v.kind {
            model_description::VariableKind::Real(r) => r.unit.clone(),
            _ => None,
        })
        .unwrap_or_default();
    let x = io.real[j];
    let (lo, hi) = io.real_range[j];
    Some(if x.is_finite() {
        format!(
            "FMU {} ({}) at {}: interlock: output {name} = {x} {unit} passed its limit \
             [{lo}, {hi}] {unit}; the run is stopped as a lab's interlock would stop the test",
            c.name,
            c.fmu.source.display(),
            at(),
        )
    } else {
        format!(
            "FMU {} ({}) at {}: output {name} is {x}; the response diverged and a non-finite \
             value is not passed on (check the FMU's parameters and inputs)",
            c.name,
            c.fmu.source.display(),
            at(),
        )
    })
}

fn read_outputs(inst: &mut Instance, io: &mut Io) -> Result<(), CallError> {
    if !io.out_real.is_empty() {
        inst.get_real(&io.out_real, &mut io.real)?;
    }
    if !io.out_int.is_empty() {
        inst.get_integer(&io.out_int, &mut io.int)?;
    }
    if !io.out_bool.is_empty() {
        inst.get_boolean(&io.out_bool, &mut io.boolean)?;
    }
    if !io.out_str.is_empty() {
        io.string = inst.get_string(&io.out_str)?;
    }
    Ok(())
}

/// Reusable buffers for input values (no allocation per step).
#[derive(Default)]
struct Scratch {
    real: Vec<f64>,
    int: Vec<i32>,
    boolean: Vec<bool>,
}

fn set_inputs(inst: &mut Instance, io: &[Io], i: usize, s: &mut Scratch) -> Result<(), CallError> {
    let me = &io[i];
    if !me.in_real.vrs.is_empty() {
        s.real.clear();
        s.real
            .extend(me.in_real.from.iter().map(|&(f, k)| io[f].real[k]));
        inst.set_real(&me.in_real.vrs, &s.real)?;
    }
    if !me.in_int.vrs.is_empty() {
        s.int.clear();
        s.int
            .extend(me.in_int.from.iter().map(|&(f, k)| io[f].int[k]));
        inst.set_integer(&me.in_int.vrs, &s.int)?;
    }
    if !me.in_bool.vrs.is_empty() {
        s.boolean.clear();
        s.boolean
            .extend(me.in_bool.from.iter().map(|&(f, k)| io[f].boolean[k]));
        inst.set_boolean(&me.in_bool.vrs, &s.boolean)?;
    }
    if !me.in_str.vrs.is_empty() {
        let vals: Vec<&str> = me
            .in_str
            .from
            .iter()
            .map(|&(f, k)| io[f].string[k].as_str())
            .collect();
        inst.set_string(&me.in_str.vrs, &vals)?;
    }
    Ok(())
}

fn record(rec: &mut Recording, t: f64, io: &[Io]) {
    rec.data.push(t);
    for x in io {
        rec.data.extend(x.rec.iter().map(|&(ty, s)| match ty {
            VarType::Real => x.real[s],
            VarType::Integer => x.int[s] as f64,
            VarType::Boolean => f64::from(u8::from(x.boolean[s])),
            VarType::String => f64::NAN,
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_count_uses_t0_plus_n_h() {
        assert_eq!(step_count(0.0, 1.0, 1.0 / 1024.0), 1024);
        assert_eq!(step_count(0.0, 41.18, 1.0 / 1024.0), 42168);
        assert_eq!(step_count(0.0, 0.3, 0.1), 3); // 0.3/0.1 = 2.9999999999999996
        assert_eq!(step_count(1.0, 1.0, 0.1), 0);
    }

    /// `--limit`: MAX is symmetric, MIN:MAX is kept as given (asymmetric, one-sided with an
    /// infinity), and each malformed text is refused naming what is wrong and the syntax.
    #[test]
    fn limits_parse_max_and_min_max_and_name_what_is_wrong() {
        let l = Limit::parse("plant.load1=1500").unwrap();
        assert_eq!(
            (l.instance.as_str(), l.variable.as_str()),
            ("plant", "load1")
        );
        assert_eq!((l.lo, l.hi), (-1500.0, 1500.0));
        assert_eq!(
            (
                Limit::parse("a.b=-7").unwrap().lo,
                Limit::parse("a.b=-7").unwrap().hi
            ),
            (-7.0, 7.0)
        );
        let l = Limit::parse("controller.u1=-2.5:40").unwrap();
        assert_eq!((l.lo, l.hi), (-2.5, 40.0));
        let l = Limit::parse("plant.stroke1=-inf:10").unwrap();
        assert_eq!((l.lo, l.hi), (f64::NEG_INFINITY, 10.0));
        for (text, why) in [
            ("plant.load1", "no '='"),
            ("load1=5", "no INSTANCE. before the output"),
            ("plant.load1=lots", "not a number"),
            ("plant.load1=NaN", "not a number"),
            ("plant.load1=1:x", "not a number"),
            ("plant.load1=5:-5", "MIN is above MAX"),
        ] {
            let e = Limit::parse(text).unwrap_err();
            assert!(
                e.contains(why)
                    && e.contains("write INSTANCE.OUTPUT=MAX or INSTANCE.OUTPUT=MIN:MAX"),
                "{text}: {e}"
            );
        }
    }
}
