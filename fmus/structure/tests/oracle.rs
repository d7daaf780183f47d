//! Acceptance: the reference structure's El Centro response (scale 0.8, 1/1024 s, the whole
//! 41.18 s record) matches independent solutions of the same discrete system to 1e-8 relative
//! RMS on x27, theta21 and the upper floors:
//! - the bilinear (Tustin) discretisation of the descriptor state-space form, solved here with
//!   a dense LU of the 58-state system (no Newmark formulas);
//! - the scipy oracle tests/python/oracles/structure_oracle.py (scipy.linalg + signal.dlsim,
//!   numpy.interp resampling), run with the project's venv.

mod common;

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

#[test]
fn matches_the_bilinear_descriptor_state_space_solution() {
    let (_, r, g) = data();
    let n = r.k.nrows();
    let steps = elcentro_steps(&g);
    // E x' = A x + B a_g, x = [u; v]
    let mut e = DMatrix::<f64>::identity(2 * n, 2 * n);
    e.view_mut((n, n), (n, n)).copy_from(&r.m);
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&r.k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&r.c));
    let mut b = DVector::<f64>::zeros(2 * n);
    b.rows_mut(n, n).copy_from(&(-(&r.m * &r.iota) * SCALE));
    let lu = (&e - &a * (H / 2.0)).lu();
    let ad = lu.solve(&(&e + &a * (H / 2.0))).unwrap();
    let b0 = lu.solve(&(&b * (H / 2.0))).unwrap();
    let mut x = DVector::<f64>::zeros(2 * n);
    let d = r.dofs;
    let pick = |x: &DVector<f64>| -> [f64; 7] {
        [
            x[d.x1 - 1],
            -x[d.theta_interface - 1],
            -x[d.theta_other - 1],
            x[d.x2 - 1],
            -x[d.theta12 - 1],
            x[d.x3 - 1],
            -x[d.theta16 - 1],
        ]
    };
    let mut want = vec![pick(&x)];
    let mut ag_prev = g.at(0.0);
    let mut next = DVector::<f64>::zeros(2 * n);
    for k in 1..=steps {
        let ag = g.at(k as f64 * H);
        next.gemv(1.0, &ad, &x, 0.0);
        next.axpy(ag_prev + ag, &b0, 1.0);
        std::mem::swap(&mut x, &mut next);
        want.push(pick(&x));
        ag_prev = ag;
    }
    let got = newmark_history();
    for (i, name) in CHECKED.iter().enumerate() {
        let w: Vec<f64> = want.iter().map(|p| p[i]).collect();
        let e = relative_rms(&series(&got, name), &w);
        println!("{name}: relative RMS vs bilinear descriptor state space = {e:.3e}");
        assert!(e < TOL, "{name}: {e:e}");
    }
}

fn venv_python() -> Option<std::path::PathBuf> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let p = root.join(".venv/bin/python3");
    p.is_file().then_some(p)
}

#[test]
fn matches_the_scipy_oracle() {
    let Some(py) = venv_python() else {
        // CI runs scripts/setup, which creates the venv; there a missing venv is a failure
        assert!(
            std::env::var_os("CI").is_none(),
            "no .venv/bin/python3 in CI: run scripts/setup"
        );
        eprintln!("SKIPPED matches_the_scipy_oracle: no .venv/bin/python3 (run scripts/setup)");
        return;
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
