//! Cost of one virtual-bay step (1/1024 s of simulated time): `cargo bench -p plant --bench
//! virtual_bay`. Ten times faster than real time at 1024 Hz needs under 97.7 us per step.
//!
//! The bay is driven by a 1 Hz, 10 mm sine on both rods (the sway the sine test checks) plus a
//! 2 mm differential at 3 Hz (so the coupler turns too), from a bay that has already run one
//! second. Also reported: the same with one substep, and the state save/restore of the FMU.
//!
//! Criterion measures wall time, which on a shared machine includes the time other processes
//! hold the cores. The last line is therefore the thread's own CPU time per step over 10 s of
//! simulated time (Linux `/proc/thread-self/schedstat`), the figure to compare with the budget
//! when the machine is busy.

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, Criterion};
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

/// CPU time this thread has run [ns] (Linux), if the kernel reports it.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn cpu_time_per_step() {
    let (mut bay, k0) = warm_bay(&BayParams::default());
    let n = 10 * 1024;
    let Some(t0) = thread_cpu_ns() else {
        println!("virtual bay step, CPU time: /proc/thread-self/schedstat not available");
        return;
    };
    for k in k0..k0 + n {
        black_box(bay.step(drive(k), H).unwrap());
    }
    let t1 = thread_cpu_ns().expect("read before");
    println!(
        "virtual bay step (default), CPU time of this thread: {:.1} us per step over {n} steps \
         (budget for 10x real time: 97.7 us)",
        (t1 - t0) as f64 * 1e-3 / n as f64
    );
}

criterion_group!(benches, virtual_bay);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    cpu_time_per_step();
}
