//! Chung & Ooi test 3, the restitution table of physics.md §8: a sphere (R = 2.5 mm,
//! ρ = 2500, ν = 0.25, E = 7e10) hitting a plane of its own material at 1 m/s, and two such
//! spheres head-on at ±1 m/s, for e_in ∈ {0.01, 0.06, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99}, at
//! Δt = t_c/50 and t_c/1000, for Hertz, Hooke and Hertz without attraction. At t_c/50 every
//! realized e is within 1 % of e_in (below e = 0.1: within 0.001 absolute), the foundation
//! issue's requirement (measured: 0.77 % and 5.7e-4, Hertz without attraction). At t_c/1000
//! the time-step error has shrunk: within 3e-4 relative and 3e-5 absolute below e = 0.1
//! (measured 1.1e-4 and 9.3e-6, Hertz without attraction; Hertz 6.5e-5 and 4.2e-6, Hooke 8e-6
//! and 5e-7; was 1 % and 1e-3). At t_c/1000 the Hertz result also agrees with LIGGGHTS 3.8
//! (`convergence.csv` of bench/liggghts/restitution) to 4e-4 absolute: the
//! difference, 2.5e-4 at most (e = 0.1), is LIGGGHTS' own time-step error at that step
//! (physics.md §8), tephra being the closer to e_in (was 1e-3). The table holds for the
//! accurate contact velocities (`ContactVelocity::Predicted`), which `check` selects; the
//! default lagged ones lose restitution at t_c/50 as LIGGGHTS does (docs/stability.md).
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

const E_IN: [f64; 8] = [0.01, 0.06, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99];
const R: f64 = 0.0025;

#[derive(Clone, Copy, Debug)]
enum Setup {
    Pair,
    Wall,
}

/// Realized restitution for one case; `steps_per_tc` sets Δt = t_c/steps_per_tc with the
/// elastic Hertz t_c of the case (as LIGGGHTS' driver does); initial gap 5.5 v Δt.
fn realized(e_in: f64, choice: ContactChoice, setup: Setup, steps_per_tc: f64) -> f64 {
    let (e_mod, nu, rho) = (7e10, 0.25, 2500.0);
    let mat = single_material(e_mod, nu, rho, e_in, 0.0);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * R * R * R;
    let y = e_mod / (2.0 * (1.0 - nu * nu));
    let (r_eff, m_eff, v) = match setup {
        Setup::Pair => (R / 2.0, m / 2.0, 2.0),
        Setup::Wall => (R, m, 1.0),
    };
    let (_, _, tc) = hertz_elastic(y, r_eff, m_eff, v);
    let dt = tc / steps_per_tc;
    let gap = 5.5 * v * dt;
    let mut p = Particles::default();
    let mut walls = WallSet::default();
    match setup {
        Setup::Pair => {
            p.push(
                Vector3::new(0.0, 0.0, -R - gap / 2.0),
                Vector3::new(0.0, 0.0, 0.5 * v),
                R,
                MaterialId(0),
                &mat,
            );
            p.push(
                Vector3::new(0.0, 0.0, R + gap / 2.0),
                Vector3::new(0.0, 0.0, -0.5 * v),
                R,
                MaterialId(0),
                &mat,
            );
        }
        Setup::Wall => {
            p.push(
                Vector3::new(0.0, 0.0, R + gap),
                Vector3::new(0.0, 0.0, -v),
                R,
                MaterialId(0),
                &mat,
            );
            walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 0, false));
        }
    }
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::zeros(),
        skin: Some(0.2 * R),
        max_radius: None,
    };
    let choice = ContactChoice {
        tangential: TangentialChoice::None,
        ..choice
    };
    let mut sim = Simulation::build(cfg, choice, mat, p, walls).unwrap();
    let normal_speed = |s: &Simulation| {
        let p = s.particles();
        let ids = p.index_of_id();
        match setup {
            Setup::Pair => p.velocity[ids[1] as usize].z - p.velocity[ids[0] as usize].z,
            Setup::Wall => p.velocity[0].z,
        }
    };
    let mut touched = false;
    let mut quiet = 0;
    for _ in 0..(400.0 * steps_per_tc) as usize {
        sim.step().unwrap();
        let f = sim.particles().force[0].norm();
        if f > 0.0 {
            touched = true;
            quiet = 0;
        } else if touched {
            quiet += 1;
            if quiet > 3 {
                break;
            }
        }
    }
    assert!(touched && quiet > 3, "contact did not end");
    normal_speed(&sim) / v
}

/// The table for `choice` with the predicted contact velocities.
fn check(choice: ContactChoice, label: &str) {
    let choice = ContactChoice {
        velocity: ContactVelocity::Predicted,
        ..choice
    };
    // (steps per t_c, relative tolerance, absolute tolerance below e = 0.1)
    for (steps, relative, absolute) in [(50.0, 0.01, 1e-3), (1000.0, 3e-4, 3e-5)] {
        for setup in [Setup::Pair, Setup::Wall] {
            for &e in &E_IN {
                let got = realized(e, choice, setup, steps);
                let err = got - e;
                println!("{label} {setup:?} t_c/{steps} e_in {e} e_out {got:.6} error {err:+.2e}");
                if e < 0.1 {
                    assert!(
                        err.abs() <= absolute,
                        "{label} {setup:?} t_c/{steps}: e_in {e} e_out {got}"
                    );
                } else {
                    assert!(
                        err.abs() <= relative * e,
                        "{label} {setup:?} t_c/{steps}: e_in {e} e_out {got}"
                    );
                }
            }
        }
    }
}

#[test]
fn hertz_returns_input_restitution() {
    check(ContactChoice::default(), "hertz");
}

#[test]
fn hooke_returns_input_restitution() {
    // characteristic velocity = the impact speed of each case (pair 2 m/s, wall 1 m/s), as
    // LIGGGHTS' driver sets it; the restitution of Hooke does not depend on it.
    let choice = ContactChoice {
        normal: NormalChoice::Hooke {
            characteristic_velocity: 1.0,
        },
        ..Default::default()
    };
    check(choice, "hooke");
}

#[test]
fn hertz_without_attraction_returns_input_restitution() {
    check(
        ContactChoice {
            no_attraction: true,
            ..Default::default()
        },
        "hertz-no-attraction",
    );
}

/// LIGGGHTS 3.8, pair, E = 7e10, v_rel = 2, Δt = t_c/1000 (`convergence.csv`).
#[test]
fn hertz_agrees_with_liggghts_at_fine_step() {
    let liggghts = [
        (0.06, 0.059777),
        (0.1, 0.099753),
        (0.3, 0.299789),
        (0.5, 0.499933),
        (0.7, 0.699958),
        (0.9, 0.900005),
        (0.99, 0.990001),
    ];
    for (e, reference) in liggghts {
        let got = realized(e, ContactChoice::default(), Setup::Pair, 1000.0);
        println!("e_in {e}: tephra {got:.6}, LIGGGHTS {reference}");
        assert!(
            (got - reference).abs() < 4e-4,
            "e_in {e}: tephra {got}, LIGGGHTS {reference}"
        );
    }
}
