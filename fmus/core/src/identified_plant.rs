//! The benchmark's identified 2x2 control plant (docs/MODEL.md "Control plant (state space)"): command
//! `u_j` [mm] -> measured stroke `x_i` [mm], `X(s) = H(s) U(s)` with
//! `H_ij(s) = k_ij prod(s - z) / prod(s - p)`, read from
//! `control_plant/identified_plant_zpk.json`; all four entries share the complex pole pair
//! `(-50 +/- 63j) 2 pi rad/s`.
//!
//! State space: [`IdentifiedPlant::state_space`] realises the matrix in the real modal form of
//! [`crate::lti`], column by column, entries of one column sharing the states of their common
//! poles. The nominal plant then has 8 states (like the benchmark's `plantFRAME_SS_*.csv`);
//! a perturbed trial, whose two entries of a column have different real poles, 12 (the complex
//! pair shared, the real poles not). [`IdentifiedPlant::discrete`] is its exact zero-order hold
//! at 1/1024 s.
//!
//! Uncertain trials ([`IdentifiedPlant::trial`]): trial 0 is the nominal plant; trial `n > 0`
//! draws from `noise::seeded_rng(seed, stream::TRIAL_BASE + n)` (ChaCha8), in this order:
//! 1. one factor `f = 1 + 0.05 N(0,1)` multiplies the shared complex pair (natural frequency
//!    scaled, damping ratio kept), the same in all four entries;
//! 2. for each entry in the order H11, H21, H12, H22: each zero `z <- z (1 + sz N)` in file
//!    order, then each real pole `p <- p (1 + sp N)` in file order, with
//!    `(sz, sp) = (5.5 %, 6 %)` for H11/H21 (column 1) and `(3 %, 3 %)` for H12/H22;
//! 3. each gain rescaled so that the entry's DC gain `k prod(-z) / prod(-p)` is the nominal one.
//!
//! Trial `n` depends on `(seed, n)` only, not on the other trials.

use serde_json::Value;

use crate::data::BenchmarkDir;
use crate::lti::{DiscreteStateSpace, StateSpace, Zpk, C64};
use crate::noise::{seeded_rng, standard_normal, stream};

/// Logical path of the zpk file in the benchmark data directory.
pub const ZPK_FILE: &str = "control_plant/identified_plant_zpk.json";

/// Sample time of the benchmark's control loop [s].
pub const SAMPLE_TIME: f64 = 1.0 / 1024.0;

/// Relative std of the shared complex pole pair in the uncertain trials.
pub const SIGMA_COMPLEX_PAIR: f64 = 0.05;
/// Relative std of zeros and of real poles, per input column (H11/H21, H12/H22).
pub const SIGMA_ZEROS: [f64; 2] = [0.055, 0.03];
pub const SIGMA_POLES: [f64; 2] = [0.06, 0.03];

/// The 2x2 plant: `h[i][j]` maps command `j` to stroke `i` (0-based: `h[0][1]` is H12).
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifiedPlant {
    pub h: [[Zpk; 2]; 2],
}

impl IdentifiedPlant {
    /// Read the nominal plant from the benchmark data directory.
    pub fn load(dir: &BenchmarkDir) -> Result<IdentifiedPlant, String> {
        let path = dir.file(ZPK_FILE)?;
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read the plant file {}: {e}", path.display()))?;
        IdentifiedPlant::from_json(&text).map_err(|e| format!("plant file {}: {e}", path.display()))
    }

    /// Parse the JSON layout of `identified_plant_zpk.json`:
    /// `{"zpk": {"H11": {"zeros_rad_s": [..], "poles_rad_s": [[re, im], ..], "gain": k}, ..}}`
    /// (a zero or pole may be a number or a `[re, im]` pair).
    pub fn from_json(text: &str) -> Result<IdentifiedPlant, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
        let zpk = v.get("zpk").ok_or("no \"zpk\" object")?;
        let entry = |name: &str| -> Result<Zpk, String> {
            let e = zpk
                .get(name)
                .ok_or_else(|| format!("no entry \"{name}\" under \"zpk\""))?;
            let roots = |key: &str| -> Result<Vec<C64>, String> {
                let list = e
                    .get(key)
                    .and_then(Value::as_array)
                    .ok_or_else(|| format!("{name}: \"{key}\" missing or not a list"))?;
                list.iter()
                    .map(|r| parse_root(r).map_err(|m| format!("{name}.{key}: {m}")))
                    .collect()
            };
            let gain = e
                .get("gain")
                .and_then(Value::as_f64)
                .ok_or_else(|| format!("{name}: \"gain\" missing or not a number"))?;
            Zpk::new(roots("zeros_rad_s")?, roots("poles_rad_s")?, gain)
                .map_err(|m| format!("{name}: {m}"))
        };
        Ok(IdentifiedPlant {
            h: [
                [entry("H11")?, entry("H12")?],
                [entry("H21")?, entry("H22")?],
            ],
        })
    }

    /// DC gains `H_ij(0)`.
    pub fn dc_gain(&self) -> [[f64; 2]; 2] {
        let g = |i: usize, j: usize| self.h[i][j].dc_gain();
        [[g(0, 0), g(0, 1)], [g(1, 0), g(1, 1)]]
    }

    /// Trial `n` of the uncertain plant for `seed` (module doc); `n = 0` is the nominal plant.
    pub fn trial(&self, seed: u64, n: u32) -> IdentifiedPlant {
        if n == 0 {
            return self.clone();
        }
        let mut rng = seeded_rng(seed, stream::TRIAL_BASE + u64::from(n));
        let f = 1.0 + SIGMA_COMPLEX_PAIR * standard_normal(&mut rng);
        let mut out = self.clone();
        for (i, j) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let nominal = &self.h[i][j];
            let h = &mut out.h[i][j];
            for z in h.zeros.iter_mut() {
                *z *= 1.0 + SIGMA_ZEROS[j] * standard_normal(&mut rng);
            }
            for p in h.poles.iter_mut().filter(|p| p.im == 0.0) {
                *p *= 1.0 + SIGMA_POLES[j] * standard_normal(&mut rng);
            }
            for p in h.poles.iter_mut().filter(|p| p.im != 0.0) {
                *p *= f;
            }
            let unit = Zpk {
                gain: 1.0,
                ..h.clone()
            }
            .dc_gain();
            h.gain = nominal.dc_gain() / unit;
        }
        out
    }

    /// Continuous state-space realisation (inputs u1, u2 [mm]; outputs strokes 1, 2 [mm]).
    pub fn state_space(&self) -> Result<StateSpace, String> {
        let [[h11, h12], [h21, h22]] = &self.h;
        StateSpace::from_columns(&[
            vec![h11.clone(), h21.clone()],
            vec![h12.clone(), h22.clone()],
        ])
    }

    /// Exact zero-order hold of [`state_space`](Self::state_space) at [`SAMPLE_TIME`].
    pub fn discrete(&self) -> Result<DiscreteStateSpace, String> {
        self.state_space()?.zoh(SAMPLE_TIME)
    }
}

fn parse_root(v: &Value) -> Result<C64, String> {
    if let Some(x) = v.as_f64() {
        return Ok(C64::new(x, 0.0));
    }
    match v
        .as_array()
        .map(|a| a.iter().map(Value::as_f64).collect::<Vec<_>>())
    {
        Some(a) if a.len() == 2 && a.iter().all(Option::is_some) => {
            Ok(C64::new(a[0].unwrap(), a[1].unwrap()))
        }
        _ => Err(format!("{v} is neither a number nor a [re, im] pair")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> IdentifiedPlant {
        IdentifiedPlant::load(&BenchmarkDir::locate(None).unwrap()).unwrap()
    }

    #[test]
    fn dc_gains_of_the_table() {
        // the benchmark's problem statement: 0.864, 0.131 / 0.140, 0.926 (3 digits).
        let g = nominal().dc_gain();
        let table = [[0.864, 0.131], [0.140, 0.926]];
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (g[i][j] - table[i][j]).abs() < 6e-4,
                    "H{}{}: {}",
                    i + 1,
                    j + 1,
                    g[i][j]
                );
            }
        }
    }

    #[test]
    fn nominal_realisation_has_eight_states_and_matches_the_zpk() {
        let p = nominal();
        let ss = p.state_space().unwrap();
        assert_eq!(ss.dims(), (8, 2, 2));
        let benchmark_ss_dc = {
            // the benchmark's own 8-state realisation (plantFRAME_SS_*.csv)
            let d = BenchmarkDir::locate(None).unwrap();
            let m = |n: &str| {
                crate::data::read_matrix_csv(
                    &d.file(&format!("control_plant/plantFRAME_SS_{n}.csv"))
                        .unwrap(),
                )
                .unwrap()
            };
            StateSpace::new(m("A"), m("B"), m("C"), m("D")).unwrap()
        };
        for w in [0.0, 10.0, 100.0, 500.0, 3000.0] {
            let a = ss.freq_response(w).unwrap();
            let b = benchmark_ss_dc.freq_response(w).unwrap();
            for i in 0..2 {
                for j in 0..2 {
                    let h = p.h[i][j].eval(C64::new(0.0, w));
                    assert!((a[(i, j)] - h).norm() < 1e-12 * h.norm().max(1e-3), "w {w}");
                    // the CSV realisation is the same plant to its printed precision
                    assert!(
                        (b[(i, j)] - h).norm() < 1e-3 * h.norm().max(1e-2),
                        "csv, w {w}"
                    );
                }
            }
        }
    }

    #[test]
    fn trials_reproducible_keep_dc_gain_and_share_the_complex_pair() {
        let p = nominal();
        assert_eq!(p.trial(5, 0), p);
        let t1 = p.trial(5, 1);
        assert_eq!(t1, p.trial(5, 1));
        assert_ne!(t1, p.trial(5, 2));
        assert_ne!(t1, p.trial(6, 1));
        let (g0, g1) = (p.dc_gain(), t1.dc_gain());
        let pair = |h: &Zpk| {
            h.poles
                .iter()
                .copied()
                .filter(|q| q.im > 0.0)
                .collect::<Vec<_>>()
        };
        for i in 0..2 {
            for j in 0..2 {
                assert!((g1[i][j] / g0[i][j] - 1.0).abs() < 1e-12);
                assert_ne!(t1.h[i][j].zeros, p.h[i][j].zeros);
                assert_eq!(pair(&t1.h[i][j]), pair(&t1.h[0][0]));
            }
        }
        assert_ne!(pair(&t1.h[0][0]), pair(&p.h[0][0]));
        // entries of one column draw their real poles independently
        assert_ne!(t1.h[0][0].poles, t1.h[1][0].poles);
        assert_eq!(t1.state_space().unwrap().dims(), (12, 2, 2));
    }

    #[test]
    fn trial_spread_is_the_specified_one() {
        // Over many trials the relative perturbation of H11's first zero has std 5.5 %
        // and the complex pair's 5 % (400 draws: the sample std is within ~3.5 % of sigma).
        let p = nominal();
        let (mut sz, mut sc) = (0.0, 0.0);
        let n = 400;
        for k in 1..=n {
            let t = p.trial(11, k);
            let dz = t.h[0][0].zeros[0].re / p.h[0][0].zeros[0].re - 1.0;
            let dc = t.h[0][0].poles[0].norm() / p.h[0][0].poles[0].norm() - 1.0;
            sz += dz * dz;
            sc += dc * dc;
        }
        let (sz, sc) = ((sz / n as f64).sqrt(), (sc / n as f64).sqrt());
        assert!((sz / 0.055 - 1.0).abs() < 0.15, "zero spread {sz}");
        assert!((sc / 0.05 - 1.0).abs() < 0.15, "complex pair spread {sc}");
    }

    #[test]
    fn bad_files_name_the_problem() {
        assert!(IdentifiedPlant::from_json("{")
            .unwrap_err()
            .contains("JSON"));
        assert!(IdentifiedPlant::from_json("{\"zpk\": {}}")
            .unwrap_err()
            .contains("H11"));
        let t = r#"{"zpk": {"H11": {"zeros_rad_s": ["x"], "poles_rad_s": [], "gain": 1}}}"#;
        assert!(IdentifiedPlant::from_json(t)
            .unwrap_err()
            .contains("H11.zeros_rad_s"));
    }
}
