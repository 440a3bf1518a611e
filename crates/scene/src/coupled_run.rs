//! The run of particles on a plate: the DEM run loop with the coupling as its engine and the
//! plate's outputs as further observers: `energy.csv` with the plate's terms,
//! `plate_support.csv`, `plate_NNNNNN.vtu` frames in `plate.pvd`, and a `plate` object in
//! `summary.json`.
use crate::checkpointing::{
    open_collection, open_series, remove_frames_from, save_collection, save_series, unfit,
    RunControl,
};
use crate::coupled::{schedule_name, CoupledPlate, CoupledScene};
use crate::dem_run::{Dem, DemRun};
use crate::driver::Observe;
use crate::plate::node_sum;
use crate::plate_run::write_plate_vtu;
use crate::run::{finish_run, run_dem, thread_pool, Progress, RunError, RunOptions, Summary};
use crate::scene::Scene;
use serde::Serialize;
use std::path::{Path, PathBuf};
use tephra_couple::prelude::{CoupledEnergy, Coupling, Plate, Schedule};
use tephra_dem::insertion::Template;
use tephra_dem::prelude::*;
use tephra_io::checkpoint::{CheckpointError, StateReader, StateWriter};
use tephra_io::prelude::*;

impl Dem for Coupling {
    fn simulation(&self) -> &Simulation {
        Coupling::simulation(self)
    }

    fn insert(&mut self, templates: &[Template]) -> Result<(), DemError> {
        Coupling::insert(self, templates)
    }

    fn run_steps(&mut self, n: u64) -> Result<(), RunError> {
        Ok(Coupling::run_steps(self, n)?)
    }

    fn save_state(&self, w: &mut StateWriter) {
        Coupling::save_state(self, w);
    }

    fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        Coupling::restore_state(self, r)
    }
}

/// Coupled energy-balance error [-] above which the summary warns: the resolved single
/// impact of docs/coupling.md, "The interface bound" closes to 1.9e-3, a step past the interface bound to 0.06–130.
pub const COUPLED_BALANCE_WARNING: f64 = 0.05;

/// The `plate` object of a coupled run's `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PlateCouplingSummary {
    /// `rigid`, `explicit`, `implicit` or `modal`.
    pub schedule: &'static str,
    /// DEM steps per coupling interval (`implicit`, `modal`).
    pub every: Option<u32>,
    /// Modes of a `modal` run.
    pub modes: Option<usize>,
    /// FEM steps per coupling interval (0 `rigid`, the sub-steps of `explicit`).
    pub fem_steps_per_interval: u32,
    /// Impulse the particles gave the plate \[N s\].
    pub impulse_from_particles: [f64; 3],
    /// Impulse the structure received \[N s\].
    pub impulse_to_structure: [f64; 3],
    /// Support reaction at the end: Σ (K u − f) over the constrained DOFs (`rigid`: −Σ f)
    /// \[N\].
    pub support_reaction_final: [f64; 3],
    /// Largest |support reaction| over the output frames \[N\].
    pub support_reaction_peak: f64,
    /// Largest nodal |u| over the output frames \[m\].
    pub max_deflection: f64,
    /// Largest nodal |u| at the end \[m\].
    pub final_deflection: f64,
    /// Plate kinetic energy at the end \[J\].
    pub kinetic_energy: f64,
    /// Plate strain energy at the end \[J\].
    pub strain_energy: f64,
    /// Energy the plate's Rayleigh damping dissipated \[J\].
    pub damping_dissipated: f64,
    /// Energy the plate side of the contact dashpots dissipated (`explicit`, `implicit`,
    /// `modal`) \[J\].
    pub contact_damping_dissipated: f64,
    /// Work of the particles on the plate as the DEM booked it \[J\].
    pub interface_work: f64,
    /// |E_end − E_start − inserted| / scale of the coupled system (DEM ledger + plate).
    pub energy_balance_error: f64,
}

/// The plate's outputs of a coupled run, observing it on the run's schedule.
struct PlateOutputs {
    dir: PathBuf,
    support: CsvSeries,
    energy: Option<CsvSeries>,
    pvd: Option<PvdSeries>,
    frames: usize,
    /// Coupled energy at the start \[J\] and the scale of its balance error \[J\].
    initial: f64,
    scale: f64,
    reaction: [f64; 3],
    reaction_peak: f64,
    max_deflection: f64,
    /// Largest nodal |u| of the last frame \[m\].
    deflection: f64,
    balance_error: f64,
}

/// Columns the coupled `energy.csv` adds to the DEM ledger's.
const PLATE_COLUMNS: [&str; 7] = [
    "plate_kinetic",
    "plate_strain",
    "plate_damping",
    "plate_contact_damping",
    "interface_work",
    "coupled_total",
    "balance_error",
];

impl PlateOutputs {
    /// The plate's outputs of the freshly built `coupling`: new files, or with `resume` (the
    /// section [`Observe::save_state`] wrote) the existing ones cut back to the checkpoint
    /// and the tracked values restored.
    fn open(
        coupling: &Coupling,
        dir: &Path,
        (vtk, ledger): (bool, bool),
        mut resume: Option<&mut StateReader>,
    ) -> Result<Self, IoError> {
        let support = open_series(
            dir.join("plate_support.csv"),
            &["time", "reaction_x", "reaction_y", "reaction_z"],
            resume.as_deref_mut(),
        )?;
        let energy = if ledger {
            let mut header = vec!["time"];
            header.extend(EnergyLedger::COLUMNS);
            header.extend(PLATE_COLUMNS);
            Some(open_series(
                dir.join("energy.csv"),
                &header,
                resume.as_deref_mut(),
            )?)
        } else {
            None
        };
        let pvd = match vtk {
            true => Some(open_collection(
                dir.join("plate.pvd"),
                resume.as_deref_mut(),
            )?),
            false => None,
        };
        // the energy at the start, also for a resumed run (built from the same scene)
        let e = coupling.energy();
        let scale = e
            .total()
            .abs()
            .max(e.dem.kinetic_translational + e.dem.kinetic_rotational + e.dem.potential.abs());
        let mut outputs = PlateOutputs {
            dir: dir.to_path_buf(),
            support,
            energy,
            pvd,
            frames: 0,
            initial: e.total(),
            scale,
            reaction: [0.0; 3],
            reaction_peak: 0.0,
            max_deflection: 0.0,
            deflection: 0.0,
            balance_error: 0.0,
        };
        if let Some(r) = resume {
            outputs.frames = r.u64().map_err(unfit)? as usize;
            for x in &mut outputs.reaction {
                *x = r.f64().map_err(unfit)?;
            }
            outputs.reaction_peak = r.f64().map_err(unfit)?;
            outputs.max_deflection = r.f64().map_err(unfit)?;
            outputs.deflection = r.f64().map_err(unfit)?;
            outputs.balance_error = r.f64().map_err(unfit)?;
            remove_frames_from(dir, outputs.frames, |k| format!("plate_{k:06}.vtu"));
        }
        Ok(outputs)
    }

    /// The summary's `plate` object at the end of `run`.
    fn summary(&self, coupling: &Coupling) -> PlateCouplingSummary {
        let schedule = coupling.schedule();
        let (every, modes) = match schedule {
            Schedule::Implicit { every } | Schedule::QuasiStatic { every } => (Some(every), None),
            Schedule::Modal { modes, every } => (Some(every), Some(modes)),
            Schedule::Rigid | Schedule::Explicit { .. } => (None, None),
        };
        let energy = coupling.energy();
        PlateCouplingSummary {
            schedule: schedule_name(schedule),
            every,
            modes,
            fem_steps_per_interval: coupling.fem_steps_per_interval(),
            impulse_from_particles: coupling.impulse_from_particles().into(),
            impulse_to_structure: coupling.impulse_to_structure().into(),
            support_reaction_final: self.reaction,
            support_reaction_peak: self.reaction_peak,
            max_deflection: self.max_deflection,
            final_deflection: self.deflection,
            kinetic_energy: energy.plate.kinetic,
            strain_energy: energy.plate.strain,
            damping_dissipated: energy.plate.damping,
            contact_damping_dissipated: energy.plate.contact_damping,
            interface_work: energy.interface_work(),
            energy_balance_error: self.balance_error,
        }
    }
}

/// The interface force on the plate now, as a full DOF vector \[N\].
fn interface_force(coupling: &Coupling) -> Vec<f64> {
    let surface = coupling.surface();
    let wall = &coupling.simulation().walls().meshes[coupling.plate_wall()];
    let mut per_vertex = vec![Vector3::zeros(); surface.nodes().len()];
    surface.add_nodal_forces(wall.contact_loads(), &mut per_vertex);
    let mut f = vec![0.0; coupling.model().dofs().n_dofs()];
    for (&n, v) in surface.nodes().iter().zip(&per_vertex) {
        for d in 0..3 {
            f[3 * n + d] += v[d];
        }
    }
    f
}

/// The support reaction of the plate now \[N\]: Σ (K u − f) over the constrained DOFs, f the
/// interface force — the elastic force through the supports, what a stiff load cell reads
/// (the consistent-mass inertia M a and the damping C v at the supports are left out; with
/// lumped mass and α-only damping they are zero) — and −Σ f for `rigid`.
fn support_reaction(coupling: &Coupling) -> [f64; 3] {
    let f = interface_force(coupling);
    match coupling.displacement() {
        Some(u) => node_sum(&coupling.model().reactions(&u, &f)),
        None => node_sum(&f).map(|x| -x),
    }
}

impl Observe<DemRun<'_, Coupling>> for PlateOutputs {
    fn observe(&mut self, run: &DemRun<'_, Coupling>) -> Result<(), IoError> {
        let coupling = &run.engine;
        let t = coupling.simulation().time();
        self.reaction = support_reaction(coupling);
        let [x, y, z] = self.reaction;
        self.reaction_peak = self.reaction_peak.max((x * x + y * y + z * z).sqrt());
        self.support.push(&[t, x, y, z])?;
        let n = coupling.model().dofs().n_dofs();
        let u = coupling.displacement().unwrap_or_else(|| vec![0.0; n]);
        let deflection = u
            .chunks_exact(3)
            .map(|c| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt())
            .fold(0.0, f64::max);
        self.max_deflection = self.max_deflection.max(deflection);
        self.deflection = deflection;
        let e: CoupledEnergy = coupling.energy();
        let total = e.total();
        // the energy the streams brought in joins the scale, as in a DEM run's summary: a
        // scene that starts empty has no initial energy to measure the error against
        let scale = self.scale.max(run.inserted_energy.abs());
        let left: f64 = coupling
            .simulation()
            .left_domain()
            .iter()
            .map(|l| l.energy)
            .sum();
        self.balance_error = if scale > 0.0 {
            (total + left - self.initial - run.inserted_energy).abs() / scale
        } else {
            0.0
        };
        if let Some(energy) = &mut self.energy {
            let mut row = vec![t];
            row.extend(e.dem.values());
            row.extend([
                e.plate.kinetic,
                e.plate.strain,
                e.plate.damping,
                e.plate.contact_damping,
                e.interface_work(),
                total,
                self.balance_error,
            ]);
            energy.push(&row)?;
        }
        if let Some(pvd) = &mut self.pvd {
            let name = format!("plate_{:06}.vtu", self.frames);
            let v = coupling.velocity().unwrap_or_else(|| vec![0.0; n]);
            write_plate_vtu(&self.dir.join(&name), coupling.model(), &u, Some(&v))?;
            pvd.push(t, &name)?;
        }
        self.frames += 1;
        Ok(())
    }

    fn sync(&mut self) -> Result<(), IoError> {
        self.support.sync()?;
        if let Some(energy) = &mut self.energy {
            energy.sync()?;
        }
        if let Some(pvd) = &mut self.pvd {
            pvd.sync()?;
        }
        Ok(())
    }

    /// Syncs and appends the state in the order [`PlateOutputs::open`] reads it.
    fn save_state(&mut self, w: &mut StateWriter) -> Result<(), IoError> {
        Observe::<DemRun<'_, Coupling>>::sync(self)?;
        save_series(w, &self.support);
        if let Some(energy) = &self.energy {
            save_series(w, energy);
        }
        if let Some(pvd) = &self.pvd {
            save_collection(w, pvd);
        }
        w.u64(self.frames as u64);
        self.reaction.iter().for_each(|&x| w.f64(x));
        w.f64(self.reaction_peak);
        w.f64(self.max_deflection);
        w.f64(self.deflection);
        w.f64(self.balance_error);
        Ok(())
    }
}

/// The coupling of `scene`'s particles to `plate`, at its initial state.
pub(crate) fn build_coupling(scene: &Scene, plate: CoupledPlate) -> Result<Coupling, RunError> {
    let mut coupling = Coupling::build(
        scene.config,
        scene.contact,
        scene.materials.clone(),
        scene.particles.clone(),
        scene.walls.clone(),
        Plate {
            model: plate.model,
            loaded_nodes: plate.loaded_nodes,
            material: plate.material,
            damping: plate.damping,
        },
        plate.schedule,
    )?;
    coupling.set_limits(scene.limits)?;
    Ok(coupling)
}

/// Runs the coupled `scene` into `out_dir` (created if needed): the outputs of [`crate::run()`]
/// (the plate's surface is the mesh wall `plate`: `pressure_plate.csv`, `wall_plate_*.vtu`),
/// with `energy.csv` extended by the plate's kinetic and strain energy, the interface work,
/// the coupled total and its balance error; `plate_support.csv` (time and the support
/// reaction, N); `plate_NNNNNN.vtu` in `plate.pvd` (displacement, velocity, von Mises) if
/// `output.vtk`; `summary.json` with a `plate` object ([`PlateCouplingSummary`]), also on
/// failure.
pub fn run_coupled<F>(
    scene: CoupledScene,
    out_dir: &Path,
    options: &RunOptions,
    observer: F,
) -> Result<Summary, RunError>
where
    F: FnMut(Progress) + Send,
{
    run_coupled_with(scene, out_dir, options, RunControl::default(), observer)
}

/// [`run_coupled`] with checkpoints, an interrupt and a resume, as [`crate::run_with`]: the
/// plate's state (integrator, sub-step counter, pending impulses) is in every checkpoint.
/// A coupled balance error above [`COUPLED_BALANCE_WARNING`] is a warning of the summary.
pub fn run_coupled_with<F>(
    scene: CoupledScene,
    out_dir: &Path,
    options: &RunOptions,
    control: RunControl,
    observer: F,
) -> Result<Summary, RunError>
where
    F: FnMut(Progress) + Send,
{
    let (pool, threads) = thread_pool(out_dir, options, scene.scene.threads)?;
    pool.install(|| {
        let CoupledScene { scene, plate } = scene;
        let coupling = build_coupling(&scene, plate)?;
        let ledger = !scene.contact.no_energy_ledger;
        let mut section = control
            .resume
            .map(|cp| cp.section("output.1"))
            .transpose()?;
        let files = (scene.output.vtk, ledger);
        let mut outputs = PlateOutputs::open(&coupling, out_dir, files, section.as_mut())?;
        if let Some(r) = section {
            r.finish()?;
        }
        let mut out = run_dem(
            &scene,
            coupling,
            &mut outputs,
            false,
            out_dir,
            threads,
            control,
            observer,
        )?;
        let plate = outputs.summary(&out.run.engine);
        if ledger && plate.energy_balance_error > COUPLED_BALANCE_WARNING {
            out.summary.warnings.push(format!(
                "the coupled energy balance is off by {:.1} % of the energy in play: the interface did not conserve energy at this step (see `tephra check`'s coupling bound, docs/coupling.md, 'The interface bound')",
                100.0 * plate.energy_balance_error
            ));
        }
        out.summary.energy_balance_relative_error = ledger.then_some(plate.energy_balance_error);
        out.summary.plate = Some(plate);
        finish_run(out_dir, out.summary, out.stop)
    })
}
