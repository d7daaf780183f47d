//! `marths`: run the v-maRTHS benchmark (`run`), any FMI 2.0 CS FMU alone (`simulate`), check an
//! FMU against misuse (`check`), or a sweep of runs (`batch`). See master/README.md.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use marths::benchmark::{self, RunArgs};
use marths::cosim::{self, Naming};
use marths::system::System;
use marths::{batch, plots};

#[derive(Parser)]
#[command(
    name = "marths",
    version,
    about = "v-maRTHS co-simulation master for FMI 2.0 co-simulation FMUs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the closed loop of an SSP system and evaluate J1..J10 (default: El Centro x0.8,
    /// state-space plant, 1 nominal + 3 uncertain trials).
    Run(RunArgs),
    /// Simulate one FMI 2.0 co-simulation FMU alone and write its outputs as CSV.
    Simulate {
        /// The .fmu file (or an unpacked FMU directory).
        fmu: PathBuf,
        /// Start time [s] (default: DefaultExperiment startTime or 0).
        #[arg(long)]
        start: Option<f64>,
        /// Stop time [s] (default: DefaultExperiment stopTime or 1).
        #[arg(long)]
        stop: Option<f64>,
        /// Communication step [s] (default: DefaultExperiment stepSize or 1/1024).
        #[arg(long)]
        step: Option<f64>,
        /// Parameter or input start value: VARIABLE=VALUE (repeatable).
        #[arg(long = "set", value_name = "VARIABLE=VALUE")]
        sets: Vec<String>,
        /// Output CSV (default: <modelIdentifier>_out.csv).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write PNG plots of the outputs into this directory.
        #[arg(long)]
        plots: Option<PathBuf>,
    },
    /// Load an SSP system (.ssd or .ssp), check it and print it as JSON: components, their
    /// parameter values, connections and the derived execution order.
    System {
        /// The .ssd or .ssp file.
        file: PathBuf,
    },
    /// Check how an FMI 2.0 CS FMU answers misuse: every state-dependent call in every
    /// reachable state against the FMI 2.0 state table, and bad arguments (exit status 1 when
    /// any case is not handled as the standard says).
    Check {
        /// The .fmu file (or an unpacked FMU directory).
        fmu: PathBuf,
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
}

/// Print to stdout; a closed pipe (`marths ... | head`) ends the output quietly.
fn say(text: &str) {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    let _ = o.write_all(text.as_bytes()).and_then(|_| o.flush());
}

fn check(path: &std::path::Path, fault: Option<&str>) -> Result<(), String> {
    use marths::fmu::misuse::Progress;
    let fault = match fault {
        Some(s) => {
            let (name, v) = s
                .split_once('=')
                .ok_or_else(|| format!("--fault {s:?}: expected VARIABLE=VALUE"))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| format!("--fault {s:?}: the value must be a number"))?;
            Some((name.trim(), v))
        }
        None => None,
    };
    let fmu = std::sync::Arc::new(marths::fmu::Fmu::load(path)?);
    // one line per case, written as it runs: an FMU that crashes the process leaves the case
    // it crashed in on the screen
    let mut out = std::io::stdout();
    let report = marths::fmu::misuse::check(fmu, fault, &mut |p| {
        use std::io::Write;
        let _ = match p {
            Progress::Starting(what) => write!(out, "{what}: "),
            Progress::Done(c) => match &c.failure {
                None => writeln!(out, "ok"),
                Some(why) => writeln!(out, "FAILED: {why}"),
            },
            Progress::Skipped => writeln!(out, "not applicable (no variable of that type)"),
        }
        .and_then(|_| out.flush());
    })?;
    let failed: Vec<_> = report.failures().collect();
    let mut text = String::new();
    for c in &failed {
        text += &format!(
            "FAILED {}: {}\n",
            c.what,
            c.failure.as_deref().unwrap_or_default()
        );
    }
    for s in &report.not_reached {
        text += &format!("not reached: {s}\n");
    }
    text += &format!(
        "{}: {} cases, {} handled as FMI 2.0 says, {} not\n",
        path.display(),
        report.cases.len(),
        report.cases.len() - failed.len(),
        failed.len()
    );
    say(&text);
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} misuse cases not handled as FMI 2.0 says (listed above)",
            failed.len()
        ))
    }
}

fn simulate(
    fmu: PathBuf,
    start: Option<f64>,
    stop: Option<f64>,
    step: Option<f64>,
    sets: Vec<String>,
    out: Option<PathBuf>,
    plot_dir: Option<PathBuf>,
) -> Result<(), String> {
    let mut sys = System::single(&fmu)?;
    let de = sys.components[0]
        .fmu
        .description
        .default_experiment
        .clone()
        .unwrap_or_default();
    for s in &sets {
        let (var, value) = s
            .split_once('=')
            .ok_or_else(|| format!("--set {s:?}: expected VARIABLE=VALUE"))?;
        sys.components[0]
            .set_text(var.trim(), value)
            .map_err(|e| format!("--set {s}: {e}"))?;
    }
    let start = start.or(de.start_time).unwrap_or(0.0);
    let step = step.or(de.step_size).unwrap_or(1.0 / 1024.0);
    let cfg = cosim::Config {
        start,
        stop: stop.or(de.stop_time).unwrap_or(start + 1.0),
        step,
        jacobi: false,
        pace: None,
        naming: Naming::Plain,
        echo_log: true,
        progress: None,
        limits: &[],
    };
    let outcome = cosim::run(&sys, &cfg)?;
    let path = out.unwrap_or_else(|| {
        PathBuf::from(format!(
            "{}_out.csv",
            sys.components[0].fmu.model_identifier
        ))
    });
    outcome.recording.write_csv(&path)?;
    if let Some(d) = plot_dir {
        plots::write_all(&outcome.recording, &d, 1.0 / step)?;
    }
    match outcome.error {
        Some(e) => Err(format!("{e}\nresults so far in {}", path.display())),
        None => {
            eprintln!(
                "{} steps, {} rows written to {}",
                outcome.steps,
                outcome.recording.rows(),
                path.display()
            );
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => benchmark::run(&args).map(|r| {
            if !args.quiet {
                say(&benchmark::table(&r.report));
                for d in &r.report.deadlines {
                    say(&format!("real-time pacing, {}\n", d.line()));
                }
                say(&format!("results in {}\n", args.out.display()));
            }
        }),
        Command::Simulate {
            fmu,
            start,
            stop,
            step,
            sets,
            out,
            plots,
        } => simulate(fmu, start, stop, step, sets, out, plots),
        Command::Check { fmu, fault } => check(&fmu, fault.as_deref()),
        Command::Pack { ssd, out } => marths::ssp_pack::pack(&ssd, &out)
            .map(|names| say(&format!("{}: {}\n", out.display(), names.join(", ")))),
        Command::System { file } => (|| {
            let sys = System::load(marths::ssp::read(&file)?)?;
            let comps: Vec<serde_json::Value> = sys
                .components
                .iter()
                .map(|c| {
                    let params: serde_json::Map<String, serde_json::Value> = c
                        .parameters
                        .iter()
                        .map(|(_, n, v)| (n.clone(), serde_json::Value::String(v.to_string())))
                        .collect();
                    serde_json::json!({
                        "name": c.name,
                        "source": c.fmu.source.display().to_string(),
                        "model": c.fmu.description.model_name,
                        "parameters": params,
                    })
                })
                .collect();
            let links: Vec<String> = sys.links.iter().map(|l| l.label.clone()).collect();
            let json = serde_json::json!({
                "name": sys.name,
                "components": comps,
                "connections": links,
                "order": sys.order_names(),
            });
            say(&(serde_json::to_string_pretty(&json).map_err(|e| e.to_string())? + "\n"));
            Ok(())
        })(),
        Command::Indices { csv, fs } => (|| {
            let rec = marths::cosim::Recording::read_csv(&csv)?;
            let j = marths::indices::evaluate(&rec, fs)?;
            let camera = rec
                .column(marths::indices::col::CAMERA[0])
                .is_some_and(|c| c.iter().any(|x| *x != 0.0));
            let tracker = if camera {
                Some(marths::indices::tracker(&rec, fs)?)
            } else {
                None
            };
            let frequency = marths::frequency_response::evaluate(&rec, fs)?;
            let json =
                serde_json::json!({ "indices": j, "frequency": frequency, "tracker": tracker });
            say(&(serde_json::to_string_pretty(&json).map_err(|e| e.to_string())? + "\n"));
            Ok(())
        })(),
        Command::Batch {
            sweep,
            workers,
            out,
            plan,
            summarize,
        } => (|| {
            let mut p = batch::plan(&sweep)?;
            if let Some(w) = workers {
                p.workers = w.max(1);
            }
            if let Some(o) = out {
                p.out = o;
            }
            if plan {
                say(&(serde_json::to_string_pretty(&p).map_err(|e| e.to_string())? + "\n"));
                return Ok(());
            }
            let begin = std::time::Instant::now();
            let summary = if summarize {
                batch::summarize(&p)?
            } else {
                batch::execute(&p, true)?
            };
            say(&format!(
                "{} runs on {} workers in {:.2} s; summary in {} and summary.html beside it\n",
                p.runs.len(),
                p.workers,
                begin.elapsed().as_secs_f64(),
                summary.display()
            ));
            Ok(())
        })(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
