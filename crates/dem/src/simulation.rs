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
use crate::blowup::{Loaded, Modes, Partner, Share, SCHEME};
use crate::contact::{
    CohesionChoice, CohesionModel, ContactChoice, ContactEnergy, ContactForce, ContactHistory,
    ContactLaw, ContactVelocity, Frictionless, Hertz, Hooke, Kinematics, LawHistory, Ledger,
    MindlinHistory, NoCohesion, NoLedger, NoRolling, NormalChoice, NormalModel, PairCoefficients,
    PairTable, Rolling, RollingChoice, RollingModel, Sjkr, TangentialChoice, TangentialModel,
};
use crate::diagnostics::{rayleigh_time, EnergyLedger};
use crate::error::DemError;
use crate::insertion::Template;
use crate::integrator::{split_mut, LedgerForces, ParticleRange, RangeOutcome, SlabLeases, Update};
use crate::materials::{MaterialId, MaterialTable};
use crate::mesh::MeshContact;
use crate::mesh_wall::MeshMotion;
use crate::neighbor::{NeighborList, WallCandidates};
use crate::pair_kernel::PairContext;
use crate::particles::Particles;
use crate::walls::{Wall, WallMaterial, WallSet, WallShape};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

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
    fn drive_mesh_wall(&mut self, m: usize, x: &[V3], v: &[V3]) -> Result<(), DemError>;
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

    /// Moves the vertices of mesh wall `wall` (index in [`WallSet::meshes`], a wall with
    /// [`crate::mesh_wall::MeshMotion::Static`] motion) to `positions` [m] with `velocities`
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

/// The inputs of [`Simulation::build`], carried through the sub-model dispatch.
struct Parts {
    config: SimulationConfig,
    choice: ContactChoice,
    materials: MaterialTable,
    particles: Particles,
    walls: WallSet,
}

// The one place where the scene's sub-model choice becomes types: each function matches one
// family and hands a concrete type to the next, so the inner loop is monomorphised.
fn with_tangential<N: NormalModel>(n: N, parts: Parts) -> Result<Box<dyn Engine>, DemError> {
    let ledger = !parts.choice.no_energy_ledger;
    let velocity = parts.choice.velocity;
    match (parts.choice.tangential, ledger) {
        (TangentialChoice::None, true) => {
            with_cohesion(n, Frictionless::<Ledger>::default(), parts)
        }
        (TangentialChoice::None, false) => {
            with_cohesion(n, Frictionless::<NoLedger>::default(), parts)
        }
        (TangentialChoice::History, true) => {
            with_cohesion(n, MindlinHistory::<Ledger>::new(velocity), parts)
        }
        (TangentialChoice::History, false) => {
            with_cohesion(n, MindlinHistory::<NoLedger>::new(velocity), parts)
        }
    }
}

fn with_cohesion<N: NormalModel, T: TangentialModel>(
    n: N,
    t: T,
    parts: Parts,
) -> Result<Box<dyn Engine>, DemError> {
    match parts.choice.cohesion {
        CohesionChoice::None => with_rolling(n, t, NoCohesion, parts),
        CohesionChoice::Sjkr => with_rolling(n, t, Sjkr, parts),
    }
}

fn with_rolling<N: NormalModel, T: TangentialModel, C: CohesionModel>(
    normal: N,
    tangential: T,
    cohesion: C,
    parts: Parts,
) -> Result<Box<dyn Engine>, DemError> {
    Ok(match parts.choice.rolling {
        RollingChoice::None => Box::new(EngineImpl::new(
            ContactLaw {
                normal,
                tangential,
                cohesion,
                rolling: NoRolling,
            },
            parts,
        )?),
        RollingChoice::ConstantTorque => Box::new(EngineImpl::new(
            ContactLaw {
                normal,
                tangential,
                cohesion,
                rolling: Rolling::ConstantTorque,
            },
            parts,
        )?),
        RollingChoice::ElasticPlastic { .. } => Box::new(EngineImpl::new(
            ContactLaw {
                normal,
                tangential,
                cohesion,
                rolling: Rolling::ElasticPlastic,
            },
            parts,
        )?),
    })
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
    /// Largest distance [m] a contact can close within half a step, this step.
    reach: f64,
    /// Largest wall surface speed [m/s].
    wall_speed: f64,
    critical_dt: f64,
    /// Whether the forces see predicted velocities ([`ContactVelocity::Predicted`]).
    predict: bool,
    /// Test hook: (step, first-colour pair task) that panics.
    #[cfg(test)]
    injected_panic: Option<(u64, usize)>,
}

/// The pair-history slice of every slab.
type SlabHistories<'a, H> = Vec<&'a mut [H]>;

/// What the wall contacts of one particle range gave: per wall the force on the wall and the
/// normal force [N, N]; energies [J], the power of the moving walls [W], the first blow-up.
#[derive(Debug, Clone, Default)]
struct WallPartial {
    per_wall: Vec<(V3, f64)>,
    energy: ContactEnergy,
    power: f64,
    blowup: Option<Blowup>,
}

/// Which pair colours a region of [`EngineImpl::pair_colours`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Colours {
    First,
    Second,
    Both,
}

/// A task of a pair-colour region: a pair task, with its index in its colour and the
/// histories of its slab, and for the second colour the wall candidates of its particles; or
/// the update of one slab once its forces are complete.
enum PairTask<'a, H> {
    First(usize, &'a mut [H]),
    Second(usize, &'a mut [H], Vec<RangeCandidates<'a, H>>),
    Update(usize),
}

/// What a task gave: a pair task its pairs' energies [J] and first blow-up, and for the
/// second colour its wall contacts; an update task the outcome of its update.
enum TaskOutput {
    First((ContactEnergy, Option<Blowup>)),
    Second((ContactEnergy, Option<Blowup>), WallPartial),
    Update(RangeOutcome),
}

/// What the pair colours of an evaluation gave: the energies [J] and first blow-up of each
/// colour, the wall contacts of every second-colour task and the outcome of their update.
#[derive(Default)]
struct ColourResults {
    first: (ContactEnergy, Option<Blowup>),
    second: (ContactEnergy, Option<Blowup>),
    walls: Vec<WallPartial>,
    outcome: RangeOutcome,
}

/// Most contacts one particle can have with one mesh in a step (a sphere in a corner of three
/// faces has three).
const MAX_MESH_CONTACTS: usize = 4;

/// History slot of one particle–mesh contact, matched from step to step by its normal.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct MeshSlot<H> {
    normal: V3,
    history: H,
}

/// The contact slots of one particle against one mesh.
type MeshSlots<H> = [MeshSlot<H>; MAX_MESH_CONTACTS];

/// Slots carried across a rebuild, by particle index before the rebuild's sort.
type CarriedSlots<H> = Vec<(u32, MeshSlots<H>)>;

/// Candidate particles of one mesh wall and their contact slots.
#[derive(Debug, Clone, Default)]
struct MeshCandidates<H> {
    particle: Vec<u32>,
    slots: Vec<MeshSlots<H>>,
}

/// One mesh contact's result: the contact, the law's result, force and torque on the
/// particle and the power of the moving wall [W].
#[derive(Debug, Clone, Copy)]
struct MeshContactOut {
    contact: MeshContact,
    law: ContactForce,
    force: V3,
    torque: V3,
    power: f64,
}

/// Two contact normals closer than this cosine (30°) continue the same contact history.
const SAME_CONTACT_COS: f64 = 0.866;

/// A contact that overlaps, or can overlap within half a step, by more than this fraction of
/// the smaller radius is a blow-up.
pub const OVERLAP_LIMIT: f64 = 0.5;

/// A contact found too deep: particle `i`, partner `j` (`None`: a wall), overlap [m].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Blowup {
    pub i: usize,
    pub j: Option<usize>,
    pub overlap: f64,
}

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> EngineImpl<N, T, C, R> {
    fn new(law: ContactLaw<N, T, C, R>, parts: Parts) -> Result<Self, DemError> {
        let Parts {
            config,
            choice,
            materials,
            mut particles,
            mut walls,
        } = parts;
        let choice = &choice;
        particles.shrink_to_fit();
        within_particle_limit(particles.len())?;
        let dt = config.time_step;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DemError::InvalidParameter(format!(
                "time step must be positive, got {dt}"
            )));
        }
        if !config.gravity.iter().all(|g| g.is_finite()) {
            return Err(DemError::InvalidParameter("gravity must be finite".into()));
        }
        for (i, &r) in particles.radius.iter().enumerate() {
            if !(r.is_finite() && r > 0.0) {
                return Err(DemError::InvalidParameter(format!(
                    "particle {i}: radius must be positive, got {r}"
                )));
            }
            if !particles.position[i]
                .iter()
                .chain(particles.velocity[i].iter())
                .all(|v| v.is_finite())
            {
                return Err(DemError::InvalidParameter(format!(
                    "particle {i}: position and velocity must be finite"
                )));
            }
        }
        walls.walls.iter().try_for_each(Wall::check)?;
        let mut particle_materials: Vec<MaterialId> = particles.material.clone();
        particle_materials.sort();
        particle_materials.dedup();
        let mut wall_materials: Vec<MaterialId> = walls
            .walls
            .iter()
            .map(|w| w.material.material)
            .chain(walls.meshes.iter().map(|m| m.material.material))
            .collect();
        wall_materials.sort();
        wall_materials.dedup();
        for &m in particle_materials.iter().chain(&wall_materials) {
            if m.0 as usize >= materials.len() {
                return Err(DemError::InvalidParameter(format!(
                    "material index {} is not defined",
                    m.0
                )));
            }
        }
        materials.validate(&particle_materials, &wall_materials)?;
        let pairs = PairTable::build(&materials, choice)?;
        // coefficients of every particle material against one wall material
        let against = |w: &WallMaterial| -> Vec<PairCoefficients> {
            let wm = materials.material(w.material);
            let (cn, cs) = if w.rigid {
                (0.0, 0.0)
            } else {
                (wm.normal_compliance(), wm.shear_compliance())
            };
            (0..materials.len())
                .map(|pm| {
                    let p = materials.material(MaterialId(pm as u16));
                    match materials.pair(MaterialId(pm as u16), w.material) {
                        Some(pp) => PairCoefficients::new(
                            p.normal_compliance() + cn,
                            p.shear_compliance() + cs,
                            &pp,
                            choice,
                        ),
                        None => PairCoefficients::default(),
                    }
                })
                .collect()
        };
        let wall_coeffs: Vec<_> = walls.walls.iter().map(|w| against(&w.material)).collect();
        let mesh_coeffs: Vec<_> = walls.meshes.iter().map(|m| against(&m.material)).collect();
        let r_max = particles
            .radius
            .iter()
            .cloned()
            .fold(config.max_radius.unwrap_or(0.0), f64::max);
        if !(r_max.is_finite() && r_max > 0.0) {
            return Err(DemError::InvalidParameter(
                "no particles and no max_radius: the neighbour grid needs a particle size".into(),
            ));
        }
        let skin = config.skin.unwrap_or(0.4 * r_max);
        if !(skin.is_finite() && skin > 0.0) {
            return Err(DemError::InvalidParameter(format!(
                "skin must be positive, got {skin}"
            )));
        }
        let critical_dt = particles
            .radius
            .iter()
            .zip(&particles.material)
            .map(|(&r, &m)| rayleigh_time(r, materials.material(m)))
            .fold(f64::INFINITY, f64::min);
        for m in &mut walls.meshes {
            m.mesh.build_index(r_max + skin);
        }
        let shapes: Vec<WallShape> = walls.walls.iter().map(|w| w.shape).collect();
        let wall_speed = walls
            .walls
            .iter()
            .map(|w| match w.shape {
                WallShape::Plane(p) => p.velocity.norm(),
                WallShape::Cylinder(c) => c.angular_velocity.abs() * c.radius,
            })
            .fold(0.0, f64::max)
            .max(
                walls
                    .meshes
                    .iter()
                    .map(|m| m.max_surface_speed())
                    .fold(0.0, f64::max),
            );
        let n = particles.len();
        let nw = walls.walls.len();
        let nm = walls.meshes.len();
        let mesh_triangle_forces = walls
            .meshes
            .iter()
            .map(|m| {
                (
                    vec![V3::zeros(); m.mesh.triangle_count()],
                    vec![0.0; m.mesh.triangle_count()],
                )
            })
            .collect();
        let mut engine = EngineImpl {
            law,
            pairs,
            materials,
            max_radius: r_max,
            wall_coeffs,
            uniform_material: uniform_material(&particles),
            particles,
            walls,
            shapes,
            list: NeighborList::new(skin),
            wall_candidates: vec![WallCandidates::default(); nw],
            colour_cost: Default::default(),
            ledger_forces: Vec::new(),
            mesh_coeffs,
            mesh_candidates: vec![MeshCandidates::default(); nm],
            mesh_scratch: vec![Vec::new(); nm],
            mesh_triangle_forces,
            wall_travel: 0.0,
            dt,
            gravity: config.gravity,
            time: 0.0,
            step: 0,
            elastic: 0.0,
            dissipated_damping: 0.0,
            dissipated_friction: 0.0,
            cohesion_potential: 0.0,
            wall_work: 0.0,
            wall_power: 0.0,
            mesh_power: 0.0,
            reach: 0.0,
            wall_speed,
            critical_dt,
            predict: choice.velocity == ContactVelocity::Predicted,
            #[cfg(test)]
            injected_panic: None,
        };
        engine.reach = engine.max_speed() * dt + engine.wall_speed * dt;
        // the rebuild splits the rows into near tiers if they would last at this reach
        engine.rebuild();
        engine.contacts(0.0, None)?;
        for k in 0..n {
            let weight = engine.gravity * engine.particles.mass(k);
            engine.particles.force[k] += weight;
        }
        engine.book_first_half_kick();
        Ok(engine)
    }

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
        let new_index = self.list.rebuild(
            &mut self.particles,
            &self.shapes,
            &mut self.wall_candidates,
            self.reach,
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
        for m in &mut self.walls.meshes {
            m.advance(self.dt);
            self.wall_travel += m.take_travel(self.dt);
            self.wall_speed = self.wall_speed.max(m.driven_speed());
        }
        self.reach = (v_max + self.wall_speed) * self.dt;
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
                &format!(
                    "it moves {:e} m per step, more than half the skin {:e} m",
                    v_max * self.dt,
                    self.list.skin
                ),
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
            if let Some(b) = first.1.or(mesh.1) {
                return Err(self.unstable(b.i, b.j, b.overlap, "overlap exceeds half the radius"));
            }
            let second = self.pair_colours(dt_history, update, Colours::Second);
            (ColourResults { first, ..second }, mesh)
        };
        let (wall_energy, wall_blowup) = self.commit_walls(&pairs.walls, dt_history);
        let blowup = pairs.first.1.or(pairs.second.1).or(wall_blowup);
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
        if let Some(b) = blowup {
            return Err(self.unstable(b.i, b.j, b.overlap, "overlap exceeds half the radius"));
        }
        if let Some(i) = outcome.unstable {
            return Err(self.unstable(i, None, 0.0, "velocity is not finite"));
        }
        Ok((outcome.speed2.sqrt(), outcome.displacement))
    }

    fn unstable(&self, i: usize, j: Option<usize>, overlap: f64, reason: &str) -> DemError {
        let contact = match j {
            Some(j) => format!(
                "with particle {} at overlap {overlap:e} m",
                self.particles.id[j]
            ),
            None if overlap > 0.0 => format!("with a wall at overlap {overlap:e} m"),
            None => match self.deepest_pair(i) {
                Some((j, d)) => format!(
                    "deepest with particle {} at overlap {d:e} m",
                    self.particles.id[j]
                ),
                None => "none".into(),
            },
        };
        let loaded = self.most_loaded();
        let rayleigh = format!("Rayleigh time {:e} s", self.critical_dt);
        let bound = match &loaded {
            None => format!("no contacts bound the step; {rayleigh}"),
            Some(l) => {
                let p = &self.particles;
                let partner = match &l.partner {
                    Partner::Particle(j) => format!("particle {}", p.id[*j]),
                    Partner::Wall(name) => format!("wall `{name}`"),
                };
                let mode = if l.tangential_mode {
                    "tangential–rotational"
                } else {
                    "normal"
                };
                let of = format!(
                    "particle {} ({} contacts, the stiffest with {partner} at overlap {:e} m): \
                     its {mode} mode, ω = {:e} rad/s at damping ratio {:.3}, is stable for \
                     ω Δt < {:.3} ({SCHEME}, physics.md §6b)",
                    p.id[l.particle], l.contacts, l.overlap, l.omega, l.zeta, l.limit
                );
                if self.dt > l.stable_dt {
                    format!(
                        "the step {:e} s exceeds the stable step {:e} s of {of}; {rayleigh}",
                        self.dt, l.stable_dt
                    )
                } else {
                    format!(
                        "no contact bound is crossed: the smallest stable step, {:e} s, is that \
                         of {of}; {rayleigh}",
                        l.stable_dt
                    )
                }
            }
        };
        DemError::Unstable {
            step: self.step,
            particle: self.particles.id[i],
            contact,
            reason: reason.into(),
            critical_dt: loaded.map_or(self.critical_dt, |l| l.stable_dt),
            bound,
        }
    }

    /// The particle whose contacts, at the current overlaps, bound the step the most (see
    /// [`crate::blowup`]), for a diagnosis: one pass over the pairs and walls.
    fn most_loaded(&self) -> Option<Loaded> {
        let (p, l) = (&self.particles, &self.list);
        let n = p.len();
        let mut modes = vec![Modes::default(); n];
        // one contact's share, from the law's own stiffnesses and dampings at overlap δ
        let share = |c: &PairCoefficients, overlap: f64, r_eff: f64, m_eff: f64, weight: f64| {
            let normal = &self.law.normal;
            let roots = normal.roots(c.youngs_eff, overlap, r_eff, m_eff);
            let at = |u: f64| normal.response(c, &roots, overlap, u, r_eff, m_eff, 0.0);
            let (still, approaching) = (at(0.0)?, at(1.0)?);
            let tangential = if T::ACTIVE {
                (still.tangential_stiffness, still.tangential_damping)
            } else {
                (0.0, 0.0)
            };
            Some(Share {
                normal: (still.normal_stiffness, approaching.force - still.force),
                tangential,
                weight,
                overlap,
            })
        };
        for a in 0..l.row_start.len().saturating_sub(1) {
            for k in l.row_start[a] as usize..l.row_start[a + 1] as usize {
                let b = l.partner[k] as usize;
                let overlap = p.radius[a] + p.radius[b] - (p.position[a] - p.position[b]).norm();
                // open, or not finite
                if overlap.is_nan() || overlap <= 0.0 {
                    continue;
                }
                let c = self.pairs.get(p.material[a].0, p.material[b].0);
                let (ma, mb) = (p.mass(a), p.mass(b));
                let r_eff = p.radius[a] * p.radius[b] / (p.radius[a] + p.radius[b]);
                let m_eff = ma * mb / (ma + mb);
                let cross = 1.0 / (ma * mb).sqrt();
                for (i, j, m) in [(a, b, ma), (b, a, mb)] {
                    if let Some(s) = share(c, overlap, r_eff, m_eff, 1.0 / m + cross) {
                        modes[i].add(s, Partner::Particle(j));
                    }
                }
            }
        }
        let mut scratch = (Vec::new(), Vec::new());
        for i in 0..n {
            let (x, r, m) = (&p.position[i], p.radius[i], p.mass(i));
            let material = p.material[i].0 as usize;
            for (w, wall) in self.walls.walls.iter().enumerate() {
                let overlap = r - wall.shape.distance(x).0;
                let c = &self.wall_coeffs[w][material];
                if let Some(s) = share(c, overlap, r, m, 1.0 / m).filter(|_| overlap > 0.0) {
                    modes[i].add(s, Partner::Wall(wall.name.clone()));
                }
            }
            for (w, wall) in self.walls.meshes.iter().enumerate() {
                let (candidates, contacts) = &mut scratch;
                wall.mesh.sphere_contacts(x, r, 0.0, candidates, contacts);
                let c = &self.mesh_coeffs[w][material];
                for contact in contacts.iter().filter(|c| c.overlap > 0.0) {
                    if let Some(s) = share(c, contact.overlap, r, m, 1.0 / m) {
                        modes[i].add(s, Partner::Wall(wall.name.clone()));
                    }
                }
            }
        }
        modes
            .iter()
            .enumerate()
            .filter_map(|(i, m)| m.bound(i))
            .min_by(|a, b| a.stable_dt.total_cmp(&b.stable_dt))
    }

    /// The listed partner of particle `i` with the largest overlap [m] (for diagnoses).
    fn deepest_pair(&self, i: usize) -> Option<(usize, f64)> {
        let (l, p) = (&self.list, &self.particles);
        let overlap =
            |a: usize, b: usize| p.radius[a] + p.radius[b] - (p.position[a] - p.position[b]).norm();
        (0..l.row_start.len().saturating_sub(1))
            .flat_map(|a| {
                (l.row_start[a] as usize..l.row_start[a + 1] as usize)
                    .map(move |k| (a, l.partner[k] as usize))
            })
            .filter_map(|(a, b)| match (a == i, b == i) {
                (true, _) => Some((b, overlap(a, b))),
                (_, true) => Some((a, overlap(a, b))),
                _ => None,
            })
            .max_by(|x, y| x.1.total_cmp(&y.1))
    }

    /// The pair kernel of this evaluation, the slab starts, the pair-history slice of every
    /// slab and the reference positions of the list.
    #[allow(clippy::type_complexity)]
    fn pair_context<'a>(
        law: &'a ContactLaw<N, T, C, R>,
        pairs: &'a PairTable,
        list: &'a mut NeighborList<LawHistory<T, R>>,
        uniform_material: Option<u16>,
        (dt, dt_history, reach): (f64, f64, f64),
    ) -> (
        PairContext<'a, N, T, C, R>,
        Vec<usize>,
        SlabHistories<'a, LawHistory<T, R>>,
        &'a [[f32; 3]],
    ) {
        let NeighborList {
            slab_start,
            row_start,
            partner,
            history_start,
            history,
            reference_position,
            ..
        } = list;
        let slab: Vec<usize> = slab_start.iter().map(|&s| s as usize).collect();
        let hist_cuts: Vec<usize> = slab.iter().map(|&s| history_start[s] as usize).collect();
        let kernel = PairContext {
            law,
            pairs,
            row_start,
            history_start,
            partner,
            dt,
            dt_history,
            reach,
            uniform_material,
        };
        (
            kernel,
            slab,
            split_mut(history, &hist_cuts),
            reference_position,
        )
    }

    /// The pair tasks of the `colours` of this evaluation. A first-colour task (even slab k)
    /// writes the particles of slabs k and k + 1. A second-colour task (odd slab k; slab 0
    /// has a task without pairs) writes slabs k and k + 1, then evaluates the plane and
    /// cylinder wall contacts of the particles whose pair forces it completed. With an
    /// `update`, a task per slab then integrates it. With both colours in one region, a
    /// second-colour task starts as soon as the two first-colour tasks that share its slabs
    /// are done.
    fn pair_colours(
        &mut self,
        dt_history: f64,
        update: Option<Update>,
        colours: Colours,
    ) -> ColourResults {
        let dt = self.dt;
        let reach = self.reach;
        #[cfg(test)]
        let injected_panic = self
            .injected_panic
            .filter(|&(step, _)| step == self.step)
            .map(|(_, task)| task);
        let EngineImpl {
            law,
            pairs,
            particles: p,
            list,
            uniform_material,
            walls,
            wall_coeffs,
            wall_candidates,
            colour_cost,
            ledger_forces,
            ..
        } = self;
        let (kernel, slab, hist_slabs, reference_position) =
            Self::pair_context(law, pairs, list, *uniform_material, (dt, dt_history, reach));
        let ns = slab.len() - 1;
        let first_slabs = |a: usize| 2 * a..(2 * a + 2).min(ns);
        let second_slabs = |m: usize| match m {
            0 => 0..1,
            _ => 2 * m - 1..(2 * m + 1).min(ns),
        };
        let second_rows = |m: usize| match m {
            0 => 0..0,
            _ => slab[2 * m - 1]..slab[2 * m],
        };
        let (n_first, n_second) = (ns.div_ceil(2), 1 + ns / 2);
        let cuts: Vec<usize> = (0..n_second)
            .map(|m| slab[second_slabs(m).start])
            .chain([slab[ns]])
            .collect();
        // only the second colour evaluates walls: a first-colour region (mesh scenes) skips
        // the split, which the second-colour region does again
        let wall_ranges = match colours {
            Colours::First => (0..n_second).map(|_| Vec::new()).collect(),
            _ => split_candidates(wall_candidates, &cuts),
        };
        // first estimate of the work: listed pairs, for the second colour also wall
        // candidates, and for an update particles (each about one pair's cost)
        let candidates: Vec<usize> = wall_ranges
            .iter()
            .map(|w| w.iter().map(|c| c.0.len()).sum())
            .collect();
        let first_estimate = |a: usize| kernel.pairs_of(slab[2 * a]..slab[2 * a + 1]);
        let second_estimate = |m: usize| kernel.pairs_of(second_rows(m)) + candidates[m];
        // the slabs' histories alternate between the colours, slab 0 the first colour's
        let mut first_tasks = Vec::with_capacity(n_first);
        let mut second_hist: Vec<&mut [LawHistory<T, R>]> = vec![&mut []];
        for (k, hist) in hist_slabs.into_iter().enumerate() {
            if k % 2 == 0 {
                first_tasks.push(PairTask::First(k / 2, hist));
            } else {
                second_hist.push(hist);
            }
        }
        let mut second_tasks: Vec<_> = second_hist
            .into_iter()
            .zip(wall_ranges)
            .enumerate()
            .map(|(m, (hist, candidates))| PairTask::Second(m, hist, candidates))
            .collect();
        // index of the first second-colour task among the tasks
        let (mut tasks, mut colour_len, cost, second_from) = match colours {
            Colours::First => (first_tasks, vec![n_first], &mut colour_cost[0], usize::MAX),
            Colours::Second => (second_tasks, vec![n_second], &mut colour_cost[1], 0),
            Colours::Both => {
                first_tasks.append(&mut second_tasks);
                let len = vec![n_first, n_second];
                (first_tasks, len, &mut colour_cost[0], n_first)
            }
        };
        // with an update, a last colour updates each slab once the second-colour task that
        // completes it is done: small tasks that fill the threads' idle time at the region's end
        let update_from = tasks.len();
        if update.is_some() && colours != Colours::First {
            tasks.extend((0..ns).map(PairTask::Update));
            colour_len.push(ns);
        }
        let estimate = |k: usize| match (k.checked_sub(update_from), k.checked_sub(second_from)) {
            (Some(s), _) => (slab[s + 1] - slab[s]) as f64,
            (_, Some(m)) => second_estimate(m) as f64,
            _ => first_estimate(k) as f64,
        };
        // second-colour task m completes slabs 2m − 1 and 2m: it waits for first-colour
        // tasks m − 1 and m, and the updates of its slabs wait for it
        let waits_for = |k: usize| match (k.checked_sub(update_from), k.checked_sub(second_from)) {
            (Some(s), _) => {
                let m = second_from + s.div_ceil(2);
                m..m + 1
            }
            (_, Some(m)) if colours == Colours::Both => m.max(1) - 1..(m + 1).min(n_first),
            _ => 0..0,
        };
        let leases = SlabLeases::new(
            ParticleRange::all(p, reference_position, ledger_forces),
            &slab,
        );
        let walls = &walls.walls;
        let wall_coeffs = &wall_coeffs[..];
        let params = (dt, dt_history, reach);
        let results = map_balanced(
            tasks,
            &colour_len,
            waits_for,
            cost,
            estimate,
            |task| match task {
                PairTask::First(a, hist) => {
                    #[cfg(test)]
                    if injected_panic == Some(a) {
                        panic!("injected panic in pair task {a}");
                    }
                    let mut lease = leases.lease(first_slabs(a));
                    let mut range = lease.range();
                    let (view, acc) = range.view_and_accumulators();
                    let rows = slab[2 * a]..slab[2 * a + 1];
                    TaskOutput::First(kernel.slab(&view, rows, hist, acc))
                }
                PairTask::Second(m, hist, candidates) => {
                    let mut lease = leases.lease(second_slabs(m));
                    let mut range = lease.range();
                    let (view, acc) = range.view_and_accumulators();
                    let pairs = kernel.slab(&view, second_rows(m), hist, acc);
                    let walls = wall_range(law, walls, wall_coeffs, candidates, &mut range, params);
                    TaskOutput::Second(pairs, walls)
                }
                PairTask::Update(s) => {
                    let u = update.as_ref().expect("update tasks come with an update");
                    TaskOutput::Update(leases.lease(s..s + 1).range().integrate(u))
                }
            },
        );
        let mut out = ColourResults::default();
        for r in results {
            match r {
                TaskOutput::First(pairs) => add_result(&mut out.first, pairs),
                TaskOutput::Second(pairs, walls) => {
                    add_result(&mut out.second, pairs);
                    out.walls.push(walls);
                }
                TaskOutput::Update(outcome) => out.outcome = out.outcome.merge(outcome),
            }
        }
        out
    }

    /// Books the wall forces of this evaluation, summed over the ranges in order, into the
    /// wall ledgers (impulses and the walls' work with the trapezoidal weights of the
    /// integrator).
    fn commit_walls(
        &mut self,
        partials: &[WallPartial],
        dt_history: f64,
    ) -> (ContactEnergy, Option<Blowup>) {
        let h = 0.5 * self.dt;
        let mut energy = ContactEnergy::default();
        let mut blowup = None;
        for (w, wall) in self.walls.walls.iter_mut().enumerate() {
            let (mut wall_force, mut wall_normal) = (V3::zeros(), 0.0);
            for part in partials {
                wall_force += part.per_wall[w].0;
                wall_normal += part.per_wall[w].1;
            }
            if dt_history > 0.0 {
                wall.impulse += h * (wall.force + wall_force);
                wall.normal_impulse += h * (wall.normal_force + wall_normal);
            }
            wall.force = wall_force;
            wall.normal_force = wall_normal;
        }
        let mut power = std::mem::take(&mut self.mesh_power);
        for part in partials {
            energy += part.energy;
            power += part.power;
            blowup = blowup.or(part.blowup);
        }
        if dt_history > 0.0 {
            self.wall_work += h * (self.wall_power + power);
        }
        self.wall_power = power;
        (energy, blowup)
    }

    fn mesh_forces(&mut self, dt_history: f64) -> (ContactEnergy, Option<Blowup>) {
        let dt = self.dt;
        let reach = self.reach;
        let EngineImpl {
            law,
            mesh_coeffs,
            particles: p,
            walls,
            mesh_candidates,
            mesh_scratch,
            mesh_triangle_forces,
            mesh_power,
            list,
            ledger_forces,
            ..
        } = self;
        let mut whole = ParticleRange::all(p, &list.reference_position, ledger_forces);
        let (p, acc) = whole.view_and_accumulators();
        let law = &*law;
        let mut energy = ContactEnergy::default();
        let mut blowup = None;
        for (m, wall) in walls.meshes.iter_mut().enumerate() {
            let mesh = &wall.mesh;
            let wall_spin = wall.angular_velocity();
            let coeffs = &mesh_coeffs[m];
            let cand = &mut mesh_candidates[m];
            cand.particle
                .par_iter()
                .zip(cand.slots.par_iter_mut())
                .zip(mesh_scratch[m].par_iter_mut())
                .with_min_len(64)
                .for_each_init(
                    || (Vec::new(), Vec::new()),
                    |(tri_scratch, contacts), ((&i, slots), out)| {
                        let i = i as usize;
                        let (x, r) = (p.position[i], p.radius[i]);
                        *out = [None; MAX_MESH_CONTACTS];
                        mesh.sphere_contacts(&x, r, reach, tri_scratch, contacts);
                        let old = *slots;
                        let mut taken = [false; MAX_MESH_CONTACTS];
                        *slots = Default::default();
                        let m_i = p.mass(i);
                        let c = &coeffs[p.material[i].0 as usize];
                        for (k, contact) in contacts.iter().take(MAX_MESH_CONTACTS).enumerate() {
                            // continue the history of the previous contact with a close normal
                            let mut history = Default::default();
                            if let Some(s) = (0..MAX_MESH_CONTACTS).find(|&s| {
                                !taken[s]
                                    && !old[s].history.is_empty()
                                    && old[s].normal.dot(&contact.normal) > SAME_CONTACT_COS
                            }) {
                                taken[s] = true;
                                history = old[s].history;
                            }
                            let n = contact.normal;
                            let ci = -(r - 0.5 * contact.overlap) * n;
                            let vw = mesh.velocity_at(contact.triangle, &contact.barycentric);
                            let kin = Kinematics {
                                overlap: contact.overlap,
                                normal: n,
                                relative_velocity: p.velocity[i] + p.angular_velocity[i].cross(&ci)
                                    - vw,
                                relative_spin: p.angular_velocity[i] - wall_spin,
                                r_i: r,
                                r_j: None,
                                r_eff: r,
                                m_eff: m_i,
                                rolling_inertia: 1.4 * m_i * r * r,
                            };
                            let roots = law.roots(c, &kin);
                            if let Some(f) =
                                law.resolve(c, &kin, &roots, &mut history, dt, dt_history)
                            {
                                let force = f.normal * n + f.tangential;
                                out[k] = Some(MeshContactOut {
                                    contact: *contact,
                                    law: f,
                                    force,
                                    torque: ci.cross(&f.tangential) + f.rolling_torque,
                                    power: force.dot(&vw) + f.rolling_torque.dot(&wall_spin),
                                });
                            }
                            slots[k] = MeshSlot { normal: n, history };
                        }
                    },
                );
            let (tri_force, tri_normal) = &mut mesh_triangle_forces[m];
            wall.clear_contact_log();
            for (k, outs) in mesh_scratch[m].iter().enumerate() {
                let i = cand.particle[k] as usize;
                for o in outs.iter().flatten() {
                    acc.force[i] += o.force;
                    acc.torque[i] += o.torque;
                    if T::LEDGER {
                        acc.ledger[i].add(&o.contact.normal, &law.ledger_parts(&o.law));
                        energy += o.law.energy;
                        *mesh_power += o.power;
                    }
                    let owners = wall.mesh.owners(&o.contact);
                    let share = 1.0 / owners.len() as f64;
                    for &t in owners {
                        tri_force[t as usize] -= share * o.force;
                        tri_normal[t as usize] += share * o.law.normal;
                    }
                    wall.log_contact(&o.contact, -o.force);
                    if o.contact.overlap + reach > OVERLAP_LIMIT * p.radius[i] && blowup.is_none() {
                        blowup = Some(Blowup {
                            i,
                            j: None,
                            overlap: o.contact.overlap,
                        });
                    }
                }
            }
            let half = if dt_history > 0.0 { 0.5 * dt } else { 0.0 };
            wall.commit_forces(tri_force, tri_normal, half);
        }
        (energy, blowup)
    }
}

/// The candidates of one wall within one particle range, with their histories.
type RangeCandidates<'a, H> = (&'a [u32], &'a mut [H]);

/// Splits every wall's candidates (ascending) at the particle `cuts`: per range, per wall.
fn split_candidates<'a, H>(
    candidates: &'a mut [WallCandidates<H>],
    cuts: &[usize],
) -> Vec<Vec<RangeCandidates<'a, H>>> {
    let mut per_range: Vec<Vec<RangeCandidates<'a, H>>> = (1..cuts.len())
        .map(|_| Vec::with_capacity(candidates.len()))
        .collect();
    for cand in candidates {
        let at: Vec<usize> = cuts
            .iter()
            .map(|&c| cand.particle.partition_point(|&i| (i as usize) < c))
            .collect();
        let mut particle = &cand.particle[..];
        let mut history = &mut cand.history[..];
        for (m, w) in at.windows(2).enumerate() {
            let (p, p_rest) = particle.split_at(w[1] - w[0]);
            let (h, h_rest) = history.split_at_mut(w[1] - w[0]);
            per_range[m].push((p, h));
            (particle, history) = (p_rest, h_rest);
        }
    }
    per_range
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

/// The contacts of the plane and cylinder walls with their `candidates` in one particle
/// `range`, added to its accumulators; `(dt, dt_history, reach)` as for the pair kernel.
fn wall_range<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel>(
    law: &ContactLaw<N, T, C, R>,
    walls: &[Wall],
    wall_coeffs: &[Vec<PairCoefficients>],
    candidates: Vec<RangeCandidates<'_, LawHistory<T, R>>>,
    range: &mut ParticleRange<'_>,
    (dt, dt_history, reach): (f64, f64, f64),
) -> WallPartial {
    let mut part = WallPartial::default();
    let (p, acc) = range.view_and_accumulators();
    for ((wall, coeffs), (particle, history)) in walls.iter().zip(wall_coeffs).zip(candidates) {
        let shape = wall.shape;
        let (mut wall_force, mut wall_normal) = (V3::zeros(), 0.0);
        for (&gi, hist) in particle.iter().zip(history.iter_mut()) {
            let i = gi as usize - p.offset;
            let (x, r) = (p.position[i], p.radius[i]);
            let (dist, n) = shape.distance(&x);
            let overlap = r - dist;
            if overlap + reach <= 0.0 && hist.is_empty() {
                continue;
            }
            let ci = -(r - 0.5 * overlap) * n;
            let vw = shape.velocity_at(&(x + ci));
            let m = p.mass(i);
            let kin = Kinematics {
                overlap,
                normal: n,
                relative_velocity: p.velocity[i] + p.angular_velocity[i].cross(&ci) - vw,
                relative_spin: p.angular_velocity[i] - shape.angular_velocity(),
                r_i: r,
                r_j: None,
                r_eff: r,
                m_eff: m,
                rolling_inertia: 1.4 * m * r * r,
            };
            let c = &coeffs[p.material[i].0 as usize];
            let roots = law.roots(c, &kin);
            let Some(c) = law.resolve(c, &kin, &roots, hist, dt, dt_history) else {
                continue;
            };
            let force = c.normal * n + c.tangential;
            acc.force[i] += force;
            acc.torque[i] += ci.cross(&c.tangential) + c.rolling_torque;
            wall_force -= force;
            wall_normal += c.normal;
            if T::LEDGER {
                acc.ledger[i].add(&n, &law.ledger_parts(&c));
                part.energy += c.energy;
                // power of the moving surface: force and rolling torque
                part.power += force.dot(&vw) + c.rolling_torque.dot(&shape.angular_velocity());
            }
            if overlap + reach > OVERLAP_LIMIT * r && part.blowup.is_none() {
                part.blowup = Some(Blowup {
                    i: gi as usize,
                    j: None,
                    overlap,
                });
            }
        }
        part.per_wall.push((wall_force, wall_normal));
    }
    part
}

/// Measured work of a region [s] below which [`map_balanced`] runs it on the calling thread:
/// waking the pool's other threads costs tens of µs on a virtual machine, more than they
/// would save on such a region.
const SERIAL_BELOW: f64 = 50e-6;

/// Spin iterations (one `PAUSE` each, some tens of ns on current x86) a thread waits for the
/// others of a region before it yields its core.
const SPIN_LIMIT: u32 = 100_000;

/// One thread's contiguous run of the items of one colour; the thread takes them from its end
/// (the back if `backward`), others from the far end.
struct Run {
    items: std::ops::Range<usize>,
    backward: bool,
}

impl Run {
    /// The run's `j`-th item from its owner's end (`far`: from the far end).
    fn item(&self, j: usize, far: bool) -> usize {
        if self.backward != far {
            self.items.end - 1 - j
        } else {
            self.items.start + j
        }
    }
}

/// Maps `f` over `items` on the thread pool and returns the results in item order.
///
/// The items come in colours of `colour_len` items each, in order; item k may start only
/// once the items `waits_for(k)` of earlier colours are done (the items of a colour must not
/// wait for each other). Each thread starts on a contiguous run of every colour, cut at equal
/// shares of `cost`, the smoothed measured time of each item in earlier calls [s] (reset to
/// `estimate` when the item count changes). A thread takes the first ready item of its own
/// run of the earliest colour with one left, else one from the far end of another thread's
/// run; so a mispredicted run costs at most about one item of idling, and a thread that has
/// finished the first colour goes on with the second where its items are ready, rather than
/// waiting for the other threads. Runs of measured work, rather than one stolen task per item,
/// keep the threads from idling at the join and from falling asleep before the next region:
/// slabs are few and their costs differ. An item of the last colour runs right after the item
/// that readies it, on the same thread (its data still in cache), until at most one item of
/// the earlier colours per thread is left unclaimed: from then on the last colour's items,
/// small ones, wait to fill the threads' idle time at the region's end. Which thread runs an
/// item never changes a result. An item that panics stops the other threads once their
/// ready items are done (the items waiting for it would never be ready), and the panic is
/// re-raised here.
fn map_balanced<I: Send, O: Send>(
    items: Vec<I>,
    colour_len: &[usize],
    waits_for: impl Fn(usize) -> std::ops::Range<usize>,
    cost: &mut Vec<f64>,
    estimate: impl Fn(usize) -> f64,
    f: impl Fn(I) -> O + Sync,
) -> Vec<O> {
    let n = items.len();
    debug_assert_eq!(colour_len.iter().sum::<usize>(), n);
    let deps = Dependencies::new(colour_len, waits_for);
    let threads = rayon::current_num_threads();
    if threads == 1 {
        return in_order(items, &deps, |_, item| f(item));
    }
    let fresh = cost.len() != n;
    if !fresh && cost.iter().sum::<f64>() < SERIAL_BELOW {
        // timed, so that the region goes parallel again once its work has grown
        return in_order(items, &deps, |k, item| {
            let (out, seconds) = timed(&f, item);
            cost[k] = smoothed(cost[k], seconds, false);
            out
        });
    }
    if fresh {
        *cost = (0..n).map(estimate).collect();
    }
    // runs by colour, then thread: the first colour's runs start at the threads' common
    // boundaries (whose tasks the next colour's items across them wait for), the next
    // colour's at the far ends, where the first colour ended
    let mut runs = Vec::with_capacity(colour_len.len() * threads);
    let mut first = 0;
    for (c, &len) in colour_len.iter().enumerate() {
        let colour = &cost[first..first + len];
        let total: f64 = colour.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        // the run holding each item's midpoint in the cumulative cost (non-decreasing)
        let mut counts = vec![0usize; threads];
        let mut before = 0.0;
        for &c in colour {
            let run = ((before + 0.5 * c) / total * threads as f64) as usize;
            counts[run.min(threads - 1)] += 1;
            before += c;
        }
        let backward_run = if c % 2 == 0 { 0 } else { threads - 1 };
        for (t, count) in counts.into_iter().enumerate() {
            runs.push(Run {
                items: first..first + count,
                backward: t == backward_run,
            });
            first += count;
        }
    }
    let (waiting, last_from) = (&deps.waiting, deps.last_from);
    let claimed: Vec<AtomicBool> = (0..n).map(|_| AtomicBool::new(false)).collect();
    let claimed_count = AtomicUsize::new(0);
    // how many items before the last colour are still unclaimed
    let unclaimed_earlier = AtomicUsize::new(last_from);
    // the first ready item of `run` from one end that this thread wins
    let claim_in = |run: &Run, far: bool| {
        (0..run.items.len()).map(|j| run.item(j, far)).find(|&k| {
            !claimed[k].load(Ordering::Relaxed)
                && waiting[k].load(Ordering::Acquire) == 0
                && !claimed[k].swap(true, Ordering::AcqRel)
        })
    };
    let claim = |t: usize| {
        let k = runs.chunks(threads).find_map(|colour| {
            claim_in(&colour[t], false)
                .or_else(|| (1..threads).find_map(|r| claim_in(&colour[(t + r) % threads], true)))
        })?;
        claimed_count.fetch_add(1, Ordering::AcqRel);
        if k < last_from {
            unclaimed_earlier.fetch_sub(1, Ordering::AcqRel);
        }
        Some(k)
    };
    let slots: Vec<Mutex<Option<I>>> = items.into_iter().map(|i| Mutex::new(Some(i))).collect();
    let (started, finished) = (AtomicUsize::new(0), AtomicUsize::new(0));
    // set by a thread whose item panicked: the items that wait for that item never become
    // ready, so the others stop instead of spinning, and the pool re-raises the panic
    let aborted = AtomicBool::new(false);
    // one list per thread, merged here: a parallel flatten would split the lists into jobs of
    // their own, whose joins cost more than the merge
    let per_thread: Vec<Vec<(usize, O, f64)>> = (0..threads)
        .into_par_iter()
        .map(|t| {
            started.fetch_add(1, Ordering::AcqRel);
            // counts this thread finished however it leaves, by a panic too
            let done = Finished {
                finished: &finished,
                aborted: &aborted,
            };
            let mut out = Vec::new();
            let mut follow_ups = Vec::new();
            loop {
                if let Some(k) = follow_ups.pop().or_else(|| claim(t)) {
                    let item = slots[k].lock().unwrap_or_else(|e| e.into_inner()).take();
                    if let Some(item) = item {
                        let (result, seconds) = timed(&f, item);
                        out.push((k, result, seconds));
                    }
                    // the last colour's items this one readies, while they are not needed to
                    // fill the region's end, follow it on this thread, whose cache holds their
                    // data
                    let follow = unclaimed_earlier.load(Ordering::Acquire) > threads;
                    for later in deps.last_ready_after(k) {
                        if follow && !claimed[later].swap(true, Ordering::AcqRel) {
                            claimed_count.fetch_add(1, Ordering::AcqRel);
                            follow_ups.push(later);
                        }
                    }
                } else if claimed_count.load(Ordering::Acquire) == n
                    || aborted.load(Ordering::Acquire)
                {
                    break;
                } else {
                    // the items left wait for items under way
                    std::hint::spin_loop();
                }
            }
            drop(done);
            // once every run is under way, a thread that is done waits for the others here,
            // spinning: parked in the pool it would sleep and cost a wake-up at the join and
            // at the next region (tens of µs on a virtual machine). A run not yet started is
            // left to the pool, which may have to run it on this thread. Past the spin limit
            // (more threads than cores) the wait yields its core.
            if started.load(Ordering::Acquire) == threads {
                let mut spins = 0u32;
                while finished.load(Ordering::Acquire) < threads {
                    if spins < SPIN_LIMIT {
                        spins += 1;
                        std::hint::spin_loop();
                    } else {
                        std::thread::yield_now();
                    }
                }
            }
            out
        })
        .collect();
    let mut results: Vec<Option<O>> = (0..n).map(|_| None).collect();
    for (k, out, seconds) in per_thread.into_iter().flatten() {
        cost[k] = smoothed(cost[k], seconds, fresh);
        results[k] = Some(out);
    }
    every_item(results)
}

/// Counts a thread of a [`map_balanced`] region finished when dropped, and marks the region
/// aborted if the thread is unwinding from a panic in an item.
struct Finished<'a> {
    finished: &'a AtomicUsize,
    aborted: &'a AtomicBool,
}

impl Drop for Finished<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.aborted.store(true, Ordering::Release);
        }
        self.finished.fetch_add(1, Ordering::AcqRel);
    }
}

/// Which items of a [`map_balanced`] region wait for which.
struct Dependencies {
    /// Items each item still waits for.
    waiting: Vec<AtomicUsize>,
    /// Item k unblocks the items `unblocks[unblocks_start[k]..unblocks_start[k + 1]]`.
    unblocks_start: Vec<usize>,
    unblocks: Vec<usize>,
    /// The first item of the last colour.
    last_from: usize,
}

impl Dependencies {
    /// The dependencies of items in colours of `colour_len` items, item k waiting for the
    /// items `waits_for(k)`.
    fn new(colour_len: &[usize], waits_for: impl Fn(usize) -> std::ops::Range<usize>) -> Self {
        let n: usize = colour_len.iter().sum();
        let waiting = (0..n)
            .map(|k| AtomicUsize::new(waits_for(k).len()))
            .collect();
        let mut unblocks_start = vec![0usize; n + 1];
        for k in 0..n {
            for a in waits_for(k) {
                unblocks_start[a + 1] += 1;
            }
        }
        for k in 0..n {
            unblocks_start[k + 1] += unblocks_start[k];
        }
        let mut unblocks = vec![0usize; unblocks_start[n]];
        let mut next = unblocks_start.clone();
        for k in 0..n {
            for a in waits_for(k) {
                unblocks[next[a]] = k;
                next[a] += 1;
            }
        }
        Dependencies {
            waiting,
            unblocks_start,
            unblocks,
            last_from: n - colour_len.last().copied().unwrap_or(0),
        }
    }

    /// Marks item `k` done and returns the items of the last colour that this makes ready
    /// (the earlier colours' items are taken in run order once ready).
    fn last_ready_after(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        self.unblocks[self.unblocks_start[k]..self.unblocks_start[k + 1]]
            .iter()
            .copied()
            .filter(|&later| {
                // every dependant counts the item done, whatever its colour
                self.waiting[later].fetch_sub(1, Ordering::AcqRel) == 1 && later >= self.last_from
            })
    }
}

/// Maps `g(k, item)` over the `items` on this thread and returns the results in item order.
/// The items run in order, except that each item of the last colour runs as soon as it is
/// ready, right after the item that readied it, whose data are still in cache.
fn in_order<I, O>(items: Vec<I>, deps: &Dependencies, mut g: impl FnMut(usize, I) -> O) -> Vec<O> {
    let mut slots: Vec<Option<I>> = items.into_iter().map(Some).collect();
    let mut out: Vec<Option<O>> = slots.iter().map(|_| None).collect();
    let mut next = Vec::new();
    for k in 0..slots.len() {
        next.push(k);
        while let Some(k) = next.pop() {
            if let Some(item) = slots[k].take() {
                out[k] = Some(g(k, item));
                next.extend(deps.last_ready_after(k));
            }
        }
    }
    every_item(out)
}

/// The results of a region, in item order, every item having run once.
fn every_item<O>(results: Vec<Option<O>>) -> Vec<O> {
    results
        .into_iter()
        .map(|o| o.expect("every item runs once"))
        .collect()
}

/// `f(item)` and the time it took [s].
fn timed<I, O>(f: &impl Fn(I) -> O, item: I) -> (O, f64) {
    let start = std::time::Instant::now();
    let out = f(item);
    (out, start.elapsed().as_secs_f64())
}

/// The measured time of an item [s] smoothed into its earlier `cost` [s] (replaced when
/// `fresh`): smoothing over a few steps rides out a preempted item.
fn smoothed(cost: f64, seconds: f64, fresh: bool) -> f64 {
    const KEEP: f64 = 0.75;
    if fresh {
        seconds
    } else {
        KEEP * cost + (1.0 - KEEP) * seconds
    }
}

/// Adds a slab's energies to `sum` and keeps its first blow-up if `sum` has none (slabs added
/// in order).
fn add_result(sum: &mut (ContactEnergy, Option<Blowup>), (e, b): (ContactEnergy, Option<Blowup>)) {
    sum.0 += e;
    sum.1 = sum.1.or(b);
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

    fn drive_mesh_wall(&mut self, m: usize, x: &[V3], v: &[V3]) -> Result<(), DemError> {
        let wall = self.walls.meshes.get_mut(m).ok_or_else(|| {
            DemError::InvalidParameter(format!("there is no mesh wall {m} to drive"))
        })?;
        if wall.motion != MeshMotion::Static {
            return Err(DemError::InvalidParameter(format!(
                "mesh wall {m} has a prescribed motion and cannot be driven"
            )));
        }
        wall.drive(x, v)
            .map_err(|e| DemError::InvalidParameter(format!("mesh wall {m}: {e}")))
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

    #[cfg(test)]
    fn inject_panic(&mut self, step: u64, task: usize) {
        self.injected_panic = Some((step, task));
    }
}

#[cfg(test)]
mod tests {
    use super::{map_balanced, within_particle_limit, Simulation, SimulationConfig};
    use crate::contact::ContactChoice;
    use crate::error::DemError;
    use crate::insertion::Template;
    use crate::materials::{Material, MaterialId, MaterialTable, PairProperties};
    use crate::neighbor::MAX_PARTICLES;
    use crate::particles::Particles;
    use crate::walls::WallSet;
    use nalgebra::Vector3;
    use std::time::Duration;

    /// Runs `f` on a pool of `threads` threads in a thread of its own and returns its result,
    /// or `None` if it has not returned within `limit` (a hang: the thread is left behind).
    fn within<T: Send + 'static>(
        threads: usize,
        limit: Duration,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> Option<T> {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let _ = tx.send(pool.install(f));
        });
        rx.recv_timeout(limit).ok()
    }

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

    /// Whatever the thread count, however uneven the items and however wrong the first
    /// estimate (the second one puts almost all work on the first item, so that the first run
    /// holds it alone and its thread then takes the others from the far end of the next run),
    /// the results come back in item order, every item once, every item of the later colours
    /// starts after the items it waits for have finished, and the cost vector holds one
    /// measured time per item [s].
    #[test]
    fn balanced_map_keeps_item_order_and_waits() {
        use std::sync::atomic::{AtomicBool, Ordering};
        let estimates: [fn(usize) -> f64; 2] = [|k| (k * k) as f64, |k| ((32 - k) as f64).powi(8)];
        // the pair colours' pattern: item 9 + m waits for items m − 1 and m of the first nine,
        // and update 17 + s for the second-colour item that completes slab s
        let waits_for = |k: usize| match (k.checked_sub(17), k.checked_sub(9)) {
            (Some(s), _) => 9 + s.div_ceil(2)..10 + s.div_ceil(2),
            (_, Some(m)) => m.max(1) - 1..(m + 1).min(9),
            _ => 0..0,
        };
        for (threads, estimate) in [1, 2, 3]
            .into_iter()
            .flat_map(|t| estimates.map(|e| (t, e)))
        {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut cost = Vec::new();
            for round in 0..3 {
                let items: Vec<usize> = (0..32).collect();
                let done: Vec<AtomicBool> = (0..32).map(|_| AtomicBool::new(false)).collect();
                let out = pool.install(|| {
                    map_balanced(items, &[9, 8, 15], waits_for, &mut cost, estimate, |k| {
                        let ready = waits_for(k).all(|a| done[a].load(Ordering::Acquire));
                        // uneven work: the last items of each colour cost the most
                        let mut x = 0u64;
                        for i in 0..((k % 9) as u64 * 4_000) {
                            x = x.wrapping_mul(31).wrapping_add(i);
                        }
                        done[k].store(true, Ordering::Release);
                        (k, ready, std::hint::black_box(x) | 1)
                    })
                });
                let order: Vec<usize> = out.iter().map(|o| o.0).collect();
                assert_eq!(
                    order,
                    (0..32).collect::<Vec<_>>(),
                    "threads {threads} round {round}"
                );
                assert!(out.iter().all(|o| o.1), "threads {threads} round {round}");
                if threads > 1 {
                    assert_eq!(cost.len(), 32);
                    // measured seconds (far below 1) replace the estimates after one call
                    assert!(cost.iter().all(|&c| (0.0..1.0).contains(&c)), "{cost:?}");
                }
            }
        }
    }

    /// An item that panics while the items of the later colours wait for it: the other
    /// threads stop instead of spinning for ever, and the panic reaches the caller, at every
    /// thread count (before the fix, 2 or more threads never returned). The limit of 20 s is
    /// some thousand times the region's run time.
    #[test]
    fn a_panicking_item_stops_the_region_and_reaches_the_caller() {
        let waits_for = |k: usize| match k.checked_sub(4) {
            Some(m) => m.max(1) - 1..(m + 1).min(4),
            None => 0..0,
        };
        for threads in [1, 2, 3] {
            let outcome = within(threads, Duration::from_secs(20), move || {
                std::panic::catch_unwind(|| {
                    let mut cost = Vec::new();
                    map_balanced(
                        (0..9).collect(),
                        &[4, 5],
                        waits_for,
                        &mut cost,
                        |_| 1.0,
                        |k| {
                            assert_ne!(k, 1, "item {k} fails");
                            k
                        },
                    )
                })
                .map_err(|payload| *payload.downcast::<String>().unwrap())
            });
            let message = outcome.expect("the region hangs").unwrap_err();
            assert_eq!(
                message,
                "assertion `left != right` failed: item 1 fails\n  left: 1\n right: 1"
            );
        }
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
