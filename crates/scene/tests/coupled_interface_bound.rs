//! The coupled interface bound (docs/coupling.md, "The interface bound"), both sides: a
//! 9.7 m/s sand sphere (r = 20 mm, 0.0905 kg) onto a clamped aluminium plate of 25 mm × 5 mm
//! TET10 elements at Δt = 1e-6 s (t_c/80, the impact resolved). The contact's normal dashpot
//! γ_n acts on the surface nodes through the booked impulse and is stable for
//! Δt < 2M/γ_n, M the mass its force moves (M + KΔt²/4); the DEM limits it there to
//! γ_n/(1 + γ_n Δt/M). At e = 0.1, γ_n = 4.33e3 kg/s and the step is past the bound: `check`
//! warns with the fraction kept, and the run stays stable (without the limit the same run
//! ended with 129 × its input energy in the plate). At e = 0.99, γ_n = 23 kg/s, within it:
//! no warning, and the balance closes.
mod common;

use std::path::Path;
use tephra_scene::prelude::*;

/// The impact scene at restitution `e` against the plate.
fn scene(e: f64) -> String {
    format!(
        "
time: {{step: 1.0e-6, duration: 1.0e-3}}
gravity: [0, 0, -9.81]
{materials}
particles:
  - list: [{{position: [0.1, 0.1, 0.0303], velocity: [0, 0, -9.7], radius: 0.02, material: sand}}]
{plate}
coupling: explicit
output: {{every: 1.0e-3, vtk: false}}
",
        materials = common::sand_and_aluminium((0.2, 0.7), (e, 0.6)),
        plate = common::clamped_plate([8, 8, 2], "tet10"),
    )
}

/// The scene's interface warning, if any, and the run's coupled balance error.
fn check_and_run(e: f64) -> (Option<String>, f64) {
    let file = Path::new("coupled_interface_bound.yaml");
    let SceneFile::Coupled(scene) = SceneFile::parse(&scene(e), file).unwrap() else {
        panic!("a coupled scene");
    };
    let warning = scene
        .scene
        .warnings
        .iter()
        .find(|w| w.starts_with("coupling:"))
        .cloned();
    let dir = std::env::temp_dir().join(format!(
        "tephra_coupled_interface_bound_{e}_{}",
        std::process::id()
    ));
    let s = run_coupled(*scene, &dir, &RunOptions { threads: Some(1) }, |_| {}).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let error = s.plate.unwrap().energy_balance_error;
    eprintln!("e = {e}: coupled balance error {error:.4e}");
    (warning, error)
}

/// The number after `key` in `text`.
fn number_after(text: &str, key: &str) -> f64 {
    let rest = &text[text.find(key).unwrap_or_else(|| panic!("{key} in {text}")) + key.len()..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn damping_beyond_the_interface_bound_is_warned_and_limited() {
    let (warning, error) = check_and_run(0.1);
    let w = warning.expect("a warning at e = 0.1");
    // γ_n = 2√(5/6) β √(S_n m) at the Hertz impact (physics.md §1, §7), by hand:
    // Y* = 1/((1 − 0.15²)/66.3e9 + (1 − 0.334²)/69e9), v the fall from 0.0103 m onto 9.7 m/s
    let y = 1.0 / ((1.0 - 0.15f64.powi(2)) / 66.3e9 + (1.0 - 0.334f64.powi(2)) / 69.0e9);
    let m = 4.0 / 3.0 * std::f64::consts::PI * 0.02f64.powi(3) * 2700.0;
    let gamma = number_after(&w, "γ_n = ");
    let speed = number_after(&w, "(wall plate) at ");
    let delta = (15.0 * m * speed * speed / (16.0 * y * 0.02f64.sqrt())).powf(0.4);
    let s_n = 2.0 * y * (0.02 * delta).sqrt();
    let beta = 0.1f64.ln() / (0.1f64.ln().powi(2) + std::f64::consts::PI.powi(2)).sqrt();
    let expected = 2.0 * (5.0f64 / 6.0).sqrt() * beta.abs() * (s_n * m).sqrt();
    assert!(
        (gamma / expected - 1.0).abs() < 1e-3,
        "γ_n {gamma} against {expected}"
    );
    let kept = number_after(&w, "which keeps ");
    assert!(kept > 0.0 && kept < 0.9, "{w}");
    // the limited dashpot holds: the coupled balance closes to a few per cent (measured
    // 3.9e-2, against 129 without the limit; the remainder is not yet explained)
    assert!(error < 0.1, "balance error {error}");
}

#[test]
fn damping_within_the_interface_bound_is_quiet_and_balances() {
    let (warning, error) = check_and_run(0.99);
    assert!(warning.is_none(), "{warning:?}");
    // measured 1.9e-3 (the explicit plate's lag of one step at t_c/80); 2.6 × margin
    assert!(error < 5e-3, "balance error {error}");
}
