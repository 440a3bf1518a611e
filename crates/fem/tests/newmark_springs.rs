//! The lumped-mass Newmark of the DEM coupling (`Newmark::try_new_lumped`): a load held
//! constant over each step, and springs to ground along weighted DOFs acting on the step's
//! end displacement (`Newmark::step_with_springs`, the plate's side of the contact springs).
//!
//! On the single-DOF TET4 (k and the lumped m by hand, `common::single_dof_tet4`) a load P
//! applied suddenly at t = 0 and held, with a spring κ to ground, is m ü + (k + κ) u = P. The
//! coupling books a contact spring as the trapezoid of its end values: −(κ/2)(u_n + u_{n+1})
//! over the step, held, −(κ/2) u_n in the load and a ground spring κ/2 on the end
//! displacement. With the load held over each step (its jump enters the acceleration at the
//! step's start), average acceleration is then the trapezoidal rule for the oscillator, whose
//! solution from rest is u_n = u_s (1 − cos nθ), u_s = P/(k + κ), tan(θ/2) = ωΔt/2 with
//! ω² = (k + κ)/m: the amplitude kept, the phase of the amplification matrix's eigenvalues
//! (Hughes, *The Finite Element Method*, 1987, §9.3). Checked to 1e-12 of u_s (round-off:
//! measured 1e-14) at ωΔt = 0.5 and 5 (a stiff contact on a light node, what the coupling
//! needs it for), with κ = 0, 3k and 1000k.
//!
//! On the clamped plate (physics.md §11), the spring solved by conjugate gradients: a point
//! load P at the centre node and a spring κ on the same DOF hold the plate at rest at the
//! static deflection u* = u₀ − κ (gᵀu*) K⁻¹g = u₀/(1 + κ c), from the static solve u₀
//! without the spring and its compliance c at the DOF (the Sherman–Morrison formula for a
//! rank-one stiffness at the loaded DOF): started there, Newmark must stay there, to 1e-10 of
//! u*, at a step of 10/ω₁ and of 0.01/ω₁. The system's factor 2 on the springs (the held
//! load enters at both ends of the step) is what keeps it there.

mod common;

use common::*;
use tephra_fem::prelude::*;
use tephra_fem::solver::GroundSpring;

/// Steps of the single-DOF runs.
const STEPS: usize = 60;
/// Load P \[N\].
const P: f64 = 1e3;

/// The single-DOF TET4's displacements u_n \[m\] under P held from t = 0 with a ground spring
/// `kappa` \[N/m\] at step ω Δt = `omega_dt` (ω with the spring), and u_s and θ.
fn held_load_with_spring(kappa: f64, omega_dt: f64) -> (Vec<f64>, f64, f64) {
    let sdof = single_dof_tet4();
    let (model, m) = (&sdof.model, sdof.m_lumped);
    let omega = ((sdof.k + kappa) / m).sqrt();
    let dt = omega_dt / omega;
    let mut nm = Newmark::try_new_lumped(model, dt, RayleighDamping::default()).unwrap();
    let zero = vec![0.0; model.dofs().n_dofs()];
    let springs = [GroundSpring {
        dofs: vec![(3, 1.0)],
        stiffness: 0.5 * kappa,
    }];
    let mut u = vec![0.0];
    for _ in 0..STEPS {
        let start = nm.displacement()[3];
        nm.apply_nodal_forces(&[1], &[[P - 0.5 * kappa * start, 0.0, 0.0]]);
        nm.step_with_springs(model, &zero, &springs).unwrap();
        u.push(nm.displacement()[3]);
    }
    let theta = 2.0 * (0.5 * omega_dt).atan();
    (u, P / (sdof.k + kappa), theta)
}

/// Largest |u_n − u_s (1 − cos nθ)| / u_s.
fn deviation(u: &[f64], u_s: f64, theta: f64) -> f64 {
    u.iter()
        .enumerate()
        .map(|(n, u)| (u - u_s * (1.0 - (n as f64 * theta).cos())).abs() / u_s)
        .fold(0.0, f64::max)
}

#[test]
fn a_held_load_with_a_spring_is_the_trapezoidal_rule() {
    let k = single_dof_tet4().k;
    for omega_dt in [0.5, 5.0] {
        for kappa in [0.0, 3.0 * k, 1e3 * k] {
            let (u, u_s, theta) = held_load_with_spring(kappa, omega_dt);
            let error = deviation(&u, u_s, theta);
            println!(
                "ωΔt = {omega_dt}, κ/k = {:.0}: deviation {error:.2e} of u_s",
                kappa / k
            );
            assert!(error < 1e-12, "ωΔt = {omega_dt}, κ = {kappa}: {error:e}");
        }
    }
}

#[test]
fn a_plate_held_by_a_spring_at_its_static_deflection_stays_there() {
    let (model, _) = clamped_plate(ElementKind::Tet10, 4, 1);
    let p = model.mesh().points();
    let centre = (0..p.len())
        .min_by(|&a, &b| {
            let d = |n: usize| (p[n][0] - A / 2.0).hypot(p[n][1] - A / 2.0) + (p[n][2] - H).abs();
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    let dof = 3 * centre + 2;
    let mut f = vec![0.0; model.dofs().n_dofs()];
    f[dof] = -P;
    let u0 = solve_static(&model, &f).unwrap();
    let compliance = -u0[dof] / P;
    let kappa = 3.0 / compliance;
    // K⁻¹g = −u₀/P for the unit weight at the loaded DOF, so u* = u₀/(1 + κ c)
    let rest: Vec<f64> = u0.iter().map(|u| u / (1.0 + kappa * compliance)).collect();
    let zero = vec![0.0; model.dofs().n_dofs()];
    let springs = [GroundSpring {
        dofs: vec![(dof, 1.0)],
        stiffness: kappa,
    }];
    let omega_1 = 2.0 * std::f64::consts::PI * F1_REF;
    for omega_dt in [10.0, 0.01] {
        let mut nm =
            Newmark::try_new_lumped(&model, omega_dt / omega_1, RayleighDamping::default())
                .unwrap();
        nm.set_initial_state(&model, &rest, &zero, &zero).unwrap();
        let mut iterations = 0;
        let mut drift: f64 = 0.0;
        for _ in 0..20 {
            let it = nm.step_with_springs(&model, &f, &springs).unwrap();
            iterations = iterations.max(it);
            let u = nm.displacement();
            let d = u
                .iter()
                .zip(&rest)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            drift = drift.max(d / rest[dof].abs());
        }
        println!("ω₁Δt = {omega_dt}: drift {drift:.2e} of u*, at most {iterations} CG iterations");
        assert!(drift < 1e-10, "ω₁Δt = {omega_dt}: drift {drift:e}");
        assert!(iterations > 0 && iterations < 10, "{iterations} iterations");
    }
}
