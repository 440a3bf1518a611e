//! The energy ledger closes (physics.md §7, foundation issue item 5): in a bed that falls
//! into a box and settles, kinetic + potential + elastic + dissipated energy stays equal to the
//! initial energy within 1 % of the energy dissipated, at Δt = 0.15 T_R.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

fn falling_bed(friction: f64, tangential: TangentialChoice, dt: f64, skin: f64) -> (f64, f64) {
    let mat = single_material(1e7, 0.3, 2500.0, 0.5, friction);
    let mut rng = Rng(3);
    let mut p = Particles::default();
    for a in 0..6 {
        for b in 0..6 {
            for c in 0..6 {
                let jitter =
                    Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 4e-4;
                let x = Vector3::new(
                    1.3e-3 + a as f64 * 2.4e-3,
                    1.3e-3 + b as f64 * 2.4e-3,
                    3e-3 + c as f64 * 2.4e-3,
                );
                p.push(x + jitter, Vector3::zeros(), 1e-3, MaterialId(0), &mat);
            }
        }
    }
    let l = 0.0145;
    let mut walls = WallSet::default();
    walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 0, false));
    walls.push(plane("x0", [0.0; 3], [1.0, 0.0, 0.0], 0, false));
    walls.push(plane("x1", [l, 0.0, 0.0], [-1.0, 0.0, 0.0], 0, false));
    walls.push(plane("y0", [0.0; 3], [0.0, 1.0, 0.0], 0, false));
    walls.push(plane("y1", [0.0, l, 0.0], [0.0, -1.0, 0.0], 0, false));
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        skin: Some(skin),
        max_radius: None,
    };
    let choice = ContactChoice {
        tangential,
        ..Default::default()
    };
    let mut sim = Simulation::build(cfg, choice, mat, p, walls).unwrap();
    let e0 = sim.energy().total();
    sim.run_steps((0.3 / dt) as u64).unwrap();
    let e = sim.energy();
    let dissipated = e.dissipated_damping + e.dissipated_friction;
    ((e.total() - e0) / dissipated, dissipated)
}

#[test]
fn ledger_closes_in_a_settling_bed() {
    let dt = 0.15 * 8.7e-5; // 0.15 T_R for r = 1 mm
    for (label, mu, t) in [
        ("frictionless", 0.0, TangentialChoice::None),
        ("frictional", 0.5, TangentialChoice::History),
    ] {
        let (residual, dissipated) = falling_bed(mu, t, dt, 4e-4);
        println!("{label}: dissipated {dissipated:.4e} J, balance residual {residual:+.3e} of it");
        assert!(residual.abs() < 0.01, "{label}: residual {residual}");
    }
}
