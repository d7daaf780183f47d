//! Cost of one virtual-bay step (1/1024 s of simulated time): `cargo bench -p plant --bench
//! virtual_bay`. Ten times faster than real time at 1024 Hz needs under 97.7 us per step.
//!
//! The bay is driven by a 1 Hz, 10 mm sine on both rods (the sway the sine test checks) plus a
//! 2 mm differential at 3 Hz (so the coupler turns too), from a bay that has already run one
//! second. Also reported: the same with one substep, and the state save/restore of the FMU.

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use plant::virtual_bay::{BayParams, VirtualBay};

const H: f64 = 1.0 / 1024.0;

fn drive(k: u64) -> [f64; 2] {
    let t = k as f64 * H;
    let sway = 10.0 * (2.0 * PI * t).sin();
    let turn = 2.0 * (2.0 * PI * 3.0 * t).sin();
    [sway + turn, sway - turn]
}

fn warm_bay(params: &BayParams) -> (VirtualBay, u64) {
    let mut bay = VirtualBay::new(params).unwrap();
    for k in 0..1024 {
        bay.step(drive(k), H).unwrap();
    }
    (bay, 1024)
}

fn virtual_bay(c: &mut Criterion) {
    let default = BayParams::default();
    let one_substep = BayParams {
        substeps: 1,
        ..BayParams::default()
    };
    for (name, params) in [
        ("virtual bay step (default: 2 substeps)", &default),
        ("virtual bay step (1 substep)", &one_substep),
    ] {
        let (mut bay, mut k) = warm_bay(params);
        c.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                black_box(bay.step(black_box(drive(k)), H).unwrap().load[0])
            })
        });
    }
    let (bay, _) = warm_bay(&default);
    c.bench_function("virtual bay state save + restore (postcard)", |b| {
        b.iter(|| {
            let bytes = bay.to_bytes().unwrap();
            black_box(VirtualBay::from_bytes(black_box(&bytes)).unwrap())
        })
    });
}

criterion_group!(benches, virtual_bay);
criterion_main!(benches);
