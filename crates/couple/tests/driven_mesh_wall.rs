//! A mesh wall driven from outside (`Simulation::drive_mesh_wall`, the hook the plate moves
//! its surface with) sweeps into a glass sphere at rest (R = 5 mm, no gravity): the wall
//! starts 3 skins away, so the sphere is not a candidate of the wall until the travel the
//! driving books forces a neighbour rebuild (without it the wall passes through the sphere).
//! An infinitely heavy wall at speed V hitting a sphere at rest sends it off at (1 + e) V
//! (physics.md §8: the realized e equals the input; at Δt = t_c/200 tephra's restitution is
//! within 2e-4 of it with the accurate contact velocities, measured 4.6e-5; the lagged default
//! loses restitution as LIGGGHTS does, docs/stability.md), so the driven wall's velocity
//! enters the damping.
mod common;
use common::*;
use nalgebra::Vector3;
use tephra_dem::contact::{ContactChoice, ContactVelocity};
use tephra_dem::prelude::*;

/// The vertices of a 40 mm square at height `z` [m].
fn square(z: f64) -> Vec<Vector3<f64>> {
    let c = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    c.map(|(x, y)| Vector3::new(0.02 * x, 0.02 * y, z)).to_vec()
}

/// The walls: the square at height `z` [m] as the static mesh wall `floor` of material 1, to
/// be driven.
fn floor_at(z: f64) -> WallSet {
    let mesh = TriangleMesh::try_new(square(z), vec![[0, 1, 2], [0, 2, 3]]).unwrap();
    let material = WallMaterial {
        material: MaterialId(1),
        rigid: false,
    };
    let mut walls = WallSet::default();
    walls
        .meshes
        .push(MeshWall::new("floor", mesh, material, MeshMotion::Static));
    walls
}

#[test]
fn driven_wall_hits_a_resting_sphere_as_a_moving_wall() {
    let (speed, restitution) = (0.5, 0.5);
    let dt = hertz_contact_time(speed) / 200.0;
    let mats = materials(restitution, 0.0);
    let mut p = Particles::default();
    p.push(
        Vector3::zeros(),
        Vector3::zeros(),
        RADIUS,
        MaterialId(0),
        &mats,
    );
    let skin = 0.1 * RADIUS;
    let start = -RADIUS - 3.0 * skin;
    let walls = floor_at(start);
    let config = SimulationConfig {
        time_step: dt,
        gravity: Vector3::zeros(),
        skin: Some(skin),
        ..Default::default()
    };
    let choice = ContactChoice {
        velocity: ContactVelocity::Predicted,
        ..Default::default()
    };
    let mut sim = Simulation::build(config, choice, mats, p, walls).unwrap();
    let up = vec![Vector3::new(0.0, 0.0, speed); 4];
    let mut touched = false;
    for k in 1..=20_000 {
        sim.drive_mesh_wall(0, &square(start + speed * dt * k as f64), &up)
            .unwrap();
        sim.step().unwrap();
        let force = sim.walls().meshes[0].normal_force();
        touched |= force > 0.0;
        if touched && force == 0.0 {
            break;
        }
    }
    assert!(touched, "the driven wall never met the sphere");
    let v = sim.particles().velocity[0].z;
    let err = v / ((1.0 + restitution) * speed) - 1.0;
    println!(
        "sphere leaves at {v} m/s; (1 + e) V within {err:.2e}; {} rebuilds",
        sim.neighbor_builds()
    );
    assert!(err.abs() < 2e-4, "{v}");
    assert!(sim.neighbor_builds() > 1);
}

/// A driven wall's speed bounds the reach of the steps it moves in, not of every later one:
/// a surface that once moved at 0.35 skin per step and then stopped must not stop a sphere
/// that speeds up (gravity along +z) from 0.1 to 0.3 skin per step, as if together they
/// crossed half the skin. Before, the reach kept the largest driven speed ever seen and the
/// run stopped "unstable" once the sphere passed 0.15 skin per step.
#[test]
fn a_wall_that_stopped_does_not_widen_the_reach() {
    let mats = materials(0.5, 0.0);
    let skin = 0.1 * RADIUS;
    let dt = hertz_contact_time(0.5) / 200.0;
    let steps = 100;
    let mut p = Particles::default();
    p.push(
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, 0.1 * skin / dt),
        RADIUS,
        MaterialId(0),
        &mats,
    );
    let floor = -RADIUS - 3.0 * skin;
    let walls = floor_at(floor);
    let config = SimulationConfig {
        time_step: dt,
        gravity: Vector3::new(0.0, 0.0, 0.2 * skin / (dt * dt * steps as f64)),
        skin: Some(skin),
        ..Default::default()
    };
    let mut sim = Simulation::build(config, Default::default(), mats, p, walls).unwrap();
    // one step with the surface moving at 0.35 skin per step (in place: only its velocity)
    let fast = vec![Vector3::new(0.0, 0.0, 0.35 * skin / dt); 4];
    sim.drive_mesh_wall(0, &square(floor), &fast).unwrap();
    sim.step().unwrap();
    let rest = vec![Vector3::zeros(); 4];
    for _ in 0..steps {
        sim.drive_mesh_wall(0, &square(floor), &rest).unwrap();
        sim.step().unwrap();
    }
    let v = sim.particles().velocity[0].z * dt / skin;
    assert!((v - 0.302).abs() < 1e-3, "{v} skin per step");
}
