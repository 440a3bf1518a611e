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

/// The plate's energy ½vᵀMv + ½uᵀKu with the consistent (`lumped = false`) or the lumped mass
/// \[J\].
fn energy(model: &FemModel, u: &[f64], v: &[f64], lumped: bool) -> f64 {
    let (u, v) = (model.dofs().restrict(u), model.dofs().restrict(v));
    let p = model.pattern();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let kinetic = if lumped {
        0.5 * v
            .iter()
            .zip(model.lumped_mass())
            .map(|(v, m)| m * v * v)
            .sum::<f64>()
    } else {
        0.5 * dot(&v, &p.sym_mul(model.mass_values(), &v))
    };
    kinetic + 0.5 * dot(&u, &p.sym_mul(model.stiffness_values(), &u))
}

/// The energy the damping dissipates (`TimeIntegrator::damping_dissipation`), from the same
/// release in the first mode at ζ = 0.02:
/// - Newmark: E_n + D_n = E_0 at every step to the rounding of the solves: under the average-
///   acceleration rule the discrete energy balance ΔE = Δt v̄ᵀ(f̄ − C v̄) is an identity once
///   each step's equilibrium holds, which the factorised solve meets to cond(K_eff) ε ≈ 1e-10
///   (measured 6.5e-11 of E_0 over 400 steps; tolerance 5e-10);
/// - over one damped period the mode returns to rest at its extreme, so the energy left is
///   E_0 e^{−2ζω₁T_d} and D = E_0 (1 − e^{−2ζω₁T_d}) (the exact oscillator); Newmark's
///   O(Ω²) error at Ω = 2π/400 is ~1e-5 of the decay, so 1e-4 relative to D (measured 3.6e-5);
/// - central difference (lumped mass, half the damped critical step): E + D = E_0 to its
///   O((ω₁Δt)²) energy error, (2π/4700)² ≈ 2e-6 of D (tolerance 1e-5; measured 5.4e-7 with
///   mass-proportional damping, 5.4e-11 with stiffness-proportional, whose bound takes
///   139 562 steps per period).
///
/// Each for Rayleigh damping (Newmark only), mass- and stiffness-proportional damping of the
/// same ζ₁ = 0.02, so that every coefficient's branch of the booked work is exercised.
#[test]
fn the_dissipated_energy_closes_the_plates_energy_balance() {
    let (model, _) = clamped_plate(ElementKind::Tet10, 6, 1);
    let modes = natural_frequencies(&model, 1, 1e-12).unwrap();
    let omega = 2.0 * std::f64::consts::PI * modes.frequencies[0];
    let zeta = 0.02;
    // Rayleigh, mass-proportional and stiffness-proportional damping of the same ζ₁ (the
    // booked work takes each coefficient's own branch)
    let both = RayleighDamping {
        alpha: zeta * omega,
        beta: zeta / omega,
    };
    let mass_damping = RayleighDamping {
        alpha: 2.0 * zeta * omega,
        beta: 0.0,
    };
    let stiffness_damping = RayleighDamping {
        alpha: 0.0,
        beta: 2.0 * zeta / omega,
    };
    let phi = &modes.shapes[0];
    let zero = vec![0.0; model.dofs().n_dofs()];
    let e0 = energy(&model, phi, &zero, false);
    let period_d = 2.0 * std::f64::consts::PI / (omega * (1.0 - zeta * zeta).sqrt());
    let exact = e0 * (1.0 - (-2.0 * zeta * omega * period_d).exp());
    let steps = 400;
    for damping in [both, mass_damping, stiffness_damping] {
        let mut nm = Newmark::try_new(&model, period_d / steps as f64, damping).unwrap();
        nm.set_initial_state(&model, phi, &zero, &zero).unwrap();
        let mut worst = 0.0f64;
        for _ in 0..steps {
            nm.step(&model, &zero).unwrap();
            let e = energy(&model, nm.displacement(), nm.velocity(), false);
            worst = worst.max((e + nm.damping_dissipation() - e0).abs() / e0);
        }
        let d = nm.damping_dissipation();
        println!(
            "Newmark {damping:?}: worst |E + D − E0|/E0 {worst:.1e}; D/E0 {:.6} against exact {:.6} ({:.1e})",
            d / e0,
            exact / e0,
            d / exact - 1.0
        );
        assert!(worst < 5e-10);
        assert!((d / exact - 1.0).abs() < 1e-4);
    }

    let e0_lumped = energy(&model, phi, &zero, true);
    for damping in [mass_damping, stiffness_damping] {
        let dt = 0.5 * damped_critical_time_step(&model, damping);
        let cd_steps = (period_d / dt).round() as usize;
        let mut cd = CentralDifference::new(&model, dt, damping);
        cd.set_initial_state(&model, phi, &zero, &zero);
        for _ in 0..cd_steps {
            cd.step(&model, &zero).unwrap();
        }
        let e = energy(&model, cd.displacement(), cd.velocity(), true);
        let d = cd.damping_dissipation();
        let residual = (e + d - e0_lumped).abs() / d;
        println!(
            "central difference {damping:?}: {cd_steps} steps, D/E0 {:.6}, |E + D − E0|/D {residual:.1e}",
            d / e0_lumped
        );
        assert!(d > 0.1 * e0_lumped && residual < 1e-5);
    }
}

/// Central difference under `damping` with ζ_max its damping ratio of the highest mode:
/// `damped_critical_time_step` is 2(√(1 + ζ_max²) − ζ_max)/ω_max (physics.md §6b, ω_max =
/// 2/`critical_time_step`) to rounding, and released in the first mode the plate stays
/// bounded at 0.9 × that bound and blows up (energy beyond 1e6 E_0 within 3000 steps) at
/// 1.1 × it, a step still below the undamped 2/ω_max.
fn damped_bound_holds(damping: impl Fn(f64) -> RayleighDamping, zeta_max: f64) {
    let (model, _) = clamped_plate(ElementKind::Tet10, 6, 1);
    let modes = natural_frequencies(&model, 1, 1e-12).unwrap();
    let undamped = critical_time_step(&model);
    let omega_max = 2.0 / undamped;
    let damping = damping(omega_max);
    let bound = damped_critical_time_step(&model, damping);
    let expected = (1.0 + zeta_max * zeta_max).sqrt() - zeta_max;
    assert!(
        (bound / undamped - expected).abs() < 1e-12,
        "{bound} {undamped}: ratio {} against {expected}",
        bound / undamped
    );
    let phi = &modes.shapes[0];
    let zero = vec![0.0; model.dofs().n_dofs()];
    let e0 = energy(&model, phi, &zero, true);
    let largest = |factor: f64| {
        let mut cd = CentralDifference::new(&model, factor * bound, damping);
        cd.set_initial_state(&model, phi, &zero, &zero);
        let mut largest = 0.0f64;
        for _ in 0..3000 {
            cd.step(&model, &zero).unwrap();
            let e = energy(&model, cd.displacement(), cd.velocity(), true);
            largest = largest.max(if e.is_finite() { e } else { f64::INFINITY });
        }
        largest / e0
    };
    let (below, above) = (largest(0.9), largest(1.1));
    println!("largest E/E0: {below:.3e} at 0.9 × the damped bound, {above:.3e} at 1.1 ×");
    assert!(below <= 1.0 + 1e-9, "{below}");
    assert!(above > 1e6, "{above}");
}

/// Stiffness-proportional damping β = 2/ω_max (ζ_max = βω_max/2 = 1, the bound 0.41 × 2/ω_max).
#[test]
fn stiffness_damping_shrinks_the_explicit_critical_step_as_derived() {
    damped_bound_holds(
        |omega_max| RayleighDamping {
            alpha: 0.0,
            beta: 2.0 / omega_max,
        },
        1.0,
    );
}

/// Mass-proportional damping α = ω_max (ζ_max = α/(2ω_max) = 0.5, the bound 0.618 × 2/ω_max):
/// the α term of ζ, and a ζ ≠ 1, where ζ² and ζ/ζ differ.
#[test]
fn mass_damping_shrinks_the_explicit_critical_step_as_derived() {
    damped_bound_holds(
        |omega_max| RayleighDamping {
            alpha: omega_max,
            beta: 0.0,
        },
        0.5,
    );
}
