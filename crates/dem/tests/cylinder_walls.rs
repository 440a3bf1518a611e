//! Cylinder walls (particles inside; physics.md §1: a wall has R* = R_i and, rigid, adds no
//! compliance), against analytic results:
//! - a sphere at rest on the inside bottom of a horizontal cylinder settles at the Hertz
//!   overlap of its weight, δ = (3 m g / (4 Y* √R))^{2/3} (§2), and the wall carries m g:
//!   exact at rest, tolerance 2e-11 on the overlap (measured 3.8e-12, the round-off of a
//!   5 µm overlap taken from centre positions of 0.1 m) and 1e-12 on the force (measured 0);
//! - a frictionless sphere orbiting inside a vertical cylinder without gravity is held by
//!   N = m v² / ρ at the centre radius ρ = R_c − R + δ(N): the overlap is steady and the wall's
//!   normal force is N. Tolerance 2e-7 (measured 2.5e-8 and 3.9e-8: the start is the steady
//!   state, so only the orbit's own O(Δt²) error remains at Δt = period/20000);
//! - a sphere at rest on the bottom of a drum of radius R_c turning at Ω (surface speed V):
//!   kinetic friction μ m g accelerates it (v = μ g t) and spins it backwards until it rolls
//!   on the moving surface. The angular momentum about the contact point, I ω + m ℓ v
//!   (ℓ = R − δ/2 the lever arm of §2), is conserved (friction and the normal force act there,
//!   gravity passes through it), so the sphere ends at v = V / (1 + m ℓ² / I) (2V/7 for ℓ = R)
//!   and ℓ ω = v − V, after t* = v / (μ g); the wall's impulse on the sphere is m v, its work
//!   that times V. A drum of R_c = 1000 m keeps the curvature's corrections (the sphere climbs
//!   an angle x / R_c, and rocks back as a pendulum) at the measured 3e-8 on the slip
//!   acceleration and 6e-6 on the final state (at R_c = 10 m: 2.5e-6 and 6e-4): tolerances
//!   2e-7 and 3e-5 (the flat conveyor of `moving_walls.rs` agrees to 1e-14).
//!
//! The impulse ledger of the wall is a consistency check (it equals the particles' momentum
//! change minus the gravity impulse by construction), asserted alongside.
mod common;
use common::*;
use std::f64::consts::PI;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;
use tephra_dem::walls::{Wall, WallShape};

/// Radius [m], Young's modulus [Pa], Poisson ratio, density [kg/m³] of the sphere.
const SPHERE: (f64, f64, f64, f64) = (0.005, 1e7, 0.3, 2500.0);
const G: f64 = 9.81;

fn mass() -> f64 {
    let (r, _, _, rho) = SPHERE;
    rho * 4.0 / 3.0 * PI * r.powi(3)
}

/// Hertz overlap [m] of the sphere on a rigid wall under the normal load `f` [N].
fn hertz_overlap(f: f64) -> f64 {
    let (r, e_mod, nu, _) = SPHERE;
    let y = e_mod / (1.0 - nu * nu);
    (f / (4.0 / 3.0 * y * r.sqrt())).powf(2.0 / 3.0)
}

/// A rigid cylinder wall of radius `radius` [m] about the axis through the origin along
/// `axis`, turning at `omega` [rad/s].
fn cylinder(radius: f64, axis: [f64; 3], omega: f64) -> WallSet {
    let mut walls = WallSet::default();
    walls.push(Wall::new(
        "drum",
        WallShape::Cylinder(CylinderWall {
            axis_point: Vector3::zeros(),
            axis: Vector3::from(axis),
            radius,
            angular_velocity: omega,
        }),
        WallMaterial {
            material: MaterialId(0),
            rigid: true,
        },
    ));
    walls
}

/// The sphere (restitution 0.5, friction `mu`) at `x` [m] with velocity `v` [m/s] in the
/// `walls`, gravity `g` [m/s²], at Δt [s].
fn run_in(
    walls: WallSet,
    mu: f64,
    x: Vector3<f64>,
    v: Vector3<f64>,
    g: f64,
    dt: f64,
) -> Simulation {
    let (r, e_mod, nu, rho) = SPHERE;
    let mat = single_material(e_mod, nu, rho, 0.5, mu);
    let mut p = Particles::default();
    p.push(x, v, r, MaterialId(0), &mat);
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::new(0.0, 0.0, -g),
        skin: Some(1e-3),
        max_radius: None,
    };
    // the accurate (predicted) contact velocities: the tolerances are their agreement
    // (docs/stability.md)
    let choice = ContactChoice {
        velocity: ContactVelocity::Predicted,
        ..Default::default()
    };
    Simulation::build(cfg, choice, mat, p, walls).unwrap()
}

#[test]
fn sphere_rests_inside_a_cylinder_at_the_hertz_overlap_of_its_weight() {
    let (r, rc) = (SPHERE.0, 0.1);
    let m = mass();
    // touching the bottom of a horizontal cylinder (axis y), at rest: it settles
    let x0 = Vector3::new(0.0, 0.0, -(rc - r));
    let mut sim = run_in(
        cylinder(rc, [0.0, 1.0, 0.0], 0.0),
        0.5,
        x0,
        Vector3::zeros(),
        G,
        2e-5,
    );
    sim.run_steps(10_000).unwrap();
    let p = sim.particles();
    let overlap = r - (rc + p.position[0].z);
    let expected = hertz_overlap(m * G);
    let wall = &sim.walls().walls[0];
    let (err_d, err_f) = (
        (overlap - expected).abs() / expected,
        (wall.normal_force - m * G).abs() / (m * G),
    );
    println!("overlap {overlap:.12e} m (Hertz {expected:.12e}, {err_d:.1e}), wall normal force {:.12e} N (m g {:.12e}, {err_f:.1e})", wall.normal_force, m * G);
    // exact at rest (measured 3.8e-12 and 0, see the file's doc)
    assert!(err_d < 2e-11 && err_f < 1e-12);
    assert!((wall.force - Vector3::new(0.0, 0.0, -m * G)).norm() < 1e-12 * m * G);
    // consistency: the wall took the gravity impulse minus the particle's momentum
    let ledger = Vector3::new(0.0, 0.0, -m * G * sim.time()) - m * p.velocity[0];
    assert!((wall.impulse - ledger).norm() < 1e-12 * m * G * sim.time());
}

#[test]
fn frictionless_sphere_orbits_inside_a_cylinder_on_the_centripetal_normal_force() {
    let (r, rc, v) = (SPHERE.0, 0.05, 0.5);
    let m = mass();
    // steady orbit: ρ = R_c − R + δ with δ the Hertz overlap of m v² / ρ (fixed point)
    let mut rho = rc - r;
    for _ in 0..50 {
        rho = rc - r + hertz_overlap(m * v * v / rho);
    }
    let (n, delta) = (m * v * v / rho, rho - (rc - r));
    let period = 2.0 * PI * rho / v;
    let walls = cylinder(rc, [0.0, 0.0, 1.0], 0.0);
    let dt = period / 20_000.0;
    let mut sim = run_in(
        walls,
        0.0,
        Vector3::new(rho, 0.0, 0.0),
        Vector3::new(0.0, v, 0.0),
        0.0,
        dt,
    );
    let (mut worst_d, mut worst_f) = (0.0f64, 0.0f64);
    while sim.time() < period {
        sim.step().unwrap();
        let x = sim.particles().position[0];
        let d = r - (rc - (x.x * x.x + x.y * x.y).sqrt());
        worst_d = worst_d.max((d - delta).abs() / delta);
        worst_f = worst_f.max((sim.walls().walls[0].normal_force - n).abs() / n);
    }
    println!("orbit at ρ = {rho:.6} m, N = {n:.6e} N, δ = {delta:.6e} m: worst overlap error {worst_d:.1e}, normal force {worst_f:.1e}");
    // 5 × the measured worst errors
    assert!(worst_d < 2e-7 && worst_f < 2e-7);
}

#[test]
fn sphere_in_a_turning_drum_slides_then_rolls_with_the_surface() {
    let (r, rc, v_surface, mu) = (SPHERE.0, 1000.0, 0.1, 0.5);
    let m = mass();
    let inertia = 0.4 * m * r * r;
    let delta = hertz_overlap(m * G);
    let lever = r - 0.5 * delta;
    // the wall velocity is taken at the contact point, δ/2 beyond the surface; Ω < 0 about y
    // moves the bottom toward +x
    let omega = -v_surface / (rc + 0.5 * delta);
    let x0 = Vector3::new(0.0, 0.0, -(rc - r + delta));
    let walls = cylinder(rc, [0.0, 1.0, 0.0], omega);
    let mut sim = run_in(walls, mu, x0, Vector3::zeros(), G, 2e-5);
    let v_end = v_surface / (1.0 + m * lever * lever / inertia);
    let w_end = -m * lever * v_end / inertia;
    let t_slip = v_end / (mu * G);
    // sliding: v = μ g t, measured between t*/4 and 3t*/4
    while sim.time() < 0.25 * t_slip {
        sim.step().unwrap();
    }
    let (t1, v1) = (sim.time(), sim.particles().velocity[0].x);
    while sim.time() < 0.75 * t_slip {
        sim.step().unwrap();
    }
    let (t2, v2) = (sim.time(), sim.particles().velocity[0].x);
    let a = (v2 - v1) / (t2 - t1);
    let err_a = (a - mu * G).abs() / (mu * G);
    // rolling with the surface, the tangential spring's oscillation decayed
    sim.run_steps(2_000).unwrap();
    let p = sim.particles();
    let (v, w) = (p.velocity[0].x, p.angular_velocity[0].y);
    let (err_v, err_w) = ((v - v_end).abs() / v_end, (w - w_end).abs() / w_end.abs());
    let wall = &sim.walls().walls[0];
    let work = -wall.impulse.x * v_surface;
    let err_work = (work - v_surface * m * v_end).abs() / (v_surface * m * v_end);
    println!(
        "slip acceleration {a:.10} (μ g {:.10}, {err_a:.1e}); v {v:.8} (analytic {v_end:.8}, \
         {err_v:.1e}), ω {w:.6} (analytic {w_end:.6}, {err_w:.1e}); impulse × V {work:.8e} J \
         (V m v {:.8e}, {err_work:.1e})",
        mu * G,
        v_surface * m * v_end
    );
    assert!(err_a < 2e-7);
    assert!(err_v < 3e-5 && err_w < 3e-5 && err_work < 3e-5);
    // consistency: the wall took the gravity impulse minus the particle's momentum
    let ledger = Vector3::new(0.0, 0.0, -m * G * sim.time()) - m * p.velocity[0];
    assert!((wall.impulse - ledger).norm() < 1e-12 * m * G * sim.time());
}
