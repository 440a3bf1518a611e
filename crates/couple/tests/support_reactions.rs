//! Support reactions of the clamped plate (issue 24, item 5): the total force of the
//! constrained nodes on the plate, Σ_c ((K u + C v + M a)_c − f_c).
//!
//! - Static: Newton's third law for a body at rest, Σ R = −Σ f, holds for the static solve
//!   to the solver's rounding: 1e-9 relative (cond(K) ε ≈ 1e-10 for these meshes).
//! - Dynamic (Newmark, mass-proportional Rayleigh damping C = αM, from rest under a
//!   constant load): every mode's transient decays as e^{−αt/2} (ζᵢωᵢ = α/2). The reaction's
//!   transient is the plate's momentum balance Σᵢ Γᵢ (q̈ᵢ + αq̇ᵢ) = Σᵢ Γᵢ (φᵢᵀf) e^{−αt/2}
//!   (cos ω_dᵢt + ζᵢ/√(1−ζᵢ²) sin ω_dᵢt), so by Cauchy–Schwarz, with Σᵢ Γᵢ,ₓ² ≤ m (the total
//!   mass) and Σᵢ (φᵢᵀf)² = fᵀM⁻¹f, |R + F| ≤ √(m fᵀM⁻¹f) e^{−αt/2} / √(1 − ζ₁²) per
//!   direction (ζ₁ = α/(2ω₁) the largest ratio); the steps resolve every mode (ω_max Δt = 0.2),
//!   so Newmark's decay rate differs from the exact one by (ω_max Δt)²/12 < 0.4 %, covered
//!   by a factor 1.1. At every step the constrained-row reaction also equals the plate's
//!   momentum balance 1ᵀM ā + α 1ᵀM v̄ − F (Newton's second law for the whole plate; the
//!   free rows of Newmark's equation hold to the solve's rounding): 1e-9 relative.
mod common;
use common::*;
use tephra_couple::reaction::SupportRows;
use tephra_fem::prelude::*;

type V3 = nalgebra::Vector3<f64>;

/// A load on three top nodes, one of them on a clamped edge, with components in every
/// direction: the full load vector [N] and its sum [N].
fn three_node_load(model: &FemModel) -> (Vec<f64>, V3) {
    let mesh = model.mesh();
    let top = mesh.node_set("z_max").unwrap();
    let near = |x: f64, y: f64| {
        *top.iter()
            .min_by(|&&a, &&b| {
                let d = |n: usize| {
                    let p = mesh.points()[n];
                    (p[0] - x).powi(2) + (p[1] - y).powi(2)
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap()
    };
    let loads = [
        (near(0.5 * SIDE, 0.5 * SIDE), [0.3, -0.2, -10.0]),
        (near(0.25 * SIDE, 0.75 * SIDE), [-0.1, 0.4, -3.0]),
        (near(0.0, 0.5 * SIDE), [0.2, 0.1, -1.0]),
    ];
    assert!(model.dofs().is_constrained(3 * loads[2].0));
    let mut f = vec![0.0; model.dofs().n_dofs()];
    let mut total = V3::zeros();
    for (n, force) in loads {
        add_nodal_force(&mut f, &[n], force);
        total += V3::from(force);
    }
    (f, total)
}

#[test]
fn static_reaction_balances_the_load() {
    for kind in [ElementKind::Tet4, ElementKind::Tet10] {
        let model = plate(kind, 69e9, 4).model;
        let (f, total) = three_node_load(&model);
        let u = solve_static(&model, &f).unwrap();
        let reaction = SupportRows::new(&model).static_reaction(&u, &f);
        let error = (reaction + total).norm() / total.norm();
        println!("{kind:?}: R = {reaction:?} N, |R + F|/|F| = {error:.1e}");
        assert!(error < 1e-9, "{kind:?}: {error:e}");
    }
}

#[test]
fn damped_reaction_decays_to_the_load_within_the_modal_envelope() {
    let model = plate(ElementKind::Tet4, 69e9, 4).model;
    let (f, total) = three_node_load(&model);
    let omega_1 =
        2.0 * std::f64::consts::PI * natural_frequencies(&model, 1, 1e-10).unwrap().frequencies[0];
    let zeta_1 = 0.3;
    let damping = RayleighDamping {
        alpha: 2.0 * zeta_1 * omega_1,
        beta: 0.0,
    };
    // critical_time_step = 2/ω_max
    let dt = 0.1 * critical_time_step(&model);
    // the coupled plate's Newmark carries the lumped mass: fᵀ M⁻¹ f with it
    let f_free = model.dofs().restrict(&f);
    let f_m_f: f64 = f_free
        .iter()
        .zip(model.lumped_mass())
        .map(|(f, m)| f * f / m)
        .sum();
    let amplitude = 1.1 * (model.total_mass() * f_m_f).sqrt() / (1.0 - zeta_1 * zeta_1).sqrt();
    let supports = SupportRows::new(&model);
    // the plate's momentum with the lumped mass, Σ m_a v_a per direction
    let (dofs, lumped) = (model.dofs(), model.lumped_mass());
    let momentum = |v: &[f64]| {
        V3::from_fn(|x, _| {
            (x..v.len())
                .step_by(3)
                .filter(|&d| !dofs.is_constrained(d))
                .map(|d| lumped[dofs.equation(d)] * v[d])
                .sum()
        })
    };
    let mut nm = Newmark::try_new_lumped(&model, dt, damping).unwrap();
    // e^{−αt/2} = 1e-10
    let steps = (2.0 * 10.0 * std::f64::consts::LN_10 / damping.alpha / dt).ceil() as usize;
    let (mut worst_balance, mut worst_envelope) = (0.0f64, 0.0f64);
    let mut last = V3::zeros();
    for n in 0..steps {
        let start = (nm.displacement().to_vec(), nm.velocity().to_vec());
        nm.step(&model, &f).unwrap();
        let end = (nm.displacement(), nm.velocity());
        // the lumped Newmark holds the load over each step, the first included
        let reaction = supports.newmark_mean((&start.0, &start.1), end, &f, damping);
        let balance = (momentum(end.1) - momentum(&start.1)) / dt
            + damping.alpha * 0.5 * (momentum(end.1) + momentum(&start.1))
            - total;
        worst_balance = worst_balance.max((reaction - balance).norm() / total.norm());
        let envelope = amplitude * (-0.5 * damping.alpha * n as f64 * dt).exp();
        for x in 0..3 {
            let transient = (reaction[x] + total[x]).abs();
            worst_envelope = worst_envelope.max(transient / envelope);
        }
        last = reaction;
    }
    let final_error = (last + total).norm() / total.norm();
    println!(
        "{steps} steps of {dt:.2e} s, ω₁ = {omega_1:.4e} rad/s: constrained rows vs momentum \
         balance {worst_balance:.1e}; largest |R + F| / envelope {worst_envelope:.3}; final \
         |R + F|/|F| = {final_error:.1e}"
    );
    assert!(worst_balance < 1e-9, "{worst_balance:e}");
    assert!(worst_envelope <= 1.0, "{worst_envelope}");
    assert!(final_error < 1e-8, "{final_error:e}");
}
