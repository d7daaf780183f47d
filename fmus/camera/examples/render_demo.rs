//! Renders a speckled block and a checkerboard, saves PNGs and prints the time per frame.
//! `cargo run --release -p marths-camera --example render_demo -- [gl|vulkan] [out_dir]`
use marths_camera::{Backend, Camera, CameraParams, Material, SceneBox};
use nalgebra::{Point3, Vector3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let backend = match args.get(1).map(String::as_str) {
        Some("gl") => Backend::Gl,
        Some("vulkan") => Backend::Vulkan,
        _ => Backend::Auto,
    };
    let out = std::path::PathBuf::from(
        args.get(2)
            .cloned()
            .unwrap_or_else(|| "target/camera_demo".into()),
    );
    std::fs::create_dir_all(&out)?;
    for (w, h) in [(320u32, 240u32), (640, 480)] {
        let mut p = CameraParams::seed(w, h, Point3::origin());
        p.backend = backend;
        if let Ok(m) = std::env::var("DEMO_MSAA") {
            p.msaa = m.parse()?;
        }
        if let Ok(m) = std::env::var("DEMO_CELL") {
            p.max_cell_m = m.parse()?;
        }
        let mut cam = Camera::new(p)?;
        let block = |x: f64, th: f64| {
            vec![
                SceneBox::planar(
                    Vector3::new(0.12, 0.08, 0.05),
                    Point3::new(x, 0.0, -0.025),
                    th,
                    Material::Speckle {
                        dark: 0.1,
                        bright: 0.95,
                        offset: [0.0, 0.0],
                    },
                ),
                SceneBox::planar(
                    Vector3::new(0.0762, 0.6, 0.0592),
                    Point3::new(-0.1, 0.0, -0.08),
                    0.0,
                    Material::Plain { albedo: 0.5 },
                ),
            ]
        };
        cam.render(&block(0.0, 0.0))?
            .save_png(&out.join(format!("speckle_{w}x{h}.png")))?;
        let n = 200;
        let t0 = std::time::Instant::now();
        for k in 0..n {
            cam.render(&block(0.001 * (k as f64 * 0.1).sin(), 0.0))?;
        }
        let dt = t0.elapsed().as_secs_f64() / n as f64;
        println!("{} {w}x{h}: {:.3} ms/frame", cam.adapter(), dt * 1e3);
        let board = [SceneBox::planar(
            Vector3::new(0.24, 0.24, 0.005),
            Point3::new(0.0, 0.0, -0.0025),
            0.1,
            Material::Checkerboard {
                square_m: 0.05,
                squares: 4,
            },
        )];
        cam.render(&board)?
            .save_png(&out.join(format!("board_{w}x{h}.png")))?;
    }
    Ok(())
}
