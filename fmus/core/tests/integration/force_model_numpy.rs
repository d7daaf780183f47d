//! The 5-DOF feedback force model against an independent assembly (tests/frame_oracle.py:
//! global-coordinate frame elements with a penalty on axial strain, numpy/scipy eigen-analysis):
//! stiffness, masses, frequencies and static lateral stiffness.
//!
//! Needs the project's Python venv (scripts/setup) or `MARTHS_PYTHON`.

use crate::common;

use std::path::PathBuf;
use std::process::Command;

use marths_core::force_model::FrameModel;
use serde_json::Value;

#[test]
fn frame_model_matches_an_independent_assembly() {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/frame_oracle.py");
    let out = Command::new(common::python())
        .arg(script)
        .output()
        .expect("start the oracle");
    assert!(
        out.status.success(),
        "oracle failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let o: Value = serde_json::from_slice(&out.stdout).unwrap();
    let m = FrameModel::benchmark();
    let scale = m.k.amax();
    for i in 0..5 {
        for j in 0..5 {
            let want = o["K"][i][j].as_f64().unwrap();
            // the oracle's axial penalty (1e6) leaves relative errors of order 1e-6
            assert!(
                (m.k[(i, j)] - want).abs() < 1e-5 * scale,
                "K[{i}][{j}] {} vs {want}",
                m.k[(i, j)]
            );
        }
        let want = o["M"][i].as_f64().unwrap();
        assert!((m.m[(i, i)] / want - 1.0).abs() < 1e-12, "M[{i}]");
    }
    let f = m.frequencies_hz();
    for (i, fi) in f.iter().enumerate() {
        let want = o["freq_hz"][i].as_f64().unwrap();
        assert!(
            (fi / want - 1.0).abs() < 1e-5,
            "mode {i}: {fi} vs {want} Hz"
        );
    }
    let k = o["lateral_stiffness"].as_f64().unwrap();
    assert!((m.lateral_stiffness() / k - 1.0).abs() < 1e-5);
    println!(
        "5-DOF feedback model: frequencies {f:.3?} Hz, static lateral stiffness {:.6e} N/m",
        m.lateral_stiffness()
    );
}
