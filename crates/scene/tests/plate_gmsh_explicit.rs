//! The clamped plate of physics.md §11 from a Gmsh file and with explicit time stepping:
//! - `examples/plate_gmsh.yaml` (unstructured TET10 from meshes/plate.geo): the physical
//!   groups `sides` and `top` are node sets, the reactions sum to q a² (relative 1e-9) and the
//!   centre deflection is within 5 % of 5.046e-5 m (one to two elements through the thickness)
//!   (measured −2.06 % on 19 326 DOFs);
//! - an explicit run (TET10 4 × 4 × 1, `step: auto`, 1.2 ms, over half a period of f_1) steps
//!   at 0.9 × the critical step, writes `plate.csv` and velocity frames, and its peak
//!   load-weighted deflection is 2× static within 3 % (physics.md §11, the criterion of
//!   crates/fem/tests/suddenly_applied_pressure.rs; measured 1.988).
use std::path::Path;
use tephra_scene::prelude::*;

fn plate(file: &Path, text: &str) -> Box<PlateScene> {
    match SceneFile::parse(text, file).unwrap() {
        SceneFile::Plate(p) => p,
        SceneFile::Particles(_) | SceneFile::Coupled(_) => panic!("a plate scene"),
    }
}

#[test]
fn gmsh_plate_static_and_explicit_box_plate() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let file = examples.join("plate_gmsh.yaml");
    let scene = plate(&file, &std::fs::read_to_string(&file).unwrap());
    let sets = scene.model.mesh().node_sets();
    for name in ["sides", "top", "x_min", "z_max"] {
        assert!(sets.contains_key(name), "{name} missing");
    }
    let out = std::env::temp_dir().join(format!("tephra-plate-gmsh-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let options = RunOptions::default();
    let s = run_plate(&scene, &out.join("gmsh"), &options, |_| {}).unwrap();
    let w = -s.probes[0].displacement[2];
    println!(
        "gmsh TET10 {} DOFs: centre deflection {w:.5e} m ({:+.2} %)",
        s.dofs,
        100.0 * (w / 5.046e-5 - 1.0)
    );
    assert!((s.reaction_total.unwrap()[2] / 1600.0 - 1.0).abs() < 1e-9);
    assert!((w / 5.046e-5 - 1.0).abs() < 0.05, "{w}");

    let text = std::fs::read_to_string(examples.join("plate_static.yaml"))
        .unwrap()
        .replace("divisions: [16, 16, 2]", "divisions: [4, 4, 1]");
    let fixed = plate(&file, &text);
    let explicit = plate(
        &file,
        &text.replace(
            "analysis: {static: {}}",
            "analysis: {explicit: {step: auto, duration: 1.2e-3}}",
        ),
    );
    let st = run_plate(&fixed, &out.join("static"), &options, |_| {}).unwrap();
    let ex = run_plate(&explicit, &out.join("explicit"), &options, |_| {}).unwrap();
    let critical = ex.critical_time_step.unwrap();
    assert!((ex.time_step.unwrap() / (0.9 * critical) - 1.0).abs() < 1e-12);
    let peak = ex.load_weighted_deflection.unwrap().peak.unwrap();
    let ratio = peak / st.load_weighted_deflection.unwrap().last;
    println!(
        "explicit: {} steps of {:.3e} s, peak / static {ratio:.3}",
        ex.steps,
        ex.time_step.unwrap()
    );
    assert!((ratio / 2.0 - 1.0).abs() < 0.03, "peak / static = {ratio}");
    assert!(out.join("explicit/plate.csv").exists());
    let last = std::fs::read_to_string(out.join("explicit/plate_000001.vtu")).unwrap();
    assert!(last.contains("Name=\"velocity\""));
    std::fs::remove_dir_all(&out).unwrap();
}
