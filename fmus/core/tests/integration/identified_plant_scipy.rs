//! The discrete identified plant against an independent oracle: scipy's `zpk2ss` ->
//! `cont2discrete(zoh)` of each entry (tests/scipy_lti.py), step response and frequency response
//! to 1e-9, for the nominal plant and an uncertain trial.
//!
//! Needs the project's Python venv (scripts/setup) or `MARTHS_PYTHON` naming a Python with
//! numpy and scipy.

use crate::common;

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use marths_core::data::BenchmarkDir;
use marths_core::identified_plant::{IdentifiedPlant, SAMPLE_TIME};
use marths_core::lti::DiscreteSimulator;
use serde_json::{json, Value};

const NAMES: [[&str; 2]; 2] = [["H11", "H12"], ["H21", "H22"]];

fn scipy(plant: &IdentifiedPlant, n: usize, w: &[f64]) -> Value {
    let mut entries = serde_json::Map::new();
    for (row, names) in plant.h.iter().zip(NAMES) {
        for (h, name) in row.iter().zip(names) {
            let pairs = |v: &[marths_core::lti::C64]| {
                v.iter().map(|c| vec![c.re, c.im]).collect::<Vec<_>>()
            };
            entries.insert(
                name.into(),
                json!({"zeros": pairs(&h.zeros), "poles": pairs(&h.poles), "gain": h.gain}),
            );
        }
    }
    let req = json!({"ts": SAMPLE_TIME, "n": n, "w": w, "entries": entries});
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/scipy_lti.py");
    let mut child = Command::new(common::python())
        .arg(&script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("start the scipy oracle");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(req.to_string().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "scipy oracle failed");
    serde_json::from_slice(&out.stdout).expect("oracle JSON")
}

fn compare(plant: &IdentifiedPlant, label: &str) {
    let n = 2048; // 2 s: past the slowest pole's settling (1/16.65 s time constant)
    let w: Vec<f64> = (0..40)
        .map(|k| 2.0 * std::f64::consts::PI * 0.1 * 1.25f64.powi(k))
        .collect();
    let oracle = scipy(plant, n, &w);
    let sys = plant.discrete().unwrap();
    for j in 0..2 {
        let mut sim = DiscreteSimulator::new(sys.clone());
        let mut u = [0.0; 2];
        u[j] = 1.0;
        let y: Vec<[f64; 2]> = (0..n)
            .map(|_| {
                let y = sim.step(&u);
                [y[0], y[1]]
            })
            .collect();
        for i in 0..2 {
            let o = &oracle[NAMES[i][j]];
            let step: Vec<f64> = o["step"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            let peak = step.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err = (0..n)
                .map(|k| (y[k][i] - step[k]).abs())
                .fold(0.0, f64::max);
            println!(
                "{label} {} step: max |rust - scipy| = {err:.3e} (peak {peak:.4})",
                NAMES[i][j]
            );
            assert!(
                err <= 1e-9 * peak,
                "{label} {}: step differs by {err:e}",
                NAMES[i][j]
            );
            let (re, im) = (
                o["freq_re"].as_array().unwrap(),
                o["freq_im"].as_array().unwrap(),
            );
            let mut ferr = 0.0f64;
            for (k, &wk) in w.iter().enumerate() {
                let g = sys.freq_response(wk).unwrap()[(i, j)];
                let s =
                    marths_core::lti::C64::new(re[k].as_f64().unwrap(), im[k].as_f64().unwrap());
                ferr = ferr.max((g - s).norm() / s.norm());
            }
            println!(
                "{label} {} frequency response: max relative error {ferr:.3e}",
                NAMES[i][j]
            );
            assert!(
                ferr <= 1e-9,
                "{label} {}: frequency response differs by {ferr:e}",
                NAMES[i][j]
            );
        }
    }
}

#[test]
fn nominal_and_uncertain_plant_match_scipy() {
    let nominal = IdentifiedPlant::load(&BenchmarkDir::locate(None).unwrap()).unwrap();
    compare(&nominal, "nominal");
    compare(&nominal.trial(2024, 1), "trial 1");
}
