//! Cohesion (SJKR, physics.md §4) and rolling friction (physics.md §5):
//! - a cohesive sphere hanging under a horizontal wall settles at the overlap where cohesion
//!   k_c π(2Rδ − δ²) balances gravity plus the Hertz repulsion (4/3) Y* √R δ^{3/2} (analytic
//!   root by bisection, within 1 %);
//! - two cohesive spheres stick below and separate above a critical impact speed (printed);
//! - a sphere rolling on a plane with constant-torque rolling friction decelerates at
//!   (5/7) μ_r g (rolling without slip, τ_r = μ_r m g R), within 1 %.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

/// The cohesive drum material of physics.md §12: Y = 5e6, ν = 0.45, ρ = 1200, e = 0.3,
/// μ = 0.7, cohesion energy density 1e5 J/m³.
fn drum_material(cohesion: f64, rolling: f64) -> MaterialTable {
    let mut t = MaterialTable::new(vec![Material::new(5e6, 0.45, 1200.0).unwrap()]);
    let p = PairProperties {
        restitution: 0.3,
        friction: 0.7,
        rolling_friction: rolling,
        cohesion_energy_density: cohesion,
    };
    t.set_pair(MaterialId(0), MaterialId(0), p).unwrap();
    t
}

fn cohesive() -> ContactChoice {
    ContactChoice {
        cohesion: CohesionChoice::Sjkr,
        ..Default::default()
    }
}

#[test]
fn cohesive_sphere_hangs_at_the_analytic_overlap() {
    let (r, kc, g) = (0.005, 1e5, 9.81);
    let mat = drum_material(kc, 0.0);
    let m = 1200.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let y = 5e6 / (2.0 * (1.0 - 0.45 * 0.45));
    let net = |d: f64| {
        kc * std::f64::consts::PI * (2.0 * r * d - d * d)
            - m * g
            - 4.0 / 3.0 * y * r.sqrt() * d.powf(1.5)
    };
    // stable root: above it the repulsion wins; bracket [5e-5, 5e-4] holds only that root
    let (mut lo, mut hi) = (5e-5, 5e-4);
    assert!(net(lo) > 0.0 && net(hi) < 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if net(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let expected = 0.5 * (lo + hi);
    let mut p = Particles::default();
    p.push(
        Vector3::new(0.0, 0.0, -(r - 5e-5)),
        Vector3::zeros(),
        r,
        MaterialId(0),
        &mat,
    );
    let mut walls = WallSet::default();
    walls.push(plane("ceiling", [0.0; 3], [0.0, 0.0, -1.0], 0, false));
    let cfg = SimulationConfig {
        time_step: 4e-5,
        gravity: Vector3::new(0.0, 0.0, -g),
        skin: Some(1e-3),
        max_radius: None,
    };
    let mut sim = Simulation::build(cfg, cohesive(), mat, p, walls).unwrap();
    sim.run_steps(10_000).unwrap();
    let overlap = r + sim.particles().position[0].z;
    println!("hanging overlap {overlap:.6e} m, analytic {expected:.6e} m");
    assert!((overlap - expected).abs() / expected < 0.01);
}

/// Whether two cohesive spheres (R = 5 mm) colliding head-on at relative speed `v` are still
/// in contact long after the collision.
fn sticks(v: f64) -> bool {
    let r = 0.005;
    let mat = drum_material(1e5, 0.0);
    let mut p = Particles::default();
    p.push(
        Vector3::new(-r - 1e-6, 0.0, 0.0),
        Vector3::new(0.5 * v, 0.0, 0.0),
        r,
        MaterialId(0),
        &mat,
    );
    p.push(
        Vector3::new(r + 1e-6, 0.0, 0.0),
        Vector3::new(-0.5 * v, 0.0, 0.0),
        r,
        MaterialId(0),
        &mat,
    );
    let cfg = SimulationConfig {
        time_step: 2e-6,
        gravity: Vector3::zeros(),
        skin: Some(1e-3),
        max_radius: None,
    };
    let mut sim = Simulation::build(cfg, cohesive(), mat, p, WallSet::default()).unwrap();
    sim.run_steps(25_000).unwrap();
    let p = sim.particles();
    (p.position[0] - p.position[1]).norm() < 2.0 * r
}

#[test]
fn cohesive_pair_sticks_below_and_separates_above_a_critical_speed() {
    assert!(sticks(0.01), "a slow cohesive collision must stick");
    assert!(!sticks(2.0), "a fast cohesive collision must separate");
    let (mut lo, mut hi) = (0.01f64, 2.0f64);
    for _ in 0..12 {
        let mid = (lo * hi).sqrt();
        if sticks(mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    println!("critical impact speed between {lo:.4} and {hi:.4} m/s");
    assert!(hi / lo < 1.01);
}

/// A sphere (R = 5 mm, drum material with rolling friction μ_r) on a floor plane, its centre
/// `overlap` [m] into the floor, moving along x at `v0` [m/s], with the given rolling model.
fn rolling_sphere(mu_r: f64, overlap: f64, v0: f64, rolling: RollingChoice) -> Simulation {
    let r = 0.005;
    let mat = drum_material(0.0, mu_r);
    let (p, walls) = sphere_on_floor(&mat, r, overlap, v0, false);
    let cfg = SimulationConfig {
        time_step: 4e-5,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        skin: Some(1e-3),
        max_radius: None,
    };
    let choice = ContactChoice {
        rolling,
        ..Default::default()
    };
    Simulation::build(cfg, choice, mat, p, walls).unwrap()
}

#[test]
fn constant_torque_rolling_decelerates_at_five_sevenths_mu_r_g() {
    let (r, mu_r, g, v0) = (0.005, 0.05, 9.81, 0.5);
    let m = 1200.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let y = 5e6 / (2.0 * (1.0 - 0.45 * 0.45));
    let static_overlap = (m * g / (4.0 / 3.0 * y * r.sqrt())).powf(2.0 / 3.0);
    let mut sim = rolling_sphere(mu_r, static_overlap, v0, RollingChoice::ConstantTorque);
    // let the sphere pick up its rolling spin by friction, then measure
    sim.run_steps(2_500).unwrap();
    let (t1, v1) = (sim.time(), sim.particles().velocity[0].x);
    sim.run_steps(10_000).unwrap();
    let (t2, v2) = (sim.time(), sim.particles().velocity[0].x);
    let w = sim.particles().angular_velocity[0].y;
    assert!(v2 > 0.0, "still rolling");
    assert!(
        (w * r - v2).abs() < 1e-3 * v2,
        "rolling without slip: ω R = {} vs v = {v2}",
        w * r
    );
    let decel = (v1 - v2) / (t2 - t1);
    let expected = 5.0 / 7.0 * mu_r * g;
    println!("deceleration {decel:.6} m/s², analytic {expected:.6} m/s²");
    assert!((decel - expected).abs() / expected < 0.01);
}

/// EPSD (physics.md §5, "preferred where a pile must come to rest"): the same rolling sphere
/// comes to rest instead of rocking about ω = 0.
#[test]
fn elastic_plastic_rolling_brings_a_sphere_to_rest() {
    let r = 0.005;
    let mut sim = rolling_sphere(
        0.2,
        2e-6,
        0.05,
        RollingChoice::ElasticPlastic { damping_ratio: 0.3 },
    );
    sim.run_steps(25_000).unwrap();
    let v = sim.particles().velocity[0].norm();
    let w = sim.particles().angular_velocity[0].norm();
    println!("after 1 s: v = {v:.3e} m/s, ω = {w:.3e} rad/s");
    assert!(
        v < 1e-5 && w * r < 1e-5,
        "not at rest: v {v}, ω R {}",
        w * r
    );
}
