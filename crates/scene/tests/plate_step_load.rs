//! A suddenly applied pressure on the clamped plate of physics.md §11 ("a suddenly applied
//! constant pressure gives a peak deflection of about 2× the static one (undamped)"), through
//! the plate run loop with undamped Newmark: the peak load-weighted deflection fᵀu / |Σf| is
//! 2× its static value within 3 % — the criterion of crates/fem/tests/suddenly_applied_pressure.rs,
//! where every mode contributes positively (the centre deflection alone peaks 4 % above 2×
//! because of the higher modes). `examples/plate_step_load.yaml` (TET10 16 × 16 × 2, 360 steps
//! of 10 µs, about 10 s) against `examples/plate_static.yaml`: measured 1.996 at t = 2.67 ms;
//! `plate.csv` holds the probe history on the output schedule.
use std::path::Path;
use tephra_scene::prelude::*;

fn plate(text: &str, name: &str) -> Box<PlateScene> {
    match SceneFile::parse(text, Path::new(name)).unwrap() {
        SceneFile::Plate(p) => p,
        SceneFile::Particles(_) | SceneFile::Coupled(_) => panic!("a plate scene"),
    }
}

#[test]
fn sudden_pressure_peaks_at_twice_the_static_deflection() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let dynamic = std::fs::read_to_string(root.join("plate_step_load.yaml")).unwrap();
    let fixed = std::fs::read_to_string(root.join("plate_static.yaml")).unwrap();
    let out = std::env::temp_dir().join(format!("tephra-plate-step-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let options = RunOptions::default();
    let s = run_plate(
        &plate(&fixed, "static.yaml"),
        &out.join("static"),
        &options,
        |_| {},
    )
    .unwrap();
    let d = run_plate(
        &plate(&dynamic, "step.yaml"),
        &out.join("step"),
        &options,
        |_| {},
    )
    .unwrap();
    let w_static = s.load_weighted_deflection.unwrap().last;
    let peak = d.load_weighted_deflection.unwrap();
    let ratio = peak.peak.unwrap() / w_static;
    println!(
        "load-weighted deflection: static {w_static:.5e} m, peak {:.5e} m at t = {:.4e} s, ratio {ratio:.4}",
        peak.peak.unwrap(),
        peak.peak_time.unwrap()
    );
    assert!((ratio / 2.0 - 1.0).abs() < 0.03, "peak / static = {ratio}");
    assert_eq!(d.steps, 360);
    let csv = std::fs::read_to_string(out.join("step/plate.csv")).unwrap();
    assert!(csv.starts_with("time,centre_ux,centre_uy,centre_uz"));
    assert_eq!(
        csv.lines().count(),
        1 + 37,
        "header, t = 0 and 36 output rows"
    );
    std::fs::remove_dir_all(&out).unwrap();
}
