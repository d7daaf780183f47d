//! A SISO transfer function `H(s) = k prod(s - z_i) / prod(s - p_i)` with real coefficients:
//! properness, finiteness and conjugate pairs are checked; its residues at simple poles give
//! the real modal realisation ([`StateSpace::from_columns`]).

use serde::{Deserialize, Serialize};

use super::{StateSpace, C64};

/// A SISO transfer function `k prod(s - z_i) / prod(s - p_i)` with real coefficients.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Zpk {
    pub zeros: Vec<C64>,
    pub poles: Vec<C64>,
    pub gain: f64,
}

impl Zpk {
    /// A zpk model; checks properness (no more zeros than poles), finiteness and that complex
    /// zeros and poles come in conjugate pairs.
    pub fn new(zeros: Vec<C64>, poles: Vec<C64>, gain: f64) -> Result<Zpk, String> {
        let z = Zpk { zeros, poles, gain };
        z.check()?;
        Ok(z)
    }

    pub(super) fn check(&self) -> Result<(), String> {
        if !self.gain.is_finite() {
            return Err(format!("zpk gain {} is not finite", self.gain));
        }
        if self.zeros.len() > self.poles.len() {
            return Err(format!(
                "zpk model has {} zeros and {} poles: improper transfer functions cannot be \
                 realised in state space; give at least as many poles as zeros",
                self.zeros.len(),
                self.poles.len()
            ));
        }
        for (what, roots) in [("zero", &self.zeros), ("pole", &self.poles)] {
            for r in roots.iter() {
                if !(r.re.is_finite() && r.im.is_finite()) {
                    return Err(format!("zpk {what} {r} is not finite"));
                }
            }
            conjugate_pairs(roots).map_err(|e| format!("zpk {what}s: {e}"))?;
        }
        Ok(())
    }

    /// Value of the transfer function at complex frequency `s`.
    pub fn eval(&self, s: C64) -> C64 {
        let num: C64 = self.zeros.iter().map(|z| s - z).product();
        let den: C64 = self.poles.iter().map(|p| s - p).product();
        num / den * self.gain
    }

    /// DC gain `H(0)` (infinite for a pole at the origin).
    pub fn dc_gain(&self) -> f64 {
        self.eval(C64::new(0.0, 0.0)).re
    }

    /// Direct feedthrough `lim H(s)` for `s -> infinity` (the gain if biproper, else 0).
    pub fn feedthrough(&self) -> f64 {
        if self.zeros.len() == self.poles.len() {
            self.gain
        } else {
            0.0
        }
    }

    /// Residue of `H(s) - feedthrough` at the simple pole `poles[i]`.
    pub(super) fn residue(&self, i: usize) -> C64 {
        let p = self.poles[i];
        let num: C64 = self.zeros.iter().map(|z| p - z).product();
        let den: C64 = self
            .poles
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, q)| p - q)
            .product();
        num / den * self.gain
    }

    /// One-input, one-output realisation in the real modal form (`state_space` module doc).
    pub fn to_state_space(&self) -> Result<StateSpace, String> {
        StateSpace::from_columns(&[vec![self.clone()]])
    }
}

/// Indices of the real roots, and of the complex pairs (positive-imaginary member, conjugate).
pub(super) type RootSplit = (Vec<usize>, Vec<(usize, usize)>);

/// Indices of the poles that are real, and of complex pairs (index of the one with positive
/// imaginary part, index of its conjugate). Errors if a complex root has no conjugate.
pub(super) fn conjugate_pairs(roots: &[C64]) -> Result<RootSplit, String> {
    let mut real = Vec::new();
    let mut pairs = Vec::new();
    let mut used = vec![false; roots.len()];
    for i in 0..roots.len() {
        if used[i] {
            continue;
        }
        let r = roots[i];
        let scale = r.norm().max(1.0);
        if r.im.abs() <= 1e-12 * scale {
            real.push(i);
            used[i] = true;
            continue;
        }
        let partner = (0..roots.len())
            .find(|&j| !used[j] && j != i && (roots[j] - r.conj()).norm() <= 1e-9 * scale);
        match partner {
            Some(j) => {
                used[i] = true;
                used[j] = true;
                pairs.push(if r.im > 0.0 { (i, j) } else { (j, i) });
            }
            None => {
                return Err(format!(
                    "{r} has no complex conjugate: a real system needs both of each pair"
                ))
            }
        }
    }
    Ok((real, pairs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::c;

    #[test]
    fn rejects_bad_models() {
        assert!(Zpk::new(vec![c(1.0, 0.0)], vec![], 1.0)
            .unwrap_err()
            .contains("improper"));
        assert!(Zpk::new(vec![], vec![c(-1.0, 1.0)], 1.0)
            .unwrap_err()
            .contains("conjugate"));
        let rep = Zpk::new(vec![], vec![c(-1.0, 0.0), c(-1.0, 0.0)], 1.0).unwrap();
        assert!(rep.to_state_space().unwrap_err().contains("repeated"));
        let ss = Zpk::new(vec![], vec![c(-1.0, 0.0)], 1.0)
            .unwrap()
            .to_state_space()
            .unwrap();
        assert!(ss.zoh(0.0).is_err());
        assert!(ss.zoh(f64::NAN).is_err());
    }
}
