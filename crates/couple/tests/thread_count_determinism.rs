//! 1 and 2 threads give bitwise-identical coupled runs (design.md, "Determinism"): 98 glass
//! spheres (R = 2 mm, two layers) rain at 0.5 m/s onto the clamped TET10 plate under
//! `explicit` and `implicit {every: 5}`; particle states, plate displacements and nodal
//! impulses must agree bit for bit.
mod common;
use common::*;
use nalgebra::Vector3;
use tephra_couple::prelude::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;
use tephra_fem::prelude::*;

/// Bit patterns of everything a coupled run produces after `steps` steps on `threads` threads.
fn run(schedule: Schedule, threads: usize, steps: u64) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mats = materials(0.5, 0.3);
        let (r, v0) = (0.002, 0.5);
        let mut p = Particles::default();
        for layer in 0..2 {
            for i in 0..7 {
                for j in 0..7 {
                    let x = 0.02 + 0.01 * i as f64 + 0.001 * layer as f64;
                    let y = 0.02 + 0.01 * j as f64 + 0.0013 * ((i * j) % 3) as f64;
                    let z = THICKNESS + r + 1e-5 + 0.0045 * layer as f64;
                    let v = Vector3::new(0.01 * (i as f64 - 3.0), 0.0, -v0);
                    p.push(Vector3::new(x, y, z), v, r, MaterialId(0), &mats);
                }
            }
        }
        let config = SimulationConfig {
            time_step: 2e-7,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            ..Default::default()
        };
        let plate = plate(ElementKind::Tet10, 69e9, 4);
        let mut c = Coupling::build(
            config,
            ContactChoice::default(),
            mats,
            p,
            WallSet::default(),
            plate,
            schedule,
        )
        .unwrap();
        c.run_steps(steps).unwrap();
        assert!(
            c.impulse_from_particles().z < 0.0,
            "the spheres never pressed the plate"
        );
        let sim = c.simulation();
        let parts = sim.particles();
        let mut bits: Vec<u64> = Vec::new();
        for k in 0..parts.len() {
            for x in parts.position[k].iter().chain(parts.velocity[k].iter()) {
                bits.push(x.to_bits());
            }
            bits.push(parts.id[k] as u64);
        }
        bits.extend(c.displacement().unwrap().into_iter().map(f64::to_bits));
        bits.extend(
            c.nodal_impulses()
                .iter()
                .flat_map(|j| j.iter().map(|x| x.to_bits())),
        );
        bits
    })
}

#[test]
fn one_and_two_threads_give_identical_coupled_runs() {
    for schedule in [
        Schedule::Explicit { safety: 0.9 },
        Schedule::Implicit { every: 5 },
    ] {
        let one = run(schedule, 1, 300);
        let two = run(schedule, 2, 300);
        assert_eq!(one.len(), two.len());
        let differing = one.iter().zip(&two).filter(|(a, b)| a != b).count();
        assert_eq!(
            differing,
            0,
            "{schedule:?}: {differing} of {} values differ",
            one.len()
        );
    }
}
