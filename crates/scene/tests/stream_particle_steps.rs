//! `particle_steps` and `particle_steps_per_second` in `summary.json` count the particles
//! present at each step, not the final count (issue 23, item 9). A stream of R = 2000
//! particles per second into an empty box over the whole run, with an output (CSV rows, no
//! VTK) at every step, so that the observer sees the particle count after every step's
//! insertion.
//!
//! Two checks: the count equals, exactly, the sum over the steps of the particles the
//! observer saw before each step; and it lies in the bracket of the stream's analytic filling
//! N(t) = R t: step s + 1 moves the floor(R s Δt) particles due after s steps, so over S
//! steps the count is A − S ≤ Σ ≤ A with A = R Δt S (S − 1)/2 (each floor loses less than one
//! particle; a width of 2/N_final = 5 % of A). The final-count product N_final × S ≈ 2 A.
use std::sync::atomic::{AtomicUsize, Ordering};
use tephra_scene::prelude::*;

fn temp_dir() -> std::path::PathBuf {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let n = COUNT.fetch_add(1, Ordering::Relaxed);
    let dir =
        std::env::temp_dir().join(format!("tephra-particle-steps-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Stream rate R [1/s].
const RATE: f64 = 2000.0;

#[test]
fn particle_steps_count_the_streamed_particles_present_at_each_step() {
    let text = format!(
        "\
time: {{step: auto, duration: 0.02}}
gravity: [0, 0, -9.81]
contact: {{normal: hertz, tangential: history}}
materials:
  glass: {{youngs_modulus: 1.0e7, poisson_ratio: 0.3, density: 2500}}
pairs:
  - {{materials: [glass, glass], restitution: 0.5, friction: 0.5}}
walls:
  - {{name: floor, plane: {{point: [0, 0, 0], normal: [0, 0, 1]}}, material: glass}}
particles:
  - stream: {{face: {{rectangle: {{center: [0, 0, 0.1], u: [0.05, 0, 0], v: [0, 0.05, 0], normal: [0, 0, 1]}}}},
              extrusion: 0.02, rate: {{particles_per_second: {RATE}}}, velocity: [0, 0, -1],
              distribution: {{radius: 0.002, material: glass}}, seed: 3}}
output: {{every: 1.0e-9, vtk: false}}
"
    );
    let dir = temp_dir();
    let file = dir.join("scene.yaml");
    std::fs::write(&file, text).unwrap();
    let scene = Scene::load(&file).unwrap();
    // (steps, particles) after every step's insertion
    let mut seen: Vec<(u64, usize)> = Vec::new();
    let summary = run(
        &scene,
        &dir.join("out"),
        &RunOptions { threads: Some(1) },
        |p| {
            seen.push((p.simulation.steps(), p.simulation.particles().len()));
        },
    )
    .unwrap();
    let steps = summary.steps;
    assert_eq!(steps, scene.step_count());
    // every step was observed once, so the particles moved by step s + 1 are those seen at s
    assert!(seen.iter().map(|s| s.0).eq(0..=steps), "{seen:?}");
    let observed: u64 = seen[..seen.len() - 1].iter().map(|s| s.1 as u64).sum();
    assert_eq!(summary.particle_steps, observed);

    let dt = summary.time_step;
    let n_final = summary.particle_count as f64;
    assert!((n_final - RATE * 0.02).abs() <= 1.0, "{n_final} particles");
    let s = steps as f64;
    let analytic = RATE * dt * s * (s - 1.0) / 2.0;
    println!(
        "{steps} steps, {n_final} particles: particle_steps {observed}, R Δt S (S − 1)/2 = {analytic:.1}, final-count product {}",
        n_final * s
    );
    // the upper end allows the stream's tolerance on a due time, 1e-9 of a particle per step
    let o = observed as f64;
    assert!(
        o >= analytic - s && o <= analytic + 1e-9 * (s + 1.0),
        "{observed} outside [{}, {analytic}]",
        analytic - s
    );
    let rate = summary.particle_steps_per_second * summary.wall_clock_seconds;
    assert!((rate - observed as f64).abs() <= 1e-12 * observed as f64);

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["particle_steps"], observed);
    std::fs::remove_dir_all(dir).unwrap();
}
