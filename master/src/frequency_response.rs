//! The frequency-domain tracking indicator of an actuator: how the measured stroke y follows
//! the target stroke x, frequency by frequency.
//!
//! - Alignment first: y is advanced by the lag r (samples) of the J1 cross-correlation peak
//!   (crate::indices::delay_samples), both records cut to their common part, and the delay
//!   put back as a factor: H1(f) = H1_aligned(f) exp(-2 pi i f r / fs). A gross delay inside
//!   each Welch segment biases the phase of the estimate (the window weights x and the delayed
//!   y differently); aligning leaves only the residual delay inside the segments.
//! - Transfer estimate H1(f) = Pxy(f) / Pxx(f) from Welch-averaged spectra (crate::welch) with
//!   segments of [`SEGMENT_S`] seconds (round(SEGMENT_S fs) samples, the whole record when it
//!   is shorter), fs being the run's sampling rate.
//! - Amplitude ratio |H1|, phase phi = arg H1 [deg], equivalent time delay
//!   tau(f) = -phi(f) / (2 pi f) [ms], positive when y lags x. The aligned phase is unwrapped
//!   outwards from the dominant frequency, where it is taken in (-180, 180] degrees, and
//!   -2 pi f r / fs added.
//! - Only bins k >= [`FIRST_BIN`] count: the Hann main lobe of bin 1 reaches 0 Hz, where each
//!   segment's mean was removed, so bin 1 mixes the phase of frequencies from 0 to 2 bins.
//!   Dominant frequency: the counted bin where Pxx is largest. Band: from the lowest to the
//!   highest counted bin with Pxx >= [`BAND_FRACTION`] of that largest value (where the target
//!   has energy).
//! - Frequency evaluation index (Guo et al.; docs/frequency_domain.md): the power-weighted mean
//!   of H1 over the band, FEI = sum Pxy / sum Pxx, at the power-weighted frequency
//!   f_eq = sum Pxx f / sum Pxx; its amplitude |FEI|, phase arg FEI and delay
//!   -arg FEI / (2 pi f_eq).

use std::f64::consts::PI;

use serde::Serialize;

use crate::indices::{delay_samples, MAX_LAG_S};
use crate::welch;

/// Welch segment length [s].
pub const SEGMENT_S: f64 = 4.0;
/// The band holds the bins whose target power is at least this fraction of the largest (-20 dB).
pub const BAND_FRACTION: f64 = 0.01;
/// The lowest bin the dominant frequency and the band may take (f = 2 fs / segment length).
pub const FIRST_BIN: usize = 2;

/// H1 of measured over target, bin by bin (see the module doc).
#[derive(Clone, Debug)]
pub struct Response {
    pub freq: Vec<f64>,
    /// Target power per bin (Welch sum, unscaled).
    pub power: Vec<f64>,
    pub amplitude: Vec<f64>,
    /// Unwrapped phase [deg].
    pub phase_deg: Vec<f64>,
    /// Equivalent delay -phase / (2 pi f) [ms] (NaN at f = 0).
    pub delay_ms: Vec<f64>,
    /// Bin of the dominant frequency, first and last bin of the band.
    pub dominant: usize,
    pub band: (usize, usize),
    /// The frequency evaluation index over the band and its frequency f_eq.
    pub fei: rustfft::num_complex::Complex64,
    pub equivalent_hz: f64,
    pub nperseg: usize,
    pub segments: usize,
    /// The alignment lag r [samples].
    pub lag: i64,
}

/// The indicator of one actuator as indices.json lists it (NaN, written `null`, where the target
/// has no power).
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Indicator {
    #[serde(deserialize_with = "crate::indices::nan_value")]
    pub dominant_hz: f64,
    #[serde(deserialize_with = "crate::indices::nan_value")]
    pub amplitude: f64,
    #[serde(deserialize_with = "crate::indices::nan_value")]
    pub phase_deg: f64,
    #[serde(deserialize_with = "crate::indices::nan_value")]
    pub delay_ms: f64,
    #[serde(deserialize_with = "crate::indices::nan_list")]
    pub band_hz: Vec<f64>,
    /// Smallest and largest equivalent delay across the band [ms].
    #[serde(deserialize_with = "crate::indices::nan_list")]
    pub band_delay_ms: Vec<f64>,
    #[serde(deserialize_with = "crate::indices::nan_value")]
    pub fei_amplitude: f64,
    #[serde(deserialize_with = "crate::indices::nan_value")]
    pub fei_phase_deg: f64,
    #[serde(deserialize_with = "crate::indices::nan_value")]
    pub fei_delay_ms: f64,
    #[serde(deserialize_with = "crate::indices::nan_value")]
    pub equivalent_hz: f64,
    pub segment_samples: usize,
    pub segments: usize,
}

/// Estimate H1 of `measured` over `target` sampled at `fs`; None when the target has no power
/// in the counted bins.
pub fn estimate(target: &[f64], measured: &[f64], fs: f64) -> Result<Option<Response>, String> {
    let nperseg = (SEGMENT_S * fs).round().max(4.0) as usize;
    if target.len() != measured.len() {
        return Err(format!(
            "target and measured records differ in length ({} and {} samples)",
            target.len(),
            measured.len()
        ));
    }
    let lag = delay_samples(target, measured, (MAX_LAG_S * fs).round() as usize).unwrap_or(0);
    let shift = lag.unsigned_abs() as usize;
    let (x, y) = if lag >= 0 {
        (&target[..target.len() - shift], &measured[shift..])
    } else {
        (&target[shift..], &measured[..measured.len() - shift])
    };
    let s = welch::spectra(x, y, fs, nperseg)?;
    // the delay taken out by the alignment, as a phase per bin [rad]
    let turn = |k: usize| -2.0 * PI * s.freq[k] * lag as f64 / fs;
    let bins = s.freq.len();
    let dominant = (FIRST_BIN..bins).max_by(|&a, &b| s.pxx[a].total_cmp(&s.pxx[b]));
    let Some(dominant) = dominant.filter(|&k| s.pxx[k] > 0.0) else {
        return Ok(None);
    };
    let floor = BAND_FRACTION * s.pxx[dominant];
    let lo = (FIRST_BIN..bins)
        .find(|&k| s.pxx[k] >= floor)
        .unwrap_or(dominant);
    let hi = (FIRST_BIN..bins)
        .rev()
        .find(|&k| s.pxx[k] >= floor)
        .unwrap_or(dominant);
    let h: Vec<_> = (0..bins)
        .map(|k| {
            if s.pxx[k] > 0.0 {
                s.pxy[k] / s.pxx[k]
            } else {
                rustfft::num_complex::Complex64::new(f64::NAN, f64::NAN)
            }
        })
        .collect();
    let wrapped: Vec<f64> = h.iter().map(|z| z.arg()).collect();
    let phase: Vec<f64> = unwrap_from(&wrapped, dominant)
        .iter()
        .enumerate()
        .map(|(k, p)| p + turn(k))
        .collect();
    let fei = (lo..=hi)
        .map(|k| s.pxy[k] * rustfft::num_complex::Complex64::from_polar(1.0, turn(k)))
        .sum::<rustfft::num_complex::Complex64>()
        / (lo..=hi).map(|k| s.pxx[k]).sum::<f64>();
    let equivalent_hz = (lo..=hi).map(|k| s.pxx[k] * s.freq[k]).sum::<f64>()
        / (lo..=hi).map(|k| s.pxx[k]).sum::<f64>();
    Ok(Some(Response {
        amplitude: h.iter().map(|z| z.norm()).collect(),
        phase_deg: phase.iter().map(|p| p.to_degrees()).collect(),
        delay_ms: phase
            .iter()
            .zip(&s.freq)
            .map(|(p, f)| delay_ms(*p, *f))
            .collect(),
        freq: s.freq,
        power: s.pxx,
        dominant,
        band: (lo, hi),
        fei,
        equivalent_hz,
        nperseg: s.nperseg,
        segments: s.segments,
        lag,
    }))
}

/// tau = -phi / (2 pi f) in ms for a phase phi [rad] at f [Hz] (NaN at f = 0).
fn delay_ms(phase: f64, f: f64) -> f64 {
    if f > 0.0 {
        -phase / (2.0 * PI * f) * 1000.0
    } else {
        f64::NAN
    }
}

/// Unwrap a phase [rad] outwards from bin `anchor` (kept as is): each neighbour moves by a whole
/// number of turns to lie within half a turn of the bin before it. NaN bins stay NaN and are
/// skipped.
fn unwrap_from(wrapped: &[f64], anchor: usize) -> Vec<f64> {
    let mut out = wrapped.to_vec();
    let step = |prev: f64, p: f64| {
        if p.is_nan() || prev.is_nan() {
            p
        } else {
            p - 2.0 * PI * ((p - prev) / (2.0 * PI)).round()
        }
    };
    let mut prev = out[anchor];
    for v in out.iter_mut().skip(anchor + 1) {
        *v = step(prev, *v);
        if !v.is_nan() {
            prev = *v;
        }
    }
    prev = out[anchor];
    for v in out[..anchor].iter_mut().rev() {
        *v = step(prev, *v);
        if !v.is_nan() {
            prev = *v;
        }
    }
    out
}

impl Response {
    /// The values indices.json keeps (see [`Indicator`]).
    pub fn indicator(&self) -> Indicator {
        let d = self.dominant;
        let (lo, hi) = self.band;
        let band = &self.delay_ms[lo..=hi];
        let fei_phase = self.fei.arg();
        Indicator {
            dominant_hz: self.freq[d],
            amplitude: self.amplitude[d],
            phase_deg: self.phase_deg[d],
            delay_ms: self.delay_ms[d],
            band_hz: vec![self.freq[lo], self.freq[hi]],
            band_delay_ms: vec![
                band.iter().copied().fold(f64::INFINITY, f64::min),
                band.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ],
            fei_amplitude: self.fei.norm(),
            fei_phase_deg: fei_phase.to_degrees(),
            fei_delay_ms: delay_ms(fei_phase, self.equivalent_hz),
            equivalent_hz: self.equivalent_hz,
            segment_samples: self.nperseg,
            segments: self.segments,
        }
    }
}

impl Indicator {
    /// The indicator of a target without power: every value NaN.
    pub fn none() -> Indicator {
        Indicator {
            dominant_hz: f64::NAN,
            amplitude: f64::NAN,
            phase_deg: f64::NAN,
            delay_ms: f64::NAN,
            band_hz: vec![f64::NAN; 2],
            band_delay_ms: vec![f64::NAN; 2],
            fei_amplitude: f64::NAN,
            fei_phase_deg: f64::NAN,
            fei_delay_ms: f64::NAN,
            equivalent_hz: f64::NAN,
            segment_samples: 0,
            segments: 0,
        }
    }
}

/// The indicator of each actuator ([actuator 1, actuator 2]: target vs measured stroke, the
/// signals of J1, crate::index_sources) of a run sampled at `fs`.
pub fn evaluate(s: &crate::index_sources::Signals, fs: f64) -> Result<Vec<Indicator>, String> {
    use crate::vmarths::col::MEAS;
    s.target
        .iter()
        .zip(&s.meas)
        .zip(MEAS)
        .map(|((t, m), name)| {
            let r = estimate(t, m, fs)
                .map_err(|e| format!("frequency response of {name} over its target: {e}"))?;
            Ok(r.map_or_else(Indicator::none, |r| r.indicator()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic broadband target: pseudo-random samples (a linear congruential
    /// generator) through two first-order low-pass filters at 10 Hz, so that every bin below
    /// about 30 Hz carries power of its own, under a taper that starts and ends at zero like a
    /// ground-motion record.
    fn target(n: usize, fs: f64) -> Vec<f64> {
        let alpha = 1.0 - (-2.0 * PI * 10.0 / fs).exp();
        let (mut state, mut a, mut b) = (12345u64, 0.0, 0.0);
        (0..n)
            .map(|k| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let white = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                a += alpha * (white - a);
                b += alpha * (a - b);
                b * (PI * k as f64 / (n - 1) as f64).sin()
            })
            .collect()
    }

    fn delayed(x: &[f64], d: usize) -> Vec<f64> {
        (0..x.len())
            .map(|k| if k >= d { x[k - d] } else { 0.0 })
            .collect()
    }

    #[test]
    fn a_pure_three_sample_delay_is_2_93_ms_at_every_frequency_of_the_band() {
        for fs in [1024.0, 2048.0] {
            let x = target((40.0 * fs) as usize, fs);
            let r = estimate(&x, &delayed(&x, 3), fs).unwrap().unwrap();
            let want = 3.0 / fs * 1000.0;
            let (lo, hi) = r.band;
            assert!(
                r.freq[lo] <= 0.75 && r.freq[hi] >= 19.0,
                "{:?}",
                (r.freq[lo], r.freq[hi])
            );
            for k in lo..=hi {
                assert!(
                    (r.delay_ms[k] - want).abs() < 0.01 * want,
                    "{} Hz: {} ms",
                    r.freq[k],
                    r.delay_ms[k]
                );
                assert!((r.amplitude[k] - 1.0).abs() < 0.01, "{}", r.amplitude[k]);
            }
            let i = r.indicator();
            assert!((i.delay_ms - want).abs() < 0.01 * want);
            assert!((i.fei_delay_ms - want).abs() < 0.01 * want);
            assert!((i.fei_amplitude - 1.0).abs() < 0.01);
            assert_eq!(i.segment_samples, (4.0 * fs) as usize);
        }
        // 2.93 ms is 3 samples at 1024 Hz
        assert!((3.0f64 / 1024.0 * 1000.0 - 2.93).abs() < 0.005);
    }

    #[test]
    fn half_a_sample_more_is_a_linear_phase_the_alignment_does_not_remove() {
        // y[k] = (x[k-3] + x[k-4]) / 2: H = cos(pi f / fs) exp(-2 pi i f 3.5 / fs), a phase
        // delay of exactly 3.5 samples at every frequency
        let fs = 1024.0;
        let x = target(40 * 1024, fs);
        let (a, b) = (delayed(&x, 3), delayed(&x, 4));
        let y: Vec<f64> = a.iter().zip(&b).map(|(p, q)| 0.5 * (p + q)).collect();
        let r = estimate(&x, &y, fs).unwrap().unwrap();
        let want = 3.5 / fs * 1000.0;
        for k in r.band.0..=r.band.1 {
            assert!(
                (r.delay_ms[k] - want).abs() < 0.01 * want,
                "{} Hz: {} ms",
                r.freq[k],
                r.delay_ms[k]
            );
            let gain = (PI * r.freq[k] / fs).cos();
            assert!((r.amplitude[k] - gain).abs() < 0.01 * gain);
        }
    }

    #[test]
    fn a_gain_of_0_9_is_0_9_without_phase() {
        let fs = 1024.0;
        let x = target(30 * 1024, fs);
        let y: Vec<f64> = x.iter().map(|v| 0.9 * v).collect();
        let r = estimate(&x, &y, fs).unwrap().unwrap();
        let i = r.indicator();
        for v in [i.amplitude, i.fei_amplitude] {
            assert!((v - 0.9).abs() < 0.009, "{v}");
        }
        assert!(i.phase_deg.abs() < 1e-9 && i.fei_delay_ms.abs() < 1e-9);
        assert!(r.amplitude[r.band.0..=r.band.1]
            .iter()
            .all(|a| (a - 0.9).abs() < 1e-9));
    }

    #[test]
    fn the_dominant_frequency_is_the_strongest_sine() {
        let fs = 1024.0;
        let n = 20 * 1024;
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 / fs;
                (2.0 * PI * 1.5 * t).sin() + 0.2 * (2.0 * PI * 6.0 * t).sin()
            })
            .collect();
        let r = estimate(&x, &delayed(&x, 10), fs).unwrap().unwrap();
        let i = r.indicator();
        assert_eq!(i.dominant_hz, 1.5);
        // 10 samples at 1024 Hz
        assert!(
            (i.delay_ms - 9.765625).abs() < 0.01 * 9.765625,
            "{}",
            i.delay_ms
        );
        // the 6 Hz line carries 4 % of the power: inside the -20 dB band
        assert!(i.band_hz[1] >= 6.0, "{:?}", i.band_hz);
    }

    #[test]
    fn unwrapping_starts_at_the_anchor_and_removes_whole_turns() {
        let steps: Vec<f64> = (0..8).map(|k| -(k as f64)).collect();
        let wrapped: Vec<f64> = steps
            .iter()
            .map(|p| (p + PI).rem_euclid(2.0 * PI) - PI)
            .collect();
        let u = unwrap_from(&wrapped, 2);
        for (a, b) in u.iter().zip(&steps) {
            assert!((a - b).abs() < 1e-12, "{u:?}");
        }
    }

    #[test]
    fn a_silent_target_has_no_indicator() {
        assert!(estimate(&[0.0; 5000], &[1.0; 5000], 1024.0)
            .unwrap()
            .is_none());
        let i = Indicator::none();
        let text = serde_json::to_string(&i).unwrap();
        assert!(text.contains("\"delay_ms\":null"), "{text}");
        let back: Indicator = serde_json::from_str(&text).unwrap();
        assert!(back.delay_ms.is_nan() && back.band_hz[1].is_nan());
    }
}
