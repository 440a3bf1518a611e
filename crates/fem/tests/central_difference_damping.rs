//! Explicit central difference with Rayleigh damping C = α M_L + β K against the closed form
//! of the scheme's amplification matrix, on a single-DOF oscillator (one TET4 with one free
//! DOF, k and the lumped mass ρV/4 computed by hand in `common::single_dof_tet4`),
//! ωΔt = 0.5, ζ = α/(2ω) + βω/2 = 0.02 from each term alone, 200 steps.
//!
//! The scheme (`solver/central_difference.rs`) lags the damping force half a step:
//! a_n = −ω² u_n − 2ζω v_{n−½}, so the state (u_n, v_{n−½}) is advanced by
//! A = [[1 − Ω², Δt(1 − 2ζΩ)], [−ω²Δt, 1 − 2ζΩ]], Ω = ωΔt, with det A = 1 − 2ζΩ: the
//! amplitude decays by exactly √(1 − 2ζΩ) per step, a decay rate −ln(1 − 2ζΩ)/(2Δt) =
//! ζω (1 + ζΩ + O(ζ²Ω²)) against the exact ζω (first-order error from the lag, 1 % here),
//! and the phase per step is θ with cos θ = tr A / (2 √det A).
//!
//! Tolerance 1e-13 of u₀: round-off, measured 5e-15, margin 20×. A damping force of the
//! wrong sign makes the amplitude grow by √(1 + 2ζΩ) per step (×7.4 of the expected decayed
//! amplitude after 200 steps), far outside it.
//!
//! The full-step velocity the integrator reports is checked against the undamped closed form
//! v_n = −u₀ sin θ sin nθ / Δt (below).

mod common;

use common::*;
use tephra_fem::prelude::*;

/// ωΔt of every run.
const OMEGA_DT: f64 = 0.5;
/// Damping ratio ζ.
const ZETA: f64 = 0.02;
/// Steps of every run (about 16 periods).
const STEPS: usize = 200;
/// Initial displacement u₀ \[m\].
const U0: f64 = 1e-6;
/// Deviation from the closed form allowed, relative to u₀ (round-off: measured 5e-15).
const TOL: f64 = 1e-13;

/// Displacements u_n \[m\], n = 0..=STEPS, of the lagged-damping central difference for
/// ü + 2ζω u̇ + ω² u = 0 from u₀ at rest: the start gives a₀ = −ω² u₀, v_{½} = Δt a₀/2 and
/// u₁ = u₀ + Δt v_{½}; from n = 1 on, u_n = ρ^{n−1}(u₁ cos (n−1)θ + q sin (n−1)θ) with
/// ρ = √det A and θ the phase of A's eigenvalues.
fn closed_form(omega: f64, zeta: f64, dt: f64) -> Vec<f64> {
    let big = omega * dt;
    let shrink = 1.0 - 2.0 * zeta * big;
    let (trace, det) = (2.0 - big * big - 2.0 * zeta * big, shrink);
    let rho = det.sqrt();
    let theta = (trace / (2.0 * rho)).acos();
    let v_half = -0.5 * dt * omega * omega * U0;
    let u1 = U0 + dt * v_half;
    let u2 = (1.0 - big * big) * u1 + dt * shrink * v_half;
    let q = (u2 / rho - u1 * theta.cos()) / theta.sin();
    std::iter::once(U0)
        .chain((1..=STEPS).map(|n| {
            let phase = (n - 1) as f64 * theta;
            rho.powi(n as i32 - 1) * (u1 * phase.cos() + q * phase.sin())
        }))
        .collect()
}

#[test]
fn rayleigh_damped_decay_matches_the_schemes_amplification() {
    let sdof = single_dof_tet4();
    let model = &sdof.model;
    let omega = (sdof.k / sdof.m_lumped).sqrt();
    let dt = OMEGA_DT / omega;
    let expect = closed_form(omega, ZETA, dt);
    let zero = vec![0.0; model.dofs().n_dofs()];
    for damping in [
        RayleighDamping {
            alpha: 2.0 * ZETA * omega,
            beta: 0.0,
        },
        RayleighDamping {
            alpha: 0.0,
            beta: 2.0 * ZETA / omega,
        },
    ] {
        let mut cd = CentralDifference::new(model, dt, damping);
        cd.set_initial_state(model, &single_dof_state(model, U0), &zero, &zero);
        let mut dev: f64 = 0.0;
        for n in 1..=STEPS {
            cd.step(model, &zero).unwrap();
            dev = dev.max((cd.displacement()[3] - expect[n]).abs() / U0);
        }
        println!(
            "{damping:?}: u_{STEPS}/u₀ = {:.6} (closed form {:.6}, envelope ρ^{STEPS} = {:.4}), max deviation {dev:.1e} u₀",
            cd.displacement()[3] / U0,
            expect[STEPS] / U0,
            (1.0 - 2.0 * ZETA * OMEGA_DT).powf(0.5 * STEPS as f64)
        );
        assert!(dev < TOL, "{damping:?}: {dev}");
    }
    // the check's power: the same oscillator with the damping force reversed
    let reversed = closed_form(omega, -ZETA, dt);
    let off = expect
        .iter()
        .zip(&reversed)
        .map(|(a, b)| (a - b).abs() / U0)
        .fold(0.0, f64::max);
    println!("reversed damping would deviate by {off:.2} u₀");
    assert!(off > 1e10 * TOL);
}

/// The full-step velocity the integrator reports (and the DEM coupling reads as the wall's
/// velocity), v_n = v_{n−½} + Δt/2 a_n, is the centred difference (u_{n+1} − u_{n−1})/(2Δt).
/// Undamped from u₀ at rest the scheme gives u_n = u₀ cos nθ, cos θ = 1 − Ω²/2, so
/// v_n = −u₀ sin θ sin nθ / Δt: asserted to 2e-13 of the amplitude u₀ sin θ / Δt (round-off of
/// the phase nθ: measured 3.6e-14). The reported velocity at the start is the initial one, 0.
#[test]
fn reported_velocity_is_the_centred_difference_of_the_displacements() {
    let sdof = single_dof_tet4();
    let model = &sdof.model;
    let omega = (sdof.k / sdof.m_lumped).sqrt();
    let dt = OMEGA_DT / omega;
    let theta = (1.0 - 0.5 * OMEGA_DT * OMEGA_DT).acos();
    let zero = vec![0.0; model.dofs().n_dofs()];
    let mut cd = CentralDifference::new(model, dt, RayleighDamping::default());
    cd.set_initial_state(model, &single_dof_state(model, U0), &zero, &zero);
    assert_eq!(cd.velocity()[3], 0.0);
    let amplitude = U0 * theta.sin() / dt;
    let mut dev: f64 = 0.0;
    for n in 1..=STEPS {
        cd.step(model, &zero).unwrap();
        let expect = -amplitude * (n as f64 * theta).sin();
        dev = dev.max((cd.velocity()[3] - expect).abs() / amplitude);
    }
    println!("max |v_n − closed form| = {dev:.1e} of u₀ sin θ/Δt");
    assert!(dev < 2e-13, "{dev}");
}
