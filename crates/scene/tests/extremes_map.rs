//! The extremes map of docs/stability.md §8 (issue 23 item 7): one sphere (R = 5 mm,
//! ρ = 1000, ν = 0.25) hits a plane wall of its own material at 45° (μ = 0.5, no gravity),
//! for e ∈ {0.01, 0.99}, E ∈ {1e5, 2e11} Pa, impact speed ∈ {1, 100} m/s and steps 0.5, 1, 2
//! × the stability limit `tephra check` reports (the lagged bound of the normal mode at the
//! impact overlap). Each case either runs to separation or is stopped: by the check (above the
//! limit: an error naming it; an impact deeper than half the radius: a warning) or by the
//! blow-up diagnosis. LIGGGHTS 3.8 on the same cases: `docs/stability/liggghts/`.
use tephra_scene::prelude::*;

const RADIUS: f64 = 0.005;

/// The scene of one case at step `dt` [s] (`None`: auto).
fn scene(e: f64, youngs: f64, speed: f64, dt: Option<f64>) -> String {
    let v = speed / std::f64::consts::SQRT_2;
    let step = dt.map_or("auto".to_string(), |d| format!("{d:e}"));
    // start one radius plus 5 steps of travel above the wall
    let gap = 5.0 * v * dt.unwrap_or(0.0) + 1e-6;
    format!(
        "time: {{step: {step}, duration: 1.0}}
gravity: [0, 0, 0]
materials:
  m: {{youngs_modulus: {youngs:e}, poisson_ratio: 0.25, density: 1000}}
pairs:
  - {{materials: [m, m], restitution: {e}, friction: 0.5}}
walls:
  - {{name: floor, plane: {{point: [0, 0, 0], normal: [0, 0, 1]}}, material: m}}
particles:
  - list:
      - {{position: [0, 0, {z:e}], velocity: [{v:e}, 0, {vm:e}], radius: {RADIUS}, material: m}}
output: {{every: 1.0}}
",
        z = RADIUS + gap,
        vm = -v
    )
}

/// What a case did.
#[derive(Debug)]
enum Outcome {
    /// `tephra check` refused the scene (its message).
    Refused(String),
    /// The run stopped with the blow-up diagnosis (its message; the check's warnings).
    BlewUp(String, Vec<String>),
    /// The sphere separated: realized normal restitution and |v_out|/|v_in|.
    Rebound { e_n: f64, speed_ratio: f64 },
}

/// The stability limit `check` reports for the case [s].
fn stability_limit(e: f64, youngs: f64, speed: f64) -> f64 {
    let s = Scene::parse(&scene(e, youngs, speed, None), "x.yaml".as_ref()).unwrap();
    s.time_step.bounds.stability.as_ref().unwrap().value_s
}

fn run_case(e: f64, youngs: f64, speed: f64, factor: f64) -> (f64, Outcome) {
    let dt = factor * stability_limit(e, youngs, speed);
    let s = match Scene::parse(&scene(e, youngs, speed, Some(dt)), "case.yaml".as_ref()) {
        Err(err) => return (dt, Outcome::Refused(err.to_string())),
        Ok(s) => s,
    };
    let mut sim = s.build_simulation().unwrap();
    let v_in = sim.particles().velocity[0];
    // the contact lasts a few contact times at most; stop once it has opened again
    let mut touched = false;
    for _ in 0..200_000 {
        if let Err(err) = sim.run_steps(1) {
            return (dt, Outcome::BlewUp(err.to_string(), s.warnings.clone()));
        }
        let z = sim.particles().position[0].z;
        if z < RADIUS {
            touched = true;
        } else if touched {
            let v = sim.particles().velocity[0];
            return (
                dt,
                Outcome::Rebound {
                    e_n: -v.z / v_in.z,
                    speed_ratio: v.norm() / v_in.norm(),
                },
            );
        }
    }
    panic!("case e = {e}, E = {youngs}, v = {speed}: no rebound in 200 000 steps");
}

const ES: [f64; 2] = [0.01, 0.99];
const YS: [f64; 2] = [1e5, 2e11];
const VS: [f64; 2] = [1.0, 100.0];
const FACTORS: [f64; 3] = [0.5, 1.0, 2.0];

/// Every case: twice the limit is refused by the check, naming the normal-mode bound; an
/// impact deeper than half the radius (E = 1e5 at 100 m/s: δ_max = 12 R) is warned about and
/// stops with the blow-up diagnosis, as does a soft sphere at 1 × whose step is 2.5 per
/// contact time (E = 1e5, 1 m/s, e = 0.99: check warns the step is 24.7 × the Hertz impact
/// bound; its overlap plus one step's travel passes half the radius); every other case
/// rebounds without gaining energy (|v_out| ≤ |v_in|, a dissipative contact: the bound is
/// exact, 1e-12 for rounding) and with 0 ≤ e_n ≤ 1. The skin follows the step
/// (`neighbor.skin` unset): no case stops on it.
#[test]
fn every_extreme_runs_or_is_stopped_with_the_bound() {
    // soft (E = 1e5) cases that run: e = 0.01 at 0.5 and 1 ×, e = 0.99 at 0.5 ×, the last two
    // of which stopped at step 0 on the skin before the skin followed the step
    let mut soft_ran = 0;
    for e in ES {
        for y in YS {
            for v in VS {
                let too_soft = y == 1e5 && v == 100.0;
                for f in FACTORS {
                    let case = format!("e = {e}, E = {y:e}, v = {v}, {f} × limit");
                    match run_case(e, y, v, f) {
                        (_, Outcome::Refused(m)) => {
                            assert!(f > 1.0, "{case}: refused below the limit: {m}");
                            assert!(
                                m.contains("beyond stability") && m.contains("normal mode"),
                                "{case}: {m}"
                            );
                        }
                        (_, Outcome::BlewUp(m, w)) => {
                            // the too-soft impact is warned about at check; so is a step of
                            // fewer than 5 per contact time (10 × the Hertz impact bound
                            // t_c/50), whose overlap plus one step's travel passes half the
                            // radius: the diagnosis names the limit and t_c in steps
                            let warned = w.iter().any(|w| w.contains("too soft"));
                            let coarse = w.iter().any(|w| {
                                w.contains("Hertz impact bound")
                                    && w.split(" s (").nth(1).is_some_and(|r| {
                                        r.split(' ').next().and_then(|x| x.parse::<f64>().ok())
                                            > Some(10.0)
                                    })
                            });
                            assert!(m.contains("unstable"), "{case}: {m}");
                            assert!(warned || coarse, "{case}: {m} {w:?}");
                            assert!(
                                warned || m.contains("limits.max_overlap") && m.contains("t_c = "),
                                "{case}: {m}"
                            );
                            assert!(too_soft == warned, "{case}: {w:?}");
                        }
                        (
                            _,
                            Outcome::Rebound {
                                e_n, speed_ratio, ..
                            },
                        ) => {
                            assert!(f <= 1.0 && !too_soft, "{case}: ran, e_n = {e_n}");
                            soft_ran += (y == 1e5) as usize;
                            assert!(
                                speed_ratio <= 1.0 + 1e-12,
                                "{case}: gained energy {speed_ratio}"
                            );
                            assert!((0.0..=1.0).contains(&e_n), "{case}: e_n = {e_n}");
                        }
                    }
                }
            }
        }
    }
    assert_eq!(soft_ran, 3, "the soft cases that run");
}

/// The table of docs/stability.md §8 and the cases file the LIGGGHTS runner reads:
/// `cargo test -p tephra-scene --test extremes_map -- --ignored --nocapture`.
#[test]
#[ignore]
fn extremes_map_table() {
    let mut cases = String::from("e,E,v,factor,dt\n");
    println!("| e | E [Pa] | v [m/s] | Δt / limit | Δt [s] | tephra |");
    println!("|---|---|---|---|---|---|");
    for e in ES {
        for y in YS {
            for v in VS {
                for f in FACTORS {
                    let (dt, o) = run_case(e, y, v, f);
                    cases += &format!("{e},{y:e},{v},{f},{dt:e}\n");
                    let what = match o {
                        Outcome::Refused(m) => format!("refused by check: `{m}`"),
                        Outcome::BlewUp(m, _) => format!("stopped: `{m}`"),
                        Outcome::Rebound {
                            e_n, speed_ratio, ..
                        } => {
                            format!("e_n = {e_n:.4}, |v_out|/|v_in| = {speed_ratio:.4}")
                        }
                    };
                    println!("| {e} | {y:e} | {v} | {f} | {dt:.4e} | {what} |");
                }
            }
        }
    }
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/stability/liggghts");
    std::fs::write(dir.join("cases.csv"), cases).unwrap();
}
