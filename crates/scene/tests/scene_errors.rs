//! Scene validation (issue 2, item 7 and item 4): unknown keys and out-of-range values are
//! errors naming file, line, column and field; a missing pair names the pair; a step beyond
//! the normal-mode stability limit (docs/stability.md §7) names it; `step: auto` takes the
//! smallest sub-model bound, its Rayleigh one step_factor · T_R exactly (relative 1e-12).
use tephra_dem::prelude::*;
use tephra_scene::prelude::*;

/// A valid scene; `{time}`, `{glass}` and `{pair}` are replaced by the tests.
const BASE: &str = "\
time: {time}
gravity: [0, 0, -9.81]
materials:
  glass: {glass}
  steel: {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7850}
pairs:
  - {pair}
  - {materials: [glass, steel], restitution: 0.8, friction: 0.4}
walls:
  - {name: floor, plane: {point: [0, 0, 0], normal: [0, 0, 2]}, material: steel}
particles:
  - lattice: {material: glass, radius: 0.002, origin: [0.003, 0.003, 0.003], spacing: 0.0045, counts: [3, 3, 3], jitter: 0.0002, seed: 7}
output: {every: 0.01}
";

fn scene(time: &str, glass: &str, pair: &str) -> String {
    BASE.replace("{time}", time)
        .replace("{glass}", glass)
        .replace("{pair}", pair)
}

const TIME: &str = "{step: auto, duration: 0.1}";
const GLASS: &str = "{youngs_modulus: 48.0e9, poisson_ratio: 0.2, density: 2800}";
const PAIR: &str = "{materials: [glass, glass], restitution: 0.9, friction: 0.3}";

fn parse(text: &str) -> Result<Scene, SceneError> {
    Scene::parse(text, "scene.yaml".as_ref())
}

#[test]
fn valid_scene_loads_and_normalises_the_floor_normal() {
    let s = parse(&scene(TIME, GLASS, PAIR)).unwrap();
    assert_eq!(s.particles.len(), 27);
    match s.walls.walls[0].shape {
        tephra_dem::walls::WallShape::Plane(p) => assert_eq!(p.normal, Vector3::new(0.0, 0.0, 1.0)),
        _ => unreachable!(),
    }
    // Same seed, same particles.
    let again = parse(&scene(TIME, GLASS, PAIR)).unwrap();
    assert_eq!(s.particles.position, again.particles.position);
}

#[test]
fn unknown_key_gives_line_and_column() {
    let text = scene(TIME, GLASS, PAIR)
        .replace("output: {every: 0.01}", "output: {every: 0.01}\nthreadz: 2");
    let e = parse(&text).unwrap_err();
    assert_eq!((e.line, e.column), (Some(14), Some(1)), "{e}");
    assert!(e.reason.contains("unknown field `threadz`"), "{e}");
    assert!(
        e.to_string()
            .starts_with("scene.yaml:14:1: threadz: unknown field"),
        "{e}"
    );
}

#[test]
fn unknown_key_inside_a_flow_map_points_at_the_key() {
    let e = parse(&scene(
        TIME,
        "{youngs_modulus: 48.0e9, poisson: 0.2, density: 2800}",
        PAIR,
    ))
    .unwrap_err();
    assert_eq!(
        (e.line, e.column, e.field.as_str()),
        (Some(4), Some(35), "materials.glass.poisson"),
        "{e}"
    );
}

#[test]
fn out_of_range_poisson_ratio_names_field_line_and_column() {
    let e = parse(&scene(
        TIME,
        "{youngs_modulus: 48.0e9, poisson_ratio: 0.7, density: 2800}",
        PAIR,
    ))
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "scene.yaml:4:50: materials.glass.poisson_ratio: must lie in (-1, 0.5), got 0.7"
    );
}

#[test]
fn out_of_range_restitution_names_field_line_and_column() {
    let e = parse(&scene(
        TIME,
        GLASS,
        "{materials: [glass, glass], restitution: 1.2, friction: 0.3}",
    ))
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "scene.yaml:7:46: pairs[0].restitution: must lie in (0, 1], got 1.2"
    );
}

#[test]
fn missing_pair_names_the_pair() {
    let e = parse(&scene(
        TIME,
        GLASS,
        "{materials: [steel, steel], restitution: 0.9, friction: 0.3}",
    ))
    .unwrap_err();
    assert_eq!(e.field, "pairs");
    assert_eq!(e.line, Some(6));
    assert!(e.reason.contains("[glass, glass]"), "{e}");
}

#[test]
fn unknown_material_is_located() {
    let e = parse(&scene(
        TIME,
        GLASS,
        "{materials: [glass, glas], restitution: 0.9, friction: 0.3}",
    ))
    .unwrap_err();
    assert_eq!((e.line, e.column), (Some(7), Some(25)), "{e}");
    assert!(e.reason.contains("unknown material `glas`"), "{e}");
}

#[test]
fn step_beyond_stability_prints_both_times() {
    let e = parse(&scene("{step: 1.0e-4, duration: 0.1}", GLASS, PAIR)).unwrap_err();
    assert_eq!(e.field, "time.step");
    assert!(e.reason.contains("beyond stability"), "{e}");
    // the lagged bound of the normal mode at the impact overlap (docs/stability.md §7)
    assert!(e.reason.contains("normal mode"), "{e}");
}

#[test]
fn step_above_customary_fraction_warns() {
    let auto = parse(&scene(TIME, GLASS, PAIR)).unwrap();
    let dt = 0.5 * auto.time_step.rayleigh_time;
    let s = parse(&scene(
        &format!("{{step: {dt:e}, duration: 0.1}}"),
        GLASS,
        PAIR,
    ))
    .unwrap();
    // one warning per exceeded bound, the Rayleigh one (0.15 T_R) among them
    assert!(
        s.warnings.iter().any(|w| w.contains("Rayleigh bound"))
            && s.warnings.iter().all(|w| w.starts_with("time step")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn auto_step_is_step_factor_times_rayleigh_time() {
    let s = parse(&scene(
        "{step: auto, step_factor: 0.1, duration: 0.1}",
        GLASS,
        PAIR,
    ))
    .unwrap();
    let glass = Material::new(48e9, 0.2, 2800.0).unwrap();
    let tr = rayleigh_time(0.002, &glass);
    assert!((s.time_step.rayleigh_time - tr).abs() <= 1e-12 * tr);
    // auto takes the smallest bound; the Rayleigh one is step_factor · T_R exactly
    let rayleigh = |s: &Scene| s.time_step.bounds.bounds[0].value_s;
    assert!((rayleigh(&s) - 0.1 * tr).abs() <= 1e-12 * tr);
    assert_eq!(
        s.time_step.step,
        s.time_step.bounds.controlling().unwrap().value_s
    );
    assert!(s.time_step.step <= 0.1 * tr);
    assert_eq!(s.config.time_step, s.time_step.step);
    let default = parse(&scene(TIME, GLASS, PAIR)).unwrap();
    assert!((rayleigh(&default) - 0.15 * tr).abs() <= 1e-12 * tr);
}

/// The floor of [`BASE`] with the wall velocity `velocity` (YAML).
fn floor_moving_at(velocity: &str) -> Result<Scene, SceneError> {
    parse(&scene(TIME, GLASS, PAIR).replace(
        "normal: [0, 0, 2]}, material: steel}",
        &format!("normal: [0, 0, 2]}}, material: steel, velocity: {velocity}}}"),
    ))
}

#[test]
fn plane_velocity_with_a_normal_part_is_located() {
    // a plane stays in place: its velocity is a surface velocity (a conveyor), in the plane
    assert!(floor_moving_at("[0.1, 0.2, 0]").is_ok());
    let e = floor_moving_at("[0.1, 0, 1e-3]").unwrap_err();
    assert_eq!(e.field, "walls[0].velocity", "{e}");
    assert_eq!(e.line, Some(10), "{e}");
    assert!(e.reason.contains("normal part 0.001 m/s"), "{e}");
}
