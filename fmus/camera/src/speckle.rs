//! Speckle pattern of the coupler face (docs/MODEL.md "Camera and calibration"; labs paint such
//! a speckle on the face they film), made as a seamlessly tiling, band-limited random field.
//!
//! White noise on an N x N periodic grid is blurred by a Gaussian of `sigma` texels (wrapping
//! at the edges, so the tile repeats without seams), then mapped linearly so that +/- 2.5
//! standard deviations span 0..255. A Gaussian blur of sigma s has the spectrum
//! exp(-2 pi^2 s^2 f^2): with s = 3 texels of 0.2 mm (1.5 px at 0.406 mm/px) the content at the
//! camera's Nyquist frequency (0.5 cycle/px) is below 1e-4, so pixel sampling does not alias
//! and sub-pixel motion changes the image smoothly; bilinear sampling of the level-0 tile needs
//! no mip-mapping at the working distance.

/// Parameters of the speckle texture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeckleParams {
    /// Texels along each side of the square tile (power of two).
    pub tile_texels: u32,
    /// Size of one texel on the surface [m].
    pub texel_m: f64,
    /// Gaussian blur of the white noise [texels].
    pub sigma_texels: f64,
    /// Seed of the pseudo-random noise.
    pub seed: u64,
}

impl Default for SpeckleParams {
    fn default() -> Self {
        Self {
            tile_texels: 512,
            texel_m: 0.2e-3,
            sigma_texels: 3.0,
            seed: 20240607,
        }
    }
}

/// splitmix64: a tiny, well-mixed 64-bit generator (enough for a texture).
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Periodic 1-D Gaussian blur of each row of an n x n image, written transposed.
fn blur_rows_transposed(src: &[f64], n: usize, kernel: &[f64]) -> Vec<f64> {
    let r = kernel.len() / 2;
    let mut dst = vec![0.0; n * n];
    for y in 0..n {
        let row = &src[y * n..(y + 1) * n];
        for x in 0..n {
            let mut acc = 0.0;
            for (k, w) in kernel.iter().enumerate() {
                acc += w * row[(x + n + k - r) % n];
            }
            dst[x * n + y] = acc;
        }
    }
    dst
}

/// The tile, `tile_texels` x `tile_texels` bytes, row-major.
pub fn speckle_tile(p: &SpeckleParams) -> Vec<u8> {
    let n = p.tile_texels as usize;
    let mut state = p.seed;
    // Uniform noise in -0.5..0.5 (its blur is Gaussian by the central limit theorem).
    let noise: Vec<f64> = (0..n * n)
        .map(|_| (splitmix64(&mut state) >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        .collect();
    let r = (4.0 * p.sigma_texels).ceil() as i64;
    let mut kernel: Vec<f64> = (-r..=r)
        .map(|k| (-(k as f64).powi(2) / (2.0 * p.sigma_texels.powi(2))).exp())
        .collect();
    let sum: f64 = kernel.iter().sum();
    kernel.iter_mut().for_each(|w| *w /= sum);
    let field = blur_rows_transposed(&blur_rows_transposed(&noise, n, &kernel), n, &kernel);
    let mean = field.iter().sum::<f64>() / field.len() as f64;
    let std = (field.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / field.len() as f64).sqrt();
    let level0: Vec<u8> = field
        .iter()
        .map(|v| {
            (((v - mean) / (5.0 * std) + 0.5) * 255.0)
                .round()
                .clamp(0.0, 255.0) as u8
        })
        .collect();
    level0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speckle_has_contrast_and_is_band_limited() {
        let p = SpeckleParams {
            tile_texels: 64,
            ..Default::default()
        };
        let l0 = &speckle_tile(&p);
        assert_eq!(l0.len(), 64 * 64);
        let mean = l0.iter().map(|&b| b as f64).sum::<f64>() / l0.len() as f64;
        let std =
            (l0.iter().map(|&b| (b as f64 - mean).powi(2)).sum::<f64>() / l0.len() as f64).sqrt();
        assert!((mean - 127.5).abs() < 3.0, "mean {mean}");
        assert!((std - 51.0).abs() < 3.0, "std {std}");
        // Band-limited: neighbouring texels are strongly correlated (Gaussian blur of 3 texels
        // gives a correlation of exp(-1 / (4 * 9)) = 0.97 at one texel).
        let corr: f64 = (0..64 * 63)
            .map(|i| (l0[i] as f64 - mean) * (l0[i + 1] as f64 - mean))
            .sum::<f64>()
            / (64.0 * 63.0 * std * std);
        assert!(corr > 0.9, "correlation {corr}");
    }
}
