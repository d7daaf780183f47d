//! Renders the validation block (full frame or a window), saves a PNG and prints the time per
//! frame: `cargo run --release -p marths-camera --example render_demo -- [auto|gl|vulkan]
//! [width] [height] [window px or 0] [out_dir]` (DEMO_PLAIN=1: a plain grey block instead of
//! the speckled one, to separate the texture's cost)
use marths_camera::validation::block;
use marths_camera::{Backend, Camera, CameraParams, PixelRect};
use nalgebra::Point3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or_else(|| d.to_string());
    let backend = match arg(1, "auto").as_str() {
        "gl" => Backend::Gl,
        "vulkan" => Backend::Vulkan,
        _ => Backend::Auto,
    };
    let (w, h): (u32, u32) = (arg(2, "640").parse()?, arg(3, "480").parse()?);
    let win: u32 = arg(4, "0").parse()?;
    let out = std::path::PathBuf::from(arg(5, "target/camera_demo"));
    std::fs::create_dir_all(&out)?;
    let mut p = CameraParams::seed(w, h, Point3::origin());
    p.backend = backend;
    if win > 0 {
        p.window = Some(PixelRect::centred(
            (w as f64 - 1.0) / 2.0,
            (h as f64 - 1.0) / 2.0,
            win,
            win,
        ));
    }
    let plain = std::env::var("DEMO_PLAIN").is_ok();
    let block = |x: f64| {
        let mut b = block(x);
        if plain {
            b.material = marths_camera::Material::Plain { albedo: 0.5 };
        }
        b
    };
    let mut cam = Camera::new(p)?;
    cam.render(&[block(0.0)])?
        .save_png(&out.join(format!("block_{w}x{h}_{win}.png")))?;
    let n = 300;
    let t0 = std::time::Instant::now();
    for k in 0..n {
        cam.render(&[block(0.001 * (k as f64 * 0.1).sin())])?;
    }
    let dt = t0.elapsed().as_secs_f64() / n as f64;
    println!(
        "{} {w}x{h} window {win}: {:.3} ms/frame",
        cam.adapter(),
        dt * 1e3
    );
    Ok(())
}
