//! Closed-loop figures of both controller modes in process (structure -> controller ->
//! state-space plant), J1..J3 as docs/MODEL.md "Evaluation indices" defines them, for one record:
//!
//! `cargo run --release -p controller --example closed_loop -- [RECORD] [SCALE] [TRIALS] [SEED]
//! [NAME=VALUE ...]` (defaults: elcentro 0.8 3 1; NAME one of q, rho_ff, rho_fb, q_int, kp1, ki1,
//! kp2, ki2, u_max). Prints one row per mode and trial, and the mean of the uncertain trials.

#[path = "../tests/support/closed_loop.rs"]
mod closed_loop;

use controller::tracking::{Config, Mode};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let record = args.first().map(String::as_str).unwrap_or("elcentro");
    let scale: f64 = args
        .get(1)
        .map_or(Ok(0.8), |s| s.parse())
        .map_err(|e| format!("scale: {e}"))?;
    let trials: u32 = args
        .get(2)
        .map_or(Ok(3), |s| s.parse())
        .map_err(|e| format!("trials: {e}"))?;
    let seed: u64 = args
        .get(3)
        .map_or(Ok(1), |s| s.parse())
        .map_err(|e| format!("seed: {e}"))?;
    let mut base = closed_loop::config(Mode::SeedPi);
    for kv in args.iter().skip(4) {
        let (k, v) = kv
            .split_once('=')
            .ok_or(format!("{kv}: expected NAME=VALUE"))?;
        let v: f64 = v.parse().map_err(|e| format!("{kv}: {e}"))?;
        match k {
            "q" => base.q = v,
            "rho_ff" => base.improved.rho_ff = v,
            "rho_fb" => base.improved.rho_fb = v,
            "q_int" => base.improved.q_int = v,
            "kp1" => base.kp[0] = v,
            "ki1" => base.ki[0] = v,
            "kp2" => base.kp[1] = v,
            "ki2" => base.ki[1] = v,
            "u_max" => base.u_max = v,
            _ => return Err(format!("{k}: unknown setting")),
        }
    }
    println!("record {record} x {scale}, seed {seed}; J1 [ms], J2 [%], J3 [%], peak |V| [V] for actuators 1 / 2");
    for (name, mode) in [("seed-pi", Mode::SeedPi), ("improved", Mode::Improved)] {
        let mut mean = [0.0; 2];
        for trial in 0..=trials {
            let r = closed_loop::run(
                record,
                scale,
                &Config {
                    mode,
                    ..base.clone()
                },
                trial,
                seed,
                None,
            )?;
            let j = closed_loop::indices(&r.target, &r.meas);
            let true_j2 = closed_loop::indices(&r.target, &r.truth).j2;
            let floor = closed_loop::normalised_std(&r.noise, &r.target);
            println!(
                "{name:9} trial {trial}: J1 {:6.2} {:6.2}  J2 {:6.2} {:6.2}  J3 {:6.2} {:6.2}  |V| {:.2} {:.2}  \
                 (J2 of the true strokes {:.2} {:.2}; sensor noise alone {:.2} {:.2})",
                j.j1[0], j.j1[1], j.j2[0], j.j2[1], j.j3[0], j.j3[1], r.v_peak[0], r.v_peak[1],
                true_j2[0], true_j2[1], floor[0], floor[1]
            );
            if trial > 0 {
                for (m, j2) in mean.iter_mut().zip(j.j2) {
                    *m += j2 / trials as f64;
                }
            }
        }
        if trials > 0 {
            println!(
                "{name:9} mean J2 of the {trials} uncertain trials: {:.2} {:.2}",
                mean[0], mean[1]
            );
        }
    }
    Ok(())
}
