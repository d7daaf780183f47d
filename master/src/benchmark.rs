//! `marths run`: the v-maRTHS closed loop (structure -> controller -> plant, reference
//! alongside) from an SSP system, over one nominal and several uncertain-plant trials
//! (BENCHMARK.md "Control plant": trial k > 0 perturbs the plant, default 1 nominal + 3
//! uncertain), with J1..J10 per trial and their mean over the uncertain trials.
//!
//! Option -> parameter mapping (applied before `--set`, which wins):
//! `--plant` -> plant.mode and the default system (state-space: systems/vmarths_state_space.ssd,
//! virtual: systems/vmarths_virtual_camera.ssd); `--feedback` -> controller.feedback;
//! `--record`, `--scale` -> structure.* and reference.*; `--seed` -> plant.seed; trial k ->
//! plant.trial = k.
//!
//! Outputs in `--out DIR`: results.csv (the nominal trial; `--save-trials` adds
//! results_trial<k>.csv), indices.json (with the frequency-domain indicator of every trial,
//! crate::frequency_response; with `--realtime` the deadline report of every trial,
//! crate::deadline_report), plots/*.png (plots/step_times.png when paced), report.html
//! (crate::report); error.txt when the run failed.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};
use serde::Serialize;

use crate::cosim::{self, Naming, Recording};
use crate::deadline_report::DeadlineReport;
use crate::fmu::Value;
use crate::frequency_response::{self, Indicator};
use crate::indices::{self, Indices, Tracker};
use crate::pacing::OnOverrun;
use crate::realtime_rights;
use crate::ssp;
use crate::system::System;

/// Communication step of the benchmark: 1/1024 s (the default of `--step`).
pub const STEP: f64 = 1.0 / 1024.0;

/// Longest communication step `--step` takes [s]: the indices need a few samples per period
/// of the structure's first modes (about 1-3 Hz).
pub const MAX_STEP: f64 = 0.01;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlantMode {
    /// The identified state-space plant (BENCHMARK.md "Control plant").
    StateSpace,
    /// The physics-engine frame watched by the virtual camera.
    Virtual,
}

impl PlantMode {
    fn name(self) -> &'static str {
        match self {
            PlantMode::StateSpace => "state-space",
            PlantMode::Virtual => "virtual",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Feedback {
    /// Node motion from the measured actuator strokes (coordinate transform).
    Actuators,
    /// Node motion from the camera tracker.
    Camera,
}

/// Options of `marths run` (also what `marths batch` runs and scripts/fmpy_master.py takes).
#[derive(Clone, Debug, Args)]
pub struct RunArgs {
    /// SSP system (.ssd or .ssp); default: the shipped system for --plant.
    #[arg(long)]
    pub system: Option<PathBuf>,
    /// Plant model (also picks the default system).
    #[arg(long, value_enum)]
    pub plant: Option<PlantMode>,
    /// Node-motion feedback of the controller.
    #[arg(long, value_enum)]
    pub feedback: Option<Feedback>,
    /// Ground motion: elcentro, kobe, morgan or a file path.
    #[arg(long)]
    pub record: Option<String>,
    /// Ground-motion scale factor.
    #[arg(long)]
    pub scale: Option<f64>,
    /// Number of trials: trial 0 is the nominal plant, 1.. uncertain plants [default: 4, or 1
    /// for a system without a plant.trial parameter].
    #[arg(long)]
    pub trials: Option<u32>,
    /// Seed of the plant's random draws (noise, uncertain parameters).
    #[arg(long)]
    pub seed: Option<i32>,
    /// Safety interlock on a Real output, on top of the ranges the FMUs declare: the run
    /// stops when it leaves the range (INSTANCE.OUTPUT=MAX for |x| <= MAX, or =MIN:MAX),
    /// for example `--limit plant.load1=25000` for an actuator's force capacity [N].
    #[arg(long = "limit", value_name = "INSTANCE.OUTPUT=[MIN:]MAX")]
    pub limits: Vec<String>,
    /// Simulated time [s]; default: the whole record.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Communication step [s] (the FMUs keep their own sample clocks: the controller and the
    /// sensors at 1024 Hz, the camera at its rate); the indices are evaluated at 1/step
    /// [default: 1/1024 = 0.0009765625].
    #[arg(long)]
    pub step: Option<f64>,
    /// Pace the steps to the wall clock with absolute deadlines (1/1024 s of wall time per
    /// step at --rtf 1) and report them: indices.json `deadlines`, plots/step_times.png.
    #[arg(long)]
    pub realtime: bool,
    /// Real-time factor target of --realtime: simulated / wall time (1 = wall clock, 0.5 =
    /// half speed) [default: 1].
    #[arg(long, allow_negative_numbers = true, value_name = "X")]
    pub rtf: Option<f64>,
    /// What --realtime does at a missed deadline: continue (count it) or stop (end the run
    /// there, keeping the rows so far, as an interlock) [default: continue].
    #[arg(long, value_enum, value_name = "POLICY")]
    pub on_overrun: Option<OnOverrun>,
    /// SCHED_FIFO priority of the loop thread under --realtime (needs CAP_SYS_NICE or an
    /// rtprio limit; without the right the run goes on at normal priority with a note).
    #[arg(long, allow_negative_numbers = true, value_name = "N")]
    pub rt_priority: Option<i32>,
    /// Pin the loop thread of --realtime to this CPU.
    #[arg(long, value_name = "K")]
    pub cpu: Option<usize>,
    /// Under --realtime, spin this long before each deadline instead of sleeping to it [us]
    /// (absorbs the OS's wake-up latency, at that much CPU time per step) [default: 50].
    #[arg(long, allow_negative_numbers = true, value_name = "US")]
    pub spin_us: Option<f64>,
    /// Any parameter: INSTANCE.VARIABLE=VALUE (repeatable; applied last).
    #[arg(long = "set", value_name = "INSTANCE.VARIABLE=VALUE")]
    pub sets: Vec<String>,
    /// Output directory.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Jacobi coupling instead of Gauss-Seidel.
    #[arg(long)]
    pub jacobi: bool,
    /// Also write results_trial<k>.csv for the uncertain trials.
    #[arg(long)]
    pub save_trials: bool,
    /// Skip the PNG plots.
    #[arg(long)]
    pub no_plots: bool,
    /// No progress bar and no table.
    #[arg(long)]
    pub quiet: bool,
    /// The command line report.html shows (empty: this process's own).
    #[arg(skip)]
    pub invocation: Vec<String>,
}

/// One trial's indices as indices.json lists them.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct TrialIndices {
    pub trial: u32,
    #[serde(flatten)]
    pub indices: Indices,
    /// The frequency-domain tracking indicator, [actuator 1, actuator 2] (absent in the
    /// indices.json of scripts/fmpy_master.py).
    #[serde(default)]
    pub frequency: Vec<Indicator>,
}

/// indices.json.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Report {
    pub trials: Vec<TrialIndices>,
    pub mean: Indices,
    pub tracker: Option<Tracker>,
    /// Wall time of the whole run (loading, stepping, writing, indices) [s].
    pub wall_s: f64,
    /// Simulated time / wall time of the stepping loops (the co-simulation's speed).
    pub realtime_factor: f64,
    /// The deadline report of each trial of a --realtime run (crate::deadline_report).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub deadlines: Vec<DeadlineReport>,
}

/// Where the shipped systems are: $MARTHS_SYSTEMS_DIR, ./systems, or the checkout's.
pub fn systems_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("MARTHS_SYSTEMS_DIR") {
        return PathBuf::from(d);
    }
    let mut c = vec![PathBuf::from("systems")];
    if let Ok(exe) = std::env::current_exe() {
        c.extend(exe.ancestors().skip(1).map(|a| a.join("systems")));
    }
    c.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../systems"));
    c.into_iter()
        .find(|d| d.join("vmarths_state_space.ssd").is_file())
        .unwrap_or_else(|| PathBuf::from("systems"))
}

/// The system file a run uses.
pub fn system_file(args: &RunArgs) -> PathBuf {
    args.system.clone().unwrap_or_else(|| {
        systems_dir().join(match args.plant.unwrap_or(PlantMode::StateSpace) {
            PlantMode::StateSpace => "vmarths_state_space.ssd",
            PlantMode::Virtual => "vmarths_virtual_camera.ssd",
        })
    })
}

fn set(sys: &mut System, inst: &str, var: &str, value: &str) -> Result<(), String> {
    sys.set_text(&format!("{inst}.{var}={value}"))
}

/// Load the system and apply the options (see the module doc).
pub fn prepare(args: &RunArgs) -> Result<System, String> {
    let file = system_file(args);
    if !file.exists() {
        return Err(format!(
            "system file {} does not exist; give --system FILE or run from the checkout (MARTHS_SYSTEMS_DIR names the folder of the shipped systems)",
            file.display()
        ));
    }
    let mut sys = System::load(ssp::read(&file)?)?;
    if let Some(p) = args.plant {
        set(&mut sys, "plant", "mode", p.name())?;
    }
    if let Some(f) = args.feedback {
        set(
            &mut sys,
            "controller",
            "feedback",
            match f {
                Feedback::Actuators => "actuators",
                Feedback::Camera => "camera",
            },
        )?;
    }
    for inst in ["structure", "reference"] {
        if let Some(r) = &args.record {
            if inst == "structure" || sys.has(inst, "record") {
                set(&mut sys, inst, "record", r)?;
            }
        }
        if let Some(s) = args.scale {
            if inst == "structure" || sys.has(inst, "scale") {
                set(&mut sys, inst, "scale", &s.to_string())?;
            }
        }
    }
    if let Some(s) = args.seed {
        set(&mut sys, "plant", "seed", &s.to_string())?;
    }
    for s in &args.sets {
        sys.set_text(s)?;
    }
    let text = |i: &str, v: &str| match sys.value_of(i, v) {
        Some(Value::String(s)) => Some(s),
        _ => None,
    };
    if text("controller", "feedback").as_deref() == Some("camera")
        && text("plant", "mode").as_deref() == Some("state-space")
    {
        return Err("camera feedback needs the virtual plant (the state-space plant has no camera): add --plant virtual".into());
    }
    Ok(sys)
}

/// Simulated time of a run: --duration, the record's length, or the system's stopTime.
pub fn duration(args: &RunArgs, sys: &System) -> Result<f64, String> {
    if let Some(d) = args.duration {
        return if d > 0.0 && d.is_finite() {
            Ok(d)
        } else {
            Err(format!(
                "--duration {d} must be a positive number of seconds"
            ))
        };
    }
    if let Some(Value::String(r)) = sys.value_of("structure", "record") {
        if let Some(d) = crate::ground_motion::duration(&r) {
            return Ok(d);
        }
    }
    sys.stop_time
        .ok_or_else(|| "cannot tell how long the record lasts; give --duration SECONDS".to_string())
}

/// What a finished `marths run` produced.
pub struct RunResult {
    pub report: Report,
    pub nominal: Recording,
}

fn is_benchmark(rec: &Recording) -> bool {
    use indices::col::*;
    [
        &TARGET[..],
        &MEAS,
        &EST,
        &NODE_EST,
        &NODE_NUM,
        &NODE_REF,
        &UPPER_NUM,
        &UPPER_REF,
    ]
    .iter()
    .all(|cols| cols.iter().all(|c| rec.columns.iter().any(|x| x == c)))
}

/// The communication step of `--step`, checked.
pub fn step_size(args: &RunArgs) -> Result<f64, String> {
    let h = args.step.unwrap_or(STEP);
    if !(h.is_finite() && h > 0.0 && h <= MAX_STEP) {
        return Err(format!(
            "--step {h} s must be a number in (0, {MAX_STEP}] s (for example 0.001, or the \
             default 1/1024 = 0.0009765625)"
        ));
    }
    Ok(h)
}

/// The spin before each deadline of --realtime without --spin-us [us].
pub const DEFAULT_SPIN_US: f64 = 50.0;

/// The pacing options, checked: None without --realtime (then none of --rtf, --on-overrun,
/// --rt-priority, --cpu, --spin-us may be given); the error names the option and the remedy.
pub fn pace_options(
    args: &RunArgs,
) -> Result<Option<(f64, OnOverrun, u64, realtime_rights::Request)>, String> {
    let given = [
        ("--rtf", args.rtf.is_some()),
        ("--on-overrun", args.on_overrun.is_some()),
        ("--rt-priority", args.rt_priority.is_some()),
        ("--cpu", args.cpu.is_some()),
        ("--spin-us", args.spin_us.is_some()),
    ];
    if !args.realtime {
        if let Some((name, _)) = given.iter().find(|(_, g)| *g) {
            return Err(format!(
                "{name} applies to paced runs: add --realtime (or leave {name} out)"
            ));
        }
        return Ok(None);
    }
    let rtf = args.rtf.unwrap_or(1.0);
    crate::pacing::period_ns(args.step.unwrap_or(STEP), rtf)?;
    let spin = args.spin_us.unwrap_or(DEFAULT_SPIN_US);
    if !(spin.is_finite() && (0.0..=1e6).contains(&spin)) {
        return Err(format!(
            "--spin-us {spin}: the spin before each deadline must be 0..=1000000 us (0: sleep              to the deadline)"
        ));
    }
    let req = realtime_rights::Request {
        priority: args.rt_priority,
        cpu: args.cpu,
    };
    realtime_rights::check(&req)?;
    Ok(Some((
        rtf,
        args.on_overrun.unwrap_or_default(),
        (spin * 1e3).round() as u64,
        req,
    )))
}

/// Run all trials and write the outputs. An error after some results exist still writes
/// them (and error.txt) before returning it.
pub fn run(args: &RunArgs) -> Result<RunResult, String> {
    let out = &args.out;
    std::fs::create_dir_all(out)
        .map_err(|e| format!("cannot create output directory {}: {e}", out.display()))?;
    let _ = std::fs::remove_file(out.join("error.txt"));
    let result = run_inner(args);
    if let Err(e) = &result {
        let _ = std::fs::write(out.join("error.txt"), format!("{e}\n"));
    }
    result
}

fn run_inner(args: &RunArgs) -> Result<RunResult, String> {
    let out = &args.out;
    let mut sys = prepare(args)?;
    let stop = duration(args, &sys)?;
    let plant = sys.component("plant").ok();
    let has_trial = plant.is_some_and(|p| sys.components[p].fmu.index_of("trial").is_some());
    let trials = args.trials.unwrap_or(if has_trial { 4 } else { 1 }).max(1);
    if trials > 1 && !has_trial {
        return Err("--trials > 1 needs an instance `plant` with an Integer parameter `trial`; use --trials 1 for this system".into());
    }
    // the tracker is evaluated when the plant films the node: virtual mode with its camera on
    // (the plant's `camera` parameter defaults to true)
    let camera = matches!(sys.value_of("plant", "mode"), Some(Value::String(m)) if m == "virtual")
        && !matches!(sys.value_of("plant", "camera"), Some(Value::Boolean(false)));
    let limits = args
        .limits
        .iter()
        .map(|l| cosim::Limit::parse(l))
        .collect::<Result<Vec<_>, _>>()?;
    let h = step_size(args)?;
    let pace = pace_options(args)?;
    let steps = cosim::step_count(0.0, stop, h);
    // the sampling rate of the indices, the frequency response and the plots
    let fs = 1.0 / h;
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(steps * trials as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} trial {msg} [{bar:40}] {percent}% {elapsed}/{duration}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    };
    let begin = Instant::now();
    let mut per_trial = Vec::new();
    let mut nominal = Recording::default();
    let mut tracker = None;
    let mut pacing = Vec::new();
    let mut simulated = 0.0;
    let mut stepping = 0.0;
    let mut spare = Vec::new();
    for k in 0..trials {
        let saved = plant.map(|p| sys.components[p].parameters.clone());
        if let Some(p) = plant {
            if sys.components[p].fmu.index_of("trial").is_some() {
                sys.components[p].set_text("trial", &k.to_string())?;
            }
        }
        bar.set_message(format!("{}/{trials}", k + 1));
        let offset = k as u64 * steps;
        let progress = |n: u64| {
            if n.is_multiple_of(256) {
                bar.set_position(offset + n)
            }
        };
        let live = |n: u64, missed: u64, worst_us: f64| {
            bar.set_message(format!(
                "{}/{trials} | {n} steps, {missed} missed, worst {worst_us:.0} us late",
                k + 1
            ))
        };
        let cfg = cosim::Config {
            start: sys.start_time.unwrap_or(0.0),
            stop: sys.start_time.unwrap_or(0.0) + stop,
            step: h,
            jacobi: args.jacobi,
            pace: pace.map(|(rtf, on_overrun, spin_ns, rights)| cosim::Pace {
                rtf,
                on_overrun,
                spin_ns,
                rights,
                live: (!args.quiet).then_some(&live as &(dyn Fn(u64, u64, f64) + Sync)),
            }),
            naming: Naming::Prefixed,
            echo_log: !args.quiet,
            progress: Some(&progress),
            limits: &limits,
        };
        let outcome = cosim::run_recycling(&sys, &cfg, std::mem::take(&mut spare))
            .map_err(|e| format!("trial {k}: {e}"))?;
        if let (Some(p), Some(s)) = (plant, saved) {
            sys.components[p].parameters = s;
        }
        simulated += outcome.steps as f64 * h;
        stepping += outcome.wall_s;
        let rec = outcome.recording;
        if k == 0 || args.save_trials {
            let name = if k == 0 {
                "results.csv".to_string()
            } else {
                format!("results_trial{k}.csv")
            };
            rec.write_csv(&out.join(name))?;
        }
        if let Some(mut p) = outcome.pacing {
            p.trial = k;
            if k == 0 && !args.quiet {
                for n in &p.rights.notes {
                    bar.suspend(|| eprintln!("{n}"));
                }
            }
            pacing.push(p);
        }
        if let Some(e) = outcome.error {
            bar.finish_and_clear();
            if let Some(p) = pacing.last() {
                return Err(format!("trial {k}: {e}\n{}", p.line()));
            }
            return Err(format!("trial {k}: {e}"));
        }
        if is_benchmark(&rec) {
            per_trial.push(TrialIndices {
                trial: k,
                indices: indices::evaluate(&rec, fs)?,
                frequency: frequency_response::evaluate(&rec, fs)?,
            });
            if k == 0 && camera {
                tracker = Some(indices::tracker(&rec, fs)?);
            }
        }
        if k == 0 {
            nominal = rec;
        } else {
            spare = rec.data; // the next trial records into this memory
        }
    }
    bar.finish_and_clear();
    let wall_s = begin.elapsed().as_secs_f64();
    let uncertain: Vec<&Indices> = per_trial
        .iter()
        .filter(|t| t.trial > 0)
        .map(|t| &t.indices)
        .collect();
    let mean = if uncertain.is_empty() {
        Indices::mean(&per_trial.iter().map(|t| &t.indices).collect::<Vec<_>>())
    } else {
        Indices::mean(&uncertain)
    };
    let report = Report {
        trials: per_trial,
        mean,
        tracker,
        wall_s,
        realtime_factor: simulated / stepping,
        deadlines: pacing,
    };
    let json = serde_json::to_string_pretty(&report)
        .map_err(|e| format!("cannot encode indices.json: {e}"))?;
    std::fs::write(out.join("indices.json"), json + "\n")
        .map_err(|e| format!("cannot write {}: {e}", out.join("indices.json").display()))?;
    let figures = if args.no_plots {
        Err("skipped (--no-plots)".to_string())
    } else {
        crate::plots::write_all(&nominal, &out.join("plots"), fs)
            .and_then(|mut f| {
                if let Some(d) = report.deadlines.first() {
                    f.push(crate::plots::step_times::draw(d, &out.join("plots"))?);
                }
                Ok(f)
            })
            .inspect_err(|e| {
                eprintln!("warning: plots not written: {e}");
            })
    };
    let page = out.join("report.html");
    let context = crate::report::Context {
        report: &report,
        figures,
        command: if args.invocation.is_empty() {
            std::env::args().collect()
        } else {
            args.invocation.clone()
        },
        system_file: system_file(args).display().to_string(),
        components: crate::report::Component::of(&sys),
        fs,
    };
    crate::report::write(&page, &context)?;
    Ok(RunResult { report, nominal })
}

/// The J table's rows: index, unit, entry names (the entry order of crate::indices).
pub const ROWS: [(&str, &str, &[&str]); 10] = [
    ("J1", "ms", &["act1", "act2"]),
    ("J2", "%", &["act1", "act2"]),
    ("J3", "%", &["act1", "act2"]),
    ("J4", "ms", &["act1", "act2"]),
    ("J5", "%", &["x27", "th21"]),
    ("J6", "%", &["x27", "th21"]),
    ("J7", "%", &["x27", "th21"]),
    ("J8", "%", &["x26", "th22", "x13", "th3"]),
    ("J9", "%", &["x27", "th21"]),
    ("J10", "%", &["x26", "th22", "x13", "th3"]),
];

/// The J table as printed by `marths run`.
pub fn table(report: &Report) -> String {
    if report.trials.is_empty() {
        return format!(
            "no J1..J10: the system lacks the benchmark's instances/columns (structure, controller, plant, reference)\nwall {:.2} s, {:.1}x real time\n",
            report.wall_s, report.realtime_factor
        );
    }
    let mut s = format!("{:<14}", "index");
    for t in &report.trials {
        s += &format!("{:>11}", format!("trial {}", t.trial));
    }
    s += &format!("{:>11}\n", "mean");
    for (k, (name, unit, entries)) in ROWS.iter().enumerate() {
        for (j, e) in entries.iter().enumerate() {
            s += &format!("{:<14}", format!("{name} {e} [{unit}]"));
            for t in &report.trials {
                s += &format!(
                    "{:>11.3}",
                    t.indices.lists()[k].get(j).copied().unwrap_or(f64::NAN)
                );
            }
            s += &format!(
                "{:>11.3}\n",
                report.mean.lists()[k].get(j).copied().unwrap_or(f64::NAN)
            );
        }
    }
    if let Some(t) = &report.tracker {
        s += &format!(
            "tracker: disp RMSE {:.3} mm, disp NRMSE {:.3} %, rot NRMSE {:.3} %, delay {} samples\n",
            t.disp_rmse_mm,
            t.disp_nrmse_pct,
            t.rot_nrmse_pct,
            t.delay_samples.map_or("-".to_string(), |d| d.to_string())
        );
    }
    if let Some(t) = report.trials.first() {
        for (a, i) in t.frequency.iter().enumerate() {
            s += &format!(
                "frequency response act{} (trial {}): at {:.2} Hz amplitude ratio {:.4}, phase {:.2} deg, delay {:.2} ms (J1 {:.2} ms)\n",
                a + 1,
                t.trial,
                i.dominant_hz,
                i.amplitude,
                i.phase_deg,
                i.delay_ms,
                t.indices.J1.get(a).copied().unwrap_or(f64::NAN)
            );
        }
    }
    s += &format!(
        "wall {:.2} s, {:.1}x real time\n",
        report.wall_s, report.realtime_factor
    );
    s
}
