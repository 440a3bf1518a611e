//! Critical time step of the explicit central difference scheme (physics.md §11 plate
//! material): with Δt = 0.98 × the power-iteration estimate 2/√λ_max(M_L⁻¹K) a random
//! initial state stays bounded (growth < 10×) over 3000 steps; with 1.02 × it grows by more
//! than 1e6 (the run stops at 1e12). TET4 and TET10, 6 × 6 × 1 clamped plate.

mod common;

use common::*;
use tephra_fem::prelude::*;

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

#[test]
fn stable_below_unstable_above() {
    for kind in [ElementKind::Tet4, ElementKind::Tet10] {
        let (model, _) = clamped_plate(kind, 6, 1);
        let dt = critical_time_step(&model);
        let below = growth(&model, 0.98 * dt, 3000);
        let above = growth(&model, 1.02 * dt, 3000);
        println!(
            "{kind:?}: dt_crit = {dt:.4e} s, growth at 0.98: {below:.2}, at 1.02: {above:.2e}"
        );
        assert!(below < 10.0);
        assert!(above > 1e6);
    }
}
