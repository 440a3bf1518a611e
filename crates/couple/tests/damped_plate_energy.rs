//! The coupled energy balance with a damped plate (issue 24: Rayleigh damping in the coupled
//! ledger). A glass sphere (R = 5 mm, 0.5 m/s, e = 1, no friction, no gravity) hits the
//! centre of the clamped aluminium plate (0.1 × 0.1 × 0.005 m, TET10 4 × 4 × 1), as in
//! `sphere_on_plate.rs`, now with Rayleigh damping C = αM + βK of ratio ζ₁ = 0.2 at the plate's
//! first mode (α = ζ₁ω₁, β = ζ₁/ω₁): the dissipated energy is booked as the plate's
//! `damping` term, so that the coupled total (DEM ledger + plate kinetic, strain and
//! dissipated energy) is conserved as well as without damping. Asserted for `explicit`,
//! `implicit` k = 1 and `modal` (10 modes: with β = ζ₁/ω₁ the higher modes of 40 would be overdamped, which `modal` refuses) over the first contact:
//! - the largest |E − E₀|/E₀ stays within the 1 % the issue asks of the undamped explicit
//!   balance (the staggering error of the partitioned exchange; measured 1.8e-3, 1.5e-3 and
//!   2.1e-3, against 9.9e-4, 7.7e-4 and 2.2e-3 undamped, every schedule with the lumped mass);
//! - the dissipated energy is at least 5 % of E₀ (measured 10 %, 10 %, 8.5 %), five times that tolerance,
//!   so a run that left it out of the balance would fail the first assertion.
mod common;
use common::*;
use tephra_couple::prelude::*;
use tephra_fem::prelude::*;

const V0: f64 = 0.5;

/// The plate with Rayleigh damping of ratio `zeta` at its first mode.
fn damped_plate(zeta: f64) -> Plate {
    let mut p = plate(ElementKind::Tet10, 69e9, 4);
    let modes = natural_frequencies(&p.model, 1, 1e-10).unwrap();
    let omega = 2.0 * std::f64::consts::PI * modes.frequencies[0];
    p.damping = RayleighDamping {
        alpha: zeta * omega,
        beta: zeta / omega,
    };
    p
}

#[test]
fn damping_dissipation_closes_the_coupled_energy_balance() {
    let dt = hertz_contact_time(V0) / 200.0;
    let e0 = 0.5 * sphere_mass() * V0 * V0;
    for schedule in [
        Schedule::Explicit { safety: 0.9 },
        Schedule::Implicit { every: 1 },
        Schedule::Modal {
            modes: 10,
            every: 1,
        },
    ] {
        let undamped = drop_on_centre(damped_plate(0.0), schedule, V0, dt);
        let damped = drop_on_centre(damped_plate(0.2), schedule, V0, dt);
        let dissipated = damped.damping_dissipated;
        println!(
            "{schedule:?}: energy error {:.2e} undamped, {:.2e} damped; dissipated {:.3e} E0; rebound {:.5} vs {:.5}",
            undamped.energy_error,
            damped.energy_error,
            dissipated / e0,
            damped.rebound,
            undamped.rebound
        );
        assert!(damped.energy_error < 1e-2, "{schedule:?}");
        assert!(dissipated > 0.05 * e0, "{schedule:?}: {dissipated}");
    }
}
