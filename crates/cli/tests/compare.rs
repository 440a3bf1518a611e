//! `tephra compare` through the binary (issue 24, item 8): one steel sphere (R = 5 mm) at
//! 1 m/s onto the centre of a small clamped aluminium plate (0.1 × 0.1 × 0.004 m, TET4),
//! explicit coupling against `rigid`.
//!
//! Physics asserted:
//! - rigid: the momentum transferred is m v_0 (1 + e) with e = 0.9 realised within 0.2 %
//!   (physics.md §8: lagged velocity Verlet at Δt ≤ t_c/50 realises 0.9004 for e = 0.9;
//!   `step: auto` takes t_c/50 of the Hertz impact, §7);
//! - deformable: the sphere is stopped (at least m v_0 transferred) but rebounds slower than
//!   from the rigid plate, because part of its energy stays in the plate's vibration: the
//!   transferred momentum lies strictly between m v_0 and the rigid run's;
//! - the rigid plate does not deflect, the deformable one does;
//! - a scene without a deformable plate is refused with exit code 2.
#![cfg(unix)]

use std::path::PathBuf;
use std::process::Command;

const SCENE: &str = "\
time: {step: auto, duration: 3.0e-4}
gravity: [0, 0, 0]
contact: {normal: hertz, tangential: history}
materials:
  steel: {youngs_modulus: 208.0e9, poisson_ratio: 0.3, density: 7850}
  aluminium: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
pairs:
  - {materials: [steel, steel], restitution: 0.9, friction: 0.3}
  - {materials: [steel, aluminium], restitution: 0.9, friction: 0.3}
particles:
  - list: [{position: [0.05, 0.05, 0.00901], velocity: [0, 0, -1], radius: 0.005, material: steel}]
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.1, 0.1, 0.004], divisions: [4, 4, 1], element: tet4}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  loaded: z_max
  wall_material: aluminium
coupling: explicit
output: {every: 1.0e-5, vtk: false}
threads: 1
";

/// A fresh scratch directory for the test `tag`.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tephra-compare-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The (deformable, rigid) values of `quantity` in `comparison.csv`.
fn values(csv: &str, quantity: &str) -> (f64, f64) {
    let row = csv
        .lines()
        .find(|l| l.starts_with(&format!("{quantity},")))
        .unwrap_or_else(|| panic!("no row {quantity} in\n{csv}"));
    let f: Vec<&str> = row.split(',').collect();
    (f[2].parse().unwrap(), f[3].parse().unwrap())
}

#[test]
fn a_sphere_rebounds_slower_from_the_deformable_plate_than_from_the_rigid_one() {
    let dir = scratch("sphere");
    let scene = dir.join("sphere_on_plate.yaml");
    std::fs::write(&scene, SCENE).unwrap();
    let out = dir.join("cmp");
    let result = Command::new(env!("CARGO_BIN_EXE_tephra"))
        .args(["compare", scene.to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "{stderr}");
    let csv = std::fs::read_to_string(out.join("comparison.csv")).unwrap();
    assert_eq!(csv.lines().count(), 10, "{csv}");
    let md = std::fs::read_to_string(out.join("comparison.md")).unwrap();
    assert!(md.contains("| momentum_transferred | N s |"), "{md}");
    assert!(
        out.join("deformable/summary.json").exists() && out.join("rigid/summary.json").exists()
    );

    let mass = 4.0 / 3.0 * std::f64::consts::PI * 0.005f64.powi(3) * 7850.0;
    let (deformable, rigid) = values(&csv, "momentum_transferred");
    let expected_rigid = mass * 1.0 * (1.0 + 0.9);
    assert!(
        (rigid - expected_rigid).abs() < 2e-3 * expected_rigid,
        "rigid: {rigid} N s against m v0 (1 + e) = {expected_rigid}"
    );
    assert!(
        deformable > mass && deformable < rigid * 0.999,
        "deformable: {deformable} N s, not between m v0 = {mass} and the rigid {rigid}"
    );
    let (bent, flat) = values(&csv, "peak_deflection");
    assert!(bent > 0.0 && flat == 0.0, "deflections {bent}, {flat}");
}

#[test]
fn a_scene_without_a_deformable_plate_is_refused() {
    let dir = scratch("rigid");
    let scene = dir.join("rigid.yaml");
    std::fs::write(
        &scene,
        SCENE.replace("coupling: explicit", "coupling: rigid"),
    )
    .unwrap();
    let result = Command::new(env!("CARGO_BIN_EXE_tephra"))
        .args(["compare", scene.to_str().unwrap(), "--out"])
        .arg(dir.join("cmp"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("rigid.yaml") && stderr.contains("deformable"),
        "{stderr}"
    );
}
