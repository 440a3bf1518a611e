//! The coupled energy balance of a scene that starts empty (consistency check of the
//! ledger's bookkeeping, not of a force law): a stream of sand spheres onto a `rigid` plate.
//! The balance error is measured against the energy the stream brought in, as in a DEM run's
//! summary; before, a scene with no particles at the start had no scale and reported 0 at
//! every frame (sand_on_plate's energy.csv read 0 while the plate gained 5 kJ).
mod common;

use std::path::Path;
use tephra_scene::prelude::*;

/// A stream of 5 mm sand spheres at 1 m/s onto a coarse clamped TET4 plate; `coupling` is
/// the schedule; Δt = 0.1 T_R, the DEM ledger's resolved range.
fn scene(coupling: &str) -> String {
    format!(
        "
time: {{step: auto, step_factor: 0.1, duration: 0.04}}
gravity: [0, 0, -9.81]
{materials}
particles:
  - stream: {{face: {{rectangle: {{center: [0.1, 0.1, 0.03], u: [0.03, 0, 0], v: [0, 0.03, 0], normal: [0, 0, 1]}}}},
              extrusion: 0.012, rate: {{particles_per_second: 2000}}, velocity: [0, 0, -1],
              distribution: {{radius: 0.005, material: sand}}, seed: 5, end: 0.01}}
{plate}
coupling: {coupling}
output: {{every: 0.01, vtk: false}}
",
        materials = common::sand_and_aluminium((0.5, 0.5), (0.5, 0.5)),
        plate = common::clamped_plate([4, 4, 1], "tet4"),
    )
}

#[test]
fn an_empty_start_measures_the_balance_against_the_inserted_energy() {
    let file = Path::new("coupled_stream_ledger.yaml");
    let SceneFile::Coupled(scene) = SceneFile::parse(&scene("rigid"), file).unwrap() else {
        panic!("a coupled scene");
    };
    let dir = std::env::temp_dir().join(format!(
        "tephra_coupled_stream_ledger_{}",
        std::process::id()
    ));
    let s = run_coupled(*scene, &dir, &RunOptions { threads: Some(1) }, |_| {}).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert!(s.particle_count >= 15, "{} particles", s.particle_count);
    assert!(s.inserted_energy > 0.0);
    let plate = s.plate.as_ref().unwrap();
    // rigid: no plate energy, so the coupled balance is the DEM ledger's against the input,
    // recomputed here from the summary's own numbers (to rounding)
    let end = s.final_energy.ledger.total() + s.left_energy;
    let expected = (end - s.inserted_energy).abs() / s.inserted_energy;
    assert!(
        (plate.energy_balance_error - expected).abs() <= 1e-12,
        "reported {} against {expected}",
        plate.energy_balance_error
    );
    // the spheres bounced on the plate and on each other: the ledger has work to close
    assert!(s.final_energy.ledger.dissipated_damping > 0.05 * s.inserted_energy);
    // the DEM ledger closes within 1 % at 0.1 T_R (docs/benchmarks.md)
    assert!(
        plate.energy_balance_error > 0.0 && plate.energy_balance_error < 1e-2,
        "balance error {}",
        plate.energy_balance_error
    );
}
