//! The FMI 3.0 side of the layer on the oscillator: its generated description read back with
//! the FMI 3.0 reader, and the Co-Simulation life cycle through the layer's generic C
//! functions (the core functions the cdylib's fmi3* symbols call, with the fmi3 names), with
//! a logger that records.

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::Mutex;

use marths_fmi::fmi3::c_types::*;
use marths_fmi::fmi3::export as fmi3;
use marths_fmi::state_machine::Call;
use marths_fmi::{life_cycle, stepping, values, Described, Model};
use model_description::fmi3::{Causality, ModelDescription};
use model_description::{Value, VarType, Variability};
use oscillator::{vr, Oscillator};

#[test]
fn the_fmi3_description_reads_back_with_every_variable_and_time() {
    let spec = Oscillator::spec();
    let d = marths_fmi::describe::fmi3::model_description(&spec).unwrap();
    let xml = d.to_xml().unwrap();
    let back = ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(back, d, "read back differs");
    assert_eq!(back.fmi_version, "3.0");
    let infos: Vec<_> = back.variables().collect();
    assert_eq!(infos.len(), spec.variables.len() + 1, "the table and time");
    for v in &spec.variables {
        let i = infos.iter().find(|i| i.name == v.name).expect(&v.name);
        assert_eq!(
            (
                i.value_reference,
                i.var_type,
                i.causality.fmi2(),
                i.variability
            ),
            (v.vr, Some(v.ty), v.causality, v.variability),
            "{}",
            v.name
        );
    }
    let time = back.variable("time").unwrap().info();
    assert_eq!(
        (time.causality, time.variability, time.value_reference),
        (
            Causality::Independent,
            Variability::Continuous,
            spec.variables.len() as u32
        )
    );
    assert_eq!(time.start, None);
    // element names and start values as FMI 3.0 writes them
    assert!(xml.contains("<Float64 name=\"omega\""), "{xml}");
    assert!(xml.contains("<Int32 name=\"steps\""), "{xml}");
    assert!(xml.contains("<Binary name=\"blob\""), "{xml}");
    assert_eq!(
        back.variable("blob").unwrap().start_value(),
        Some(Ok(Value::Binary(vec![0xca, 0xfe])))
    );
    assert_eq!(
        back.variable("label").unwrap().start_value(),
        Some(Ok(Value::String("osc".into())))
    );
    assert_eq!(
        back.variable("omega").unwrap().start_value(),
        Some(Ok(Value::Real(2.0 * std::f64::consts::PI)))
    );
    let blob = back.variable("blob").unwrap().attributes();
    assert_eq!(blob.max_size, Some(16));
    // every output once in ModelStructure, by value reference, without feedthrough
    let outputs: Vec<u32> = back
        .model_structure
        .outputs
        .iter()
        .map(|u| u.value_reference)
        .collect();
    let want: Vec<u32> = spec
        .variables
        .iter()
        .filter(|v| v.causality == marths_fmi::Causality::Output)
        .map(|v| v.vr)
        .collect();
    assert_eq!(outputs, want);
    assert!(back
        .model_structure
        .outputs
        .iter()
        .all(|u| u.dependency_refs() == Some(vec![])));
    // the initial unknowns depend on the parameters, by value reference
    let x = back
        .model_structure
        .initial_unknowns
        .iter()
        .find(|u| u.value_reference == vr::X.vr())
        .unwrap();
    assert!(x.dependency_refs().unwrap().contains(&vr::OMEGA.vr()));
    // the token follows the content and is not the FMI 2.0 GUID
    let mut again = back.clone();
    model_description::fmi3::content_token(&mut again).unwrap();
    assert_eq!(again.instantiation_token, d.instantiation_token);
    let d2 = marths_fmi::describe::model_description(&spec).unwrap();
    assert_ne!(d2.guid, d.instantiation_token);
    // the FMI 2.0 description leaves the Binary variables out
    assert!(d2.variable("blob").is_none() && d2.variable("blob_out").is_none());
    assert_eq!(VarType::of(d2.variable("x").unwrap()), VarType::Real);
}

static LOG: Mutex<Vec<(Fmi3Status, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn record(_: *mut c_void, status: Fmi3Status, _: Fmi3String, m: Fmi3String) {
    // SAFETY: the layer passes a NUL-terminated message
    let text = unsafe { CStr::from_ptr(m) }.to_string_lossy().into_owned();
    LOG.lock().unwrap().push((status, text));
}

fn last_log() -> String {
    LOG.lock()
        .unwrap()
        .last()
        .map(|m| m.1.clone())
        .unwrap_or_default()
}

/// A fresh instance through fmi3InstantiateCoSimulation's generic function.
fn instantiate(token: &str, event_mode_used: bool) -> Fmi3Instance {
    let d = Described::new(Oscillator::spec()).map(std::sync::Arc::new);
    let name = CString::new("osc3").unwrap();
    let token = CString::new(token).unwrap();
    unsafe {
        fmi3::instantiate_co_simulation::<Oscillator>(
            d,
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            true,
            event_mode_used,
            0,
            std::ptr::null_mut(),
            Some(record),
        )
    }
}

fn step(c: Fmi3Instance, t: f64, h: f64) -> (Fmi3Status, [bool; 3], f64) {
    let (mut e, mut term, mut early, mut last) = (true, true, true, f64::NAN);
    let s = unsafe {
        stepping::do_step_reporting::<Oscillator>(
            c,
            t,
            h,
            &mut e,
            &mut term,
            &mut early,
            &mut last,
            "fmi3DoStep",
        )
    };
    (s, [e, term, early], last)
}

fn set_real(c: Fmi3Instance, vr: u32, x: f64) -> Fmi3Status {
    unsafe { values::set::<Oscillator, f64>(c, &vr, 1, &x, 1, "fmi3SetFloat64") }
}

fn get_real(c: Fmi3Instance, vr: u32) -> (Fmi3Status, f64) {
    let mut x = f64::NAN;
    let s = unsafe { values::get::<Oscillator, f64>(c, &vr, 1, &mut x, 1, "fmi3GetFloat64") };
    (s, x)
}

#[test]
fn the_fmi3_life_cycle_follows_the_co_simulation_state_machine() {
    let token = Described::new(Oscillator::spec()).unwrap().token;
    // a wrong token and eventModeUsed are refused with their reason
    assert!(instantiate("{not-the-token}", false).is_null());
    assert!(last_log().contains("instantiationToken"), "{}", last_log());
    assert!(instantiate(&token, true).is_null());
    assert!(last_log().contains("hasEventMode"), "{}", last_log());

    let c = instantiate(&token, false);
    assert!(!c.is_null());
    // Instantiated: no step, no get; set a fault for later
    assert_eq!(step(c, 0.0, 0.01).0, FMI3_ERROR);
    assert!(
        last_log().contains("not allowed in state Instantiated"),
        "{}",
        last_log()
    );
    assert_eq!(get_real(c, vr::X.vr()).0, FMI3_ERROR);
    assert_eq!(set_real(c, vr::DISCARD_AT.vr(), 0.02), FMI3_OK);
    unsafe {
        assert_eq!(
            life_cycle::enter_initialization_at::<Oscillator>(
                c,
                0.0,
                Some(0.1),
                "fmi3EnterInitializationMode"
            ),
            FMI3_OK
        );
        // Initialization Mode: outputs are computed on demand
        assert_eq!(get_real(c, vr::X.vr()), (FMI3_OK, 1.0));
        assert_eq!(
            life_cycle::transition::<Oscillator>(c, Call::Terminate, "fmi3Terminate"),
            FMI3_ERROR
        );
        assert_eq!(
            life_cycle::transition::<Oscillator>(
                c,
                Call::ExitInitializationMode,
                "fmi3ExitInitializationMode"
            ),
            FMI3_OK
        );
    }
    // Step Mode: fixed parameters are refused, inputs accepted; the four outputs are written
    assert_eq!(set_real(c, vr::OMEGA.vr(), 3.0), FMI3_ERROR);
    assert!(last_log().contains("in state Step Mode"), "{}", last_log());
    assert_eq!(set_real(c, vr::U.vr(), 0.0), FMI3_OK);
    let time_vr = Oscillator::spec().variables.len() as u32;
    assert_eq!(set_real(c, time_vr, 1.0), FMI3_ERROR);
    assert!(
        last_log().contains("independent variable time"),
        "{}",
        last_log()
    );
    assert_eq!(step(c, 0.0, 0.01), (FMI3_OK, [false; 3], 0.01));
    assert_eq!(get_real(c, time_vr), (FMI3_OK, 0.01));
    assert_eq!(step(c, 0.01, 0.01), (FMI3_OK, [false; 3], 0.02));
    // a discarded step leaves the FMU as before the call: Step Mode at t
    let x = get_real(c, vr::X.vr()).1;
    assert_eq!(step(c, 0.02, 0.01), (FMI3_DISCARD, [false; 3], 0.02));
    assert_eq!(get_real(c, vr::X.vr()).1, x);
    unsafe {
        // Binary: sizes and pointers in, a copy out; maxSize binds
        let bytes = [1u8, 2, 3];
        let (vrb, size, ptr) = (vr::BLOB.vr(), bytes.len(), bytes.as_ptr());
        assert_eq!(
            values::set_binary::<Oscillator>(c, &vrb, 1, &size, &ptr, 1, "fmi3SetBinary"),
            FMI3_OK
        );
        let long = [0u8; 17];
        let (size, ptr) = (long.len(), long.as_ptr());
        assert_eq!(
            values::set_binary::<Oscillator>(c, &vrb, 1, &size, &ptr, 1, "fmi3SetBinary"),
            FMI3_ERROR
        );
        assert!(last_log().contains("maxSize of 16"), "{}", last_log());
        let (mut n, mut p) = (0usize, std::ptr::null::<u8>());
        assert_eq!(
            values::get_binary::<Oscillator>(c, &vrb, 1, &mut n, &mut p, 1, "fmi3GetBinary"),
            FMI3_OK
        );
        assert_eq!(std::slice::from_raw_parts(p, n), &bytes);
        // the other types: nothing to do for no references, an error naming the type else
        let r = vr::STEPS.vr();
        assert_eq!(
            values::absent_type::<Oscillator>(c, &r, 0, "fmi3GetInt8", "Int8"),
            FMI3_OK
        );
        assert_eq!(
            values::absent_type::<Oscillator>(c, &r, 1, "fmi3GetInt8", "Int8"),
            FMI3_ERROR
        );
        assert!(last_log().contains("no Int8 variables") && last_log().contains("Int32"));
        // Terminated, then Reset to Instantiated
        assert_eq!(
            life_cycle::transition::<Oscillator>(c, Call::Terminate, "fmi3Terminate"),
            FMI3_OK
        );
        assert_eq!(step(c, 0.02, 0.01).0, FMI3_ERROR);
        assert!(
            last_log().contains("not allowed in state Terminated"),
            "{}",
            last_log()
        );
        assert_eq!(
            get_real(c, vr::X.vr()).0,
            FMI3_OK,
            "Get is allowed in Terminated"
        );
        assert_eq!(
            life_cycle::transition::<Oscillator>(c, Call::Reset, "fmi3Reset"),
            FMI3_OK
        );
        assert_eq!(
            life_cycle::enter_initialization_at::<Oscillator>(
                c,
                0.0,
                Some(0.015),
                "fmi3EnterInitializationMode"
            ),
            FMI3_OK
        );
        assert_eq!(
            life_cycle::transition::<Oscillator>(
                c,
                Call::ExitInitializationMode,
                "fmi3ExitInitializationMode"
            ),
            FMI3_OK
        );
        assert_eq!(step(c, 0.0, 0.01).0, FMI3_OK);
        assert_eq!(step(c, 0.01, 0.01).0, FMI3_ERROR);
        assert!(last_log().contains("passes stopTime"), "{}", last_log());
        // an FMI 3.0 instance is not driven by the FMI 2.0 functions
        assert_eq!(
            life_cycle::transition::<Oscillator>(c, Call::Terminate, "fmi2Terminate"),
            FMI3_ERROR
        );
        assert!(
            last_log().contains("drive it with the FMI 3.0 functions"),
            "{}",
            last_log()
        );
        life_cycle::free_instance::<Oscillator>(c, "fmi3FreeInstance");
        // freed: refused, not followed
        assert_eq!(step(c, 0.01, 0.01).0, FMI3_ERROR);
    }
    let _: *const c_char = fmi3::get_version();
}
