//! `tephra check` refuses a particle placed behind or deep inside a wall (issue 23, item 6):
//! the scene fails to load with an error naming the wall (its scene name), the particle
//! source (field path) and the source's line. The depth that makes it an error is the one at
//! which the run stops at its first step: an overlap above `OVERLAP_LIMIT` (0.5) of the
//! radius (the contact geometry of physics.md §1, δ_n = R_i − distance to the wall); a
//! shallower overlap is a warning. The overlaps are set by construction and checked to 1e-12
//! relative (the rounding of a few additions of numbers of order 0.1 m).
use std::path::Path;
use tephra_scene::prelude::*;

/// A box scene: a mesh floor `bottom` (the repository's two triangles, x, y in [−0.2, 0.2]
/// at z = 0), the plane `x_min` at x = −0.2 facing +x, and the `particles` section.
fn scene(particles: &str) -> String {
    format!(
        "\
time: {{step: auto, duration: 0.01}}
materials:
  sand: {{youngs_modulus: 66.3e9, poisson_ratio: 0.15, density: 2700}}
pairs:
  - {{materials: [sand, sand], restitution: 0.5, friction: 0.5}}
walls:
  - {{name: bottom, mesh: {{file: ../../meshes/box_bottom.stl}}, material: sand}}
  - {{name: x_min, plane: {{point: [-0.2, 0, 0], normal: [1, 0, 0]}}, material: sand}}
particles:
{particles}
output: {{every: 0.005}}
"
    )
}

/// The scene parsed as a file of this crate's directory (the mesh path is relative to it).
fn parse(text: &str) -> Result<Scene, SceneError> {
    Scene::parse(
        text,
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scene.yaml"),
    )
}

/// Line (1-based) of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).expect("needle in text")]
        .matches('\n')
        .count()
        + 1
}

/// The number printed after `before` in `message`.
fn number_after(message: &str, before: &str) -> f64 {
    let rest = &message[message.find(before).expect(before) + before.len()..];
    let end = rest.find([' ', ':']).unwrap_or(rest.len());
    rest[..end].parse().unwrap()
}

/// Asserts that `e` names `wall`, the `field` and the line of `needle`.
fn assert_names(e: &SceneError, text: &str, wall: &str, field: &str, needle: &str) {
    assert_eq!(e.field, field, "{e}");
    assert_eq!(e.line, Some(line_of(text, needle)), "{e}");
    assert!(e.reason.contains(&format!("wall `{wall}`")), "{e}");
    assert!(
        e.reason.contains("the run would stop at its first step"),
        "{e}"
    );
}

#[test]
fn listed_particle_behind_a_plane_is_an_error_naming_the_wall_and_the_line() {
    // the second listed sphere's centre lies 0.01 m behind x_min (x = −0.21)
    let text = scene(
        "  - list:
      - {position: [0, 0, 0.5], radius: 0.02, material: sand}
      - {position: [-0.21, 0, 0.5], radius: 0.02, material: sand}",
    );
    let e = parse(&text).unwrap_err();
    assert_names(
        &e,
        &text,
        "x_min",
        "particles[0].list[1]",
        "{position: [-0.21",
    );
    assert!(e.reason.contains("lies behind wall `x_min`"), "{e}");
    let behind = number_after(&e.reason, "its centre is ");
    assert!((behind - 0.01).abs() < 1e-12 * 0.2, "{e}");
    println!("{e}");
}

#[test]
fn listed_particle_deep_in_the_mesh_floor_is_an_error() {
    // radius 0.02 at z = 0.008 overlaps the floor by 0.012 = 0.6 R (> 0.5 R); the first
    // source, a lattice clear of the walls, shifts the listed entry's occurrence count
    let text = scene(
        "  - lattice: {material: sand, radius: 0.02, origin: [0, 0, 0.3], spacing: 0.05, counts: [2, 2, 2]}
  - list:
      - {position: [0.1, 0.1, 0.008], radius: 0.02, material: sand}",
    );
    let e = parse(&text).unwrap_err();
    assert_names(
        &e,
        &text,
        "bottom",
        "particles[1].list[0]",
        "{position: [0.1, 0.1",
    );
    let overlap = number_after(&e.reason, "by ");
    assert!((overlap - 0.012).abs() < 1e-12 * 0.2, "{e}");
}

#[test]
fn lattice_crossing_a_plane_is_an_error_at_the_lattice() {
    // the lattice's first column sits at x = −0.19, 0.01 from x_min: overlap 0.01 = 0.5 R
    // plus the 1e-4 that puts it over the limit
    let text = scene(
        "  - list: [{position: [0, 0, 0.5], radius: 0.02, material: sand}]
  - lattice: {material: sand, radius: 0.0202, origin: [-0.19, 0, 0.3], spacing: 0.05, counts: [2, 1, 1]}",
    );
    let e = parse(&text).unwrap_err();
    assert_names(&e, &text, "x_min", "particles[1].lattice", "lattice:");
    let overlap = number_after(&e.reason, "by ");
    assert!((overlap - 0.0102).abs() < 1e-12 * 0.2, "{e}");
}

#[test]
fn shallow_wall_overlap_is_a_warning() {
    // 0.004 = 0.2 R into the floor: the contact pushes the sphere out, the run goes on
    let text = scene("  - list: [{position: [0, 0, 0.016], radius: 0.02, material: sand}]");
    let s = parse(&text).unwrap();
    let w: Vec<&String> = s
        .warnings
        .iter()
        .filter(|w| w.contains("wall `bottom`"))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", s.warnings);
    assert!(w[0].starts_with("particles[0].list[0]: "), "{}", w[0]);
    let overlap = number_after(w[0], "by ");
    assert!((overlap - 0.004).abs() < 1e-12 * 0.2, "{}", w[0]);
}
