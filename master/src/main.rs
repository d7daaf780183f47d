//! `marths`: run the v-maRTHS benchmark (`run`), any FMI 2.0 or 3.0 CS FMU alone (`simulate`), check an
//! FMU against misuse (`check`), or a sweep of runs (`batch`). See master/README.md.

mod cli;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;

use cli::{Cli, Command, Role, SimulateArgs};
use marths::{batch, benchmark, plots, table};
use marths_host::{Recording, System};

/// Print to stdout; a closed pipe (`marths ... | head`) ends the output quietly.
fn say(text: &str) {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    let _ = o.write_all(text.as_bytes()).and_then(|_| o.flush());
}

fn check(path: &std::path::Path, fault: Option<&str>) -> Result<(), String> {
    use marths_host::fmu::misuse::Progress;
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
    let fmu = std::sync::Arc::new(marths_host::fmu::Fmu::load(path)?);
    // one line per case, written as it runs: an FMU that crashes the process leaves the case
    // it crashed in on the screen
    let mut out = std::io::stdout();
    let report = marths_host::fmu::misuse::check(fmu, fault, &mut |p| {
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

fn simulate(args: &SimulateArgs) -> Result<(), String> {
    let outcome =
        marths_host::simulate(&args.fmu, &args.options()?).map_err(marths::host_errors::cli)?;
    let path = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}_out.csv", outcome.system)));
    outcome.recording.write_csv(&path)?;
    if let Some(d) = &args.plots {
        let figures = plots::write_columns(&outcome.recording, d)?;
        eprintln!("{} plots written to {}", figures.len(), d.display());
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
        Command::Run(args) => args.options().and_then(|o| benchmark::run(&o)).map(|r| {
            if !args.quiet {
                say(&table::table(&r.report));
                for d in &r.report.deadlines {
                    say(&format!("real-time pacing, {}\n", d.line()));
                }
                say(&format!("results in {}\n", args.out.display()));
            }
        }),
        Command::Simulate(args) => simulate(&args),
        Command::Check {
            fmu,
            fault,
            role: Some(Role::Controller),
            maps,
        } => {
            if fault.is_some() {
                Err("--fault applies to the misuse check; leave out --as (or --fault)".into())
            } else {
                marths::controller_interface::check_file(&fmu, &maps).and_then(|r| {
                    say(&r.text());
                    match r.errors().count() {
                        0 => Ok(()),
                        n => Err(format!("{n} interface error(s), listed above")),
                    }
                })
            }
        }
        Command::Check {
            fmu, fault, maps, ..
        } => {
            if maps.is_empty() {
                check(&fmu, fault.as_deref())
            } else {
                Err("--map applies to the interface check: add --as controller".into())
            }
        }
        Command::Calibrate { width, height, out } => {
            marths::calibrate::run(width, height, &out).map(|text| say(&text))
        }
        Command::Pack { ssd, out } => marths_host::ssp_pack::pack(&ssd, &out)
            .map(|names| say(&format!("{}: {}\n", out.display(), names.join(", "))))
            .map_err(String::from),
        Command::Info { fmu } => marths::fmu_info::text(&fmu).map(|t| say(&t)),
        Command::System { file } => (|| {
            let sys = System::load(marths_host::ssp::read(&file)?)?;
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
                        "model": c.fmu.info.model_name,
                        "fmiVersion": c.fmu.info.fmi_version,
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
            let rec = Recording::read_csv(&csv)?;
            let sources = marths::index_sources::Sources::of_columns(&rec);
            let signals = marths::index_sources::Signals::of(&rec, &sources)?;
            let j = marths::indices::evaluate(&signals, fs);
            use marths::vmarths::col;
            let signal = |cols: &[&str; 2]| {
                rec.column(cols[0])
                    .is_some_and(|c| c.iter().any(|x| *x != 0.0))
            };
            let tracker = if signal(&col::TRACKER_CAMERA) {
                Some(marths::indices::tracker(&rec, fs, &col::TRACKER_CAMERA)?)
            } else if signal(&col::CAMERA) {
                Some(marths::indices::tracker(&rec, fs, &col::CAMERA)?)
            } else {
                None
            };
            let frequency = marths::frequency_response::evaluate(&signals, fs)?;
            let json =
                serde_json::json!({ "indices": j, "frequency": frequency, "tracker": tracker });
            say(&(serde_json::to_string_pretty(&json).map_err(|e| e.to_string())? + "\n"));
            Ok(())
        })(),
        Command::Leaderboard {
            board,
            workers,
            out,
        } => {
            let options = marths::leaderboard::Options {
                workers,
                out,
                ..Default::default()
            };
            marths::leaderboard::run(&board, &options).map(|text| say(&text))
        }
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
            let done = if summarize {
                batch::Executed {
                    summary: batch::summarize(&p)?,
                    failed: Vec::new(),
                }
            } else {
                batch::execute(&p, true)?
            };
            say(&format!(
                "{} runs on {} workers in {:.2} s; summary in {} and summary.html beside it\n",
                p.runs.len(),
                p.workers,
                begin.elapsed().as_secs_f64(),
                done.summary.display()
            ));
            done.failures(p.runs.len()).map_or(Ok(()), Err)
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
