//! Pinhole camera with Brown-Conrady lens distortion (docs/MODEL.md "Camera and calibration":
//! the seed study's f = 923.365 / 923.802 px, skew 0, radial distortion -0.008 / 0.074,
//! tangential 0, principal point at the image centre).
//!
//! The model is OpenCV's (and the renderer's vertex shader implements the very same lines):
//! a point (X, Y, Z) in camera coordinates (x right, y down, z forward, metres) projects to the
//! normalised coordinates x = X / Z, y = Y / Z; with r^2 = x^2 + y^2
//!
//! ```text
//! radial = 1 + k1 r^2 + k2 r^4 + k3 r^6
//! x_d    = x radial + 2 p1 x y + p2 (r^2 + 2 x^2)
//! y_d    = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y
//! u      = fx x_d + cx,   v = fy y_d + cy          [px]
//! ```
//!
//! Pixel coordinates follow OpenCV: the centre of pixel (i, j) is (u, v) = (i, j), so the
//! image centre of a W x H image is ((W - 1) / 2, (H - 1) / 2).

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

/// Camera intrinsics and Brown-Conrady distortion coefficients.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Focal length along x [px].
    pub fx: f64,
    /// Focal length along y [px].
    pub fy: f64,
    /// Principal point, x [px] (pixel-centre convention).
    pub cx: f64,
    /// Principal point, y [px].
    pub cy: f64,
    /// Radial distortion coefficients.
    pub k1: f64,
    /// Second radial coefficient.
    pub k2: f64,
    /// Third radial coefficient (0 in the seed study; kept for OpenCV compatibility).
    pub k3: f64,
    /// Tangential distortion coefficients.
    pub p1: f64,
    /// Second tangential coefficient.
    pub p2: f64,
}

/// Seed study's focal length along x [px].
pub const SEED_FX: f64 = 923.365;
/// Seed study's focal length along y [px].
pub const SEED_FY: f64 = 923.802;
/// Seed study's first radial distortion coefficient.
pub const SEED_K1: f64 = -0.008;
/// Seed study's second radial distortion coefficient.
pub const SEED_K2: f64 = 0.074;

impl Intrinsics {
    /// The seed study's camera for a `width` x `height` image, principal point at its centre.
    pub fn seed(width: u32, height: u32) -> Self {
        Self {
            fx: SEED_FX,
            fy: SEED_FY,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
            k1: SEED_K1,
            k2: SEED_K2,
            k3: 0.0,
            p1: 0.0,
            p2: 0.0,
        }
    }

    /// Checks that every coefficient is finite and the focal lengths are positive.
    pub fn validate(&self) -> Result<(), String> {
        let all = [
            self.fx, self.fy, self.cx, self.cy, self.k1, self.k2, self.k3, self.p1, self.p2,
        ];
        if all.iter().any(|v| !v.is_finite()) {
            return Err(format!("intrinsics have a non-finite value: {self:?}"));
        }
        if self.fx <= 0.0 || self.fy <= 0.0 {
            return Err(format!(
                "focal lengths must be positive, got fx = {}, fy = {}",
                self.fx, self.fy
            ));
        }
        Ok(())
    }

    /// Applies the lens distortion to normalised coordinates (x, y) -> (x_d, y_d).
    pub fn distort(&self, n: Vector2<f64>) -> Vector2<f64> {
        let (x, y) = (n.x, n.y);
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        Vector2::new(
            x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x),
            y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y,
        )
    }

    /// Projects a point in camera coordinates (metres, z forward) to pixels.
    pub fn project(&self, p: &nalgebra::Point3<f64>) -> Point2<f64> {
        let d = self.distort(Vector2::new(p.x / p.z, p.y / p.z));
        Point2::new(self.fx * d.x + self.cx, self.fy * d.y + self.cy)
    }

    /// Pixel -> undistorted normalised coordinates, inverting the distortion by Newton's method
    /// (converges to 1e-14 in a few steps for the seed's mild lens).
    pub fn undistort(&self, px: Point2<f64>) -> Vector2<f64> {
        let target = Vector2::new((px.x - self.cx) / self.fx, (px.y - self.cy) / self.fy);
        let mut n = target;
        for _ in 0..20 {
            let residual = self.distort(n) - target;
            if residual.norm() < 1e-15 {
                break;
            }
            let j = self.distortion_jacobian(n);
            match j.try_inverse() {
                Some(inv) => n -= inv * residual,
                None => break,
            }
        }
        n
    }

    /// d(x_d, y_d) / d(x, y).
    fn distortion_jacobian(&self, n: Vector2<f64>) -> nalgebra::Matrix2<f64> {
        let (x, y) = (n.x, n.y);
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        // d radial / d r2
        let dr = self.k1 + r2 * (2.0 * self.k2 + 3.0 * r2 * self.k3);
        let dxdx = radial + x * dr * 2.0 * x + 2.0 * self.p1 * y + self.p2 * 6.0 * x;
        let dxdy = x * dr * 2.0 * y + 2.0 * self.p1 * x + self.p2 * 2.0 * y;
        let dydx = y * dr * 2.0 * x + self.p1 * 2.0 * x + 2.0 * self.p2 * y;
        let dydy = radial + y * dr * 2.0 * y + self.p1 * 6.0 * y + 2.0 * self.p2 * x;
        nalgebra::Matrix2::new(dxdx, dxdy, dydx, dydy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undistort_inverts_project() {
        let k = Intrinsics {
            p1: 0.001,
            p2: -0.002,
            k3: 0.01,
            ..Intrinsics::seed(640, 480)
        };
        for &(x, y) in &[(0.0, 0.0), (0.3, -0.2), (-0.35, 0.26), (0.1, 0.05)] {
            let p = nalgebra::Point3::new(x * 0.375, y * 0.375, 0.375);
            let px = k.project(&p);
            let n = k.undistort(px);
            assert!(
                (n.x - x).abs() < 1e-12 && (n.y - y).abs() < 1e-12,
                "{n:?} vs {x} {y}"
            );
        }
    }

    #[test]
    fn seed_principal_point_is_image_centre() {
        let k = Intrinsics::seed(640, 480);
        assert_eq!((k.cx, k.cy), (319.5, 239.5));
        let c = k.project(&nalgebra::Point3::new(0.0, 0.0, 1.0));
        assert_eq!((c.x, c.y), (319.5, 239.5));
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let k = Intrinsics {
            p1: 0.003,
            p2: -0.001,
            k3: 0.02,
            ..Intrinsics::seed(640, 480)
        };
        let n = Vector2::new(0.21, -0.17);
        let j = k.distortion_jacobian(n);
        let h = 1e-7;
        for c in 0..2 {
            let mut e = Vector2::zeros();
            e[c] = h;
            let fd = (k.distort(n + e) - k.distort(n - e)) / (2.0 * h);
            assert!((fd - j.column(c)).norm() < 1e-8, "{fd} vs {}", j.column(c));
        }
    }
}
