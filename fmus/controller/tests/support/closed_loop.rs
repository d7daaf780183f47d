//! The v-maRTHS loop in process, as the master runs it (Gauss-Seidel, h = 1/1024 s): numerical
//! substructure (structure crate) -> controller ([`Tracking`]) -> state-space plant (plant
//! crate: identified plant, sensor noise, feedback force model), the plant's forces entering
//! the structure's next step; and the tracking indices J1..J3 of docs/MODEL.md "Evaluation
//! indices" on the recorded actuator targets and measured strokes.
//!
//! Shared by tests/closed_loop.rs and examples/closed_loop.rs (`#[path]` module).

#![allow(dead_code)]

use controller::tracking::{Config, Mode, Tracking};
use controller::voltage::command_voltage;
use marths_core::criteria;
use marths_core::data::BenchmarkDir;
use marths_core::identified_plant::{IdentifiedPlant, SAMPLE_TIME};
use marths_core::transform::Frame;
use plant::state_space::StateSpacePlant;
use structure::ground_motion::GroundMotion;
use structure::reference::ReferenceStructure;
use structure::simulation::{InterfaceForces, Mode as StructureMode, Simulation};

/// Sampling frequency of the evaluation [Hz].
pub const FS: f64 = 1024.0;

/// Recorded signals of one run, one row per communication point after t = 0.
pub struct Run {
    pub target: Vec<[f64; 2]>,
    pub meas: Vec<[f64; 2]>,
    pub est: Vec<[f64; 2]>,
    /// True strokes (without sensor noise) and the sensor noise alone [mm].
    pub truth: Vec<[f64; 2]>,
    pub noise: Vec<[f64; 2]>,
    /// Largest |V1|, |V2| over the run [V] and largest |u| [mm].
    pub v_peak: [f64; 2],
    pub u_peak: [f64; 2],
}

/// J1 [ms], J2 [%], J3 [%] per actuator.
#[derive(Clone, Copy, Debug)]
pub struct Indices {
    pub j1: [f64; 2],
    pub j2: [f64; 2],
    pub j3: [f64; 2],
}

/// Run `record` x `scale` with `cfg`, against trial `trial` of the plant for `seed`,
/// for the whole record (or `duration` seconds).
pub fn run(
    record: &str,
    scale: f64,
    cfg: &Config,
    trial: u32,
    seed: u64,
    duration: Option<f64>,
) -> Result<Run, String> {
    let dir = BenchmarkDir::locate(None)?;
    let reference = ReferenceStructure::load(&dir)?;
    let ground = GroundMotion::load(record, Some(&dir))?;
    let t_end = duration.unwrap_or_else(|| ground.end_time());
    let h = SAMPLE_TIME;
    let mut structure = Simulation::new(
        StructureMode::Numerical,
        &reference,
        785e3,
        ground,
        scale,
        h,
    )?;
    let nominal = IdentifiedPlant::load(&dir)?;
    let mut ctrl = Tracking::for_identified(&nominal, cfg)?;
    let mut plant = StateSpacePlant::new(&nominal, trial, seed, true)?;
    structure.start(0.0)?;
    let mut forces = InterfaceForces::default();
    let mut meas = plant.outputs().stroke_meas;
    let n = (t_end / h).round() as usize;
    let mut out = Run {
        target: Vec::with_capacity(n),
        meas: Vec::with_capacity(n),
        est: Vec::with_capacity(n),
        truth: Vec::with_capacity(n),
        noise: Vec::with_capacity(n),
        v_peak: [0.0; 2],
        u_peak: [0.0; 2],
    };
    for k in 0..n {
        let t_next = (k + 1) as f64 * h;
        let r = structure.step(t_next, h, &forces)?;
        let c = ctrl.step(
            Frame {
                x: r.x27,
                theta: r.theta21,
            },
            meas,
        );
        let v = command_voltage(c.u);
        out.v_peak = [0, 1].map(|i| out.v_peak[i].max(v[i].abs()));
        out.u_peak = [0, 1].map(|i| out.u_peak[i].max(c.u[i].abs()));
        let p = *plant
            .step(c.u)
            .map_err(|e| format!("t = {t_next} s: {e}"))?;
        forces = InterfaceForces {
            f27: p.forces.f27,
            m21: p.forces.m21,
            m29: p.forces.m29,
        };
        meas = p.stroke_meas;
        out.target.push(c.stroke_target);
        out.meas.push(p.stroke_meas);
        out.est.push(c.stroke_est);
        out.truth.push(p.stroke);
        out.noise.push([
            p.stroke_meas[0] - p.stroke[0],
            p.stroke_meas[1] - p.stroke[1],
        ]);
    }
    Ok(out)
}

/// docs/MODEL.md "Evaluation indices" J1..J3 per actuator, by marths_core::criteria (the code
/// the master uses), with the delay searched over |r| <= 200 samples.
pub fn indices(target: &[[f64; 2]], meas: &[[f64; 2]]) -> Indices {
    let col = |x: &[[f64; 2]], i: usize| x.iter().map(|v| v[i]).collect::<Vec<f64>>();
    let mut j = Indices {
        j1: [0.0; 2],
        j2: [0.0; 2],
        j3: [0.0; 2],
    };
    for i in 0..2 {
        let (t, m) = (col(target, i), col(meas, i));
        // no delay of an all-zero signal: a failed run, not J1 = 0
        let lag = criteria::delay_samples(&t, &m, 200).unwrap_or_else(|| {
            panic!(
                "actuator {}: no delay between an all-zero target or measurement",
                i + 1
            )
        });
        j.j1[i] = lag as f64 * 1000.0 / FS;
        j.j2[i] = criteria::normalized_error(&t, &m);
        j.j3[i] = criteria::peak_error(&t, &m);
    }
    j
}

/// std(x) / std(target) * 100 per actuator (J2's normalisation of any signal).
pub fn normalised_std(x: &[[f64; 2]], target: &[[f64; 2]]) -> [f64; 2] {
    let col = |x: &[[f64; 2]], i: usize| x.iter().map(|v| v[i]).collect::<Vec<f64>>();
    [0, 1].map(|i| criteria::std(&col(x, i)) / criteria::std(&col(target, i)) * 100.0)
}

/// A configuration of `mode` with every other setting at its default.
pub fn config(mode: Mode) -> Config {
    Config {
        mode,
        ..Config::default()
    }
}
