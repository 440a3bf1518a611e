//! Moving walls and the work they do (`EnergyLedger::wall_work`), against analytic results:
//! - an elastic (e = 1) sphere hit by a flat mesh wall translating at V toward it rebounds at
//!   v_out = −v_in + 2 V (speed reversed in the wall frame); the wall's work is the particle's
//!   kinetic energy change ½ m (v_out² − v_in²) = 2 m V (V − v_in) (v_in < 0 toward the wall),
//!   which is also the impulse the wall gave times its velocity. The Hertz contact keeps the
//!   rebound to the integrator's O(Δt²) energy error (physics.md §7): tolerance 2e-6 on the
//!   rebound and the work (measured 4.9e-7 and 3.2e-7 at Δt = t_c/200);
//! - a sphere at rest on a plane whose surface moves tangentially at V (a conveyor, the plane
//!   staying in place): kinetic friction accelerates it at μ g until it rolls with the surface,
//!   at v = V / (1 + m ℓ² / I) (angular momentum about the contact point conserved, ℓ = R − δ/2
//!   the lever arm of physics.md §2) with ℓ ω = v − V. The surface's work is V · m v (its
//!   impulse on the sphere times its velocity), the kinetic energy gained ½ m v² + ½ I ω²
//!   (1/2 of the work for ℓ = R), the rest dissipated by friction. Tolerances 1e-12 on the
//!   acceleration, the final state and the impulse × V (measured ≤ 3e-14: the sliding force is
//!   constant, and the final state follows from momentum balances the integrator keeps
//!   exactly); 1e-9 on the ledger's `wall_work` and friction dissipation (measured 3.8e-14
//!   and 2.6e-15; before the ledger booked the first half kick of a contact closed at t = 0
//!   they missed ½ F_0 V Δt, 1.7e-3 and 3.4e-3 here).
mod common;
use common::*;
use std::f64::consts::PI;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;
use tephra_dem::walls::WallShape;

/// Radius [m], Young's modulus [Pa], Poisson ratio, density [kg/m³] of the sphere.
const SPHERE: (f64, f64, f64, f64) = (0.005, 1e7, 0.3, 2500.0);
const G: f64 = 9.81;

fn mass() -> f64 {
    let (r, _, _, rho) = SPHERE;
    rho * 4.0 / 3.0 * PI * r.powi(3)
}

#[test]
fn elastic_sphere_rebounds_off_a_moving_wall_at_twice_its_speed() {
    let (r, e_mod, nu, rho) = SPHERE;
    let (v_in, v_wall) = (-1.0, 0.5);
    let m = mass();
    let mat = single_material(e_mod, nu, rho, 1.0, 0.0);
    let mut p = Particles::default();
    p.push(
        Vector3::new(0.0, 0.0, r + 1e-4),
        Vector3::new(0.0, 0.0, v_in),
        r,
        MaterialId(0),
        &mat,
    );
    let mut walls = WallSet::default();
    walls.meshes.push(MeshWall::new(
        "piston",
        floor_mesh(0.05, 1),
        WallMaterial {
            material: MaterialId(0),
            rigid: true,
        },
        MeshMotion::Translation {
            velocity: Vector3::new(0.0, 0.0, v_wall),
        },
    ));
    // rigid wall: Y* of the sphere alone (physics.md §1), contact at the relative speed
    let y = e_mod / (1.0 - nu * nu);
    let (_, _, t_c) = hertz_elastic(y, r, m, v_wall - v_in);
    let cfg = SimulationConfig {
        time_step: t_c / 200.0,
        gravity: Vector3::zeros(),
        skin: Some(1e-3),
        max_radius: None,
    };
    let mut sim = Simulation::build(cfg, ContactChoice::default(), mat, p, walls).unwrap();
    // the gap closes after 1e-4 / 1.5 s; then a whole contact and some
    sim.run_steps(400).unwrap();
    let v_out = sim.particles().velocity[0].z;
    let expected = -v_in + 2.0 * v_wall;
    let work = sim.energy().wall_work;
    let expected_work = 0.5 * m * (expected * expected - v_in * v_in);
    let impulse = sim.walls().meshes[0].impulse();
    let (err_v, err_w) = (
        (v_out - expected).abs() / expected,
        (work - expected_work).abs() / expected_work,
    );
    println!(
        "rebound {v_out:.10} m/s (analytic {expected}, {err_v:.1e}); wall work {work:.10e} J \
         (analytic {expected_work:.10e}, {err_w:.1e}); impulse × V {:.10e} J",
        -impulse.z * v_wall
    );
    assert!(err_v < 2e-6 && err_w < 2e-6);
    // consistency: the ledger's work is the wall's impulse on the sphere times its velocity
    assert!((work + impulse.z * v_wall).abs() < 1e-6 * expected_work);
}

/// The sphere of [`sphere_on_a_conveyor_slides_then_rolls_with_the_surface`] after 46 ms (it
/// rolls from 5.8 ms on): the simulation, the final (v [m/s], ω [rad/s]) of the analysis, the
/// surface speed [m/s], and the slip-phase acceleration measured between t*/4 and 3t*/4
/// [m/s²].
fn conveyor() -> (Simulation, (f64, f64), f64, f64) {
    let (r, e_mod, nu, rho) = SPHERE;
    let (v_surface, mu) = (0.1, 0.5);
    let m = mass();
    let inertia = 0.4 * m * r * r;
    let mat = single_material(e_mod, nu, rho, 0.5, mu);
    let y = e_mod / (1.0 - nu * nu);
    let delta = (m * G / (4.0 / 3.0 * y * r.sqrt())).powf(2.0 / 3.0);
    let (p, mut walls) = sphere_on_floor(&mat, r, delta, 0.0, true);
    walls.walls[0].shape = WallShape::Plane(PlaneWall {
        point: Vector3::zeros(),
        normal: Vector3::z(),
        velocity: Vector3::new(v_surface, 0.0, 0.0),
    });
    let cfg = SimulationConfig {
        time_step: 2e-5,
        gravity: Vector3::new(0.0, 0.0, -G),
        skin: Some(1e-3),
        max_radius: None,
    };
    let mut sim = Simulation::build(cfg, ContactChoice::default(), mat, p, walls).unwrap();
    let lever = r - 0.5 * delta;
    let v_end = v_surface / (1.0 + m * lever * lever / inertia);
    let w_end = -m * lever * v_end / inertia;
    let t_slip = v_end / (mu * G);
    while sim.time() < 0.25 * t_slip {
        sim.step().unwrap();
    }
    let (t1, v1) = (sim.time(), sim.particles().velocity[0].x);
    while sim.time() < 0.75 * t_slip {
        sim.step().unwrap();
    }
    let (t2, v2) = (sim.time(), sim.particles().velocity[0].x);
    sim.run_steps(2_000).unwrap();
    (sim, (v_end, w_end), v_surface, (v2 - v1) / (t2 - t1))
}

#[test]
fn sphere_on_a_conveyor_slides_then_rolls_with_the_surface() {
    let (sim, (v_end, w_end), v_surface, a) = conveyor();
    let mu_g = 0.5 * G;
    let p = sim.particles();
    let (v, w) = (p.velocity[0].x, p.angular_velocity[0].y);
    let errs = [
        (a - mu_g).abs() / mu_g,
        (v - v_end).abs() / v_end,
        (w - w_end).abs() / w_end.abs(),
    ];
    // the surface's work: its impulse on the sphere (minus the wall's) times its velocity
    let work = -sim.walls().walls[0].impulse.x * v_surface;
    let expected_work = v_surface * mass() * v_end;
    let err_work = (work - expected_work).abs() / expected_work;
    println!(
        "slip acceleration {a:.12} (μ g {mu_g}, {:.1e}); v {v:.12} (analytic {v_end:.12}, \
         {:.1e}), ω {w:.10} (analytic {w_end:.10}, {:.1e}); impulse × V {work:.12e} J \
         (V m v {expected_work:.12e}, {err_work:.1e})",
        errs[0], errs[1], errs[2]
    );
    assert!(errs.iter().all(|&e| e < 1e-12) && err_work < 1e-12);
}

#[test]
fn conveyor_ledger_books_the_work_the_surface_did() {
    let (sim, (v_end, w_end), v_surface, _) = conveyor();
    let (m, r) = (mass(), SPHERE.0);
    let work = v_surface * m * v_end;
    let kinetic = 0.5 * m * v_end * v_end + 0.5 * 0.4 * m * r * r * w_end * w_end;
    let ledger = sim.energy();
    let err_work = (ledger.wall_work - work).abs() / work;
    let err_diss = (ledger.dissipated_friction - (work - kinetic)).abs() / (work - kinetic);
    println!(
        "wall work {:.10e} J (V m v {work:.10e}, {err_work:.1e}); friction dissipated {:.10e} J \
         (analytic {:.10e}, {err_diss:.1e})",
        ledger.wall_work,
        ledger.dissipated_friction,
        work - kinetic
    );
    // the work V · m v is exact (see the impulse above); 1e-9 leaves room for round-off
    assert!(err_work < 1e-9 && err_diss < 1e-9);
}
