//! The loader and instance API on an FMU this project did not build: the C FMU of
//! tests/c_fmu, compiled here against fmpy's FMI 2.0 headers (tests/c_fmu/build.sh needs the
//! project's .venv with fmpy, which scripts/setup installs).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, OnceLock};

use std::ops::ControlFlow;
use std::sync::Mutex;

use marths_host::cosim::{self, Naming};
use marths_host::fmu::{Fmu, Instance};
use marths_host::system::System;
use marths_host::{Error, SimulateOptions};

fn lag_fmu() -> &'static Path {
    static FMU: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &FMU.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let dir = tempfile::tempdir().unwrap();
        let out = Command::new(root.join("tests/c_fmu/build.sh"))
            .arg(dir.path())
            .output()
            .expect("run tests/c_fmu/build.sh");
        assert!(
            out.status.success(),
            "building the C test FMU failed (needs cc and .venv with fmpy): {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let fmu = dir.path().join("lag.fmu");
        (dir, fmu)
    })
    .1
}

#[test]
fn loads_instantiates_steps_and_logs_with_printf_arguments() {
    let fmu = Arc::new(Fmu::load(lag_fmu()).unwrap());
    assert_eq!(fmu.model_identifier, "lag");
    let mut i = Instance::new(fmu.clone(), "first", false, false).unwrap();
    // the FMU logs "instantiated %s (%s)" through the variadic logger
    let log = i.log();
    assert_eq!(
        log[0].text,
        format!("instantiated first ({})", fmu.info.token)
    );
    i.setup_experiment(0.0, None).unwrap();
    let u = fmu.variable("u").unwrap().value_reference;
    let y = fmu.variable("y").unwrap().value_reference;
    i.set_real(&[u], &[2.0]).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let mut out = [0.0];
    for n in 0..10 {
        i.do_step(n as f64 * 0.125, 0.125).unwrap();
    }
    i.get_real(&[y], &mut out).unwrap();
    // y = k u (1 - exp(-t/tau)), k = 2, tau = 0.1, t = 1.25
    assert!((out[0] - 4.0 * (1.0 - (-12.5f64).exp())).abs() < 1e-12);
    let label = fmu.variable("label").unwrap().value_reference;
    assert_eq!(i.get_string(&[label]).unwrap(), ["lag"]);
}

#[test]
fn an_error_names_the_call_and_quotes_the_fmu_log() {
    let fmu = Arc::new(Fmu::load(lag_fmu()).unwrap());
    let mut i = Instance::new(fmu.clone(), "bad", false, false).unwrap();
    let tau = fmu.variable("tau").unwrap().value_reference;
    i.set_real(&[tau], &[-1.0]).unwrap();
    i.enter_initialization_mode().unwrap();
    let e = i.exit_initialization_mode().unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("fmi2ExitInitializationMode returned fmi2Error"),
        "{text}"
    );
    assert!(text.contains("tau = -1 must be > 0"), "{text}");
    // unknown value reference: the FMU says so, the master passes it on
    let e = i.get_real(&[99], &mut [0.0]).unwrap_err();
    assert!(
        e.to_string().contains("99 is not a Real value reference"),
        "{e}"
    );
}

#[test]
fn fatal_stops_all_calls_and_dropping_is_safe_on_every_path() {
    let fmu = Arc::new(Fmu::load(lag_fmu()).unwrap());
    // many instances created and dropped in every state
    for k in 0..50 {
        let mut i = Instance::new(fmu.clone(), &format!("i{k}"), false, false).unwrap();
        if k % 2 == 0 {
            i.enter_initialization_mode().unwrap();
            if k % 4 == 0 {
                i.exit_initialization_mode().unwrap();
                i.do_step(0.0, 0.01).unwrap();
            }
        }
    }
    let mut i = Instance::new(fmu.clone(), "doomed", false, false).unwrap();
    let fatal = fmu.variable("fatal").unwrap().value_reference;
    let fail = fmu.variable("fail_time").unwrap().value_reference;
    i.set_boolean(&[fatal], &[true]).unwrap();
    i.set_real(&[fail], &[0.0]).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let e = i.do_step(0.0, 0.01).unwrap_err();
    assert!(e.to_string().contains("fmi2Fatal"));
    // after fmi2Fatal the master refuses further calls itself
    let e = i.do_step(0.01, 0.01).unwrap_err();
    assert!(e.log.is_empty() && e.call == "fmi2DoStep");
    drop(i); // no fmi2FreeInstance after fatal, no crash
             // the library stays usable for fresh instances
    let mut j = Instance::new(fmu, "after", false, false).unwrap();
    j.enter_initialization_mode().unwrap();
    j.exit_initialization_mode().unwrap();
    j.do_step(0.0, 0.01).unwrap();
}

#[test]
fn the_unpacked_directory_is_removed_when_the_fmu_is_dropped() {
    let fmu = Fmu::load(lag_fmu()).unwrap();
    let root = fmu.root().to_path_buf();
    assert!(root.join("binaries/linux64/lag.so").is_file());
    drop(fmu);
    assert!(!root.exists());
}

#[test]
fn simulate_a_single_fmu_with_a_set_and_record_every_output() {
    let mut sys = System::single(lag_fmu()).unwrap();
    sys.components[0].set_text("u", "1").unwrap();
    let e = sys.components[0].set_text("steps", "3").unwrap_err();
    assert!(
        matches!(&e, Error::Variable { instance, variable, .. } if instance == "lag" && variable == "steps"),
        "{e:?}"
    );
    assert!(e.to_string().contains("only parameters and inputs"), "{e}");
    let cfg = cosim::Config {
        start: 0.0,
        stop: 1.0,
        step: 1.0 / 64.0,
        jacobi: false,
        pace: None,
        naming: Naming::Plain,
        echo_log: false,
        step_finished: None,
        fmi_call_logger: None,
        timeout: None,
        limits: &[],
        step_timeout: None,
        on_hang: None,
    };
    let out = cosim::run(&sys, &cfg).unwrap();
    assert!(out.error.is_none());
    assert_eq!(
        out.recording.columns,
        ["time", "y", "ft", "steps", "positive"]
    );
    assert_eq!(out.recording.rows(), 65);
    let steps = out.recording.column("steps").unwrap();
    assert_eq!(steps[64], 64.0);
    let t = out.recording.column("time").unwrap();
    assert_eq!(t[64], 1.0);
}

/// The one-call entry point: options as a TOML table, the FMU's DefaultExperiment where they
/// say nothing, the same rows as the engine's loop; a limit trips the interlock; a bad start
/// value names the variable.
#[test]
fn simulate_takes_serde_options_and_gives_the_loops_rows() {
    let options: marths_host::SimulateOptions = toml::from_str(
        r#"
        stop_time = 1.0
        step_size = 0.015625
        start_values = [["u", "1"]]
        "#,
    )
    .unwrap();
    let out = marths_host::simulate(lag_fmu(), &options).unwrap();
    assert!(out.error.is_none());
    assert_eq!(out.system, "lag");
    assert_eq!(out.step, 1.0 / 64.0);
    assert_eq!(
        out.recording.columns,
        ["time", "y", "ft", "steps", "positive"]
    );
    assert_eq!(out.recording.rows(), 65);
    // y = k u (1 - exp(-t/tau)) with k = 2 passes 1.5 at t = tau ln 4 = 0.139 s
    let limited = marths_host::SimulateOptions {
        limits: vec![marths_host::Limit {
            instance: "lag".into(),
            variable: "y".into(),
            lo: -1.5,
            hi: 1.5,
        }],
        ..options.clone()
    };
    let out = marths_host::simulate(lag_fmu(), &limited).unwrap();
    let e = out.error.unwrap();
    assert!(
        matches!(&e, Error::Output { instance, variable, value, .. } if instance == "lag" && variable == "y" && *value > 1.5),
        "{e:?}"
    );
    let text = e.to_string();
    assert!(
        text.contains("interlock: output y") && text.contains("[-1.5, 1.5]"),
        "{text}"
    );
    assert!(out.recording.rows() < 65);
    let bad = marths_host::SimulateOptions {
        start_values: vec![("nope".into(), "1".into())],
        ..options
    };
    let e = marths_host::simulate(lag_fmu(), &bad).err().unwrap();
    assert!(
        matches!(&e, Error::StartValue { assignment, variable: Some(v), .. } if assignment == "nope=1" && v == "nope"),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("nope=1: "), "{e}");
    assert!(e.to_string().contains("no variable \"nope\""), "{e}");
}

/// With no step in the options the FMU's DefaultExperiment stepSize (0.01 s) is the step, for
/// the FMU alone and for a system of it.
#[test]
fn the_default_step_is_the_fmus_default_experiment() {
    let out = marths_host::simulate(lag_fmu(), &SimulateOptions::default()).unwrap();
    assert_eq!(out.step, 0.01);
    // DefaultExperiment stopTime = 1: t = 0, 0.01, ..., 1
    assert_eq!(out.recording.rows(), 101);
    let ssd = lag_fmu().with_file_name("lag_loop.ssd");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    std::fs::copy(root.join("tests/c_fmu/lag_loop.ssd"), &ssd).unwrap();
    let out = marths_host::simulate(&ssd, &SimulateOptions::default()).unwrap();
    assert_eq!(out.step, 0.01);
    assert_eq!(out.recording.rows(), 101);
}

/// Output selection and interval keep the columns and rows asked for, with the values of the
/// full recording; a name that is not an output and an interval that is not a multiple of the
/// step are errors before the run, naming the field.
#[test]
fn output_selection_and_interval_thin_the_full_recording() {
    let base = SimulateOptions {
        stop_time: Some(1.0),
        step_size: Some(0.01),
        start_values: vec![("u".into(), "1".into())],
        ..SimulateOptions::default()
    };
    let full = marths_host::simulate(lag_fmu(), &base).unwrap().recording;
    let thin = marths_host::simulate(
        lag_fmu(),
        &SimulateOptions {
            output: Some(vec!["y".into()]),
            output_interval: Some(0.05),
            ..base.clone()
        },
    )
    .unwrap()
    .recording;
    assert_eq!(thin.columns, ["time", "y"]);
    assert_eq!(thin.rows(), 21);
    let (t, y) = (full.column("time").unwrap(), full.column("y").unwrap());
    let want_t: Vec<f64> = t.iter().step_by(5).copied().collect();
    let want_y: Vec<f64> = y.iter().step_by(5).copied().collect();
    assert_eq!(thin.column("time").unwrap(), want_t);
    assert_eq!(thin.column("y").unwrap(), want_y);
    let e = marths_host::simulate(
        lag_fmu(),
        &SimulateOptions {
            output: Some(vec!["u".into()]),
            ..base.clone()
        },
    )
    .err()
    .unwrap();
    assert!(
        matches!(&e, Error::Recording { column, .. } if column == "u"),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .contains("the recorded ones are y, ft, steps, positive"),
        "{e}"
    );
    let e = marths_host::simulate(
        lag_fmu(),
        &SimulateOptions {
            output_interval: Some(0.015),
            ..base
        },
    )
    .err()
    .unwrap();
    assert!(
        matches!(
            &e,
            Error::Options {
                option: "output_interval",
                ..
            }
        ),
        "{e:?}"
    );
}

/// The step callback sees every step and can end the run; the call logger sees each FMI call;
/// a spent wall-time budget ends the run with Error::Timeout and the rows so far.
#[test]
fn step_callback_call_logger_and_timeout() {
    let calls = Arc::new(Mutex::new(Vec::<String>::new()));
    let seen = calls.clone();
    let options = SimulateOptions {
        stop_time: Some(1.0),
        step_size: Some(0.01),
        ..SimulateOptions::default()
    }
    .with_step_finished(|s| {
        assert_eq!(s.recording.rows() as u64, s.steps + 1);
        assert_eq!(s.of, 100);
        if s.steps == 40 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .with_fmi_call_logger(move |c| seen.lock().unwrap().push(c.to_string()));
    let out = marths_host::simulate(lag_fmu(), &options).unwrap();
    assert!(out.stopped_early && out.error.is_none());
    assert_eq!(out.steps, 40);
    assert_eq!(out.recording.rows(), 41);
    let calls = calls.lock().unwrap();
    assert_eq!(
        calls
            .iter()
            .filter(|c| *c == "lag: fmi2DoStep -> fmi2OK")
            .count(),
        40
    );
    assert_eq!(calls[0], "lag: fmi2SetupExperiment -> fmi2OK");
    let out = marths_host::simulate(
        lag_fmu(),
        &SimulateOptions {
            stop_time: Some(1.0),
            step_size: Some(0.01),
            timeout: Some(1e-9),
            ..SimulateOptions::default()
        },
    )
    .unwrap();
    assert!(
        matches!(out.error, Some(Error::Timeout { .. })),
        "{:?}",
        out.error
    );
    assert_eq!(out.steps, 1);
    assert_eq!(out.recording.rows(), 2);
}
