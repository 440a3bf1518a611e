//! The contacts' normal dashpot on a deformable plate (docs/coupling.md, "The dashpot in the
//! plate's step"): the plate integrates its own side of the dashpot, so that it only removes
//! energy, whatever the schedule and however light the surface nodes.
//!
//! 1. A sand sphere (r = 20 mm, 0.0905 kg) set down touching the centre of the undamped,
//!    clamped 0.2 m aluminium plate (TET4 8 × 8 × 2) at the study's step Δt = 1e-5 s, for
//!    0.1 s. The only energy the system can release is gravity's work over the sphere's
//!    settling: m g (δ_H + w), δ_H the Hertz overlap under its weight and w the plate's
//!    static deflection under it, and the plate can hold at most twice that (a load applied
//!    suddenly to an undamped structure overshoots its static deflection by a factor of two).
//!    With the dashpot's plate side acting through the booked impulse instead (the wall's
//!    velocity of the last step held over the next, the scheme before 2026-12-25 without its
//!    limit), `explicit` ends this scene with 8.2e-3 J in the plate.
//! 2. The same sphere at 9.7 m/s onto the TET10 8 × 8 × 2 plate at Δt = 1e-6 s (t_c/80):
//!    the coupled balance closes (129 × the input energy with the plate side through the
//!    booked impulse), and no interface warning is issued.
mod common;

use std::path::Path;
use tephra_scene::prelude::*;

/// Sand on aluminium (physics.md §12): Y* of the pair [Pa], and the sphere's mass [kg].
fn sand_on_aluminium() -> (f64, f64) {
    let y = 1.0 / ((1.0 - 0.15f64.powi(2)) / 66.3e9 + (1.0 - 0.334f64.powi(2)) / 69.0e9);
    (
        y,
        4.0 / 3.0 * std::f64::consts::PI * 0.02f64.powi(3) * 2700.0,
    )
}

/// The sphere on the plate: at `(z, speed)` [m, m/s] downward, with `schedule`, meshed with
/// `element`, at step `dt` [s] for `duration` [s], restitution `e` against the plate.
fn scene(
    (z, speed): (f64, f64),
    schedule: &str,
    element: &str,
    (dt, duration): (f64, f64),
    e: f64,
) -> String {
    format!(
        "
time: {{step: {dt:e}, duration: {duration:e}}}
gravity: [0, 0, -9.81]
{materials}
particles:
  - list: [{{position: [0.1, 0.1, {z}], velocity: [0, 0, {v}], radius: 0.02, material: sand}}]
{plate}
coupling: {schedule}
output: {{every: {duration:e}, vtk: false}}
",
        v = -speed,
        materials = common::sand_and_aluminium((0.2, 0.7), (e, 0.6)),
        plate = common::clamped_plate([8, 8, 2], element),
    )
}

/// The scene's `coupling:` warning, if any, and the run's summary.
fn check_and_run(text: &str, name: &str) -> (Option<String>, Summary) {
    let file = Path::new("coupled_dashpot.yaml");
    let SceneFile::Coupled(scene) = SceneFile::parse(text, file).unwrap() else {
        panic!("a coupled scene");
    };
    let warning = scene
        .scene
        .warnings
        .iter()
        .find(|w| w.starts_with("coupling:"))
        .cloned();
    let dir = std::env::temp_dir().join(format!(
        "tephra_coupled_dashpot_{name}_{}",
        std::process::id()
    ));
    let s = run_coupled(*scene, &dir, &RunOptions { threads: Some(1) }, |_| {}).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    (warning, s)
}

#[test]
fn a_sphere_at_rest_does_not_pump_the_plate_under_any_schedule() {
    let (y, m) = sand_on_aluminium();
    let weight = m * 9.81;
    // Hertz under the weight: F = (4/3) Y* √R δ^{3/2}
    let delta = (3.0 * weight / (4.0 * y * 0.02f64.sqrt())).powf(2.0 / 3.0);
    // the clamped square plate's centre deflection under a point load, w = 0.0056 F a²/D
    // (Timoshenko & Woinowsky-Krieger, Table 29), D = E h³/(12(1 − ν²))
    let d = 69.0e9 * 0.01f64.powi(3) / (12.0 * (1.0 - 0.334f64.powi(2)));
    let w = 0.0056 * weight * 0.2f64.powi(2) / d;
    let bound = 2.0 * weight * (delta + w);
    for schedule in [
        "explicit",
        "{implicit: {every: 1}}",
        "{implicit: {every: 10}}",
        "{modal: {modes: 10, every: 1}}",
    ] {
        let text = scene((0.03, 0.0), schedule, "tet4", (1.0e-5, 0.1), 0.1);
        let (_, s) = check_and_run(&text, "rest");
        let plate = s.plate.unwrap();
        let energy = plate.kinetic_energy + plate.strain_energy;
        eprintln!(
            "{schedule}: plate energy {energy:.3e} J (bound {bound:.3e}), balance {:.3e}",
            plate.energy_balance_error
        );
        // measured 2e-9 J for every schedule against the bound of 5.1e-7 J
        assert!(energy < bound, "{schedule}: plate energy {energy:e} J");
        // measured 2e-8 to 1.6e-7 of the initial energy (the sphere's potential)
        assert!(
            plate.energy_balance_error < 1e-6,
            "{schedule}: balance error {}",
            plate.energy_balance_error
        );
    }
}

#[test]
fn an_impact_on_the_plate_balances_without_a_warning() {
    for (e, measured, tolerance) in [(0.1, 8.5e-3, 1.5e-2), (0.99, 1.8e-3, 3.5e-3)] {
        let text = scene((0.0303, 9.7), "explicit", "tet10", (1.0e-6, 1.0e-3), e);
        let (warning, s) = check_and_run(&text, &format!("impact_{e}"));
        assert!(warning.is_none(), "{warning:?}");
        let error = s.plate.unwrap().energy_balance_error;
        eprintln!("e = {e}: coupled balance error {error:.4e} (measured {measured:e})");
        // the tolerance is about twice the measured error: the DEM's own ledger at t_c/80
        // and the one-step lag of the wall behind the plate
        assert!(error < tolerance, "e = {e}: balance error {error}");
    }
}
