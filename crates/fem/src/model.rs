//! The assembled finite-element model: mesh, material, constraints, the reduced stiffness
//! and mass matrices on the free DOFs, the boundary surface, and load / output helpers.

use std::sync::OnceLock;

use faer::sparse::linalg::solvers::SymbolicLlt;
use faer::Side;

use crate::assembly::{
    element_products, lumped_mass_into, mass_into, stiffness_into, Assembler, SparsityPattern,
};
use crate::boundary::{Constraints, DofMap};
use crate::element::MAX_NODES;
use crate::error::{FemError, Result};
use crate::material::ElasticMaterial;
use crate::mesh::TetMesh;
use crate::solver::Factorization;
use crate::surface::BoundarySurface;

/// A linear-elastic model with Dirichlet constraints eliminated.
#[derive(Debug)]
pub struct FemModel {
    mesh: TetMesh,
    material: ElasticMaterial,
    dofs: DofMap,
    surface: BoundarySurface,
    assembler: Assembler,
    stiffness: Vec<f64>,
    mass: Vec<f64>,
    lumped_mass: Vec<f64>,
    symbolic: OnceLock<SymbolicLlt<usize>>,
}

impl FemModel {
    /// Assembles stiffness, consistent and lumped mass on the free DOFs of `mesh`.
    pub fn try_new(
        mesh: TetMesh,
        material: ElasticMaterial,
        constraints: &Constraints,
    ) -> Result<Self> {
        let dofs = DofMap::try_new(mesh.n_nodes(), constraints)?;
        if dofs.n_free() == 0 {
            return Err(FemError::InvalidInput("every DOF is constrained".into()));
        }
        let assembler = Assembler::new(&mesh, &dofs);
        let kind = mesh.kind();
        let lame = material.lame;
        let stiffness = assembler.assemble(&mesh, |x, k| stiffness_into(kind, x, &lame, k));
        let mass = assembler.assemble(&mesh, |x, m| mass_into(kind, x, material.density, m));
        let mut lumped_full = vec![0.0; mesh.n_nodes()];
        let mut l = [0.0; MAX_NODES];
        for e in 0..mesh.n_elements() {
            lumped_mass_into(kind, &mesh.element_coords(e), material.density, &mut l);
            for (a, &n) in mesh.element(e).iter().enumerate() {
                lumped_full[n] += l[a];
            }
        }
        let lumped: Vec<f64> = (0..dofs.n_dofs()).map(|d| lumped_full[d / 3]).collect();
        let lumped_mass = dofs.restrict(&lumped);
        let surface = BoundarySurface::extract(&mesh);
        Ok(Self {
            mesh,
            material,
            dofs,
            surface,
            assembler,
            stiffness,
            mass,
            lumped_mass,
            symbolic: OnceLock::new(),
        })
    }

    /// The mesh.
    pub fn mesh(&self) -> &TetMesh {
        &self.mesh
    }

    /// The material.
    pub fn material(&self) -> &ElasticMaterial {
        &self.material
    }

    /// Free-DOF numbering and prescribed values.
    pub fn dofs(&self) -> &DofMap {
        &self.dofs
    }

    /// Boundary surface (contact surface for the DEM coupling).
    pub fn surface(&self) -> &BoundarySurface {
        &self.surface
    }

    /// Pattern of the reduced matrices (lower triangle on the free DOFs).
    pub fn pattern(&self) -> &SparsityPattern {
        self.assembler.pattern()
    }

    /// Reduced stiffness values \[N/m\] on [`Self::pattern`].
    pub fn stiffness_values(&self) -> &[f64] {
        &self.stiffness
    }

    /// Reduced consistent mass values \[kg\] on [`Self::pattern`].
    pub fn mass_values(&self) -> &[f64] {
        &self.mass
    }

    /// Lumped mass \[kg\] of each free DOF.
    pub fn lumped_mass(&self) -> &[f64] {
        &self.lumped_mass
    }

    /// Total mass ρV \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.material.density * self.mesh.volume()
    }

    /// Cholesky factorisation of the matrix with `values` on the reduced pattern; the
    /// symbolic analysis (ordering, elimination tree) is computed once per model.
    pub fn factorize(&self, values: &[f64]) -> Result<Factorization> {
        let symbolic = match self.symbolic.get() {
            Some(s) => s.clone(),
            None => {
                let s = SymbolicLlt::try_new(self.pattern().symbolic(), Side::Lower)
                    .map_err(|e| FemError::LinearAlgebra(format!("{e:?}")))?;
                self.symbolic.get_or_init(|| s).clone()
            }
        };
        Factorization::try_new(symbolic, self.pattern(), values)
    }

    /// Element-wise `K u` \[N\] for a full DOF vector `u` \[m\] (all DOFs, constrained included).
    pub fn internal_forces(&self, u: &[f64]) -> Vec<f64> {
        let kind = self.mesh.kind();
        let lame = self.material.lame;
        element_products(&self.mesh, u, |x, k| stiffness_into(kind, x, &lame, k))
    }

    /// Reduced right-hand side `f_free − K_fc u_c` for a full load vector `f` \[N\].
    pub fn effective_load(&self, f: &[f64]) -> Vec<f64> {
        let mut r = self.dofs.restrict(f);
        if self.dofs.has_nonzero_prescribed() {
            let kc = self
                .dofs
                .restrict(&self.internal_forces(self.dofs.prescribed()));
            r.iter_mut().zip(kc).for_each(|(a, b)| *a -= b);
        }
        r
    }

    /// Full displacement vector \[m\] from free values (constrained entries prescribed).
    pub fn expand_displacement(&self, reduced: &[f64]) -> Vec<f64> {
        let p = self.dofs.prescribed();
        self.dofs.expand_with(reduced, |d| p[d])
    }

    /// Reaction forces \[N\] `K u − f` at constrained DOFs (zero elsewhere), full length.
    pub fn reactions(&self, u: &[f64], f: &[f64]) -> Vec<f64> {
        let fi = self.internal_forces(u);
        (0..self.dofs.n_dofs())
            .map(|d| {
                if self.dofs.is_constrained(d) {
                    fi[d] - f[d]
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// Consistent nodal forces \[N\] of pressure `p` \[Pa\] on the boundary triangles whose
    /// nodes all lie in `set` (positive pressure pushes inward), as a full DOF vector.
    pub fn pressure_load(&self, set: &[usize], p: f64) -> Vec<f64> {
        let mut f = vec![0.0; self.dofs.n_dofs()];
        let tris = self.surface.triangles_in_set(set);
        self.surface
            .add_pressure_load(self.mesh.points(), &tris, p, &mut f);
        f
    }

    /// Locates `point` \[m\] in the mesh for repeated interpolation; `None` if it lies outside
    /// every element (straight-edged elements assumed).
    pub fn locate(&self, point: [f64; 3]) -> Option<Probe> {
        let kind = self.mesh.kind();
        let mut best: Option<(f64, usize, [f64; 3])> = None;
        for e in 0..self.mesh.n_elements() {
            let x = self.mesh.element_coords(e);
            let Some(xi) = reference_coordinates(&x, point) else {
                continue;
            };
            let outside = -[1.0 - xi[0] - xi[1] - xi[2], xi[0], xi[1], xi[2]]
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            if best.is_none_or(|b| outside < b.0) {
                best = Some((outside, e, xi));
            }
            if outside <= 0.0 {
                break;
            }
        }
        let (outside, element, xi) = best?;
        if outside > 1e-9 {
            return None;
        }
        let mut weights = [0.0; MAX_NODES];
        kind.shape(xi, &mut weights);
        let mut nodes = [0; MAX_NODES];
        nodes[..kind.nodes()].copy_from_slice(self.mesh.element(element));
        Some(Probe {
            element,
            nodes,
            weights,
            len: kind.nodes(),
        })
    }

    /// Interpolates a full nodal vector field (e.g. displacement \[m\]) at `point` \[m\].
    pub fn probe(&self, field: &[f64], point: [f64; 3]) -> Option<[f64; 3]> {
        self.locate(point).map(|p| p.value(field))
    }
}

/// A located point: element and shape-function weights of its nodes.
#[derive(Debug, Clone, Copy)]
pub struct Probe {
    /// Element containing the point.
    pub element: usize,
    nodes: [usize; MAX_NODES],
    weights: [f64; MAX_NODES],
    len: usize,
}

impl Probe {
    /// Interpolated value of a full nodal vector field (3 components per node).
    pub fn value(&self, field: &[f64]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for a in 0..self.len {
            for d in 0..3 {
                out[d] += self.weights[a] * field[3 * self.nodes[a] + d];
            }
        }
        out
    }
}

/// Reference coordinates of `p` in the affine map of the element's corners.
fn reference_coordinates(x: &[[f64; 3]], p: [f64; 3]) -> Option<[f64; 3]> {
    let m = nalgebra::Matrix3::from_fn(|r, c| x[c + 1][r] - x[0][r]);
    let rhs = nalgebra::Vector3::from_fn(|r, _| p[r] - x[0][r]);
    m.try_inverse().map(|inv| {
        let v = inv * rhs;
        [v[0], v[1], v[2]]
    })
}
