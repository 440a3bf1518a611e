//! The run loop on `examples/chung_ooi_test1.yaml` (physics.md §7, §7b test 1): it writes
//! `.vtp` frames, a `.pvd` listing them, `energy.csv`, `walls.csv` and a `summary.json` with
//! the required keys; with e = 1 each sphere rebounds at 10 m/s within 1 %.
use std::path::{Path, PathBuf};
use tephra_scene::prelude::*;

/// Runs `scene` on one thread into a fresh temporary folder named after `tag`; returns the
/// summary, the folder, the progress fractions and the final x velocities, sorted.
fn run_scene(scene: &Scene, tag: &str) -> (Summary, PathBuf, Vec<f64>, Vec<f64>) {
    let out = std::env::temp_dir().join(format!("tephra-scene-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut fractions = Vec::new();
    let mut rebound = Vec::new();
    let summary = run(scene, &out, &RunOptions { threads: Some(1) }, |p| {
        fractions.push(p.fraction);
        rebound = p
            .simulation
            .particles()
            .velocity
            .iter()
            .map(|v| v.x)
            .collect();
    })
    .unwrap();
    rebound.sort_by(f64::total_cmp);
    (summary, out, fractions, rebound)
}

/// Rebound of Chung & Ooi test 1: the spheres swap velocities, ±10 m/s within 1 %.
fn assert_rebound(sorted: &[f64]) {
    assert!(
        (sorted[0] + 10.0).abs() < 0.1 && (sorted[1] - 10.0).abs() < 0.1,
        "{sorted:?}"
    );
}

#[test]
fn chung_ooi_test1_through_the_run_loop() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/chung_ooi_test1.yaml");
    let scene = Scene::load(&file).unwrap();
    let (summary, out, fractions, rebound) = run_scene(&scene, "chung-ooi");
    assert_eq!(fractions.first(), Some(&0.0));
    assert_eq!(fractions.last(), Some(&1.0));
    assert_eq!(scene.particles.id.len(), 2);
    assert_rebound(&rebound);

    // Frames: t = 0, every 1e-5 s, and the final time.
    let frames: Vec<_> = (0..=10).map(|k| format!("particles_{k:06}.vtp")).collect();
    for f in &frames {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    for f in &frames {
        assert!(pvd.contains(f.as_str()), "{f} not in the .pvd");
    }
    let vtp = std::fs::read_to_string(out.join(&frames[0])).unwrap();
    for field in [
        "\"id\"",
        "\"radius\"",
        "\"velocity\"",
        "\"angular_velocity\"",
        "\"force\"",
        "\"material\"",
    ] {
        assert!(vtp.contains(field), "{field} missing from the frame");
    }
    let energy = std::fs::read_to_string(out.join("energy.csv")).unwrap();
    assert!(energy.starts_with("time,kinetic_translational,"));
    assert_eq!(energy.lines().count(), 1 + frames.len());

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "status",
        "steps",
        "simulated_time",
        "time_step",
        "rayleigh_time",
        "hertz_time",
        "wall_clock_seconds",
        "particle_count",
        "particle_steps_per_second",
        "neighbor_builds",
        "threads",
        "final_energy",
        "energy_balance_relative_error",
        "walls",
        "warnings",
    ] {
        assert!(json.get(key).is_some(), "summary.json lacks `{key}`");
    }
    assert_eq!(json["status"], "ok");
    assert_eq!(json["steps"], 1000);
    assert_eq!(json["particle_count"], 2);
    assert!(json["final_energy"]["total"].is_number());
    assert_eq!(summary.steps, 1000);
    // e = 1: energy conserved (physics.md §7) to well within 1e-4 at Δt = t_c/400.
    let balance = summary
        .energy_balance_relative_error
        .expect("the ledger is on by default");
    assert!(balance < 1e-4, "{balance}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// `contact: {energy_ledger: false}`: no `energy.csv`, the summary's energy balance is null
/// and its final energies are the kinetic and potential ones; the rebound is unchanged (the
/// ledger only books).
#[test]
fn without_the_energy_ledger_no_energy_series() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/chung_ooi_test1.yaml");
    let source = std::fs::read_to_string(&file).unwrap().replace(
        "contact: {normal: hertz, tangential: history}",
        "contact: {normal: hertz, tangential: history, energy_ledger: false}",
    );
    let scene = Scene::parse(&source, &file).unwrap();
    assert!(scene.contact.no_energy_ledger);
    let (summary, out, _, rebound) = run_scene(&scene, "no-ledger");
    assert_rebound(&rebound);
    assert!(!out.join("energy.csv").exists());
    assert!(out.join("walls.csv").is_file());
    assert_eq!(summary.energy_balance_relative_error, None);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(json["energy_balance_relative_error"].is_null());
    let mut keys: Vec<&str> = json["final_energy"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        ["kinetic_rotational", "kinetic_translational", "potential"]
    );
    std::fs::remove_dir_all(&out).unwrap();
}
