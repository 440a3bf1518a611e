//! STL-style triangle-mesh walls against the plane wall they discretise (foundation of the
//! sand-impact scenes, issue 3 items 1, 3 and 4):
//! - a sphere at rest on the two-triangle square floor, exactly on the diagonal or exactly on a
//!   corner shared by both triangles, carries its weight within 0.1 % (the floor's normal
//!   impulse over a window / window);
//! - a sphere rolling across a finely triangulated floor follows the plane-wall trajectory
//!   (relative 1e-6);
//! - mesh and plane walls give the same restitution (relative 1e-9);
//! - a conveyor surface velocity (LIGGGHTS `surfacevel`) and a translating mesh both bring a
//!   resting sphere to rolling at (2/7) of the belt speed (friction through the contact point
//!   conserves the angular momentum about it), within 1 %;
//! - the impulses of all walls, triangle by triangle, equal the particles' momentum change
//!   minus the gravity impulse (relative 1e-9).
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

const R: f64 = 0.005;

fn material() -> MaterialTable {
    single_material(1e7, 0.3, 2500.0, 0.5, 0.5)
}

/// A square floor z = 0 over [−half, half]², `n`×`n` squares of two triangles each.
fn floor_mesh(half: f64, n: usize) -> TriangleMesh {
    let mut vertices = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let s = 2.0 * half / n as f64;
            vertices.push(Vector3::new(
                -half + i as f64 * s,
                -half + j as f64 * s,
                0.0,
            ));
        }
    }
    let mut triangles = Vec::new();
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriangleMesh::try_new(vertices, triangles).unwrap()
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
    let mat = material();
    let mut p = Particles::default();
    p.push(
        Vector3::from(position),
        Vector3::from(velocity),
        R,
        MaterialId(0),
        &mat,
    );
    let cfg = SimulationConfig {
        time_step: 2e-5,
        gravity: Vector3::new(0.0, 0.0, -gravity),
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
        println!("{label}: floor force / weight = {:.7}", force / weight);
        assert!(
            (force - weight).abs() / weight < 1e-3,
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
        assert!((v - expected).abs() / expected < 0.01, "{label}: {v}");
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
    assert!(residual < 1e-9, "{residual}");
}
