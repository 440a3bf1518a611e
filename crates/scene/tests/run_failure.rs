//! A run whose DEM step fails (issue 2, item 7): the frames and CSVs up to the last good
//! state stay on disk, `summary.json` says `"status": "failed"` with the message, and `run`
//! returns the error. Here two spheres close at 2000 m/s, faster than the skin allows.
use tephra_scene::prelude::*;

const SCENE: &str = "\
time: {step: 4.5e-6, duration: 1.0e-4}
gravity: [0, 0, 0]
materials:
  glass: {youngs_modulus: 48.0e9, poisson_ratio: 0.2, density: 2800}
pairs:
  - {materials: [glass, glass], restitution: 1.0, friction: 0.0}
particles:
  - list:
      - {position: [-0.01005, 0, 0], velocity: [1000, 0, 0], radius: 0.01, material: glass}
      - {position: [0.01005, 0, 0], velocity: [-1000, 0, 0], radius: 0.01, material: glass}
output: {every: 1.0e-5}
";

#[test]
fn failed_step_writes_a_failed_summary_and_returns_the_error() {
    let scene = Scene::parse(SCENE, "blow.yaml".as_ref()).unwrap();
    assert!(
        scene.warnings.iter().any(|w| w.contains("Rayleigh bound")),
        "Δt above 0.15 T_R warns: {:?}",
        scene.warnings
    );
    let out = std::env::temp_dir().join(format!("tephra-scene-failure-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let err = run(&scene, &out, &RunOptions { threads: Some(1) }, |_| {}).unwrap_err();
    assert!(matches!(err, RunError::Dem(_)), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "failed");
    assert!(
        json["error"].as_str().unwrap().contains("unstable"),
        "{json}"
    );
    assert!(out.join("particles_000000.vtp").is_file());
    assert!(out.join("energy.csv").is_file() && out.join("walls.csv").is_file());
    std::fs::remove_dir_all(&out).unwrap();
}
