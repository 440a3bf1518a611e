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

    /// The factorisation of the reduced stiffness.
    pub fn factorization(&self) -> &Factorization {
        &self.factor
    }

    /// Full displacement vector \[m\] for the full load vector `f` \[N\].
    pub fn solve(&self, model: &FemModel, f: &[f64]) -> Vec<f64> {
        let mut r = model.effective_load(f);
        self.factor.solve_in_place(&mut r);
        model.expand_displacement(&r)
    }
}

/// One-shot static solve: full displacement \[m\] for the full load `f` \[N\].
pub fn solve_static(model: &FemModel, f: &[f64]) -> Result<Vec<f64>> {
    Ok(StaticSolver::try_new(model)?.solve(model, f))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prelude::*;

    #[test]
    fn unsupported_structure_is_not_positive_definite() {
        // only z fixed on the bottom: in-plane rigid motions remain
        let mesh = box_mesh(ElementKind::Tet4, [1.0, 1.0, 1.0], [2, 2, 2]).unwrap();
        let mut bc = Constraints::new();
        bc.fix(mesh.node_set("z_min").unwrap(), [false, false, true]);
        let model = FemModel::try_new(
            mesh,
            ElasticMaterial::try_new(1e9, 0.3, 1000.0).unwrap(),
            &bc,
        )
        .unwrap();
        let err = StaticSolver::try_new(&model).unwrap_err();
        assert!(matches!(err, FemError::NotPositiveDefinite { .. }), "{err}");
    }
}
