//! Sampling of an 8-bit frame between pixels for the inverse-compositional tracker: bilinear
//! (2 x 2 pixels) or Keys' cubic convolution (4 x 4 pixels, a = -0.5).

use std::ops::{Add, Mul, Neg, Sub};

/// Sampling of the new frame between pixels. Both have the same phase error (a shift of
/// about 0.01 px, periodic in the sub-pixel position, for the speckle's spectrum); the half-pixel
/// template grid cancels its first harmonic (see `inverse_compositional`), so bilinear is the default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// 2 x 2 pixels.
    #[default]
    Bilinear,
    /// 4 x 4 pixels, Keys' cubic convolution (better magnitude response, twice the cost).
    Bicubic,
}

/// Bilinear sample of an 8-bit buffer of row length `fw` at (x, y), x, y >= 0 inside.
#[inline(always)]
pub(super) fn bilinear(px: &[u8], fw: usize, x: f32, y: f32) -> f32 {
    let (x0, y0) = (x as usize, y as usize);
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let i = y0 * fw + x0;
    let q = &px[i..i + fw + 2];
    let (a, b) = (q[0] as f32, q[1] as f32);
    let (c, d) = (q[fw] as f32, q[fw + 1] as f32);
    let top = a + fx * (b - a);
    let bottom = c + fx * (d - c);
    top + fy * (bottom - top)
}

/// Keys' cubic convolution weights (a = -0.5) for the 4 taps around a fraction t in [0, 1):
/// `((-t^3 + 2 t^2 - t), (3 t^3 - 5 t^2 + 2), (-3 t^3 + 4 t^2 + t), (t^3 - t^2)) / 2`.
#[inline(always)]
pub(crate) fn keys<T>(t: T) -> [T; 4]
where
    T: Copy + From<f32> + Mul<Output = T> + Add<Output = T> + Sub<Output = T> + Neg<Output = T>,
{
    let c = |v: f32| T::from(v);
    let t2 = t * t;
    let t3 = t2 * t;
    [
        c(0.5) * (-t3 + c(2.0) * t2 - t),
        c(0.5) * (c(3.0) * t3 - c(5.0) * t2 + c(2.0)),
        c(0.5) * (-(c(3.0) * t3) + c(4.0) * t2 + t),
        c(0.5) * (t3 - t2),
    ]
}

/// Bicubic (Keys) sample at (x, y), x, y >= 1 and 2 px inside the far edges.
#[inline(always)]
pub(super) fn bicubic(px: &[u8], fw: usize, x: f32, y: f32) -> f32 {
    let (x0, y0) = (x as usize, y as usize);
    let (wx, wy) = (keys(x - x0 as f32), keys(y - y0 as f32));
    let i = (y0 - 1) * fw + x0 - 1;
    let q = &px[i..i + 3 * fw + 4];
    let mut v = 0.0;
    for (r, wyr) in wy.iter().enumerate() {
        let row = &q[r * fw..r * fw + 4];
        v += wyr
            * (wx[0] * row[0] as f32
                + wx[1] * row[1] as f32
                + wx[2] * row[2] as f32
                + wx[3] * row[3] as f32);
    }
    v
}
