//! The FMI 3.0 loader and instance API on the workspace's test FMU `oscillator` (its cdylib
//! from `cargo build --release --workspace`, unpacked here by hand: modelDescription.xml from
//! the library's `marthsModelDescription3` and the library in this machine's FMI 3.0 folder).
//! Oracles: the damped oscillator's closed-form response, and the same binary driven through
//! its FMI 2.0 API by the FMI 2.0 loader.

use std::ffi::{c_char, CStr};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use marths_host::cosim::{self, Naming};
use marths_host::fmu::{AnyInstance, Fmu, Instance, Instance3, VarType};
use marths_host::system::System;
use model_description::platform;

/// The cdylib of the oscillator beside this test's binary (target/<profile>/).
fn library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(Path::parent).unwrap();
    let lib = dir.join(format!(
        "{}oscillator{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ));
    assert!(
        lib.is_file(),
        "{} is missing: build it with cargo build --release --workspace --all-targets",
        lib.display()
    );
    lib
}

/// The description the library generates (`symbol`: marthsModelDescription or ...3).
fn description(lib: &Path, symbol: &str) -> String {
    // SAFETY: the workspace's own cdylib; the symbol returns a static C string or NULL.
    unsafe {
        let l = libloading::Library::new(lib).unwrap();
        let f: libloading::Symbol<unsafe extern "C" fn() -> *const c_char> =
            l.get(symbol.as_bytes()).unwrap();
        let p = f();
        assert!(!p.is_null(), "{symbol} returned NULL");
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// The oscillator unpacked as an FMI 3.0 FMU (`three`) or an FMI 2.0 one.
fn unpacked(three: bool) -> &'static Path {
    static DIRS: [OnceLock<tempfile::TempDir>; 2] = [OnceLock::new(), OnceLock::new()];
    DIRS[usize::from(three)]
        .get_or_init(|| {
            let lib = library();
            let d = tempfile::tempdir().unwrap();
            let (symbol, p) = if three {
                ("marthsModelDescription3", platform::host3()[0])
            } else {
                ("marthsModelDescription", platform::host()[0])
            };
            std::fs::write(
                d.path().join("modelDescription.xml"),
                description(&lib, symbol),
            )
            .unwrap();
            let bin = d.path().join("binaries").join(p.folder);
            std::fs::create_dir_all(&bin).unwrap();
            std::fs::create_dir_all(d.path().join("resources")).unwrap();
            std::fs::copy(&lib, bin.join(format!("oscillator.{}", p.ext))).unwrap();
            d
        })
        .path()
}

/// A run from 0 to `stop` with steps of `h`, columns named by `naming`.
fn config(stop: f64, h: f64, naming: Naming) -> cosim::Config<'static> {
    cosim::Config {
        start: 0.0,
        stop,
        step: h,
        jacobi: false,
        pace: None,
        naming,
        echo_log: false,
        step_finished: None,
        fmi_call_logger: None,
        timeout: None,
        limits: &[],
        step_timeout: None,
        on_hang: None,
    }
}

fn load(three: bool) -> Arc<Fmu> {
    Arc::new(Fmu::load(unpacked(three)).unwrap())
}

#[test]
fn the_fmi3_description_maps_to_the_same_variables_as_the_fmi2_one() {
    let (f3, f2) = (load(true), load(false));
    assert!(f3.is_fmi3() && !f2.is_fmi3());
    assert!(
        f3.info.fmi_version.starts_with("3."),
        "{}",
        f3.info.fmi_version
    );
    assert_eq!(f3.model_identifier, "oscillator");
    let view = |f: &Fmu| {
        f.variables
            .iter()
            .map(|v| (v.name.clone(), v.ty, v.causality, v.start.clone()))
            .collect::<Vec<_>>()
    };
    let (a, b) = (view(&f3), view(&f2));
    // the FMI 3.0 description adds the independent variable time; the others are the same
    let a: Vec<_> = a
        .into_iter()
        .filter(|v| b.iter().any(|w| w.0 == v.0))
        .collect();
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((&x.0, x.1, x.2), (&y.0, y.1, y.2));
        let num = |s: &Option<String>| s.as_deref().and_then(|t| t.parse::<f64>().ok());
        if x.1 == VarType::Real {
            assert_eq!(num(&x.3), num(&y.3), "{}", x.0);
        }
    }
}

#[test]
fn steps_match_the_closed_form_response_and_the_fmi2_api_of_the_same_binary() {
    let f3 = load(true);
    let mut i = Instance3::new(f3.clone(), "three", false, false).unwrap();
    let mut j = Instance::new(load(false), "two", false, false).unwrap();
    let vr = |f: &Fmu, n: &str| f.variable(n).unwrap().value_reference;
    let (zeta, x, steps, moving, label) = (
        vr(&f3, "zeta"),
        vr(&f3, "x"),
        vr(&f3, "steps"),
        vr(&f3, "moving"),
        vr(&f3, "label_out"),
    );
    i.set_real(&[zeta], &[0.0]).unwrap();
    j.set_real(&[vr(&j.fmu, "zeta")], &[0.0]).unwrap();
    i.setup_experiment(0.0, Some(1.0));
    j.setup_experiment(0.0, Some(1.0)).unwrap();
    i.enter_initialization_mode().unwrap();
    j.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    j.exit_initialization_mode().unwrap();
    let h = 1.0 / 64.0;
    let (mut a, mut b) = ([0.0], [0.0]);
    for n in 0..64 {
        i.do_step(n as f64 * h, h).unwrap();
        j.do_step(n as f64 * h, h).unwrap();
        i.get_real(&[x], &mut a).unwrap();
        j.get_real(&[vr(&j.fmu, "x")], &mut b).unwrap();
        assert_eq!(a[0].to_bits(), b[0].to_bits(), "step {n}");
        // undamped, x0 = 1, v0 = 0: x = cos(omega t)
        let t = (n + 1) as f64 * h;
        assert!((a[0] - (2.0 * std::f64::consts::PI * t).cos()).abs() < 1e-12);
    }
    let mut k = [0];
    i.get_integer(&[steps], &mut k).unwrap();
    assert_eq!(k, [64]);
    let mut m = [false];
    i.get_boolean(&[moving], &mut m).unwrap();
    let mut m2 = [false];
    j.get_boolean(&[vr(&j.fmu, "moving")], &mut m2).unwrap();
    assert_eq!(m, m2);
    assert_eq!(
        i.get_string(&[label]).unwrap(),
        j.get_string(&[vr(&j.fmu, "label_out")]).unwrap()
    );
    i.terminate().unwrap();
    i.reset().unwrap();
}

#[test]
fn an_fmu_state_restores_and_survives_serialization() {
    let f = load(true);
    let x = f.variable("x").unwrap().value_reference;
    let mut i = Instance3::new(f, "state", false, false).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let h = 0.01;
    for n in 0..10 {
        i.do_step(n as f64 * h, h).unwrap();
    }
    let s = i.get_fmu_state().unwrap();
    let bytes = i.serialize_fmu_state(&s).unwrap();
    let mut after = Vec::new();
    for n in 10..20 {
        i.do_step(n as f64 * h, h).unwrap();
        let mut v = [0.0];
        i.get_real(&[x], &mut v).unwrap();
        after.push(v[0]);
    }
    for state in [s, i.deserialize_fmu_state(&bytes).unwrap()] {
        i.set_fmu_state(&state).unwrap();
        for (k, n) in (10..20).enumerate() {
            i.do_step(n as f64 * h, h).unwrap();
            let mut v = [0.0];
            i.get_real(&[x], &mut v).unwrap();
            assert_eq!(v[0].to_bits(), after[k].to_bits(), "step {n}");
        }
        i.free_fmu_state(state).unwrap();
    }
}

#[test]
fn a_failing_step_names_the_call_the_status_and_the_fmus_message() {
    let f = load(true);
    let fail_at = f.variable("fail_at").unwrap().value_reference;
    let mut i = AnyInstance::new(f, "failing", false, false).unwrap();
    i.set_real(&[fail_at], &[0.05]).unwrap();
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let h = 0.01;
    let e = (0..10)
        .find_map(|n| i.do_step(n as f64 * h, h).err())
        .expect("fail_at = 0.05 makes a step fail");
    let text = e.to_string();
    assert!(
        text.contains("fmi3DoStep returned fmi3Error for instance \"failing\""),
        "{text}"
    );
    assert!(text.contains("fail_at = 0.05 reached"), "{text}");
}

#[test]
fn one_engine_runs_the_fmi3_fmu_alone_with_the_fmi2_results() {
    let run = |three: bool| {
        let sys = System::single(unpacked(three)).unwrap();
        let cfg = config(0.5, 1.0 / 1024.0, Naming::Plain);
        let o = cosim::run(&sys, &cfg).unwrap();
        assert!(o.error.is_none(), "{:?}", o.error);
        o.recording
    };
    let (a, b) = (run(true), run(false));
    assert_eq!(a.columns, b.columns);
    assert_eq!(a.rows(), 513);
    let bits = |r: &marths_host::Recording| r.data.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn binary_values_go_in_and_come_back_byte_for_byte() {
    let f = load(true);
    let (blob, out) = (f.variable("blob").unwrap(), f.variable("blob_out").unwrap());
    assert_eq!((blob.ty, out.ty), (VarType::Binary, VarType::Binary));
    assert_eq!(blob.start.as_deref(), Some("cafe"));
    let (blob, out) = (blob.value_reference, out.value_reference);
    let mut i = Instance3::new(f, "bytes", false, false).unwrap();
    i.enter_initialization_mode().unwrap();
    let mut got = vec![Vec::with_capacity(16)];
    i.get_binary(&[out], &mut got).unwrap();
    assert_eq!(got[0], [0xca, 0xfe]);
    i.exit_initialization_mode().unwrap();
    let capacity = got[0].capacity();
    for (n, bytes) in [vec![0u8, 1, 2, 255], vec![], vec![7; 16]]
        .iter()
        .enumerate()
    {
        i.set_binary(&[blob], &[bytes.as_slice()]).unwrap();
        i.do_step(n as f64 * 0.01, 0.01).unwrap();
        i.get_binary(&[out], &mut got).unwrap();
        assert_eq!(&got[0], bytes);
    }
    assert_eq!(got[0].capacity(), capacity, "the buffer is reused");
    // more than maxSize is the FMU's to refuse
    let e = i.set_binary(&[blob], &[&[0u8; 17]]).unwrap_err();
    assert!(
        e.to_string().contains("fmi3SetBinary returned fmi3Error"),
        "{e}"
    );
}

/// A system of two oscillators (FMI 3.0, or one of each version) with `connection`.
fn pair(a3: bool, b3: bool, connection: &str) -> Result<System, marths_host::Error> {
    let d = tempfile::tempdir().unwrap();
    let ssd = d.path().join("pair.ssd");
    std::fs::write(
        &ssd,
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="pair"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="pair">
    <ssd:Elements>
      <ssd:Component name="a" source="{}"/>
      <ssd:Component name="b" source="{}"/>
    </ssd:Elements>
    <ssd:Connections>{connection}</ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"#,
            unpacked(a3).display(),
            unpacked(b3).display()
        ),
    )
    .unwrap();
    System::load(marths_host::ssp::read(&ssd)?)
}

#[test]
fn a_binary_link_runs_records_no_bytes_and_a_mismatch_is_refused() {
    let link = r#"<ssd:Connection startElement="a" startConnector="blob_out" endElement="b" endConnector="blob"/>"#;
    let mut sys = pair(true, true, link).unwrap();
    sys.set_text("a.blob=00112233").unwrap();
    let cfg = config(0.1, 0.01, Naming::Prefixed);
    let o = cosim::run(&sys, &cfg).unwrap();
    assert!(o.error.is_none(), "{:?}", o.error);
    assert!(o.recording.columns.iter().any(|c| c == "b.x"));
    assert!(!o.recording.columns.iter().any(|c| c.contains("blob")));
    let wrong = r#"<ssd:Connection startElement="a" startConnector="blob_out" endElement="b" endConnector="u"/>"#;
    let e = pair(true, true, wrong).err().unwrap().to_string();
    assert!(
        e.contains("type mismatch, Binary output to Real input"),
        "{e}"
    );
    // an FMI 2.0 oscillator has no Binary input to connect to
    let e = pair(true, false, link).err().unwrap().to_string();
    assert!(e.contains("no variable \"blob\""), "{e}");
}

#[test]
fn a_mixed_pair_steps_as_the_fmi2_pair() {
    let link =
        r#"<ssd:Connection startElement="a" startConnector="x" endElement="b" endConnector="u"/>"#;
    let run = |a3: bool, b3: bool| {
        let sys = pair(a3, b3, link).unwrap();
        let cfg = config(0.5, 1.0 / 256.0, Naming::Prefixed);
        let o = cosim::run(&sys, &cfg).unwrap();
        assert!(o.error.is_none(), "{:?}", o.error);
        o.recording
    };
    let reference = run(false, false);
    for (a3, b3) in [(true, false), (false, true), (true, true)] {
        let r = run(a3, b3);
        assert_eq!(r.columns, reference.columns);
        let bits =
            |r: &marths_host::Recording| r.data.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&r),
            bits(&reference),
            "a FMI 3.0: {a3}, b FMI 3.0: {b3}"
        );
    }
}
