//! A bed settled on a plane floor in a box whose side walls are frictionless:
//! - at rest, the floor's normal force (impulse over a window / window) equals the bed's
//!   weight within 1e-6 (static balance, physics.md §9 with zero wall friction; measured
//!   7.2e-8, was 1e-3; the bed's residual motion could move it by at most 6.9e-5, the bound
//!   the test requires below 1e-4);
//! - consistency check of the wall ledger, not of a force law: over the whole run, the
//!   impulses of all walls equal the particles' momentum change minus the gravity impulse
//!   within 5e-12 relative (round-off; measured 4.8e-13, was 1e-9; the ledger uses the
//!   integrator's own weights). The wall force law it books is checked independently by
//!   `hertz_impact.rs` (rigid plane), `dissimilar_materials.rs` (compliant planes and meshes)
//!   and `oblique_impact.rs` (friction and spin on a plane);
//! - the same scene gives bitwise-identical particle states with 1 and 2 threads, and with
//!   and without the energy ledger (which only books).
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

const L: f64 = 0.02;

fn bed() -> Simulation {
    bed_with(ContactChoice::default())
}

fn bed_with(choice: ContactChoice) -> Simulation {
    // material 0: particles; 1: side walls (no friction with particles)
    let mut mat = MaterialTable::new(vec![
        Material::new(1e7, 0.3, 2500.0).unwrap(),
        Material::new(1e7, 0.3, 2500.0).unwrap(),
    ]);
    mat.set_pair(MaterialId(0), MaterialId(0), PairProperties::new(0.5, 0.5))
        .unwrap();
    mat.set_pair(MaterialId(0), MaterialId(1), PairProperties::new(0.5, 0.0))
        .unwrap();
    mat.set_pair(MaterialId(1), MaterialId(1), PairProperties::new(0.5, 0.0))
        .unwrap();
    let mut rng = Rng(7);
    let mut p = Particles::default();
    let r = 1e-3;
    for a in 0..8 {
        for b in 0..8 {
            for c in 0..5 {
                let jitter = Vector3::new(rng.next() - 0.5, rng.next() - 0.5, 0.0) * 4e-4;
                let x = Vector3::new(
                    1.3e-3 + a as f64 * 2.35e-3,
                    1.3e-3 + b as f64 * 2.35e-3,
                    1.2e-3 + c as f64 * 2.3e-3,
                ) + jitter;
                p.push(x, Vector3::zeros(), r, MaterialId(0), &mat);
            }
        }
    }
    let mut walls = WallSet::default();
    walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 0, false));
    walls.push(plane("x0", [0.0; 3], [1.0, 0.0, 0.0], 1, false));
    walls.push(plane("x1", [L, 0.0, 0.0], [-1.0, 0.0, 0.0], 1, false));
    walls.push(plane("y0", [0.0; 3], [0.0, 1.0, 0.0], 1, false));
    walls.push(plane("y1", [0.0, L, 0.0], [0.0, -1.0, 0.0], 1, false));
    // Rayleigh time of r = 1 mm is 8.7e-5 s; Δt = 0.2 T_R
    let cfg = SimulationConfig {
        time_step: 1.7e-5,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        skin: Some(4e-4),
        max_radius: None,
    };
    Simulation::build(cfg, choice, mat, p, walls).unwrap()
}

/// Every particle's position, velocity and spin as bits, by id.
fn state_bits(sim: &Simulation) -> Vec<(u32, [u64; 9])> {
    let p = sim.particles();
    let mut state: Vec<(u32, [u64; 9])> = (0..p.len())
        .map(|k| {
            let x = p.position[k];
            let v = p.velocity[k];
            let w = p.angular_velocity[k];
            (
                p.id[k],
                [x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z].map(f64::to_bits),
            )
        })
        .collect();
    state.sort_by_key(|s| s.0);
    state
}

fn momentum(sim: &Simulation) -> Vector3<f64> {
    let p = sim.particles();
    (0..p.len()).map(|k| p.mass(k) * p.velocity[k]).sum()
}

#[test]
fn floor_carries_the_weight_and_impulses_balance_momentum() {
    let mut sim = bed();
    let p0 = momentum(&sim);
    let weight: f64 = (0..sim.particles().len())
        .map(|k| sim.particles().mass(k) * 9.81)
        .sum();
    sim.run_steps(30_000).unwrap(); // 0.51 s: falls 2 mm and settles
    let floor0 = sim.walls().walls[0].normal_impulse;
    let t0 = sim.time();
    // a long window: undamped rolling modes of surface spheres (no rolling resistance)
    // keep some kinetic energy, whose momentum the window averages out
    sim.run_steps(12_000).unwrap();
    let window = sim.time() - t0;
    let floor_force = (sim.walls().walls[0].normal_impulse - floor0) / window;
    let ke = sim.energy().kinetic_translational;
    println!(
        "floor force {floor_force:.6} N, weight {weight:.6} N, ratio − 1 {:+.2e}, KE {ke:.3e} J",
        floor_force / weight - 1.0
    );
    // "At rest" as the balance needs it: the bed's momentum, at most √(2 M KE), can change
    // the window's mean force by at most 2√(2 M KE)/window; require that below 1e-4 of the
    // weight. (KE does not reach zero: a surface sphere rolling without slip in the pocket of
    // its neighbours is undamped in this law, which has no rolling resistance; a probe showed
    // such modes holding 2e-12 J for 0.3 s.)
    let total_mass = weight / 9.81;
    let momentum_bound = 2.0 * (2.0 * total_mass * ke).sqrt() / window;
    println!(
        "momentum bound {:.2e} of the weight",
        momentum_bound / weight
    );
    assert!(
        momentum_bound < 1e-4 * weight,
        "bed not at rest: KE {ke} J allows a momentum change of {momentum_bound} N"
    );
    assert!((floor_force - weight).abs() / weight < 1e-6);

    let gravity_impulse = Vector3::new(0.0, 0.0, -9.81) * total_mass * sim.time();
    let wall_impulse: Vector3<f64> = sim.walls().walls.iter().map(|w| w.impulse).sum();
    let dp = momentum(&sim) - p0;
    // momentum given to the particles by the walls = −(impulse on the walls)
    let residual = (dp - gravity_impulse + wall_impulse).norm() / gravity_impulse.norm();
    println!(
        "momentum balance residual {residual:.2e}, rebuilds {}",
        sim.neighbor_builds()
    );
    assert!(residual < 5e-12, "{residual}");
}

#[test]
fn bitwise_identical_with_one_and_two_threads() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = bed();
            sim.run_steps(3_000).unwrap();
            (
                state_bits(&sim),
                sim.energy().total().to_bits(),
                sim.neighbor_builds(),
            )
        })
    };
    let one = run(1);
    let two = run(2);
    assert!(one.2 > 1, "the run must cross neighbour rebuilds");
    assert_eq!(one, two);
}

#[test]
fn the_energy_ledger_changes_no_state() {
    let run = |no_energy_ledger| {
        let mut sim = bed_with(ContactChoice {
            no_energy_ledger,
            ..Default::default()
        });
        sim.run_steps(3_000).unwrap();
        (state_bits(&sim), sim.energy(), sim.neighbor_builds())
    };
    let (booked, lean) = (run(false), run(true));
    assert!(booked.2 > 1, "the run must cross neighbour rebuilds");
    assert_eq!(booked.0, lean.0);
    assert_eq!(booked.2, lean.2);
    // the settled bed holds elastic energy and has dissipated some; without the ledger the
    // contact terms stay zero while kinetic and potential energy are the same
    assert!(booked.1.elastic > 0.0 && booked.1.dissipated_friction > 0.0);
    assert_eq!((lean.1.elastic, lean.1.dissipated_friction), (0.0, 0.0));
    assert_eq!(
        booked.1.kinetic_translational.to_bits(),
        lean.1.kinetic_translational.to_bits()
    );
    assert_eq!(booked.1.potential.to_bits(), lean.1.potential.to_bits());
}
