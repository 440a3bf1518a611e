//! `examples/plate_modal.yaml` through the plate run loop: the clamped plate of
//! physics.md §11 on TET10 16 × 16 × 2 (14 415 free DOFs, about 2 s) has f_1 within 2 % of
//! 551 Hz (measured +1.88 %, 561.4 Hz); modes 2 and 3, the degenerate pair of the square, lie
//! within 1 % of each other (the structured tetrahedra break the x–y symmetry: measured
//! 0.48 %); one `.vtu` frame per mode is written.
use std::path::Path;
use tephra_scene::prelude::*;

#[test]
fn clamped_plate_frequencies_through_the_run_loop() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/plate_modal.yaml");
    let SceneFile::Plate(scene) = SceneFile::load(&file).unwrap() else {
        panic!("a plate scene");
    };
    let out = std::env::temp_dir().join(format!("tephra-plate-modal-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let summary = run_plate(&scene, &out, &RunOptions::default(), |_| {}).unwrap();
    let f = summary.frequencies.unwrap();
    println!(
        "frequencies {f:.2?} Hz, f1 error {:+.2} %",
        100.0 * (f[0] / 551.0 - 1.0)
    );
    assert_eq!(f.len(), 4);
    assert!((f[0] / 551.0 - 1.0).abs() < 0.02, "f1 = {} Hz", f[0]);
    assert!((f[2] / f[1] - 1.0).abs() < 0.01, "{f:?}");
    for k in 0..4 {
        assert!(out.join(format!("plate_{k:06}.vtu")).exists());
    }
    std::fs::remove_dir_all(&out).unwrap();
}
