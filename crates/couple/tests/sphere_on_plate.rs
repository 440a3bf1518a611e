//! A glass sphere (R = 5 mm, v₀ = 0.5 m/s, e = 1, no friction, no gravity) dropped onto the
//! centre of a clamped aluminium plate (0.1 × 0.1 × 0.005 m, TET10 4 × 4 × 1 cells, the
//! glass–aluminium contact of physics.md §1), Δt = t_H/200 with t_H the rigid-flat Hertz
//! contact time of physics.md §7 (44.8 µs).
//!
//! - `rigid`: contact time t_H within 1 % (the contact time is counted in steps, ±Δt = 0.5 %,
//!   and the formula's 2.87 has three digits, 0.2 %); rebound speed v₀ within 1e-6 (e = 1;
//!   the integrator's O(Δt²) energy error, measured 1.8e-7).
//! - As the plate's Young's modulus grows (×1, 10, 100, 1000 over aluminium's, `implicit`
//!   k = 1), the rebound deficit 1 − v_out/v₀ falls monotonically to below 1e-4 (a plate 1000
//!   times stiffer than the contact; measured 3e-7, 1.0e-5 before the elastic contact's spring
//!   entered the plate's Newmark step) and the contact time reaches the rigid
//!   run's within one step.
//! - A compliant plate (×0.1) holds the sphere longer (more than 10 steps, measured +31) and
//!   returns less of its speed than aluminium, which returns less than the rigid wall.
//! - `explicit`, no damping: the coupled energy (particle kinetic, contact elastic and plate
//!   kinetic plus strain energy) stays within 1 % of its start over the whole impact
//!   (issue 24; measured 0.10 % for aluminium, 0.30 % for the ×0.1 plate).
//! - `modal` (issue 24, item 4): with 5, 20 and 80 of the plate's modes, the rebound speed
//!   approaches that of `implicit` on the full plate monotonically, to within 2e-4 at 80 modes
//!   (both with the lumped mass; measured 1.07e-2, 6.2e-4, 6.8e-5; with the consistent mass,
//!   before 2026-12-25, 4.8e-3, 4.5e-4, 9.6e-5, and 5.2e-5 at 160 modes, the remainder
//!   Newmark's own time-step error against the modes' exact update).
mod common;
use common::*;
use tephra_couple::prelude::*;
use tephra_fem::prelude::*;

const V0: f64 = 0.5;

fn step() -> f64 {
    hertz_contact_time(V0) / 200.0
}

fn drop(youngs_factor: f64, schedule: Schedule) -> Impact {
    let plate = plate(ElementKind::Tet10, 69e9 * youngs_factor, 4);
    let impact = drop_on_centre(plate, schedule, V0, step());
    println!(
        "{schedule:?}, E × {youngs_factor}: rebound {:.7}, contact {:.4} t_H, energy error {:.2e}",
        impact.rebound,
        impact.contact_time / hertz_contact_time(V0),
        impact.energy_error
    );
    impact
}

#[test]
fn stiffening_plate_approaches_the_rigid_hertz_impact() {
    let rigid = drop(1.0, Schedule::Rigid);
    assert!((rigid.contact_time / hertz_contact_time(V0) - 1.0).abs() < 0.01);
    assert!((rigid.rebound - 1.0).abs() < 1e-6, "{rigid:?}");
    let runs: Vec<Impact> = [1.0, 10.0, 100.0, 1000.0]
        .map(|f| drop(f, Schedule::Implicit { every: 1 }))
        .to_vec();
    let deficits: Vec<f64> = runs.iter().map(|i| (1.0 - i.rebound).abs()).collect();
    assert!(deficits.windows(2).all(|w| w[1] < w[0]), "{deficits:?}");
    assert!(deficits[3] < 1e-4, "{deficits:?}");
    let stiffest = runs[3].contact_time;
    assert!(
        (stiffest - rigid.contact_time).abs() <= 1.01 * step(),
        "{stiffest}"
    );
}

#[test]
fn compliant_plate_gives_a_longer_contact_and_a_lower_rebound() {
    let rigid = drop(1.0, Schedule::Rigid);
    let aluminium = drop(1.0, Schedule::Implicit { every: 1 });
    let soft = drop(0.1, Schedule::Implicit { every: 1 });
    assert!(
        soft.contact_time > rigid.contact_time + 10.0 * step(),
        "{soft:?}"
    );
    assert!(soft.rebound < aluminium.rebound && aluminium.rebound < rigid.rebound);
}

#[test]
fn explicit_coupled_energy_balance_closes_within_one_percent() {
    for factor in [0.1, 1.0] {
        let impact = drop(factor, Schedule::Explicit { safety: 0.9 });
        assert!(impact.energy_error < 0.01, "E × {factor}: {impact:?}");
    }
}

#[test]
fn modal_plate_converges_to_the_full_plate() {
    // the full plate: `implicit` k = 1 on all 441 free DOFs
    let full = drop(1.0, Schedule::Implicit { every: 1 });
    let errors: Vec<f64> = [5, 20, 80]
        .map(|n| (drop(1.0, Schedule::Modal { modes: n, every: 1 }).rebound - full.rebound).abs())
        .to_vec();
    println!("modal rebound error against implicit at 5, 20, 80 modes: {errors:?}");
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!(errors[2] < 2e-4, "{errors:?}");
}
