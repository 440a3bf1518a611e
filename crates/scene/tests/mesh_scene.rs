//! Issue 3, items 5, 6 and 8 on the scene side: mesh walls, insertion sources and the cohesion
//! and rolling options in YAML, and the mesh-wall pressure output of the run loop.
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use tephra_dem::prelude::*;
use tephra_scene::prelude::*;

/// The repository's two-triangle floor, x, y in [−0.2, 0.2] at z = 0.
fn box_bottom() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../meshes/box_bottom.stl")
        .display()
        .to_string()
}

fn temp_dir() -> PathBuf {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let n = COUNT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("tephra-mesh-scene-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scene with the given `contact`, extra `pairs` keys, `walls` and `particles` sections.
fn scene(contact: &str, pair_extra: &str, walls: &str, particles: &str, duration: f64) -> String {
    format!(
        "\
time: {{step: auto, duration: {duration}}}
contact: {contact}
materials:
  glass: {{youngs_modulus: 1.0e7, poisson_ratio: 0.3, density: 2500}}
pairs:
  - {{materials: [glass, glass], restitution: 0.5, friction: 0.5{pair_extra}}}
walls:
{walls}
particles:
{particles}
output: {{every: 0.005}}
"
    )
}

fn floor_wall(extra: &str) -> String {
    format!(
        "  - {{name: bottom, mesh: {{file: {}}}, material: glass{extra}}}",
        box_bottom()
    )
}

const LIST: &str = "  - list: [{position: [0, 0, 0.01], radius: 0.005, material: glass}]";

fn parse(text: &str) -> (PathBuf, Result<Scene, SceneError>) {
    let dir = temp_dir();
    let file = dir.join("scene.yaml");
    std::fs::write(&file, text).unwrap();
    (dir, Scene::load(&file))
}

/// Line (1-based) of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

/// An unknown motion kind is an error at its line, naming the field.
#[test]
fn unknown_motion_kind_is_located() {
    let text = scene(
        "{}",
        "",
        &floor_wall(", motion: {spin: {rate: 2}}"),
        LIST,
        0.01,
    );
    let e = parse(&text).1.unwrap_err();
    println!("{e}");
    assert_eq!(e.line, Some(line_of(&text, "spin")));
    assert!(e.column.is_some());
    assert!(e.field.starts_with("walls[0].motion"), "{}", e.field);
    assert!(e.reason.contains("unknown field `spin`"), "{}", e.reason);
}

/// A negative cohesion energy density is rejected at its value.
#[test]
fn negative_cohesion_density_is_located() {
    let text = scene(
        "{cohesion: sjkr}",
        ", cohesion_energy_density: -5",
        &floor_wall(""),
        LIST,
        0.01,
    );
    let e = parse(&text).1.unwrap_err();
    println!("{e}");
    assert_eq!(e.line, Some(line_of(&text, "cohesion_energy_density")));
    assert_eq!(e.field, "pairs[0].cohesion_energy_density");
    assert!(e.reason.contains("non-negative"), "{}", e.reason);
}

/// A missing STL file is an error at the wall's line that names the file.
#[test]
fn missing_stl_file_is_named() {
    let walls = "  - {name: bottom, mesh: {file: no_such_floor.stl}, material: glass}";
    let text = scene("{}", "", walls, LIST, 0.01);
    let e = parse(&text).1.unwrap_err();
    println!("{e}");
    assert_eq!(e.line, Some(line_of(&text, "no_such_floor.stl")));
    assert_eq!(e.field, "walls[0].mesh.file");
    assert!(e.reason.contains("no_such_floor.stl"), "{}", e.reason);
}

/// `contact: {cohesion: sjkr, rolling: epsd, rolling_damping}` and the pair keys reach the DEM;
/// SJKR with no cohesion density anywhere, or rolling without rolling friction, is a warning.
#[test]
fn cohesion_and_rolling_options() {
    let text = scene(
        "{cohesion: sjkr, rolling: epsd, rolling_damping: 0.25}",
        ", rolling_friction: 0.1, cohesion_energy_density: 1.0e5",
        &floor_wall(""),
        LIST,
        0.01,
    );
    let s = parse(&text).1.unwrap();
    assert_eq!(s.contact.cohesion, CohesionChoice::Sjkr);
    assert_eq!(
        s.contact.rolling,
        RollingChoice::ElasticPlastic {
            damping_ratio: 0.25
        }
    );
    let p = s.materials.pair(MaterialId(0), MaterialId(0)).unwrap();
    assert_eq!(
        (p.rolling_friction, p.cohesion_energy_density),
        (0.1, 1.0e5)
    );
    // step: auto resolves the cohesive neck (docs/stability.md §7): no warning
    let cohesion = s
        .time_step
        .bounds
        .bounds
        .iter()
        .find(|b| b.name == "cohesion");
    assert!(s.time_step.step <= cohesion.unwrap().value_s);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);

    let text = scene(
        "{cohesion: sjkr, rolling: cdt}",
        "",
        &floor_wall(""),
        LIST,
        0.01,
    );
    let s = parse(&text).1.unwrap();
    assert_eq!(s.contact.rolling, RollingChoice::ConstantTorque);
    assert!(s
        .warnings
        .iter()
        .any(|w| w.contains("cohesion_energy_density 0")));
    assert!(s.warnings.iter().any(|w| w.contains("rolling_friction 0")));
}

/// A mesh wall's motion and surface velocity are loaded (axis normalised).
#[test]
fn mesh_motion_and_surface_velocity() {
    let walls = floor_wall(
        ", rigid: true, motion: {rotation: {point: [0, 0, 0], axis: [0, 0, 2], angular_velocity: 3}}, surface_velocity: [1, 0, 0]",
    );
    let s = parse(&scene("{}", "", &walls, LIST, 0.01)).1.unwrap();
    let m = &s.walls.meshes[0];
    assert_eq!(m.mesh.triangle_count(), 2);
    assert!(m.material.rigid);
    assert_eq!(
        m.motion,
        MeshMotion::Rotation {
            point: Vector3::zeros(),
            axis: Vector3::z(),
            angular_velocity: 3.0
        }
    );
    assert_eq!(m.mesh.surface_velocity(), Vector3::new(1.0, 0.0, 0.0));
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A few spheres dropped on the STL floor: the run writes wall frames with a `pressure` cell
/// field and `pressure_bottom.csv`, and the time integral of the CSV's mean normal force
/// (each row's mean × its window) equals the wall's normal impulse in summary.json (1e-9).
#[test]
fn mesh_pressure_output_integrates_to_the_impulse() {
    let particles = "  - lattice: {material: glass, radius: 0.005, origin: [-0.05, -0.05, 0.02], spacing: 0.03, counts: [4, 4, 2], jitter: 0.001, seed: 3}";
    let (dir, s) = parse(&scene("{}", "", &floor_wall(""), particles, 0.08));
    let s = s.unwrap();
    let out = dir.join("out");
    run(&s, &out, &RunOptions { threads: Some(1) }, |_| {}).unwrap();
    let vtu = std::fs::read_to_string(out.join("wall_bottom_000003.vtu")).unwrap();
    assert!(vtu.contains("Name=\"pressure\""), "no pressure cell field");
    assert!(std::fs::read_to_string(out.join("wall_bottom.pvd"))
        .unwrap()
        .contains("wall_bottom_000003.vtu"));
    let csv = std::fs::read_to_string(out.join("pressure_bottom.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), "time,mean_normal_force,p0,p1");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() >= 17, "{} rows", rows.len());
    let integral: f64 = rows.windows(2).map(|w| w[1][1] * (w[1][0] - w[0][0])).sum();
    let summary = read_json(&out.join("summary.json"));
    let j = summary["mesh_walls"][0]["normal_impulse"].as_f64().unwrap();
    println!("∫ F dt = {integral:.12e} N s, normal impulse = {j:.12e} N s");
    assert!(j > 0.0);
    assert!((integral - j).abs() <= 1e-9 * j, "{integral} vs {j}");
    // walls.csv carries the mesh wall's totals too.
    let walls = std::fs::read_to_string(out.join("walls.csv")).unwrap();
    assert!(walls.lines().next().unwrap().contains("bottom_jn"));
}

/// A stream of 1000 particles per second for 0.02 s inserts 20, with no shortfall, and
/// summary.json says so.
#[test]
fn stream_inserts_the_expected_count() {
    let particles = "  - stream: {face: {rectangle: {center: [0, 0, 0.1], u: [0.05, 0, 0], v: [0, 0.05, 0], normal: [0, 0, 1]}},
              extrusion: 0.02, rate: {particles_per_second: 1000}, velocity: [0, 0, -1],
              distribution: {uniform: {min: 0.002, max: 0.003, material: glass}}, seed: 4, end: 0.02}";
    let (dir, s) = parse(&scene("{}", "", &floor_wall(""), particles, 0.03));
    let s = s.unwrap();
    assert!(s.particles.is_empty());
    assert_eq!(s.config.max_radius, Some(0.003));
    let out = dir.join("out");
    let summary = run(&s, &out, &RunOptions { threads: Some(1) }, |_| {}).unwrap();
    assert_eq!(summary.particle_count, 20);
    let json = read_json(&out.join("summary.json"));
    let source = &json["sources"][0];
    assert_eq!(source["source"], "particles[0].stream");
    assert_eq!(source["inserted"], 20);
    assert_eq!(source["shortfall"], 0);
}

/// The time-step check sees the stream's radii and speed: a fast stream of small spheres
/// lowers T_R and raises v_max above the free fall alone.
#[test]
fn time_step_includes_streamed_particles() {
    let particles = "  - list: [{position: [0, 0, 0.01], radius: 0.005, material: glass}]
  - stream: {face: {disk: {center: [0, 0, 0.1], normal: [0, 0, 1], radius: 0.03}}, extrusion: 0.01,
             rate: {kilograms_per_second: 0.01}, velocity: [0, 0, -10],
             distribution: {radius: 0.001, material: glass}}";
    let s = parse(&scene("{}", "", &floor_wall(""), particles, 0.01))
        .1
        .unwrap();
    let glass = Material::new(1e7, 0.3, 2500.0).unwrap();
    assert!((s.time_step.rayleigh_time - rayleigh_time(0.001, &glass)).abs() < 1e-15);
    // the 10 m/s stream against a sphere at rest, plus the fall over the ≈ 0.11 m extent:
    // √(10² + 2|g|H) = 10.11 m/s (docs/stability.md §7), above the free fall alone (1.5 m/s)
    let v = s.time_step.max_speed;
    assert!(v > 10.0 && v < 10.2, "{v}");
}

/// A pack fills its box to the requested count, clear of the walls.
#[test]
fn pack_reaches_its_count() {
    let particles = "  - pack: {region: {box: {min: [-0.05, -0.05, 0.001], max: [0.05, 0.05, 0.05]}}, count: 150,
           distribution: {discrete: {classes: [{radius: 0.003, material: glass, fraction: 0.5},
                                               {radius: 0.005, material: glass, fraction: 0.5}], by: mass}},
           seed: 9}";
    let s = parse(&scene("{}", "", &floor_wall(""), particles, 0.01))
        .1
        .unwrap();
    assert_eq!(s.particles.len(), 150);
    assert_eq!(s.packs[0].inserted, 150);
    assert_eq!(s.packs[0].requested, 150);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    for (x, r) in s.particles.position.iter().zip(&s.particles.radius) {
        assert!(x.z >= *r, "a sphere touches the floor");
    }
}
