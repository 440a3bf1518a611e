//! Implicit Newmark, average acceleration (β = 1/4, γ = 1/2): unconditionally stable, no
//! numerical damping. `K_eff = K + M/(βΔt²) + γ/(βΔt) C` is factorised once and reused;
//! it is refactorised (same symbolic analysis) only when Δt changes. With the lumped mass the
//! load is held constant over each step, and springs to ground along weighted DOFs
//! ([`GroundSpring`]) can act on the step's end displacement, solved by conjugate gradients
//! preconditioned with the factorisation.

use super::sealed::HasStepState;
use super::{damper_kick, DamperKick, Factorization, RayleighDamping, StepState, TimeIntegrator};
use crate::error::{FemError, Result};
use crate::model::FemModel;

const BETA: f64 = 0.25;
const GAMMA: f64 = 0.5;

/// Error, relative in K_eff's energy norm, at which the conjugate gradients of a step with
/// springs stop.
const SPRING_TOLERANCE: f64 = 1e-12;
/// Iterations after which a step with springs gives up.
const SPRING_ITERATIONS: usize = 200;

/// A spring from the weighted DOFs g to ground: on the step's end displacement u it exerts
/// −κ g (gᵀu), for a step with the lumped mass ([`Newmark::step_with_springs`]).
#[derive(Debug, Clone, PartialEq)]
pub struct GroundSpring {
    /// Weighted DOFs g: full DOF index and weight (constrained DOFs do not move).
    pub dofs: Vec<(usize, f64)>,
    /// Stiffness κ \[N/m\] per unit weight squared.
    pub stiffness: f64,
}

/// Newmark average-acceleration integrator state.
#[derive(Debug, Clone)]
pub struct Newmark {
    state: StepState,
    damping: RayleighDamping,
    factor: Factorization,
    /// `K_eff` on the model's pattern, for the products of the conjugate gradients.
    effective: Vec<f64>,
    /// The mass matrix on the model's pattern (consistent, or the lumped diagonal).
    mass: Vec<f64>,
    /// The lumped diagonal when the mass is lumped \[kg\].
    lumped: Option<Vec<f64>>,
    u: Vec<f64>,
    v: Vec<f64>,
    /// Acceleration at the end of the last step; with the lumped mass without its load's
    /// part M⁻¹f, which the next step's load replaces at its start (a load held over each
    /// step).
    a: Vec<f64>,
    /// Velocity changes of [`Newmark::damp_along`] whose damping force is not yet in `a`.
    kicked: Vec<f64>,
}

fn effective_values(model: &FemModel, mass: &[f64], dt: f64, damping: RayleighDamping) -> Vec<f64> {
    let a0 = 1.0 / (BETA * dt * dt);
    let a1 = GAMMA / (BETA * dt);
    let (ck, cm) = (1.0 + damping.beta * a1, a0 + damping.alpha * a1);
    model
        .stiffness_values()
        .iter()
        .zip(mass)
        .map(|(k, m)| ck * k + cm * m)
        .collect()
}

impl Newmark {
    /// Starts at rest (u = prescribed, v = a = 0, t = 0) with step `dt` \[s\] and the
    /// consistent mass; factorises `K_eff`.
    pub fn try_new(model: &FemModel, dt: f64, damping: RayleighDamping) -> Result<Self> {
        Self::with_mass(model, model.mass_values().to_vec(), None, dt, damping)
    }

    /// The same with the lumped mass ([`FemModel::lumped_mass`]), whose kinetic energy a
    /// damper along a few DOFs changes by a closed form ([`Newmark::damp_along`]). Each
    /// step's load is held constant over it: its jump at the step's start enters the
    /// acceleration there, so a step of Δt delivers exactly Δt times its load (the average
    /// acceleration rule then conserves E − Σ f·Δu to rounding).
    pub fn try_new_lumped(model: &FemModel, dt: f64, damping: RayleighDamping) -> Result<Self> {
        let lumped = model.lumped_mass().to_vec();
        let mass = model.pattern().diagonal_values(&lumped);
        Self::with_mass(model, mass, Some(lumped), dt, damping)
    }

    fn with_mass(
        model: &FemModel,
        mass: Vec<f64>,
        lumped: Option<Vec<f64>>,
        dt: f64,
        damping: RayleighDamping,
    ) -> Result<Self> {
        let n = model.dofs().n_free();
        let effective = effective_values(model, &mass, dt, damping);
        let factor = model.factorize(&effective)?;
        Ok(Self {
            state: StepState::at_rest(model, dt),
            damping,
            factor,
            effective,
            mass,
            lumped,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            kicked: vec![0.0; n],
        })
    }

    /// The mass matrix the integrator uses, on the model's pattern \[kg\].
    pub fn mass_values(&self) -> &[f64] {
        &self.mass
    }

    /// Lets a damper of coefficient `gamma` \[kg/s\] act alone for `tau` \[s\] on the velocity
    /// w = gᵀv of the weighted DOFs `g` (full DOF index, weight; constrained DOFs do not
    /// move), exactly with the lumped mass: w → w e^{−γ s τ}, s = gᵀM⁻¹g over the free DOFs,
    /// an impulse at the present time (the kinetic energy falls by ½(w₀² − w₁²)/s). The
    /// damping force of the velocity change enters the acceleration at
    /// [`Newmark::settle_kicks`], due before the next step. Needs [`Newmark::try_new_lumped`].
    pub fn damp_along(
        &mut self,
        model: &FemModel,
        g: &[(usize, f64)],
        gamma: f64,
        tau: f64,
    ) -> DamperKick {
        let m = self
            .lumped
            .as_deref()
            .expect("a damper along DOFs needs the lumped mass");
        let v = &self.v;
        let (kick, changes) = damper_kick(model, m, (g, gamma, tau), |_, e| v[e]);
        for (dof, e, dv) in changes {
            self.v[e] += dv;
            self.kicked[e] += dv;
            self.state.v_full[dof] += dv;
        }
        kick
    }

    /// Takes the Rayleigh damping force of the velocity changes of [`Newmark::damp_along`]
    /// into the acceleration, a −= M⁻¹ C Δv, so that the equation of motion holds again at
    /// the present time.
    pub fn settle_kicks(&mut self, model: &FemModel) {
        let Some(m) = self.lumped.as_deref() else {
            return;
        };
        let dv = &self.kicked;
        let (al, be) = (self.damping.alpha, self.damping.beta);
        let kdv = (be != 0.0).then(|| model.pattern().sym_mul(model.stiffness_values(), dv));
        for i in 0..dv.len() {
            let kv = kdv.as_ref().map_or(0.0, |k| k[i]);
            self.a[i] -= al * dv[i] + be * kv / m[i];
        }
        self.kicked.fill(0.0);
    }

    /// Sets the state at the current time: full displacement `u0` \[m\], velocity `v0` \[m/s\]
    /// and load `f0` \[N\]; the acceleration `M⁻¹(f0 − K u0 − C v0)` uses the integrator's
    /// mass (one extra factorisation; with the lumped mass, whose load the next step sets,
    /// `f0` is left out).
    pub fn set_initial_state(
        &mut self,
        model: &FemModel,
        u0: &[f64],
        v0: &[f64],
        f0: &[f64],
    ) -> Result<()> {
        let dofs = model.dofs();
        self.u = dofs.restrict(u0);
        self.v = dofs.restrict(v0);
        let p = model.pattern();
        let mut r = model.effective_load(f0);
        if self.lumped.is_some() {
            r.fill(0.0);
        }
        let ku = p.sym_mul(model.stiffness_values(), &self.u);
        let mv = p.sym_mul(&self.mass, &self.v);
        let kv = p.sym_mul(model.stiffness_values(), &self.v);
        for i in 0..r.len() {
            r[i] -= ku[i] + self.damping.alpha * mv[i] + self.damping.beta * kv[i];
        }
        model.factorize(&self.mass)?.solve_in_place(&mut r);
        self.a = r;
        self.state.set(model, &self.u, &self.v);
        Ok(())
    }

    /// Changes the time step \[s\], refactorising `K_eff` if it differs.
    pub fn set_dt(&mut self, model: &FemModel, dt: f64) -> Result<()> {
        if dt != self.state.dt {
            self.effective = effective_values(model, &self.mass, dt, self.damping);
            self.factor.refactor(model.pattern(), &self.effective)?;
            self.state.dt = dt;
        }
        Ok(())
    }

    /// One step like [`TimeIntegrator::step`] with the lumped mass, the `springs` adding
    /// −Σ κ g (gᵀu) at the step's end displacement u to the load held over it; returns the
    /// iterations the conjugate gradients took (0 without springs). The system
    /// (K_eff + 2 Σ κ g gᵀ) u = r (the held load enters at both ends of the step) is solved
    /// by conjugate gradients preconditioned with K_eff's factorisation, to 1e-12 of the
    /// solution in K_eff's energy norm; an error if they do not get there in 200 iterations.
    pub fn step_with_springs(
        &mut self,
        model: &FemModel,
        f: &[f64],
        springs: &[GroundSpring],
    ) -> Result<usize> {
        if self.lumped.is_none() && !springs.is_empty() {
            return Err(FemError::InvalidInput(
                "springs in a Newmark step need the lumped mass".into(),
            ));
        }
        let dofs = model.dofs();
        let free: Vec<(Vec<(usize, f64)>, f64)> = springs
            .iter()
            .map(|s| {
                let g = s
                    .dofs
                    .iter()
                    .filter(|(dof, _)| !dofs.is_constrained(*dof))
                    .map(|&(dof, w)| (dofs.equation(dof), w))
                    .collect();
                (g, s.stiffness)
            })
            .collect();
        let dt = self.state.dt;
        let (a0, a1, a2) = (
            1.0 / (BETA * dt * dt),
            GAMMA / (BETA * dt),
            1.0 / (BETA * dt),
        );
        let (a3, a4, a5) = (
            0.5 / BETA - 1.0,
            GAMMA / BETA - 1.0,
            0.5 * dt * (GAMMA / BETA - 2.0),
        );
        let mut load = model.effective_load(f);
        load.iter_mut()
            .zip(self.state.take_queue(model))
            .for_each(|(r, q)| *r += q);
        let n = load.len();
        // a held load enters at the step's start too: a₀ → a₀ + M⁻¹ f there
        let mut rhs = load.clone();
        if self.lumped.is_some() {
            rhs.iter_mut().for_each(|r| *r *= 2.0);
        }
        let (al, be) = (self.damping.alpha, self.damping.beta);
        let mut xm = vec![0.0; n];
        let mut xk = vec![0.0; n];
        for i in 0..n {
            let c = a1 * self.u[i] + a4 * self.v[i] + a5 * self.a[i];
            xm[i] = a0 * self.u[i] + a2 * self.v[i] + a3 * self.a[i] + al * c;
            xk[i] = be * c;
        }
        let p = model.pattern();
        p.sym_mul_add(&self.mass, &xm, &mut rhs);
        if be != 0.0 {
            p.sym_mul_add(model.stiffness_values(), &xk, &mut rhs);
        }
        let iterations = if free.is_empty() {
            self.factor.solve_in_place(&mut rhs);
            0
        } else {
            let (u, iterations) = self.solve_with_springs(model, &free, rhs)?;
            rhs = u;
            // the springs' force is part of the load held over the step
            for (g, kappa) in &free {
                let stretch: f64 = g.iter().map(|&(e, w)| w * rhs[e]).sum();
                for &(e, w) in g {
                    load[e] -= kappa * w * stretch;
                }
            }
            iterations
        };
        let start_load = match &self.lumped {
            Some(m) => load.iter().zip(m).map(|(f, m)| f / m).collect(),
            None => vec![0.0; n],
        };
        let v_start = (al != 0.0 || be != 0.0).then(|| self.v.clone());
        for i in 0..n {
            let a_start = self.a[i] + start_load[i];
            let a_new = a0 * (rhs[i] - self.u[i]) - a2 * self.v[i] - a3 * a_start;
            self.v[i] += dt * ((1.0 - GAMMA) * a_start + GAMMA * a_new);
            self.a[i] = a_new - start_load[i];
        }
        self.u = rhs;
        if let Some(v0) = v_start {
            // Δt v̄ᵀ C v̄ with v̄ the mean of the step's end velocities: the work the damping
            // force did over the step under the average-acceleration rule.
            let mean: Vec<f64> = v0.iter().zip(&self.v).map(|(a, b)| 0.5 * (a + b)).collect();
            let dot = |values: &[f64]| {
                let product = p.sym_mul(values, &mean);
                mean.iter().zip(&product).map(|(a, b)| a * b).sum::<f64>()
            };
            let mut power = 0.0;
            if al != 0.0 {
                power += al * dot(&self.mass);
            }
            if be != 0.0 {
                power += be * dot(model.stiffness_values());
            }
            self.state.damping_work += dt * power;
        }
        self.state.advance(model, &self.u, &self.v);
        Ok(iterations)
    }

    /// Solves (K_eff + 2 Σ κ g gᵀ) x = `b` over the free DOFs (`springs`: equation and
    /// weight, κ) by conjugate gradients preconditioned with K_eff's factorisation; returns x
    /// and the iterations.
    fn solve_with_springs(
        &self,
        model: &FemModel,
        springs: &[(Vec<(usize, f64)>, f64)],
        b: Vec<f64>,
    ) -> Result<(Vec<f64>, usize)> {
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        // y += 2 Σ κ g (gᵀx)
        let add_springs = |x: &[f64], y: &mut [f64]| {
            for (g, kappa) in springs {
                let stretch: f64 = g.iter().map(|&(e, w)| w * x[e]).sum();
                for &(e, w) in g {
                    y[e] += 2.0 * kappa * w * stretch;
                }
            }
        };
        let precondition = |r: &[f64]| {
            let mut z = r.to_vec();
            self.factor.solve_in_place(&mut z);
            z
        };
        let mut x = precondition(&b);
        // the error in K_eff's energy norm against the solution's: √(rᵀK_eff⁻¹r) / √(bᵀx)
        let limit = SPRING_TOLERANCE * SPRING_TOLERANCE * dot(&b, &x);
        // K_eff x = b: the residual is the springs' part alone
        let mut r = vec![0.0; x.len()];
        add_springs(&x, &mut r);
        r.iter_mut().for_each(|r| *r = -*r);
        let mut z = precondition(&r);
        let mut p = z.clone();
        let mut rz = dot(&r, &z);
        for iteration in 0..SPRING_ITERATIONS {
            if rz <= limit {
                return Ok((x, iteration));
            }
            let mut ap = model.pattern().sym_mul(&self.effective, &p);
            add_springs(&p, &mut ap);
            let alpha = rz / dot(&p, &ap);
            for i in 0..x.len() {
                x[i] += alpha * p[i];
                r[i] -= alpha * ap[i];
            }
            z = precondition(&r);
            let rz_next = dot(&r, &z);
            let beta = rz_next / rz;
            rz = rz_next;
            for i in 0..p.len() {
                p[i] = z[i] + beta * p[i];
            }
        }
        Err(FemError::LinearAlgebra(format!(
            "the conjugate gradients of a Newmark step with {} springs did not reach a relative error of {SPRING_TOLERANCE:e} in {SPRING_ITERATIONS} iterations",
            springs.len()
        )))
    }
}

impl TimeIntegrator for Newmark {
    fn step(&mut self, model: &FemModel, f: &[f64]) -> Result<()> {
        self.step_with_springs(model, f, &[]).map(|_| ())
    }
}

impl HasStepState for Newmark {
    fn state(&self) -> &StepState {
        &self.state
    }

    fn state_mut(&mut self) -> &mut StepState {
        &mut self.state
    }

    fn own_vectors(&self) -> [&Vec<f64>; 3] {
        [&self.u, &self.v, &self.a]
    }

    fn own_vectors_mut(&mut self) -> [&mut Vec<f64>; 3] {
        [&mut self.u, &mut self.v, &mut self.a]
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::tip_loaded_cantilever;
    use super::*;

    #[test]
    fn changing_dt_refactorises() {
        let (model, _, f) = tip_loaded_cantilever();
        let none = RayleighDamping::default();
        let mut fresh = Newmark::try_new(&model, 2e-4, none).unwrap();
        let mut changed = Newmark::try_new(&model, 1e-4, none).unwrap();
        changed.set_dt(&model, 2e-4).unwrap();
        for _ in 0..10 {
            fresh.step(&model, &f).unwrap();
            changed.step(&model, &f).unwrap();
        }
        assert_eq!(fresh.displacement(), changed.displacement());
        assert!((changed.time() - 2e-3).abs() < 1e-15);
    }
}
