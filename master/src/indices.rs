//! The v-maRTHS evaluation indices (docs/MODEL.md#evaluation-indices, fs = 1024 Hz) and the
//! camera tracker's accuracy; the columns they read are crate::vmarths::col.
//!
//! - delay (J1, J4): the lag r maximising sum_k a[k] b[k+r] (a = target, b = measured or
//!   estimated), searched over |r| <= fs samples (one second), times 1000/fs in ms; positive
//!   when b lags a. Ties go to the most negative lag (numpy's argmax of `correlate(b, a,
//!   "full")` order).
//! - normalised error (J2, J5, J7, J8): std(b - a) / std(a) * 100 (population std);
//! - peak error (J3, J6, J9, J10): max|b - a| / max|a| * 100;
//! - tracker: RMSE(camera - true), RMSE / (max(true) - min(true)) * 100, and the delay.
//!
//! Entry order of each index (also in master/README.md):
//! J1..J4: [actuator 1, actuator 2]; J5..J7, J9: [x27, theta21];
//! J8, J10: [x26 (floor 2), theta22 (joint 12), x13 (floor 3), theta3 (joint 16)].

use serde::Serialize;

use marths_host::Recording;

use crate::index_sources::Signals;
use crate::vmarths::col;

pub use marths_core::criteria::*;

/// JSON has no NaN: serde_json writes it as `null`; read `null` back as NaN.
pub(crate) fn nan_list<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v: Vec<Option<f64>> = serde::Deserialize::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

pub(crate) fn nan_value<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v: Option<f64> = serde::Deserialize::deserialize(d)?;
    Ok(v.unwrap_or(f64::NAN))
}

/// J1..J10 of one trial, each a list in the order of the module doc (NaN where the
/// reference signal is all zero, written as `null` in JSON).
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
#[allow(non_snake_case)]
pub struct Indices {
    #[serde(deserialize_with = "nan_list")]
    pub J1: Vec<f64>,
    #[serde(deserialize_with = "nan_list")]
    pub J2: Vec<f64>,
    #[serde(deserialize_with = "nan_list")]
    pub J3: Vec<f64>,
    #[serde(deserialize_with = "nan_list")]
    pub J4: Vec<f64>,
    #[serde(deserialize_with = "nan_list")]
    pub J5: Vec<f64>,
    #[serde(deserialize_with = "nan_list")]
    pub J6: Vec<f64>,
    #[serde(deserialize_with = "nan_list")]
    pub J7: Vec<f64>,
    #[serde(deserialize_with = "nan_list")]
    pub J8: Vec<f64>,
    #[serde(deserialize_with = "nan_list")]
    pub J9: Vec<f64>,
    #[serde(deserialize_with = "nan_list")]
    pub J10: Vec<f64>,
}

impl Indices {
    /// The ten lists in order J1..J10.
    pub fn lists(&self) -> [&Vec<f64>; 10] {
        [
            &self.J1, &self.J2, &self.J3, &self.J4, &self.J5, &self.J6, &self.J7, &self.J8,
            &self.J9, &self.J10,
        ]
    }
    fn lists_mut(&mut self) -> [&mut Vec<f64>; 10] {
        [
            &mut self.J1,
            &mut self.J2,
            &mut self.J3,
            &mut self.J4,
            &mut self.J5,
            &mut self.J6,
            &mut self.J7,
            &mut self.J8,
            &mut self.J9,
            &mut self.J10,
        ]
    }
    /// Entry-wise mean of several trials.
    pub fn mean(all: &[&Indices]) -> Indices {
        let mut m = Indices::default();
        if all.is_empty() {
            return m;
        }
        for (k, out) in m.lists_mut().into_iter().enumerate() {
            let len = all[0].lists()[k].len();
            *out = (0..len)
                .map(|j| all.iter().map(|t| t.lists()[k][j]).sum::<f64>() / all.len() as f64)
                .collect();
        }
        m
    }
}

fn get(rec: &Recording, name: &str) -> Result<Vec<f64>, String> {
    rec.column(name)
        .ok_or_else(|| format!("results have no column {name}"))
}

fn pairs<const N: usize>(
    a: &[Vec<f64>; N],
    b: &[Vec<f64>; N],
    f: impl Fn(&[f64], &[f64]) -> f64,
) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| f(x, y)).collect()
}

/// J1..J10 of a run's signals (crate::index_sources: where each comes from), fs = 1 / step.
pub fn evaluate(s: &Signals, fs: f64) -> Indices {
    Indices {
        J1: pairs(&s.target, &s.meas, |a, b| delay_ms(a, b, fs)),
        J2: pairs(&s.target, &s.meas, normalized_error),
        J3: pairs(&s.target, &s.meas, peak_error),
        J4: pairs(&s.target, &s.stroke_est, |a, b| delay_ms(a, b, fs)),
        J5: pairs(&s.node_num, &s.node_est, normalized_error),
        J6: pairs(&s.node_num, &s.node_est, peak_error),
        J7: pairs(&s.node_ref, &s.node_est, normalized_error),
        J8: pairs(&s.upper_ref, &s.upper_num, normalized_error),
        J9: pairs(&s.node_ref, &s.node_est, peak_error),
        J10: pairs(&s.upper_ref, &s.upper_num, peak_error),
    }
}

/// The camera tracker's accuracy against the true node motion.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Tracker {
    #[serde(deserialize_with = "nan_value")]
    pub disp_rmse_mm: f64,
    #[serde(deserialize_with = "nan_value")]
    pub disp_nrmse_pct: f64,
    #[serde(deserialize_with = "nan_value")]
    pub rot_nrmse_pct: f64,
    /// None (null) when the camera signal is all zero.
    pub delay_samples: Option<i64>,
    /// Which tracker gave the camera signal: a separate tracker FMU (its instance, model and
    /// file); absent for the plant's built-in tracker.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Where that tracker's intrinsics came from (its `calibration` parameter).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<String>,
}

/// Tracker accuracy from a run with the camera on: the true node motion against the camera
/// signal in the columns `camera` ([`col::CAMERA`], or [`col::TRACKER_CAMERA`] of a separate
/// tracker FMU).
pub fn tracker(rec: &Recording, fs: f64, camera: &[&str; 2]) -> Result<Tracker, String> {
    let (x, th) = (get(rec, col::TRUE_NODE[0])?, get(rec, col::TRUE_NODE[1])?);
    let (xc, thc) = (get(rec, camera[0])?, get(rec, camera[1])?);
    Ok(Tracker {
        disp_rmse_mm: rmse(&x, &xc) * 1000.0,
        disp_nrmse_pct: nrmse_pct(&x, &xc),
        rot_nrmse_pct: nrmse_pct(&th, &thc),
        delay_samples: delay_samples(&x, &xc, (MAX_LAG_S * fs).round() as usize),
        source: None,
        calibration: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine(n: usize, fs: f64, f: f64, delay: usize) -> Vec<f64> {
        (0..n)
            .map(|k| {
                if k < delay {
                    0.0
                } else {
                    (2.0 * PI * f * (k - delay) as f64 / fs).sin()
                }
            })
            .collect()
    }

    /// A sine burst under a Gaussian window, zero at both ends like a ground-motion record.
    fn burst(n: usize, fs: f64, f: f64, delay: usize) -> Vec<f64> {
        let mid = n as f64 / 2.0;
        (0..n)
            .map(|k| {
                let t = k as f64 - delay as f64;
                (-((t - mid) / (n as f64 / 10.0)).powi(2)).exp() * (2.0 * PI * f * t / fs).sin()
            })
            .collect()
    }

    #[test]
    fn a_delayed_sine_gives_its_delay() {
        let fs = 1024.0;
        let a = burst(4096, fs, 3.0, 0);
        for d in [0usize, 1, 7, 20] {
            let b = burst(4096, fs, 3.0, d);
            assert_eq!(delay_samples(&a, &b, 1024), Some(d as i64));
            assert!((delay_ms(&a, &b, fs) - d as f64 * 1000.0 / fs).abs() < 1e-12);
            // the target lagging the measurement gives a negative delay
            assert_eq!(delay_samples(&b, &a, 1024), Some(-(d as i64)));
        }
        assert_eq!(delay_samples(&a, &[0.0; 4096], 1024), None);
        assert!(delay_ms(&[0.0; 10], &a[..10], fs).is_nan());
    }

    #[test]
    fn errors_of_a_scaled_signal_are_hand_checkable() {
        let a = sine(2048, 1024.0, 2.0, 0);
        let b: Vec<f64> = a.iter().map(|x| 1.1 * x).collect();
        // b - a = 0.1 a: both ratios are exactly 10 %
        assert!((normalized_error(&a, &b) - 10.0).abs() < 1e-9);
        assert!((peak_error(&a, &b) - 10.0).abs() < 1e-9);
        // a constant offset: std of the error is 0, the peak is offset / max|a|
        let c: Vec<f64> = a.iter().map(|x| x + 0.05).collect();
        assert!(normalized_error(&a, &c) < 1e-9);
        assert!((peak_error(&a, &c) - 5.0).abs() < 1e-9);
        // rmse of a 0.05 offset is 0.05; the range of a full sine is 2
        assert!((rmse(&a, &c) - 0.05).abs() < 1e-12);
        assert!((nrmse_pct(&a, &c) - 2.5).abs() < 1e-9);
    }

    #[test]
    fn nan_goes_to_json_as_null_and_comes_back() {
        let a = Indices {
            J2: vec![f64::NAN, 1.5],
            ..Default::default()
        };
        let text = serde_json::to_string(&a).unwrap();
        assert!(text.contains("\"J2\":[null,1.5]"), "{text}");
        let b: Indices = serde_json::from_str(&text).unwrap();
        assert!(b.J2[0].is_nan() && b.J2[1] == 1.5);
    }

    #[test]
    fn mean_is_entrywise() {
        let a = Indices {
            J1: vec![1.0, 2.0],
            ..Default::default()
        };
        let b = Indices {
            J1: vec![3.0, 6.0],
            ..Default::default()
        };
        assert_eq!(Indices::mean(&[&a, &b]).J1, vec![2.0, 4.0]);
    }
}
