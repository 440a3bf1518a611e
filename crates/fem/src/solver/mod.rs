//! Linear solvers: sparse Cholesky wrapper, static solve, implicit Newmark and explicit
//! central difference time integration.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::linalg::LltError;
use faer::{MatMut, Side};

use crate::assembly::SparsityPattern;
use crate::error::{FemError, Result};
use crate::model::FemModel;

mod central_difference;
mod newmark;
mod static_solve;

pub use central_difference::{critical_time_step, CentralDifference};
pub use newmark::Newmark;
pub use static_solve::{solve_static, StaticSolver};

/// Sparse LLᵀ factorisation of a reduced symmetric positive definite matrix.
#[derive(Debug, Clone)]
pub struct Factorization {
    symbolic: SymbolicLlt<usize>,
    llt: Llt<usize, f64>,
}

fn map_llt(e: LltError) -> FemError {
    match e {
        LltError::Numeric(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot {
            index,
        }) => FemError::NotPositiveDefinite { pivot: index },
        LltError::Generic(g) => FemError::LinearAlgebra(format!("{g:?}")),
    }
}

impl Factorization {
    /// Numeric factorisation of `values` on `pattern` with a precomputed symbolic analysis.
    pub fn try_new(
        symbolic: SymbolicLlt<usize>,
        pattern: &SparsityPattern,
        values: &[f64],
    ) -> Result<Self> {
        let llt = Llt::try_new_with_symbolic(symbolic.clone(), pattern.matrix(values), Side::Lower)
            .map_err(map_llt)?;
        Ok(Self { symbolic, llt })
    }

    /// Refactorises new values on the same pattern, reusing the symbolic analysis.
    pub fn refactor(&mut self, pattern: &SparsityPattern, values: &[f64]) -> Result<()> {
        self.llt =
            Llt::try_new_with_symbolic(self.symbolic.clone(), pattern.matrix(values), Side::Lower)
                .map_err(map_llt)?;
        Ok(())
    }

    /// Solves `A x = b` in place (`b` has the reduced dimension).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = b.len();
        self.llt
            .solve_in_place(MatMut::from_column_major_slice_mut(b, n, 1));
    }

    /// Solves `A X = B` in place for the column-major `n × k` block `b`.
    pub fn solve_columns_in_place(&self, b: &mut [f64], k: usize) {
        let n = b.len() / k;
        self.llt
            .solve_in_place(MatMut::from_column_major_slice_mut(b, n, k));
    }
}

/// Rayleigh damping `C = α M + β K`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RayleighDamping {
    /// Mass-proportional coefficient α \[1/s\] (default 0).
    pub alpha: f64,
    /// Stiffness-proportional coefficient β \[s\] (default 0).
    pub beta: f64,
}

/// A time integrator of the semi-discrete equations, also the DEM-coupling interface.
pub trait TimeIntegrator {
    /// Advances one step with the external full-DOF load `f` \[N\] at the end of the step,
    /// consuming the forces queued with [`TimeIntegrator::apply_nodal_forces`].
    fn step(&mut self, model: &FemModel, f: &[f64]) -> Result<()>;
    /// Current time \[s\].
    fn time(&self) -> f64;
    /// Time step \[s\].
    fn dt(&self) -> f64;
    /// Full displacement vector \[m\].
    fn displacement(&self) -> &[f64];
    /// Full velocity vector \[m/s\].
    fn velocity(&self) -> &[f64];
    /// Queues nodal forces \[N\] acting now (e.g. DEM contact forces at the current
    /// configuration). Central difference adds them to the current acceleration before its
    /// next step (no lag); Newmark adds them to the load at the end of its next step.
    fn apply_nodal_forces(&mut self, nodes: &[usize], forces: &[[f64; 3]]);

    /// Displacement \[m\] per node.
    fn nodal_displacements(&self) -> Vec<[f64; 3]> {
        self.displacement()
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect()
    }

    /// Velocity \[m/s\] per node.
    fn nodal_velocities(&self) -> Vec<[f64; 3]> {
        self.velocity()
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect()
    }
}

/// Adds queued nodal forces to a full vector.
fn queue_forces(queue: &mut [f64], nodes: &[usize], forces: &[[f64; 3]]) {
    for (&n, f) in nodes.iter().zip(forces) {
        for d in 0..3 {
            queue[3 * n + d] += f[d];
        }
    }
}

/// The queue restricted to the free DOFs; clears the queue.
fn take_queue(model: &FemModel, queue: &mut [f64]) -> Vec<f64> {
    let r = model.dofs().restrict(queue);
    queue.fill(0.0);
    r
}
