//! Rayleigh damping C = αM + βK with implicit Newmark (physics.md §11 plate, TET10
//! 6 × 6 × 1): released from rest in its first mode, the plate decays in that mode with
//! ζ = α/(2ω₁) + βω₁/2 = 0.02. After one damped period (400 steps):
//! - the modal amplitude equals the closed form of Newmark's amplification for the modal
//!   oscillator q̈ + (α + βω₁²) q̇ + ω₁² q = 0 (`common::newmark_closed_form`) within 1e-10
//!   (measured 3.6e-12: what the eigenpair's residual leaves, the eigenvalue converged to 1e-12);
//! - and the exact exp(−ζ ω₁ T_d) within 2e-5: the scheme's error at Ω = ω₁Δt = 2π/400 is
//!   O(Ω²) in the decay per step (≈ Ω²/4 · ζω₁T_d = 8e-6) and the period (elongation
//!   Ω²/12 = 2e-5 of a period, ≈ 3e-6 through the sine term); measured 5.2e-6. Newmark's β
//!   scaled by 0.95 moves the ratio by 0.32 %.

mod common;

use common::*;
use tephra_fem::prelude::*;

#[test]
fn first_mode_decays_at_the_rayleigh_rate() {
    let (model, _) = clamped_plate(ElementKind::Tet10, 6, 1);
    let modes = natural_frequencies(&model, 1, 1e-12).unwrap();
    let omega = 2.0 * std::f64::consts::PI * modes.frequencies[0];
    let zeta = 0.02;
    let damping = RayleighDamping {
        alpha: zeta * omega,
        beta: zeta / omega,
    };
    let phi = &modes.shapes[0];
    let m_phi = model
        .pattern()
        .sym_mul(model.mass_values(), &model.dofs().restrict(phi));
    let amplitude = |u: &[f64]| {
        model
            .dofs()
            .restrict(u)
            .iter()
            .zip(&m_phi)
            .map(|(a, b)| a * b)
            .sum::<f64>()
    };
    let a0 = amplitude(phi);

    let period_d = 2.0 * std::f64::consts::PI / (omega * (1.0 - zeta * zeta).sqrt());
    let steps = 400;
    let mut nm = Newmark::try_new(&model, period_d / steps as f64, damping).unwrap();
    let zero = vec![0.0; model.dofs().n_dofs()];
    nm.set_initial_state(&model, phi, &zero, &zero).unwrap();
    for _ in 0..steps {
        nm.step(&model, &zero).unwrap();
    }
    let ratio = amplitude(nm.displacement()) / a0;
    let modal = [
        1.0,
        damping.alpha + damping.beta * omega * omega,
        omega * omega,
    ];
    let scheme =
        newmark_closed_form([0.25, 0.5], modal, period_d / steps as f64, 1.0, steps)[steps];
    let exact = (-zeta * omega * period_d).exp();
    println!(
        "amplitude ratio after T_d: {ratio:.9} (Newmark closed form {scheme:.9}, deviation {:.1e}; exact {exact:.9}, deviation {:.1e})",
        ratio / scheme - 1.0,
        ratio / exact - 1.0
    );
    assert!((ratio / scheme - 1.0).abs() < 1e-10);
    assert!((ratio / exact - 1.0).abs() < 2e-5);
}
