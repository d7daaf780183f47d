//! Virtual calibration by Zhang's method (docs/MODEL.md "Camera and calibration"; the seed
//! study calibrated its camera this way, with a mean reprojection error of 0.15 px).
//!
//! Z. Zhang, "A flexible new technique for camera calibration", IEEE TPAMI 22(11), 2000:
//! 1. a homography H_k per view, board plane (X, Y) -> pixels, by the normalised DLT;
//! 2. each H = [h1 h2 h3] gives h1^T B h2 = 0 and h1^T B h1 = h2^T B h2 for B = K^-T K^-1;
//!    B from the stacked constraints by SVD, then K in closed form (Zhang, appendix B; zero
//!    skew is imposed afterwards), and R_k, t_k from K^-1 H_k;
//! 3. Levenberg-Marquardt on all reprojection residuals over fx, fy, cx, cy, k1, k2, p1, p2 and
//!    every view's rotation vector and translation (the model of `intrinsics.rs`, k3 = 0).
//!
//! Pixel coordinates are pre-scaled (centred on the image, divided by its width) for the
//! linear steps, which keeps the SVDs well conditioned.

use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Point2, Point3, Rotation3, Translation3, UnitQuaternion,
    Vector3,
};
use serde::Serialize;

use crate::camera::{Camera, CameraParams};
use crate::checkerboard::{calibration_poses, detect_corners, Board};
use crate::error::CameraError;
use crate::frame::Frame;
use crate::intrinsics::Intrinsics;

/// Board corners seen in one picture.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// Corner positions on the board plane [m].
    pub board: Vec<Point2<f64>>,
    /// The same corners detected in the picture [px].
    pub image: Vec<Point2<f64>>,
}

/// Outcome of a calibration.
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationResult {
    /// Estimated intrinsics and distortion.
    pub intrinsics: Intrinsics,
    /// Mean Euclidean reprojection error over all corners [px].
    pub mean_error_px: f64,
    /// Root mean square reprojection error (OpenCV's figure) [px].
    pub rms_error_px: f64,
    /// Camera from board, per view.
    #[serde(skip)]
    pub extrinsics: Vec<Isometry3<f64>>,
    /// Levenberg-Marquardt iterations used.
    pub iterations: usize,
    /// Standard deviations of the estimated intrinsics (k3 is fixed: 0), from the least-squares
    /// fit at the solution: `s^2 (J^T J)^-1` with `s^2 = |r|^2 / (2 N - P)` the residual
    /// variance of the N corners' coordinates and P the parameters (as OpenCV's
    /// `calibrateCameraExtended` gives `stdDeviationsIntrinsics`).
    pub std_dev: Intrinsics,
}

fn homography(view: &View, norm: &Matrix3<f64>) -> Result<Matrix3<f64>, CameraError> {
    let n = view.board.len();
    if n < 4 || view.image.len() != n {
        return Err(CameraError::Calibration(format!(
            "a view needs at least 4 board/image corner pairs, got {} / {}",
            n,
            view.image.len()
        )));
    }
    // Normalise the board points too (centroid, mean distance sqrt 2).
    let c = view
        .board
        .iter()
        .map(|p| p.coords)
        .sum::<nalgebra::Vector2<f64>>()
        / n as f64;
    let s = (2.0f64).sqrt()
        / (view
            .board
            .iter()
            .map(|p| (p.coords - c).norm())
            .sum::<f64>()
            / n as f64);
    let tb = Matrix3::new(s, 0.0, -s * c.x, 0.0, s, -s * c.y, 0.0, 0.0, 1.0);
    let mut a = DMatrix::zeros(2 * n, 9);
    for k in 0..n {
        let b = tb * Vector3::new(view.board[k].x, view.board[k].y, 1.0);
        let u = norm * Vector3::new(view.image[k].x, view.image[k].y, 1.0);
        let (x, y, uu, vv) = (b.x, b.y, u.x, u.y);
        let r0 = [x, y, 1.0, 0.0, 0.0, 0.0, -uu * x, -uu * y, -uu];
        let r1 = [0.0, 0.0, 0.0, x, y, 1.0, -vv * x, -vv * y, -vv];
        for j in 0..9 {
            a[(2 * k, j)] = r0[j];
            a[(2 * k + 1, j)] = r1[j];
        }
    }
    let h = smallest_right_singular(a)?;
    let hm = Matrix3::from_row_slice(h.as_slice());
    // Back to raw board coordinates (the image side stays normalised).
    Ok(hm * tb)
}

/// Unit vector minimising |A x| (right singular vector of the smallest singular value).
fn smallest_right_singular(a: DMatrix<f64>) -> Result<DVector<f64>, CameraError> {
    let cols = a.ncols();
    // A^T A is small (9x9 or 6x6): its eigenvector of the least eigenvalue.
    let ata = a.transpose() * &a;
    let eig = nalgebra::SymmetricEigen::new(ata);
    let (k, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))
        .ok_or_else(|| CameraError::Calibration("empty system".into()))?;
    let v = eig.eigenvectors.column(k).into_owned();
    if v.len() != cols || v.iter().any(|x| !x.is_finite()) {
        return Err(CameraError::Calibration(
            "singular value decomposition failed".into(),
        ));
    }
    Ok(v)
}

fn v_ij(h: &Matrix3<f64>, i: usize, j: usize) -> [f64; 6] {
    let (hi, hj) = (h.column(i), h.column(j));
    [
        hi[0] * hj[0],
        hi[0] * hj[1] + hi[1] * hj[0],
        hi[1] * hj[1],
        hi[2] * hj[0] + hi[0] * hj[2],
        hi[2] * hj[1] + hi[1] * hj[2],
        hi[2] * hj[2],
    ]
}

/// Closed-form intrinsics (normalised pixel space) from the homographies.
fn closed_form(hs: &[Matrix3<f64>]) -> Result<Matrix3<f64>, CameraError> {
    let mut v = DMatrix::zeros(2 * hs.len(), 6);
    for (k, h) in hs.iter().enumerate() {
        let v12 = v_ij(h, 0, 1);
        let (v11, v22) = (v_ij(h, 0, 0), v_ij(h, 1, 1));
        for j in 0..6 {
            v[(2 * k, j)] = v12[j];
            v[(2 * k + 1, j)] = v11[j] - v22[j];
        }
    }
    let mut b = smallest_right_singular(v)?;
    if b[0] < 0.0 {
        b = -b;
    }
    let (b11, b12, b22, b13, b23, b33) = (b[0], b[1], b[2], b[3], b[4], b[5]);
    let den = b11 * b22 - b12 * b12;
    let v0 = (b12 * b13 - b11 * b23) / den;
    let lambda = b33 - (b13 * b13 + v0 * (b12 * b13 - b11 * b23)) / b11;
    let alpha = (lambda / b11).sqrt();
    let beta = (lambda * b11 / den).sqrt();
    let gamma = -b12 * alpha * alpha * beta / lambda;
    let u0 = gamma * v0 / beta - b13 * alpha * alpha / lambda;
    if ![alpha, beta, u0, v0].iter().all(|x| x.is_finite()) || alpha <= 0.0 || beta <= 0.0 {
        return Err(CameraError::Calibration(
            "closed-form intrinsics are not real: the views are too alike (tilt the board more)"
                .into(),
        ));
    }
    Ok(Matrix3::new(alpha, 0.0, u0, 0.0, beta, v0, 0.0, 0.0, 1.0))
}

fn extrinsic(k: &Matrix3<f64>, h: &Matrix3<f64>) -> Isometry3<f64> {
    let kinv = k.try_inverse().unwrap_or_else(Matrix3::identity);
    let mut lambda = 1.0 / (kinv * h.column(0)).norm();
    if (kinv * h.column(2))[2] * lambda < 0.0 {
        lambda = -lambda;
    }
    let r1 = kinv * h.column(0) * lambda;
    let r2 = kinv * h.column(1) * lambda;
    let t = kinv * h.column(2) * lambda;
    let r = Matrix3::from_columns(&[r1, r2, r1.cross(&r2)]);
    let svd = r.svd(true, true);
    let (u, vt) = (
        svd.u.unwrap_or_else(Matrix3::identity),
        svd.v_t.unwrap_or_else(Matrix3::identity),
    );
    let rot = Rotation3::from_matrix_unchecked(u * vt);
    Isometry3::from_parts(
        Translation3::from(t),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

const N_INTRINSIC: usize = 8;

fn unpack(x: &DVector<f64>, view: usize) -> (Intrinsics, Isometry3<f64>) {
    let k = Intrinsics {
        fx: x[0],
        fy: x[1],
        cx: x[2],
        cy: x[3],
        k1: x[4],
        k2: x[5],
        k3: 0.0,
        p1: x[6],
        p2: x[7],
    };
    let o = N_INTRINSIC + 6 * view;
    let rv = Vector3::new(x[o], x[o + 1], x[o + 2]);
    let t = Vector3::new(x[o + 3], x[o + 4], x[o + 5]);
    (
        k,
        Isometry3::from_parts(Translation3::from(t), UnitQuaternion::from_scaled_axis(rv)),
    )
}

fn residuals(x: &DVector<f64>, views: &[View]) -> DVector<f64> {
    let n: usize = views.iter().map(|v| v.board.len()).sum();
    let mut r = DVector::zeros(2 * n);
    let mut at = 0;
    for (vi, v) in views.iter().enumerate() {
        let (k, pose) = unpack(x, vi);
        for (b, m) in v.board.iter().zip(&v.image) {
            let pc = pose * Point3::new(b.x, b.y, 0.0);
            let p = k.project(&pc);
            r[at] = p.x - m.x;
            r[at + 1] = p.y - m.y;
            at += 2;
        }
    }
    r
}

/// Calibrates a `width` x `height` camera from board views (at least 3; the seed used 9).
pub fn calibrate(
    views: &[View],
    width: u32,
    height: u32,
) -> Result<CalibrationResult, CameraError> {
    if views.len() < 3 {
        return Err(CameraError::Calibration(format!(
            "Zhang's method needs at least 3 views of the board, got {}",
            views.len()
        )));
    }
    let s = width as f64;
    let norm = Matrix3::new(
        1.0 / s,
        0.0,
        -0.5,
        0.0,
        1.0 / s,
        -0.5 * height as f64 / s,
        0.0,
        0.0,
        1.0,
    );
    let hs: Vec<Matrix3<f64>> = views
        .iter()
        .map(|v| homography(v, &norm))
        .collect::<Result<_, _>>()?;
    let kn = closed_form(&hs)?;
    let denorm = norm.try_inverse().unwrap_or_else(Matrix3::identity);
    let k = denorm * kn;
    let mut x = DVector::zeros(N_INTRINSIC + 6 * views.len());
    x[0] = k[(0, 0)];
    x[1] = k[(1, 1)];
    x[2] = k[(0, 2)];
    x[3] = k[(1, 2)];
    for (vi, h) in hs.iter().enumerate() {
        let pose = extrinsic(&k, &(denorm * h));
        let o = N_INTRINSIC + 6 * vi;
        let rv = pose.rotation.scaled_axis();
        let t = pose.translation.vector;
        for j in 0..3 {
            x[o + j] = rv[j];
            x[o + 3 + j] = t[j];
        }
    }
    let iterations = levenberg_marquardt(&mut x, views);
    let r = residuals(&x, views);
    let npts = r.len() / 2;
    let mean = (0..npts)
        .map(|i| (r[2 * i].powi(2) + r[2 * i + 1].powi(2)).sqrt())
        .sum::<f64>()
        / npts as f64;
    let rms = (r.norm_squared() / npts as f64).sqrt();
    if !mean.is_finite() {
        return Err(CameraError::Calibration("refinement diverged".into()));
    }
    let intrinsics = unpack(&x, 0).0;
    Ok(CalibrationResult {
        intrinsics,
        mean_error_px: mean,
        rms_error_px: rms,
        extrinsics: (0..views.len()).map(|v| unpack(&x, v).1).collect(),
        iterations,
        std_dev: standard_deviations(&x, views, &r),
    })
}

/// The intrinsics' standard deviations at the solution `x` with residuals `r` (see
/// [`CalibrationResult::std_dev`]); NaN where `J^T J` is singular.
fn standard_deviations(x: &DVector<f64>, views: &[View], r: &DVector<f64>) -> Intrinsics {
    let j = jacobian(x, views, r);
    let dof = r.len().saturating_sub(x.len()).max(1) as f64;
    let s2 = r.norm_squared() / dof;
    let sd = match (j.transpose() * &j).try_inverse() {
        Some(inv) => (0..N_INTRINSIC)
            .map(|i| (s2 * inv[(i, i)]).sqrt())
            .collect::<Vec<_>>(),
        None => vec![f64::NAN; N_INTRINSIC],
    };
    Intrinsics {
        fx: sd[0],
        fy: sd[1],
        cx: sd[2],
        cy: sd[3],
        k1: sd[4],
        k2: sd[5],
        k3: 0.0,
        p1: sd[6],
        p2: sd[7],
    }
}

/// Forward-difference Jacobian of the residuals at `x` (`r` = residuals(x)).
fn jacobian(x: &DVector<f64>, views: &[View], r: &DVector<f64>) -> DMatrix<f64> {
    let n = x.len();
    let mut j = DMatrix::zeros(r.len(), n);
    for c in 0..n {
        let h = 1e-7 * x[c].abs().max(1e-3);
        let mut xp = x.clone();
        xp[c] += h;
        let rp = residuals(&xp, views);
        j.set_column(c, &((rp - r) / h));
    }
    j
}

/// Minimises |residuals(x)|^2 in place; returns the iterations used. Forward-difference
/// Jacobian, Marquardt's diagonal scaling.
fn levenberg_marquardt(x: &mut DVector<f64>, views: &[View]) -> usize {
    let mut r = residuals(x, views);
    let mut cost = r.norm_squared();
    let mut mu = 1e-3;
    for it in 0..200 {
        let n = x.len();
        let j = jacobian(x, views, &r);
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &r;
        let mut improved = false;
        for _ in 0..20 {
            let mut a = jtj.clone();
            for d in 0..n {
                a[(d, d)] += mu * jtj[(d, d)].max(1e-12);
            }
            let Some(step) = a.cholesky().map(|ch| ch.solve(&(-&g))) else {
                mu *= 10.0;
                continue;
            };
            let xn = &*x + &step;
            let rn = residuals(&xn, views);
            let cn = rn.norm_squared();
            if cn < cost {
                let rel = (cost - cn) / cost.max(1e-300);
                *x = xn;
                r = rn;
                cost = cn;
                mu = (mu * 0.3).max(1e-12);
                improved = true;
                if rel < 1e-12 || step.norm() < 1e-12 {
                    return it + 1;
                }
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            return it + 1;
        }
    }
    200
}

/// Renders the board in the nine [`calibration_poses`] with a camera of `params`, detects the
/// corners and calibrates. Returns the result and the pictures (for a PNG dump or OpenCV).
pub fn virtual_calibration(
    params: &CameraParams,
    board: &Board,
) -> Result<(CalibrationResult, Vec<Frame>), CameraError> {
    let mut p = params.clone();
    p.window = None;
    let target = p.position()
        + p.camera_from_world.inverse_transform_vector(&Vector3::new(
            0.0,
            0.0,
            crate::camera::SEED_DISTANCE_M,
        ));
    let mut camera = Camera::new(p)?;
    let mut views = Vec::new();
    let mut frames = Vec::new();
    for (k, pose) in calibration_poses(target).iter().enumerate() {
        let frame = camera.render(&[board.scene_box(pose)])?.clone();
        let image = detect_corners(&frame, board)
            .map_err(|e| CameraError::Calibration(format!("view {k}: {e}")))?;
        views.push(View {
            board: board.corners(),
            image,
        });
        frames.push(frame);
    }
    let result = calibrate(&views, params.width, params.height)?;
    Ok((result, frames))
}

/// The smallest sensor [px] that holds the checkerboard in all nine [`calibration_poses`] at
/// the seed distance.
pub const BOARD_SENSOR: [u32; 2] = [640, 480];

/// The virtual calibration of the seed camera of a `width` x `height` px sensor. The seed lens
/// is the same at every sensor size with the principal point at the centre, so a sensor
/// smaller than [`BOARD_SENSOR`] (where the board's poses do not fit) is the centred crop of
/// one that large: that one is calibrated and the principal point moved by the crop's origin,
/// `c' = c - ((W0 - W) / 2, (H0 - H) / 2)` (the distortion, in normalised coordinates, stays).
pub fn virtual_calibration_seed(width: u32, height: u32) -> Result<CalibrationResult, CameraError> {
    let full = [width.max(BOARD_SENSOR[0]), height.max(BOARD_SENSOR[1])];
    if (full[0] - width) & 1 == 1 || (full[1] - height) & 1 == 1 {
        return Err(CameraError::Parameter {
            name: "width/height",
            cause: format!(
                "a {width} x {height} px sensor is not a centred whole-pixel crop of the {} x {} px \
                 one the checkerboard is calibrated on: give an even width and height",
                full[0], full[1]
            ),
        });
    }
    let params = CameraParams::seed(full[0], full[1], Point3::origin());
    let (mut r, _) = virtual_calibration(&params, &Board::default())?;
    r.intrinsics.cx -= ((full[0] - width) / 2) as f64;
    r.intrinsics.cy -= ((full[1] - height) / 2) as f64;
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact synthetic corners: the method must recover the camera to numerical precision.
    #[test]
    fn zhang_recovers_a_known_camera_from_exact_points() {
        let truth = Intrinsics {
            p1: 0.0005,
            p2: -0.0003,
            ..Intrinsics::seed(640, 480)
        };
        let board = Board::default();
        let cam_from_world = crate::camera::facing_minus_z(Point3::new(0.0, 0.0, 0.375));
        let views: Vec<View> = calibration_poses(Point3::origin())
            .iter()
            .map(|pose| View {
                board: board.corners(),
                image: board
                    .corners()
                    .iter()
                    .map(|c| truth.project(&(cam_from_world * pose * Point3::new(c.x, c.y, 0.0))))
                    .collect(),
            })
            .collect();
        let res = calibrate(&views, 640, 480).expect("calibrates");
        let k = res.intrinsics;
        assert!(res.mean_error_px < 1e-6, "{res:?}");
        assert!(
            (k.fx - truth.fx).abs() < 1e-3 && (k.fy - truth.fy).abs() < 1e-3,
            "{k:?}"
        );
        assert!(
            (k.cx - truth.cx).abs() < 1e-3 && (k.cy - truth.cy).abs() < 1e-3,
            "{k:?}"
        );
        assert!(
            (k.k1 - truth.k1).abs() < 1e-4 && (k.k2 - truth.k2).abs() < 1e-3,
            "{k:?}"
        );
    }

    #[test]
    fn too_few_views_is_an_error() {
        let v = View {
            board: Board::default().corners(),
            image: Board::default().corners(),
        };
        let e = calibrate(&[v.clone(), v], 640, 480).unwrap_err();
        assert!(e.to_string().contains("at least 3 views"), "{e}");
    }

    fn front_views(n: usize) -> Vec<View> {
        let truth = Intrinsics::seed(640, 480);
        let board = Board::default();
        let cam_from_world = crate::camera::facing_minus_z(Point3::new(0.0, 0.0, 0.375));
        let pose = calibration_poses(Point3::origin())[0];
        let image = board
            .corners()
            .iter()
            .map(|c| truth.project(&(cam_from_world * pose * Point3::new(c.x, c.y, 0.0))))
            .collect();
        vec![
            View {
                board: board.corners(),
                image,
            };
            n
        ]
    }

    /// A view with fewer than 4 corners, or with as many image as board corners missing one,
    /// is refused naming both counts.
    #[test]
    fn a_view_without_four_corner_pairs_is_an_error_naming_the_counts() {
        let mut v = front_views(3);
        v[1].board.truncate(3);
        v[1].image.truncate(3);
        let e = calibrate(&v, 640, 480).unwrap_err().to_string();
        assert!(
            e.contains("at least 4 board/image corner pairs, got 3 / 3"),
            "{e}"
        );
        let mut v = front_views(3);
        v[2].image.pop();
        let e = calibrate(&v, 640, 480).unwrap_err().to_string();
        assert!(e.contains("got 9 / 8"), "{e}");
    }

    /// Three pictures of the board in one pose say nothing of the focal length: refused with
    /// the remedy (tilt the board), not a camera.
    #[test]
    fn views_all_alike_are_an_error_with_the_remedy() {
        let e = calibrate(&front_views(3), 640, 480)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("too alike") && e.contains("tilt the board"),
            "{e}"
        );
    }

    /// A picture without the board: no corner-like feature (a black frame) or too few of the
    /// inner corners (a frame of one edge).
    #[test]
    fn a_picture_without_the_board_is_an_error() {
        let (w, h) = (64u32, 48u32);
        let frame = |f: &dyn Fn(u32, u32) -> u8| {
            let pixels = (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .map(|(x, y)| f(x, y))
                .collect();
            Frame::full(w, h, pixels)
        };
        let board = Board::default();
        let e = detect_corners(&frame(&|_, _| 0), &board)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no corner-like feature"), "{e}");
        let e = detect_corners(
            &frame(&|x, y| if x < 32 && y < 24 { 255 } else { 0 }),
            &board,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("inner corners (is the whole inner grid in the picture?)"),
            "{e}"
        );
    }
}
