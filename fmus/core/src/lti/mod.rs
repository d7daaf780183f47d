//! Linear time-invariant systems: zero-pole-gain models, continuous and discrete state space,
//! exact zero-order-hold and bilinear discretisation, and an allocation-free discrete simulator.
//!
//! Used for docs/MODEL.md "Control plant (state space)" (the identified 2x2 plant, discretised at 1/1024 s)
//! and by the controller's estimator.
//!
//! - Continuous system: `x' = A x + B u`, `y = C x + D u`.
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
//! - Discrete simulation as scipy's `dlsim`: `y[k] = Cd x[k] + Dd u[k]`,
//!   `x[k+1] = Ad x[k] + Bd u[k]`.

use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// A complex number (poles and zeros).
pub type C64 = Complex<f64>;

/// Relative distance under which two poles of one transfer function count as repeated
/// (the modal form would need huge, cancelling residues there).
const REPEATED_POLE_TOL: f64 = 1e-6;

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

    fn check(&self) -> Result<(), String> {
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
    fn residue(&self, i: usize) -> C64 {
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

    /// One-input, one-output realisation in the real modal form (module doc).
    pub fn to_state_space(&self) -> Result<StateSpace, String> {
        StateSpace::from_columns(&[vec![self.clone()]])
    }
}

/// Indices of the real roots, and of the complex pairs (positive-imaginary member, conjugate).
type RootSplit = (Vec<usize>, Vec<(usize, usize)>);

/// Indices of the poles that are real, and of complex pairs (index of the one with positive
/// imaginary part, index of its conjugate). Errors if a complex root has no conjugate.
fn conjugate_pairs(roots: &[C64]) -> Result<RootSplit, String> {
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

/// A continuous-time state-space system `x' = A x + B u`, `y = C x + D u`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

/// Check that (A, B, C, D) have consistent sizes and finite entries.
fn check_abcd(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Result<(), String> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(format!("A is {}x{}, it must be square", n, a.ncols()));
    }
    if b.nrows() != n || c.ncols() != n {
        return Err(format!(
            "B has {} rows and C {} columns; both must equal the {n} states of A",
            b.nrows(),
            c.ncols()
        ));
    }
    if d.nrows() != c.nrows() || d.ncols() != b.ncols() {
        return Err(format!(
            "D is {}x{}, it must be outputs x inputs = {}x{}",
            d.nrows(),
            d.ncols(),
            c.nrows(),
            b.ncols()
        ));
    }
    for (name, m) in [("A", a), ("B", b), ("C", c), ("D", d)] {
        if m.iter().any(|v| !v.is_finite()) {
            return Err(format!("{name} has a non-finite entry"));
        }
    }
    Ok(())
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

fn check_ts(ts: f64) -> Result<(), String> {
    if ts.is_finite() && ts > 0.0 {
        Ok(())
    } else {
        Err(format!("sample time {ts} s must be finite and positive"))
    }
}

/// `C M^-1 B + D` in complex arithmetic (None if `M` is singular).
fn transfer(
    m: &DMatrix<C64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Option<DMatrix<C64>> {
    let to_c = |x: &DMatrix<f64>| x.map(|v| C64::new(v, 0.0));
    let x = m.clone().lu().solve(&to_c(b))?;
    Some(to_c(c) * x + to_c(d))
}

/// A discrete-time state-space system `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]`
/// with sample time `ts` [s].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiscreteStateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub ts: f64,
}

impl DiscreteStateSpace {
    /// A discrete system from its matrices; sizes, finiteness and `ts > 0` are checked.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        ts: f64,
    ) -> Result<DiscreteStateSpace, String> {
        check_abcd(&a, &b, &c, &d)?;
        check_ts(ts)?;
        Ok(DiscreteStateSpace { a, b, c, d, ts })
    }

    /// Number of states, inputs, outputs.
    pub fn dims(&self) -> (usize, usize, usize) {
        (self.a.nrows(), self.b.ncols(), self.c.nrows())
    }

    /// Frequency response `C (e^{jw Ts} I - A)^-1 B + D` at `w` [rad/s].
    pub fn freq_response(&self, w: f64) -> Result<DMatrix<C64>, String> {
        let (n, _, _) = self.dims();
        let z = C64::from_polar(1.0, w * self.ts);
        let a = self.a.map(|v| C64::new(v, 0.0));
        let m = DMatrix::<C64>::identity(n, n) * z - a;
        transfer(&m, &self.b, &self.c, &self.d)
            .ok_or_else(|| format!("zI - A is singular at w = {w} rad/s (a pole on the circle)"))
    }
}

/// `x <- a x + b u`, then `y = c x + d u`, in the buffers given (no allocation).
fn hold_step(
    x: &mut DVector<f64>,
    x_next: &mut DVector<f64>,
    y: &mut DVector<f64>,
    (a, b, c, d): (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>),
    u: &[f64],
) {
    let m = b.ncols();
    assert_eq!(
        u.len(),
        m,
        "hold step: {} inputs given, {m} expected",
        u.len()
    );
    let u = nalgebra::DVectorView::from_slice(u, m);
    x_next.gemv(1.0, a, x, 0.0);
    x_next.gemv(1.0, b, &u, 1.0);
    std::mem::swap(x, x_next);
    y.gemv(1.0, c, x, 0.0);
    y.gemv(1.0, d, &u, 1.0);
}

/// Simulates a [`DiscreteStateSpace`] step by step with preallocated buffers: no allocation
/// per step. The state is serializable (FMU state save/restore).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiscreteSimulator {
    sys: DiscreteStateSpace,
    x: DVector<f64>,
    x_next: DVector<f64>,
    y: DVector<f64>,
}

impl DiscreteSimulator {
    /// A simulator at rest (x = 0, y = 0).
    pub fn new(sys: DiscreteStateSpace) -> DiscreteSimulator {
        let (n, _, p) = sys.dims();
        DiscreteSimulator {
            sys,
            x: DVector::zeros(n),
            x_next: DVector::zeros(n),
            y: DVector::zeros(p),
        }
    }

    /// The simulated system.
    pub fn system(&self) -> &DiscreteStateSpace {
        &self.sys
    }

    /// Current state `x[k]`.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    /// Replace the state (length must be the number of states).
    pub fn set_state(&mut self, x: &[f64]) -> Result<(), String> {
        if x.len() != self.x.len() {
            return Err(format!(
                "state has {} entries, the system {}",
                x.len(),
                self.x.len()
            ));
        }
        self.x.copy_from_slice(x);
        Ok(())
    }

    /// Output of the last call to [`step`](Self::step) (zeros before the first).
    pub fn output(&self) -> &DVector<f64> {
        &self.y
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
        self.y.fill(0.0);
    }

    /// One hold interval, output at its end: `x <- A x[k] + B u[k]`, then
    /// `y = C x[k+1] + D u[k]` (returned; the input held through the interval). This is what a
    /// co-simulation step from `t` to `t + Ts` reports at `t + Ts`; for a strictly proper system
    /// it equals the next sample of [`step`](Self::step).
    pub fn advance(&mut self, u: &[f64]) -> &DVector<f64> {
        let DiscreteSimulator { sys, x, x_next, y } = self;
        hold_step(x, x_next, y, (&sys.a, &sys.b, &sys.c, &sys.d), u);
        &self.y
    }

    /// One hold interval of another length: [`advance`](Self::advance) with `(a, b)` in place
    /// of `(A, B)` (the same system discretised for that length, `crate::hold_simulator`).
    pub fn advance_with(&mut self, a: &DMatrix<f64>, b: &DMatrix<f64>, u: &[f64]) -> &DVector<f64> {
        assert_eq!(
            a.shape(),
            self.sys.a.shape(),
            "advance_with: A of another size"
        );
        assert_eq!(
            b.shape(),
            self.sys.b.shape(),
            "advance_with: B of another size"
        );
        let DiscreteSimulator { sys, x, x_next, y } = self;
        hold_step(x, x_next, y, (a, b, &sys.c, &sys.d), u);
        &self.y
    }

    /// One sample: `y[k] = C x[k] + D u[k]` (returned), then `x <- A x[k] + B u[k]`.
    /// Panics if `u` does not have one entry per input (a programming error).
    pub fn step(&mut self, u: &[f64]) -> &DVector<f64> {
        let (_, m, _) = self.sys.dims();
        assert_eq!(
            u.len(),
            m,
            "DiscreteSimulator::step: {} inputs given, {m} expected",
            u.len()
        );
        let u = nalgebra::DVectorView::from_slice(u, m);
        self.y.gemv(1.0, &self.sys.c, &self.x, 0.0);
        self.y.gemv(1.0, &self.sys.d, &u, 1.0);
        self.x_next.gemv(1.0, &self.sys.a, &self.x, 0.0);
        self.x_next.gemv(1.0, &self.sys.b, &u, 1.0);
        std::mem::swap(&mut self.x, &mut self.x_next);
        &self.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> C64 {
        C64::new(re, im)
    }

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

    #[test]
    fn simulator_follows_dlsim_convention() {
        let h = Zpk::new(vec![], vec![c(-2.0, 0.0)], 2.0).unwrap();
        let d = h.to_state_space().unwrap().zoh(0.1).unwrap();
        let mut sim = DiscreteSimulator::new(d);
        let y0 = sim.step(&[1.0])[0];
        assert_eq!(y0, 0.0, "strictly proper: y[0] = C x[0] = 0");
        let y1 = sim.step(&[1.0])[0];
        assert!((y1 - (1.0 - (-0.2f64).exp())).abs() < 1e-14);
        for _ in 0..400 {
            sim.step(&[1.0]);
        }
        assert!(
            (sim.output()[0] - 1.0).abs() < 1e-12,
            "settles at the DC gain"
        );
    }
}
