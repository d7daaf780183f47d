//! The test pattern of the trackers' tests (here and in the tracker FMU's): a smooth random
//! image moved by a rigid motion.

use super::RigidMotion;
use crate::frame::Frame;

/// A smooth random pattern (sum of sinusoids below 0.2 cycle/px) moved by (tx, ty, phi)
/// about (cx, cy), sampled at pixel centres, 8-bit.
pub fn pattern_frame(w: u32, h: u32, m: RigidMotion, cx: f64, cy: f64) -> Frame {
    let waves: Vec<(f64, f64, f64)> = (0..24)
        .map(|k| {
            let a = k as f64 * 2.39996;
            let f = 0.05 + 0.15 * ((k * 7 % 24) as f64 / 23.0);
            (f * a.cos(), f * a.sin(), k as f64 * 1.7)
        })
        .collect();
    let (s, c) = m.phi.sin_cos();
    let mut pixels = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            // Inverse motion: where this pixel was in the reference.
            let (dx, dy) = (x as f64 - cx - m.tx, y as f64 - cy - m.ty);
            let (rx, ry) = (c * dx + s * dy, -s * dx + c * dy);
            let v: f64 = waves
                .iter()
                .map(|(fx, fy, ph)| (2.0 * std::f64::consts::PI * (fx * rx + fy * ry) + ph).cos())
                .sum();
            pixels.push((127.5 + 8.0 * v).round().clamp(0.0, 255.0) as u8);
        }
    }
    Frame::full(w, h, pixels)
}
