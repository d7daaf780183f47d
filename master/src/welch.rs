//! Welch-averaged auto and cross spectra of two equally long records x, y sampled at fs.
//!
//! The record is cut into segments of `nperseg` samples that overlap by half (segment m starts
//! at m * (nperseg - nperseg / 2); the samples after the last whole segment are dropped). Each
//! segment has its mean removed and is multiplied by the periodic Hann window
//! w[k] = 0.5 - 0.5 cos(2 pi k / nperseg); X_m, Y_m are the discrete Fourier transforms
//! (rustfft). For the one-sided bins k = 0 ..= nperseg / 2 at f_k = k fs / nperseg:
//!
//!   Pxx[k] = sum_m |X_m[k]|^2,   Pxy[k] = sum_m conj(X_m[k]) Y_m[k].
//!
//! These are scipy.signal.welch(x) and scipy.signal.csd(x, y) (window "hann", noverlap =
//! nperseg // 2, detrend "constant") up to one positive factor per bin (the density scaling
//! and the one-sided doubling), which cancels in every ratio of the two, such as the transfer
//! estimate H1 = Pxy / Pxx.

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

/// The summed spectra of [`spectra`] (unscaled; see the module doc).
#[derive(Clone, Debug)]
pub struct Spectra {
    /// Bin frequencies f_k = k fs / nperseg [Hz], k = 0 ..= nperseg / 2.
    pub freq: Vec<f64>,
    pub pxx: Vec<f64>,
    pub pxy: Vec<Complex64>,
    /// Samples per segment and the number of segments averaged.
    pub nperseg: usize,
    pub segments: usize,
}

/// Welch spectra of x and y with segments of `nperseg` samples (the whole record when it is
/// shorter).
pub fn spectra(x: &[f64], y: &[f64], fs: f64, nperseg: usize) -> Result<Spectra, String> {
    if x.len() != y.len() {
        return Err(format!(
            "spectra need two records of one length, not {} and {} samples",
            x.len(),
            y.len()
        ));
    }
    if !(fs > 0.0 && fs.is_finite()) {
        return Err(format!("sampling rate {fs} Hz must be a positive number"));
    }
    let n = x.len();
    let nperseg = nperseg.min(n);
    if nperseg < 4 {
        return Err(format!(
            "a record of {n} samples is too short for a spectrum (at least 4 samples)"
        ));
    }
    let step = nperseg - nperseg / 2;
    let segments = 1 + (n - nperseg) / step;
    let window: Vec<f64> = (0..nperseg)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / nperseg as f64).cos())
        .collect();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(nperseg);
    let bins = nperseg / 2 + 1;
    let mut pxx = vec![0.0; bins];
    let mut pxy = vec![Complex64::new(0.0, 0.0); bins];
    let transform = |s: &[f64]| {
        let mean = s.iter().sum::<f64>() / s.len() as f64;
        let mut buf: Vec<Complex64> = s
            .iter()
            .zip(&window)
            .map(|(v, w)| Complex64::new((v - mean) * w, 0.0))
            .collect();
        fft.process(&mut buf);
        buf
    };
    for m in 0..segments {
        let r = m * step..m * step + nperseg;
        let (fx, fy) = (transform(&x[r.clone()]), transform(&y[r]));
        for k in 0..bins {
            pxx[k] += fx[k].norm_sqr();
            pxy[k] += fx[k].conj() * fy[k];
        }
    }
    Ok(Spectra {
        freq: (0..bins).map(|k| k as f64 * fs / nperseg as f64).collect(),
        pxx,
        pxy,
        nperseg,
        segments,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_on_a_bin_puts_its_power_there_and_the_cross_spectrum_is_the_gain() {
        let (fs, n) = (64.0, 256);
        // 4 Hz is bin 4 of a 64-sample segment at 64 Hz
        let x: Vec<f64> = (0..n)
            .map(|k| (2.0 * std::f64::consts::PI * 4.0 * k as f64 / fs).sin())
            .collect();
        let y: Vec<f64> = x.iter().map(|v| -2.0 * v).collect();
        let s = spectra(&x, &y, fs, 64).unwrap();
        assert_eq!((s.nperseg, s.segments, s.freq.len()), (64, 7, 33));
        assert_eq!(s.freq[4], 4.0);
        let peak = (0..s.pxx.len())
            .max_by(|&a, &b| s.pxx[a].total_cmp(&s.pxx[b]))
            .unwrap();
        assert_eq!(peak, 4);
        // Hann leaks only into the two neighbours: |X[4]| = n/4 per segment, |X[3]| = |X[5]| = n/8
        assert!((s.pxx[4] - 7.0 * 16.0f64.powi(2)).abs() < 1e-9);
        assert!((s.pxx[3] - 7.0 * 8.0f64.powi(2)).abs() < 1e-9);
        assert!(s.pxx[8] < 1e-20);
        let h = s.pxy[4] / s.pxx[4];
        assert!((h.re + 2.0).abs() < 1e-12 && h.im.abs() < 1e-12);
    }

    #[test]
    fn bad_records_are_named() {
        assert!(spectra(&[0.0; 8], &[0.0; 7], 1.0, 4)
            .unwrap_err()
            .contains("one length"));
        assert!(spectra(&[0.0; 3], &[0.0; 3], 1.0, 4)
            .unwrap_err()
            .contains("too short"));
        assert!(spectra(&[0.0; 8], &[0.0; 8], 0.0, 4)
            .unwrap_err()
            .contains("positive"));
    }
}
