//! Closed-loop acceptance of the controller (issue "Controller FMU"), in process: numerical
//! substructure -> controller -> state-space plant with sensor noise and the feedback force
//! model, as tests/support/closed_loop.rs describes; J1..J3 as docs/MODEL.md "Evaluation
//! indices" defines them on the actuator targets and the measured (noisy) strokes.
//!
//! - El Centro x 0.8, mode improved: J2 <= 2 % on both actuators and |J1| <= 1 ms on the nominal
//!   plant; J2 <= 3 % as the mean of the uncertain trials 1..3 (seed 1);
//! - both modes stay bounded with |V| <= 3.8 V on El Centro, Kobe and Morgan Hill (x 0.8) and on
//!   the uncertain trials.
//!
//! The figures are printed (`cargo test -p controller --test closed_loop -- --nocapture`);
//! `cargo run --release -p controller --example closed_loop` prints them for any record.

#[path = "support/closed_loop.rs"]
mod closed_loop;

use closed_loop::{config, indices, run};
use controller::tracking::Mode;
use controller::voltage::VOLTAGE_LIMIT;

const SEED: u64 = 1;
const TRIALS: u32 = 3;

fn check_realisable(what: &str, r: &closed_loop::Run) {
    assert!(
        r.v_peak
            .iter()
            .all(|v| v.is_finite() && *v <= VOLTAGE_LIMIT),
        "{what}: peak |V| {:?} exceeds {VOLTAGE_LIMIT} V",
        r.v_peak
    );
}

#[test]
fn improved_mode_meets_the_tracking_acceptance_on_el_centro() {
    for (name, mode) in [("seed-pi", Mode::SeedPi), ("improved", Mode::Improved)] {
        let mut mean = [0.0; 2];
        for trial in 0..=TRIALS {
            let r = run("elcentro", 0.8, &config(mode), trial, SEED, None).unwrap();
            let j = indices(&r.target, &r.meas);
            println!(
                "El Centro x0.8 {name:8} trial {trial}: J1 {:.2} / {:.2} ms, J2 {:.2} / {:.2} %, \
                 J3 {:.2} / {:.2} %, peak |V| {:.2} / {:.2} V",
                j.j1[0], j.j1[1], j.j2[0], j.j2[1], j.j3[0], j.j3[1], r.v_peak[0], r.v_peak[1]
            );
            check_realisable(&format!("{name} trial {trial}"), &r);
            if mode == Mode::Improved && trial == 0 {
                assert!(
                    j.j2.iter().all(|v| *v <= 2.0),
                    "improved, nominal: J2 {:?} %",
                    j.j2
                );
                assert!(
                    j.j1.iter().all(|v| v.abs() <= 1.0),
                    "improved, nominal: J1 {:?} ms",
                    j.j1
                );
            }
            if trial > 0 {
                for (m, j2) in mean.iter_mut().zip(j.j2) {
                    *m += j2 / TRIALS as f64;
                }
            }
        }
        println!(
            "El Centro x0.8 {name:8} mean J2 of the uncertain trials: {:.2} / {:.2} %",
            mean[0], mean[1]
        );
        if mode == Mode::Improved {
            assert!(
                mean.iter().all(|v| *v <= 3.0),
                "improved, uncertain trials: mean J2 {mean:?} %"
            );
        } else {
            // the seed's PI is stable but tracks poorly, as the seed study published: 42.6 /
            // 32.3 % (master/src/seed_study.rs, on its virtual plant with camera feedback); on
            // the identified state-space plant with actuator feedback it lands within a
            // quarter of those figures
            let seed = [42.6, 32.3];
            assert!(
                mean.iter()
                    .zip(seed)
                    .all(|(m, s)| (m / s - 1.0).abs() < 0.25),
                "seed-pi: mean J2 {mean:?} %, the seed study's {seed:?} %"
            );
        }
    }
}

#[test]
fn both_modes_stay_stable_and_realisable_on_kobe_and_morgan_hill() {
    for record in ["kobe", "morgan"] {
        for (name, mode) in [("seed-pi", Mode::SeedPi), ("improved", Mode::Improved)] {
            for trial in 0..=TRIALS {
                let r = run(record, 0.8, &config(mode), trial, SEED, None).unwrap();
                let j = indices(&r.target, &r.meas);
                println!(
                    "{record} x0.8 {name:8} trial {trial}: J1 {:.2} / {:.2} ms, J2 {:.2} / {:.2} %, \
                     peak |V| {:.2} / {:.2} V",
                    j.j1[0], j.j1[1], j.j2[0], j.j2[1], r.v_peak[0], r.v_peak[1]
                );
                check_realisable(&format!("{record} {name} trial {trial}"), &r);
                if mode == Mode::Improved {
                    // the El Centro acceptance holds on the other records too: J2 <= 3 % with
                    // no delay to speak of (under one sample)
                    assert!(
                        j.j2.iter().all(|v| *v <= 3.0) && j.j1.iter().all(|v| v.abs() < 1.0),
                        "{record} {name} trial {trial}: J1 {:?} ms, J2 {:?} %",
                        j.j1,
                        j.j2
                    );
                } else {
                    // stable but poor, as on El Centro, with at most the seed study's delay
                    // (J1 up to 19.5 ms)
                    assert!(
                        j.j2.iter().all(|v| *v > 10.0 && *v < 100.0)
                            && j.j1.iter().all(|v| v.abs() <= 19.5),
                        "{record} {name} trial {trial}: J1 {:?} ms, J2 {:?} %",
                        j.j1,
                        j.j2
                    );
                }
            }
        }
    }
}
