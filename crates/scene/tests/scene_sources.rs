//! Particle sources and walls as the schema documents them (issue 2, item 7): a CSV bed with
//! optional velocities relative to the scene file, a cylinder wall with a normalised axis and
//! a rigid flag, a zero normal rejected, and `hooke` requiring its characteristic velocity.
use std::sync::atomic::{AtomicUsize, Ordering};
use tephra_dem::prelude::*;
use tephra_dem::walls::WallShape;
use tephra_scene::prelude::*;

fn yaml(walls: &str, contact: &str) -> String {
    format!(
        "\
time: {{step: auto, duration: 0.01}}
contact: {contact}
materials:
  glass: {{youngs_modulus: 1.0e7, poisson_ratio: 0.3, density: 2500}}
pairs:
  - {{materials: [glass, glass], restitution: 0.5, friction: 0.5}}
walls:
{walls}
particles:
  - csv: {{file: bed.csv, material: glass}}
output: {{every: 0.001}}
"
    )
}

const DRUM: &str =
    "  - {name: drum, cylinder: {axis_point: [0, 0, 0], axis: [0, 0, 3], radius: 0.1}, material: glass, rigid: true}";

fn in_dir(text: &str) -> (std::path::PathBuf, Result<Scene, SceneError>) {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let n = COUNT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("tephra-scene-sources-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("bed.csv"),
        "x,y,z,radius,vx,vy,vz\n0,0,0.01,0.002,0,0,-1\n0.01,0,0.01,0.003,0,0,0\n",
    )
    .unwrap();
    let file = dir.join("scene.yaml");
    std::fs::write(&file, text).unwrap();
    let scene = Scene::load(&file);
    (dir, scene)
}

#[test]
fn csv_bed_and_cylinder_wall() {
    let (dir, scene) = in_dir(&yaml(DRUM, "{normal: hertz}"));
    let s = scene.unwrap();
    assert_eq!(s.particles.len(), 2);
    assert_eq!(s.particles.velocity[0], Vector3::new(0.0, 0.0, -1.0));
    assert_eq!(s.particles.radius[1], 0.003);
    let w = &s.walls.walls[0];
    assert!(w.material.rigid);
    match w.shape {
        WallShape::Cylinder(c) => assert_eq!(c.axis, Vector3::new(0.0, 0.0, 1.0)),
        _ => panic!("not a cylinder"),
    }
    // T_R is taken for the smallest sphere (physics.md §6).
    let glass = Material::new(1e7, 0.3, 2500.0).unwrap();
    assert_eq!(s.time_step.rayleigh_time, rayleigh_time(0.002, &glass));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn zero_normal_is_rejected() {
    let floor = "  - {name: floor, plane: {point: [0, 0, 0], normal: [0, 0, 0]}, material: glass}";
    let (dir, scene) = in_dir(&yaml(floor, "{normal: hertz}"));
    let e = scene.unwrap_err();
    assert_eq!(e.field, "walls[0].plane.normal");
    assert!(e.reason.contains("zero vector"), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn hooke_needs_a_characteristic_velocity() {
    let (dir, scene) = in_dir(&yaml(DRUM, "{normal: hooke}"));
    let e = scene.unwrap_err();
    assert_eq!(
        (e.field.as_str(), e.line),
        ("contact.characteristic_velocity", Some(2)),
        "{e}"
    );
    let (dir2, ok) = in_dir(&yaml(DRUM, "{normal: hooke, characteristic_velocity: 1.0}"));
    assert_eq!(
        ok.unwrap().contact.normal,
        NormalChoice::Hooke {
            characteristic_velocity: 1.0
        }
    );
    std::fs::remove_dir_all(dir).unwrap();
    std::fs::remove_dir_all(dir2).unwrap();
}
