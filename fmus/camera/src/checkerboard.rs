//! Calibration board and its corner detector (docs/MODEL.md "Camera and calibration": a
//! 200 x 200 mm checkerboard of 50 mm squares, 375 mm from the camera, moved and rotated
//! through 9 pictures).
//!
//! Board frame: origin at the pattern centre, X right, Y up, on the +Z face of a 240 x 240 mm
//! plate (20 mm white margin). Its (n-1) x (n-1) inner corners sit at
//! ((i - (n-2)/2) s, (j - (n-2)/2) s) for i, j in 0..n-1 (s = square side, n = squares).
//!
//! Detector: (1) saddle response -det(Hessian) of the Gaussian-smoothed picture, local maxima;
//! (2) keep the X-junctions: on a circle around a true inner corner the grey level changes side
//! of its mean four times (an L-corner of the border: twice); (3) order them on the grid from the
//! centre corner's neighbours; (4) sub-pixel refinement as OpenCV's cornerSubPix: every
//! gradient g_q near the corner p is orthogonal to q - p, so p solves
//! (sum w g g^T) p = sum w g g^T q, iterated with Gaussian weights w.

use nalgebra::{
    Isometry3, Matrix2, Point2, Point3, Translation3, UnitQuaternion, Vector2, Vector3,
};

use crate::error::CameraError;
use crate::frame::Frame;
use crate::scene::{Material, SceneBox};

/// Geometry of the seed's board.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Board {
    /// Square side [m].
    pub square_m: f64,
    /// Squares along each side.
    pub squares: u32,
    /// White margin around the pattern [m].
    pub margin_m: f64,
    /// Plate thickness [m].
    pub thickness_m: f64,
}

impl Default for Board {
    fn default() -> Self {
        Self {
            square_m: 0.05,
            squares: 4,
            margin_m: 0.02,
            thickness_m: 0.005,
        }
    }
}

impl Board {
    /// Inner corners per side.
    pub fn inner(&self) -> usize {
        self.squares as usize - 1
    }

    /// Inner corner (i, j) in board coordinates [m] (row-major: index j * inner + i).
    pub fn corners(&self) -> Vec<Point2<f64>> {
        let n = self.inner();
        let c = (n as f64 - 1.0) / 2.0;
        (0..n * n)
            .map(|k| {
                Point2::new(
                    ((k % n) as f64 - c) * self.square_m,
                    ((k / n) as f64 - c) * self.square_m,
                )
            })
            .collect()
    }

    /// The plate as a scene box whose patterned face lies in the plane of `pose`.
    pub fn scene_box(&self, pose: &Isometry3<f64>) -> SceneBox {
        let side = self.square_m * self.squares as f64 + 2.0 * self.margin_m;
        SceneBox {
            size: Vector3::new(side, side, self.thickness_m),
            pose: pose * Translation3::new(0.0, 0.0, -self.thickness_m / 2.0),
            material: Material::Checkerboard {
                square_m: self.square_m as f32,
                squares: self.squares,
            },
        }
    }
}

/// The nine calibration poses (world from board) around `target`: frontal, tilted +/- 35 deg
/// about X and Y, and four combined tilts with in-plane turns and shifts that bring the corners
/// out towards the image corners.
pub fn calibration_poses(target: Point3<f64>) -> Vec<Isometry3<f64>> {
    let d = std::f64::consts::PI / 180.0;
    // (tilt about X, tilt about Y, turn about Z [deg], shift x, y [m])
    let table = [
        (0.0, 0.0, 0.0, 0.0, 0.0),
        (35.0, 0.0, 4.0, 0.0, 0.01),
        (-35.0, 0.0, -3.0, 0.0, -0.01),
        (0.0, 35.0, 2.0, 0.015, 0.0),
        (0.0, -35.0, -5.0, -0.015, 0.0),
        (25.0, 25.0, 12.0, 0.04, 0.025),
        (-25.0, 25.0, -10.0, 0.04, -0.025),
        (25.0, -25.0, 8.0, -0.04, 0.025),
        (-25.0, -25.0, -12.0, -0.04, -0.025),
    ];
    table
        .iter()
        .map(|&(ax, ay, az, sx, sy)| {
            let r = UnitQuaternion::from_euler_angles(ax * d, ay * d, az * d);
            Isometry3::from_parts(Translation3::new(target.x + sx, target.y + sy, target.z), r)
        })
        .collect()
}

/// Grey levels of a frame as f32, full-buffer coordinates.
fn to_f32(frame: &Frame) -> Vec<f32> {
    frame.pixels.iter().map(|&b| b as f32).collect()
}

fn gaussian_blur(img: &[f32], w: usize, h: usize, sigma: f32) -> Vec<f32> {
    let r = (3.0 * sigma).ceil() as isize;
    let k: Vec<f32> = (-r..=r)
        .map(|i| (-(i * i) as f32 / (2.0 * sigma * sigma)).exp())
        .collect();
    let s: f32 = k.iter().sum();
    let k: Vec<f32> = k.iter().map(|v| v / s).collect();
    let clampi = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
    let mut tmp = vec![0.0; w * h];
    for y in 0..h {
        for x in 0..w {
            tmp[y * w + x] = k
                .iter()
                .enumerate()
                .map(|(i, kv)| kv * img[y * w + clampi(x as isize + i as isize - r, w)])
                .sum();
        }
    }
    let mut out = vec![0.0; w * h];
    for y in 0..h {
        for x in 0..w {
            out[y * w + x] = k
                .iter()
                .enumerate()
                .map(|(i, kv)| kv * tmp[clampi(y as isize + i as isize - r, h) * w + x])
                .sum();
        }
    }
    out
}

/// Bilinear sample (buffer coordinates), clamped to the edge.
fn sample(img: &[f32], w: usize, h: usize, x: f64, y: f64) -> f64 {
    let x = x.clamp(0.0, w as f64 - 1.001);
    let y = y.clamp(0.0, h as f64 - 1.001);
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (fx, fy) = (x - x0 as f64, y - y0 as f64);
    let at = |xx: usize, yy: usize| img[yy * w + xx] as f64;
    (1.0 - fy) * ((1.0 - fx) * at(x0, y0) + fx * at(x0 + 1, y0))
        + fy * ((1.0 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1))
}

/// Number of sign changes of (grey - mean) around a circle of `radius` px at (x, y).
fn alternations(img: &[f32], w: usize, h: usize, x: f64, y: f64, radius: f64) -> usize {
    let n = 48;
    let vals: Vec<f64> = (0..n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            sample(img, w, h, x + radius * a.cos(), y + radius * a.sin())
        })
        .collect();
    let mean = vals.iter().sum::<f64>() / n as f64;
    let spread = vals.iter().map(|v| (v - mean).abs()).sum::<f64>() / n as f64;
    if spread < 10.0 {
        return 0;
    }
    (0..n)
        .filter(|&k| (vals[k] - mean).signum() != (vals[(k + 1) % n] - mean).signum())
        .count()
}

/// Finds the board's inner corners in `frame`, ordered as [`Board::corners`], in full-image
/// pixel coordinates with sub-pixel accuracy.
pub fn detect_corners(frame: &Frame, board: &Board) -> Result<Vec<Point2<f64>>, CameraError> {
    let (w, h) = (frame.rect.width as usize, frame.rect.height as usize);
    let raw = to_f32(frame);
    let smooth = gaussian_blur(&raw, w, h, 2.0);
    // Saddle response -det(H) from central second differences.
    let mut resp = vec![0.0f32; w * h];
    for y in 2..h - 2 {
        for x in 2..w - 2 {
            let i = y * w + x;
            let fxx = smooth[i + 1] - 2.0 * smooth[i] + smooth[i - 1];
            let fyy = smooth[i + w] - 2.0 * smooth[i] + smooth[i - w];
            let fxy = 0.25
                * (smooth[i + w + 1] - smooth[i + w - 1] - smooth[i - w + 1] + smooth[i - w - 1]);
            resp[i] = fxy * fxy - fxx * fyy;
        }
    }
    let peak = resp.iter().cloned().fold(0.0f32, f32::max);
    if peak <= 0.0 {
        return Err(CameraError::Calibration(
            "no corner-like feature in the picture".into(),
        ));
    }
    let nms = 7usize;
    let border = 12usize;
    let mut candidates: Vec<(f32, usize, usize)> = Vec::new();
    for y in border..h.saturating_sub(border) {
        for x in border..w.saturating_sub(border) {
            let v = resp[y * w + x];
            if v < 0.1 * peak {
                continue;
            }
            let is_max = (y - nms..=y + nms)
                .flat_map(|yy| (x - nms..=x + nms).map(move |xx| (xx, yy)))
                .all(|(xx, yy)| resp[yy * w + xx] <= v || (xx, yy) == (x, y));
            if is_max && alternations(&smooth, w, h, x as f64, y as f64, 9.0) == 4 {
                candidates.push((v, x, y));
            }
        }
    }
    let n = board.inner();
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
    if candidates.len() < n * n {
        return Err(CameraError::Calibration(format!(
            "found {} of the {} inner corners (is the whole inner grid in the picture?)",
            candidates.len(),
            n * n
        )));
    }
    candidates.truncate(n * n);
    let pts: Vec<Vector2<f64>> = candidates
        .iter()
        .map(|&(_, x, y)| Vector2::new(x as f64, y as f64))
        .collect();
    let ordered = order_grid(&pts, n)?;
    let refined: Vec<Point2<f64>> = ordered
        .iter()
        .map(|p| {
            let q = refine_corner(&raw, w, h, *p, 8);
            Point2::new(q.x + frame.rect.x as f64, q.y + frame.rect.y as f64)
        })
        .collect();
    Ok(refined)
}

/// Orders n*n grid points: index j * n + i with i along the image's +u, j along -v.
fn order_grid(pts: &[Vector2<f64>], n: usize) -> Result<Vec<Vector2<f64>>, CameraError> {
    let centroid = pts.iter().sum::<Vector2<f64>>() / pts.len() as f64;
    let centre = *pts
        .iter()
        .min_by(|a, b| (*a - centroid).norm().total_cmp(&(*b - centroid).norm()))
        .ok_or_else(|| CameraError::Calibration("no corners".into()))?;
    let mut near: Vec<Vector2<f64>> = pts
        .iter()
        .map(|p| p - centre)
        .filter(|d| d.norm() > 1.0)
        .collect();
    near.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    near.truncate(4);
    let best = |dir: Vector2<f64>| {
        near.iter()
            .cloned()
            .max_by(|a, b| (a.dot(&dir) / a.norm()).total_cmp(&(b.dot(&dir) / b.norm())))
            .unwrap_or(dir)
    };
    let a = best(Vector2::new(1.0, 0.0));
    let b = best(Vector2::new(0.0, -1.0));
    let m = Matrix2::from_columns(&[a, b]);
    let inv = m
        .try_inverse()
        .ok_or_else(|| CameraError::Calibration("corner grid axes are degenerate".into()))?;
    let half = (n as f64 - 1.0) / 2.0;
    let mut out = vec![None; n * n];
    for p in pts {
        let ij = inv * (p - centre);
        let (i, j) = ((ij.x + half).round(), (ij.y + half).round());
        if !(0.0..n as f64).contains(&i) || !(0.0..n as f64).contains(&j) {
            return Err(CameraError::Calibration(format!(
                "corner {p:?} does not fit the {n}x{n} grid"
            )));
        }
        let k = j as usize * n + i as usize;
        if out[k].is_some() {
            return Err(CameraError::Calibration(
                "two corners fall on one grid node".into(),
            ));
        }
        out[k] = Some(*p);
    }
    Ok(out
        .into_iter()
        .map(|p| p.expect("all nodes filled: n*n distinct points"))
        .collect())
}

/// cornerSubPix-style refinement in a window of +/- `r` px (buffer coordinates). Gradients
/// are central differences at whole pixels (no interpolation), weighted by a Gaussian centred
/// on the current estimate.
fn refine_corner(img: &[f32], w: usize, h: usize, start: Vector2<f64>, r: i64) -> Vector2<f64> {
    let mut p = start;
    let sigma = r as f64 / 2.0;
    for _ in 0..50 {
        let mut a = Matrix2::zeros();
        let mut bvec = Vector2::zeros();
        let (px, py) = (p.x.round() as i64, p.y.round() as i64);
        for y in (py - r - 1).max(1)..=(py + r + 1).min(h as i64 - 2) {
            for x in (px - r - 1).max(1)..=(px + r + 1).min(w as i64 - 2) {
                let d2 = (x as f64 - p.x).powi(2) + (y as f64 - p.y).powi(2);
                if d2 > ((r + 1) * (r + 1)) as f64 {
                    continue;
                }
                let i = y as usize * w + x as usize;
                let g = Vector2::new(
                    0.5 * (img[i + 1] - img[i - 1]) as f64,
                    0.5 * (img[i + w] - img[i - w]) as f64,
                );
                let ggt = g * g.transpose() * (-d2 / (2.0 * sigma * sigma)).exp();
                a += ggt;
                bvec += ggt * Vector2::new(x as f64, y as f64);
            }
        }
        let Some(inv) = a.try_inverse() else { break };
        let next = inv * bvec;
        let step = (next - p).norm();
        p = next;
        if step < 1e-6 || (p - start).norm() > r as f64 {
            break;
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn board_corners_are_centred() {
        let c = Board::default().corners();
        assert_eq!(c.len(), 9);
        assert_eq!(c[0], Point2::new(-0.05, -0.05));
        assert_eq!(c[4], Point2::new(0.0, 0.0));
        assert_eq!(c[5], Point2::new(0.05, 0.0));
    }

    #[test]
    fn subpixel_refinement_finds_a_synthetic_corner() {
        // Smooth X-junction at (20.3, 17.6): sign(x) sign(y) blurred by tanh.
        let (w, h) = (41, 37);
        let (cx, cy) = (20.3, 17.6);
        let img: Vec<f32> = (0..w * h)
            .map(|k| {
                let (x, y) = ((k % w) as f64 - cx, (k / w) as f64 - cy);
                (128.0 + 100.0 * (x / 1.5).tanh() * (y / 1.5).tanh()) as f32
            })
            .collect();
        let p = refine_corner(&img, w, h, Vector2::new(21.0, 18.0), 8);
        assert!((p.x - cx).abs() < 0.01 && (p.y - cy).abs() < 0.01, "{p:?}");
    }
}
