//! `marths run`: the v-maRTHS closed loop (structure -> controller -> plant, reference
//! alongside) from an SSP system, over one nominal and several uncertain-plant trials
//! (docs/MODEL.md#control-plant-state-space: trial k > 0 perturbs the plant, default 1
//! nominal + 3 uncertain), with J1..J10 per trial and their mean over the uncertain trials.
//!
//! Option -> parameter mapping (applied before `--set`, which wins):
//! `--plant` -> plant.mode and the default system (crate::systems); `--feedback` ->
//! controller.feedback; `--record`, `--scale` -> structure.* and reference.*; `--seed` ->
//! plant.seed; trial k -> plant.trial = k (the names: crate::vmarths).
//!
//! Outputs in `--out DIR`: results.csv (the nominal trial; `--save-trials` adds
//! results_trial<k>.csv), indices.json (crate::run_report, with the frequency-domain
//! indicator of every trial, crate::frequency_response, and with `--realtime` the deadline
//! report of every trial), plots/*.png (plots/step_times.png when paced), report.html
//! (crate::report); error.txt when the run failed. With plant.tracker = events also
//! events.raw, the nominal trial's events (crate::event_stream), and the event camera's
//! figures; `--compare-tracker` reruns trial 0 with another tracker
//! (crate::tracker_comparison).

use std::path::Path;
use std::time::Instant;

use indicatif::ProgressBar;
use marths_host::cosim::{self, Naming, Outcome, Pace};
use marths_host::deadline_report::DeadlineReport;
use marths_host::fmu::Value;
use marths_host::{ssp, Realtime, Recording, System};

use crate::component_swap::{self, Swap};
use crate::controller_interface::Aliases;
use crate::event_stream;
use crate::frequency_response;
use crate::index_sources::{Signals, Sources};
use crate::indices;
use crate::plant_parameters;
use crate::plots::Figure;
use crate::run_options::RunOptions;
use crate::run_report::{Report, TrialIndices};
use crate::systems;
use crate::tracker_comparison::{self, Compared};
use crate::vmarths::{col, feedback, instance, mode, parameter};

fn set(sys: &mut System, inst: &str, var: &str, value: &str) -> Result<(), String> {
    sys.set_text(&format!("{inst}.{var}={value}"))?;
    // a String parameter and its number (crate::numbered) are set together
    crate::numbered::follow(sys, inst, var)
}

/// A system ready for its trials, with what the component swaps changed.
pub struct Prepared {
    pub sys: System,
    pub swaps: Vec<Swap>,
    /// The controller's aliases (interface name -> FMU variable).
    pub controller_aliases: Aliases,
}

/// Load the system, swap its components, and apply the options (see the module doc).
pub fn prepare(options: &RunOptions) -> Result<Prepared, String> {
    let file = systems::file(options)?;
    if !file.exists() {
        return Err(format!(
            "system file {} does not exist; give --system FILE or run from the checkout (MARTHS_SYSTEMS_DIR names the folder of the shipped systems)",
            file.display()
        ));
    }
    let mut desc = ssp::read(&file)?;
    let aliases = component_swap::parse_maps(&options.maps)?;
    let none = Aliases::new();
    let mut swaps = Vec::new();
    for (inst, fmu) in options.swaps()? {
        let a = aliases.get(&inst).unwrap_or(&none);
        swaps.push(component_swap::swap(&mut desc, &inst, &fmu, a)?);
    }
    component_swap::apply_aliases(&mut desc, &aliases)?;
    let mut sys = System::load(desc)?;
    crate::numbered::settle(&mut sys)?;
    if let Some(p) = options.plant {
        set(&mut sys, instance::PLANT, parameter::MODE, p.name())?;
    }
    if let Some(f) = options.feedback {
        if !sys.has(instance::CONTROLLER, parameter::FEEDBACK) {
            return Err(format!(
                "--feedback sets controller.{}, which the controller FMU does not have; a controller of your own takes its feedback from the inputs it declares (x_camera, theta_camera): leave --feedback out",
                parameter::FEEDBACK
            ));
        }
        set(
            &mut sys,
            instance::CONTROLLER,
            parameter::FEEDBACK,
            f.name(),
        )?;
    }
    for inst in [instance::STRUCTURE, instance::REFERENCE] {
        let given = inst == instance::STRUCTURE;
        if let Some(r) = &options.record {
            if given || sys.has(inst, parameter::RECORD) {
                set(&mut sys, inst, parameter::RECORD, r)?;
            }
        }
        if let Some(s) = options.scale {
            if given || sys.has(inst, parameter::SCALE) {
                set(&mut sys, inst, parameter::SCALE, &s.to_string())?;
            }
        }
    }
    if let Some(s) = options.seed {
        set(&mut sys, instance::PLANT, parameter::SEED, &s.to_string())?;
    }
    for s in &options.sets {
        sys.set_text(s).map_err(crate::host_errors::cli)?;
        if let Some((inst, var)) = s
            .split_once('=')
            .and_then(|(l, _)| l.trim().split_once('.'))
        {
            crate::numbered::follow(&mut sys, inst, var)?;
        }
    }
    let text = |i: &str, v: &str| sys.text_of(i, v);
    if text(instance::CONTROLLER, parameter::FEEDBACK).as_deref() == Some(feedback::CAMERA)
        && text(instance::PLANT, parameter::MODE).as_deref() == Some(mode::STATE_SPACE)
    {
        return Err("camera feedback needs the virtual plant (the state-space plant has no camera): add --plant virtual".into());
    }
    Ok(Prepared {
        sys,
        swaps,
        controller_aliases: aliases
            .get(instance::CONTROLLER)
            .cloned()
            .unwrap_or_default(),
    })
}

/// Simulated time of a run: --duration, the record's length, or the system's stopTime.
pub fn duration(options: &RunOptions, sys: &System) -> Result<f64, String> {
    if let Some(d) = options.duration {
        return if d > 0.0 && d.is_finite() {
            Ok(d)
        } else {
            Err(format!(
                "--duration {d} must be a positive number of seconds"
            ))
        };
    }
    if let Some(Value::String(r)) = sys.value_of(instance::STRUCTURE, parameter::RECORD) {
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

/// Run all trials and write the outputs. An error after some results exist still writes
/// them (and error.txt) before returning it.
pub fn run(options: &RunOptions) -> Result<RunResult, String> {
    let out = &options.out;
    std::fs::create_dir_all(out)
        .map_err(|e| format!("cannot create output directory {}: {e}", out.display()))?;
    let _ = std::fs::remove_file(out.join("error.txt"));
    let result = run_trials(options);
    if let Err(e) = &result {
        let _ = std::fs::write(out.join("error.txt"), format!("{e}\n"));
    }
    result
}

/// What every trial of a run shares.
struct Setup {
    /// The plant instance, if the system has one.
    plant: Option<usize>,
    trials: u32,
    /// Whether the tracker is evaluated: the plant films the node (virtual mode with its
    /// camera on; the plant's `camera` parameter defaults to true).
    camera: bool,
    /// Simulated time [s], communication step [s], steps per trial.
    stop: f64,
    h: f64,
    steps: u64,
    realtime: Option<Realtime>,
    step_timeout: Option<std::time::Duration>,
}

impl Setup {
    fn of(options: &RunOptions, sys: &System) -> Result<Setup, String> {
        let stop = duration(options, sys)?;
        let plant = sys.component(instance::PLANT).ok();
        let has_trial =
            plant.is_some_and(|p| sys.components[p].fmu.index_of(parameter::TRIAL).is_some());
        let trials = options.trials.unwrap_or(if has_trial { 4 } else { 1 });
        if trials == 0 {
            return Err("--trials 0: a run has at least one trial (trial 0 is the nominal plant; 4 = nominal + 3 uncertain)".into());
        }
        if trials > 1 && !has_trial {
            return Err("--trials > 1 needs an instance `plant` with an Integer parameter `trial`; use --trials 1 for this system".into());
        }
        let camera = matches!(sys.value_of(instance::PLANT, parameter::MODE), Some(Value::String(m)) if m == mode::VIRTUAL)
            && !matches!(
                sys.value_of(instance::PLANT, parameter::CAMERA),
                Some(Value::Boolean(false))
            );
        let h = options.step_size()?;
        let realtime = options.realtime()?;
        let step_timeout = options.step_timeout()?;
        Ok(Setup {
            plant,
            trials,
            camera,
            stop,
            h,
            steps: cosim::step_count(0.0, stop, h),
            realtime,
            step_timeout,
        })
    }

    /// The sampling rate of the indices, the frequency response and the plots.
    fn fs(&self) -> f64 {
        1.0 / self.h
    }
}

/// Run trial `k` of `sys` (plant.trial = k for this trial only), recording into `spare`.
fn run_trial(
    sys: &mut System,
    options: &RunOptions,
    setup: &Setup,
    k: u32,
    bar: &ProgressBar,
    spare: Vec<f64>,
) -> Result<Outcome, String> {
    plant_parameters::kept(sys, setup.plant, |sys| {
        if let Some(p) = setup.plant {
            if sys.components[p].fmu.index_of(parameter::TRIAL).is_some() {
                sys.components[p].set_text(parameter::TRIAL, &k.to_string())?;
            }
        }
        step_trial(sys, options, setup, k, bar, spare)
    })
}

/// Step trial `k` of `sys` as its parameters stand, recording into `spare`.
fn step_trial(
    sys: &mut System,
    options: &RunOptions,
    setup: &Setup,
    k: u32,
    bar: &ProgressBar,
    spare: Vec<f64>,
) -> Result<Outcome, String> {
    let trials = setup.trials;
    bar.set_message(format!("{}/{trials}", k + 1));
    let offset = k as u64 * setup.steps;
    let progress = |s: &cosim::StepDone| {
        if s.steps.is_multiple_of(256) {
            bar.set_position(offset + s.steps)
        }
        std::ops::ControlFlow::Continue(())
    };
    let live = |n: u64, missed: u64, worst_us: f64| {
        bar.set_message(format!(
            "{}/{trials} | {n} steps, {missed} missed, worst {worst_us:.0} us late",
            k + 1
        ))
    };
    let start = sys.start_time.unwrap_or(0.0);
    // a hung FMU call ends the process (marths_host::cosim::watchdog): keep what it left
    let on_hang = |h: cosim::Hang| {
        let message = format!("trial {k}: {}", h.message);
        bar.finish_and_clear();
        let kept = save_trial(options, sys, k, &h.recording).err();
        let _ = std::fs::write(options.out.join("error.txt"), format!("{message}\n"));
        eprintln!("error: {message}");
        if let Some(e) = kept {
            eprintln!("error: {e}");
        }
    };
    let cfg = cosim::Config {
        start,
        stop: start + setup.stop,
        step: setup.h,
        jacobi: options.jacobi,
        pace: setup.realtime.as_ref().map(|r| Pace {
            live: (!options.quiet).then_some(&live as &(dyn Fn(u64, u64, f64) + Sync)),
            ..r.pace()
        }),
        naming: Naming::Prefixed,
        echo_log: !options.quiet,
        step_finished: Some(&progress),
        fmi_call_logger: None,
        timeout: None,
        limits: &options.limits,
        step_timeout: setup.step_timeout,
        on_hang: Some(&on_hang),
    };
    cosim::run_recycling(sys, &cfg, spare)
        .map_err(|e| format!("trial {k}: {}", crate::host_errors::cli(e)))
}

/// Write results.csv of the nominal trial, results_trial<k>.csv of the others with
/// `--save-trials`, each with its sidecar (results.json: the unit and description of every
/// column, marths_host::recording_columns).
fn save_trial(options: &RunOptions, sys: &System, k: u32, rec: &Recording) -> Result<(), String> {
    if k == 0 || options.save_trials {
        let name = if k == 0 {
            "results.csv".to_string()
        } else {
            format!("results_trial{k}.csv")
        };
        let path = options.out.join(name);
        rec.write_csv(&path)?;
        marths_host::recording_columns::write_sidecar(sys, rec, &path)?;
    }
    Ok(())
}

fn run_trials(options: &RunOptions) -> Result<RunResult, String> {
    let Prepared {
        mut sys,
        swaps,
        controller_aliases,
    } = prepare(options)?;
    if !options.quiet {
        for n in swaps.iter().flat_map(|s| &s.notes) {
            eprintln!("note: {n}");
        }
        for c in sys.components.iter().filter(|c| c.fmu.runtime.is_some()) {
            eprintln!(
                "note: {}: {}",
                c.name,
                c.fmu.runtime.as_deref().unwrap_or_default()
            );
        }
    }
    let sources = Sources::of(&sys, options.jacobi, &controller_aliases);
    let setup = Setup::of(options, &sys)?;
    let (trials, fs) = (setup.trials, setup.fs());
    let compare = tracker_comparison::check(&sys, options, setup.camera)?;
    let events = event_stream::Plan::of(&sys, &options.out, trials);
    let bar = crate::progress::bar(
        setup.steps * (trials + u32::from(compare.is_some())) as u64,
        "{spinner} trial {msg} [{bar:40}] {percent}% {elapsed}/{duration}",
        !options.quiet,
    );
    let begin = Instant::now();
    let mut per_trial = Vec::new();
    let mut nominal = Recording::default();
    let mut tracker = None;
    let mut pacing: Vec<DeadlineReport> = Vec::new();
    let mut simulated = 0.0;
    let mut stepping = 0.0;
    let mut spare = Vec::new();
    let mut page_view = None;
    for k in 0..trials {
        let memory = std::mem::take(&mut spare);
        let outcome = match (&events, k) {
            // the nominal trial names its events file for itself only
            (Some(plan), 0) => plant_parameters::kept(&mut sys, setup.plant, |sys| {
                plan.name_file(sys)?;
                run_trial(sys, options, &setup, k, &bar, memory)
            })?,
            _ => run_trial(&mut sys, options, &setup, k, &bar, memory)?,
        };
        simulated += outcome.steps as f64 * setup.h;
        stepping += outcome.wall_s;
        let rec = outcome.recording;
        save_trial(options, &sys, k, &rec)?;
        if let Some(mut p) = outcome.pacing {
            p.trial = k;
            if k == 0 && !options.quiet {
                for n in &p.rights.notes {
                    bar.suspend(|| eprintln!("{n}"));
                }
            }
            pacing.push(p);
        }
        if let Some(e) = outcome.error {
            bar.finish_and_clear();
            let e = crate::host_errors::cli(e);
            if let Some(p) = pacing.last() {
                return Err(format!("trial {k}: {e}\n{}", p.line()));
            }
            return Err(format!("trial {k}: {e}"));
        }
        if sources.is_benchmark(&rec) {
            let signals = Signals::of(&rec, &sources).map_err(|e| format!("trial {k}: {e}"))?;
            per_trial.push(evaluate(k, &signals, fs)?);
            if k == 0 {
                page_view = Some(signals.page_view(&rec)?);
            }
            if k == 0 && setup.camera {
                tracker = Some(tracker_indices(&sys, &rec, fs)?);
            }
        }
        if k == 0 {
            nominal = rec;
        } else {
            spare = rec.data; // the next trial records into this memory
        }
    }
    let compared = match &compare {
        Some(other) => Some(tracker_comparison::run(&mut sys, other, fs, |sys| {
            run_trial(sys, options, &setup, 0, &bar, Vec::new())
        })?),
        None => None,
    };
    bar.finish_and_clear();
    let stream = events.as_ref().map(|plan| {
        let read = plan.read();
        if let Err(e) = &read {
            eprintln!("warning: no event figures: {e}");
        }
        read
    });
    let wall_s = begin.elapsed().as_secs_f64();
    let mut report = Report::of(per_trial, tracker, wall_s, simulated / stepping, pacing);
    if let (Some(plan), Some(Ok(s))) = (&events, &stream) {
        if let Ok(file) = &plan.file {
            report.events = Some(event_stream::Summary::of(s, file, setup.stop));
        }
    }
    report.compared_tracker = compared.as_ref().map(|c| c.summary.clone());
    report.components = crate::report::Component::of(&sys);
    report.settings = crate::run_settings::Settings::of(
        &sys,
        crate::run_settings::Run {
            system: systems::file(options)?.display().to_string(),
            step_s: setup.h,
            duration_s: setup.stop,
            trials,
            jacobi: options.jacobi,
            realtime: setup.realtime.is_some(),
        },
    );
    if !report.trials.is_empty() {
        report.index_sources = sources.describe();
        let record = sys.text_of(instance::STRUCTURE, parameter::RECORD);
        report.flags = crate::index_validity::flags(&report.mean, setup.stop, record.as_deref());
    }
    report.write(&options.out)?;
    let extras = Extras {
        events: stream,
        compared,
        tracker: sys
            .text_of(instance::PLANT, parameter::TRACKER)
            .unwrap_or_else(|| "camera".into()),
        duration_s: setup.stop,
    };
    write_pages(
        options,
        &report,
        page_view.as_ref().unwrap_or(&nominal),
        &extras,
        fs,
    )?;
    Ok(RunResult { report, nominal })
}

/// The tracker indices of the nominal trial: of the separate tracker FMU (instance
/// `tracker`, its calibration named) when the system has one, else of the plant's built-in
/// tracker.
fn tracker_indices(sys: &System, rec: &Recording, fs: f64) -> Result<indices::Tracker, String> {
    let Ok(t) = sys.component(instance::TRACKER) else {
        return indices::tracker(rec, fs, &col::CAMERA);
    };
    let c = &sys.components[t];
    let mut tracker = indices::tracker(rec, fs, &col::TRACKER_CAMERA)?;
    tracker.source = Some(format!(
        "{} ({}, FMI {}, {})",
        c.name,
        c.fmu.info.model_name,
        c.fmu.info.fmi_version,
        c.fmu.source.display()
    ));
    tracker.calibration = sys.text_of(instance::TRACKER, parameter::CALIBRATION);
    Ok(tracker)
}

/// J1..J10 and the frequency-domain indicator of trial `k`.
fn evaluate(k: u32, signals: &Signals, fs: f64) -> Result<TrialIndices, String> {
    Ok(TrialIndices {
        trial: k,
        indices: indices::evaluate(signals, fs),
        frequency: frequency_response::evaluate(signals, fs)?,
    })
}

/// What the event camera (plant.tracker = events) and a compared tracker add to the pages.
struct Extras {
    /// The nominal trial's events (crate::event_stream), or why there are none; None when the
    /// tracker is not `events`.
    events: Option<Result<marths_camera::events::Evt3Stream, String>>,
    /// The other tracker's rerun of trial 0 (--compare-tracker).
    compared: Option<Compared>,
    /// This run's plant.tracker.
    tracker: String,
    /// Simulated time of a trial [s].
    duration_s: f64,
}

/// The plots of the nominal trial (unless --no-plots; a failure is a warning) and
/// report.html.
fn write_pages(
    options: &RunOptions,
    report: &Report,
    nominal: &Recording,
    extras: &Extras,
    fs: f64,
) -> Result<(), String> {
    let out = &options.out;
    let figures = if options.no_plots {
        Err("skipped (--no-plots)".to_string())
    } else {
        plots(
            nominal,
            report.deadlines.first(),
            extras,
            &out.join("plots"),
            fs,
        )
        .inspect_err(|e| {
            eprintln!("warning: plots not written: {e}");
        })
    };
    let context = crate::report::Context {
        report,
        figures,
        command: if options.invocation.is_empty() {
            std::env::args().collect()
        } else {
            options.invocation.clone()
        },
        system_file: systems::file(options)?.display().to_string(),
        components: report.components.clone(),
        events_note: match &extras.events {
            Some(Err(why)) => Some(why.clone()),
            _ => None,
        },
        fs,
    };
    crate::report::write(&out.join("report.html"), &context)
}

/// The plots of a run, when paced the step times of its nominal trial, and the event
/// camera's and the compared tracker's figures (`extras`).
fn plots(
    nominal: &Recording,
    deadlines: Option<&DeadlineReport>,
    extras: &Extras,
    dir: &Path,
    fs: f64,
) -> Result<Vec<Figure>, String> {
    use crate::plots::tracker_error::{self, Run};
    let mut f = crate::plots::write_all(nominal, dir, fs)?;
    if let Some(d) = deadlines {
        f.push(crate::plots::step_times::draw(d, dir)?);
    }
    if let Some(Ok(s)) = &extras.events {
        f.extend(crate::plots::write_events(
            &s.events,
            nominal,
            extras.duration_s,
            dir,
        )?);
    }
    if extras.events.is_some() || extras.compared.is_some() {
        let mut runs = vec![Run {
            tracker: &extras.tracker,
            recording: nominal,
        }];
        runs.extend(extras.compared.iter().map(|c| Run {
            tracker: &c.summary.tracker,
            recording: &c.recording,
        }));
        let kind = if extras.events.is_some() {
            crate::plots::Kind::Events
        } else {
            crate::plots::Kind::Error
        };
        f.extend(tracker_error::draw(&runs, dir, kind)?);
    }
    Ok(f)
}
