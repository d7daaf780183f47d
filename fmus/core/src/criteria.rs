//! The benchmark's evaluation criteria on plain signals (BENCHMARK.md "Evaluation criteria"):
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
