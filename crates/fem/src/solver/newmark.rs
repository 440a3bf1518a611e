//! Implicit Newmark, average acceleration (β = 1/4, γ = 1/2): unconditionally stable, no
//! numerical damping. `K_eff = K + M/(βΔt²) + γ/(βΔt) C` is factorised once and reused;
//! it is refactorised (same symbolic analysis) only when Δt changes.

use super::{queue_forces, take_queue, Factorization, RayleighDamping, TimeIntegrator};
use crate::error::Result;
use crate::model::FemModel;

const BETA: f64 = 0.25;
const GAMMA: f64 = 0.5;

/// Newmark average-acceleration integrator state.
#[derive(Debug, Clone)]
pub struct Newmark {
    dt: f64,
    time: f64,
    damping: RayleighDamping,
    factor: Factorization,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    u_full: Vec<f64>,
    v_full: Vec<f64>,
    queue: Vec<f64>,
}

fn effective_values(model: &FemModel, dt: f64, damping: RayleighDamping) -> Vec<f64> {
    let a0 = 1.0 / (BETA * dt * dt);
    let a1 = GAMMA / (BETA * dt);
    let (ck, cm) = (1.0 + damping.beta * a1, a0 + damping.alpha * a1);
    model
        .stiffness_values()
        .iter()
        .zip(model.mass_values())
        .map(|(k, m)| ck * k + cm * m)
        .collect()
}

impl Newmark {
    /// Starts at rest (u = prescribed, v = a = 0, t = 0) with step `dt` \[s\]; factorises `K_eff`.
    pub fn try_new(model: &FemModel, dt: f64, damping: RayleighDamping) -> Result<Self> {
        let n = model.dofs().n_free();
        let factor = model.factorize(&effective_values(model, dt, damping))?;
        let nd = model.dofs().n_dofs();
        Ok(Self {
            dt,
            time: 0.0,
            damping,
            factor,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            u_full: model.expand_displacement(&vec![0.0; n]),
            v_full: vec![0.0; nd],
            queue: vec![0.0; nd],
        })
    }

    /// Sets the state at the current time: full displacement `u0` \[m\], velocity `v0` \[m/s\]
    /// and load `f0` \[N\]; the acceleration `M⁻¹(f0 − K u0 − C v0)` uses the consistent mass
    /// (one extra factorisation).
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
        let ku = p.sym_mul(model.stiffness_values(), &self.u);
        let mv = p.sym_mul(model.mass_values(), &self.v);
        let kv = p.sym_mul(model.stiffness_values(), &self.v);
        for i in 0..r.len() {
            r[i] -= ku[i] + self.damping.alpha * mv[i] + self.damping.beta * kv[i];
        }
        model.factorize(model.mass_values())?.solve_in_place(&mut r);
        self.a = r;
        self.u_full = model.expand_displacement(&self.u);
        self.v_full = dofs.expand_with(&self.v, |_| 0.0);
        Ok(())
    }

    /// Changes the time step \[s\], refactorising `K_eff` if it differs.
    pub fn set_dt(&mut self, model: &FemModel, dt: f64) -> Result<()> {
        if dt != self.dt {
            self.factor
                .refactor(model.pattern(), &effective_values(model, dt, self.damping))?;
            self.dt = dt;
        }
        Ok(())
    }
}

impl TimeIntegrator for Newmark {
    fn step(&mut self, model: &FemModel, f: &[f64]) -> Result<()> {
        let dt = self.dt;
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
        let mut rhs = model.effective_load(f);
        rhs.iter_mut()
            .zip(take_queue(model, &mut self.queue))
            .for_each(|(r, q)| *r += q);
        let n = rhs.len();
        let (al, be) = (self.damping.alpha, self.damping.beta);
        let mut xm = vec![0.0; n];
        let mut xk = vec![0.0; n];
        for i in 0..n {
            let c = a1 * self.u[i] + a4 * self.v[i] + a5 * self.a[i];
            xm[i] = a0 * self.u[i] + a2 * self.v[i] + a3 * self.a[i] + al * c;
            xk[i] = be * c;
        }
        let p = model.pattern();
        p.sym_mul_add(model.mass_values(), &xm, &mut rhs);
        if be != 0.0 {
            p.sym_mul_add(model.stiffness_values(), &xk, &mut rhs);
        }
        self.factor.solve_in_place(&mut rhs);
        for i in 0..n {
            let a_new = a0 * (rhs[i] - self.u[i]) - a2 * self.v[i] - a3 * self.a[i];
            self.v[i] += dt * ((1.0 - GAMMA) * self.a[i] + GAMMA * a_new);
            self.a[i] = a_new;
        }
        self.u = rhs;
        self.time += dt;
        model.dofs().scatter_into(&self.u, &mut self.u_full);
        model.dofs().scatter_into(&self.v, &mut self.v_full);
        Ok(())
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    fn displacement(&self) -> &[f64] {
        &self.u_full
    }

    fn velocity(&self) -> &[f64] {
        &self.v_full
    }

    fn apply_nodal_forces(&mut self, nodes: &[usize], forces: &[[f64; 3]]) {
        queue_forces(&mut self.queue, nodes, forces);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prelude::*;

    #[test]
    fn changing_dt_refactorises() {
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
