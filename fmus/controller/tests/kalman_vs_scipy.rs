//! The Kalman gain and covariance solved in Rust ([`controller::dare`] by doubling) against
//! `scipy.linalg.solve_discrete_are` on the same matrices (the balanced nominal plant, Q = q I,
//! R = sigma^2 I): agreement to 1e-9 relative.
//!
//! Python: `$MARTHS_PYTHON`, else the checkout's `.venv/bin/python` (scripts/setup makes it).

use std::path::PathBuf;
use std::process::Command;

use controller::balance::balance;
use controller::kalman::{benchmark_sensor_std, design};
use marths_core::data::BenchmarkDir;
use marths_core::identified_plant::IdentifiedPlant;
use nalgebra::DMatrix;

fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("MARTHS_PYTHON") {
        return PathBuf::from(p);
    }
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    assert!(
        p.exists(),
        "no Python at {} (run scripts/setup, or set MARTHS_PYTHON)",
        p.display()
    );
    p
}

fn json(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| {
            format!(
                "[{}]",
                (0..m.ncols())
                    .map(|j| format!("{:?}", m[(i, j)]))
                    .collect::<Vec<_>>()
                    .join(",")
            )
        })
        .collect();
    format!("[{}]", rows.join(","))
}

fn parse(v: &serde_json::Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    let n = rows.len();
    let m = rows[0].as_array().unwrap().len();
    DMatrix::from_fn(n, m, |i, j| rows[i][j].as_f64().unwrap())
}

const SCRIPT: &str = r#"
import json, sys
import numpy as np
from scipy.linalg import solve_discrete_are
d = json.load(sys.stdin)
A, C, Q, R = (np.array(d[k]) for k in "ACQR")
P = solve_discrete_are(A.T, C.T, Q, R)
L = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
json.dump({"P": P.tolist(), "L": L.tolist()}, sys.stdout)
"#;

#[test]
fn kalman_gain_matches_scipy_solve_discrete_are() {
    let plant = IdentifiedPlant::load(&BenchmarkDir::locate(None).unwrap()).unwrap();
    let model = balance(&plant.discrete().unwrap()).unwrap().sys;
    let s = benchmark_sensor_std();
    for q in [1e-4, 1e-2, 1.0] {
        let d = design(&model, q, &[s, s]).unwrap();
        let input = format!(
            r#"{{"A": {}, "C": {}, "Q": {}, "R": {}}}"#,
            json(&model.a),
            json(&model.c),
            json(&d.q),
            json(&d.r)
        );
        let mut child = Command::new(python())
            .args(["-c", SCRIPT])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .expect("start python");
        use std::io::Write;
        child
            .stdin
            .take()
            .unwrap()
            .write_all(input.as_bytes())
            .unwrap();
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "python failed (is scipy installed in the venv?)"
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let (p, l) = (parse(&v["P"]), parse(&v["L"]));
        let ep = (&d.p - &p).norm() / p.norm();
        let el = (&d.l - &l).norm() / l.norm();
        println!("q = {q:e}: |P - P_scipy|/|P| = {ep:.2e}, |L - L_scipy|/|L| = {el:.2e}, DARE residual {:.1e}", d.residual);
        assert!(
            ep < 1e-9 && el < 1e-9,
            "q = {q}: P error {ep:e}, L error {el:e}"
        );
    }
}
