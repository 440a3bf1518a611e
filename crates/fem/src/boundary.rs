//! Dirichlet constraints and the free-DOF numbering used for elimination.
//!
//! DOF `3 n + i` is component `i` (x, y, z) of node `n`. Constrained DOFs are eliminated:
//! the solvers work on the reduced system of free DOFs, with prescribed values moved to the
//! right-hand side.

use std::collections::BTreeMap;

use crate::error::{FemError, Result};

/// Prescribed displacement components, collected before the model is built.
#[derive(Debug, Clone, Default)]
pub struct Constraints {
    prescribed: BTreeMap<usize, f64>,
}

impl Constraints {
    /// No constraints.
    pub fn new() -> Self {
        Self::default()
    }

    /// Fixes (zero displacement) the selected components `[x, y, z]` of `nodes`.
    pub fn fix(&mut self, nodes: &[usize], components: [bool; 3]) -> &mut Self {
        for &n in nodes {
            for (i, &on) in components.iter().enumerate() {
                if on {
                    self.prescribed.insert(3 * n + i, 0.0);
                }
            }
        }
        self
    }

    /// Prescribes displacement `value` \[m\] for component `component` (0..3) of `node`.
    pub fn prescribe(&mut self, node: usize, component: usize, value: f64) -> &mut Self {
        self.prescribed.insert(3 * node + component, value);
        self
    }

    /// Number of constrained DOFs.
    pub fn len(&self) -> usize {
        self.prescribed.len()
    }

    /// True when nothing is constrained.
    pub fn is_empty(&self) -> bool {
        self.prescribed.is_empty()
    }
}

/// Marks the equation number of a constrained DOF.
pub const CONSTRAINED: usize = usize::MAX;

/// Map between the full DOF vector (3 per node) and the reduced vector of free DOFs.
#[derive(Debug, Clone)]
pub struct DofMap {
    equation: Vec<usize>,
    free: Vec<usize>,
    prescribed: Vec<f64>,
    nonzero_prescribed: bool,
}

impl DofMap {
    /// Numbers the free DOFs of a mesh with `n_nodes` nodes in increasing DOF order.
    pub fn try_new(n_nodes: usize, constraints: &Constraints) -> Result<Self> {
        let n = 3 * n_nodes;
        let mut prescribed = vec![0.0; n];
        let mut equation = vec![0; n];
        for (&dof, &value) in &constraints.prescribed {
            if dof >= n {
                return Err(FemError::InvalidInput(format!(
                    "constrained DOF {dof} out of range"
                )));
            }
            equation[dof] = CONSTRAINED;
            prescribed[dof] = value;
        }
        let mut free = Vec::with_capacity(n - constraints.len());
        for (dof, eq) in equation.iter_mut().enumerate() {
            if *eq != CONSTRAINED {
                *eq = free.len();
                free.push(dof);
            }
        }
        let nonzero_prescribed = prescribed.iter().any(|&v| v != 0.0);
        Ok(Self {
            equation,
            free,
            prescribed,
            nonzero_prescribed,
        })
    }

    /// Total number of DOFs (3 × nodes).
    pub fn n_dofs(&self) -> usize {
        self.equation.len()
    }

    /// Number of free DOFs (size of the reduced system).
    pub fn n_free(&self) -> usize {
        self.free.len()
    }

    /// Equation number of a DOF, or [`CONSTRAINED`].
    pub fn equation(&self, dof: usize) -> usize {
        self.equation[dof]
    }

    /// True if the DOF is constrained.
    pub fn is_constrained(&self, dof: usize) -> bool {
        self.equation[dof] == CONSTRAINED
    }

    /// Prescribed values (full length; zero at free DOFs) \[m\].
    pub fn prescribed(&self) -> &[f64] {
        &self.prescribed
    }

    /// True if any prescribed value is non-zero.
    pub fn has_nonzero_prescribed(&self) -> bool {
        self.nonzero_prescribed
    }

    /// Extracts the free entries of a full DOF vector.
    pub fn restrict(&self, full: &[f64]) -> Vec<f64> {
        self.free.iter().map(|&d| full[d]).collect()
    }

    /// Full DOF vector from free values, constrained entries set to `constrained_value(dof)`.
    pub fn expand_with(
        &self,
        reduced: &[f64],
        constrained_value: impl Fn(usize) -> f64,
    ) -> Vec<f64> {
        (0..self.n_dofs())
            .map(|d| match self.equation[d] {
                CONSTRAINED => constrained_value(d),
                eq => reduced[eq],
            })
            .collect()
    }

    /// Writes free values into an existing full vector (constrained entries untouched).
    pub fn scatter_into(&self, reduced: &[f64], full: &mut [f64]) {
        for (eq, &d) in self.free.iter().enumerate() {
            full[d] = reduced[eq];
        }
    }
}

/// Adds the force `force` \[N\] to each node of `nodes` in a full DOF load vector `f`.
pub fn add_nodal_force(f: &mut [f64], nodes: &[usize], force: [f64; 3]) {
    for &n in nodes {
        for i in 0..3 {
            f[3 * n + i] += force[i];
        }
    }
}
