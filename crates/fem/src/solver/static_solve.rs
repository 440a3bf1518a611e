//! Linear static solve `K u = f` by sparse Cholesky.

use super::Factorization;
use crate::error::Result;
use crate::model::FemModel;

/// A factorised stiffness matrix, reusable for many load cases.
#[derive(Debug, Clone)]
pub struct StaticSolver {
    factor: Factorization,
}

impl StaticSolver {
    /// Factorises the reduced stiffness (fails with `NotPositiveDefinite` if under-supported).
    pub fn try_new(model: &FemModel) -> Result<Self> {
        Ok(Self {
            factor: model.factorize(model.stiffness_values())?,
        })
    }

    /// Full displacement vector [m] for the full load vector `f` [N].
    pub fn solve(&self, model: &FemModel, f: &[f64]) -> Vec<f64> {
        let mut r = model.effective_load(f);
        self.factor.solve_in_place(&mut r);
        model.expand_displacement(&r)
    }
}

/// One-shot static solve: full displacement [m] for the full load `f` [N].
pub fn solve_static(model: &FemModel, f: &[f64]) -> Result<Vec<f64>> {
    Ok(StaticSolver::try_new(model)?.solve(model, f))
}
