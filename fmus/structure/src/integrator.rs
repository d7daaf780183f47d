//! The structure's time integrator: Newmark average acceleration in modal coordinates where
//! the system allows it ([`ModalNewmark`], O(n) a step), in DOFs otherwise ([`Newmark`], two
//! dense n x n products a step). Both take the load as coefficients of load shapes fixed at
//! construction, `f(t) = sum_j s_j(t) shapes[j]`, and give the response DOF by DOF.

use nalgebra::{DMatrix, DVector};

use crate::modal_newmark::{ModalNewmark, OUTPUTS};
use crate::newmark::{Newmark, NewmarkState};

/// One of the two forms of the step.
#[derive(Clone, Debug)]
enum Form {
    Modal(ModalNewmark),
    Dofs(Newmark),
}

/// The integrator with its load shapes.
#[derive(Clone, Debug)]
pub struct Integrator {
    shapes: Vec<DVector<f64>>,
    /// The load in DOFs (start, and every step of the DOF form).
    force: DVector<f64>,
    /// The DOFs [`Integrator::outputs`] reads.
    output_dofs: Vec<usize>,
    form: Form,
}

impl Integrator {
    /// An integrator of `M u'' + C u' + K u = f` for step `h`, at rest. `rayleigh = (alpha,
    /// beta)` names the Rayleigh part `alpha M + beta K` of `C` when there is one: the modal
    /// form is then used if the rest of `C` acts on few DOFs. The checks of [`Newmark::new`]
    /// apply either way (sizes, finite entries, a positive definite effective stiffness).
    pub fn new(
        m: DMatrix<f64>,
        c: DMatrix<f64>,
        k: DMatrix<f64>,
        rayleigh: Option<(f64, f64)>,
        h: f64,
        shapes: Vec<DVector<f64>>,
    ) -> Result<Integrator, String> {
        let n = k.nrows();
        if let Some(s) = shapes.iter().find(|s| s.len() != n) {
            return Err(format!(
                "a load shape has {} entries, expected one per DOF ({n})",
                s.len()
            ));
        }
        let modal = match rayleigh {
            Some(r) => ModalNewmark::new(&m, &c, &k, r, h, &shapes)?,
            None => None,
        };
        let dofs = Newmark::new(m, c, k, h)?;
        Ok(Integrator {
            shapes,
            force: DVector::zeros(n),
            output_dofs: Vec::new(),
            form: match modal {
                Some(x) => Form::Modal(x),
                None => Form::Dofs(dofs),
            },
        })
    }

    /// True if the step is taken in modal coordinates.
    pub fn is_modal(&self) -> bool {
        matches!(self.form, Form::Modal(_))
    }

    fn load(&mut self, coefficients: &[f64]) {
        self.force.fill(0.0);
        for (s, shape) in coefficients.iter().zip(&self.shapes) {
            self.force.axpy(*s, shape, 1.0);
        }
    }

    /// Start at rest under the load of `coefficients` (the acceleration balances it on the
    /// DOFs with mass).
    pub fn start_at_rest(&mut self, coefficients: &[f64]) -> Result<(), String> {
        self.load(coefficients);
        match &mut self.form {
            Form::Modal(x) => x.start_at_rest(&self.force),
            Form::Dofs(x) => x.start_at_rest(&self.force),
        }
    }

    /// One step under the load of `coefficients` at its end (allocation-free).
    pub fn step(&mut self, coefficients: &[f64]) {
        assert_eq!(
            coefficients.len(),
            self.shapes.len(),
            "one coefficient per shape"
        );
        if let Form::Modal(x) = &mut self.form {
            x.step(coefficients);
            return;
        }
        self.load(coefficients);
        if let Form::Dofs(x) = &mut self.form {
            x.step(&self.force);
        }
    }

    /// Velocity of DOF `dof` (0-based).
    pub fn velocity(&self, dof: usize) -> f64 {
        match &self.form {
            Form::Modal(x) => x.velocity(dof),
            Form::Dofs(x) => x.v()[dof],
        }
    }

    /// Choose the DOFs (0-based, at most [`OUTPUTS`]) that [`Integrator::outputs`] reads.
    pub fn set_output_dofs(&mut self, dofs: &[usize]) -> Result<(), String> {
        if let Form::Modal(x) = &mut self.form {
            x.set_output_dofs(dofs)?;
        } else if dofs.len() > OUTPUTS || dofs.iter().any(|&d| d >= self.force.len()) {
            return Err(format!(
                "output DOFs {dofs:?}: at most {OUTPUTS}, each below {}",
                self.force.len()
            ));
        }
        self.output_dofs = dofs.to_vec();
        Ok(())
    }

    /// Displacements of the output DOFs, in their order (the rest zero).
    pub fn outputs(&self) -> [f64; OUTPUTS] {
        match &self.form {
            Form::Modal(x) => x.outputs(),
            Form::Dofs(x) => {
                let mut out = [0.0; OUTPUTS];
                for (o, &d) in out.iter_mut().zip(&self.output_dofs) {
                    *o = x.u()[d];
                }
                out
            }
        }
    }

    /// Displacements, velocities and accelerations of all DOFs (allocates).
    pub fn dof_vectors(&self) -> [DVector<f64>; 3] {
        match &self.form {
            Form::Modal(x) => x.dof_vectors(),
            Form::Dofs(x) => [x.u().clone(), x.v().clone(), x.a().clone()],
        }
    }

    /// The state, for saving (in the form's coordinates).
    pub fn state(&self) -> NewmarkState {
        match &self.form {
            Form::Modal(x) => x.state(),
            Form::Dofs(x) => x.state(),
        }
    }

    /// Restore a state from [`Integrator::state`].
    pub fn set_state(&mut self, s: &NewmarkState) -> Result<(), String> {
        match &mut self.form {
            Form::Modal(x) => x.set_state(s),
            Form::Dofs(x) => x.set_state(s),
        }
    }

    /// Current step size [s].
    pub fn step_size(&self) -> f64 {
        match &self.form {
            Form::Modal(x) => x.step_size(),
            Form::Dofs(x) => x.step_size(),
        }
    }

    /// Use step `h` from now on (refactorises if it changed).
    pub fn set_step_size(&mut self, h: f64) -> Result<(), String> {
        match &mut self.form {
            Form::Modal(x) => x.set_step_size(h),
            Form::Dofs(x) => x.set_step_size(h),
        }
    }
}
