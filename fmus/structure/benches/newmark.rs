//! Cost of one Newmark step of the 29-DOF reference structure and of a whole El Centro run
//! (41.18 s at 1/1024 s, 42 169 steps), and the real-time ratio of that run
//! (issue: at least 1000 x faster than real time in release).
//!
//! `cargo bench -p structure`

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use marths_core::data::BenchmarkDir;
use nalgebra::DVector;
use structure::ground_motion::GroundMotion;
use structure::newmark::Newmark;
use structure::reference::ReferenceStructure;
use structure::simulation::{run, Mode, Simulation};

const H: f64 = 1.0 / 1024.0;

fn setup() -> (ReferenceStructure, GroundMotion) {
    let dir = BenchmarkDir::locate(None).expect("benchmark data");
    let r = ReferenceStructure::load(&dir).expect("reference structure");
    let g = GroundMotion::load("elcentro", Some(&dir)).expect("El Centro");
    (r, g)
}

fn bench(c: &mut Criterion) {
    let (r, g) = setup();
    let steps = (g.end_time() / H).round() as usize;
    let duration = steps as f64 * H;

    let mut nm = Newmark::new(r.m.clone(), r.c.clone(), r.k.clone(), H).unwrap();
    let f = -(&r.m * &r.iota) * 0.5;
    nm.start_at_rest(&DVector::zeros(29)).unwrap();
    c.bench_function("newmark step (29 DOF)", |b| {
        b.iter(|| nm.step(black_box(&f)))
    });

    let mut group = c.benchmark_group("El Centro run");
    group.sample_size(20);
    for mode in [Mode::Reference, Mode::Numerical] {
        let mut sim = Simulation::new(mode, &r, 785e3, g.clone(), 0.8, H).unwrap();
        group.bench_function(format!("{mode:?} ({steps} steps)"), |b| {
            b.iter(|| black_box(run(&mut sim, H, steps).unwrap()))
        });
        // the real-time ratio, best of 5 whole runs
        let best = (0..5)
            .map(|_| {
                let t = Instant::now();
                black_box(run(&mut sim, H, steps).unwrap());
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        let ratio = duration / best;
        println!(
            "El Centro {mode:?}: {duration:.2} s of record in {:.2} ms = {ratio:.0} x real time ({})",
            best * 1e3,
            if ratio >= 1000.0 { "meets >= 1000 x" } else { "BELOW the required 1000 x" }
        );
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
