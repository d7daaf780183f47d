//! The coupled instances of a run: their instantiation, their initialization and one step of
//! the system, Gauss-Seidel or Jacobi (the module doc of crate::cosim states the algorithm).
//!
//! Rule: the instances are instantiated in .ssd order and initialized and stepped in
//! execution order; each read of an instance's outputs after initialization and after a step
//! is checked (checks.rs) before the next call, and with a step timeout each entry to and exit
//! from initialization mode and each call of a step is first marked for the watchdog
//! (watchdog.rs).

use super::checks::{check_outputs, site};
use super::config::Config;
use super::watchdog::{Call, Shared};
use super::wiring::{read_outputs, set_inputs, InputValues, Io, Scratch};
use crate::error::Error;
use crate::fmu::instance::CallError;
use crate::fmu::AnyInstance;
use crate::interlock::Ranges;
use crate::system::System;

/// Instantiate every component in .ssd order, set up the experiment and set its parameters.
pub(super) fn instantiate(sys: &System, cfg: &Config) -> Result<Vec<AnyInstance>, Error> {
    let mut inst: Vec<AnyInstance> = Vec::with_capacity(sys.components.len());
    for c in &sys.components {
        let mut i = AnyInstance::new(c.fmu.clone(), &c.name, cfg.echo_log, false)?;
        i.set_call_logger(cfg.fmi_call_logger.clone());
        let at = "setup";
        let failed = |e: CallError, message: String| Error::Call {
            instance: c.name.clone(),
            call: e.call.to_string(),
            time: Some(cfg.start),
            message,
        };
        i.setup_experiment(cfg.start, Some(cfg.stop)).map_err(|e| {
            let m = format!("instance {:?}: {e} ({at})", c.name);
            failed(e, m)
        })?;
        for (vr, name, value) in &c.parameters {
            i.set_value(*vr, value).map_err(|e| {
                let m = format!("instance {:?}: setting {name} = {value}: {e}", c.name);
                failed(e, m)
            })?;
        }
        inst.push(i);
    }
    Ok(inst)
}

/// The instances of a run and the values moving between them (wiring.rs).
pub(super) struct Coupled<'a> {
    pub sys: &'a System,
    pub inst: Vec<AnyInstance>,
    pub io: Vec<Io>,
    pub ranges: Ranges,
    pub scratch: Scratch,
    /// The watchdog's beats, when the run has a step timeout.
    pub watch: Option<&'a Shared>,
}

impl Coupled<'_> {
    /// Tell the watchdog that `call` of instance `i` starts at `t`.
    fn beat(&self, i: usize, call: Call, t: f64) {
        if let Some(w) = self.watch {
            w.beat(i, call, t);
        }
    }

    /// Enter initialization mode on every instance in execution order; in a system with FMI
    /// 3.0 instances then, in that order, set each FMI 3.0 instance's inputs from the
    /// instances before it and read every instance's outputs, so an upstream output reaches a
    /// downstream FMI 3.0 input before fmi3ExitInitializationMode (a feedback input, and every
    /// FMI 2.0 input, keeps its start value until the first step, as the FMI 2.0 engine has
    /// always done); exit initialization mode in execution order, then read and check the
    /// outputs at `t0`.
    pub fn initialize(&mut self, t0: f64) -> Result<(), Error> {
        let at = format!("initialization (t = {t0} s)");
        for &i in &self.sys.order {
            self.beat(i, Call::Initialize, t0);
            self.inst[i]
                .enter_initialization_mode()
                .map_err(|e| self.call_error(i, e, &at, t0))?;
        }
        if self.inst.iter().any(AnyInstance::is_fmi3) {
            self.settle_initial_values(&at, t0)?;
        }
        for &i in &self.sys.order {
            self.beat(i, Call::Initialize, t0);
            self.inst[i]
                .exit_initialization_mode()
                .map_err(|e| self.call_error(i, e, &at, t0))?;
        }
        for &i in &self.sys.order {
            self.read(i, t0, &|| at.clone())?;
        }
        Ok(())
    }

    /// In initialization mode, pass connected values to the FMI 3.0 instances until they
    /// settle: in execution order each FMI 3.0 instance gets the values of its inputs whose
    /// source was read in this or an earlier pass (only when they differ from what it was last
    /// given), then its outputs are read; passes repeat until one gives no instance new
    /// values. A loop of initial values (the tracker's first readout window feeds the plant,
    /// whose reference frame feeds the tracker) thus reaches every instance, with at most one
    /// pass more than the instances in it. FMI 2.0 instances keep their inputs' start values
    /// until the first step, as before.
    fn settle_initial_values(&mut self, at: &str, t0: f64) -> Result<(), Error> {
        let n = self.inst.len();
        let mut ready = vec![false; n];
        let mut given: Vec<Option<InputValues>> = vec![None; n];
        for _pass in 0..=n {
            let mut changed = false;
            for &i in &self.sys.order {
                if self.inst[i].is_fmi3() {
                    let now = InputValues::of(&self.io, i, &ready);
                    if given[i].as_ref() != Some(&now) {
                        set_inputs(
                            &mut self.inst[i],
                            &self.io,
                            i,
                            &mut self.scratch,
                            Some(&ready),
                        )
                        .map_err(|e| self.call_error(i, e, at, t0))?;
                        given[i] = Some(now);
                        changed = true;
                    }
                }
                read_outputs(&mut self.inst[i], &mut self.io[i])
                    .map_err(|e| self.call_error(i, e, at, t0))?;
                ready[i] = true;
            }
            if !changed {
                return Ok(());
            }
        }
        Err(Error::system(
            &self.sys.file,
            format!(
                "{at}: the values connected between the FMI 3.0 instances did not settle after \
                 {} passes (an output's initial value depends on an input fed back from it); \
                 break the loop of initial values in the .ssd",
                n + 1
            ),
        ))
    }

    /// One Gauss-Seidel step: per instance in execution order, set its inputs from the latest
    /// outputs, step it, read and check its outputs.
    pub fn gauss_seidel(&mut self, t: f64, h: f64, at: &dyn Fn() -> String) -> Result<(), Error> {
        for &i in &self.sys.order {
            self.beat(i, Call::SetInputs, t);
            set_inputs(&mut self.inst[i], &self.io, i, &mut self.scratch, None)
                .and_then(|_| {
                    self.beat(i, Call::DoStep, t);
                    self.inst[i].do_step(t, h)
                })
                .map_err(|e| self.call_error(i, e, &at(), t))?;
            self.beat(i, Call::GetOutputs, t);
            self.read(i, t + h, at)?;
        }
        Ok(())
    }

    /// One Jacobi step: set every instance's inputs from the outputs at t, step all, then read
    /// and check all.
    pub fn jacobi(&mut self, t: f64, h: f64, at: &dyn Fn() -> String) -> Result<(), Error> {
        for &i in &self.sys.order {
            self.beat(i, Call::SetInputs, t);
            set_inputs(&mut self.inst[i], &self.io, i, &mut self.scratch, None)
                .map_err(|e| self.call_error(i, e, &at(), t))?;
        }
        for &i in &self.sys.order {
            self.beat(i, Call::DoStep, t);
            self.inst[i]
                .do_step(t, h)
                .map_err(|e| self.call_error(i, e, &at(), t))?;
        }
        for &i in &self.sys.order {
            self.beat(i, Call::GetOutputs, t);
            self.read(i, t + h, at)?;
        }
        Ok(())
    }

    /// Read instance `i`'s outputs (those of simulated time `t`) and check them.
    fn read(&mut self, i: usize, t: f64, at: &dyn Fn() -> String) -> Result<(), Error> {
        read_outputs(&mut self.inst[i], &mut self.io[i])
            .map_err(|e| self.call_error(i, e, &at(), t))?;
        match check_outputs(self.sys, i, &self.io[i], self.ranges.of_instance(i), t, at) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The error of a failed call of instance `i` at simulated time `t`.
    fn call_error(&self, i: usize, e: CallError, at: &str, t: f64) -> Error {
        Error::Call {
            instance: self.sys.components[i].name.clone(),
            call: e.call.to_string(),
            time: Some(t),
            message: format!("{}: {e}", site(self.sys, i, at)),
        }
    }
}
