//! `marths`: run the v-maRTHS benchmark (`run`), any FMI 2.0 or 3.0 CS FMU alone (`simulate`), check an
//! FMU against misuse (`check`), or a sweep of runs (`batch`). See master/README.md. This file
//! parses the command line (src/cli) and dispatches to the library's modules, which do the work.

mod cli;

use std::process::ExitCode;

use clap::Parser;

use cli::{Cli, Command, Role};
use marths::stdout::say;
use marths::{batch, benchmark, table};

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
        Command::Simulate(args) => args.options().and_then(|o| {
            marths::simulate_fmu::run(&args.fmu, &o, args.out.as_deref(), args.plots.as_deref())
        }),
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
                marths::misuse_report::check(&fmu, fault.as_deref())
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
        Command::System { file } => marths::system_json::json(&file).map(|t| say(&t)),
        Command::Indices { csv, fs } => marths::indices_file::json(&csv, fs).map(|t| say(&t)),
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
        } => batch::command::run(&batch::command::Request {
            sweep,
            workers,
            out,
            plan_only: plan,
            summarize,
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
