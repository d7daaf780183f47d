//! Acceptance: the reference structure's El Centro response (scale 0.8, 1/1024 s, the whole
//! 41.18 s record) matches independent solutions of the same discrete system to 1e-8 relative
//! RMS on x27, theta21 and the upper floors:
//! - the bilinear (Tustin) discretisation of the descriptor state-space form, solved here with
//!   a dense LU of the 58-state system (no Newmark formulas), its model built in this file from
//!   the benchmark's data files and the formulas written out below (nothing of the project's
//!   model: not its matrices, damping, load vector nor ground-motion resampling), and the
//!   ground acceleration the model was driven by against the record interpolated here;
//! - the scipy oracle tests/python/oracles/structure_oracle.py (scipy.linalg + signal.dlsim,
//!   numpy.interp resampling), run with the project's venv. Under `CI` a missing venv or scipy
//!   fails the test; elsewhere it says why it does not run.

use crate::common;

use common::*;
use nalgebra::{DMatrix, DVector};
use structure::simulation::{run, Mode, Response, Simulation};

const SCALE: f64 = 0.8;
const TOL: f64 = 1e-8;

fn newmark_history() -> Vec<Response> {
    let (_, r, g) = data();
    let n = elcentro_steps(&g);
    let mut sim = Simulation::new(Mode::Reference, &r, 785e3, g, SCALE, H).unwrap();
    run(&mut sim, H, n).unwrap()
}

/// Rows of numbers of a benchmark CSV file (lines starting with '#' are comments).
fn read_csv(path: &std::path::Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.split(',').map(|f| f.trim().parse().unwrap()).collect())
        .collect()
}

fn matrix(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// The record's acceleration at `t` by linear interpolation between its samples, 0 past its
/// last sample (numpy.interp with right = 0, as the scipy oracle resamples it).
fn interpolate(record: &[Vec<f64>], t: f64) -> f64 {
    let last = record.len() - 1;
    if t > record[last][0] {
        return 0.0;
    }
    let j = record.partition_point(|r| r[0] <= t).clamp(1, last);
    let (t0, a0, t1, a1) = (
        record[j - 1][0],
        record[j - 1][1],
        record[j][0],
        record[j][1],
    );
    a0 + (a1 - a0) * (t - t0) / (t1 - t0)
}

#[test]
fn matches_the_bilinear_descriptor_state_space_solution() {
    let dir = data().0;
    let file = |name: &str| dir.file(name).unwrap();
    let k = matrix(&read_csv(&file("reference_structure/K_matrix.csv")));
    let m = matrix(&read_csv(&file("reference_structure/M_matrix.csv")));
    let record = read_csv(&file("ground_motions/ElCentroAccelNoScaling.csv"));
    let n = k.nrows();
    assert_eq!((n, m.nrows()), (29, 29), "the benchmark's 29-DOF model");
    // Rayleigh damping (docs/MODEL.md "Structure and substructuring"): 5 % at 13.493 and 165.125 rad/s,
    // zeta = a0 / (2 w) + a1 w / 2 at both, C = a0 M + a1 K
    let (w1, w2, zeta) = (13.493f64, 165.125f64, 0.05);
    let a1 = 2.0 * zeta / (w1 + w2);
    let a0 = a1 * w1 * w2;
    let c = &m * a0 + &k * a1;
    // the ground moves the floors' horizontal DOFs 13, 26, 27 (1-based)
    let mut iota = DVector::<f64>::zeros(n);
    for dof in [13, 26, 27] {
        iota[dof - 1] = 1.0;
    }
    // E x' = A x + B a_g, x = [u; v], E = blkdiag(I, M), A = [[0, I], [-K, -C]], B = [0; -M iota s]
    let mut e = DMatrix::<f64>::identity(2 * n, 2 * n);
    e.view_mut((n, n), (n, n)).copy_from(&m);
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&c));
    let mut b = DVector::<f64>::zeros(2 * n);
    b.rows_mut(n, n).copy_from(&(-(&m * &iota) * SCALE));
    let lu = (&e - &a * (H / 2.0)).lu();
    let ad = lu.solve(&(&e + &a * (H / 2.0))).unwrap();
    let b0 = lu.solve(&(&b * (H / 2.0))).unwrap();
    let mut x = DVector::<f64>::zeros(2 * n);
    // the outputs' 1-based DOFs; rotations counterclockwise (-U of SAP2000)
    let pick = |x: &DVector<f64>| -> [f64; 7] {
        [
            x[27 - 1],
            -x[21 - 1],
            -x[29 - 1],
            x[26 - 1],
            -x[22 - 1],
            x[13 - 1],
            -x[3 - 1],
        ]
    };
    let steps = (record[record.len() - 1][0] / H).round() as usize;
    let mut want = vec![pick(&x)];
    let mut ag_prev = interpolate(&record, 0.0);
    // the ground acceleration the model is driven by, scaled, sample by sample
    let mut want_ag = vec![SCALE * ag_prev];
    let mut next = DVector::<f64>::zeros(2 * n);
    for step in 1..=steps {
        let ag = interpolate(&record, step as f64 * H);
        next.gemv(1.0, &ad, &x, 0.0);
        next.axpy(ag_prev + ag, &b0, 1.0);
        std::mem::swap(&mut x, &mut next);
        want.push(pick(&x));
        want_ag.push(SCALE * ag);
        ag_prev = ag;
    }
    let got = newmark_history();
    assert_eq!(got.len(), want.len(), "the whole record, sample by sample");
    for (i, name) in CHECKED.iter().enumerate() {
        let w: Vec<f64> = want.iter().map(|p| p[i]).collect();
        let e = relative_rms(&series(&got, name), &w);
        println!("{name}: relative RMS vs bilinear descriptor state space = {e:.3e}");
        assert!(e < TOL, "{name}: {e:e}");
    }
    let e = relative_rms(&series(&got, "ag"), &want_ag);
    println!("ag: relative RMS vs the record interpolated here = {e:.3e}");
    assert!(e < TOL, "ag: {e:e}");
}

/// The project's venv Python with scipy, or why there is none.
fn venv_python() -> Result<std::path::PathBuf, String> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let p = root.join(".venv/bin/python3");
    if !p.is_file() {
        return Err(format!("no {} (run scripts/setup)", p.display()));
    }
    let probe = std::process::Command::new(&p)
        .args(["-c", "import numpy, scipy.linalg, scipy.signal"])
        .output()
        .map_err(|e| format!("{} does not run: {e} (run scripts/setup)", p.display()))?;
    if !probe.status.success() {
        return Err(format!(
            "{} has no numpy/scipy: {} (run scripts/setup)",
            p.display(),
            String::from_utf8_lossy(&probe.stderr).trim()
        ));
    }
    Ok(p)
}

#[test]
fn matches_the_scipy_oracle() {
    let py = match venv_python() {
        Ok(p) => p,
        Err(why) => {
            // CI runs scripts/setup, which creates the venv: there a missing one is a failure
            assert!(
                std::env::var_os("CI").is_none(),
                "matches_the_scipy_oracle under CI: {why}"
            );
            eprintln!("SKIPPED matches_the_scipy_oracle: {why}");
            return;
        }
    };
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/python/oracles/structure_oracle.py");
    let out = std::env::temp_dir().join(format!(
        "marths-structure-oracle-{}.csv",
        std::process::id()
    ));
    let status = std::process::Command::new(py)
        .arg(&script)
        .args([
            "--record",
            "elcentro",
            "--scale",
            &SCALE.to_string(),
            "--out",
        ])
        .arg(&out)
        .status()
        .expect("run the scipy oracle");
    assert!(status.success(), "oracle failed: {status}");
    let text = std::fs::read_to_string(&out).unwrap();
    std::fs::remove_file(&out).ok();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    let got = newmark_history();
    assert_eq!(rows.len(), got.len(), "same number of samples");
    for name in CHECKED.iter().chain(["ag"].iter()) {
        let c = header.iter().position(|h| h == name).unwrap();
        let w: Vec<f64> = rows.iter().map(|r| r[c]).collect();
        let e = relative_rms(&series(&got, name), &w);
        println!("{name}: relative RMS vs scipy oracle = {e:.3e}");
        assert!(e < TOL, "{name}: {e:e}");
    }
    // times agree sample by sample (t = k h)
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k as f64 * H);
    }
}
