//! Band-limited white noise as Simulink's block of that name makes it (docs/MODEL.md "Control
//! plant (state space)", sensor noise): every sample time `Ts` a new normal draw, held for `Ts`, scaled so the
//! sampled sequence has the power spectral density `power` of the continuous white noise it
//! stands for:
//!
//! `n[k] = sqrt(power / Ts) * N(0, 1)`, i.e. per-sample std `sqrt(power / Ts)`;
//! for the benchmark, `sqrt(1.5e-7 * 1024) = 0.012394 mm`.
//!
//! Reproducibility: the generator is ChaCha8 (rand_chacha), whose stream is specified and the
//! same on every platform, seeded with the user's seed and a stream number per use (so the
//! noise never shares draws with, say, the uncertain-plant trials); the normal draws are
//! rand_distr's `StandardNormal` (ziggurat: table look-ups and IEEE arithmetic, `exp`/`ln` only
//! in its rare tail). Same seed, same stream -> bit-identical samples. The generator state is
//! serializable (FMU state save/restore).

use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Noise power of the benchmark's sensor-noise blocks [mm^2 s].
pub const BENCHMARK_POWER: f64 = 1.5e-7;

/// Stream numbers of the seeded generators, so each use draws from its own sequence.
pub mod stream {
    /// Uncertain-plant trial `n` draws from stream `TRIAL_BASE + n`.
    pub const TRIAL_BASE: u64 = 0;
    /// The plant's sensor noise on the measured strokes.
    pub const STROKE_NOISE: u64 = 1 << 40;
}

/// A seeded generator: ChaCha8 with the given seed and stream.
pub fn seeded_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// One standard normal draw from `rng`.
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// Band-limited white noise on `channels` independent channels (one block per channel in
/// Simulink; here one generator whose draws are taken channel by channel each sample).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BandLimitedWhiteNoise {
    rng: ChaCha8Rng,
    std: f64,
    channels: usize,
}

impl BandLimitedWhiteNoise {
    /// Noise of PSD `power` sampled every `ts` seconds on `channels` channels, from
    /// `seeded_rng(seed, stream)`.
    pub fn new(
        power: f64,
        ts: f64,
        channels: usize,
        seed: u64,
        stream: u64,
    ) -> Result<BandLimitedWhiteNoise, String> {
        if !(power.is_finite() && power >= 0.0) {
            return Err(format!("noise power {power} must be finite and >= 0"));
        }
        if !(ts.is_finite() && ts > 0.0) {
            return Err(format!(
                "noise sample time {ts} s must be finite and positive"
            ));
        }
        Ok(BandLimitedWhiteNoise {
            rng: seeded_rng(seed, stream),
            std: (power / ts).sqrt(),
            channels,
        })
    }

    /// The benchmark's sensor noise: power 1.5e-7 at Ts = 1/1024 s.
    pub fn benchmark(channels: usize, seed: u64, stream: u64) -> BandLimitedWhiteNoise {
        BandLimitedWhiteNoise::new(BENCHMARK_POWER, 1.0 / 1024.0, channels, seed, stream)
            .expect("benchmark constants are valid")
    }

    /// Per-sample standard deviation `sqrt(power / Ts)`.
    pub fn std(&self) -> f64 {
        self.std
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Draw the next sample of every channel into `out` (length = channels).
    pub fn sample_into(&mut self, out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.channels,
            "noise sample buffer has the wrong length"
        );
        for o in out.iter_mut() {
            *o = self.std * standard_normal(&mut self.rng);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn std_of_the_benchmark_block() {
        let n = BandLimitedWhiteNoise::benchmark(2, 1, stream::STROKE_NOISE);
        assert!((n.std() - (1.5e-7f64 * 1024.0).sqrt()).abs() < 1e-15);
        assert!((n.std() - 0.0124).abs() < 1e-4);
    }

    #[test]
    fn sample_statistics_within_two_percent() {
        // 1e5 samples per channel: the std of the sample std is about 0.22 %, so 2 % is
        // a 9-sigma bound; the mean is within 4 sigma of zero.
        let mut n = BandLimitedWhiteNoise::benchmark(2, 42, stream::STROKE_NOISE);
        let count = 100_000;
        let mut sums = [[0.0f64; 2]; 2];
        let mut buf = [0.0; 2];
        for _ in 0..count {
            n.sample_into(&mut buf);
            for c in 0..2 {
                sums[c][0] += buf[c];
                sums[c][1] += buf[c] * buf[c];
            }
        }
        for s in sums {
            let mean = s[0] / count as f64;
            let std = (s[1] / count as f64 - mean * mean).sqrt();
            assert!(
                (std / n.std() - 1.0).abs() < 0.02,
                "std {std} vs {}",
                n.std()
            );
            assert!(
                mean.abs() < 4.0 * n.std() / (count as f64).sqrt(),
                "mean {mean}"
            );
        }
    }

    #[test]
    fn same_seed_same_bits_other_seed_other_bits() {
        let draw = |seed, stream| {
            let mut n = BandLimitedWhiteNoise::benchmark(2, seed, stream);
            let mut v = vec![0.0; 2000];
            for ch in v.chunks_mut(2) {
                n.sample_into(ch);
            }
            v.iter().map(|x: &f64| x.to_bits()).collect::<Vec<u64>>()
        };
        assert_eq!(draw(7, 3), draw(7, 3));
        assert_ne!(draw(7, 3), draw(8, 3));
        assert_ne!(draw(7, 3), draw(7, 4));
    }
}
