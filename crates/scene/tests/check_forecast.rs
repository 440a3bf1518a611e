//! What `tephra check` forecasts (issue 25, item 5): a stream's expected particles are the
//! ones the run inserts, an insertion region that crosses a wall or cannot hold its stream's
//! rate is warned about (and the warned stream does fall short), and a step above the
//! customary 0.2 T_R or too coarse for a cohesive scene's ledger is warned about.
use std::sync::atomic::{AtomicUsize, Ordering};
use tephra_scene::forecast::ExpectedParticles;
use tephra_scene::prelude::*;

/// A scratch folder of its own.
fn scratch() -> std::path::PathBuf {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let n = COUNT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("tephra-forecast-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A glass scene (R = 1 mm spheres, E = 1e7 Pa) in an open box on the floor z = 0, with
/// `time`, `contact`, `particles` and `gravity` given.
fn scene(time: &str, contact: &str, particles: &str, gravity: &str) -> Scene {
    let text = format!(
        "\
time: {time}
gravity: {gravity}
contact: {contact}
materials:
  glass: {{youngs_modulus: 1.0e7, poisson_ratio: 0.3, density: 2500}}
pairs:
  - {{materials: [glass, glass], restitution: 0.5, friction: 0.5, cohesion_energy_density: 200}}
walls:
  - {{name: floor, plane: {{point: [0, 0, 0], normal: [0, 0, 1]}}, material: glass}}
particles:
{particles}
output: {{every: 0.005, vtk: false}}
threads: 1
"
    );
    let path = scratch().join("scene.yaml");
    std::fs::write(&path, &text).unwrap();
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// A stream of 1 mm spheres through the 20 mm × 20 mm face at z = `z` extruded `depth`
/// downward, at `rate` particles/s and `velocity` m/s downward, for the first 10 ms.
fn stream(z: f64, depth: f64, rate: &str, velocity: f64) -> String {
    format!(
        "\
  - stream:
      face: {{rectangle: {{center: [0, 0, {z}], u: [0.01, 0, 0], v: [0, 0.01, 0], normal: [0, 0, -1]}}}}
      extrusion: {depth}
      rate: {rate}
      velocity: [0, 0, -{velocity}]
      distribution: {{radius: 0.001, material: glass}}
      seed: 3
      start: 0.0
      end: 0.01"
    )
}

const NO_FRICTION: &str = "{normal: hertz, tangential: none}";

fn warned(scene: &Scene, text: &str) -> Vec<String> {
    scene
        .warnings
        .iter()
        .filter(|w| w.contains(text))
        .cloned()
        .collect()
}

#[test]
fn a_streams_expected_particles_are_the_ones_it_inserts() {
    // 4000 particles/s for 10 ms: 40 particles; 0.5 g/s of 1 mm glass spheres (10.47 mg
    // each) for 10 ms: 5 mg, 0.48 of a sphere by mass, so none; 5 g/s: 4.8 → 4
    for (rate, want) in [
        ("{particles_per_second: 4000}", 40),
        ("{kilograms_per_second: 0.0005}", 0),
        ("{kilograms_per_second: 0.005}", 4),
    ] {
        let s = scene(
            "{step: auto, duration: 0.012}",
            NO_FRICTION,
            &stream(0.05, 0.01, rate, 1.0),
            "[0, 0, -9.81]",
        );
        let expected = ExpectedParticles::of(&s);
        assert_eq!(expected.streams, [want], "{rate}");
        assert_eq!(expected.total(), want);
        assert!(warned(&s, "shortfall").is_empty(), "{:?}", s.warnings);
        let summary = tephra_scene::run(&s, &scratch(), &RunOptions::default(), |_| {}).unwrap();
        assert_eq!(summary.particle_count, want, "{rate}");
    }
}

/// A 20 × 20 × 4 mm stream region without gravity, at `rate` particles/s and `velocity`
/// m/s out of it, for 10 ms; and its expected-shortfall warnings.
fn small_region(rate: u32, velocity: f64) -> (Scene, Vec<String>) {
    let s = scene(
        "{step: auto, duration: 0.01}",
        NO_FRICTION,
        &stream(
            0.05,
            0.004,
            &format!("{{particles_per_second: {rate}}}"),
            velocity,
        ),
        "[0, 0, 0]",
    );
    let w = warned(&s, "expected shortfall");
    (s, w)
}

#[test]
fn a_stream_its_region_cannot_hold_is_warned_and_falls_short() {
    // 10 000 particles/s at rest: the 100 due in 10 ms stay, 100 × 4.19 mm³ = 0.26 of 1.6 cm³,
    // below the limit 0.3; 20 000/s asks for 0.52
    let (_, w) = small_region(10_000, 0.0);
    assert!(w.is_empty(), "{w:?}");
    let (crowded, w) = small_region(20_000, 0.0);
    assert_eq!(w.len(), 1, "{:?}", crowded.warnings);
    assert!(w[0].contains("solid fraction of 0.52"), "{}", w[0]);
    let summary = tephra_scene::run(&crowded, &scratch(), &RunOptions::default(), |_| {}).unwrap();
    assert!(
        summary.sources[0].shortfall > 0,
        "the warned stream inserted all {}",
        summary.sources[0].inserted
    );
    // the same rate moving out at 1 m/s stays 2 ms on average: 40 particles at a time, 0.10
    let (_, w) = small_region(20_000, 1.0);
    assert!(w.is_empty(), "{w:?}");
}

#[test]
fn a_region_crossing_a_plane_wall_is_warned_with_its_share_behind_it() {
    let pack = |min_z: f64| {
        format!(
            "  - pack:\n      region: {{box: {{min: [0, 0, {min_z}], max: [0.02, 0.02, 0.01]}}}}\n      count: 20\n      distribution: {{radius: 0.001, material: glass}}"
        )
    };
    // from z = −0.01 to 0.01: half of the box lies below the floor
    let s = scene(
        "{step: auto, duration: 0.001}",
        NO_FRICTION,
        &pack(-0.01),
        "[0, 0, 0]",
    );
    let w = warned(&s, "crosses wall `floor`");
    assert_eq!(w.len(), 1, "{:?}", s.warnings);
    assert!(w[0].contains("50 % of it"), "{}", w[0]);
    // resting on the floor: no crossing
    let s = scene(
        "{step: auto, duration: 0.001}",
        NO_FRICTION,
        &pack(0.0),
        "[0, 0, 0]",
    );
    assert!(warned(&s, "crosses").is_empty(), "{:?}", s.warnings);
}

#[test]
fn a_mesh_wall_through_a_region_is_warned_but_one_along_its_boundary_is_not() {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mesh = repo.join("meshes/drum.stl").canonicalize().unwrap();
    let text = std::fs::read_to_string(repo.join("examples/drum.yaml"))
        .unwrap()
        .replace("../meshes/drum.stl", mesh.to_str().unwrap());
    // the drum's pack box spans the drum's depth, y = ±0.025, up to its end caps
    let load = |text: &str| {
        let path = scratch().join("drum.yaml");
        std::fs::write(&path, text).unwrap();
        Scene::load(&path).unwrap()
    };
    let s = load(&text);
    assert!(warned(&s, "passes through").is_empty(), "{:?}", s.warnings);
    // a box 10 mm deeper than the drum on each side crosses both caps
    let deeper = text.replace("[-0.065, -0.025, -0.07]", "[-0.065, -0.035, -0.07]");
    assert_ne!(deeper, text);
    let s = load(&deeper);
    assert_eq!(
        warned(&s, "mesh wall `drum` passes through").len(),
        1,
        "{:?}",
        s.warnings
    );
}

/// Two spheres at rest without gravity or friction: only the Rayleigh bound applies.
const AT_REST: &str = "  - list: [{position: [0, 0, 0.01], radius: 0.001, material: glass}, {position: [0.01, 0, 0.01], radius: 0.001, material: glass}]";

/// The two spheres at rest with `contact` at `step: auto` with `factor`, asserting that the
/// Rayleigh bound controls (Δt = factor × T_R).
fn at_rest(contact: &str, factor: f64) -> Scene {
    let s = scene(
        &format!("{{step: auto, step_factor: {factor}, duration: 0.001}}"),
        contact,
        AT_REST,
        "[0, 0, 0]",
    );
    let fraction = s.time_step.step / s.time_step.rayleigh_time;
    assert!(
        (fraction - factor).abs() < 1e-12,
        "Rayleigh controls: {fraction}"
    );
    s
}

#[test]
fn an_auto_step_above_the_customary_fifth_of_the_rayleigh_time_is_warned() {
    for (factor, warns) in [(0.15, false), (0.2, false), (0.25, true)] {
        let s = at_rest(NO_FRICTION, factor);
        assert_eq!(
            !warned(&s, "above the customary 0.2 T_R").is_empty(),
            warns,
            "{factor}: {:?}",
            s.warnings
        );
    }
}

#[test]
fn a_cohesive_step_too_coarse_for_the_ledger_is_warned() {
    // docs/benchmarks.md: a cohesive bed closes to 0.32 % at 0.15 T_R, growing as Δt²: 1 %
    // at 0.15 √(1/0.32) = 0.265 T_R
    let cohesive = "{normal: hertz, tangential: none, cohesion: sjkr}";
    for (factor, warns) in [(0.25, false), (0.28, true)] {
        let s = at_rest(cohesive, factor);
        let w = warned(&s, "too coarse for the energy ledger");
        assert_eq!(!w.is_empty(), warns, "{factor}: {:?}", s.warnings);
    }
    // without cohesion the same step is not warned about the ledger
    let s = at_rest(NO_FRICTION, 0.28);
    assert!(warned(&s, "energy ledger").is_empty(), "{:?}", s.warnings);
}
