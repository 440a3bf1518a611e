//! Explicit central difference (leapfrog) with lumped mass, and its critical time step.
//!
//! `v_{n+½} = v_{n−½} + Δt a_n`, `u_{n+1} = u_n + Δt v_{n+½}`,
//! `a_{n+1} = M_L⁻¹ (f_{n+1} − K u_{n+1} − C v_{n+½})` with `C = α M_L + β K` (damping
//! lagged by half a step). Stable for `Δt < 2/ω_max` when undamped, and below
//! [`damped_critical_time_step`] with damping.

use super::sealed::HasStepState;
use super::{damper_kick, DamperKick, RayleighDamping, StepState, TimeIntegrator};
use crate::assembly::SymmetricRows;
use crate::error::Result;
use crate::model::FemModel;

/// Critical step `2/√λ_max` \[s\] of `M_L⁻¹ K` (free DOFs), undamped, with λ_max from power
/// iteration on `M_L^{-½} K M_L^{-½}` until the Rayleigh quotient changes by less than `1e-10`
/// (at most 5000 iterations). The Rayleigh quotient approaches λ_max from below, so apply a
/// safety factor (e.g. 0.9) to the result.
pub fn critical_time_step(model: &FemModel) -> f64 {
    2.0 / highest_frequency(model)
}

/// Critical step \[s\] of central difference with Rayleigh damping lagged by half a step, as
/// [`CentralDifference`] applies it: ω_max Δt < 2(√(1 + ζ²) − ζ) with ζ = α/(2ω_max) + βω_max/2
/// the damping ratio of the highest mode (the bound of a damped oscillator under the
/// lagged-velocity update, physics.md §6b; with ζ(ω) of Rayleigh damping it is smallest for
/// the highest mode). Equal to [`critical_time_step`] without damping; stiffness-proportional
/// damping shrinks it fast (β ω_max = 2 gives 0.41 of it).
pub fn damped_critical_time_step(model: &FemModel, damping: RayleighDamping) -> f64 {
    let omega = highest_frequency(model);
    let zeta = damping.alpha / (2.0 * omega) + 0.5 * damping.beta * omega;
    2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) / omega
}

/// The highest circular frequency ω_max = √λ_max of `M_L⁻¹ K` \[rad/s\] (power iteration, see
/// [`critical_time_step`]).
fn highest_frequency(model: &FemModel) -> f64 {
    let m = model.lumped_mass();
    let inv_sqrt: Vec<f64> = m.iter().map(|v| 1.0 / v.sqrt()).collect();
    let n = m.len();
    // deterministic pseudo-random start vector (splitmix64)
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    let mut x: Vec<f64> = (0..n)
        .map(|_| {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let mut lambda = 0.0;
    for _ in 0..5000 {
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        x.iter_mut().for_each(|v| *v /= norm);
        let y: Vec<f64> = x.iter().zip(&inv_sqrt).map(|(a, s)| a * s).collect();
        let mut ky = model.pattern().sym_mul(model.stiffness_values(), &y);
        ky.iter_mut().zip(&inv_sqrt).for_each(|(v, s)| *v *= s);
        let rq: f64 = x.iter().zip(&ky).map(|(a, b)| a * b).sum();
        x = ky;
        let done = (rq - lambda).abs() <= 1e-10 * rq;
        lambda = rq;
        if done {
            break;
        }
    }
    lambda.sqrt()
}

/// Explicit central-difference integrator state.
#[derive(Debug, Clone)]
pub struct CentralDifference {
    state: StepState,
    damping: RayleighDamping,
    /// K by full rows, for the product of every step.
    stiffness: SymmetricRows,
    u: Vec<f64>,
    v_half: Vec<f64>,
    a: Vec<f64>,
}

impl CentralDifference {
    /// Starts at rest with step `dt` \[s\] (choose `dt` below [`critical_time_step`]).
    pub fn new(model: &FemModel, dt: f64, damping: RayleighDamping) -> Self {
        let n = model.dofs().n_free();
        Self {
            state: StepState::at_rest(model, dt),
            damping,
            stiffness: SymmetricRows::new(model.pattern(), model.stiffness_values()),
            u: vec![0.0; n],
            v_half: vec![0.0; n],
            a: vec![0.0; n],
        }
    }

    /// The acceleration M⁻¹(r − K u − C v) with the lumped mass, and the power of the damping
    /// force vᵀ C v \[W\] (zero without damping).
    fn acceleration(&self, model: &FemModel, mut r: Vec<f64>, v: &[f64]) -> (Vec<f64>, f64) {
        let mut ku = self.stiffness.mul(&self.u);
        let mut power = 0.0;
        if self.damping.beta != 0.0 {
            let kv = self.stiffness.mul(v);
            power += self.damping.beta * v.iter().zip(&kv).map(|(a, b)| a * b).sum::<f64>();
            ku.iter_mut()
                .zip(kv)
                .for_each(|(a, b)| *a += self.damping.beta * b);
        }
        let m = model.lumped_mass();
        if self.damping.alpha != 0.0 {
            power += self.damping.alpha * v.iter().zip(m).map(|(v, m)| m * v * v).sum::<f64>();
        }
        for i in 0..r.len() {
            r[i] = (r[i] - ku[i] - self.damping.alpha * m[i] * v[i]) / m[i];
        }
        (r, power)
    }

    /// Lets a damper of coefficient `gamma` \[kg/s\] act alone for `tau` \[s\] on the velocity
    /// w = gᵀv of the weighted DOFs `g` (full DOF index, weight; constrained DOFs do not
    /// move): M v̇ = −γ g (gᵀv) with the lumped mass, solved exactly at the present time
    /// (the forces already queued for the next step included in its velocity),
    /// w → w e^{−γ s τ} with s = gᵀM⁻¹g over the free DOFs (the half-step velocity and the
    /// reported velocity change alike).
    /// Unconditionally stable and dissipative: the kinetic energy falls by ½(w₀² − w₁²)/s.
    pub fn damp_along(
        &mut self,
        model: &FemModel,
        g: &[(usize, f64)],
        gamma: f64,
        tau: f64,
    ) -> DamperKick {
        let m = model.lumped_mass();
        // the velocity at the step's time, v½ + Δt/2 (a + q/m) with the forces q queued for
        // the coming step, which act at this time; a change of v½ is the same change of it
        let half = 0.5 * self.state.dt;
        let (queue, v_half, a) = (&self.state.queue, &self.v_half, &self.a);
        let velocity = |dof: usize, e: usize| v_half[e] + half * (a[e] + queue[dof] / m[e]);
        let (kick, changes) = damper_kick(model, m, (g, gamma, tau), velocity);
        for (dof, e, dv) in changes {
            self.v_half[e] += dv;
            self.state.v_full[dof] += dv;
        }
        kick
    }

    /// Sets displacement `u0` \[m\], velocity `v0` \[m/s\] and load `f0` \[N\] at the current time.
    pub fn set_initial_state(&mut self, model: &FemModel, u0: &[f64], v0: &[f64], f0: &[f64]) {
        let dofs = model.dofs();
        self.u = dofs.restrict(u0);
        let v = dofs.restrict(v0);
        self.a = self.acceleration(model, model.effective_load(f0), &v).0;
        self.v_half = v
            .iter()
            .zip(&self.a)
            .map(|(v, a)| v - 0.5 * self.state.dt * a)
            .collect();
        self.state.set(model, &self.u, &v);
    }
}

impl TimeIntegrator for CentralDifference {
    fn step(&mut self, model: &FemModel, f: &[f64]) -> Result<()> {
        let dt = self.state.dt;
        let m = model.lumped_mass();
        for (i, q) in self.state.take_queue(model).into_iter().enumerate() {
            self.a[i] += q / m[i];
        }
        for i in 0..self.u.len() {
            self.v_half[i] += dt * self.a[i];
            self.u[i] += dt * self.v_half[i];
        }
        let (a, damping_power) = self.acceleration(model, model.effective_load(f), &self.v_half);
        self.a = a;
        self.state.damping_work += dt * damping_power;
        let v: Vec<f64> = self
            .v_half
            .iter()
            .zip(&self.a)
            .map(|(v, a)| v + 0.5 * dt * a)
            .collect();
        self.state.advance(model, &self.u, &v);
        Ok(())
    }
}

impl HasStepState for CentralDifference {
    fn state(&self) -> &StepState {
        &self.state
    }

    fn state_mut(&mut self) -> &mut StepState {
        &mut self.state
    }

    fn own_vectors(&self) -> [&Vec<f64>; 3] {
        [&self.u, &self.v_half, &self.a]
    }

    fn own_vectors_mut(&mut self) -> [&mut Vec<f64>; 3] {
        [&mut self.u, &mut self.v_half, &mut self.a]
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::tip_loaded_cantilever;
    use super::*;

    #[test]
    fn queued_forces_act_without_lag() {
        let (model, tip, f) = tip_loaded_cantilever();
        let zero = vec![0.0; f.len()];
        let dt = 0.5 * critical_time_step(&model);
        // the load given to step n enters a_n; a force queued after step n-1 must act the same
        let mut by_load = CentralDifference::new(&model, dt, RayleighDamping::default());
        let mut by_queue = CentralDifference::new(&model, dt, RayleighDamping::default());
        let forces = vec![[0.0, 0.0, -1.0]; tip.len()];
        for k in 0..200 {
            by_load.step(&model, &f).unwrap();
            if k > 0 {
                by_queue.apply_nodal_forces(&tip, &forces);
            }
            by_queue.step(&model, &zero).unwrap();
        }
        let (a, b) = (
            by_load.nodal_displacements(),
            by_queue.nodal_displacements(),
        );
        let scale = a.iter().map(|v| v[2].abs()).fold(0.0, f64::max);
        assert!(scale > 0.0);
        for (x, y) in a.iter().zip(&b) {
            for d in 0..3 {
                assert!((x[d] - y[d]).abs() <= 1e-10 * scale);
            }
        }
    }
}
