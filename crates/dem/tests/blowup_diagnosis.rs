//! A step far beyond stability stops with a diagnosis instead of NaNs (foundation issue,
//! standards): the error names the particle, the contact (partner and overlap) and the
//! critical (Rayleigh) time step of physics.md §6.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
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
            ..
        } => {
            assert!(*particle < 2);
            assert!(contact.contains("particle"), "{err}");
            assert!((critical_dt - rayleigh).abs() < 1e-15 * rayleigh);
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
