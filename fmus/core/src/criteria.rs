//! The benchmark's evaluation criteria on plain signals (docs/MODEL.md "Evaluation indices"):
//! delay by cross-correlation (J1, J4), normalised error std(b - a) / std(a) * 100 (J2, J5, J7,
//! J8), peak error max|b - a| / max|a| * 100 (J3, J6, J9, J10), and the tracker's RMSE and
//! normalised RMSE. The master's indices (master/src/indices.rs) and the controller's in-process
//! closed-loop tests both use these, so every J is computed by one piece of code.

/// Longest lag searched by [`delay_samples`], in seconds.
pub const MAX_LAG_S: f64 = 1.0;

/// Lag (in samples) that maximises the cross-correlation sum_k a[k] b[k+r], |r| <= max_lag;
/// None when either signal is all zero (no delay is defined).
pub fn delay_samples(a: &[f64], b: &[f64], max_lag: usize) -> Option<i64> {
    let n = a.len().min(b.len());
    if n == 0 || a[..n].iter().all(|x| *x == 0.0) || b[..n].iter().all(|x| *x == 0.0) {
        return None;
    }
    let l = max_lag.min(n - 1) as i64;
    let mut best = f64::NEG_INFINITY;
    let mut arg = 0i64;
    for r in -l..=l {
        let (ka, kb) = if r >= 0 {
            (0usize, r as usize)
        } else {
            ((-r) as usize, 0usize)
        };
        let len = n - r.unsigned_abs() as usize;
        let s = crate::vector::dot(&a[ka..ka + len], &b[kb..kb + len]);
        if s > best {
            best = s;
            arg = r;
        }
    }
    Some(arg)
}

/// Delay in ms at sampling rate `fs` (J1, J4).
pub fn delay_ms(a: &[f64], b: &[f64], fs: f64) -> f64 {
    delay_samples(a, b, (MAX_LAG_S * fs).round() as usize)
        .map_or(f64::NAN, |r| r as f64 * 1000.0 / fs)
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Population standard deviation.
pub fn std(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
}

/// std(b - a) / std(a) * 100.
pub fn normalized_error(a: &[f64], b: &[f64]) -> f64 {
    let e: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
    std(&e) / std(a) * 100.0
}

/// max|b - a| / max|a| * 100.
pub fn peak_error(a: &[f64], b: &[f64]) -> f64 {
    let e = a
        .iter()
        .zip(b)
        .map(|(x, y)| (y - x).abs())
        .fold(0.0, f64::max);
    e / a.iter().map(|x| x.abs()).fold(0.0, f64::max) * 100.0
}

/// Root mean square of b - a.
pub fn rmse(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (y - x) * (y - x)).sum::<f64>() / a.len() as f64).sqrt()
}

/// RMSE / (max(a) - min(a)) * 100.
pub fn nrmse_pct(a: &[f64], b: &[f64]) -> f64 {
    let (lo, hi) = a
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    rmse(a, b) / (hi - lo) * 100.0
}

/// Each criterion against values computed by hand from its definition (docs/MODEL.md
/// "Evaluation indices"), on signals short enough to check on paper.
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_is_the_lag_of_b_behind_a_in_samples_and_ms() {
        // b is a delayed by 2 samples: sum_k a[k] b[k+2] = 1*1 + 2*2 + 3*3 = 14 is the maximum
        let a = [1.0, 2.0, 3.0, 0.0, 0.0, 0.0];
        let b = [0.0, 0.0, 1.0, 2.0, 3.0, 0.0];
        assert_eq!(delay_samples(&a, &b, 4), Some(2));
        assert_eq!(delay_samples(&b, &a, 4), Some(-2)); // b leads: a negative lag
        assert_eq!(delay_samples(&a, &a, 4), Some(0));
        // 2 samples at 1024 Hz = 2000 / 1024 ms
        assert_eq!(delay_ms(&a, &b, 1024.0), 1.953125);
        assert_eq!(delay_ms(&b, &a, 1024.0), -1.953125);
    }

    #[test]
    fn delay_of_an_all_zero_signal_is_undefined() {
        let z = [0.0; 5];
        let a = [1.0, 2.0, 3.0, 0.0, 0.0];
        assert_eq!(delay_samples(&z, &a, 2), None);
        assert_eq!(delay_samples(&a, &z, 2), None);
        assert_eq!(delay_samples(&[], &[], 2), None);
        assert!(delay_ms(&a, &z, 1024.0).is_nan());
    }

    #[test]
    fn std_is_the_population_standard_deviation() {
        // mean 5, squared deviations 9+1+1+1+0+0+4+16 = 32, 32 / 8 = 4
        assert_eq!(std(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]), 2.0);
    }

    #[test]
    fn normalised_error_is_std_of_the_error_over_std_of_the_reference() {
        // a: mean 0, std 1; b - a = [1, 0, 0, 0]: mean 1/4, variance (9/16 + 3/16) / 4 = 3/16
        let a = [1.0, -1.0, 1.0, -1.0];
        let b = [2.0, -1.0, 1.0, -1.0];
        let want = 3f64.sqrt() / 4.0 * 100.0;
        assert!((normalized_error(&a, &b) - want).abs() < 1e-12);
        // a constant offset is no error (std removes the mean)
        assert_eq!(normalized_error(&a, &a.map(|x| x + 5.0)), 0.0);
        // the reference is the first signal: std(b) = sqrt(27) / 4, so sqrt(3) / sqrt(27) = 1/3
        assert!((normalized_error(&b, &a) - 100.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn peak_error_is_the_largest_error_over_the_largest_reference() {
        // |b - a| = [0.1, 0.5, 0]: 0.5 over max|a| = 2
        let a = [1.0, -2.0, 0.5];
        let b = [1.1, -2.5, 0.5];
        assert!((peak_error(&a, &b) - 25.0).abs() < 1e-12);
        // the reference is a: over max|b| = 2.5 it would be 20
        assert!((peak_error(&b, &a) - 20.0).abs() < 1e-12);
    }

    #[test]
    fn rmse_and_normalised_rmse() {
        // b - a = [1, 0, 2]: sqrt(5 / 3)
        assert_eq!(
            rmse(&[1.0, 2.0, 3.0], &[2.0, 2.0, 5.0]),
            (5.0f64 / 3.0).sqrt()
        );
        // b - a = [1, 0, 0, 0]: rmse 1/2 over the range of a (4 - 0): 12.5 %
        assert_eq!(
            nrmse_pct(&[0.0, 2.0, 4.0, 1.0], &[1.0, 2.0, 4.0, 1.0]),
            12.5
        );
    }
}
