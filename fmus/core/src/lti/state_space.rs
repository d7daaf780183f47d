//! A continuous-time state-space system `x' = A x + B u`, `y = C x + D u`, and its
//! discretisations.
//!
//! - Realisation of a zpk model ([`StateSpace::from_columns`], [`Zpk::to_state_space`]): the
//!   real modal (partial-fraction) form. Each distinct real pole `p` is one state
//!   `x' = p x + u` with output weight = its residue `r`; each complex pair `s +/- jw` is two
//!   states `[a' ; b'] = [[s, -w], [w, s]] [a ; b] + [u ; 0]` with output weights
//!   `[2 Re r, -2 Im r]`. The form is real, block diagonal and well conditioned when the poles
//!   of one transfer function are well separated (as in the benchmark); repeated poles of one
//!   transfer function are rejected. For a MIMO model the entries of one input column that
//!   share a pole (exactly) share its states, so the nominal benchmark plant is realised with
//!   8 states (minimal), a perturbed one with at most 12.
//! - Zero-order hold: `[[Ad, Bd], [0, I]] = exp([[A, B], [0, 0]] Ts)`, `Cd = C`, `Dd = D`
//!   (nalgebra's scaling-and-squaring Pade matrix exponential).
//! - Bilinear (Tustin), as scipy's `cont2discrete(method="bilinear")`:
//!   `M = I - A Ts/2`, `Ad = M^-1 (I + A Ts/2)`, `Bd = M^-1 B Ts`, `Cd = C M^-1`,
//!   `Dd = D + C Bd / 2`.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::zpk::conjugate_pairs;
use super::{check_abcd, check_ts, transfer, DiscreteStateSpace, Zpk, C64};

/// Relative distance under which two poles of one transfer function count as repeated
/// (the modal form would need huge, cancelling residues there).
const REPEATED_POLE_TOL: f64 = 1e-6;

/// A continuous-time state-space system `x' = A x + B u`, `y = C x + D u`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

impl StateSpace {
    /// A system from its matrices; sizes and finiteness are checked.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
    ) -> Result<StateSpace, String> {
        check_abcd(&a, &b, &c, &d)?;
        Ok(StateSpace { a, b, c, d })
    }

    /// Number of states, inputs, outputs.
    pub fn dims(&self) -> (usize, usize, usize) {
        (self.a.nrows(), self.b.ncols(), self.c.nrows())
    }

    /// Real modal realisation of a transfer matrix given by input columns:
    /// `columns[j][i]` is the entry from input `j` to output `i` (all columns have the same
    /// number of outputs). Entries of one column that share a pole exactly share its states.
    pub fn from_columns(columns: &[Vec<Zpk>]) -> Result<StateSpace, String> {
        let m = columns.len();
        if m == 0 {
            return Err("a transfer matrix needs at least one input column".into());
        }
        let p = columns[0].len();
        if p == 0 || columns.iter().any(|c| c.len() != p) {
            return Err("every input column needs the same (non-zero) number of outputs".into());
        }
        // States of each column: its distinct real poles and distinct complex pairs.
        struct Block {
            input: usize,
            pole: C64, // real, or the member of the pair with positive imaginary part
            start: usize,
        }
        let mut blocks: Vec<Block> = Vec::new();
        let mut n = 0;
        for (j, col) in columns.iter().enumerate() {
            for (i, h) in col.iter().enumerate() {
                h.check()
                    .map_err(|e| format!("entry ({}, {}): {e}", i + 1, j + 1))?;
                for (k, a) in h.poles.iter().enumerate() {
                    for b in &h.poles[k + 1..] {
                        if (a - b).norm() <= REPEATED_POLE_TOL * a.norm().max(1.0) {
                            return Err(format!(
                                "entry ({}, {}) has the repeated pole {a}: the modal \
                                 realisation needs distinct poles in each transfer function",
                                i + 1,
                                j + 1
                            ));
                        }
                    }
                }
                let (real, pairs) = conjugate_pairs(&h.poles)?;
                let reps = real.iter().map(|&r| C64::new(h.poles[r].re, 0.0));
                let reps = reps.chain(pairs.iter().map(|&(a, _)| h.poles[a]));
                for pole in reps {
                    if !blocks.iter().any(|b| b.input == j && b.pole == pole) {
                        blocks.push(Block {
                            input: j,
                            pole,
                            start: n,
                        });
                        n += if pole.im == 0.0 { 1 } else { 2 };
                    }
                }
            }
        }
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, m);
        let mut c = DMatrix::zeros(p, n);
        let mut d = DMatrix::zeros(p, m);
        for blk in &blocks {
            let s = blk.start;
            if blk.pole.im == 0.0 {
                a[(s, s)] = blk.pole.re;
            } else {
                a[(s, s)] = blk.pole.re;
                a[(s, s + 1)] = -blk.pole.im;
                a[(s + 1, s)] = blk.pole.im;
                a[(s + 1, s + 1)] = blk.pole.re;
            }
            b[(s, blk.input)] = 1.0;
        }
        for (j, col) in columns.iter().enumerate() {
            for (i, h) in col.iter().enumerate() {
                d[(i, j)] = h.feedthrough();
                let (real, pairs) = conjugate_pairs(&h.poles)?;
                let find = |pole: C64| {
                    blocks
                        .iter()
                        .find(|b| b.input == j && b.pole == pole)
                        .map(|b| b.start)
                        .expect("every pole has a block")
                };
                for &r in &real {
                    let s = find(C64::new(h.poles[r].re, 0.0));
                    c[(i, s)] = h.residue(r).re;
                }
                for &(k, _) in &pairs {
                    let s = find(h.poles[k]);
                    let res = h.residue(k);
                    c[(i, s)] = 2.0 * res.re;
                    c[(i, s + 1)] = -2.0 * res.im;
                }
            }
        }
        StateSpace::new(a, b, c, d)
    }

    /// Frequency response `C (jw I - A)^-1 B + D` at `w` [rad/s] (outputs x inputs).
    pub fn freq_response(&self, w: f64) -> Result<DMatrix<C64>, String> {
        let (n, _, _) = self.dims();
        let s = C64::new(0.0, w);
        let a = self.a.map(|v| C64::new(v, 0.0));
        let m = DMatrix::<C64>::identity(n, n) * s - a;
        transfer(&m, &self.b, &self.c, &self.d)
            .ok_or_else(|| format!("jw I - A is singular at w = {w} rad/s (a pole on the axis)"))
    }

    /// DC gain `D - C A^-1 B`.
    pub fn dc_gain(&self) -> Result<DMatrix<f64>, String> {
        let x = self
            .a
            .clone()
            .lu()
            .solve(&self.b)
            .ok_or("A is singular: the system has a pole at s = 0 and no finite DC gain")?;
        Ok(&self.d - &self.c * x)
    }

    /// Exact zero-order-hold discretisation at sample time `ts` [s].
    pub fn zoh(&self, ts: f64) -> Result<DiscreteStateSpace, String> {
        check_ts(ts)?;
        let (n, m, _) = self.dims();
        let mut aug = DMatrix::zeros(n + m, n + m);
        aug.view_mut((0, 0), (n, n)).copy_from(&(&self.a * ts));
        aug.view_mut((0, n), (n, m)).copy_from(&(&self.b * ts));
        let e = aug.exp();
        if e.iter().any(|v| !v.is_finite()) {
            return Err(format!("exp([[A B],[0 0]] Ts) overflowed at Ts = {ts} s"));
        }
        DiscreteStateSpace::new(
            e.view((0, 0), (n, n)).into_owned(),
            e.view((0, n), (n, m)).into_owned(),
            self.c.clone(),
            self.d.clone(),
            ts,
        )
    }

    /// Bilinear (Tustin) discretisation at sample time `ts` [s] (module doc).
    pub fn bilinear(&self, ts: f64) -> Result<DiscreteStateSpace, String> {
        check_ts(ts)?;
        let (n, _, _) = self.dims();
        let eye = DMatrix::<f64>::identity(n, n);
        let lu = (&eye - &self.a * (ts / 2.0)).lu();
        let err = || format!("I - A Ts/2 is singular at Ts = {ts} s (a pole at 2/Ts)");
        let ad = lu.solve(&(&eye + &self.a * (ts / 2.0))).ok_or_else(err)?;
        let bd = lu.solve(&(&self.b * ts)).ok_or_else(err)?;
        let cd = (&eye - &self.a * (ts / 2.0))
            .transpose()
            .lu()
            .solve(&self.c.transpose())
            .ok_or_else(err)?
            .transpose();
        let dd = &self.d + &self.c * &bd / 2.0;
        DiscreteStateSpace::new(ad, bd, cd, dd, ts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::c;

    #[test]
    fn first_order_zoh_is_exact() {
        // H = 1/(s+2): Ad = e^{-2T}, Bd = (1 - e^{-2T})/2.
        let h = Zpk::new(vec![], vec![c(-2.0, 0.0)], 1.0).unwrap();
        let d = h.to_state_space().unwrap().zoh(0.1).unwrap();
        let e = (-0.2f64).exp();
        assert!((d.a[(0, 0)] - e).abs() < 1e-15);
        assert!((d.b[(0, 0)] * d.c[(0, 0)] - (1.0 - e) / 2.0).abs() < 1e-15);
    }

    #[test]
    fn modal_form_matches_zpk_everywhere() {
        let h = Zpk::new(
            vec![c(-3.0, 0.0), c(-1.0, 2.0), c(-1.0, -2.0)],
            vec![c(-0.5, 0.0), c(-2.0, 5.0), c(-2.0, -5.0), c(-7.0, 0.0)],
            4.0,
        )
        .unwrap();
        let ss = h.to_state_space().unwrap();
        assert_eq!(ss.dims(), (4, 1, 1));
        for w in [0.0, 0.3, 1.0, 5.0, 40.0] {
            let a = ss.freq_response(w).unwrap()[(0, 0)];
            let b = h.eval(c(0.0, w));
            assert!(
                (a - b).norm() < 1e-12 * b.norm().max(1.0),
                "w={w}: {a} vs {b}"
            );
        }
        assert!((ss.dc_gain().unwrap()[(0, 0)] - h.dc_gain()).abs() < 1e-14);
    }

    #[test]
    fn biproper_has_feedthrough() {
        let h = Zpk::new(vec![c(-1.0, 0.0)], vec![c(-2.0, 0.0)], 3.0).unwrap();
        let ss = h.to_state_space().unwrap();
        assert_eq!(ss.d[(0, 0)], 3.0);
        assert!((ss.dc_gain().unwrap()[(0, 0)] - 1.5).abs() < 1e-15);
    }

    #[test]
    fn shared_poles_share_states() {
        let p = vec![c(-1.0, 0.0), c(-2.0, 3.0), c(-2.0, -3.0)];
        let h1 = Zpk::new(vec![c(-4.0, 0.0)], p.clone(), 1.0).unwrap();
        let h2 = Zpk::new(vec![c(-5.0, 0.0)], p, 2.0).unwrap();
        let h3 = Zpk::new(vec![], vec![c(-6.0, 0.0)], 1.0).unwrap();
        let ss =
            StateSpace::from_columns(&[vec![h1.clone(), h2.clone()], vec![h3.clone(), h1.clone()]])
                .unwrap();
        assert_eq!(ss.dims(), (3 + 4, 2, 2));
        let g = ss.freq_response(1.3).unwrap();
        let s = c(0.0, 1.3);
        for (v, h) in [
            (g[(0, 0)], &h1),
            (g[(1, 0)], &h2),
            (g[(0, 1)], &h3),
            (g[(1, 1)], &h1),
        ] {
            assert!((v - h.eval(s)).norm() < 1e-13);
        }
    }

    #[test]
    fn bilinear_matches_tustin_substitution() {
        // H(z) of Tustin equals H(s) at s = 2/T (z-1)/(z+1).
        let h = Zpk::new(vec![c(-3.0, 0.0)], vec![c(-1.0, 4.0), c(-1.0, -4.0)], 5.0).unwrap();
        let t = 0.05;
        let d = h.to_state_space().unwrap().bilinear(t).unwrap();
        let w = 7.0;
        let z = C64::from_polar(1.0, w * t);
        let s = (z - 1.0) / (z + 1.0) * (2.0 / t);
        let a = d.freq_response(w).unwrap()[(0, 0)];
        assert!((a - h.eval(s)).norm() < 1e-12);
    }
}
