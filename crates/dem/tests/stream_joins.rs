//! Inserted particles join the neighbour list without a full rebuild (issue 23 item 9), and a
//! stream can insert in batches as LIGGGHTS' `insert_every` does.
//!
//! - A stream of N spheres into a still, weightless cloud rebuilds the list only when a
//!   newcomer lands within r_i + r_k + skin of a particle already listed: the count is derived
//!   from the positions (nothing moves) and is far below N.
//! - A sphere that joined without a rebuild still meets the particle in its path: the
//!   collision is the same, to rounding, as with both built together, and exchanges the
//!   momentum a restitution of 0.5 gives (velocities (1 ∓ e)/2 v of the impact speed).
//! - A stream falling onto a floor, with joins and rebuilds, gives bitwise the same state with
//!   1 and 2 threads.
//! - A batched stream places, at start + k × interval, what is due by the end of that interval.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::insertion::{
    Boundaries, FractionBasis, InsertionFace, SizeClass, SizeDistribution, Stream, StreamRate,
    StreamSpec, Template,
};
use tephra_dem::prelude::*;
use tephra_dem::walls::WallShape;

/// Radius of every sphere [m].
const R: f64 = 0.01;

/// A stream of spheres of radius [`R`] through a square face of half-width `half` [m] at
/// height `z` [m], extruded upward by `depth` [m].
fn stream_spec(half: f64, z: f64, depth: f64, rate: f64, end: f64, velocity: f64) -> StreamSpec {
    StreamSpec {
        face: InsertionFace::Rectangle {
            center: Vector3::new(0.0, 0.0, z),
            u: Vector3::new(half, 0.0, 0.0),
            v: Vector3::new(0.0, half, 0.0),
            normal: Vector3::new(0.0, 0.0, 1.0),
        },
        extrusion: depth,
        rate: StreamRate::ParticlesPerSecond(rate),
        velocity: Vector3::new(0.0, 0.0, velocity),
        distribution: SizeDistribution::Discrete {
            classes: vec![SizeClass {
                radius: R,
                material: MaterialId(0),
                fraction: 1.0,
            }],
            by: FractionBasis::Number,
        },
        seed: 11,
        start: 0.0,
        end,
        max_attempts_per_particle: 200,
        batch_interval: None,
    }
}

/// A simulation of the `particles` and `walls` at step 1e-5 s under `gravity` [m/s²].
fn simulation(particles: Particles, walls: WallSet, gravity: f64) -> Simulation {
    let cfg = SimulationConfig {
        time_step: 1e-5,
        gravity: Vector3::new(0.0, 0.0, -gravity),
        skin: None,
        max_radius: Some(R),
    };
    let mat = single_material(1e8, 0.3, 2500.0, 0.5, 0.5);
    Simulation::build(cfg, ContactChoice::default(), mat, particles, walls).unwrap()
}

/// Runs `steps` steps, inserting from `stream` after each step; returns the inserted count.
fn feed(sim: &mut Simulation, stream: &mut Stream, steps: usize) -> usize {
    let shapes: Vec<WallShape> = sim.walls().walls.iter().map(|w| w.shape).collect();
    let mut inserted = 0;
    for _ in 0..steps {
        sim.step().unwrap();
        if stream.due(sim.time()) > 0 || stream.backlog() > 0 {
            let p = sim.particles();
            let report = stream.insert_step(
                sim.time(),
                &p.position,
                &p.radius,
                Boundaries {
                    shapes: &shapes,
                    meshes: &[],
                },
            );
            inserted += report.particles.len();
            sim.insert(&report.particles).unwrap();
        }
    }
    inserted
}

#[test]
fn a_stream_into_a_still_cloud_rebuilds_only_for_close_arrivals() {
    // 300 spheres at rest in 1 m³ without gravity: one per 10 steps, so one per insertion
    let mut stream = Stream::new(
        stream_spec(0.5, 0.0, 1.0, 10_000.0, 0.03, 0.0),
        &single_material(1e8, 0.3, 2500.0, 0.5, 0.5),
    )
    .unwrap();
    let mut sim = simulation(Particles::default(), WallSet::default(), 0.0);
    let n = feed(&mut sim, &mut stream, 3_000);
    assert_eq!(n, 300, "all fit");
    // nothing moves, so the final positions are the insertion positions; by id = in order
    let p = sim.particles();
    let mut at: Vec<(u32, Vector3<f64>)> = (0..p.len()).map(|k| (p.id[k], p.position[k])).collect();
    at.sort_by_key(|a| a.0);
    let skin = 0.4 * R; // the default skin, 0.4 r_max
    let close = (1..n)
        .filter(|&k| (0..k).any(|j| (at[k].1 - at[j].1).norm() < 2.0 * R + skin))
        .count();
    // the build (no particles), the first insertion (nothing listed yet), the close arrivals
    let expected = 2 + close as u64;
    println!(
        "{n} inserted, {close} within the skin of an earlier one, {} rebuilds",
        sim.neighbor_builds()
    );
    assert_eq!(sim.neighbor_builds(), expected);
    // about n²/2 × (4/3)π(2R + skin)³ / 1 m³ ≈ 2.6 close arrivals
    assert!(
        expected <= n as u64 / 20,
        "{expected} rebuilds for {n} insertions"
    );
}

#[test]
fn a_joined_sphere_meets_the_sphere_in_its_path() {
    let speed = 1.0;
    let start = |with_newcomer: bool| {
        let mut p = Particles::default();
        let mat = single_material(1e8, 0.3, 2500.0, 0.5, 0.5);
        p.push(Vector3::zeros(), Vector3::zeros(), R, MaterialId(0), &mat);
        if with_newcomer {
            p.push(
                Vector3::new(0.0, 0.0, 0.1),
                Vector3::new(0.0, 0.0, -speed),
                R,
                MaterialId(0),
                &mat,
            );
        }
        simulation(p, WallSet::default(), 0.0)
    };
    // joined: the newcomer arrives 0.1 m away (beyond the skin) after 100 steps
    let mut joined = start(false);
    joined.run_steps(100).unwrap();
    let builds = joined.neighbor_builds();
    joined
        .insert(&[Template {
            position: Vector3::new(0.0, 0.0, 0.1),
            velocity: Vector3::new(0.0, 0.0, -speed),
            radius: R,
            material: MaterialId(0),
        }])
        .unwrap();
    assert_eq!(joined.neighbor_builds(), builds, "joined without a rebuild");
    let mut together = start(true);
    // 0.08 m to close at 1 m/s, then a contact of about 0.1 ms: done by 0.1 s
    joined.run_steps(10_000).unwrap();
    together.run_steps(10_000).unwrap();
    let vz = |sim: &Simulation| {
        let p = sim.particles();
        let mut v: Vec<(u32, f64)> = (0..p.len()).map(|k| (p.id[k], p.velocity[k].z)).collect();
        v.sort_by_key(|a| a.0);
        [v[0].1, v[1].1]
    };
    let (a, b) = (vz(&joined), vz(&together));
    println!("joined {a:?}, built together {b:?}");
    for k in 0..2 {
        assert!((a[k] - b[k]).abs() < 1e-9 * speed, "{a:?} vs {b:?}");
    }
    // equal masses, e = 0.5: the struck sphere leaves at −(1 + e)/2 v, the other at
    // −(1 − e)/2 v; the lagged damping of the default gives e within 2 % at t_c/50 and finer
    let e = (a[1] - a[0]) / speed;
    assert!((e - 0.5).abs() < 0.01, "restitution {e}");
    assert!((a[0] + a[1] + speed).abs() < 1e-12, "momentum {a:?}");
}

#[test]
fn a_stream_onto_a_floor_is_bitwise_identical_with_one_and_two_threads() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut walls = WallSet::default();
            walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 0, false));
            let mut sim = simulation(Particles::default(), walls, 9.81);
            let mut stream = Stream::new(
                stream_spec(0.1, 0.05, 0.03, 4_000.0, 0.01, -1.0),
                &single_material(1e8, 0.3, 2500.0, 0.5, 0.5),
            )
            .unwrap();
            // 40 spheres over the first 1000 steps, all on the floor by step 2000
            let n = feed(&mut sim, &mut stream, 2_000);
            let p = sim.particles();
            let mut state: Vec<(u32, [u64; 6])> = (0..p.len())
                .map(|k| {
                    let (x, v) = (p.position[k], p.velocity[k]);
                    (p.id[k], [x.x, x.y, x.z, v.x, v.y, v.z].map(f64::to_bits))
                })
                .collect();
            state.sort_by_key(|s| s.0);
            (
                n,
                state,
                sim.neighbor_builds(),
                sim.energy().total().to_bits(),
            )
        })
    };
    let (one, two) = (run(1), run(2));
    println!("{} inserted, {} rebuilds", one.0, one.2);
    assert_eq!(one.0, 40, "all fit");
    // the old rule (a rebuild per insertion) alone would give 41 builds
    assert!(
        one.2 > 2 && one.2 < 41,
        "{} rebuilds: joins and rebuilds both",
        one.2
    );
    assert_eq!(one, two);
}

#[test]
fn a_batched_stream_places_each_interval_at_its_start() {
    let mut spec = stream_spec(0.5, 0.0, 1.0, 1000.0, 0.035, 0.0);
    spec.batch_interval = Some(0.01);
    let mut s = Stream::new(spec, &single_material(1e8, 0.3, 2500.0, 0.5, 0.5)).unwrap();
    // 1000 per second in batches of 0.01 s: 10 at 0, 0.01 and 0.02, and the 5 due by the end
    // 0.035 s at 0.03
    assert_eq!(s.next_due_time(), 0.0);
    assert_eq!(s.due(0.0), 10);
    assert_eq!(s.due(0.0099), 0);
    assert!((s.next_due_time() - 0.01).abs() < 1e-15);
    // a run's time a rounding short of the batch still takes it
    assert_eq!(s.due(0.01 - 1e-15), 10);
    assert_eq!(s.due(0.025), 10);
    assert!((s.next_due_time() - 0.03).abs() < 1e-15);
    assert_eq!(s.due(0.031), 5);
    assert_eq!(s.next_due_time(), f64::INFINITY);
    assert_eq!(s.due(1.0), 0);
}
