//! The command line of `marths` (clap): the subcommands and their arguments, parsed into the
//! options of the library calls (run_args.rs, limit.rs).

mod limit;
mod run_args;

use std::path::PathBuf;

use clap::{Parser, Subcommand};
use marths::run_options::STEP;
use marths_host::SimulateOptions;

pub use run_args::RunArgs;

#[derive(Parser)]
#[command(
    name = "marths",
    version,
    about = "v-maRTHS co-simulation master for FMI 2.0 and FMI 3.0 co-simulation FMUs"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run the closed loop of an SSP system and evaluate J1..J10 (default: El Centro x0.8,
    /// state-space plant, 1 nominal + 3 uncertain trials).
    Run(Box<RunArgs>),
    /// Simulate one FMI 2.0 or FMI 3.0 co-simulation FMU alone and write its outputs as CSV.
    Simulate(SimulateArgs),
    /// Print what an FMI 2.0 or 3.0 FMU declares (model, FMI version, GUID, kinds,
    /// capabilities, platforms, default experiment, variables), as `fmpy info` does, without
    /// loading its binary.
    Info {
        /// The .fmu file (or an unpacked FMU directory).
        fmu: PathBuf,
    },
    /// Load an SSP system (.ssd or .ssp), check it and print it as JSON: components, their
    /// parameter values, connections and the derived execution order.
    System {
        /// The .ssd or .ssp file.
        file: PathBuf,
    },
    /// Check an FMU. With `--as controller`: its variables against the controller interface
    /// (docs/CONTROLLER_INTERFACE.md), one line per variable: matched, missing or wrong
    /// (name, causality, type, unit, variability), for any FMI 2.0 or 3.0 FMU, without loading
    /// its binary. Without `--as`: how an FMI 2.0 CS FMU answers misuse: every state-dependent
    /// call in every reachable state against the FMI 2.0 state table, and bad arguments.
    /// Exit status 1 when anything does not fit.
    Check {
        /// The .fmu file (or an unpacked FMU directory).
        fmu: PathBuf,
        /// Check the FMU against the interface of this role.
        #[arg(long = "as", value_enum, value_name = "ROLE")]
        role: Option<Role>,
        /// With --as: an alias, INTERFACE_NAME=VARIABLE or controller.NAME=VARIABLE
        /// (repeatable), or a TOML mapping file ([controller] u1 = "u[1]").
        #[arg(long = "map", value_name = "NAME=VARIABLE|FILE")]
        maps: Vec<String>,
        /// A Real setting that makes fmi2DoStep fail (VARIABLE=VALUE), to check the error
        /// state too (the test FMU oscillator: fail_at=0).
        #[arg(long, value_name = "VARIABLE=VALUE")]
        fault: Option<String>,
    },
    /// Pack an .ssd and the FMUs it names into one .ssp archive (SystemStructure.ssd and
    /// resources/*.fmu) that other SSP tools (OMSimulator, libcosim) open as it is.
    Pack {
        /// The .ssd file.
        ssd: PathBuf,
        /// The .ssp archive to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Calibrate the virtual camera with the checkerboard (Zhang's method, as a lab does) and
    /// write its lens as an SSP parameter-values file for the tracker FMU (fx fy cx cy k1 k2
    /// k3 p1 p2 and calibration; bind it with <ssd:ParameterBinding source="FILE"/>).
    Calibrate {
        /// Sensor width [px].
        #[arg(long, default_value_t = 320)]
        width: u32,
        /// Sensor height [px].
        #[arg(long, default_value_t = 240)]
        height: u32,
        /// The .ssv file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Evaluate J1..J10, the frequency-domain tracking indicator of each actuator (and the
    /// tracker, when the camera columns are not all zero) of a results.csv; prints JSON.
    Indices {
        /// results.csv of a run (columns named INSTANCE.VARIABLE).
        csv: PathBuf,
        /// Sampling rate [Hz].
        #[arg(long, default_value_t = 1024.0)]
        fs: f64,
    },
    /// Run a sweep of `marths run`s in parallel (grid or list in a TOML file).
    Batch {
        /// The sweep file.
        sweep: PathBuf,
        /// Parallel runs (overrides `workers` of the file).
        #[arg(long)]
        workers: Option<usize>,
        /// Result root (overrides `out` of the file).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the planned runs as JSON and exit.
        #[arg(long)]
        plan: bool,
        /// Only write summary.csv from existing run directories.
        #[arg(long)]
        summarize: bool,
    },
    /// Rank controllers: run every entry of a board file on every record (one `marths run`
    /// each, in parallel child processes with a timeout) and write leaderboard.csv, .json and
    /// .html (format: master/README.md, Commands).
    Leaderboard {
        /// The board file (TOML).
        board: PathBuf,
        /// Parallel runs (overrides `workers` of the file).
        #[arg(long)]
        workers: Option<usize>,
        /// Result root (overrides `out` of the file).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// The roles `marths check --as` knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Role {
    /// docs/CONTROLLER_INTERFACE.md.
    Controller,
}

/// The arguments of `marths simulate`.
#[derive(Clone, Debug, clap::Args)]
pub struct SimulateArgs {
    /// The .fmu file (or an unpacked FMU directory).
    pub fmu: PathBuf,
    /// Start time [s] (default: DefaultExperiment startTime or 0).
    #[arg(long)]
    pub start: Option<f64>,
    /// Stop time [s] (default: DefaultExperiment stopTime or 1).
    #[arg(long)]
    pub stop: Option<f64>,
    /// Communication step [s] (default: DefaultExperiment stepSize or 1/1024; a system: 1/1024).
    #[arg(long)]
    pub step: Option<f64>,
    /// Parameter or input start value: VARIABLE=VALUE (repeatable).
    #[arg(long = "set", value_name = "VARIABLE=VALUE")]
    pub sets: Vec<String>,
    /// Output CSV (default: <modelIdentifier>_out.csv).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write PNG plots of the outputs into this directory.
    #[arg(long)]
    pub plots: Option<PathBuf>,
}

impl SimulateArgs {
    /// The options of marths_host::simulate (the FMU's log echoed). The step the app takes
    /// when `--step` is left out is its own: the FMU's DefaultExperiment stepSize, else the
    /// benchmark's 1/1024 s (a system: 1/1024 s), not the library's default.
    pub fn options(&self) -> Result<SimulateOptions, String> {
        let start_values = self
            .sets
            .iter()
            .map(|s| {
                s.split_once('=')
                    .map(|(var, value)| (var.trim().to_string(), value.to_string()))
                    .ok_or_else(|| format!("--set {s:?}: expected VARIABLE=VALUE"))
            })
            .collect::<Result<_, _>>()?;
        Ok(SimulateOptions {
            start_time: self.start,
            stop_time: self.stop,
            step_size: Some(match self.step {
                Some(h) => h,
                None => default_step(&self.fmu)?,
            }),
            start_values,
            echo_log: true,
            ..SimulateOptions::default()
        })
    }
}

/// The step of `marths simulate` without `--step`: an FMU's DefaultExperiment stepSize, else
/// 1/1024 s; a system (.ssd, .ssp) 1/1024 s.
fn default_step(path: &std::path::Path) -> Result<f64, String> {
    let system = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssd") || e.eq_ignore_ascii_case("ssp"));
    if system {
        return Ok(STEP);
    }
    let d = marths_host::fmu::describe(path)?;
    Ok(d.info
        .default_experiment
        .and_then(|e| e.step_size)
        .unwrap_or(STEP))
}
