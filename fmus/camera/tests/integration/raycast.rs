//! The CPU ray caster draws the camera's scene as the wgpu renderer does (issue 30, 2): pixel by
//! pixel against the wgpu render of the plant's kind of scene (a speckled coupler turned by a
//! few milliradians, a plain rod crossing the window, the black background), in the ROI window
//! and the whole sensor.
use std::time::Instant;

use marths_camera::{Camera, CameraParams, Material, PixelRect, RayCaster, SceneBox};
use nalgebra::{Point3, Vector3};

fn scene(x: f64, angle: f64) -> Vec<SceneBox> {
    vec![
        SceneBox::planar(
            Vector3::new(0.3, 0.15, 0.05),
            Point3::new(x, 0.0, -0.025),
            angle,
            Material::Speckle {
                dark: 0.1,
                bright: 0.95,
                offset: [0.013, -0.007],
            },
        ),
        // a rod in front of the coupler, its silhouette across the window
        SceneBox::planar(
            Vector3::new(0.2, 0.012, 0.012),
            Point3::new(0.09 + x, -0.021, 0.02),
            0.3,
            Material::Plain { albedo: 0.35 },
        ),
    ]
}

fn compare(window: Option<PixelRect>) {
    let params = CameraParams {
        window,
        ..CameraParams::seed(640, 480, Point3::new(0.0, 0.0, 0.0))
    };
    let mut camera = Camera::new(params.clone()).expect("camera");
    let caster = RayCaster::new(params, window).expect("ray caster");
    for (x, angle) in [(0.0, 0.0), (0.0031, 0.004), (-0.0077, -0.011)] {
        let boxes = scene(x, angle);
        let gpu = camera.render(&boxes).expect("render").clone();
        let mut cpu = Vec::new();
        caster.render_u8(&boxes, &mut cpu).expect("ray cast");
        let (mut linear, mut hits) = (Vec::new(), Vec::new());
        caster
            .render_with_hits(&boxes, &mut linear, &mut hits)
            .expect("ray cast");
        assert_eq!(cpu.len(), gpu.pixels.len());
        let w = gpu.rect.width as usize;
        let h = gpu.rect.height as usize;
        // Silhouette pixels: the GPU decides coverage at the pixel centre on a tessellated,
        // per-vertex distorted edge (0.003 px chord error, mesh.rs), the ray caster on the exact
        // edge; a pixel whose 4-neighbours see another face (or the background) is one.
        let edge = |i: usize, j: usize| {
            let v = hits[j * w + i];
            [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)]
                .iter()
                .any(|(di, dj)| {
                    let (a, b) = (i as i64 + di, j as i64 + dj);
                    (0..w as i64).contains(&a)
                        && (0..h as i64).contains(&b)
                        && hits[b as usize * w + a as usize] != v
                })
        };
        let (mut worst, mut over1, mut edges, mut lit) = (0i32, 0usize, 0usize, 0usize);
        for j in 0..h {
            for i in 0..w {
                let d = (cpu[j * w + i] as i32 - gpu.pixels[j * w + i] as i32).abs();
                lit += (gpu.pixels[j * w + i] > 0) as usize;
                if edge(i, j) {
                    edges += 1;
                    continue;
                }
                worst = worst.max(d);
                over1 += (d > 1) as usize;
            }
        }
        let n = w * h;
        // Per-vertex (Gouraud) against per-pixel shading is within 0.1 % (0.25 levels), the
        // GPU's texture filtering and rounding one level: all but a few pixels within 1 level.
        assert!(
            worst <= 3 && over1 * 1000 <= n,
            "x {x}, angle {angle}: worst {worst} levels, {over1} of {n} pixels over 1 level"
        );
        assert!(edges * 50 <= n, "{edges} silhouette pixels");
        assert!(lit * 2 > n, "the window sees the scene: {lit} of {n} lit");
    }
}

#[test]
fn the_ray_caster_draws_the_roi_window_as_wgpu_does() {
    compare(Some(PixelRect::centred(319.5, 239.5, 160, 160)));
}

#[test]
fn the_ray_caster_draws_the_whole_sensor_as_wgpu_does() {
    compare(None);
}

#[test]
fn the_ray_caster_refuses_checkerboards_and_windows_outside_the_sensor() {
    let params = CameraParams::seed(64, 48, Point3::origin());
    let outside = PixelRect {
        x: 60,
        y: 0,
        width: 8,
        height: 8,
    };
    let err = RayCaster::new(params.clone(), Some(outside))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("inside the 64x48 sensor"), "{err}");
    let caster = RayCaster::new(params, None).unwrap();
    let board = SceneBox::planar(
        Vector3::new(0.1, 0.1, 0.01),
        Point3::origin(),
        0.0,
        Material::Checkerboard {
            square_m: 0.01,
            squares: 8,
        },
    );
    let err = caster
        .render(&[board], &mut Vec::new())
        .unwrap_err()
        .to_string();
    assert!(err.contains("wgpu camera"), "{err}");
}

/// Cost of one ROI-window render on each path (printed; `--nocapture`).
#[test]
fn the_ray_caster_cost_is_printed() {
    let window = Some(PixelRect::centred(319.5, 239.5, 160, 160));
    let params = CameraParams {
        window,
        ..CameraParams::seed(640, 480, Point3::origin())
    };
    let mut camera = Camera::new(params.clone()).expect("camera");
    let caster = RayCaster::new(params, window).expect("ray caster");
    let boxes = scene(0.001, 0.002);
    let mut out = Vec::new();
    camera.render(&boxes).expect("warm up");
    let n = 20;
    let t = Instant::now();
    for _ in 0..n {
        camera.render(&boxes).expect("render");
    }
    let gpu = t.elapsed().as_secs_f64() / n as f64;
    let t = Instant::now();
    for _ in 0..n {
        caster.render(&boxes, &mut out).expect("ray cast");
    }
    let cpu = t.elapsed().as_secs_f64() / n as f64;
    println!(
        "160 x 160 window: wgpu ({}) {:.3} ms, ray caster {:.3} ms per render",
        camera.adapter(),
        gpu * 1e3,
        cpu * 1e3
    );
}
