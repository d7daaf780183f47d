//! Helpers shared by the integration tests: the benchmark data, El Centro histories, error
//! measures.
#![allow(dead_code)]

use marths_core::data::BenchmarkDir;
use structure::ground_motion::GroundMotion;
use structure::reference::ReferenceStructure;
use structure::simulation::Response;

pub const H: f64 = 1.0 / 1024.0;

pub fn data() -> (BenchmarkDir, ReferenceStructure, GroundMotion) {
    let dir = BenchmarkDir::locate(None).expect("benchmark data");
    let r = ReferenceStructure::load(&dir).expect("reference structure");
    let g = GroundMotion::load("elcentro", Some(&dir)).expect("El Centro");
    (dir, r, g)
}

/// Steps of the whole El Centro record at 1/1024 s.
pub fn elcentro_steps(g: &GroundMotion) -> usize {
    (g.end_time() / H).round() as usize
}

/// The named output of a history.
pub fn series(rs: &[Response], name: &str) -> Vec<f64> {
    rs.iter()
        .map(|r| match name {
            "x27" => r.x27,
            "theta21" => r.theta21,
            "theta29" => r.theta29,
            "x26" => r.x26,
            "theta22" => r.theta22,
            "x13" => r.x13,
            "theta3" => r.theta3,
            "ag" => r.ag,
            _ => panic!("no output {name}"),
        })
        .collect()
}

/// The outputs the acceptance checks: the interface and the upper floors.
pub const CHECKED: [&str; 7] = [
    "x27", "theta21", "theta29", "x26", "theta22", "x13", "theta3",
];

/// `rms(y - y_ref) / rms(y_ref)`.
pub fn relative_rms(y: &[f64], y_ref: &[f64]) -> f64 {
    assert_eq!(y.len(), y_ref.len(), "histories of different length");
    let e: f64 = y.iter().zip(y_ref).map(|(a, b)| (a - b).powi(2)).sum();
    let r: f64 = y_ref.iter().map(|b| b * b).sum();
    assert!(r > 0.0, "reference history is identically zero");
    (e / r).sqrt()
}

/// `std(y - y_ref) / std(y_ref) * 100` (docs/MODEL.md "Evaluation indices", J2-style).
pub fn normalised_error_percent(y: &[f64], y_ref: &[f64]) -> f64 {
    let std = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let e: Vec<f64> = y.iter().zip(y_ref).map(|(a, b)| a - b).collect();
    std(&e) / std(y_ref) * 100.0
}
