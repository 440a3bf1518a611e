//! Rayleigh damping C = αM + βK with implicit Newmark (physics.md §11 plate, TET10
//! 6 × 6 × 1): released from rest in its first mode, the plate decays in that mode with
//! ζ = α/(2ω₁) + βω₁/2; after one damped period the modal amplitude equals
//! exp(−ζ ω₁ T_d) within 0.5 % (Newmark Δt = T₁/400, period error ≈ 2e-5).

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
    let expect = (-zeta * omega * period_d).exp();
    println!("amplitude ratio after T_d: {ratio:.5} (expected {expect:.5})");
    assert!((ratio / expect - 1.0).abs() < 5e-3);
}
