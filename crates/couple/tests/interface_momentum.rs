//! Momentum through the interface (issue 24, items 2 and 5): over a coupled run, the impulse
//! the particles gave the plate (booked node by node with the DEM integrator's trapezoidal
//! weights) equals the particles' momentum change (no gravity, no other wall), the DEM's own
//! per-triangle ledger, and the impulse handed to the structure, for every schedule (`rigid`,
//! `explicit`, `implicit` k = 1 and 10, `modal` with 10 modes at k = 1 and 10, `quasi_static`
//! k = 1 and 10).
//!
//! A glass sphere (R = 5 mm, e = 0.5, μ = 0.3) hits the clamped TET4 or TET10 plate
//! obliquely inside a face, off every node, so that all of the face's shape functions carry
//! load and the tangential impulse is booked too. The three
//! quantities are the same sums of the same forces in different orders, so they agree to
//! rounding: the tolerance is 1e-14 relative to the transferred impulse, ten times the worst
//! agreement measured (1.0e-15 over 600 steps, printed by the test).
mod common;
use common::*;
use tephra_couple::prelude::*;
use tephra_fem::prelude::*;

#[test]
fn particles_plate_and_structure_exchange_the_same_impulse() {
    let v = [0.3, -0.2, -0.5];
    let dt = hertz_contact_time(0.5) / 100.0;
    let schedules = [
        Schedule::Rigid,
        Schedule::Explicit { safety: 0.9 },
        Schedule::Implicit { every: 1 },
        Schedule::Implicit { every: 10 },
        Schedule::Modal {
            modes: 10,
            every: 1,
        },
        Schedule::Modal {
            modes: 10,
            every: 10,
        },
        Schedule::QuasiStatic { every: 1 },
        Schedule::QuasiStatic { every: 10 },
    ];
    let cases = [ElementKind::Tet4, ElementKind::Tet10]
        .into_iter()
        .flat_map(|kind| schedules.map(|s| (kind, s)));
    for (kind, schedule) in cases {
        let start = [0.0371, 0.0613, THICKNESS + RADIUS + 2.0 * 0.5 * dt];
        let mut c = sphere_over_plate(plate(kind, 69e9, 4), schedule, start, v, dt, (0.5, 0.3));
        c.run_steps(600).unwrap();
        let sim = c.simulation();
        let momentum_change =
            sphere_mass() * (sim.particles().velocity[0] - nalgebra::Vector3::from(v));
        let from_particles = c.impulse_from_particles();
        let triangles = sim.walls().meshes[c.plate_wall()].impulse();
        let to_structure = c.impulse_to_structure();
        let scale = from_particles.norm();
        assert!(
            scale > 0.9 * sphere_mass() * 0.5,
            "{schedule:?}: {from_particles}"
        );
        assert!(
            from_particles.x.abs() > 1e-3 * scale,
            "no tangential impulse"
        );
        let errors = [
            (from_particles + momentum_change).norm() / scale,
            (from_particles - triangles).norm() / scale,
            (from_particles - to_structure).norm() / scale,
        ];
        println!(
            "{kind:?} {schedule:?}: J = {from_particles:?} N s; relative differences: particles {:.1e}, \
             triangle ledger {:.1e}, structure {:.1e}",
            errors[0], errors[1], errors[2]
        );
        for e in errors {
            assert!(e < 1e-14, "{schedule:?}: {errors:?}");
        }
    }
}
