//! Support reactions of a finite-element plate: the total force the constrained nodes exert
//! on the plate, what a load cell under the supports measures (with the opposite sign).
//!
//! At the constrained DOFs c the equation of motion gives the reaction
//! r_c = (K u + C v + M a)_c − f_c with C = αM + βK, u, v, a the full DOF vectors
//! (a_c = v_c = 0 at fixed supports) and f the applied nodal forces. Only its sum per
//! direction is wanted, so [`SupportRows`] keeps, per direction x, the sums of the constrained
//! rows of K and of the consistent M, s_K,x = Σ_{c ∈ x} K_c· and s_M,x = Σ_{c ∈ x} M_c·
//! (assembled once from the elements that touch a support); a reaction is then six dot
//! products: R_x = s_K,x · (u + βv) + s_M,x · (a + αv) − Σ_{c ∈ x} f_c.
use nalgebra::Vector3;
use tephra_fem::assembly::{mass_into, stiffness_into};
use tephra_fem::element::MAX_NODES;
use tephra_fem::model::FemModel;
use tephra_fem::solver::RayleighDamping;

type V3 = Vector3<f64>;

/// The constrained rows of a model's stiffness and consistent mass, summed per direction.
#[derive(Debug, Clone)]
pub struct SupportRows {
    /// s_K,x for x = 0, 1, 2: full-DOF vectors [N/m].
    stiffness: [Vec<f64>; 3],
    /// s_M,x for x = 0, 1, 2: full-DOF vectors [kg].
    mass: [Vec<f64>; 3],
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
    /// ā [m/s²], with the consistent mass (`None` for a lumped mass).
    acceleration: Option<&'a [f64]>,
    /// Whether the mass is lumped (the α M v̄ term vanishes at the constrained rows too).
    lumped: bool,
}

impl SupportRows {
    /// The summed constrained rows of `model` (zero vectors if nothing is constrained).
    pub fn new(model: &FemModel) -> Self {
        let n = model.dofs().n_dofs();
        let constrained: Vec<bool> = (0..n).map(|d| model.dofs().is_constrained(d)).collect();
        let (stiffness, mass) = summed_rows(model, &|d| constrained[d], true);
        SupportRows {
            stiffness,
            mass,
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

    /// Mean reaction [N] over a Newmark average-acceleration step of `dt` [s] from the full
    /// displacement and velocity `start` to `end` ([m], [m/s]) under the full nodal loads
    /// `loads` [N] at its start and end: the trapezoidal mean of the end values, which the
    /// scheme's equation holds at, with ū = (u₀ + u₁)/2, v̄ = (v₀ + v₁)/2 and
    /// ā = (a₀ + a₁)/2 = (v₁ − v₀)/Δt.
    pub fn newmark_mean(
        &self,
        start: (&[f64], &[f64]),
        end: (&[f64], &[f64]),
        dt: f64,
        loads: (&[f64], &[f64]),
        damping: RayleighDamping,
    ) -> V3 {
        let mid = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter().zip(b).map(|(a, b)| 0.5 * (a + b)).collect()
        };
        let rate: Vec<f64> = end
            .1
            .iter()
            .zip(start.1)
            .map(|(a, b)| (a - b) / dt)
            .collect();
        let (u, v) = (mid(start.0, end.0), mid(start.1, end.1));
        let state = MeanState {
            displacement: Some(&u),
            velocity: Some(&v),
            acceleration: Some(&rate),
            lumped: false,
        };
        self.reaction(&state, &mid(loads.0, loads.1), damping)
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
            acceleration: None,
            lumped: true,
        };
        self.reaction(&state, load, damping)
    }

    /// Total reaction [N] of the supports on the plate in the mean `state` under the mean
    /// full-DOF nodal forces `force` [N] with Rayleigh `damping`.
    fn reaction(&self, state: &MeanState, force: &[f64], damping: RayleighDamping) -> V3 {
        let dot = |s: &[f64], w: &[f64]| s.iter().zip(w).map(|(s, w)| s * w).sum::<f64>();
        V3::from_fn(|x, _| {
            let (s_k, s_m) = (&self.stiffness[x], &self.mass[x]);
            let mut r = 0.0;
            if let Some(u) = state.displacement {
                r += dot(s_k, u);
            }
            if let Some(v) = state.velocity {
                r += damping.beta * dot(s_k, v);
                if !state.lumped {
                    r += damping.alpha * dot(s_m, v);
                }
            }
            if let Some(a) = state.acceleration {
                r += dot(s_m, a);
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

/// Momentum weights of `model` per direction x: m_x = Σ_{rows a ∈ x} M_a·, the column sums
/// of the full consistent mass over the rows of direction x [kg], so that the plate's
/// momentum is P_x = m_x · v for a full velocity vector v.
pub fn momentum_weights(model: &FemModel) -> [Vec<f64>; 3] {
    summed_rows(model, &|_| true, false).1
}

/// Σ over the rows of direction x that `keep` selects (full DOF indices) of the full
/// stiffness (if `with_stiffness`, else zero) and of the full consistent mass, assembled
/// element by element over the elements that have such a row.
fn summed_rows(
    model: &FemModel,
    keep: &dyn Fn(usize) -> bool,
    with_stiffness: bool,
) -> ([Vec<f64>; 3], [Vec<f64>; 3]) {
    let mesh = model.mesh();
    let kind = mesh.kind();
    let nd = 3 * kind.nodes();
    let n = model.dofs().n_dofs();
    let zero = || [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let (mut stiffness, mut mass) = (zero(), zero());
    let (lame, density) = (model.material().lame, model.material().density);
    let mut ke = [0.0; 9 * MAX_NODES * MAX_NODES];
    let mut me = [0.0; 9 * MAX_NODES * MAX_NODES];
    for e in 0..mesh.n_elements() {
        let conn = mesh.element(e);
        let dof = |a: usize| 3 * conn[a / 3] + a % 3;
        if !(0..nd).any(|a| keep(dof(a))) {
            continue;
        }
        let x = mesh.element_coords(e);
        if with_stiffness {
            stiffness_into(kind, &x, &lame, &mut ke);
        }
        mass_into(kind, &x, density, &mut me);
        for a in (0..nd).filter(|&a| keep(dof(a))) {
            for b in 0..nd {
                if with_stiffness {
                    stiffness[a % 3][dof(b)] += ke[a * nd + b];
                }
                mass[a % 3][dof(b)] += me[a * nd + b];
            }
        }
    }
    (stiffness, mass)
}
