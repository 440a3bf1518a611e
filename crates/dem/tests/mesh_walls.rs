//! STL-style triangle-mesh walls (foundation of the sand-impact scenes, issue 3 items 1, 3
//! and 4). Most checks here are consistency checks: the mesh against the plane wall it
//! discretises, and the wall ledger against the particles' momentum. They show that the mesh
//! path reproduces the plane path, not that either force law is right; the laws are checked
//! independently by `hertz_impact.rs` (Hertz on a plane, published and exact values),
//! `dissimilar_materials.rs` (Hertz and Mindlin G* on compliant planes and meshes of another
//! material, exact values), `oblique_impact.rs` (friction and spin on a plane, independent
//! integration) and `tangential_oscillation.rs` (Mindlin k_t).
//! - static balance (physical): a sphere at rest on the two-triangle square floor, exactly on
//!   the diagonal or exactly on a corner shared by both triangles, carries its weight within
//!   1e-11 (the floor's normal impulse over a window / window; measured 5.1e-13, round-off;
//!   was 1e-3);
//! - consistency: a sphere rolling across a finely triangulated floor follows the plane-wall
//!   trajectory (relative 1e-6), and six spheres rolling past each other on a slope, which the
//!   neighbour rebuilds reorder while static friction loads their tangential springs, follow
//!   theirs (1e-9 m, relative 1e-9), and roll down at (5/7) g sin θ within 2e-3 (physical;
//!   measured 4e-4, was 1 %);
//! - consistency: mesh and plane walls give the same restitution (relative 1e-9);
//! - physical: a conveyor surface velocity (LIGGGHTS `surfacevel`) and a translating mesh both
//!   bring a resting sphere to rolling at (2/7) of the belt speed (friction through the contact
//!   point conserves the angular momentum about it), within 3e-3 (measured 1.2e-3, was 1 %);
//! - consistency: the impulses of all walls, triangle by triangle, equal the particles'
//!   momentum change minus the gravity impulse within 5e-12 relative (round-off; measured
//!   3.2e-13, was 1e-9).
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

const R: f64 = 0.005;

fn material() -> MaterialTable {
    single_material(1e7, 0.3, 2500.0, 0.5, 0.5)
}

fn mesh_floor(n: usize, motion: MeshMotion) -> WallSet {
    let mut walls = WallSet::default();
    let material = WallMaterial {
        material: MaterialId(0),
        rigid: false,
    };
    walls.meshes.push(MeshWall::new(
        "floor",
        floor_mesh(0.05, n),
        material,
        motion,
    ));
    walls
}

fn plane_floor() -> WallSet {
    let mut walls = WallSet::default();
    walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 0, false));
    walls
}

fn sim(position: [f64; 3], velocity: [f64; 3], walls: WallSet, gravity: f64) -> Simulation {
    let start = Sphere {
        position,
        velocity,
        spin: [0.0; 3],
        radius: R,
    };
    spheres(&[start], walls, Vector3::new(0.0, 0.0, -gravity))
}

/// The initial state of one sphere [m, m/s, rad/s, m].
#[derive(Clone, Copy)]
struct Sphere {
    position: [f64; 3],
    velocity: [f64; 3],
    spin: [f64; 3],
    radius: f64,
}

fn spheres(start: &[Sphere], walls: WallSet, gravity: Vector3<f64>) -> Simulation {
    let mat = material();
    let mut p = Particles::default();
    for s in start {
        p.push(
            Vector3::from(s.position),
            Vector3::from(s.velocity),
            s.radius,
            MaterialId(0),
            &mat,
        );
        *p.angular_velocity.last_mut().unwrap() = Vector3::from(s.spin);
    }
    let cfg = SimulationConfig {
        time_step: 2e-5,
        gravity,
        skin: Some(1e-3),
        max_radius: None,
    };
    Simulation::build(cfg, ContactChoice::default(), mat, p, walls).unwrap()
}

fn floor_normal_impulse(s: &Simulation) -> f64 {
    s.walls()
        .meshes
        .iter()
        .map(|m| m.normal_impulse())
        .sum::<f64>()
        + s.walls()
            .walls
            .iter()
            .map(|w| w.normal_impulse)
            .sum::<f64>()
}

#[test]
fn sphere_on_diagonal_or_shared_corner_carries_its_weight() {
    // the diagonal of the one-square floor runs from (−h, −h) to (h, h); the corner (h, h) and
    // (−h, −h) are shared by both triangles; the sphere at a shared vertex sits on the square's
    // corner, so use a floor of 2×2 squares whose centre vertex is shared by six triangles
    for (label, n, x, y) in [
        ("diagonal", 1, 0.01, 0.01),
        ("centre of the diagonal", 1, 0.0, 0.0),
        ("shared corner", 2, 0.0, 0.0),
    ] {
        let mut s = sim(
            [x, y, R - 1e-5],
            [0.0; 3],
            mesh_floor(n, MeshMotion::Static),
            9.81,
        );
        let weight = s.particles().mass(0) * 9.81;
        s.run_steps(5_000).unwrap();
        let (j0, t0) = (floor_normal_impulse(&s), s.time());
        s.run_steps(5_000).unwrap();
        let force = (floor_normal_impulse(&s) - j0) / (s.time() - t0);
        println!(
            "{label}: floor force / weight − 1 = {:+.2e}",
            force / weight - 1.0
        );
        assert!(
            (force - weight).abs() / weight < 1e-11,
            "{label}: {force} vs {weight}"
        );
    }
}

#[test]
fn rolling_across_a_fine_mesh_follows_the_plane() {
    let start = [-0.03, -0.011, R - 1e-6];
    let velocity = [0.3, 0.1, 0.0];
    let mut on_mesh = sim(start, velocity, mesh_floor(40, MeshMotion::Static), 9.81);
    let mut on_plane = sim(start, velocity, plane_floor(), 9.81);
    for _ in 0..10 {
        on_mesh.run_steps(1_000).unwrap();
        on_plane.run_steps(1_000).unwrap();
        let (a, b) = (on_mesh.particles(), on_plane.particles());
        let dx = (a.position[0] - b.position[0]).norm() / b.position[0].norm();
        let dv = (a.velocity[0] - b.velocity[0]).norm() / b.velocity[0].norm();
        assert!(
            dx < 1e-6 && dv < 1e-6,
            "t = {}: position {dx:e}, velocity {dv:e}",
            on_mesh.time()
        );
    }
    let travelled = on_plane.particles().position[0].x - start[0];
    println!(
        "rolled {travelled:.4} m across {} triangles' floor; same trajectory",
        2 * 40 * 40
    );
    assert!(travelled > 0.04, "it must cross many triangles");
}

/// Spheres of six sizes rolling without slip, up and down a 10° slope (gravity tilted) in
/// neighbouring lanes, pass each other, so that the neighbour rebuilds reorder them while
/// static friction, a different force on each sphere, loads their tangential springs: on the
/// mesh floor every sphere follows its plane-floor trajectory (positions within 1e-9 m,
/// velocities and spins relative 1e-9), which holds only if each mesh contact keeps its own
/// spring across the reordering.
#[test]
fn rolling_spheres_keep_their_mesh_springs_across_reordering_rebuilds() {
    let start: Vec<Sphere> = (0..6)
        .map(|k| {
            // even lanes roll up the slope from x = −0.03 m, odd ones down from 0.03 m; every
            // sphere has its own size, so that each spring holds a different friction force
            let dir = if k % 2 == 0 { 1.0 } else { -1.0 };
            let radius = (1.0 - 0.07 * k as f64) * R;
            let speed = 0.4 * dir;
            Sphere {
                position: [-0.03 * dir, -0.03 + 0.012 * k as f64, radius - 1e-6],
                velocity: [speed, 0.0, 0.0],
                // rolling: the contact point at rest, v − ω × R ẑ = 0
                spin: [0.0, speed / radius, 0.0],
                radius,
            }
        })
        .collect();
    let slope = 10f64.to_radians();
    let gravity = 9.81 * Vector3::new(-slope.sin(), 0.0, -slope.cos());
    // 10 mm squares over ±0.05 m; the spheres stay within x ∈ [−0.03, 0.03] m
    let mut on_mesh = spheres(&start, mesh_floor(10, MeshMotion::Static), gravity);
    let mut on_plane = spheres(&start, plane_floor(), gravity);
    let order_before = on_mesh.particles().id.clone();
    // a sphere that loses its spring at a rebuild slips until static friction reloads it;
    // one handed another sphere's spring creeps toward its own. Measured by breaking the
    // carry on purpose: 2e-6 m and 6e-9 m at the first check; correct, mesh and plane agree
    // to 1e-17 m
    let mut worst = 0.0f64;
    // the lanes pass each other at about 0.075 s
    for _ in 0..5 {
        on_mesh.run_steps(1_000).unwrap();
        on_plane.run_steps(1_000).unwrap();
        let (a, b) = (on_mesh.particles(), on_plane.particles());
        let (ia, ib) = (a.index_of_id(), b.index_of_id());
        for id in 0..start.len() {
            let (i, j) = (ia[id] as usize, ib[id] as usize);
            let dx = (a.position[i] - b.position[j]).norm();
            let dv = (a.velocity[i] - b.velocity[j]).norm() / b.velocity[j].norm();
            let dw = (a.angular_velocity[i] - b.angular_velocity[j]).norm()
                / b.angular_velocity[j].norm();
            worst = worst.max(dx);
            assert!(
                dx < 1e-9 && dv < 1e-9 && dw < 1e-9,
                "t = {}, sphere {id}: position {dx:e} m, velocity {dv:e}, spin {dw:e}",
                on_mesh.time()
            );
        }
    }
    let p = on_plane.particles();
    let slip = (0..p.len())
        .map(|i| (p.velocity[i].x - p.radius[i] * p.angular_velocity[i].y).abs())
        .fold(0.0, f64::max);
    // rolling down the slope accelerates at (5/7) g sin θ
    let expected = 0.4 + 5.0 / 7.0 * 9.81 * slope.sin() * on_plane.time();
    let odd = p.index_of_id()[1] as usize;
    println!(
        "{} rebuilds, order {order_before:?} -> {:?}; largest position difference {worst:.1e} m; \
         largest slip {slip:.1e} m/s; down-slope speed {:.4} m/s, rolling without slip {expected:.4}",
        on_mesh.neighbor_builds(),
        on_mesh.particles().id,
        -p.velocity[odd].x
    );
    // the test tests something: the spheres were reordered and roll on static friction
    assert!(on_mesh.particles().id != order_before && on_mesh.neighbor_builds() > 10);
    assert!(slip < 1e-3 && (-p.velocity[odd].x - expected).abs() < 2e-3 * expected);
}

#[test]
fn mesh_and_plane_give_the_same_restitution() {
    let rebound = |walls| {
        let mut s = sim([0.012, 0.004, R + 1e-4], [0.0, 0.0, -1.0], walls, 0.0);
        s.run_steps(2_000).unwrap();
        s.particles().velocity[0].z
    };
    let (m, p) = (
        rebound(mesh_floor(3, MeshMotion::Static)),
        rebound(plane_floor()),
    );
    println!("rebound: mesh {m:.9}, plane {p:.9} m/s");
    assert!(((m - p) / p).abs() < 1e-9 && p > 0.4);
}

#[test]
fn conveyor_and_translating_mesh_carry_the_sphere() {
    for (label, walls) in [
        ("surface velocity", {
            let mut w = mesh_floor(4, MeshMotion::Static);
            w.meshes[0]
                .mesh
                .set_surface_velocity(Vector3::new(0.2, 0.0, 0.0));
            w
        }),
        (
            "translating mesh",
            mesh_floor(
                4,
                MeshMotion::Translation {
                    velocity: Vector3::new(0.2, 0.0, 0.0),
                },
            ),
        ),
    ] {
        let mut s = sim([0.0, 0.0, R - 1e-5], [0.0; 3], walls, 9.81);
        s.run_steps(2_000).unwrap(); // 0.04 s; slipping ends after (2/7) V / (μ g) = 0.012 s
        let v = s.particles().velocity[0].x;
        // friction through the contact point leaves the angular momentum about it at zero, so
        // slipping stops when v + R|ω| = V with I|ω| = m v R: v = (2/7) V
        let expected = 2.0 / 7.0 * 0.2;
        println!("{label}: sphere speed {v:.6} m/s, (2/7) V = {expected:.6}");
        assert!((v - expected).abs() / expected < 3e-3, "{label}: {v}");
    }
}

#[test]
fn triangle_impulses_balance_momentum() {
    let mat = material();
    let mut p = Particles::default();
    let mut rng = Rng(11);
    for k in 0..48 {
        let (i, j, l) = (k % 4, (k / 4) % 4, k / 16);
        let jitter = Vector3::new(rng.next() - 0.5, rng.next() - 0.5, 0.0) * 2e-3;
        let x = Vector3::new(
            -0.018 + 0.012 * i as f64,
            -0.018 + 0.012 * j as f64,
            0.01 + 0.012 * l as f64,
        ) + jitter;
        p.push(x, Vector3::new(0.3, -0.2, -1.0), R, MaterialId(0), &mat);
    }
    let mut walls = mesh_floor(6, MeshMotion::Static);
    walls.push(plane("x0", [-0.05, 0.0, 0.0], [1.0, 0.0, 0.0], 0, false));
    walls.push(plane("x1", [0.05, 0.0, 0.0], [-1.0, 0.0, 0.0], 0, false));
    walls.push(plane("y0", [0.0, -0.05, 0.0], [0.0, 1.0, 0.0], 0, false));
    walls.push(plane("y1", [0.0, 0.05, 0.0], [0.0, -1.0, 0.0], 0, false));
    let cfg = SimulationConfig {
        time_step: 2e-5,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        skin: Some(1e-3),
        max_radius: None,
    };
    let mut s = Simulation::build(cfg, ContactChoice::default(), mat, p, walls)
        .unwrap_or_else(|e| panic!("{e}"));
    let momentum = |s: &Simulation| -> Vector3<f64> {
        (0..s.particles().len())
            .map(|k| s.particles().mass(k) * s.particles().velocity[k])
            .sum()
    };
    let p0 = momentum(&s);
    s.run_steps(20_000).unwrap();
    let mass: f64 = (0..s.particles().len())
        .map(|k| s.particles().mass(k))
        .sum();
    let gravity = Vector3::new(0.0, 0.0, -9.81) * mass * s.time();
    let walls_impulse: Vector3<f64> = s
        .walls()
        .walls
        .iter()
        .map(|w| w.impulse)
        .sum::<Vector3<f64>>()
        + s.walls()
            .meshes
            .iter()
            .map(|m| m.impulse())
            .sum::<Vector3<f64>>();
    let residual = (momentum(&s) - p0 - gravity + walls_impulse).norm() / gravity.norm();
    let floor = &s.walls().meshes[0];
    println!(
        "momentum residual {residual:.2e}; floor normal impulse {:.6e} N s over {} triangles",
        floor.normal_impulse(),
        floor.triangle_normal_impulse.len()
    );
    assert!(residual < 5e-12, "{residual}");
}
