//! Cost of one plant step (1/1024 s of simulated time) per mode: `cargo bench -p plant`.
//! Real time at 1024 Hz allows 977 us per step.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use marths_core::data::BenchmarkDir;
use marths_core::identified_plant::IdentifiedPlant;
use plant::state_space::StateSpacePlant;

fn state_space(c: &mut Criterion) {
    let nominal = IdentifiedPlant::load(&BenchmarkDir::locate(None).unwrap()).unwrap();
    for (name, trial) in [
        ("state-space step (nominal, 8 states)", 0),
        ("state-space step (trial 1, 12 states)", 1),
    ] {
        let mut p = StateSpacePlant::new(&nominal, trial, 1, true).unwrap();
        let mut k = 0u64;
        c.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                let u = [
                    10.0 * (k as f64 * 0.006).sin(),
                    5.0 * (k as f64 * 0.004).cos(),
                ];
                black_box(p.step(black_box(u)).unwrap().forces.f27)
            })
        });
    }
}

criterion_group!(benches, state_space);
criterion_main!(benches);
