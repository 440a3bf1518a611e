//! The contact springs' plate side for `implicit` (docs/coupling.md, "The contact spring in
//! the plate's solve"): a Newmark step cannot resolve the plate's surface nodes, so a stiff
//! contact whose force follows the wall's position of the last interval pumps them; the plate
//! solves the springs' response to its own motion with its step instead.
//!
//! 100 sand spheres (r = 20 mm) streamed at 8 m/s into the 0.2 m box onto the clamped
//! aluminium plate (TET10 8 × 8 × 2), at the thesis step Δt = 1e-5 s, `implicit` k = 1, to
//! 0.06 s (the bed forms from 0.02 s). The coupled energy balance closes to 1.06e-2 of the
//! inserted energy (the DEM's own ledger, the same scene on the `rigid` plate, closes to
//! 6.4e-3 at this step, and `explicit` to 3.0e-2); with the springs left to the booked impulse
//! (the plate's Newmark under the lagged contact force alone) it ends at 2.40, the bed's
//! impacts pumping the surface nodes (measured with `tephra run`, 2026-12-25).
mod common;

use std::path::Path;
use tephra_scene::prelude::*;

/// The stream onto the plate with `coupling` [s].
fn scene(coupling: &str) -> String {
    format!(
        "
time: {{step: 1.0e-5, duration: 0.06}}
gravity: [0, 0, -9.81]
contact: {{normal: hertz, tangential: history}}
{materials}
{walls}
particles:
  - stream:
      face: {{rectangle: {{center: [0.1, 0.1, 0.2], u: [0.1, 0, 0], v: [0, 0.1, 0], normal: [0, 0, 1]}}}}
      extrusion: 0.08
      rate: {{particles_per_second: 5000}}
      velocity: [0, 0, -8]
      distribution: {{radius: 0.02, material: sand}}
      seed: 1
      end: 0.02
      max_attempts: 200
{plate}
coupling: {coupling}
output: {{every: 0.01, vtk: false}}
",
        materials = common::sand_and_aluminium((0.2, 0.7), (0.1, 0.6)),
        walls = common::side_walls(0.2),
        plate = common::clamped_plate([8, 8, 2], "tet10"),
    )
}

#[test]
fn a_bed_forming_on_the_plate_under_implicit_keeps_its_energy_balance() {
    let file = Path::new("coupled_spring.yaml");
    let text = scene("{implicit: {every: 1}}");
    let SceneFile::Coupled(scene) = SceneFile::parse(&text, file).unwrap() else {
        panic!("a coupled scene");
    };
    let dir = std::env::temp_dir().join(format!("tephra_coupled_spring_{}", std::process::id()));
    let s = run_coupled(*scene, &dir, &RunOptions { threads: Some(1) }, |_| {}).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(s.particle_count, 100);
    let plate = s.plate.unwrap();
    let error = plate.energy_balance_error;
    eprintln!("implicit k = 1: coupled balance error {error:.4e} (measured 1.06e-2)");
    // twice the measured error: the DEM's own ledger at 0.47 T_R (6.4e-3 on the rigid plate)
    // plus the interface's lag; 2.40 without the plate's springs
    assert!(error < 2e-2, "balance error {error}");
    let (from, to) = (plate.impulse_from_particles, plate.impulse_to_structure);
    for d in 0..3 {
        assert!(
            (from[d] - to[d]).abs() <= 1e-12 * from[2].abs(),
            "{from:?} against {to:?}"
        );
    }
}

#[test]
fn check_warns_of_an_implicit_interval_beyond_a_quarter_of_the_contact_time() {
    // t_c = 2.87 (m*²/(R* Y*² v))^{1/5} of sand on sand at the stream's 8 m/s plus the fall:
    // 8.39e-5 s (printed), so k = 1, 2 (0.12, 0.24 t_c) are quiet and k = 3 (0.36 t_c) is warned
    let warning = |k: u32| {
        let text = scene(&format!("{{implicit: {{every: {k}}}}}"));
        let SceneFile::Coupled(scene) = SceneFile::parse(&text, Path::new("w.yaml")).unwrap()
        else {
            panic!("a coupled scene");
        };
        let t_c = scene.scene.time_step.hertz_time.unwrap();
        let w = scene
            .scene
            .warnings
            .iter()
            .find(|w| w.starts_with("coupling: the implicit interval"))
            .cloned();
        (t_c, w)
    };
    for k in [1, 2] {
        let (t_c, w) = warning(k);
        assert!(w.is_none(), "k = {k}, t_c = {t_c:e}: {w:?}");
    }
    let (t_c, w) = warning(3);
    eprintln!("t_c = {t_c:.4e} s");
    let w = w.expect("k = 3 is warned");
    assert!(w.contains("take every ≤ 2"), "{w}");
    assert!((8e-5..1e-4).contains(&t_c), "t_c = {t_c:e}");
}
