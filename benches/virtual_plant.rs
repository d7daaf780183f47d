//! Cost of one plant FMU step (1/1024 s) in `mode = virtual`: without the camera, and with the
//! camera in the loop (render + track each step) at 320x240 and 640x480 with the default ROI
//! (the plant's share of the closed loop's time budget; the README's Performance section
//! holds the figures). `XDG_RUNTIME_DIR=/tmp cargo bench -p plant --bench virtual_plant`.
//!
//! The plant is driven by a 2 Hz, 6 mm sway with a 3 Hz, 3 mm turn (about the El Centro x0.8
//! loop's node motion), after one second of it.

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use marths_fmi::{Model, Values};
use plant::fmu::{vr, Plant};

const H: f64 = 1.0 / 1024.0;

fn drive(k: u64) -> [f64; 2] {
    let t = k as f64 * H;
    let sway = 6.0 * (2.0 * PI * 2.0 * t).sin();
    let turn = 3.0 * (2.0 * PI * 3.0 * t).sin();
    [sway + turn, sway - turn]
}

fn step(p: &mut Plant, vars: &mut Values, k: u64) -> f64 {
    let u = drive(k);
    vars.set_real(vr::U1, u[0]);
    vars.set_real(vr::U2, u[1]);
    p.advance(vars, k as f64 * H, H)
        .expect("virtual plant step");
    vars.real(vr::X_CAMERA)
}

fn virtual_plant(c: &mut Criterion) {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", "/tmp");
    }
    let cases: [(&str, bool, i32, i32); 3] = [
        ("virtual plant step, no camera", false, 320, 240),
        ("virtual plant step, camera 320x240", true, 320, 240),
        ("virtual plant step, camera 640x480", true, 640, 480),
    ];
    for (name, camera, w, h) in cases {
        let mut vars = Values::from_spec(&Plant::spec());
        vars.set_string(vr::MODE, "virtual");
        vars.set_boolean(vr::CAMERA, camera);
        vars.set_integer(vr::CAMERA_WIDTH, w);
        vars.set_integer(vr::CAMERA_HEIGHT, h);
        let mut p = match Plant::new(&mut vars, None, 0.0) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("{name} skipped: {}", e.message);
                continue;
            }
        };
        let mut k = 0;
        while k < 1024 {
            step(&mut p, &mut vars, k);
            k += 1;
        }
        c.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                black_box(step(&mut p, &mut vars, k))
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = virtual_plant
}
criterion_main!(benches);
