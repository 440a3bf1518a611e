//! `--set path=value` overrides (issue 25, item 1) and the nearest-key hint for unknown keys
//! (issue 25, item 4): an override changes the value at its YAML path before validation; a bad
//! path or a bad value is an error naming the `--set` argument, the path and the reason.
//! Values set by an override are compared exactly (they are parsed, not computed); the step
//! `step_factor · T_R` against physics.md §6's Rayleigh time written out here, to 1e-12
//! relative (rounding of the same formula in another order).
use std::path::PathBuf;
use tephra_scene::prelude::*;

const SCENE: &str = "\
time: {step: auto, duration: 0.01}
gravity: [0, 0, -9.81]
materials:
  glass: {youngs_modulus: 48.0e9, poisson_ratio: 0.2, density: 2800}
pairs:
  - {materials: [glass, glass], restitution: 0.9, friction: 0.3}
walls:
  - {name: floor, plane: {point: [0, 0, 0], normal: [0, 0, 1]}, material: glass}
particles:
  - list: [{position: [0, 0, 0.01], radius: 0.002, material: glass}]
output: {every: 0.01, vtk: false}
";

/// `text` written to a scene file of its own.
fn scene_file(tag: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tephra-overrides-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{tag}.yaml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn sets(args: &[&str]) -> Vec<Override> {
    args.iter().map(|a| a.parse().unwrap()).collect()
}

fn load(tag: &str, text: &str, args: &[&str]) -> Result<Scene, SceneError> {
    match load_with_overrides(&scene_file(tag, text), &sets(args))?.0 {
        SceneFile::Particles(s) => Ok(*s),
        SceneFile::Plate(_) | SceneFile::Coupled(_) => unreachable!("a particle scene"),
    }
}

#[test]
fn overrides_change_the_values_at_their_paths() {
    let s = load(
        "changed",
        SCENE,
        &[
            "pairs[0].restitution=0.3",
            "time.step_factor=0.1",
            "gravity=[0, 0, -1.62]",
            "materials.glass.density=2500",
        ],
    )
    .unwrap();
    assert_eq!(s.pairs[0].properties.restitution, 0.3);
    assert_eq!(s.pairs[0].properties.friction, 0.3);
    assert_eq!(<[f64; 3]>::from(s.config.gravity), [0.0, 0.0, -1.62]);
    // physics.md §6: T_R = π R √(ρ/G) / (0.1631 ν + 0.8766), G = Y / (2 (1 + ν)).
    let (y, nu, rho, r): (f64, f64, f64, f64) = (48.0e9, 0.2, 2500.0, 0.002);
    let t_r =
        std::f64::consts::PI * r * (rho / (y / (2.0 * (1.0 + nu)))).sqrt() / (0.1631 * nu + 0.8766);
    assert!((s.time_step.rayleigh_time - t_r).abs() < 1e-12 * t_r);
    assert!((s.time_step.step - 0.1 * t_r).abs() < 1e-12 * t_r);
}

#[test]
fn a_later_override_of_the_same_path_wins_and_none_leaves_the_file_as_is() {
    let s = load(
        "twice",
        SCENE,
        &["pairs[0].friction=0.1", "pairs[0].friction=0.6"],
    )
    .unwrap();
    assert_eq!(s.pairs[0].properties.friction, 0.6);
    assert_eq!(
        load("none", SCENE, &[]).unwrap().pairs[0]
            .properties
            .friction,
        0.3
    );
}

#[test]
fn an_index_out_of_range_names_the_argument_and_the_list_length() {
    let e = load("index", SCENE, &["pairs[3].restitution=0.3"]).unwrap_err();
    assert_eq!(e.field, "pairs[3].restitution");
    assert_eq!(e.line, None);
    assert!(
        e.reason.starts_with(
            "--set pairs[3].restitution=0.3: index 3 is out of range: `pairs` has 1 entries"
        ),
        "{e}"
    );
}

#[test]
fn a_key_under_a_scalar_is_an_error() {
    let e = load("scalar", SCENE, &["pairs[0].friction.value=0.3"]).unwrap_err();
    assert!(
        e.reason
            .contains("`pairs[0].friction` is not a map, so it has no key `value`"),
        "{e}"
    );
}

#[test]
fn an_unknown_key_names_the_argument_and_the_nearest_valid_key() {
    let e = load("unknown", SCENE, &["time.step_factr=0.1"]).unwrap_err();
    assert!(e.reason.starts_with("--set time.step_factr=0.1: "), "{e}");
    assert!(e.reason.contains("unknown field `step_factr`"), "{e}");
    assert!(e.reason.ends_with("(did you mean `step_factor`?)"), "{e}");
}

#[test]
fn a_value_out_of_range_names_the_argument_and_the_reason() {
    let e = load("range", SCENE, &["pairs[0].restitution=1.5"]).unwrap_err();
    assert_eq!(e.line, None);
    assert!(
        e.reason.starts_with("--set pairs[0].restitution=1.5: "),
        "{e}"
    );
    assert!(e.to_string().contains("restitution"), "{e}");
    let e = load("type", SCENE, &["materials.glass.density=heavy"]).unwrap_err();
    assert!(
        e.reason
            .starts_with("--set materials.glass.density=heavy: "),
        "{e}"
    );
    let e = load("yaml", SCENE, &["gravity=[0, 0"]).unwrap_err();
    assert!(
        e.reason
            .starts_with("--set gravity=[0, 0: the value `[0, 0` is not YAML"),
        "{e}"
    );
}

#[test]
fn an_error_of_the_file_itself_stays_located_in_the_file() {
    let text = SCENE.replace("density: 2800", "densty: 2800");
    let e = load("file", &text, &["pairs[0].restitution=0.3"]).unwrap_err();
    assert_eq!((e.line, e.column), (Some(4), Some(55)), "{e}");
    assert!(e.reason.contains("unknown field `densty`"), "{e}");
    assert!(e.reason.ends_with("(did you mean `density`?)"), "{e}");
    assert!(!e.reason.contains("--set"), "{e}");
}
