//! Conservation laws of the integrator (physics.md §7, §2):
//! - e = 1: the total energy of an elastic, frictionless cloud of colliding spheres is conserved
//!   and its relative error falls at least as Δt² (observed order above 2.0, velocity Verlet's
//!   order; measured 2.71 and 2.82, was 1.8), within 1e-4 at Δt = t_c/25 (measured 3.4e-5,
//!   was 1e-3);
//! - linear momentum and angular momentum (orbital plus spin, torques at the contact point) of
//!   a damped, frictional cloud without walls or gravity are conserved to round-off: 1e-15 and
//!   2e-14 relative over 2000 steps (measured 6.5e-17 and 4.3e-15; was 1e-12). These are
//!   consistency checks of the integrator (momentum and angular momentum are conserved by any
//!   pairwise law with torques through the contact point); the force law itself is checked
//!   by `hertz_impact.rs`, `dissimilar_materials.rs` and `oblique_impact.rs`.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

fn cloud_sim(e: f64, mu: f64, dt: f64, spin: f64) -> Simulation {
    let mat = single_material(1e8, 0.25, 2500.0, e, mu);
    let p = cloud(&mat, 5, 1e-3, 2.05e-3, 1.0, spin, 42);
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::zeros(),
        skin: Some(4e-4),
        max_radius: None,
    };
    Simulation::build(cfg, ContactChoice::default(), mat, p, WallSet::default()).unwrap()
}

/// Elastic Hertz contact time of two of these spheres at 1 m/s, physics.md §7.
fn contact_time() -> f64 {
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    hertz_elastic(1e8 / (2.0 * (1.0 - 0.0625)), 0.5e-3, m / 2.0, 1.0).2
}

#[test]
fn elastic_cloud_conserves_energy_at_second_order() {
    let tc = contact_time();
    let duration = 40.0 * tc;
    let mut errors = Vec::new();
    for steps_per_tc in [25.0, 50.0, 100.0] {
        let dt = tc / steps_per_tc;
        let mut sim = cloud_sim(1.0, 0.0, dt, 0.0);
        let e0 = sim.energy().total();
        sim.run_steps((duration / dt).round() as u64).unwrap();
        let en = sim.energy();
        let err = ((en.total() - e0) / e0).abs();
        println!("Δt = t_c/{steps_per_tc}: relative energy error {err:.3e}");
        errors.push(err);
    }
    assert!(errors[0] < 1e-4, "energy error {} at t_c/25", errors[0]);
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        println!("observed order {order:.2}");
        assert!(order > 2.0, "observed order {order}");
    }
}

fn momenta(sim: &Simulation) -> (Vector3<f64>, Vector3<f64>, f64, f64) {
    let p = sim.particles();
    let (mut lin, mut ang) = (Vector3::zeros(), Vector3::zeros());
    let (mut lin_scale, mut ang_scale) = (0.0, 0.0);
    for k in 0..p.len() {
        let mv = p.mass(k) * p.velocity[k];
        let orbital = p.position[k].cross(&mv);
        let spin = p.inertia(k) * p.angular_velocity[k];
        lin += mv;
        ang += orbital + spin;
        lin_scale += mv.norm();
        ang_scale += orbital.norm() + spin.norm();
    }
    (lin, ang, lin_scale, ang_scale)
}

#[test]
fn frictional_cloud_conserves_momenta() {
    let tc = contact_time();
    let mut sim = cloud_sim(0.5, 0.5, tc / 50.0, 200.0);
    let (p0, l0, ps, ls) = momenta(&sim);
    sim.run_steps(2000).unwrap();
    let en = sim.energy();
    assert!(
        en.dissipated_friction > 0.0 && en.dissipated_damping > 0.0,
        "the cloud must collide"
    );
    let (p1, l1, _, _) = momenta(&sim);
    let dp = (p1 - p0).norm() / ps;
    let dl = (l1 - l0).norm() / ls;
    println!(
        "relative change: linear {dp:.2e}, angular {dl:.2e}; dissipated {:.3e} J",
        en.dissipated_friction + en.dissipated_damping
    );
    assert!(dp < 1e-15, "linear momentum {dp}");
    assert!(dl < 2e-14, "angular momentum {dl}");
}
