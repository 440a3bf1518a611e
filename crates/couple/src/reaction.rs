//! Support reactions of a finite-element plate: the total force the constrained nodes exert
//! on the plate, what a load cell under the supports measures (with the opposite sign).
//!
//! At the constrained DOFs c the equation of motion gives the reaction
//! r_c = (K u + C v + M a)_c − f_c with C = αM + βK, u, v, a the full DOF vectors
//! (a_c = v_c = 0 at fixed supports) and f the applied nodal forces. The coupled plate's
//! integrators carry the lumped mass, whose constrained rows do not reach the free DOFs, so
//! that r_c = (K (u + βv))_c − f_c. Only its sum per direction is wanted, so [`SupportRows`]
//! keeps, per direction x, the sum of the constrained rows of K, s_K,x = Σ_{c ∈ x} K_c·
//! (assembled once from the elements that touch a support); a reaction is then three dot
//! products: R_x = s_K,x · (u + βv) − Σ_{c ∈ x} f_c.
use nalgebra::Vector3;
use tephra_fem::assembly::stiffness_into;
use tephra_fem::element::MAX_NODES;
use tephra_fem::model::FemModel;
use tephra_fem::solver::RayleighDamping;

type V3 = Vector3<f64>;

/// The constrained rows of a model's stiffness, summed per direction.
#[derive(Debug, Clone)]
pub struct SupportRows {
    /// s_K,x for x = 0, 1, 2: full-DOF vectors [N/m].
    stiffness: [Vec<f64>; 3],
    /// Whether each full DOF is constrained.
    constrained: Vec<bool>,
}

/// Interval means of the plate's full DOF vectors, from which a mean reaction follows
/// linearly; a term is `None` where the scheme makes it vanish at the constrained rows.
#[derive(Debug, Clone, Copy, Default)]
struct MeanState<'a> {
    /// ū [m].
    displacement: Option<&'a [f64]>,
    /// v̄ [m/s].
    velocity: Option<&'a [f64]>,
}

impl SupportRows {
    /// The summed constrained rows of `model` (zero vectors if nothing is constrained).
    pub fn new(model: &FemModel) -> Self {
        let n = model.dofs().n_dofs();
        let constrained: Vec<bool> = (0..n).map(|d| model.dofs().is_constrained(d)).collect();
        let stiffness = summed_stiffness_rows(model, &|d| constrained[d]);
        SupportRows {
            stiffness,
            constrained,
        }
    }

    /// Reaction [N] in static equilibrium at the full displacement `u` [m] under the full
    /// nodal `load` [N]: Σ_c (K u − f)_c.
    pub fn static_reaction(&self, u: &[f64], load: &[f64]) -> V3 {
        let state = MeanState {
            displacement: Some(u),
            ..Default::default()
        };
        self.reaction(&state, load, RayleighDamping::default())
    }

    /// Mean reaction [N] over a Newmark average-acceleration step with the
    /// lumped mass from the full displacement and velocity `start` to `end` ([m], [m/s])
    /// under the full nodal `load` [N] held over it: the trapezoidal mean of the end values,
    /// which the scheme's equation holds at, with ū = (u₀ + u₁)/2 and v̄ = (v₀ + v₁)/2; the
    /// lumped mass has no M a or α M v at the constrained rows.
    pub fn newmark_mean(
        &self,
        start: (&[f64], &[f64]),
        end: (&[f64], &[f64]),
        load: &[f64],
        damping: RayleighDamping,
    ) -> V3 {
        let mid = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter().zip(b).map(|(a, b)| 0.5 * (a + b)).collect()
        };
        let (u, v) = (mid(start.0, end.0), mid(start.1, end.1));
        let state = MeanState {
            displacement: Some(&u),
            velocity: Some(&v),
        };
        self.reaction(&state, load, damping)
    }

    /// Mean reaction [N] over central-difference sub-steps of total length `tau` [s] under
    /// the constant full nodal `load` [N]: `u_mean` the mean of the sub-steps' end
    /// displacements [m], the mean half-step velocity (u_end − u_start)/τ; the lumped mass
    /// has no M a or α M v at the constrained rows. The reaction of the kicks to
    /// O(Δt_FEM/τ), exact at rest.
    pub fn central_difference_mean(
        &self,
        u_mean: &[f64],
        (u_start, u_end): (&[f64], &[f64]),
        tau: f64,
        load: &[f64],
        damping: RayleighDamping,
    ) -> V3 {
        let v: Vec<f64> = u_end
            .iter()
            .zip(u_start)
            .map(|(a, b)| (a - b) / tau)
            .collect();
        let state = MeanState {
            displacement: Some(u_mean),
            velocity: Some(&v),
        };
        self.reaction(&state, load, damping)
    }

    /// Total reaction [N] of the supports on the plate in the mean `state` under the mean
    /// full-DOF nodal forces `force` [N] with Rayleigh `damping`.
    fn reaction(&self, state: &MeanState, force: &[f64], damping: RayleighDamping) -> V3 {
        let dot = |s: &[f64], w: &[f64]| s.iter().zip(w).map(|(s, w)| s * w).sum::<f64>();
        V3::from_fn(|x, _| {
            let s_k = &self.stiffness[x];
            let mut r = 0.0;
            if let Some(u) = state.displacement {
                r += dot(s_k, u);
            }
            if let Some(v) = state.velocity {
                r += damping.beta * dot(s_k, v);
            }
            let applied: f64 = (x..force.len())
                .step_by(3)
                .filter(|&d| self.constrained[d])
                .map(|d| force[d])
                .sum();
            r - applied
        })
    }
}

/// Σ over the rows of direction x that `keep` selects (full DOF indices) of the full
/// stiffness, assembled element by element over the elements that have such a row.
fn summed_stiffness_rows(model: &FemModel, keep: &dyn Fn(usize) -> bool) -> [Vec<f64>; 3] {
    let mesh = model.mesh();
    let kind = mesh.kind();
    let nd = 3 * kind.nodes();
    let n = model.dofs().n_dofs();
    let mut stiffness = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let lame = model.material().lame;
    let mut ke = [0.0; 9 * MAX_NODES * MAX_NODES];
    for e in 0..mesh.n_elements() {
        let conn = mesh.element(e);
        let dof = |a: usize| 3 * conn[a / 3] + a % 3;
        if !(0..nd).any(|a| keep(dof(a))) {
            continue;
        }
        stiffness_into(kind, &mesh.element_coords(e), &lame, &mut ke);
        for a in (0..nd).filter(|&a| keep(dof(a))) {
            for b in 0..nd {
                stiffness[a % 3][dof(b)] += ke[a * nd + b];
            }
        }
    }
    stiffness
}
