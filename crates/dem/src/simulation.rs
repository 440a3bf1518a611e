//! The DEM pipeline: one velocity-Verlet step with forces resolved within the step.
//!
//! One step (design.md): drift and predict (v½ = v + Δt/2 a, x += Δt v½, v ← v½ + Δt/2 a₃₂,
//! with a₃₂ the acceleration rounded to single precision), rebuild the neighbour list if any
//! particle moved more than the skin allows, evaluate pair then wall contacts at the new
//! positions with the predicted velocities, then correct the velocities with the new forces
//! (v ← v + Δt/2 (a_new − a₃₂) = v½ + Δt/2 a_new). The half steps make the scheme the usual
//! velocity Verlet, in full precision; the prediction makes the damping force centred in time.
//! Keeping the last force only in single precision, for the prediction, lets the force and
//! torque arrays be the accumulators of the evaluation: 24 bytes per particle less than a
//! double-precision copy of both beside two accumulators.
//!
//! Scheduling: each even slab's task computes its pairs; each odd slab's task computes its
//! pairs, the plane and cylinder wall contacts of the particles it completed, and integrates
//! them (`integrator.rs`), the correction of this step fused with the drift of the next. Each
//! colour runs as one contiguous run of slabs per thread, the runs of about equal work. An odd
//! slab's task starts as soon as the two even slabs' tasks beside it are done, so that a step
//! has one fork–join and a thread that has finished its even slabs goes on without waiting
//! for the others; with mesh walls, whose contacts run between the colours, a step has two.
//!
//! Where to read: the step is `Engine::run` here (`prepare_step`, which moves the mesh walls
//! and rebuilds the neighbour list, then `contacts`); `simulation/pair_colours.rs` builds the
//! colour tasks and hands them to the scheduler (`schedule.rs`, `map_balanced`);
//! `simulation/wall_contacts.rs` evaluates the plane and cylinder walls per particle range and
//! the mesh walls between the colours (`mesh_forces`: a deformable wall driven by
//! [`Simulation::drive_mesh_wall`] is one of these, its per-triangle ledger and contact log
//! filled there) and books the wall ledgers; `simulation/build.rs` checks the inputs and
//! dispatches the sub-model choice to types; `simulation/diagnosis.rs` explains a blow-up.
use crate::checkpoint::{CheckpointError, StateReader, StateWriter};
use crate::contact::{
    CohesionModel, ContactChoice, ContactEnergy, ContactHistory, ContactLaw, Hertz, Hooke,
    LawHistory, NormalChoice, NormalModel, PairCoefficients, PairTable, RollingModel,
    TangentialModel,
};
use crate::diagnostics::{rayleigh_time, EnergyLedger};
use crate::error::DemError;
use crate::insertion::Template;
use crate::integrator::{LedgerForces, ParticleRange, RangeOutcome, Update};
use crate::materials::MaterialTable;
use crate::neighbor::{NeighborList, WallCandidates};
use crate::particles::Particles;
use crate::walls::{MeshMotion, WallImpulse, WallSet, WallShape};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::panic::{self, AssertUnwindSafe};

mod build;
mod checkpoint;
mod diagnosis;
mod domain;
mod pair_colours;
mod wall_contacts;

pub(crate) use crate::limits::Deepest;
pub use crate::limits::{Left, Limits, OVERLAP_LIMIT};
use build::{with_tangential, Parts};
use pair_colours::{ColourResults, Colours};
use wall_contacts::{CarriedSlots, MeshCandidates, MeshContactOut, MAX_MESH_CONTACTS};

type V3 = Vector3<f64>;

/// Parameters of a DEM run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationConfig {
    /// Time step Δt [s]. Default 1e-6.
    pub time_step: f64,
    /// Gravitational acceleration [m/s²]. Default (0, 0, −9.81).
    pub gravity: V3,
    /// Verlet skin [m]; `None` takes 0.4 × the largest radius.
    pub skin: Option<f64>,
    /// Largest particle radius the run will hold, inserted particles included [m]; `None`
    /// takes the largest initial radius.
    pub max_radius: Option<f64>,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        SimulationConfig {
            time_step: 1e-6,
            gravity: V3::new(0.0, 0.0, -9.81),
            skin: None,
            max_radius: None,
        }
    }
}

/// A DEM simulation whose inner loop is monomorphised over the contact sub-models that the
/// scene chose (a model the scene does not name costs nothing).
pub struct Simulation {
    engine: Box<dyn Engine>,
    /// The error of a task that panicked: the state is that of a step left half done, so the
    /// simulation refuses to go on.
    panicked: Option<DemError>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("particles", &self.particles().len())
            .field("time", &self.time())
            .finish()
    }
}

trait Engine: Send {
    fn run(&mut self, n: u64) -> Result<(), DemError>;
    fn particles(&self) -> &Particles;
    fn walls(&self) -> &WallSet;
    fn energy(&self) -> EnergyLedger;
    fn time(&self) -> f64;
    fn steps(&self) -> u64;
    fn neighbor_builds(&self) -> u64;
    fn pair_count(&self) -> usize;
    fn insert(&mut self, templates: &[Template]) -> Result<(), DemError>;
    fn time_step(&self) -> f64;
    fn set_limits(&mut self, limits: Limits) -> Result<(), DemError>;
    fn deepest_fraction(&self) -> f64;
    fn left_domain(&self) -> &[Left];
    fn drive_mesh_wall(&mut self, m: usize, x: &[V3], v: &[V3]) -> Result<(), DemError>;
    fn apply_wall_impulses(&mut self, m: usize, impulses: &[WallImpulse]) -> Result<f64, DemError>;
    fn save_state(&self, w: &mut StateWriter);
    fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError>;
    /// Test hook: the first-colour pair task `task` panics when step `step` evaluates its
    /// contacts.
    #[cfg(test)]
    fn inject_panic(&mut self, step: u64, task: usize);
}

impl Simulation {
    /// Builds a simulation from its parts, validating materials, pairs and the step, and
    /// evaluates the initial forces.
    pub fn build(
        config: SimulationConfig,
        choice: ContactChoice,
        materials: MaterialTable,
        mut particles: Particles,
        walls: WallSet,
    ) -> Result<Self, DemError> {
        // the masses follow from the densities of the simulation's materials
        particles.set_mass_coefficients(&materials);
        // the initial forces are evaluated here, by the same tasks as a step's
        match panic::catch_unwind(AssertUnwindSafe(|| {
            Self::build_engine(config, choice, materials, particles, walls)
        })) {
            Ok(engine) => Ok(Simulation {
                engine: engine?,
                panicked: None,
            }),
            Err(payload) => Err(panicked(0, payload)),
        }
    }

    /// The engine of [`Simulation::build`], monomorphised over the scene's sub-models.
    fn build_engine(
        config: SimulationConfig,
        choice: ContactChoice,
        materials: MaterialTable,
        particles: Particles,
        walls: WallSet,
    ) -> Result<Box<dyn Engine>, DemError> {
        let parts = Parts {
            config,
            choice,
            materials,
            particles,
            walls,
        };
        Ok(match choice.normal {
            NormalChoice::Hertz => with_tangential(
                Hertz {
                    no_attraction: choice.no_attraction,
                },
                parts,
            )?,
            NormalChoice::Hooke {
                characteristic_velocity,
            } => {
                if !(characteristic_velocity.is_finite() && characteristic_velocity > 0.0) {
                    return Err(DemError::InvalidParameter(
                        "Hooke's characteristic velocity must be positive".into(),
                    ));
                }
                let hooke = Hooke {
                    characteristic_velocity,
                    no_attraction: choice.no_attraction,
                };
                with_tangential(hooke, parts)?
            }
        })
    }

    /// Runs `f` on the engine; a panic in it (a defect of tephra, in whichever task of the
    /// step) becomes [`DemError::Panicked`], which every later call returns too.
    fn guarded(
        &mut self,
        f: impl FnOnce(&mut dyn Engine) -> Result<(), DemError>,
    ) -> Result<(), DemError> {
        if let Some(e) = &self.panicked {
            return Err(e.clone());
        }
        let engine = &mut *self.engine;
        // unwind safety: after a panic the engine is only read for its step count, and the
        // simulation refuses every later step
        match panic::catch_unwind(AssertUnwindSafe(|| f(&mut *engine))) {
            Ok(result) => result,
            Err(payload) => {
                let e = panicked(self.engine.steps(), payload);
                self.panicked = Some(e.clone());
                Err(e)
            }
        }
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), DemError> {
        self.guarded(|e| e.run(1))
    }

    /// Advances `n` time steps.
    pub fn run_steps(&mut self, n: u64) -> Result<(), DemError> {
        self.guarded(|e| e.run(n))
    }

    /// The particles (index order may change at neighbour rebuilds; use `id`).
    pub fn particles(&self) -> &Particles {
        self.engine.particles()
    }

    /// The walls with their impulse ledgers.
    pub fn walls(&self) -> &WallSet {
        self.engine.walls()
    }

    /// The energy ledger at the current time (without the ledger,
    /// [`ContactChoice::no_energy_ledger`], only its kinetic and potential terms; the contact
    /// terms are zero).
    pub fn energy(&self) -> EnergyLedger {
        self.engine.energy()
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.engine.time()
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.engine.steps()
    }

    /// Neighbour-list rebuilds so far.
    pub fn neighbor_builds(&self) -> u64 {
        self.engine.neighbor_builds()
    }

    /// Pairs in the half neighbour list.
    pub fn pair_count(&self) -> usize {
        self.engine.pair_count()
    }

    /// Adds particles (from [`crate::insertion`]) at the current time; they get the next ids
    /// and the neighbour list is rebuilt.
    pub fn insert(&mut self, templates: &[Template]) -> Result<(), DemError> {
        self.guarded(|e| e.insert(templates))
    }

    /// Time step Δt [s].
    pub fn time_step(&self) -> f64 {
        self.engine.time_step()
    }

    /// Sets what stops the run from the next step on (the largest overlap, the domain) and
    /// checks the current overlaps against it: an error names the deepest contact.
    pub fn set_limits(&mut self, limits: Limits) -> Result<(), DemError> {
        if !(limits.max_overlap.is_finite() && limits.max_overlap > 0.0) {
            return Err(DemError::InvalidParameter(format!(
                "the largest overlap must be a positive fraction of the radius, got {}",
                limits.max_overlap
            )));
        }
        self.guarded(|e| e.set_limits(limits))
    }

    /// The largest (overlap + the step's reach) / smaller radius of any contact at any
    /// evaluation so far [-]: the quantity [`Limits::max_overlap`] bounds.
    pub fn max_overlap_fraction(&self) -> f64 {
        self.engine.deepest_fraction()
    }

    /// The particles removed so far on leaving the domain ([`Limits::domain`]).
    pub fn left_domain(&self) -> &[Left] {
        self.engine.left_domain()
    }

    /// Moves the vertices of mesh wall `wall` (index in [`WallSet::meshes`], a wall with
    /// [`crate::walls::MeshMotion::Static`] motion) to `positions` [m] with `velocities`
    /// [m/s], for the next step's contacts (a surface driven from outside, such as a
    /// finite-element plate); the neighbour list follows. On error the wall is unchanged.
    pub fn drive_mesh_wall(
        &mut self,
        wall: usize,
        positions: &[V3],
        velocities: &[V3],
    ) -> Result<(), DemError> {
        self.engine.drive_mesh_wall(wall, positions, velocities)
    }

    /// Gives particles the `impulses` [N s] of the structure behind mesh wall `wall` between
    /// two steps (the wall side of the normal dashpots of a deformable plate,
    /// [`MeshWall::with_structure_dashpot`](crate::walls::MeshWall::with_structure_dashpot)):
    /// each particle's velocity changes by impulse/mass, the wall's triangles book the
    /// opposite impulses and the wall work books the particles' kinetic energy change, which
    /// this returns [J]. An error (no such wall, a particle or triangle out of range, an
    /// impulse not finite) changes nothing.
    pub fn apply_wall_impulses(
        &mut self,
        wall: usize,
        impulses: &[WallImpulse],
    ) -> Result<f64, DemError> {
        self.engine.apply_wall_impulses(wall, impulses)
    }

    /// Appends the complete state a step changes (particles in index order, neighbour list
    /// and contact histories, wall ledgers and mesh vertices, energy ledger, time and step
    /// count) to a checkpoint section.
    pub fn save_state(&self, w: &mut StateWriter) {
        self.engine.save_state(w);
    }

    /// Restores the state written by [`Simulation::save_state`] into this simulation, built
    /// from the same scene: it then continues bitwise as the saved one. An error (the
    /// section does not fit this scene) leaves the simulation unusable, to be dropped.
    pub fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        self.engine.restore_state(r)
    }
}

/// The error of a task that panicked at step `step` with `payload`.
fn panicked(step: u64, payload: Box<dyn std::any::Any + Send>) -> DemError {
    let message = match payload.downcast::<String>() {
        Ok(s) => *s,
        Err(payload) => match payload.downcast::<&'static str>() {
            Ok(s) => (*s).to_string(),
            Err(_) => "a panic without a message".into(),
        },
    };
    DemError::Panicked { step, message }
}

struct EngineImpl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> {
    law: ContactLaw<N, T, C, R>,
    pairs: PairTable,
    materials: MaterialTable,
    /// Largest radius the grid and mesh indices accept [m].
    max_radius: f64,
    /// `wall_coeffs[w][material]`.
    wall_coeffs: Vec<Vec<PairCoefficients>>,
    particles: Particles,
    walls: WallSet,
    shapes: Vec<WallShape>,
    list: NeighborList<LawHistory<T, R>>,
    /// The material of every particle, if they share one.
    uniform_material: Option<u16>,
    wall_candidates: Vec<WallCandidates<LawHistory<T, R>>>,
    /// Smoothed time of each task [s] (see [`map_balanced`]): of both pair colours in one
    /// region, or with mesh walls of the first and of the second colour.
    colour_cost: [Vec<f64>; 2],
    /// Per particle, with the energy ledger: the non-conservative contact forces of the
    /// evaluation (empty without the ledger).
    ledger_forces: Vec<LedgerForces>,
    /// `mesh_coeffs[m][material]`.
    mesh_coeffs: Vec<Vec<PairCoefficients>>,
    mesh_candidates: Vec<MeshCandidates<LawHistory<T, R>>>,
    mesh_scratch: Vec<Vec<[Option<MeshContactOut>; MAX_MESH_CONTACTS]>>,
    /// Per mesh: force and normal force on each triangle, accumulated during an evaluation.
    mesh_triangle_forces: Vec<(Vec<V3>, Vec<f64>)>,
    /// Distance the wall surfaces may have travelled since the last rebuild [m].
    wall_travel: f64,
    dt: f64,
    gravity: V3,
    time: f64,
    step: u64,
    elastic: f64,
    dissipated_damping: f64,
    dissipated_friction: f64,
    cohesion_potential: f64,
    wall_work: f64,
    /// Power of the moving walls at the last evaluation [W] (booked with trapezoidal weights,
    /// like the wall impulses).
    wall_power: f64,
    /// Power of the mesh walls at this evaluation [W], booked by `commit_walls`.
    mesh_power: f64,
    /// Dissipation rate [W] of the particle side of the normal dashpots of the walls whose
    /// structure integrates the wall side ([`crate::walls::MeshWall::with_structure_dashpot`])
    /// through the wall's normal velocity, at the last evaluation (booked with trapezoidal
    /// weights, like the wall power).
    dashpot_power: f64,
    /// The same at this evaluation, booked by `commit_walls`.
    mesh_dashpot_power: f64,
    /// Largest distance [m] a contact can close within half a step, this step.
    reach: f64,
    /// Largest prescribed wall surface speed [m/s] (driven mesh vertices add theirs each
    /// step).
    wall_speed: f64,
    critical_dt: f64,
    /// Whether the forces see predicted velocities ([`ContactVelocity::Predicted`]).
    predict: bool,
    /// What stops the run ([`Simulation::set_limits`]).
    limits: Limits,
    /// Largest (overlap + reach) / smaller radius of any evaluation so far [-].
    deepest_fraction: f64,
    /// The deepest contact of the last evaluation (`None` once a rebuild has moved the
    /// particles since).
    last_deepest: Option<Deepest>,
    /// The particles removed on leaving the domain, in the order of removal.
    left: Vec<Left>,
    /// Test hook: (step, first-colour pair task) that panics.
    #[cfg(test)]
    injected_panic: Option<(u64, usize)>,
}

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> EngineImpl<N, T, C, R> {
    /// Completes the dissipation of the initial forces, which act over the first half kick
    /// only: the contact law booked their power at the initial velocities for Δt/2, this books
    /// their work through half the kick's velocity change (together exact for a kick, as the
    /// correction makes it for the later steps, [`LedgerForces`]).
    fn book_first_half_kick(&mut self) {
        if !T::LEDGER {
            return;
        }
        let h = 0.5 * self.dt;
        let p = &self.particles;
        let mut e = ContactEnergy::default();
        for (k, ledger) in self.ledger_forces.iter().enumerate() {
            let dv = h / p.mass(k) * p.force[k];
            let dw = h / p.inertia(k) * p.torque[k];
            e += ledger.correction(&p.torque[k], &dv, &dw, 0.5 * h);
        }
        self.dissipated_damping += e.damping;
        self.dissipated_friction += e.friction;
        self.cohesion_potential += e.cohesion;
    }

    fn max_speed(&self) -> f64 {
        self.particles
            .velocity
            .par_iter()
            .map(|v| v.norm_squared())
            .reduce(|| 0.0, f64::max)
            .sqrt()
    }

    fn rebuild(&mut self) {
        self.rebuild_keeping(None);
    }

    /// Rebuilds the neighbour list, first removing the particles whose `keep` entry is false
    /// ([`NeighborList::rebuild_keeping`]); the mesh slots and ledger forces follow.
    fn rebuild_keeping(&mut self, keep: Option<&[bool]>) {
        self.last_deepest = None;
        // mesh contact slots to carry, by particle index before the rebuild's sort
        let carried: Vec<CarriedSlots<LawHistory<T, R>>> = self
            .mesh_candidates
            .iter()
            .map(|c| {
                c.particle
                    .iter()
                    .zip(&c.slots)
                    .filter(|(_, s)| s.iter().any(|slot| !slot.history.is_empty()))
                    .map(|(&i, s)| (i, *s))
                    .collect()
            })
            .collect();
        let new_index = self.list.rebuild_keeping(
            &mut self.particles,
            &self.shapes,
            &mut self.wall_candidates,
            self.reach,
            keep,
        );
        self.wall_travel = 0.0;
        let skin = self.list.skin;
        for ((wall, cand), carried) in self
            .walls
            .meshes
            .iter()
            .zip(&mut self.mesh_candidates)
            .zip(carried)
        {
            let p = &self.particles;
            cand.particle.clear();
            cand.particle.par_extend(
                (0..p.len())
                    .into_par_iter()
                    .map_init(Vec::new, |scratch, i| {
                        wall.mesh
                            .candidates(&p.position[i], p.radius[i] + skin, scratch);
                        (!scratch.is_empty()).then_some(i as u32)
                    })
                    .flatten(),
            );
            cand.slots.clear();
            cand.slots.resize(cand.particle.len(), Default::default());
            for (old, slots) in carried {
                if let Ok(k) = cand.particle.binary_search(&new_index[old as usize]) {
                    cand.slots[k] = slots;
                }
            }
        }
        for (s, c) in self.mesh_scratch.iter_mut().zip(&self.mesh_candidates) {
            s.clear();
            s.resize(c.particle.len(), [None; MAX_MESH_CONTACTS]);
        }
        if T::LEDGER {
            // zero between evaluations, so that the sort need not move them
            self.ledger_forces.clear();
            self.ledger_forces
                .resize(self.particles.len(), LedgerForces::default());
        }
    }

    /// Lists the particles appended since the last rebuild or join: without a rebuild if the
    /// neighbour list can take them ([`NeighborList::join`]), with them as candidates of the
    /// walls and meshes they are within the skin of (appended, so that the candidate lists stay
    /// ascending); else by a rebuild.
    fn join_or_rebuild(&mut self) {
        let listed = self.list.row_start.len().saturating_sub(1);
        let p = &self.particles;
        if !self.list.join(&p.position, &p.radius) {
            self.rebuild();
            return;
        }
        let skin = self.list.skin;
        let within =
            |i: usize, shape: &WallShape| shape.distance(&p.position[i]).0 < p.radius[i] + skin;
        for (shape, cand) in self.shapes.iter().zip(&mut self.wall_candidates) {
            for i in (listed..p.len()).filter(|&i| within(i, shape)) {
                cand.particle.push(i as u32);
                cand.history.push(Default::default());
            }
        }
        let mut scratch = Vec::new();
        for ((wall, cand), s) in self
            .walls
            .meshes
            .iter()
            .zip(&mut self.mesh_candidates)
            .zip(&mut self.mesh_scratch)
        {
            for i in listed..p.len() {
                wall.mesh
                    .candidates(&p.position[i], p.radius[i] + skin, &mut scratch);
                if !scratch.is_empty() {
                    cand.particle.push(i as u32);
                    cand.slots.push(Default::default());
                    s.push([None; MAX_MESH_CONTACTS]);
                }
            }
        }
        if T::LEDGER {
            self.ledger_forces.resize(p.len(), LedgerForces::default());
        }
    }

    /// The particle update `u` on all particles, slab by slab in parallel (see
    /// [`ParticleRange::integrate`]).
    fn integrate(&mut self, u: &Update) -> RangeOutcome {
        let cuts: Vec<usize> = self.list.slab_start.iter().map(|&s| s as usize).collect();
        let (p, reference, ledger) = (
            &mut self.particles,
            &self.list.reference_position,
            &mut self.ledger_forces,
        );
        // merged in range order, so that the booked work is summed in a fixed order
        let outcomes: Vec<RangeOutcome> = ParticleRange::split(p, reference, ledger, &cuts)
            .into_par_iter()
            .map(|mut r| r.integrate(u))
            .collect();
        outcomes
            .into_iter()
            .fold(RangeOutcome::default(), RangeOutcome::merge)
    }

    /// Moves the mesh walls, checks the predicted speed `v_max` [m/s] against the skin,
    /// rebuilds the neighbour list if the particles (largest `displacement` from the reference
    /// positions [m]) or the walls may have left it, and keeps its near tiers valid.
    fn prepare_step(&mut self, v_max: f64, displacement: f64) -> Result<(), DemError> {
        // the prescribed surface speeds, and the driven vertices' speeds of this step (a
        // plate that rang once must not widen every later step's reach)
        let mut wall_speed = self.wall_speed;
        for m in &mut self.walls.meshes {
            m.advance(self.dt);
            self.wall_travel += m.take_travel(self.dt);
            wall_speed = wall_speed.max(m.driven_speed());
        }
        self.reach = (v_max + wall_speed) * self.dt;
        if 2.0 * self.reach >= self.list.skin {
            let i = self
                .particles
                .velocity
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.norm_squared().total_cmp(&b.1.norm_squared()))
                .map_or(0, |(i, _)| i);
            return Err(self.unstable(
                i,
                None,
                0.0,
                &if wall_speed > 0.0 {
                    // the wall that sets the speed: a driven one (a plate) by name
                    let driven = self
                        .walls
                        .meshes
                        .iter()
                        .filter(|m| m.driven_speed() > self.wall_speed)
                        .max_by(|a, b| a.driven_speed().total_cmp(&b.driven_speed()))
                        .map_or("the fastest mesh wall".to_string(), |m| {
                            format!("a vertex of the driven mesh wall `{}`", m.name)
                        });
                    format!(
                        "it moves {:e} m per step and {driven} has moved {:e} m per step: \
                         together more than half the skin {:e} m",
                        v_max * self.dt,
                        wall_speed * self.dt,
                        self.list.skin
                    )
                } else {
                    format!(
                        "it moves {:e} m per step, more than half the skin {:e} m",
                        v_max * self.dt,
                        self.list.skin
                    )
                },
            ));
        }
        let displacement = if self
            .list
            .needs_rebuild(displacement, self.reach, self.wall_travel)
        {
            self.rebuild();
            0.0
        } else {
            displacement
        };
        let p = &self.particles;
        self.list
            .update_near(displacement, self.reach, &p.position, &p.radius);
        Ok(())
    }

    /// Evaluates all contacts into the particles' accumulators (zero on entry) and the wall
    /// ledgers and, with an `update`, integrates every particle as soon as its forces are
    /// complete (the second pair colour). Returns the largest speed [m/s] and displacement
    /// since the last rebuild [m] after the update.
    fn contacts(
        &mut self,
        dt_history: f64,
        update: Option<Update>,
    ) -> Result<(f64, f64), DemError> {
        // mesh contacts run between the colours; without meshes the colours share a region
        let (pairs, (mesh_energy, _)) = if self.walls.meshes.is_empty() {
            let pairs = self.pair_colours(dt_history, update, Colours::Both);
            (pairs, Default::default())
        } else {
            let first = self.pair_colours(dt_history, None, Colours::First).first;
            let mesh = self.mesh_forces(dt_history);
            self.check_overlap(Deepest::deeper(first.1, mesh.1))?;
            let second = self.pair_colours(dt_history, update, Colours::Second);
            (ColourResults { first, ..second }, mesh)
        };
        let (wall_energy, wall_deepest) = self.commit_walls(&pairs.walls, dt_history);
        let deepest = Deepest::deeper(Deepest::deeper(pairs.first.1, pairs.second.1), wall_deepest);
        let outcome = pairs.outcome;
        let energy = {
            let mut e = pairs.first.0;
            e += pairs.second.0;
            e += mesh_energy;
            e += wall_energy;
            e += outcome.work;
            e
        };
        self.elastic = energy.elastic;
        self.dissipated_damping += energy.damping;
        self.dissipated_friction += energy.friction;
        self.cohesion_potential += energy.cohesion;
        self.check_overlap(deepest)?;
        if let Some(i) = outcome.unstable {
            return Err(self.unstable(i, None, 0.0, "velocity is not finite"));
        }
        Ok((outcome.speed2.sqrt(), outcome.displacement))
    }
}

/// An error if `count` particles exceed what the neighbour list can index
/// ([`crate::neighbor::MAX_PARTICLES`]).
fn within_particle_limit(count: usize) -> Result<(), DemError> {
    if count > crate::neighbor::MAX_PARTICLES {
        return Err(DemError::InvalidParameter(format!(
            "{count} particles: the neighbour list indexes at most {}",
            crate::neighbor::MAX_PARTICLES
        )));
    }
    Ok(())
}

/// The material of every particle of `p`, if they share one.
fn uniform_material(p: &Particles) -> Option<u16> {
    let first = p.material.first()?.0;
    p.material.iter().all(|m| m.0 == first).then_some(first)
}

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> Engine
    for EngineImpl<N, T, C, R>
{
    fn run(&mut self, n: u64) -> Result<(), DemError> {
        if n == 0 {
            return Ok(());
        }
        let mut update = Update {
            dt: self.dt,
            gravity: self.gravity,
            correct: false,
            drift: true,
            predict: self.predict,
        };
        let drifted = self.integrate(&update);
        let (mut v_max, mut displacement) = (drifted.speed2.sqrt(), drifted.displacement);
        for k in 0..n {
            self.remove_left()?;
            self.prepare_step(v_max, displacement)?;
            // the correction of this step and the drift of the next in one pass
            update.correct = true;
            update.drift = k + 1 < n;
            (v_max, displacement) = self.contacts(self.dt, Some(update))?;
            self.time += self.dt;
            self.step += 1;
        }
        Ok(())
    }

    fn particles(&self) -> &Particles {
        &self.particles
    }

    fn walls(&self) -> &WallSet {
        &self.walls
    }

    fn energy(&self) -> EnergyLedger {
        let p = &self.particles;
        let mut e = EnergyLedger {
            elastic: self.elastic,
            dissipated_damping: self.dissipated_damping,
            dissipated_friction: self.dissipated_friction,
            cohesion_potential: self.cohesion_potential,
            wall_work: self.wall_work,
            ..Default::default()
        };
        for k in 0..p.len() {
            let m = p.mass(k);
            e.kinetic_translational += 0.5 * m * p.velocity[k].norm_squared();
            e.kinetic_rotational += 0.5 * p.inertia(k) * p.angular_velocity[k].norm_squared();
            e.potential -= m * self.gravity.dot(&p.position[k]);
        }
        e
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn steps(&self) -> u64 {
        self.step
    }

    fn neighbor_builds(&self) -> u64 {
        self.list.builds
    }

    fn pair_count(&self) -> usize {
        self.list.partner.len()
    }

    fn time_step(&self) -> f64 {
        self.dt
    }

    fn set_limits(&mut self, limits: Limits) -> Result<(), DemError> {
        self.limits = limits;
        // the deepest contact of the last evaluation, against the new bound
        self.check_overlap(self.last_deepest)
    }

    fn deepest_fraction(&self) -> f64 {
        self.deepest_fraction
    }

    fn left_domain(&self) -> &[Left] {
        &self.left
    }

    fn drive_mesh_wall(&mut self, m: usize, x: &[V3], v: &[V3]) -> Result<(), DemError> {
        let wall = self.walls.meshes.get_mut(m).ok_or_else(|| {
            DemError::InvalidParameter(format!("there is no mesh wall {m} to drive"))
        })?;
        if wall.motion != MeshMotion::Static {
            return Err(DemError::InvalidParameter(format!(
                "mesh wall {m} has a prescribed motion and cannot be driven"
            )));
        }
        // the last evaluation's forces act over the coming step, in which the wall moves
        // with the new velocities: their power, which the trapezoidal booking of the wall
        // work and of the dashpots' dissipation pairs with this step's, is re-priced at them
        let (power, dashpot) = wall.contact_power();
        wall.drive(x, v)
            .map_err(|e| DemError::InvalidParameter(format!("mesh wall {m}: {e}")))?;
        if T::LEDGER {
            let (new_power, new_dashpot) = wall.contact_power();
            self.wall_power += new_power - power;
            self.dashpot_power += new_dashpot - dashpot;
        }
        Ok(())
    }

    fn apply_wall_impulses(&mut self, m: usize, impulses: &[WallImpulse]) -> Result<f64, DemError> {
        let n = self.particles.len();
        let wall = self.walls.meshes.get_mut(m).ok_or_else(|| {
            DemError::InvalidParameter(format!("there is no mesh wall {m} to take impulses"))
        })?;
        let triangles = wall.mesh.triangle_count();
        if let Some(k) = impulses.iter().find(|k| {
            k.particle as usize >= n
                || k.triangle as usize >= triangles
                || !k.impulse.iter().all(|j| j.is_finite())
        }) {
            return Err(DemError::InvalidParameter(format!(
                "mesh wall {m}: impulse {:?} on particle {} of {n} at triangle {} of {triangles}",
                k.impulse.as_slice(),
                k.particle,
                k.triangle
            )));
        }
        wall.book_impulses(impulses);
        let p = &mut self.particles;
        let mut work = 0.0;
        for k in impulses {
            let i = k.particle as usize;
            let m_i = p.mass(i);
            let v = p.velocity[i];
            let v_new = v + k.impulse / m_i;
            work += 0.5 * m_i * (v_new.norm_squared() - v.norm_squared());
            p.velocity[i] = v_new;
        }
        self.wall_work += work;
        Ok(work)
    }

    fn insert(&mut self, templates: &[Template]) -> Result<(), DemError> {
        within_particle_limit(self.particles.len() + templates.len())?;
        // every template is checked before any joins, so that a rejected call adds nothing
        for (k, t) in templates.iter().enumerate() {
            let m = t.material;
            let reason = if m.0 as usize >= self.materials.len() {
                format!("material {} is not defined", m.0)
            } else if !(t.radius.is_finite() && t.radius > 0.0) {
                format!("radius must be positive, got {}", t.radius)
            } else if t.radius > self.max_radius {
                format!(
                    "radius {} exceeds the largest radius {} the neighbour grid and wall indices were built for",
                    t.radius, self.max_radius
                )
            } else if !t.position.iter().all(|x| x.is_finite()) {
                format!("position {:?} is not finite", t.position.as_slice())
            } else if !t.velocity.iter().all(|v| v.is_finite()) {
                format!("velocity {:?} is not finite", t.velocity.as_slice())
            } else {
                continue;
            };
            return Err(DemError::InvalidParameter(format!(
                "inserted particle {k} of {} at step {}: {reason}",
                templates.len(),
                self.step
            )));
        }
        for t in templates {
            let m = t.material;
            self.particles
                .push(t.position, t.velocity, t.radius, m, &self.materials);
            let k = self.particles.len() - 1;
            self.particles.force[k] = self.gravity * self.particles.mass(k);
        }
        if !templates.is_empty() {
            self.uniform_material = uniform_material(&self.particles);
            self.critical_dt = self.critical_dt.min(
                templates
                    .iter()
                    .map(|t| rayleigh_time(t.radius, self.materials.material(t.material)))
                    .fold(f64::INFINITY, f64::min),
            );
            self.join_or_rebuild();
        }
        Ok(())
    }

    fn save_state(&self, w: &mut StateWriter) {
        EngineImpl::save_state(self, w);
    }

    fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        EngineImpl::restore_state(self, r)
    }

    #[cfg(test)]
    fn inject_panic(&mut self, step: u64, task: usize) {
        self.injected_panic = Some((step, task));
    }
}

#[cfg(test)]
mod tests {
    use super::{within_particle_limit, Simulation, SimulationConfig};
    use crate::contact::ContactChoice;
    use crate::error::DemError;
    use crate::insertion::Template;
    use crate::materials::{Material, MaterialId, MaterialTable, PairProperties};
    use crate::neighbor::MAX_PARTICLES;
    use crate::particles::Particles;
    use crate::schedule::tests::within;
    use crate::walls::WallSet;
    use nalgebra::Vector3;
    use std::time::Duration;

    /// Glass spheres of radius 1 mm on a cubic lattice of `n`³ sites 1.99 mm apart (every
    /// neighbour pair overlaps by 10 µm), without gravity: many pairs in many slabs.
    fn lattice(n: usize) -> Simulation {
        let glass = Material::new(48e9, 0.2, 2800.0).unwrap();
        let mut materials = MaterialTable::new(vec![glass]);
        let pair = PairProperties::new(0.5, 0.3);
        materials
            .set_pair(MaterialId(0), MaterialId(0), pair)
            .unwrap();
        let mut p = Particles::default();
        for k in 0..n * n * n {
            let site = Vector3::new(k % n, k / n % n, k / (n * n)).map(|c| c as f64 * 1.99e-3);
            p.push(site, Vector3::zeros(), 1e-3, MaterialId(0), &materials);
        }
        let config = SimulationConfig {
            time_step: 1e-8,
            gravity: Vector3::zeros(),
            ..Default::default()
        };
        let (choice, walls) = (ContactChoice::default(), WallSet::default());
        Simulation::build(config, choice, materials, p, walls).unwrap()
    }

    /// The neighbour list marks pairs with the top bit of a `u32` partner index, so a scene of
    /// more than 2³¹ particles is refused with its count rather than corrupting the list.
    #[test]
    fn particle_count_beyond_the_index_is_an_error() {
        assert_eq!(MAX_PARTICLES, 1 << 31);
        assert!(within_particle_limit(MAX_PARTICLES).is_ok());
        let message = within_particle_limit(MAX_PARTICLES + 1)
            .unwrap_err()
            .to_string();
        assert!(message.contains("2147483649 particles"), "{message}");
    }
    /// A pair task that panics in the middle of a run is a [`DemError::Panicked`] naming the
    /// step and the panic, at every thread count, and the simulation refuses to go on. The
    /// lattice of 4 096 spheres (about 11 000 pairs in 16 slabs) keeps the regions above the
    /// work the scheduler runs serially, so that 2 and 3 threads run them in parallel.
    #[test]
    fn a_panicking_task_is_a_diagnosed_error() {
        for threads in [1, 2, 3] {
            let outcome = within(threads, Duration::from_secs(60), || {
                let mut sim = lattice(16);
                sim.run_steps(2).unwrap();
                sim.engine.inject_panic(4, 3);
                let first = sim.run_steps(5);
                (first, sim.run_steps(1), sim.steps())
            });
            let (first, again, steps) = outcome.expect("the run hangs");
            let expected = DemError::Panicked {
                step: 4,
                message: "injected panic in pair task 3".into(),
            };
            assert_eq!(first, Err(expected.clone()), "threads {threads}");
            assert_eq!(again, Err(expected), "threads {threads}");
            assert_eq!(steps, 4);
        }
    }

    /// Inserted particles are checked as those of a build: a non-finite position or velocity
    /// (or a bad radius or material) is an error that names the particle of the call and the
    /// reason, and the call adds none of its particles; the run goes on.
    #[test]
    fn inserted_particles_must_be_finite() {
        let mut sim = lattice(3);
        let good = Template {
            position: Vector3::new(0.0, 0.0, 0.05),
            velocity: Vector3::new(0.0, 0.0, -1.0),
            radius: 1e-3,
            material: MaterialId(0),
        };
        let (nan, inf) = (f64::NAN, f64::INFINITY);
        let bad = [
            (
                Vector3::new(0.0, nan, 0.05),
                good.velocity,
                1e-3,
                0,
                "position",
            ),
            (
                Vector3::new(inf, 0.0, 0.05),
                good.velocity,
                1e-3,
                0,
                "position",
            ),
            (
                good.position,
                Vector3::new(0.0, 0.0, -inf),
                1e-3,
                0,
                "velocity",
            ),
            (
                good.position,
                Vector3::new(nan, 0.0, 0.0),
                1e-3,
                0,
                "velocity",
            ),
            (good.position, good.velocity, nan, 0, "radius"),
            (good.position, good.velocity, 1e-3, 1, "material 1"),
        ];
        for (position, velocity, radius, material, what) in bad {
            let t = Template {
                position,
                velocity,
                radius,
                material: MaterialId(material),
            };
            let err = sim.insert(&[good, t]).unwrap_err().to_string();
            assert!(
                err.starts_with("inserted particle 1 of 2 at step 0: "),
                "{err}"
            );
            assert!(err.contains(what), "{err}");
            assert_eq!(sim.particles().len(), 27);
        }
        sim.insert(&[good]).unwrap();
        sim.run_steps(10).unwrap();
        assert_eq!(sim.particles().len(), 28);
    }
}
