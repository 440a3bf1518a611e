//! Critical time step of the explicit central difference scheme (physics.md §11 plate
//! material, TET4 and TET10, 6 × 6 × 1 clamped plate):
//! - the power-iteration estimate 2/√λ_max(M_L⁻¹K) against the exact λ_max from dense
//!   symmetric eigenvalues: never below it (the Rayleigh quotient approaches λ_max from
//!   below), and above by less than 1e-4 (measured 8.8e-6 with TET4, 6.6e-9 with TET10:
//!   the iteration's stopping rule, a change of the quotient below 1e-10, leaves the slowly
//!   converging TET4 spectrum's top pair unresolved);
//! - with Δt = 0.995 × the exact critical step a random initial state stays bounded
//!   (growth < 10×, measured 1.8 and 2.7) over 3000 steps; with 1.005 × it grows by more than
//!   1e6 (measured 1e12, where the run stops).

mod common;

use common::*;
use nalgebra::DMatrix;
use tephra_fem::prelude::*;

/// Fractions of the exact critical step run stable and unstable.
const BELOW: f64 = 0.995;
const ABOVE: f64 = 1.005;

fn growth(model: &FemModel, dt: f64, steps: usize) -> f64 {
    let n = model.dofs().n_dofs();
    let mut seed = 7u64;
    let u0: Vec<f64> = (0..n)
        .map(|d| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            if model.dofs().is_constrained(d) {
                0.0
            } else {
                1e-6 * ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
            }
        })
        .collect();
    let zero = vec![0.0; n];
    let mut cd = CentralDifference::new(model, dt, RayleighDamping::default());
    cd.set_initial_state(model, &u0, &zero, &zero);
    let norm = |u: &[f64]| u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let start = norm(&u0);
    let mut max: f64 = 0.0;
    for _ in 0..steps {
        cd.step(model, &zero).unwrap();
        max = max.max(norm(cd.displacement()));
        if max > 1e12 * start {
            break;
        }
    }
    max / start
}

/// Exact λ_max of M_L⁻¹K \[1/s²\]: dense symmetric eigenvalues of M_L^{-½} K M_L^{-½}.
fn dense_lambda_max(model: &FemModel) -> f64 {
    let m = model.lumped_mass();
    let n = m.len();
    let mut a = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        let col = model.pattern().sym_mul(model.stiffness_values(), &e);
        for i in 0..n {
            a[(i, j)] = col[i] / (m[i] * m[j]).sqrt();
        }
    }
    a.symmetric_eigenvalues()
        .iter()
        .fold(0.0f64, |x, &l| x.max(l))
}

#[test]
fn stable_below_unstable_above() {
    for kind in [ElementKind::Tet4, ElementKind::Tet10] {
        let (model, _) = clamped_plate(kind, 6, 1);
        let dt = critical_time_step(&model);
        let exact = 2.0 / dense_lambda_max(&model).sqrt();
        let below = growth(&model, BELOW * exact, 3000);
        let above = growth(&model, ABOVE * exact, 3000);
        println!(
            "{kind:?}: dt_crit = {dt:.6e} s (dense eigenvalues: {exact:.6e} s, ratio - 1 = {:.1e}), growth at {BELOW}: {below:.2}, at {ABOVE}: {above:.2e}",
            dt / exact - 1.0
        );
        // the Rayleigh quotient approaches λ_max from below: the estimate is never below
        assert!(dt >= exact && dt / exact - 1.0 < 1e-4);
        assert!(below < 10.0);
        assert!(above > 1e6);
    }
}
