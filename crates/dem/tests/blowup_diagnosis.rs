//! A step beyond stability stops with a diagnosis instead of NaNs (foundation issue,
//! standards; issue 23, item 5): the error names the particle, the contact (partner and
//! overlap) and the bound of the explicit update that the step crosses, from the sum of the
//! most loaded particle's contact stiffnesses (physics.md §6b), with the stable step it
//! quotes below the failing one.
//!
//! The bound quoted is that of the linear model of physics.md §6b for the contact-velocity
//! scheme in force, at the linearised Hertz damping ratio ζ = √(5/6) ζ(e) (§2; 0.5396 at
//! e = 0.1): ω Δt < 2 (√(1 + ζ²) − ζ) = 1.1934 with the lagged (default) velocity, ω Δt <
//! 0.7841 with the predicted one, ω from the Hertz tangent stiffness 2 Y* √(R* δ). A Hertz
//! sphere resting on a floor at e = 0.1 is stable at 0.9 × the lagged bound for 20 000 steps
//! (a lower bound, as the diagnosis needs). A contact found 0.6 R deep is diagnosed, under
//! either scheme, with its stable step to the four digits of the bound.
mod common;
use common::*;
use tephra_dem::contact::{ContactChoice, ContactVelocity, TangentialChoice};
use tephra_dem::prelude::*;

#[test]
fn oversized_step_is_diagnosed() {
    let mat = single_material(70e9, 0.25, 2500.0, 0.5, 0.3);
    let r = 0.0025;
    let mut p = Particles::default();
    p.push(
        Vector3::new(-r - 1e-5, 0.0, 0.0),
        Vector3::new(5.0, 0.0, 0.0),
        r,
        MaterialId(0),
        &mat,
    );
    p.push(
        Vector3::new(r + 1e-5, 0.0, 0.0),
        Vector3::new(-5.0, 0.0, 0.0),
        r,
        MaterialId(0),
        &mat,
    );
    // the Hertz contact time is ~1e-5 s; a step of 2e-4 s jumps deep into the contact
    let cfg = SimulationConfig {
        time_step: 2e-4,
        gravity: Vector3::zeros(),
        skin: Some(5e-3),
        max_radius: None,
    };
    let mut sim =
        Simulation::build(cfg, ContactChoice::default(), mat, p, WallSet::default()).unwrap();
    let err = sim.run_steps(100).unwrap_err();
    let rayleigh = rayleigh_time(r, &Material::new(70e9, 0.25, 2500.0).unwrap());
    match &err {
        DemError::Unstable {
            particle,
            contact,
            critical_dt,
            bound,
            ..
        } => {
            assert!(*particle < 2);
            assert!(contact.contains("particle"), "{err}");
            // caught by the skin test before the spheres touch: no contact bounds the step, and
            // the Rayleigh time is quoted
            assert!((critical_dt - rayleigh).abs() < 1e-15 * rayleigh);
            let expected = format!("no contacts bound the step; Rayleigh time {rayleigh:e} s");
            assert_eq!(bound, &expected, "{err}");
        }
        other => panic!("expected Unstable, got {other}"),
    }
    println!("{err}");
    assert!(sim
        .particles()
        .position
        .iter()
        .all(|x| x.iter().all(|c| c.is_finite())));
}

/// Glass sphere (R = 5 mm) resting on a rigid floor `floor` under gravity, released from 1.1 ×
/// its static Hertz overlap, frictionless, e = 0.1, at `fraction` of the lagged (default)
/// bound of its normal mode; runs `steps` steps. Returns the result and the stable step at
/// rest [s].
fn resting_sphere(fraction: f64, steps: u64) -> (Result<(), DemError>, f64) {
    let (y, nu, rho, r, g): (f64, f64, f64, f64, f64) = (48e9, 0.2, 2800.0, 0.005, 9.81);
    let mat = single_material(y, nu, rho, 0.1, 0.0);
    let m = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * rho;
    // rigid floor: Y* = Y / (1 − ν²); (4/3) Y* √R δ^{3/2} = m g
    let y_eff = y / (1.0 - nu * nu);
    let static_overlap = (3.0 * m * g / (4.0 * y_eff * r.sqrt())).powf(2.0 / 3.0);
    let omega = (2.0 * y_eff * (r * static_overlap).sqrt() / m).sqrt();
    let stable_dt = lagged_bound() / omega;
    let (p, walls) = sphere_on_floor(&mat, r, 1.1 * static_overlap, 0.0, true);
    let cfg = SimulationConfig {
        time_step: fraction * stable_dt,
        gravity: Vector3::new(0.0, 0.0, -g),
        skin: Some(1e-3),
        max_radius: None,
    };
    let choice = ContactChoice {
        tangential: TangentialChoice::None,
        ..ContactChoice::default()
    };
    let mut sim = Simulation::build(cfg, choice, mat, p, walls).unwrap();
    (sim.run_steps(steps), stable_dt)
}

/// Linearised Hertz damping ratio √(5/6) ζ(e) at e = 0.1, ζ(e) = −ln e / √(π² + ln² e).
fn hertz_zeta() -> f64 {
    let l = 0.1f64.ln();
    (5.0f64 / 6.0).sqrt() * -l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
}

/// ω Δt bound of the lagged (default) scheme, physics.md §6b's closed form 2 (√(1 + ζ²) − ζ).
fn lagged_bound() -> f64 {
    let z = hertz_zeta();
    2.0 * ((1.0 + z * z).sqrt() - z)
}

/// ω Δt bound of the predicted-velocity scheme at ζ = 0.5396, bisected on the one-step
/// matrix (blowup.rs, which reproduces physics.md §6b's table to its three digits).
const PREDICTED_BOUND: f64 = 0.7841;

#[test]
fn resting_sphere_is_stable_below_the_damped_bound() {
    let (result, ..) = resting_sphere(0.9, 20_000);
    result.unwrap();
}

/// A sphere placed 0.6 R deep in the floor fails at its first evaluation, with the contact
/// closed: the diagnosis names the floor and the normal mode, and quotes the stable step of
/// that contact under the scheme in force, ω = √(2 Y* √(R δ) / m) at δ = 0.6 R: bound / ω,
/// to the four digits of PREDICTED_BOUND (5e-4 relative); the step exceeds it.
fn deep_wall_contact(velocity: ContactVelocity, bound: f64) {
    let (y, nu, rho, r): (f64, f64, f64, f64) = (48e9, 0.2, 2800.0, 0.005);
    let mat = single_material(y, nu, rho, 0.1, 0.0);
    let m = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * rho;
    let overlap = 0.6 * r;
    let omega = (2.0 * y / (1.0 - nu * nu) * (r * overlap).sqrt() / m).sqrt();
    let stable_dt = bound / omega;
    let (p, walls) = sphere_on_floor(&mat, r, overlap, 0.0, true);
    let cfg = SimulationConfig {
        time_step: 2.0 * stable_dt,
        gravity: Vector3::zeros(),
        skin: Some(1e-3),
        max_radius: None,
    };
    let choice = ContactChoice {
        tangential: TangentialChoice::None,
        velocity,
        ..ContactChoice::default()
    };
    let err = Simulation::build(cfg, choice, mat, p, walls).unwrap_err();
    println!("{err}");
    match &err {
        DemError::Unstable {
            critical_dt, bound, ..
        } => {
            assert!(bound.starts_with("the step"), "{err}");
            assert!(bound.contains("the stiffest with wall `floor`"), "{err}");
            assert!(bound.contains("its normal mode"), "{err}");
            assert!((critical_dt / stable_dt - 1.0).abs() < 5e-4, "{err}");
        }
        other => panic!("expected Unstable, got {other}"),
    }
}

#[test]
fn deep_wall_contact_names_the_floor_and_the_lagged_bound() {
    deep_wall_contact(ContactVelocity::Lagged, lagged_bound());
}

#[test]
fn deep_wall_contact_names_the_floor_and_the_predicted_bound() {
    deep_wall_contact(ContactVelocity::Predicted, PREDICTED_BOUND);
}
