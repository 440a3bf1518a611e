//! Issue 24 verification, CI-sized sand on a plate through the scene path: the impulse the
//! particles gave the plate plus the side walls equals the gravity impulse minus the particles'
//! momentum change, to 1e-9 relative, for `explicit`, `modal`, and `implicit` at k = 1 and 10
//! (every contact impulse is booked with the integrator's own trapezoidal weights, and gravity
//! adds exactly g Δt per step); the plate's structure receives the particles' impulse; one and
//! two threads give bitwise-identical runs.
mod common;

use std::path::Path;
use tephra_scene::prelude::*;

/// Eight sand spheres (r = 20 mm) falling at 2 m/s onto a coarse clamped TET4 plate between
/// four frictional side walls; `coupling` is the schedule.
fn scene(coupling: &str) -> String {
    format!(
        "
time: {{step: 1.0e-5, duration: 0.02}}
gravity: [0, 0, -9.81]
{materials}
{walls}
particles:
  - lattice: {{material: sand, radius: 0.02, origin: [0.0205, 0.0205, 0.0305], spacing: 0.05,
              counts: [4, 2, 1], velocity: [0.3, 0, -2]}}
{plate}
coupling: {coupling}
output: {{every: 0.005, vtk: false}}
",
        materials = common::sand_and_aluminium((0.2, 0.7), (0.1, 0.6)),
        walls = common::side_walls(0.2),
        plate = common::clamped_plate([4, 4, 1], "tet4"),
    )
}

/// Σ m v of the particles \[N s\].
fn momentum(sim: &tephra_dem::prelude::Simulation) -> [f64; 3] {
    let p = sim.particles();
    let mut sum = [0.0; 3];
    for i in 0..p.len() {
        for d in 0..3 {
            sum[d] += p.mass(i) * p.velocity[i][d];
        }
    }
    sum
}

/// Runs `coupling` on `threads` threads; the summary and the particles' final momentum.
fn run(coupling: &str, threads: usize) -> (Summary, [f64; 3], [f64; 3]) {
    let file = Path::new("coupled_momentum.yaml");
    let SceneFile::Coupled(scene) = SceneFile::parse(&scene(coupling), file).unwrap() else {
        panic!("a coupled scene");
    };
    let initial = {
        let sim = scene.scene.build_simulation().unwrap();
        momentum(&sim)
    };
    let dir = std::env::temp_dir().join(format!(
        "tephra_coupled_momentum_{}_{threads}_{}",
        coupling.replace(|c: char| !c.is_alphanumeric(), "_"),
        std::process::id()
    ));
    let mut last = [0.0; 3];
    let summary = run_coupled(
        *scene,
        &dir,
        &RunOptions {
            threads: Some(threads),
        },
        |p| last = momentum(p.simulation),
    )
    .unwrap();
    std::fs::remove_dir_all(&dir).ok();
    (summary, initial, last)
}

#[test]
fn impulse_to_plate_and_walls_balances_the_momentum_change() {
    for coupling in [
        "explicit",
        "{modal: {modes: 6, every: 1}}",
        "{implicit: {every: 1}}",
        "{implicit: {every: 10}}",
    ] {
        let (s, initial, last) = run(coupling, 1);
        let plate = s.plate.as_ref().unwrap();
        let gravity_impulse = s.particle_mass * -9.81 * s.simulated_time;
        let walls: f64 = s.walls.iter().map(|w| w.impulse[2]).sum();
        let walls_x: f64 = s.walls.iter().map(|w| w.impulse[0]).sum();
        // z: what the particles gave away = gravity's gift − their momentum change
        let given = plate.impulse_from_particles[2] + walls;
        let expected = gravity_impulse - (last[2] - initial[2]);
        assert!(
            plate.impulse_from_particles[2] < -1e-3,
            "{coupling}: the spheres hit the plate"
        );
        assert!(
            (given - expected).abs() <= 1e-9 * expected.abs(),
            "{coupling}: z impulse {given} against {expected}"
        );
        let given_x = plate.impulse_from_particles[0] + walls_x;
        let expected_x = -(last[0] - initial[0]);
        assert!(
            (given_x - expected_x).abs() <= 1e-9 * expected.abs(),
            "{coupling}: x impulse {given_x} against {expected_x}"
        );
        // the structure received what the particles gave (the run ends on an interval end)
        let to = plate.impulse_to_structure[2];
        assert!(
            (to - plate.impulse_from_particles[2]).abs() <= 1e-9 * expected.abs(),
            "{coupling}: structure {to} against {}",
            plate.impulse_from_particles[2]
        );
    }
}

#[test]
fn one_and_two_threads_are_bitwise_identical() {
    let (one, _, p1) = run("{implicit: {every: 10}}", 1);
    let (two, _, p2) = run("{implicit: {every: 10}}", 2);
    assert_eq!(p1, p2);
    let (a, b) = (one.plate.unwrap(), two.plate.unwrap());
    assert_eq!(a.impulse_from_particles, b.impulse_from_particles);
    assert_eq!(a.support_reaction_final, b.support_reaction_final);
    assert_eq!(a.max_deflection, b.max_deflection);
}
