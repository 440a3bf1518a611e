//! The skin-travel bound (issue 23): one step must not carry a particle half the neighbour
//! skin (the run stops there: two particles could close the skin between two checks and a
//! contact go unseen). Without `neighbor.skin` the skin follows the step, 2 × (2 v Δt) with
//! v the largest expected speed, so that a soft sphere at a large step runs as LIGGGHTS runs
//! it; a given skin is a step bound instead: `step: auto` keeps Δt ≤ skin/(4 v) and a given
//! step with v Δt ≥ skin/2 is refused. The case: docs/stability.md §8, E = 1e5 Pa, 1 m/s,
//! e = 0.99, a sphere (R = 5 mm) onto a plane at 45°, Δt = 1.1164e-3 s (0.5 × its stability
//! limit), which stopped at step 0 on the 0.4 R = 2 mm default skin.
use tephra_scene::prelude::*;

const RADIUS: f64 = 0.005;
const DT: f64 = 1.1164e-3;

/// The case with `step` (`auto` or seconds) and `extra` keys.
fn scene(step: &str, extra: &str) -> String {
    let v = 1.0 / std::f64::consts::SQRT_2;
    format!(
        "time: {{step: {step}, duration: 1.0}}
gravity: [0, 0, 0]
materials:
  m: {{youngs_modulus: 1.0e5, poisson_ratio: 0.25, density: 1000}}
pairs:
  - {{materials: [m, m], restitution: 0.99, friction: 0.5}}
walls:
  - {{name: floor, plane: {{point: [0, 0, 0], normal: [0, 0, 1]}}, material: m}}
particles:
  - list:
      - {{position: [0, 0, {z:e}], velocity: [{v:e}, 0, {vm:e}], radius: {RADIUS}, material: m}}
output: {{every: 1.0}}
{extra}",
        z = RADIUS + 5.0 * v * DT + 1e-6,
        vm = -v
    )
}

/// Without a skin, the expected speed is |v₀| = 1 m/s (no gravity, a still wall) and the skin
/// 4 × 1 m/s × Δt = 4.4656e-3 m (above 0.4 R = 2e-3 m); the sphere rebounds with
/// 0 < e_n ≤ 1 and no energy gained.
#[test]
fn the_skin_follows_the_step_and_the_soft_sphere_rebounds() {
    let s = Scene::parse(&scene(&format!("{DT:e}"), ""), "soft.yaml".as_ref()).unwrap();
    let ts = &s.time_step;
    assert!((ts.travel_speed - 1.0).abs() < 1e-12, "{}", ts.travel_speed);
    assert!(!ts.skin_given);
    assert!((ts.skin - 4.0 * DT).abs() < 1e-15, "{}", ts.skin);
    assert_eq!(s.config.skin, Some(ts.skin));
    let mut sim = s.build_simulation().unwrap();
    let v_in = sim.particles().velocity[0];
    let mut touched = false;
    for _ in 0..1000 {
        sim.run_steps(1).unwrap();
        let p = sim.particles();
        if p.position[0].z < RADIUS {
            touched = true;
        } else if touched {
            let v = p.velocity[0];
            let e_n = -v.z / v_in.z;
            assert!(e_n > 0.0 && e_n <= 1.0, "e_n = {e_n}");
            assert!(v.norm() <= v_in.norm(), "gained energy: {v:?}");
            return;
        }
    }
    panic!("no rebound");
}

/// A scene at the DEM's default skin leaves it alone (bitwise the runs of before).
#[test]
fn a_thin_step_keeps_the_default_skin() {
    let s = Scene::parse(&scene("1.0e-5", ""), "soft.yaml".as_ref()).unwrap();
    assert_eq!(s.config.skin, None);
    assert!((s.time_step.skin - 0.4 * RADIUS).abs() < 1e-15);
}

/// The old default skin, given: the step carries the sphere 1.1164e-3 m, more than half of
/// 2e-3 m, and check refuses it naming the skin and the skin it needs (4 v Δt).
#[test]
fn a_given_skin_too_thin_for_the_step_is_refused() {
    let text = scene(&format!("{DT:e}"), "neighbor: {skin: 0.002}\n");
    let err = Scene::parse(&text, "soft.yaml".as_ref())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("time.step") && err.contains("neighbor.skin 2.0000e-3 m"),
        "{err}"
    );
    assert!(err.contains("1.1164e-3 m per step"), "{err}");
    assert!(err.contains("at least 4.4656e-3 m"), "{err}");
}

/// With a given skin of 10 µm, `step: auto` is the skin-travel bound skin/(4 v) = 2.5e-6 s
/// (below the Hertz impact bound t_c/50 = 9.03e-5 s and the Rayleigh one).
#[test]
fn step_auto_takes_the_skin_travel_bound() {
    let text = scene("auto", "neighbor: {skin: 1.0e-5}\n");
    let s = Scene::parse(&text, "soft.yaml".as_ref()).unwrap();
    let ts = &s.time_step;
    let controlling = ts.bounds.controlling().unwrap();
    assert_eq!(controlling.name, "skin travel");
    assert!((ts.step - 2.5e-6).abs() < 1e-18, "{}", ts.step);
    assert!(ts.skin_given && ts.skin == 1.0e-5);
}
