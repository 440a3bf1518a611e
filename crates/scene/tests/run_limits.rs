//! Failure that loses nothing (issue 25 item 6): an overlap beyond `limits.max_overlap`, a
//! particle leaving `domain` (removed and counted, or an error with `fail_on_leaving`) and a
//! plate whose displacement exceeds its size each stop the run with the error naming the
//! contact, particle or node and its values; the frames written before stay intact and
//! `summary.json` says `"status": "failed"`. Tiny scenes, each a fraction of a second.
use std::path::{Path, PathBuf};
use tephra_couple::prelude::CoupleError;
use tephra_dem::prelude::*;
use tephra_scene::prelude::*;

/// A fresh output directory for `name`.
fn out_dir(name: &str) -> PathBuf {
    let out = std::env::temp_dir().join(format!("tephra-limits-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    out
}

/// `summary.json` of `out`.
fn summary_json(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// Every `.vtp` frame in `out` is a complete VTK file, and `energy.csv` has a row per frame.
fn frames_intact(out: &Path) -> usize {
    let mut frames = 0;
    for e in std::fs::read_dir(out).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "vtp") {
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(
                text.trim_end().ends_with("</VTKFile>"),
                "{path:?} cut short"
            );
            frames += 1;
        }
    }
    let energy = std::fs::read_to_string(out.join("energy.csv")).unwrap();
    assert_eq!(
        energy.lines().count(),
        frames + 1,
        "one energy row per frame"
    );
    frames
}

/// The number after `key` in `text`.
fn number_after(text: &str, key: &str) -> f64 {
    let rest = &text[text
        .find(key)
        .unwrap_or_else(|| panic!("no `{key}` in {text}"))
        + key.len()..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c)))
        .unwrap_or(rest.len());
    rest[..end].parse().unwrap()
}

/// Two spheres (R = 10 mm, ρ = 1000, E = 1 MPa, ν = 0.25) close head-on at 2 m/s; elastic
/// Hertz gives δ_max = (15 m* v²/(16 Y* √R*))^{2/5} = 2.12 mm, 0.212 R (physics.md §7),
/// beyond `limits.max_overlap: 0.1`.
const HEAD_ON: &str = "\
time: {step: auto, duration: 0.02}
gravity: [0, 0, 0]
materials:
  soft: {youngs_modulus: 1.0e6, poisson_ratio: 0.25, density: 1000}
pairs:
  - {materials: [soft, soft], restitution: 0.99, friction: 0.0}
particles:
  - list:
      - {position: [-0.0105, 0, 0], velocity: [1, 0, 0], radius: 0.01, material: soft}
      - {position: [0.0105, 0, 0], velocity: [-1, 0, 0], radius: 0.01, material: soft}
limits: {max_overlap: 0.1}
output: {every: 1.0e-3}
";

/// The run stops when the overlap plus the step's reach passes 0.1 R, naming both spheres,
/// the fraction, and the Hertz contact time of the impact: t_c = 2.87 (m*²/(R* Y*² v))^{1/5}
/// at v = 2 m/s, Y* = E/(2(1 − ν²)), R* = R/2, m* = m/2 (physics.md §6), within 2 % (the
/// impact speed is recovered from the overlap and the approach speed at the detection, less
/// the little the e = 0.99 damping took: t_c ∝ v^{-1/5}).
#[test]
fn an_overlap_beyond_the_limit_names_the_pair_and_its_contact_time() {
    let scene = Scene::parse(HEAD_ON, "head_on.yaml".as_ref()).unwrap();
    assert_eq!(scene.limits.max_overlap, 0.1);
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("limits.max_overlap = 0.1")),
        "check warns of the impact overlap: {:?}",
        scene.warnings
    );
    let out = out_dir("overlap");
    let err = run(&scene, &out, &RunOptions { threads: Some(1) }, |_| {}).unwrap_err();
    let RunError::Dem(DemError::Unstable { reason, .. }) = &err else {
        panic!("{err}");
    };
    assert!(
        reason.contains("particle 1") || reason.contains("particle 0"),
        "{reason}"
    );
    let fraction = number_after(reason, "that is ");
    let dt = scene.time_step.step;
    // the limit passed at this step: by less than what one step closes (2 m/s × Δt) over R
    assert!(
        fraction > 0.1 && fraction < 0.1 + 2.0 * 2.0 * dt / 0.01,
        "{fraction}: {reason}"
    );
    let (r, rho, e, nu) = (0.01_f64, 1000.0, 1.0e6, 0.25);
    let m = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * rho;
    let (y, r_eff, m_eff) = (e / (2.0 * (1.0 - nu * nu)), r / 2.0, m / 2.0);
    let t_c = 2.87 * (m_eff * m_eff / (r_eff * y * y * 2.0)).powf(0.2);
    let quoted = number_after(reason, "t_c = ");
    assert!((quoted - t_c).abs() < 0.02 * t_c, "t_c {quoted} vs {t_c}");
    let json = summary_json(&out);
    assert_eq!(json["status"], "failed");
    assert!(json["error"]
        .as_str()
        .unwrap()
        .contains("limits.max_overlap"));
    assert!(frames_intact(&out) >= 1);
    std::fs::remove_dir_all(&out).unwrap();
}

/// Two spheres (R = 10 mm, E = 10 MPa, ρ = 2500) without gravity: one at rest at the origin,
/// one at x = 0.05 m moving at +1 m/s, inside the box ±0.1 m; `extra` adds to the scene.
fn leaving(extra: &str) -> String {
    format!(
        "\
time: {{step: auto, duration: 0.1}}
gravity: [0, 0, 0]
materials:
  m: {{youngs_modulus: 1.0e7, poisson_ratio: 0.3, density: 2500}}
pairs:
  - {{materials: [m, m], restitution: 0.5, friction: 0.3}}
particles:
  - list:
      - {{position: [0, 0, 0], velocity: [0, 0, 0], radius: 0.01, material: m}}
      - {{position: [0.05, 0, 0], velocity: [1, 0, 0], radius: 0.01, material: m}}
domain: {{min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}}
output: {{every: 0.01}}
{extra}"
    )
}

/// The moving sphere crosses x = 0.1 m at t = 0.05 s and is removed there: counted in
/// `left_domain`, named in a warning at a position within one step's travel (1 m/s × Δt)
/// past the face, and its kinetic energy ½ m v² = 5.236e-3 J (m = (4/3)π R³ ρ) booked as
/// `left_energy`, so that the ledger still closes (no contact: to rounding).
#[test]
fn a_particle_leaving_the_domain_is_removed_and_counted() {
    let scene = Scene::parse(&leaving(""), "leaving.yaml".as_ref()).unwrap();
    let out = out_dir("removed");
    let summary = run(&scene, &out, &RunOptions { threads: Some(1) }, |_| {}).unwrap();
    assert_eq!(summary.left_domain, 1);
    assert_eq!(summary.particle_count, 1);
    let m = 4.0 / 3.0 * std::f64::consts::PI * 0.01_f64.powi(3) * 2500.0;
    assert!(
        (summary.left_energy - 0.5 * m).abs() < 1e-12,
        "{}",
        summary.left_energy
    );
    assert!(summary.energy_balance_relative_error.unwrap() < 1e-12);
    let warning = summary
        .warnings
        .iter()
        .find(|w| w.contains("left the domain"))
        .expect("a warning names the particle");
    assert!(warning.contains("particle 1 "), "{warning}");
    let x = number_after(warning, "at [");
    let dt = scene.time_step.step;
    assert!(x > 0.1 && x <= 0.1 + dt * 1.0 + 1e-12, "{x}: {warning}");
    assert_eq!(summary_json(&out)["left_domain"], 1);
    std::fs::remove_dir_all(&out).unwrap();
}

/// With `fail_on_leaving` the same crossing is the error: particle 1, its position within
/// a step past x = 0.1 m and its velocity (1, 0, 0) m/s, with the frames up to t = 0.04 s
/// intact and a failed summary.
#[test]
fn fail_on_leaving_stops_the_run_naming_the_particle() {
    let scene = Scene::parse(
        &leaving("limits: {fail_on_leaving: true}\n"),
        "leaving.yaml".as_ref(),
    )
    .unwrap();
    let out = out_dir("fail");
    let err = run(&scene, &out, &RunOptions { threads: Some(1) }, |_| {}).unwrap_err();
    let RunError::Dem(DemError::LeftDomain {
        particle,
        position,
        velocity,
        max,
        ..
    }) = err
    else {
        panic!("{err}");
    };
    assert_eq!(particle, 1);
    let dt = scene.time_step.step;
    assert!(
        position[0] > 0.1 && position[0] <= 0.1 + dt + 1e-12,
        "{position:?}"
    );
    assert_eq!(velocity, [1.0, 0.0, 0.0]);
    assert_eq!(max, [0.1, 0.1, 0.1]);
    let json = summary_json(&out);
    assert_eq!(json["status"], "failed");
    assert!(json["error"].as_str().unwrap().contains("left the domain"));
    // frames at t = 0, 0.01, …, 0.04 s
    assert_eq!(frames_intact(&out), 5);
    std::fs::remove_dir_all(&out).unwrap();
}

/// A 4 × 4 × 4 lattice of spheres overlapping by 0.1 R (friction 0.5, so that the pairs hold
/// tangential histories) flies apart inside a box that cuts through it: the spheres that
/// leave are removed while the others still touch, and the run is bitwise the same on 1, 2
/// and 3 threads (every output frame byte for byte).
#[test]
fn removal_is_bitwise_the_same_at_any_thread_count() {
    let text = "\
time: {step: auto, duration: 0.01}
gravity: [0, 0, -9.81]
materials:
  m: {youngs_modulus: 1.0e7, poisson_ratio: 0.3, density: 2500}
pairs:
  - {materials: [m, m], restitution: 0.5, friction: 0.5}
particles:
  - lattice: {material: m, radius: 0.01, origin: [0, 0, 0], spacing: 0.019, counts: [4, 4, 4]}
domain: {min: [-0.005, -0.005, -0.005], max: [0.062, 0.062, 0.062]}
output: {every: 0.002}
";
    let scene = Scene::parse(text, "lattice.yaml".as_ref()).unwrap();
    let frames = |threads: usize| {
        let out = out_dir(&format!("lattice{threads}"));
        let summary = run(
            &scene,
            &out,
            &RunOptions {
                threads: Some(threads),
            },
            |_| {},
        )
        .unwrap();
        let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "vtp" || x == "csv"))
            .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
            .map(|(name, bytes)| (name.rsplit('/').next().unwrap().to_string(), bytes))
            .collect();
        files.sort();
        std::fs::remove_dir_all(&out).unwrap();
        (summary.left_domain, files)
    };
    let (left, one) = frames(1);
    assert!(left > 0 && left < 64, "{left} left");
    for threads in [2, 3] {
        let (l, other) = frames(threads);
        assert_eq!(l, left, "{threads} threads");
        assert!(one == other, "{threads} threads: the outputs differ");
    }
}

/// A steel sphere pressed 10 µm into a plate of E = 1 kPa (a plate 10⁸ times too soft for
/// it) under quasi-static coupling: the contact force (4/3) Y* √R δ^{3/2} ≈ 244 N deflects
/// the plate by far more than its size (plate theory: w ≈ 0.0056 P a²/D ≈ 150 m), and the
/// run stops at the first interval naming the node, its displacement, the bound (the
/// loaded surface's largest extent, 0.1 m) and the plate's explicit critical step.
#[test]
fn a_diverging_plate_names_the_node_and_the_critical_step() {
    let text = "\
time: {step: auto, duration: 1.0e-4}
gravity: [0, 0, 0]
materials:
  steel: {youngs_modulus: 208.0e9, poisson_ratio: 0.3, density: 7850}
  aluminium: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
pairs:
  - {materials: [steel, steel], restitution: 0.9, friction: 0.3}
  - {materials: [steel, aluminium], restitution: 0.9, friction: 0.3}
particles:
  - list: [{position: [0.05, 0.05, 0.01999], velocity: [0, 0, 0], radius: 0.01, material: steel}]
plate:
  material: {youngs_modulus: 1.0e3, poisson_ratio: 0.3, density: 2700}
  mesh: {box: {size: [0.1, 0.1, 0.01], divisions: [2, 2, 1], element: tet4}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  loaded: z_max
  wall_material: aluminium
coupling: {quasi_static: {every: 1}}
output: {every: 5.0e-5}
";
    let SceneFile::Coupled(scene) = SceneFile::parse(text, "soft_plate.yaml".as_ref()).unwrap()
    else {
        panic!("a coupled scene");
    };
    let critical = tephra_fem::prelude::critical_time_step(&scene.plate.model);
    let loaded = scene.plate.loaded_nodes.clone();
    let out = out_dir("plate");
    let err = run_coupled(*scene, &out, &RunOptions { threads: Some(1) }, |_| {}).unwrap_err();
    let RunError::Couple(CoupleError::Diverged {
        step,
        node,
        displacement,
        bound,
        critical_step,
        ..
    }) = &err
    else {
        panic!("{err}");
    };
    assert_eq!(*step, 1, "the first interval");
    assert!(
        loaded.contains(node),
        "node {node} is on the loaded surface"
    );
    let u = displacement.iter().map(|c| c * c).sum::<f64>().sqrt();
    assert!(u > 0.1, "{displacement:?}");
    assert!((bound - 0.1).abs() < 1e-12, "{bound}");
    assert_eq!(*critical_step, critical);
    let json = summary_json(&out);
    assert_eq!(json["status"], "failed");
    assert!(json["error"]
        .as_str()
        .unwrap()
        .contains("the plate diverged"));
    std::fs::remove_dir_all(&out).unwrap();
}
