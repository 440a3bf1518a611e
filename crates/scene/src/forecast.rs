//! What a run will cost, known before it starts (`tephra check`): the particles it will
//! hold (a stream's included), its memory, and its run time from a short timed probe of the
//! scene's first steps.
use crate::coupled::CoupledPlate;
use crate::dem_run::{Dem, DemRun};
use crate::driver::Stepped;
use crate::run::RunError;
use crate::scene::Scene;
use std::time::Instant;
use tephra_dem::insertion::Stream;

/// Peak resident memory per particle of the simulation \[B\]: the growth of the peak RSS
/// of `examples/settle_box.yaml` (50 steps, energy ledger on, `output.vtk: false`) from 2016
/// to 20 160 and 40 320 spheres (a taller lattice) was 405 and 400 B per particle, measured on
/// 2026-12-24 with `/usr/bin/time -v`; the settled-bed benchmark's 411–428 B (more contacts,
/// docs/benchmarks.md) sets the value. A coupled plate's own memory is not counted.
pub const BYTES_PER_PARTICLE: usize = 420;

/// Further peak memory per particle of writing `.vtp` frames \[B\]: the same runs with
/// `output.vtk: true` grew by 1278 and 1220 B per particle, 850 more than without.
pub const VTK_BYTES_PER_PARTICLE: usize = 850;

/// The particles a scene will hold.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExpectedParticles {
    /// Placed at load time (lattices, lists, CSV files and packs).
    pub initial: usize,
    /// Each stream's (in the order of [`Scene::streams`]): the particles it makes due by its
    /// end, drawn from its own size sequence (exact for a particle rate, to within one
    /// particle for a mass rate).
    pub streams: Vec<usize>,
}

impl ExpectedParticles {
    /// The scene's: its initial particles and what each stream will make due.
    pub fn of(scene: &Scene) -> Self {
        let streams = scene
            .streams
            .iter()
            .map(|s| {
                Stream::new(s.spec.clone(), &scene.materials)
                    .map_or(0, |mut stream| stream.due(s.spec.end.min(scene.duration)))
            })
            .collect();
        ExpectedParticles {
            initial: scene.particles.len(),
            streams,
        }
    }

    /// All the particles at the end, if every stream inserts what it makes due.
    pub fn total(&self) -> usize {
        self.initial + self.streams.iter().sum::<usize>()
    }

    /// Memory estimate of `scene`'s run at its end \[B\]: [`BYTES_PER_PARTICLE`] (plus
    /// [`VTK_BYTES_PER_PARTICLE`] with `output.vtk`) × [`total`](Self::total).
    pub fn memory_bytes(&self, scene: &Scene) -> usize {
        self.bytes_per_particle(scene) * self.total()
    }

    /// The bytes per particle [`memory_bytes`](Self::memory_bytes) counts for `scene`.
    pub fn bytes_per_particle(&self, scene: &Scene) -> usize {
        BYTES_PER_PARTICLE
            + if scene.output.vtk {
                VTK_BYTES_PER_PARTICLE
            } else {
                0
            }
    }

    /// Σ over the steps of the particles present: each initial particle every step, each
    /// streamed one from the middle of its stream's insertion interval on.
    pub fn particle_steps(&self, scene: &Scene) -> f64 {
        let steps = scene.step_count() as f64;
        let dt = scene.time_step.step;
        let streamed: f64 = scene
            .streams
            .iter()
            .zip(&self.streams)
            .map(|(s, &n)| {
                let mid = 0.5 * (s.spec.start + s.spec.end.min(scene.duration));
                n as f64 * ((scene.duration - mid) / dt).max(0.0)
            })
            .sum();
        self.initial as f64 * steps + streamed
    }
}

/// A short timed run of a scene's first steps, its outputs left out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// Steps taken.
    pub steps: u64,
    /// Σ over them of the particles present.
    pub particle_steps: u64,
    /// Wall-clock time of the steps, the first neighbour build included \[s\].
    pub seconds: f64,
    /// Worker threads, as the run will use them.
    pub threads: usize,
}

impl Probe {
    /// Runs `scene` (on `plate`, coupled, if given) for `max_steps` steps or until
    /// `max_seconds` of wall clock have passed, whichever comes first, on the scene's
    /// threads (`threads` overrides them, as `tephra run --threads` does).
    pub fn run(
        scene: &Scene,
        plate: Option<CoupledPlate>,
        threads: Option<usize>,
        max_steps: u64,
        max_seconds: f64,
    ) -> Result<Probe, RunError> {
        let (pool, threads) = crate::run::worker_pool(threads.or(scene.threads))?;
        let max_steps = max_steps.min(scene.step_count());
        pool.install(|| match plate {
            None => probe(scene, scene.build_simulation()?, max_steps, max_seconds),
            Some(p) => {
                let coupling = crate::coupled_run::build_coupling(scene, p)?;
                probe(scene, coupling, max_steps, max_seconds)
            }
        })
        .map(|(steps, particle_steps, seconds)| Probe {
            steps,
            particle_steps,
            seconds,
            threads,
        })
    }

    /// Particle-steps per wall-clock second; `None` if the probe held no particle.
    pub fn rate(&self) -> Option<f64> {
        (self.particle_steps > 0).then(|| self.particle_steps as f64 / self.seconds.max(1e-9))
    }

    /// The run time of `expected` particle-steps at the probe's rate \[s\]: the run's cost
    /// taken as proportional to its particle-steps (the neighbour search and contacts), at
    /// the density of contacts of the scene's first steps.
    pub fn run_seconds(&self, expected_particle_steps: f64) -> Option<f64> {
        self.rate().map(|r| expected_particle_steps / r)
    }
}

/// Steps `engine` (built from `scene`) through the run loop's insertion for up to
/// `max_steps` steps or `max_seconds`; returns steps, particle-steps and seconds.
fn probe<D: Dem>(
    scene: &Scene,
    engine: D,
    max_steps: u64,
    max_seconds: f64,
) -> Result<(u64, u64, f64), RunError> {
    let start = Instant::now();
    let mut run = DemRun::new(scene, engine, start)?;
    while run.steps() < max_steps && start.elapsed().as_secs_f64() < max_seconds {
        let n = run
            .steps_to_event()
            .clamp(1, max_steps - run.steps())
            .min(10);
        run.advance(n)?;
    }
    Ok((
        run.steps(),
        run.particle_steps,
        start.elapsed().as_secs_f64(),
    ))
}
