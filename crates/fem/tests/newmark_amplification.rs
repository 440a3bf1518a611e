//! Newmark average acceleration (β = 1/4, γ = 1/2) against the closed form of Newmark's
//! amplification on a single-DOF oscillator (one TET4 with one free DOF, k and m computed by
//! hand in `common::single_dof_tet4`), at ωΔt = 1 where the scheme's errors are large:
//! - undamped: u_n = u₀ cos(n ω̄Δt) with tan(ω̄Δt/2) = ωΔt/2 (period elongation 7.8 %,
//!   amplitude exactly kept), over 100 steps to 1e-12 of u₀;
//! - Rayleigh damped (α only, β only, ζ = 0.05): the closed form of the three-term
//!   recurrence of Newmark's updates for general β, γ (spectral radius and phase of its
//!   roots), to 1e-12 of u₀;
//! - a damped start with velocity (u₀ = 0, v₀ ≠ 0), whose initial acceleration carries the
//!   damping force −c v₀: the same closed form started from (0, v₀), to 1e-12 of u₀;
//! - nodal forces queued as the DEM coupling does (`apply_nodal_forces`): a suddenly applied
//!   constant force, u_s plus the free oscillation from −u_s, to 1e-12 of u_s; and, a
//!   consistency check, forces queued in three directions on several nodes equal the same
//!   load bitwise.
//!
//! The tolerance is round-off: the largest deviation measured is 6e-14 of u₀ (undamped,
//! from the round-off of the phase nθ), and the margin is 20× that. β scaled by 0.95 moves the closed form by 0.5 of u₀ (asserted
//! below to exceed 1e10 × the tolerance), so such a bug cannot pass. The API fixes β and γ,
//! so only the average-acceleration member of the family is run through tephra.

mod common;

use common::*;
use tephra_fem::prelude::*;

/// ωΔt of every run.
const OMEGA_DT: f64 = 1.0;
/// Steps of every run (about 15 periods of the discrete solution).
const STEPS: usize = 100;
/// Initial displacement u₀ \[m\].
const U0: f64 = 1e-6;
/// Deviation from the closed form allowed, relative to u₀ (round-off: measured 6e-14).
const TOL: f64 = 1e-12;

/// tephra's Newmark displacements u_n \[m\], n = 0..=STEPS, of the single-DOF TET4 from u₀ at
/// rest with step ωΔt = [`OMEGA_DT`], and the oscillator's ω \[rad/s\] and Δt \[s\].
fn run(sdof: &SingleDof, damping: RayleighDamping) -> (Vec<f64>, f64, f64) {
    let omega = (sdof.k / sdof.m_consistent).sqrt();
    let dt = OMEGA_DT / omega;
    let model = &sdof.model;
    let zero = vec![0.0; model.dofs().n_dofs()];
    let mut nm = Newmark::try_new(model, dt, damping).unwrap();
    nm.set_initial_state(model, &single_dof_state(model, U0), &zero, &zero)
        .unwrap();
    let mut u = vec![U0];
    for _ in 0..STEPS {
        nm.step(model, &zero).unwrap();
        u.push(nm.displacement()[3]);
    }
    (u, omega, dt)
}

/// Largest |a − b| relative to u₀.
fn max_deviation(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / U0)
        .fold(0.0, f64::max)
}

#[test]
fn average_acceleration_elongates_the_period_and_keeps_the_amplitude() {
    let sdof = single_dof_tet4();
    let (u, omega, dt) = run(&sdof, RayleighDamping::default());
    // trapezoidal rule: tan(ω̄Δt/2) = ωΔt/2
    let theta = 2.0 * (OMEGA_DT / 2.0).atan();
    let textbook: Vec<f64> = (0..=STEPS).map(|n| U0 * (n as f64 * theta).cos()).collect();
    let dev = max_deviation(&u, &textbook);
    println!(
        "ω = {omega:.1} rad/s, Δt = {dt:.3e} s, period elongation {:.3} %, max |u − u₀cos nω̄Δt| = {dev:.1e} u₀",
        100.0 * (OMEGA_DT / theta - 1.0)
    );
    assert!(dev < TOL, "{dev}");

    let (m, k) = (sdof.m_consistent, sdof.k);
    let general = newmark_closed_form([0.25, 0.5], [m, 0.0, k], dt, U0, STEPS);
    assert!(max_deviation(&general, &textbook) < TOL);
    // the check's power: β × 0.95 shifts the phase by 0.005 rad a step
    let off = max_deviation(
        &newmark_closed_form([0.95 * 0.25, 0.5], [m, 0.0, k], dt, U0, STEPS),
        &general,
    );
    println!("β × 0.95 would deviate by {off:.2} u₀");
    assert!(off > 1e10 * TOL);
}

#[test]
fn rayleigh_damped_response_matches_the_closed_form() {
    let sdof = single_dof_tet4();
    let (m, k) = (sdof.m_consistent, sdof.k);
    let omega = (k / m).sqrt();
    let zeta = 0.05;
    // ζ = α/(2ω) + βω/2, from each term alone
    for damping in [
        RayleighDamping {
            alpha: 2.0 * zeta * omega,
            beta: 0.0,
        },
        RayleighDamping {
            alpha: 0.0,
            beta: 2.0 * zeta / omega,
        },
    ] {
        let (u, _, dt) = run(&sdof, damping);
        let c = damping.alpha * m + damping.beta * k;
        let expect = newmark_closed_form([0.25, 0.5], [m, c, k], dt, U0, STEPS);
        let dev = max_deviation(&u, &expect);
        println!(
            "{damping:?}: u_{STEPS}/u₀ = {:.6} (closed form {:.6}), max deviation {dev:.1e} u₀",
            u[STEPS] / U0,
            expect[STEPS] / U0
        );
        assert!(dev < TOL, "{damping:?}: {dev}");
    }
}

/// A start with velocity and Rayleigh damping: `set_initial_state` must take the initial
/// acceleration a₀ = −(c v₀ + k u₀)/m with c = α m + β k (the damping force of v₀). From
/// u₀ = 0, v₀ = ω u₀ (amplitude u₀), each damping term alone at ζ = 0.05, against the
/// closed form of the same recurrence started from (0, v₀), to 1e-12 of u₀ (round-off, as
/// above). The check's power: leaving the damping out of a₀ moves the response by the
/// deviation printed, asserted above 1e6 × the tolerance.
#[test]
fn start_with_velocity_takes_the_damping_force_into_the_initial_acceleration() {
    let sdof = single_dof_tet4();
    let (m, k) = (sdof.m_consistent, sdof.k);
    let omega = (k / m).sqrt();
    let dt = OMEGA_DT / omega;
    let model = &sdof.model;
    let zero = vec![0.0; model.dofs().n_dofs()];
    let v0 = omega * U0;
    let zeta = 0.05;
    for damping in [
        RayleighDamping {
            alpha: 2.0 * zeta * omega,
            beta: 0.0,
        },
        RayleighDamping {
            alpha: 0.0,
            beta: 2.0 * zeta / omega,
        },
    ] {
        let mut nm = Newmark::try_new(model, dt, damping).unwrap();
        nm.set_initial_state(model, &zero, &single_dof_state(model, v0), &zero)
            .unwrap();
        let mut u = vec![0.0];
        for _ in 0..STEPS {
            nm.step(model, &zero).unwrap();
            u.push(nm.displacement()[3]);
        }
        let c = damping.alpha * m + damping.beta * k;
        let expect = newmark_closed_form_from([0.25, 0.5], [m, c, k], dt, [0.0, v0], STEPS);
        let dev = max_deviation(&u, &expect);
        // a₀ = 0 instead of −c v₀/m: the same recurrence from a first step without damping
        let lead = m + 0.5 * dt * c + 0.25 * dt * dt * k;
        let u1_undamped_start = dt * v0 - 0.25 * dt * dt * (c * v0 + k * dt * v0) / lead;
        let off = (u1_undamped_start - expect[1]).abs() / U0;
        println!("{damping:?}: max deviation {dev:.1e} u₀; a₀ without damping: {off:.1e} u₀");
        assert!(dev < TOL, "{damping:?}: {dev}");
        assert!(off > 1e6 * TOL, "{off}");
    }
}

/// Nodal forces queued with `apply_nodal_forces` (the DEM coupling's path) act as load at
/// the end of Newmark's next step. A constant force F on the free DOF, given as load at t = 0
/// and queued before every step, is a suddenly applied load: u_n = u_s + w_n with the static
/// u_s = F/k and w the free oscillation from w₀ = −u_s at rest (the closed form above), which
/// peaks at 2 u_s. Tolerance 1e-12 of u_s (round-off, as above; measured 6e-14). The sampled
/// peak is 2 − (Δφ)²/2 with Δφ = 0.04 rad the closest step to the crest (1.99921): within 1e-3.
/// The per-node views agree with the full vectors exactly.
#[test]
fn queued_nodal_forces_give_the_suddenly_applied_load_response() {
    let sdof = single_dof_tet4();
    let (m, k) = (sdof.m_consistent, sdof.k);
    let dt = OMEGA_DT / (k / m).sqrt();
    let model = &sdof.model;
    let zero = vec![0.0; model.dofs().n_dofs()];
    let force = 1.0e3;
    let u_s = force / k;
    let mut nm = Newmark::try_new(model, dt, RayleighDamping::default()).unwrap();
    let mut f0 = zero.clone();
    f0[3] = force;
    nm.set_initial_state(model, &zero, &zero, &f0).unwrap();
    let w = newmark_closed_form([0.25, 0.5], [m, 0.0, k], dt, -u_s, STEPS);
    let mut dev: f64 = 0.0;
    let mut peak: f64 = 0.0;
    for w_n in &w[1..] {
        // node 1's x is the free DOF; its y and z are fixed, so their forces are dropped
        nm.apply_nodal_forces(&[1], &[[force, 0.5 * force, -force]]);
        nm.step(model, &zero).unwrap();
        let u = nm.displacement()[3];
        dev = dev.max((u - (u_s + w_n)).abs() / u_s);
        peak = peak.max(u / u_s);
        assert_eq!(nm.nodal_displacements()[1], [u, 0.0, 0.0]);
        assert_eq!(nm.nodal_velocities()[1], [nm.velocity()[3], 0.0, 0.0]);
    }
    assert_eq!(nm.dt(), dt);
    assert!((nm.time() / (STEPS as f64 * dt) - 1.0).abs() < 1e-13);
    println!("max deviation {dev:.1e} u_s, peak {peak:.6} u_s");
    assert!(dev < TOL, "{dev}");
    assert!((peak - 2.0).abs() < 1e-3, "{peak}");
}

/// The queue's node and direction indexing, a consistency check named as such: forces in all
/// three directions queued on the free tip nodes of a clamped TET4 beam give bitwise the
/// response of the same forces given as load (the load path is the one checked against the
/// closed forms above).
#[test]
fn queued_forces_in_three_directions_match_the_same_load() {
    let mesh = box_mesh(ElementKind::Tet4, [1.0, 0.2, 0.1], [5, 1, 1]).unwrap();
    let mut bc = Constraints::new();
    bc.fix(mesh.node_set("x_min").unwrap(), [true; 3]);
    let tip = mesh.node_set("x_max").unwrap().to_vec();
    let material = ElasticMaterial::try_new(1e9, 0.3, 1000.0).unwrap();
    let model = FemModel::try_new(mesh, material, &bc).unwrap();
    let forces: Vec<[f64; 3]> = (0..tip.len())
        .map(|i| [1.0 + i as f64, -2.0 + 0.5 * i as f64, 0.25 * i as f64 - 3.0])
        .collect();
    let mut load = vec![0.0; model.dofs().n_dofs()];
    for (&n, f) in tip.iter().zip(&forces) {
        add_nodal_force(&mut load, &[n], *f);
    }
    let zero = vec![0.0; model.dofs().n_dofs()];
    let none = RayleighDamping::default();
    let mut by_load = Newmark::try_new(&model, 1e-4, none).unwrap();
    let mut by_queue = Newmark::try_new(&model, 1e-4, none).unwrap();
    for _ in 0..5 {
        by_load.step(&model, &load).unwrap();
        by_queue.apply_nodal_forces(&tip, &forces);
        by_queue.step(&model, &zero).unwrap();
    }
    assert!(by_load.displacement().iter().any(|u| *u != 0.0));
    assert_eq!(by_load.displacement(), by_queue.displacement());
}
