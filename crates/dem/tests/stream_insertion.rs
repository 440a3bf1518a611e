//! A stream (issue 3 item 5) feeding a running simulation: particles enter through a
//! rectangular face at the stream's rate (1000 per second over 0.1 s gives exactly 100: the
//! count is taken from rate × elapsed time, not summed per step, and all fit), with the
//! stream velocity, none overlapping another by more than the contact scale on insertion, and
//! the same seed gives the same run bit for bit.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::insertion::{
    Boundaries, InsertionFace, SizeDistribution, Stream, StreamRate, StreamSpec,
};
use tephra_dem::prelude::*;
use tephra_dem::walls::WallShape;

fn run(seed: u64) -> (usize, Vec<[u64; 3]>, usize) {
    let mat = single_material(1e7, 0.3, 2500.0, 0.5, 0.5);
    let mut walls = WallSet::default();
    walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 0, false));
    let spec = StreamSpec {
        face: InsertionFace::Rectangle {
            center: Vector3::new(0.0, 0.0, 0.2),
            u: Vector3::new(0.05, 0.0, 0.0),
            v: Vector3::new(0.0, 0.05, 0.0),
            normal: Vector3::new(0.0, 0.0, -1.0),
        },
        extrusion: 0.02,
        rate: StreamRate::ParticlesPerSecond(1000.0),
        velocity: Vector3::new(0.0, 0.0, -1.0),
        distribution: SizeDistribution::Uniform {
            min: 0.0015,
            max: 0.002,
            material: MaterialId(0),
        },
        seed,
        start: 0.0,
        end: 0.1,
        max_attempts_per_particle: 200,
        batch_interval: None,
    };
    let mut stream = Stream::new(spec, &mat).unwrap();
    let cfg = SimulationConfig {
        time_step: 2e-5,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        skin: None,
        max_radius: Some(0.002),
    };
    let mut sim = Simulation::build(
        cfg,
        ContactChoice::default(),
        mat,
        Particles::default(),
        walls,
    )
    .unwrap();
    let shapes: Vec<WallShape> = sim.walls().walls.iter().map(|w| w.shape).collect();
    let mut max_overlap_at_insertion: f64 = 0.0;
    for _ in 0..7_500 {
        sim.step().unwrap();
        if stream.due(sim.time()) > 0 {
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
            for t in &report.particles {
                for k in 0..p.len() {
                    let gap = (t.position - p.position[k]).norm() - t.radius - p.radius[k];
                    max_overlap_at_insertion = max_overlap_at_insertion.max(-gap);
                }
                assert_eq!(t.velocity, Vector3::new(0.0, 0.0, -1.0));
            }
            sim.insert(&report.particles).unwrap();
        }
    }
    assert!(
        max_overlap_at_insertion <= 0.0,
        "inserted into an overlap of {max_overlap_at_insertion}"
    );
    let p = sim.particles();
    let mut state: Vec<(u32, [u64; 3])> = (0..p.len())
        .map(|k| {
            (
                p.id[k],
                [
                    p.position[k].x.to_bits(),
                    p.position[k].y.to_bits(),
                    p.position[k].z.to_bits(),
                ],
            )
        })
        .collect();
    state.sort_by_key(|s| s.0);
    (
        p.len(),
        state.into_iter().map(|s| s.1).collect(),
        stream.backlog(),
    )
}

#[test]
fn stream_feeds_the_simulation_at_its_rate() {
    let (n, a, backlog) = run(5);
    println!("inserted {n} particles, backlog {backlog}");
    assert!(n == 100 && backlog == 0, "{n} {backlog}");
    let (_, b, _) = run(5);
    assert_eq!(a, b, "same seed, same run");
    let (_, c, _) = run(6);
    assert_ne!(a, c, "another seed, another run");
}
