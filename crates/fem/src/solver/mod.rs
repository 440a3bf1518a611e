//! Linear solvers: sparse Cholesky wrapper, static solve, implicit Newmark and explicit
//! central difference time integration.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::linalg::LltError;
use faer::{MatMut, Side};

use crate::assembly::SparsityPattern;
use crate::error::{FemError, Result};
use crate::model::FemModel;
use tephra_io::checkpoint::{CheckpointError, StateReader, StateWriter};

mod central_difference;
mod newmark;
mod static_solve;

pub use central_difference::{critical_time_step, damped_critical_time_step, CentralDifference};
pub use newmark::{GroundSpring, Newmark};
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

/// What a damper acting alone along weighted DOFs g did over its interval
/// ([`CentralDifference::damp_along`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DamperKick {
    /// Impulse λ per unit weight: DOF j received g_j λ \[N s\] (constrained DOFs through
    /// their support).
    pub impulse: f64,
    /// Kinetic energy the damper removed \[J\].
    pub dissipated: f64,
}

/// The exact damper of coefficient `gamma` \[kg/s\] acting alone for `tau` \[s\] on
/// w = gᵀv along the weighted DOFs `g` (full DOF, weight) with the lumped mass `m` (free
/// DOFs), the velocity of each free DOF given by `velocity(dof, equation)`: the kick and each
/// free DOF's velocity change (full DOF, equation, Δv) \[m/s\].
fn damper_kick(
    model: &FemModel,
    m: &[f64],
    (g, gamma, tau): (&[(usize, f64)], f64, f64),
    velocity: impl Fn(usize, usize) -> f64,
) -> (DamperKick, Vec<(usize, usize, f64)>) {
    let dofs = model.dofs();
    let free: Vec<(usize, usize, f64)> = g
        .iter()
        .filter(|(dof, _)| !dofs.is_constrained(*dof))
        .map(|&(dof, w)| (dof, dofs.equation(dof), w))
        .collect();
    let (w0, s) = free.iter().fold((0.0, 0.0), |(w, s), &(dof, e, g)| {
        (w + g * velocity(dof, e), s + g * g / m[e])
    });
    if s == 0.0 {
        return (DamperKick::default(), Vec::new());
    }
    let w1 = w0 * (-gamma * s * tau).exp();
    let impulse = (w1 - w0) / s;
    let changes = free
        .into_iter()
        .map(|(dof, e, g)| (dof, e, g * impulse / m[e]))
        .collect();
    let kick = DamperKick {
        impulse,
        dissipated: 0.5 * (w0 * w0 - w1 * w1) / s,
    };
    (kick, changes)
}

/// Rayleigh damping `C = α M + β K`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RayleighDamping {
    /// Mass-proportional coefficient α \[1/s\] (default 0).
    pub alpha: f64,
    /// Stiffness-proportional coefficient β \[s\] (default 0).
    pub beta: f64,
}

/// The time, step and full-DOF state every time integrator keeps, and its queue of nodal
/// forces: what the DEM coupling reads and writes.
#[derive(Debug, Clone)]
pub struct StepState {
    /// Time step \[s\].
    dt: f64,
    /// Current time \[s\].
    time: f64,
    /// Full displacement vector, prescribed values included \[m\].
    u_full: Vec<f64>,
    /// Full velocity vector, zero at constrained DOFs \[m/s\].
    v_full: Vec<f64>,
    /// Nodal forces queued for the next step, full DOFs \[N\].
    queue: Vec<f64>,
    /// Energy dissipated by the Rayleigh damping since the start \[J\].
    damping_work: f64,
}

impl StepState {
    /// At rest at t = 0 (prescribed displacements applied) with step `dt` \[s\].
    fn at_rest(model: &FemModel, dt: f64) -> Self {
        let nd = model.dofs().n_dofs();
        Self {
            dt,
            time: 0.0,
            u_full: model.expand_displacement(&vec![0.0; model.dofs().n_free()]),
            v_full: vec![0.0; nd],
            queue: vec![0.0; nd],
            damping_work: 0.0,
        }
    }

    /// Sets the full vectors from the free-DOF displacement `u` \[m\] and velocity `v` \[m/s\].
    fn set(&mut self, model: &FemModel, u: &[f64], v: &[f64]) {
        self.u_full = model.expand_displacement(u);
        self.v_full = model.dofs().expand_with(v, |_| 0.0);
    }

    /// Ends a step: advances the time by Δt and writes the free-DOF displacement `u` \[m\]
    /// and velocity `v` \[m/s\] into the full vectors.
    fn advance(&mut self, model: &FemModel, u: &[f64], v: &[f64]) {
        self.time += self.dt;
        model.dofs().scatter_into(u, &mut self.u_full);
        model.dofs().scatter_into(v, &mut self.v_full);
    }

    /// The queued forces restricted to the free DOFs \[N\]; clears the queue.
    fn take_queue(&mut self, model: &FemModel) -> Vec<f64> {
        let r = model.dofs().restrict(&self.queue);
        self.queue.fill(0.0);
        r
    }
}

mod sealed {
    /// An integrator's [`super::StepState`], reached only inside the crate: a caller that
    /// could replace it would change Δt behind Newmark's factorisation.
    pub trait HasStepState {
        /// The time, step and full-DOF state.
        fn state(&self) -> &super::StepState;
        /// The same, to queue forces into.
        fn state_mut(&mut self) -> &mut super::StepState;
        /// The integrator's own free-DOF vectors (displacement, velocity or half-step
        /// velocity, acceleration), for a checkpoint.
        fn own_vectors(&self) -> [&Vec<f64>; 3];
        /// The same, to restore them.
        fn own_vectors_mut(&mut self) -> [&mut Vec<f64>; 3];
    }
}

/// A time integrator of the semi-discrete equations, also the DEM-coupling interface
/// (implemented by [`Newmark`] and [`CentralDifference`]; sealed).
pub trait TimeIntegrator: sealed::HasStepState {
    /// Advances one step with the external full-DOF load `f` \[N\] at the end of the step,
    /// consuming the forces queued with [`TimeIntegrator::apply_nodal_forces`].
    fn step(&mut self, model: &FemModel, f: &[f64]) -> Result<()>;

    /// Current time \[s\].
    fn time(&self) -> f64 {
        self.state().time
    }
    /// Time step \[s\].
    fn dt(&self) -> f64 {
        self.state().dt
    }
    /// Full displacement vector \[m\].
    fn displacement(&self) -> &[f64] {
        &self.state().u_full
    }
    /// Full velocity vector \[m/s\].
    fn velocity(&self) -> &[f64] {
        &self.state().v_full
    }
    /// Energy the Rayleigh damping has dissipated since the start, Σ Δt v̄ᵀ C v̄ over the
    /// steps with v̄ the velocity the step's damping force acts with (Newmark: the mean of its
    /// end velocities, for which the discrete energy balance is exact; central difference:
    /// the half-step velocity) \[J\].
    fn damping_dissipation(&self) -> f64 {
        self.state().damping_work
    }
    /// Queues nodal forces \[N\] acting now (e.g. DEM contact forces at the current
    /// configuration). Central difference adds them to the current acceleration before its
    /// next step (no lag); Newmark adds them to the load at the end of its next step.
    fn apply_nodal_forces(&mut self, nodes: &[usize], forces: &[[f64; 3]]) {
        let queue = &mut self.state_mut().queue;
        for (&n, f) in nodes.iter().zip(forces) {
            for d in 0..3 {
                queue[3 * n + d] += f[d];
            }
        }
    }

    /// Appends the state a step changes (time, damping's dissipation, full vectors, queued
    /// forces, the integrator's own vectors) to a checkpoint section, as bits.
    fn save_state(&self, w: &mut StateWriter) {
        let s = self.state();
        w.f64(s.time);
        w.f64(s.damping_work);
        for v in [&s.u_full, &s.v_full, &s.queue] {
            w.f64s(v);
        }
        for v in self.own_vectors() {
            w.f64s(v);
        }
    }

    /// Restores the state written by [`TimeIntegrator::save_state`] into this integrator,
    /// built for the same model and step: it then continues bitwise.
    fn restore_state(&mut self, r: &mut StateReader) -> std::result::Result<(), CheckpointError> {
        let time = r.f64()?;
        let damping_work = r.f64()?;
        let mut full = Vec::new();
        for _ in 0..3 {
            full.push(r.f64s()?);
        }
        let mut own = Vec::new();
        for _ in 0..3 {
            own.push(r.f64s()?);
        }
        let s = self.state_mut();
        if full.iter().any(|v| v.len() != s.u_full.len()) {
            return Err(r.error("the plate's full vectors do not fit its model"));
        }
        s.time = time;
        s.damping_work = damping_work;
        let mut full = full.into_iter();
        for v in [&mut s.u_full, &mut s.v_full, &mut s.queue] {
            *v = full.next().expect("three vectors");
        }
        let mut own = own.into_iter();
        for v in self.own_vectors_mut() {
            let saved = own.next().expect("three vectors");
            if saved.len() != v.len() {
                return Err(r.error("the plate's free vectors do not fit its model"));
            }
            *v = saved;
        }
        Ok(())
    }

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

#[cfg(test)]
pub(crate) mod tests {
    use crate::prelude::*;

    /// A TET4 beam 1 × 0.2 × 0.1 m (5 × 1 × 1 divisions, E = 1 GPa, ν = 0.3, ρ = 1000),
    /// clamped at `x_min`: the model, the `x_max` nodes and a full-DOF load of −1 N in z on
    /// each of them.
    pub(crate) fn tip_loaded_cantilever() -> (FemModel, Vec<usize>, Vec<f64>) {
        let mesh = box_mesh(ElementKind::Tet4, [1.0, 0.2, 0.1], [5, 1, 1]).unwrap();
        let mut bc = Constraints::new();
        bc.fix(mesh.node_set("x_min").unwrap(), [true; 3]);
        let tip = mesh.node_set("x_max").unwrap().to_vec();
        let model = FemModel::try_new(
            mesh,
            ElasticMaterial::try_new(1e9, 0.3, 1000.0).unwrap(),
            &bc,
        )
        .unwrap();
        let mut f = vec![0.0; model.dofs().n_dofs()];
        add_nodal_force(&mut f, &tip, [0.0, 0.0, -1.0]);
        (model, tip, f)
    }
}
