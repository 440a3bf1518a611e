//! A bed of nine glass spheres resting on the clamped TET10 plate under gravity (issue 24,
//! items 4 and 5, and the "bed on the plate at rest" verification).
//!
//! The spheres (R = 5 mm, 2.5 R apart, e = 0.3, μ = 0.5) start at the Hertz overlap of their
//! weight on a flat floor, δ = (3 m g / (4 Y* √R))^{2/3} (physics.md §7), and settle within
//! 2 ms: the sphere–plate contact rings at ω ≈ 2·10⁴ rad/s with damping ratio 0.36 (e = 0.3),
//! and the plate carries mass-proportional Rayleigh damping of ratio 0.3 at its first mode,
//! so both transients have decayed by e^{−7} or more in the first 1 ms. The plate's modulus is
//! ten times aluminium's (690 GPa, the contact keeps aluminium's): the lagged quasi-static
//! exchange converges only while the bed's contact stiffness stays below the plate's
//! (9 × 5.5·10⁵ N/m against 1.4·10⁸ N/m at the centre here; with aluminium's 1.4·10⁷ N/m the
//! nine spheres lost contact). Then:
//! - every schedule's support reaction carries the bed's weight, 9 m g upward, within 0.1 %
//!   (the tolerance; the residual motion is far below it);
//! - under `quasi_static` the plate's displacement is the static FEM solve of the booked
//!   nodal loads of the last interval (same factorisation, so to the solve's rounding:
//!   1e-12 relative), and the support reaction equals minus their sum to 1e-9 relative
//!   (static equilibrium of the solve, see `support_reactions.rs`).
mod common;
use common::*;
use tephra_couple::prelude::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;
use tephra_fem::prelude::*;

const GRAVITY: f64 = 9.81;
const DT: f64 = 1e-7;

/// The bed over the plate, coupled by `schedule`.
fn bed(schedule: Schedule) -> Coupling {
    let mut plate = plate(ElementKind::Tet10, 690e9, 4);
    let omega_1 = 2.0
        * std::f64::consts::PI
        * natural_frequencies(&plate.model, 1, 1e-10)
            .unwrap()
            .frequencies[0];
    plate.damping = RayleighDamping {
        alpha: 2.0 * 0.3 * omega_1,
        beta: 0.0,
    };
    let mats = materials(0.3, 0.5);
    let weight = sphere_mass() * GRAVITY;
    let overlap = (3.0 * weight / (4.0 * youngs_eff() * RADIUS.sqrt())).powf(2.0 / 3.0);
    let mut p = Particles::default();
    for k in 0..9 {
        let (i, j) = ((k % 3) as f64 - 1.0, (k / 3) as f64 - 1.0);
        let x = Vector3::new(
            0.5 * SIDE + 2.5 * RADIUS * i,
            0.5 * SIDE + 2.5 * RADIUS * j,
            THICKNESS + RADIUS - overlap,
        );
        p.push(x, Vector3::zeros(), RADIUS, MaterialId(0), &mats);
    }
    let config = SimulationConfig {
        time_step: DT,
        gravity: Vector3::new(0.0, 0.0, -GRAVITY),
        ..Default::default()
    };
    let choice = ContactChoice::default();
    Coupling::build(config, choice, mats, p, WallSet::default(), plate, schedule).unwrap()
}

#[test]
fn every_schedule_carries_the_bed_weight_on_its_supports() {
    let weight = 9.0 * sphere_mass() * GRAVITY;
    let schedules = [
        Schedule::Rigid,
        Schedule::QuasiStatic { every: 10 },
        Schedule::Implicit { every: 10 },
        Schedule::Explicit { safety: 0.9 },
        Schedule::Modal {
            modes: 10,
            every: 10,
        },
    ];
    for schedule in schedules {
        let mut c = bed(schedule);
        c.run_steps(20_000).unwrap();
        let r = c.support_reaction();
        let error = (r - Vector3::new(0.0, 0.0, weight)).norm() / weight;
        println!("{schedule:?}: R = {r:?} N, weight {weight:.6e} N, relative error {error:.1e}");
        assert!(error < 1e-3, "{schedule:?}: {error:e}");
    }
}

#[test]
fn quasi_static_plate_is_the_static_solve_of_the_booked_loads() {
    let every = 10;
    let mut c = bed(Schedule::QuasiStatic { every });
    c.run_steps(10_000).unwrap();
    let before = c.nodal_impulses().to_vec();
    c.run_steps(every as u64).unwrap();
    let interval = every as f64 * DT;
    let model = c.model();
    let mut load = vec![0.0; model.dofs().n_dofs()];
    let mut total = Vector3::zeros();
    for ((&n, j1), j0) in c
        .surface()
        .nodes()
        .iter()
        .zip(c.nodal_impulses())
        .zip(&before)
    {
        let f = (j1 - j0) / interval;
        add_nodal_force(&mut load, &[n], f.into());
        total += f;
    }
    let expected = solve_static(model, &load).unwrap();
    let u = c.displacement().unwrap();
    let scale = expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let deflection_error = u
        .iter()
        .zip(&expected)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale;
    let reaction_error = (c.support_reaction() + total).norm() / total.norm();
    println!(
        "largest deflection {scale:.4e} m, error {deflection_error:.1e}; booked load \
         {total:?} N, |R + F|/|F| = {reaction_error:.1e}"
    );
    assert!(scale > 1e-10, "the plate did not deflect: {scale:e} m");
    assert!(deflection_error < 1e-12, "{deflection_error:e}");
    assert!(reaction_error < 1e-9, "{reaction_error:e}");
}
