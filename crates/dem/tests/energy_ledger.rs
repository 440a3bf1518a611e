//! Consistency check of the energy ledger (physics.md §7, foundation issue item 5): in a bed
//! that falls into a box and settles, kinetic + potential + elastic + dissipated (+ cohesion
//! potential) energy stays equal to the initial energy within 1 % of the energy dissipated at
//! Δt = 0.15 T_R (measured 2.3e-3 to 3.2e-3), and at 0.47 T_R what is left is the integrator's
//! own second-order energy error (the 0.15 T_R residual times (0.47/0.15)² within 6 %;
//! measured 1.1 % to 2.6 %, was 20 %); with friction, on a mesh floor, and with EPSD rolling resistance
//! and SJKR cohesion.
//!
//! The ledger books what the contact law does, so it closes for a wrong law too: it vouches
//! for the bookkeeping, not for any force. The laws it covers are checked independently by:
//! Hertz normal force and its damping — `hertz_impact.rs`, `dissimilar_materials.rs`,
//! `restitution_table.rs` (against e_in and LIGGGHTS); Mindlin tangential spring and Coulomb
//! limit — `oblique_impact.rs` (independent integration, closed forms), `tangential_oscillation.rs`
//! and `dissimilar_materials.rs` (k_t = 8 G* √(R δ)); mesh walls — `dissimilar_materials.rs`;
//! EPSD rolling and SJKR cohesion — `cohesion_rolling.rs` (issue 22, helper dem-laws-B).
mod common;
use common::*;
use tephra_dem::contact::{CohesionChoice, ContactChoice, RollingChoice};
use tephra_dem::prelude::*;

/// One bed: its contact law and pair properties, and its floor.
struct Bed {
    label: &'static str,
    pair: PairProperties,
    choice: ContactChoice,
    /// A two-triangle mesh floor instead of a plane.
    mesh_floor: bool,
}

/// Balance residual (as a fraction of the dissipated energy) and dissipated energy [J] of
/// the bed settled for 0.3 s.
fn falling_bed(bed: &Bed, dt: f64) -> (f64, f64) {
    let mut mat = MaterialTable::new(vec![Material::new(1e7, 0.3, 2500.0).unwrap()]);
    mat.set_pair(MaterialId(0), MaterialId(0), bed.pair)
        .unwrap();
    let mut rng = Rng(3);
    let mut p = Particles::default();
    for a in 0..6 {
        for b in 0..6 {
            for c in 0..6 {
                let jitter =
                    Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 4e-4;
                let x = Vector3::new(
                    1.3e-3 + a as f64 * 2.4e-3,
                    1.3e-3 + b as f64 * 2.4e-3,
                    3e-3 + c as f64 * 2.4e-3,
                );
                p.push(x + jitter, Vector3::zeros(), 1e-3, MaterialId(0), &mat);
            }
        }
    }
    let l = 0.0145;
    let mut walls = WallSet::default();
    if bed.mesh_floor {
        let material = WallMaterial {
            material: MaterialId(0),
            rigid: false,
        };
        let mesh = floor_mesh(l, 1);
        walls
            .meshes
            .push(MeshWall::new("floor", mesh, material, MeshMotion::Static));
    } else {
        walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 0, false));
    }
    walls.push(plane("x0", [0.0; 3], [1.0, 0.0, 0.0], 0, false));
    walls.push(plane("x1", [l, 0.0, 0.0], [-1.0, 0.0, 0.0], 0, false));
    walls.push(plane("y0", [0.0; 3], [0.0, 1.0, 0.0], 0, false));
    walls.push(plane("y1", [0.0, l, 0.0], [0.0, -1.0, 0.0], 0, false));
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        skin: Some(4e-4),
        max_radius: None,
    };
    let mut sim = Simulation::build(cfg, bed.choice, mat, p, walls).unwrap();
    let e0 = sim.energy().total();
    sim.run_steps((0.3 / dt) as u64).unwrap();
    let e = sim.energy();
    let dissipated = e.dissipated_damping + e.dissipated_friction;
    ((e.total() - e0) / dissipated, dissipated)
}

#[test]
fn ledger_closes_in_a_settling_bed() {
    let t_r = 8.7e-5; // Rayleigh time for r = 1 mm (physics.md §6)
    let frictional = ContactChoice {
        tangential: TangentialChoice::History,
        ..Default::default()
    };
    let beds = [
        Bed {
            label: "frictionless",
            pair: PairProperties::new(0.5, 0.0),
            choice: ContactChoice {
                tangential: TangentialChoice::None,
                ..Default::default()
            },
            mesh_floor: false,
        },
        Bed {
            label: "frictional",
            pair: PairProperties::new(0.5, 0.5),
            choice: frictional,
            mesh_floor: false,
        },
        Bed {
            label: "frictional, mesh floor",
            pair: PairProperties::new(0.5, 0.5),
            choice: frictional,
            mesh_floor: true,
        },
        Bed {
            label: "frictional, EPSD rolling, SJKR cohesion",
            pair: PairProperties {
                rolling_friction: 0.1,
                cohesion_energy_density: 1e5,
                ..PairProperties::new(0.5, 0.5)
            },
            choice: ContactChoice {
                rolling: RollingChoice::ElasticPlastic { damping_ratio: 0.3 },
                cohesion: CohesionChoice::Sjkr,
                ..frictional
            },
            mesh_floor: false,
        },
    ];
    for bed in &beds {
        let label = bed.label;
        let (residual, dissipated) = falling_bed(bed, 0.15 * t_r);
        println!("{label}, 0.15 T_R: dissipated {dissipated:.4e} J, balance residual {residual:+.3e} of it");
        assert!(residual.abs() < 0.01, "{label}: residual {residual}");
        // at the sand-impact study's 0.47 T_R (physics.md §12) the contacts book the work the
        // integrator applies, so that what is left is its own energy error, which shrinks as
        // Δt² (physics.md §7): the residual at 0.15 T_R scaled by (0.47/0.15)², within 6 %
        // (measured 2.6 % at most; booking with the predicted velocities alone gave 6.2 times
        // that in the frictional bed)
        let (coarse, coarse_dissipated) = falling_bed(bed, 0.47 * t_r);
        let second_order = residual * (0.47f64 / 0.15).powi(2);
        println!(
            "{label}, 0.47 T_R: dissipated {coarse_dissipated:.4e} J, residual {coarse:+.3e}, \
             second-order estimate {second_order:+.3e}"
        );
        assert!(
            (coarse / second_order - 1.0).abs() < 0.06,
            "{label}: residual {coarse} at 0.47 T_R against {second_order}"
        );
    }
}
