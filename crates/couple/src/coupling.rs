//! A DEM simulation and a finite-element plate advanced together (design.md, the coupled step).
//!
//! Every DEM step, the force of each contact on the plate's wall is spread to the face nodes
//! ([`LoadedSurface::add_nodal_forces`]) and booked as impulse with the integrator's own
//! trapezoidal weights, Δt/2 (F(tₙ) + F(tₙ₊₁)): exactly the impulse the particles received
//! back. After every coupling interval of k DEM steps the plate is advanced over kΔt under the
//! constant nodal force J/(kΔt), J the interval's booked impulse, so that the structure
//! receives the particles' impulse whatever k. Over the next interval the wall moves along
//! the trajectory of that advance, its positions interpolated linearly between the start and
//! end states and its velocity the interval's mean, (u_end − u_start)/(kΔt), the velocity the
//! wall really moves with (for Newmark's average acceleration exactly the mean of its end
//! velocities; for central difference the mean of its half-step velocities). The wall lags
//! the plate by one interval: the staggering error of a partitioned scheme, O(kΔt) in the
//! energy exchanged. The wall's side of each contact's normal dashpot does not go through the
//! booked impulse, which would apply it a step late: the plate integrates it in its own steps
//! and returns its impulse to the particle (`coupling/dashpot.rs`, docs/coupling.md, "The
//! dashpot in the plate's step"). For `implicit`, whose Newmark step cannot resolve the
//! surface nodes, the contact springs' response to the plate's own motion is solved with the
//! step too (`coupling/spring.rs`, "The contact spring in the plate's solve").
use crate::error::CoupleError;
use crate::reaction::SupportRows;
use crate::surface::LoadedSurface;
use nalgebra::Vector3;
use tephra_dem::contact::ContactChoice;
use tephra_dem::diagnostics::EnergyLedger;
use tephra_dem::error::DemError;
use tephra_dem::insertion::Template;
use tephra_dem::materials::MaterialTable;
use tephra_dem::particles::Particles;
use tephra_dem::simulation::{Limits, Simulation, SimulationConfig};
use tephra_dem::walls::{WallMaterial, WallSet};
use tephra_fem::boundary::add_nodal_force;
use tephra_fem::model::FemModel;
use tephra_fem::solver::{
    damped_critical_time_step, CentralDifference, Newmark, RayleighDamping, StaticSolver,
    TimeIntegrator,
};

type V3 = Vector3<f64>;

mod checkpoint;
mod contacts;
mod dashpot;
mod modal;
mod spring;

use contacts::{ContactImpulses, PlateContact};
use dashpot::Dashpots;
use modal::ModalPlate;
use spring::Springs;

/// How the plate advances with the particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Schedule {
    /// No FEM in the loop: the loaded surface is a fixed mesh wall of the same triangles as
    /// the deformable runs, and its nodal impulses are still booked.
    Rigid,
    /// Central difference with lumped mass after every DEM step, in equal sub-steps of at
    /// most `safety` × its critical step (0 < `safety` ≤ 1).
    Explicit {
        /// Fraction of the critical step [-].
        safety: f64,
    },
    /// Newmark average acceleration with lumped mass, factorised once, one step per `every`
    /// DEM steps under their impulse as the mean force.
    Implicit {
        /// DEM steps per coupling interval, k ≥ 1.
        every: u32,
    },
    /// The plate's lowest `modes` natural modes (mass-normalised, Rayleigh damping as modal
    /// damping ζᵢ = α/(2ωᵢ) + βωᵢ/2 < 1), each advanced exactly under the interval's mean
    /// modal force every `every` DEM steps; the surface moves as Σ φᵢ qᵢ.
    Modal {
        /// Number of modes n ≥ 1.
        modes: usize,
        /// DEM steps per coupling interval, k ≥ 1.
        every: u32,
    },
    /// A static solve K u = f̄ with the factorisation of K reused, every `every` DEM steps
    /// under their impulse as the mean force: no inertia or damping in the plate, for slow
    /// filling (silos) where the plate's transients do not matter.
    QuasiStatic {
        /// DEM steps per coupling interval, k ≥ 1.
        every: u32,
    },
}

/// The deformable plate of a coupled run.
#[derive(Debug)]
pub struct Plate {
    /// The finite-element model (mesh, material, constraints).
    pub model: FemModel,
    /// Mesh nodes of the loaded surface (a node set such as `z_max`): the boundary faces
    /// whose nodes all lie here become the wall.
    pub loaded_nodes: Vec<usize>,
    /// Material of the wall for the contact law.
    pub material: WallMaterial,
    /// Rayleigh damping of the plate.
    pub damping: RayleighDamping,
}

/// Kinetic and strain energy of the plate, and what its damping dissipated [J].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlateEnergy {
    /// ½ vᵀ M v with the lumped mass both time integrators carry (`explicit`, `implicit`) [J].
    pub kinetic: f64,
    /// ½ uᵀ K u [J].
    pub strain: f64,
    /// Energy the Rayleigh damping dissipated since the start (zero without damping) [J].
    pub damping: f64,
    /// Energy the plate side of the contacts' normal dashpots dissipated since the start
    /// (`explicit`, `implicit` and `modal`, which integrate it in the plate's steps; zero for
    /// `rigid` and `quasi_static`) [J].
    pub contact_damping: f64,
}

impl PlateEnergy {
    /// Kinetic plus strain energy plus the dissipation of the plate's damping and of its side
    /// of the contact dashpots: what the particles' work on the plate went into [J].
    pub fn total(&self) -> f64 {
        self.kinetic + self.strain + self.damping + self.contact_damping
    }
}

/// The structure's integrator.
#[derive(Debug)]
enum Structure {
    Rigid,
    Explicit(CentralDifference),
    Implicit(Newmark),
    Modal(ModalPlate),
    /// The factorised stiffness and the full displacement of the last solve [m].
    QuasiStatic(StaticSolver, Vec<f64>),
}

/// The energies of a coupled run [J].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CoupledEnergy {
    /// The DEM ledger; its wall work includes the work the plate did on the particles.
    pub dem: EnergyLedger,
    /// The plate's kinetic and strain energy.
    pub plate: PlateEnergy,
}

impl CoupledEnergy {
    /// Particle kinetic and potential energy, contact elastic energy and dissipation, plus the
    /// plate's energy [J]: conserved by the coupled system when the plate is its only moving
    /// wall (the DEM books the work of all walls in one sum), up to the staggering and
    /// integration errors.
    pub fn total(&self) -> f64 {
        self.dem.total() + self.dem.wall_work + self.plate.total()
    }

    /// Work the particles did on the plate as the DEM booked it (force × wall velocity ×
    /// Δt), when the plate is the only moving wall [J]; the plate's energy minus this is the
    /// energy error of the interface.
    pub fn interface_work(&self) -> f64 {
        -self.dem.wall_work
    }
}

/// A DEM simulation whose mesh wall is the loaded surface of a finite-element plate.
#[derive(Debug)]
pub struct Coupling {
    sim: Simulation,
    /// Index of the plate's wall among the simulation's mesh walls.
    wall: usize,
    surface: LoadedSurface,
    model: FemModel,
    schedule: Schedule,
    structure: Structure,
    /// DEM steps per coupling interval.
    every: u32,
    /// FEM steps per coupling interval.
    substeps: u32,
    /// DEM steps taken in the current interval.
    in_interval: u32,
    /// Nodal forces of the last evaluation, per wall vertex [N].
    force: Vec<V3>,
    /// The next evaluation's nodal forces [N].
    next_force: Vec<V3>,
    /// Impulse booked in the current interval, per wall vertex [N s].
    interval_impulse: Vec<V3>,
    /// Impulse from the particles since the start, per wall vertex [N s].
    nodal_impulse: Vec<V3>,
    /// Impulse handed to the structure since the start [N s].
    impulse_to_structure: V3,
    /// Wall vertex displacements at the start and at the end of the last FEM advance [m].
    previous: Vec<V3>,
    current: Vec<V3>,
    /// Zero full-DOF load (the interface forces go through the integrator's queue).
    zero_load: Vec<f64>,
    /// Wall vertex positions [m] and velocities [m/s] handed to the DEM.
    drive: (Vec<V3>, Vec<V3>),
    /// Rayleigh damping of the plate.
    damping: RayleighDamping,
    /// The constrained rows of K and M, summed per direction.
    supports: SupportRows,
    /// Mean support reaction over the last interval [N].
    support_reaction: V3,
    /// Impulse of the support reactions since the start [N s].
    support_impulse: V3,
    /// Energy the plate side of the contact dashpots dissipated since the start: what the
    /// dampers took from the plate less the work their impulses did on the particles [J].
    contact_damping: f64,
    /// The contacts on the plate booked in the current interval (for `implicit` also those of
    /// the last interval's last evaluation, whose force is half in this interval's impulse).
    plate_contacts: Vec<PlateContact>,
}

impl Coupling {
    /// Builds the DEM simulation with the plate's loaded surface as one more mesh wall (the
    /// last of `walls.meshes`) and the plate's integrator for `schedule`.
    pub fn build(
        config: SimulationConfig,
        choice: ContactChoice,
        materials: MaterialTable,
        particles: Particles,
        mut walls: WallSet,
        plate: Plate,
        schedule: Schedule,
    ) -> Result<Self, CoupleError> {
        let Plate {
            model,
            loaded_nodes,
            material,
            damping,
        } = plate;
        let surface = LoadedSurface::try_new(&model, &loaded_nodes)?;
        let wall = walls.meshes.len();
        let dt = config.time_step;
        let (structure, every, substeps) = match schedule {
            Schedule::Rigid => (Structure::Rigid, 1, 0),
            Schedule::Explicit { safety } => {
                if !(safety > 0.0 && safety <= 1.0) {
                    return Err(CoupleError::InvalidInput(format!(
                        "explicit safety factor must lie in (0, 1], got {safety}"
                    )));
                }
                let critical = damped_critical_time_step(&model, damping);
                let m = (dt / (safety * critical)).ceil().max(1.0) as u32;
                let cd = CentralDifference::new(&model, dt / m as f64, damping);
                (Structure::Explicit(cd), 1, m)
            }
            Schedule::Implicit { every } => {
                if every == 0 {
                    return Err(CoupleError::InvalidInput(
                        "implicit coupling needs every ≥ 1".into(),
                    ));
                }
                let nm = Newmark::try_new_lumped(&model, every as f64 * dt, damping)?;
                (Structure::Implicit(nm), every, 1)
            }
            Schedule::Modal { modes, every } => {
                if every == 0 || modes == 0 {
                    return Err(CoupleError::InvalidInput(
                        "modal coupling needs modes ≥ 1 and every ≥ 1".into(),
                    ));
                }
                let plate = ModalPlate::try_new(&model, modes, damping)?;
                (Structure::Modal(plate), every, 1)
            }
            Schedule::QuasiStatic { every } => {
                if every == 0 {
                    return Err(CoupleError::InvalidInput(
                        "quasi-static coupling needs every ≥ 1".into(),
                    ));
                }
                let u = model.expand_displacement(&vec![0.0; model.dofs().n_free()]);
                (
                    Structure::QuasiStatic(StaticSolver::try_new(&model)?, u),
                    every,
                    1,
                )
            }
        };
        // a plate with inertia integrates the wall side of the contact dashpots in its own
        // steps (`dashpot.rs`)
        let mut plate_wall = surface.mesh_wall("plate", material)?;
        if !matches!(structure, Structure::Rigid | Structure::QuasiStatic(..)) {
            plate_wall = plate_wall.with_structure_dashpot();
        }
        walls.meshes.push(plate_wall);
        let sim = Simulation::build(config, choice, materials, particles, walls)?;
        let supports = SupportRows::new(&model);
        let n_dofs = model.dofs().n_dofs();
        let nv = surface.nodes().len();
        let mut force = vec![V3::zeros(); nv];
        surface.add_nodal_forces(sim.walls().meshes[wall].contact_loads(), &mut force);
        Ok(Coupling {
            zero_load: vec![0.0; n_dofs],
            sim,
            wall,
            surface,
            model,
            schedule,
            structure,
            every,
            substeps,
            in_interval: 0,
            force,
            next_force: vec![V3::zeros(); nv],
            interval_impulse: vec![V3::zeros(); nv],
            nodal_impulse: vec![V3::zeros(); nv],
            impulse_to_structure: V3::zeros(),
            previous: vec![V3::zeros(); nv],
            current: vec![V3::zeros(); nv],
            drive: (vec![V3::zeros(); nv], vec![V3::zeros(); nv]),
            damping,
            supports,
            support_reaction: V3::zeros(),
            support_impulse: V3::zeros(),
            contact_damping: 0.0,
            plate_contacts: Vec::new(),
        })
    }

    /// Advances one DEM step, and the plate at the end of each coupling interval.
    pub fn step(&mut self) -> Result<(), CoupleError> {
        if !matches!(self.structure, Structure::Rigid) {
            self.drive_wall((self.in_interval + 1) as f64 / self.every as f64)?;
        }
        self.sim.step()?;
        self.book_contacts();
        self.in_interval += 1;
        if self.in_interval == self.every {
            self.in_interval = 0;
            self.advance_structure()?;
            self.check_plate()?;
        }
        Ok(())
    }

    /// The largest extent of the loaded surface [m]: no displacement of a sane plate
    /// reaches it.
    pub fn plate_size(&self) -> f64 {
        let x = self.surface.reference_positions();
        let (lo, hi) = x.iter().fold(
            (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY)),
            |(lo, hi), x| (lo.inf(x), hi.sup(x)),
        );
        (hi - lo).max()
    }

    /// An error if a loaded node's displacement is not finite or exceeds the plate's size
    /// ([`Coupling::plate_size`]): the node of the largest (a non-finite one first), its
    /// displacement, and the plate's explicit critical step against the step it takes.
    fn check_plate(&self) -> Result<(), CoupleError> {
        let size = self.plate_size();
        let magnitude = |u: &V3| {
            if u.iter().all(|c| c.is_finite()) {
                u.norm()
            } else {
                f64::INFINITY
            }
        };
        let Some((k, u)) = self
            .current
            .iter()
            .enumerate()
            .max_by(|a, b| magnitude(a.1).total_cmp(&magnitude(b.1)))
            .filter(|(_, u)| magnitude(u) > size)
        else {
            return Ok(());
        };
        let interval = self.every as f64 * self.sim.time_step();
        Err(CoupleError::Diverged {
            step: self.sim.steps(),
            node: self.surface.nodes()[k],
            displacement: (*u).into(),
            bound: size,
            critical_step: damped_critical_time_step(&self.model, self.damping),
            plate_step: interval / self.substeps.max(1) as f64,
        })
    }

    /// Advances `n` DEM steps.
    pub fn run_steps(&mut self, n: u64) -> Result<(), CoupleError> {
        (0..n).try_for_each(|_| self.step())
    }

    /// Places the wall at fraction `theta` of the last FEM advance, moving with its mean
    /// velocity.
    fn drive_wall(&mut self, theta: f64) -> Result<(), CoupleError> {
        let (x, v) = &mut self.drive;
        let (a, b) = (&self.previous, &self.current);
        let rate = 1.0 / (self.every as f64 * self.sim.time_step());
        for (k, x0) in self.surface.reference_positions().iter().enumerate() {
            let du = b[k] - a[k];
            x[k] = x0 + a[k] + theta * du;
            v[k] = du * rate;
        }
        Ok(self.sim.drive_mesh_wall(self.wall, x, v)?)
    }

    /// Books the impulse of the step just taken, Δt/2 (F_old + F_new), node by node, and
    /// its contacts on the plate.
    fn book_contacts(&mut self) {
        let dt = self.sim.time_step();
        let h = 0.5 * dt;
        self.next_force.fill(V3::zeros());
        let wall = &self.sim.walls().meshes[self.wall];
        let loads = wall.contact_loads();
        self.surface.add_nodal_forces(loads, &mut self.next_force);
        if wall.structure_dashpot() {
            let ids = &self.sim.particles().id;
            // the evaluation at the end of step j of k: its force is in the trapezoids of
            // steps j and j + 1
            let j = self.in_interval + 1;
            let theta = j as f64 / self.every as f64;
            let weight = if j < self.every { dt } else { h };
            let contacts = PlateContact::of_loads(loads, ids, (dt, theta, weight));
            self.plate_contacts.extend(contacts);
        }
        for k in 0..self.force.len() {
            let j = h * (self.force[k] + self.next_force[k]);
            self.interval_impulse[k] += j;
            self.nodal_impulse[k] += j;
        }
        std::mem::swap(&mut self.force, &mut self.next_force);
    }

    /// Advances the plate over the interval under its mean nodal force and, for the
    /// schedules with inertia, the wall side of the interval's contact dashpots
    /// ([`Dashpots`]); takes the new surface state, books the interval's mean support
    /// reaction and gives the particles the dampers' impulses.
    fn advance_structure(&mut self) -> Result<(), CoupleError> {
        let interval = self.every as f64 * self.sim.time_step();
        let forces: Vec<[f64; 3]> = self
            .interval_impulse
            .iter()
            .map(|j| (j / interval).into())
            .collect();
        let nodes = self.surface.nodes();
        let mut load = vec![0.0; self.model.dofs().n_dofs()];
        for (&n, f) in nodes.iter().zip(&forces) {
            add_nodal_force(&mut load, &[n], *f);
        }
        let total_force: V3 = forces.iter().map(|f| V3::from(*f)).sum();
        let contacts = std::mem::take(&mut self.plate_contacts);
        let mut dashpots = Dashpots::new(&self.surface, &contacts);
        let mut springs = Springs::default();
        if matches!(self.structure, Structure::Implicit(_)) {
            springs = Springs::new(&self.surface, &contacts);
            // the last evaluation's other half falls in the next interval, at its start
            self.plate_contacts = contacts
                .iter()
                .filter(|c| c.theta == 1.0)
                .map(PlateContact::carried)
                .collect();
        }
        let damping = self.damping;
        let model = &self.model;
        let (u0, v0, u_mean) = match &mut self.structure {
            Structure::Rigid => {
                self.impulse_to_structure += self.interval_impulse.iter().sum::<V3>();
                self.interval_impulse.fill(V3::zeros());
                // a rigid plate rests on its supports: they take the whole load
                self.book_reaction(-total_force, interval);
                return Ok(());
            }
            Structure::Modal(plate) => {
                let (q0, qd0) = (plate.q.clone(), plate.qd.clone());
                plate.advance(nodes, &forces, interval);
                dashpots.act(1.0, |g, gamma, tau| plate.damp_along(g, gamma, tau));
                self.impulse_to_structure +=
                    forces.iter().map(|f| V3::from(*f) * interval).sum::<V3>();
                self.interval_impulse.fill(V3::zeros());
                std::mem::swap(&mut self.previous, &mut self.current);
                for (k, &n) in nodes.iter().enumerate() {
                    self.current[k] = V3::from_fn(|d, _| plate.value(&plate.q, 3 * n + d));
                }
                let rate = plate.mean_momentum_rate(&q0, &qd0, interval, damping.alpha);
                let damper_force = dashpots.impulses.total_impulse() / interval;
                dashpots.impulses.add_mean_force(&mut load, interval);
                self.book_reaction(rate - total_force - damper_force, interval);
                return self.return_dashpot_impulses(dashpots);
            }
            Structure::QuasiStatic(solver, u) => {
                *u = solver.solve(model, &load);
                self.impulse_to_structure +=
                    forces.iter().map(|f| V3::from(*f) * interval).sum::<V3>();
                self.interval_impulse.fill(V3::zeros());
                std::mem::swap(&mut self.previous, &mut self.current);
                for (k, &n) in nodes.iter().enumerate() {
                    self.current[k] = V3::new(u[3 * n], u[3 * n + 1], u[3 * n + 2]);
                }
                let reaction = self.supports.static_reaction(u, &load);
                self.book_reaction(reaction, interval);
                return Ok(());
            }
            Structure::Explicit(cd) => {
                let start = (cd.displacement().to_vec(), cd.velocity().to_vec());
                let mut u_mean = vec![0.0; start.0.len()];
                let weight = 1.0 / self.substeps as f64;
                for _ in 0..self.substeps {
                    cd.apply_nodal_forces(nodes, &forces);
                    dashpots.act(weight, |g, gamma, tau| cd.damp_along(model, g, gamma, tau));
                    let mean = (weight, &mut u_mean[..]);
                    self.impulse_to_structure +=
                        Self::sub_step(cd, model, &forces, &self.zero_load, mean)?;
                }
                (start.0, start.1, u_mean)
            }
            Structure::Implicit(nm) => {
                let start = (nm.displacement().to_vec(), nm.velocity().to_vec());
                let states = (&self.previous[..], &self.current[..]);
                let mut loaded = forces.clone();
                springs.add_known_forces(states, interval, &mut loaded);
                nm.apply_nodal_forces(nodes, &loaded);
                nm.step_with_springs(model, &self.zero_load, &springs.ground_springs(interval))?;
                let u = nm.displacement();
                let next: Vec<V3> = nodes
                    .iter()
                    .map(|&n| V3::new(u[3 * n], u[3 * n + 1], u[3 * n + 2]))
                    .collect();
                springs.settle((states.0, states.1, &next));
                self.impulse_to_structure += total_force * interval;
                // the dampers act over the interval after the step (Lie splitting)
                dashpots.act(1.0, |g, gamma, tau| nm.damp_along(model, g, gamma, tau));
                nm.settle_kicks(model);
                (start.0, start.1, Vec::new())
            }
        };
        self.interval_impulse.fill(V3::zeros());
        std::mem::swap(&mut self.previous, &mut self.current);
        let integrator: &dyn TimeIntegrator = match &self.structure {
            Structure::Explicit(cd) => cd,
            Structure::Implicit(nm) => nm,
            _ => unreachable!("the other schedules returned above"),
        };
        let (u, v) = (integrator.displacement(), integrator.velocity());
        for (k, &n) in nodes.iter().enumerate() {
            self.current[k] = V3::new(u[3 * n], u[3 * n + 1], u[3 * n + 2]);
        }
        dashpots.impulses.add_mean_force(&mut load, interval);
        springs.impulses.add_mean_force(&mut load, interval);
        let reaction = if matches!(self.structure, Structure::Explicit(_)) {
            let ends = (&u0[..], u);
            let supports = &self.supports;
            supports.central_difference_mean(&u_mean, ends, interval, &load, damping)
        } else {
            // the lumped Newmark holds the load over its step
            let (start, end) = ((&u0[..], &v0[..]), (u, v));
            self.supports.newmark_mean(start, end, &load, damping)
        };
        self.book_reaction(reaction, interval);
        self.return_impulses(&springs.impulses)?;
        self.return_dashpot_impulses(dashpots)
    }

    /// One step of `integrator` under the nodal `forces` [N] already queued; adds its end
    /// displacement times `weight` to `u_mean`; returns the impulse it handed to the
    /// structure [N s].
    fn sub_step(
        integrator: &mut dyn TimeIntegrator,
        model: &FemModel,
        forces: &[[f64; 3]],
        zero_load: &[f64],
        (weight, u_mean): (f64, &mut [f64]),
    ) -> Result<V3, CoupleError> {
        integrator.step(model, zero_load)?;
        u_mean
            .iter_mut()
            .zip(integrator.displacement())
            .for_each(|(m, u)| *m += weight * u);
        let dt = integrator.dt();
        Ok(forces.iter().map(|f| V3::from(*f) * dt).sum::<V3>())
    }

    /// Books the dampers' impulses on the plate and gives the particles the opposite; the
    /// dissipation of the plate side of the dashpots is what the dampers took from the plate
    /// less the work their impulses did on the particles.
    fn return_dashpot_impulses(&mut self, dashpots: Dashpots) -> Result<(), CoupleError> {
        let work = self.return_impulses(&dashpots.impulses)?;
        self.contact_damping += dashpots.dissipated - work;
        Ok(())
    }

    /// Books the mean support `reaction` [N] of an interval of `interval` [s].
    fn book_reaction(&mut self, reaction: V3, interval: f64) {
        self.support_reaction = reaction;
        self.support_impulse += reaction * interval;
    }

    /// Books the `impulses` on the plate and gives the particles the opposite; returns the
    /// work they did on the particles, which the DEM books as the wall's [J].
    fn return_impulses(&mut self, impulses: &ContactImpulses) -> Result<f64, CoupleError> {
        if impulses.is_empty() {
            return Ok(0.0);
        }
        impulses.add_nodal_impulses(&mut self.nodal_impulse);
        self.impulse_to_structure += impulses.total_impulse();
        let particles = impulses.particle_impulses(&self.sim.particles().id);
        Ok(self.sim.apply_wall_impulses(self.wall, &particles)?)
    }

    /// Sets what stops the DEM side ([`Simulation::set_limits`]).
    pub fn set_limits(&mut self, limits: Limits) -> Result<(), CoupleError> {
        Ok(self.sim.set_limits(limits)?)
    }

    /// The DEM simulation (the plate's wall is `walls().meshes[plate_wall()]`).
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Index of the plate's wall among the simulation's mesh walls.
    pub fn plate_wall(&self) -> usize {
        self.wall
    }

    /// The loaded surface and its nodal map.
    pub fn surface(&self) -> &LoadedSurface {
        &self.surface
    }

    /// The plate's model.
    pub fn model(&self) -> &FemModel {
        &self.model
    }

    /// The schedule.
    pub fn schedule(&self) -> Schedule {
        self.schedule
    }

    /// FEM steps per coupling interval (0 for `rigid`, 1 for `implicit`, `modal` and
    /// `quasi_static`).
    pub fn fem_steps_per_interval(&self) -> u32 {
        self.substeps
    }

    /// Impulse the particles gave the plate since the start, per wall vertex
    /// ([`LoadedSurface::nodes`] order) [N s].
    pub fn nodal_impulses(&self) -> &[V3] {
        &self.nodal_impulse
    }

    /// Impulse the particles gave the plate since the start [N s].
    pub fn impulse_from_particles(&self) -> V3 {
        self.nodal_impulse.iter().sum()
    }

    /// Impulse handed to the structure since the start [N s], summed over its steps as
    /// nodal force × step (supported nodes included, whose share goes straight to the
    /// support); equal to [`Coupling::impulse_from_particles`] at the end of each interval.
    pub fn impulse_to_structure(&self) -> V3 {
        self.impulse_to_structure
    }

    /// Mean support reaction over the last coupling interval [N]: the total force the
    /// constrained nodes exert on the plate (a load cell under the supports reads its
    /// negative), from the equation of motion at the constrained DOFs,
    /// Σ_c ((K u + C v + M a)_c − f_c) ([`crate::reaction`]), each term the interval's mean:
    /// - `implicit`: the trapezoidal mean over the Newmark step, ū = (u₀ + u₁)/2,
    ///   v̄ = (v₀ + v₁)/2, ā = (v₁ − v₀)/τ, f̄ = (f_last + f)/2, as average acceleration holds
    ///   the equation at both ends;
    /// - `explicit`: central difference with lumped mass (no M a or α M v at the constrained
    ///   rows), ū the mean of the sub-step displacements, v̄ = (u_end − u_start)/τ; the
    ///   kicks' reaction to O(Δt_FEM/τ);
    /// - `quasi_static`: (K u − f)_c of the static solve;
    /// - `modal`: the momentum balance of the modal plate, R̄ = Σᵢ Γᵢ ((q̇ᵢ − q̇ᵢ⁰)/τ +
    ///   α (qᵢ − qᵢ⁰)/τ) − F̄ (Γᵢ the modes' momentum per unit q̇ᵢ): exact for the modes'
    ///   motion, and −F̄ at rest, which the constrained rows of truncated modes would miss;
    /// - `rigid`: −F̄, the supports take the whole load.
    pub fn support_reaction(&self) -> V3 {
        self.support_reaction
    }

    /// Impulse of the support reactions on the plate since the start [N s]: the sum of
    /// [`Coupling::support_reaction`] × interval.
    pub fn support_impulse(&self) -> V3 {
        self.support_impulse
    }

    /// Full displacement vector of the plate at its last FEM time (`None` for `rigid`) [m].
    pub fn displacement(&self) -> Option<Vec<f64>> {
        match &self.structure {
            Structure::Modal(plate) => {
                let n = self.model.dofs().n_dofs();
                Some((0..n).map(|dof| plate.value(&plate.q, dof)).collect())
            }
            Structure::QuasiStatic(_, u) => Some(u.clone()),
            _ => self.integrator().map(|i| i.displacement().to_vec()),
        }
    }

    /// Full velocity vector of the plate at its last FEM time (`None` for `rigid`) [m/s].
    pub fn velocity(&self) -> Option<Vec<f64>> {
        match &self.structure {
            Structure::Modal(plate) => {
                let n = self.model.dofs().n_dofs();
                Some((0..n).map(|dof| plate.value(&plate.qd, dof)).collect())
            }
            _ => self.integrator().map(|i| i.velocity().to_vec()),
        }
    }

    /// Inserts particles into the DEM (a stream source's, between steps).
    pub fn insert(&mut self, templates: &[Template]) -> Result<(), DemError> {
        self.sim.insert(templates)
    }

    /// Kinetic and strain energy of the plate at its last FEM time and its damping's
    /// dissipation so far (zero for `rigid`; for `modal` that of the modes, ½ Σ q̇² and
    /// ½ Σ ω² q²; for `quasi_static` the strain energy of the last solve and no kinetic
    /// energy) [J].
    pub fn plate_energy(&self) -> PlateEnergy {
        if let Structure::Modal(plate) = &self.structure {
            let sum = |f: &dyn Fn(usize) -> f64| (0..plate.q.len()).map(f).sum::<f64>();
            return PlateEnergy {
                kinetic: 0.5 * sum(&|i| plate.qd[i] * plate.qd[i]),
                strain: 0.5 * sum(&|i| (plate.omega[i] * plate.q[i]).powi(2)),
                damping: plate.dissipated,
                contact_damping: self.contact_damping,
            };
        }
        let dofs = self.model.dofs();
        let pattern = self.model.pattern();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let strain = |u: &[f64]| 0.5 * dot(u, &pattern.sym_mul(self.model.stiffness_values(), u));
        if let Structure::QuasiStatic(_, u) = &self.structure {
            return PlateEnergy {
                kinetic: 0.0,
                strain: strain(&dofs.restrict(u)),
                damping: 0.0,
                contact_damping: 0.0,
            };
        }
        let Some(integrator) = self.integrator() else {
            return PlateEnergy::default();
        };
        let u = dofs.restrict(integrator.displacement());
        let v = dofs.restrict(integrator.velocity());
        let strain = strain(&u);
        // both time integrators carry the lumped mass
        let m = self.model.lumped_mass();
        let kinetic = 0.5 * v.iter().zip(m).map(|(v, m)| m * v * v).sum::<f64>();
        PlateEnergy {
            kinetic,
            strain,
            damping: integrator.damping_dissipation(),
            contact_damping: self.contact_damping,
        }
    }

    /// The DEM energy ledger and the plate's energy [J].
    pub fn energy(&self) -> CoupledEnergy {
        CoupledEnergy {
            dem: self.sim.energy(),
            plate: self.plate_energy(),
        }
    }

    fn integrator(&self) -> Option<&dyn TimeIntegrator> {
        match &self.structure {
            Structure::Rigid | Structure::Modal(_) | Structure::QuasiStatic(..) => None,
            Structure::Explicit(cd) => Some(cd),
            Structure::Implicit(nm) => Some(nm),
        }
    }
}
