//! `examples/plate_static.yaml` through the plate run loop: the clamped square plate of
//! physics.md §11 (a = 0.4 m, h = 0.01 m, E = 69 GPa, ν = 0.334, q = 10 kPa, side faces
//! fixed) on TET10 16 × 16 × 2. The mid-plane centre deflection is within 4 % of the
//! converged 3-D solid value 5.046e-5 m (the FEM crate measured −3.37 % on this mesh,
//! crates/fem/benches/RESULTS.md); the reactions sum to q a² (relative 1e-9); the `.vtu`
//! frame and `plate.pvd` exist and the frame carries the displacement field.
use std::path::Path;
use tephra_scene::prelude::*;

#[test]
fn clamped_plate_static_through_the_run_loop() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/plate_static.yaml");
    let SceneFile::Plate(scene) = SceneFile::load(&file).unwrap() else {
        panic!("a plate scene");
    };
    let out = std::env::temp_dir().join(format!("tephra-plate-static-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let summary = run_plate(&scene, &out, &RunOptions::default(), |_| {}).unwrap();

    let centre = summary.probes.iter().find(|p| p.name == "centre").unwrap();
    let w = -centre.displacement[2];
    let error = w / 5.046e-5 - 1.0;
    println!("centre deflection {w:.5e} m, error {:+.2} %", 100.0 * error);
    assert!(error.abs() < 0.04, "centre deflection {w} m");

    let qa2 = 1.0e4 * 0.4 * 0.4;
    let total = summary.reaction_total.unwrap();
    assert!(
        (total[2] / qa2 - 1.0).abs() < 1e-9,
        "reaction total {total:?}"
    );
    assert!((-summary.applied_load[2] / qa2 - 1.0).abs() < 1e-9);
    assert_eq!(summary.reactions.len(), 4);

    let vtu = std::fs::read_to_string(out.join("plate_000000.vtu")).unwrap();
    assert!(
        vtu.contains("Name=\"displacement\""),
        "no displacement field"
    );
    assert!(vtu.contains("Name=\"von_mises\""));
    let pvd = std::fs::read_to_string(out.join("plate.pvd")).unwrap();
    assert!(pvd.contains("plate_000000.vtu"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "ok");
    assert_eq!(json["analysis"], "static");
    assert_eq!(json["element"], "tet10");
    assert_eq!(json["dofs"], 16335);
    for phase in ["assembly", "factorisation", "solve"] {
        assert!(json["wall_clock_seconds"][phase].as_f64().unwrap() > 0.0);
    }
    std::fs::remove_dir_all(&out).unwrap();
}
