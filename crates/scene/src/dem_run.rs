//! The DEM as the run loop steps it, alone or coupled to a plate: the engine, its stream
//! sources and the counts the summary reports.
use crate::driver::Stepped;
use crate::run::RunError;
use crate::scene::Scene;
use std::time::Instant;
use tephra_dem::insertion::{Boundaries, Stream, Template};
use tephra_dem::particles::{mass_coefficient, sphere_mass};
use tephra_dem::prelude::*;
use tephra_dem::walls::WallShape;
use tephra_io::checkpoint::{CheckpointError, StateReader, StateWriter};

/// What steps the particles: the DEM [`Simulation`] alone, or a coupling that owns one.
pub(crate) trait Dem {
    /// The DEM simulation.
    fn simulation(&self) -> &Simulation;
    /// Inserts particles between steps.
    fn insert(&mut self, templates: &[Template]) -> Result<(), DemError>;
    /// Advances `n` steps.
    fn run_steps(&mut self, n: u64) -> Result<(), RunError>;
    /// Appends the engine's complete state to a checkpoint section.
    fn save_state(&self, w: &mut StateWriter);
    /// Restores the state written by [`Dem::save_state`] into this engine, built from the
    /// same scene.
    fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError>;
}

impl Dem for Simulation {
    fn simulation(&self) -> &Simulation {
        self
    }

    fn insert(&mut self, templates: &[Template]) -> Result<(), DemError> {
        Simulation::insert(self, templates)
    }

    fn run_steps(&mut self, n: u64) -> Result<(), RunError> {
        Ok(Simulation::run_steps(self, n)?)
    }

    fn save_state(&self, w: &mut StateWriter) {
        Simulation::save_state(self, w);
    }

    fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        Simulation::restore_state(self, r)
    }
}

/// The DEM as the run loop steps it: the simulation and its stream sources.
pub(crate) struct DemRun<'s, D> {
    scene: &'s Scene,
    /// The DEM, alone or coupled.
    pub(crate) engine: D,
    pub(crate) streams: Vec<Stream>,
    /// Per stream: the last shortfall reason.
    pub(crate) reasons: Vec<Option<String>>,
    /// The plane and cylinder walls' shapes, which insertion keeps clear of.
    shapes: Vec<WallShape>,
    /// Kinetic plus potential energy the streams brought in \[J\].
    pub(crate) inserted_energy: f64,
    /// Σ over the steps of the particles present.
    pub(crate) particle_steps: u64,
    /// When this process started the run.
    started: Instant,
    /// Wall-clock time of the processes that ran it before a resume \[s\].
    earlier_seconds: f64,
}

impl<'s, D: Dem> DemRun<'s, D> {
    /// The run of `engine`, built from `scene`, with the scene's streams; its wall clock
    /// counts from `started`.
    pub(crate) fn new(scene: &'s Scene, engine: D, started: Instant) -> Result<Self, DemError> {
        let streams = scene
            .streams
            .iter()
            .map(|s| Stream::new(s.spec.clone(), &scene.materials))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(DemRun {
            scene,
            reasons: vec![None; streams.len()],
            shapes: engine
                .simulation()
                .walls()
                .walls
                .iter()
                .map(|w| w.shape)
                .collect(),
            engine,
            streams,
            inserted_energy: 0.0,
            particle_steps: 0,
            started,
            earlier_seconds: 0.0,
        })
    }

    /// Wall-clock time of the run so far, the processes before a resume included \[s\].
    pub(crate) fn wall_clock_seconds(&self) -> f64 {
        self.earlier_seconds + self.started.elapsed().as_secs_f64()
    }

    /// Appends the run's state to a checkpoint section: the engine's, every stream's, the
    /// last shortfall reasons, the counters and the wall clock so far.
    pub(crate) fn save_state(&self, w: &mut StateWriter) {
        self.engine.save_state(w);
        w.len(self.streams.len());
        for (stream, reason) in self.streams.iter().zip(&self.reasons) {
            stream.save_state(w);
            w.str(reason.as_deref().unwrap_or(""));
        }
        w.f64(self.inserted_energy);
        w.u64(self.particle_steps);
        w.f64(self.wall_clock_seconds());
    }

    /// Restores the state written by [`DemRun::save_state`] into this run, built from the
    /// same scene.
    pub(crate) fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        self.engine.restore_state(r)?;
        r.len_eq(1, self.streams.len(), "streams")?;
        for (stream, reason) in self.streams.iter_mut().zip(&mut self.reasons) {
            stream.restore_state(r)?;
            let text = r.str()?;
            *reason = (!text.is_empty()).then_some(text);
        }
        self.inserted_energy = r.f64()?;
        self.particle_steps = r.u64()?;
        self.earlier_seconds = r.f64()?;
        Ok(())
    }

    /// Inserts the particles the streams have due at the current time.
    fn insert_due(&mut self) -> Result<(), RunError> {
        let (scene, t) = (self.scene, self.engine.simulation().time());
        for (k, stream) in self.streams.iter_mut().enumerate() {
            if stream.due(t) == 0 && stream.backlog() == 0 {
                continue;
            }
            let sim = self.engine.simulation();
            let p = sim.particles();
            let meshes: Vec<&tephra_dem::mesh::TriangleMesh> =
                sim.walls().meshes.iter().map(|m| &m.mesh).collect();
            let boundaries = Boundaries {
                shapes: &self.shapes,
                meshes: &meshes,
            };
            let report = stream.insert_step(t, &p.position, &p.radius, boundaries);
            if report.shortfall_reason.is_some() {
                self.reasons[k] = report.shortfall_reason;
            }
            let kept = report.particles;
            if !kept.is_empty() {
                let g = scene.config.gravity;
                self.inserted_energy += kept
                    .iter()
                    .map(|t| {
                        let density = scene.materials.material(t.material).density;
                        // the particle's own mass, as the simulation forms it
                        let m = sphere_mass(mass_coefficient(density), t.radius);
                        0.5 * m * t.velocity.norm_squared() - m * g.dot(&t.position)
                    })
                    .sum::<f64>();
                // name the source: the engine knows only the particles of this call
                self.engine.insert(&kept).map_err(|e| match e {
                    DemError::InvalidParameter(reason) => {
                        DemError::InvalidParameter(format!("{}: {reason}", scene.streams[k].label))
                    }
                    e => e,
                })?;
            }
        }
        Ok(())
    }
}

impl<D: Dem> Stepped for DemRun<'_, D> {
    type Failure = RunError;

    fn steps(&self) -> u64 {
        self.engine.simulation().steps()
    }

    fn time(&self) -> f64 {
        self.engine.simulation().time()
    }

    fn steps_to_event(&mut self) -> u64 {
        let dt = self.scene.time_step.step;
        let now = self.engine.simulation().time();
        let to_time = |t: f64| ((t - now) / dt).floor().max(0.0) as u64;
        self.streams
            .iter_mut()
            .map(|s| {
                if s.backlog() > 0 {
                    1
                } else {
                    to_time(s.next_due_time()).saturating_sub(1)
                }
            })
            .fold(u64::MAX, u64::min)
    }

    /// Runs the `n` steps in one call, so that the engine fuses each step's correction with
    /// the next step's drift; no particle joins within them: each moves the particles
    /// present now.
    fn advance(&mut self, n: u64) -> Result<(), RunError> {
        let sim = self.engine.simulation();
        let (before, present) = (sim.steps(), sim.particles().len() as u64);
        let stepped = self.engine.run_steps(n);
        self.particle_steps += present * (self.engine.simulation().steps() - before);
        stepped?;
        self.insert_due()
    }
}
