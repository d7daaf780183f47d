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
use structure::modal_newmark::ModalNewmark;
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
    c.bench_function("newmark step (29 DOF), DOF form", |b| {
        b.iter(|| nm.step(black_box(&f)))
    });
    let shapes = [-(&r.m * &r.iota)];
    let mut modal = ModalNewmark::new(&r.m, &r.c, &r.k, r.rayleigh, H, &shapes)
        .unwrap()
        .expect("the reference structure takes the modal form");
    modal.start_at_rest(&DVector::zeros(29)).unwrap();
    c.bench_function("newmark step (29 DOF), modal form", |b| {
        b.iter(|| modal.step(black_box(&[0.5])))
    });

    let mut group = c.benchmark_group("El Centro run");
    group.sample_size(20);
    for mode in [Mode::Reference, Mode::Numerical] {
        let mut sim = Simulation::new(mode, &r, 785e3, g.clone(), 0.8, H).unwrap();
        group.bench_function(format!("{mode:?} ({steps} steps)"), |b| {
            b.iter(|| black_box(run(&mut sim, H, steps).unwrap()))
        });
        // the real-time ratio, best of 5 whole runs: wall clock, and this thread's CPU time
        // (the machine may be shared; the CPU time is what the run itself costs)
        let (mut wall, mut cpu) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..5 {
            let (t, c0) = (Instant::now(), thread_cpu_seconds());
            black_box(run(&mut sim, H, steps).unwrap());
            wall = wall.min(t.elapsed().as_secs_f64());
            if let (Some(a), Some(b)) = (c0, thread_cpu_seconds()) {
                cpu = cpu.min(b - a);
            }
        }
        let verdict = |r: f64| {
            if r >= 1000.0 {
                "meets >= 1000 x"
            } else {
                "BELOW the required 1000 x"
            }
        };
        println!(
            "El Centro {mode:?}: {duration:.2} s of record in {:.2} ms wall = {:.0} x real time ({})",
            wall * 1e3,
            duration / wall,
            verdict(duration / wall)
        );
        if cpu.is_finite() {
            println!(
                "El Centro {mode:?}: {:.2} ms of thread CPU time = {:.0} x real time ({})",
                cpu * 1e3,
                duration / cpu,
                verdict(duration / cpu)
            );
        }
    }
    group.finish();
}

/// This thread's CPU time [s] from /proc/thread-self/schedstat (Linux; None elsewhere).
fn thread_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(s.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

criterion_group!(benches, bench);
criterion_main!(benches);
