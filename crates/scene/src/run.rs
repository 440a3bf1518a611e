//! The run loop: advance a scene to its duration, writing the particle series, the energy and
//! wall CSVs on the output schedule, and `summary.json` at the end (also on failure).
use crate::checkpointing::{
    loop_state, open_collection, open_series, remove_frames_from, save_collection, save_series,
    unfit, write_checkpoint, write_scene_copy, RunControl, CHECKPOINT_FILE,
};
use crate::dem_run::{Dem, DemRun};
use crate::driver::{drive, Control, LoopState, Observe, Schedule, Stop};
use crate::scene::Scene;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;
use tephra_dem::prelude::*;
use tephra_io::checkpoint::{CheckpointError, StateReader, StateWriter};
use tephra_io::prelude::*;

/// Options of a run that are not part of the scene.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Worker threads; overrides the scene's `threads`. Default: the scene's, else all cores.
    pub threads: Option<usize>,
}

/// What a run can fail with.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The DEM core rejected the scene or became unstable.
    #[error("simulation failed: {0}")]
    Dem(#[from] DemError),
    /// The FEM solver failed (e.g. an under-supported plate).
    #[error("plate analysis failed: {0}")]
    Fem(#[from] tephra_fem::prelude::FemError),
    /// The coupled step failed.
    #[error("coupled step failed: {0}")]
    Couple(#[from] tephra_couple::prelude::CoupleError),
    /// Writing the output failed.
    #[error("output failed: {0}")]
    Io(#[from] IoError),
    /// The checkpoint to resume from does not fit the scene.
    #[error("cannot resume: {0}")]
    Checkpoint(#[from] CheckpointError),
    /// The run was interrupted (Ctrl-C): a checkpoint and the summary were written.
    #[error("interrupted at t = {time:e} s; checkpoint written to {}, continue with `tephra resume {}`", .checkpoint.display(), .dir.display())]
    Interrupted {
        /// Simulated time reached \[s\].
        time: f64,
        /// The checkpoint written.
        checkpoint: std::path::PathBuf,
        /// The output directory.
        dir: std::path::PathBuf,
    },
    /// The thread pool could not be built.
    #[error("cannot start {threads} threads: {reason}")]
    Threads {
        /// Threads requested.
        threads: usize,
        /// Why it failed.
        reason: String,
    },
}

/// Progress reported to the observer after each output frame and every 0.5 % of the steps.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Fraction of the duration done, in [0, 1].
    pub fraction: f64,
    /// The simulation at this moment.
    pub simulation: &'a Simulation,
}

/// The energy ledger in `summary.json`: every [`EnergyLedger::COLUMNS`] entry (all fields
/// and the total) as a JSON object, in ledger order \[J\]; without the ledger
/// (`contact: {energy_ledger: false}`) only the kinetic and potential energies.
#[derive(Debug, Clone, Copy)]
pub struct EnergySummary {
    /// The energies.
    pub ledger: EnergyLedger,
    /// Whether the contacts booked theirs.
    pub booked: bool,
}

/// The columns of [`EnergyLedger::COLUMNS`] known without the contacts' booking.
const UNBOOKED_COLUMNS: usize = 3;

impl Serialize for EnergySummary {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let columns = if self.booked {
            EnergyLedger::COLUMNS.len()
        } else {
            UNBOOKED_COLUMNS
        };
        let mut map = s.serialize_map(Some(columns))?;
        for (name, value) in EnergyLedger::COLUMNS
            .iter()
            .zip(self.ledger.values())
            .take(columns)
        {
            map.serialize_entry(name, &value)?;
        }
        map.end()
    }
}

/// One wall in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct WallSummary {
    /// Wall name.
    pub name: String,
    /// Force on the wall at the end \[N\].
    pub force: [f64; 3],
    /// Normal force on the wall at the end \[N\].
    pub normal_force: f64,
    /// Cumulative impulse \[N s\].
    pub impulse: [f64; 3],
    /// Cumulative normal impulse \[N s\].
    pub normal_impulse: f64,
}

/// One mesh wall in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct MeshWallSummary {
    /// Wall name.
    pub name: String,
    /// Number of triangles.
    pub triangles: usize,
    /// Surface area \[m²\].
    pub area: f64,
    /// Cumulative impulse \[N s\].
    pub impulse: [f64; 3],
    /// Cumulative normal impulse, positive pushing into the surface \[N s\].
    pub normal_impulse: f64,
    /// Normal force at the end \[N\].
    pub normal_force: f64,
    /// Normal impulse / simulated time \[N\].
    pub mean_normal_force: f64,
    /// Normal impulse / (area × simulated time) \[Pa\].
    pub mean_pressure: f64,
}

/// One `pack` or `stream` source in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SourceSummary {
    /// Where it is in the scene (`particles[1].stream`).
    pub source: String,
    /// Particles asked for (a stream: made due by the end of the run).
    pub requested: usize,
    /// Particles placed.
    pub inserted: usize,
    /// `requested − inserted`.
    pub shortfall: usize,
}

/// What made a `summary.json`: its schema version and the tephra build (docs/outputs.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Provenance {
    /// Version of the output schema of docs/outputs.md, raised when a key changes meaning or
    /// goes away.
    pub schema_version: u32,
    /// The tephra version (`Cargo.toml`).
    pub tephra_version: &'static str,
    /// The git commit that built tephra, `"unknown"` outside a git checkout.
    pub git_commit: &'static str,
}

impl Provenance {
    /// The schema version docs/outputs.md describes.
    pub const SCHEMA_VERSION: u32 = 1;

    /// This build's provenance.
    pub const fn current() -> Self {
        Provenance {
            schema_version: Self::SCHEMA_VERSION,
            tephra_version: env!("CARGO_PKG_VERSION"),
            git_commit: env!("TEPHRA_GIT_COMMIT"),
        }
    }
}

/// The content of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Schema version, tephra version and git commit (flattened into the top level).
    #[serde(flatten)]
    pub provenance: Provenance,
    /// `"ok"`, `"failed"` or `"interrupted"` (Ctrl-C: a checkpoint was written).
    pub status: &'static str,
    /// The error message of a failed run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Δt \[s\].
    pub time_step: f64,
    /// Rayleigh time T_R \[s\].
    pub rayleigh_time: f64,
    /// Hertz time T_H \[s\] (null without relative speed).
    pub hertz_time: Option<f64>,
    /// Wall-clock time of the stepping and output, over every process of a resumed run \[s\].
    pub wall_clock_seconds: f64,
    /// Number of particles.
    pub particle_count: usize,
    /// Mass of the particles present at the end \[kg\].
    pub particle_mass: f64,
    /// Σ over the steps of the particles present at each step (a stream's particles count
    /// from the step after their insertion).
    pub particle_steps: u64,
    /// [`particle_steps`](Summary::particle_steps) per wall-clock second.
    pub particle_steps_per_second: f64,
    /// Neighbour-list rebuilds.
    pub neighbor_builds: u64,
    /// Particles removed on leaving the scene's `domain`.
    pub left_domain: usize,
    /// The largest (overlap + the step's reach) / smaller radius of any contact at any step
    /// \[-\], the quantity `limits.max_overlap` bounds.
    pub max_overlap_fraction: f64,
    /// Worker threads.
    pub threads: usize,
    /// The energy ledger at the end.
    pub final_energy: EnergySummary,
    /// Kinetic plus potential energy the streams brought in \[J\].
    pub inserted_energy: f64,
    /// Kinetic plus potential energy the particles that left the domain took out \[J\].
    pub left_energy: f64,
    /// |total_end + left − total_start − inserted| / max(|total_start|, kinetic + |potential|
    /// at the start, |inserted|); null without the energy ledger.
    pub energy_balance_relative_error: Option<f64>,
    /// The plane and cylinder walls' forces and impulses at the end.
    pub walls: Vec<WallSummary>,
    /// The mesh walls' impulses, mean force and mean pressure.
    pub mesh_walls: Vec<MeshWallSummary>,
    /// The pack and stream sources' counts.
    pub sources: Vec<SourceSummary>,
    /// The scene's warnings, then the run's (insertion shortfalls).
    pub warnings: Vec<String>,
    /// The plate of a coupled run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plate: Option<crate::coupled_run::PlateCouplingSummary>,
}

/// Runs `scene` to its duration, writing into `out_dir` (created if needed):
/// `particles_NNNNNN.vtp` frames and `particles.pvd` (if `output.vtk`), `energy.csv`,
/// `walls.csv` and `summary.json`; per mesh wall `wall_<name>_NNNNNN.vtu` frames in
/// `wall_<name>.pvd` (if `output.vtk`; cell data `pressure`, `normal_impulse`, `force`) and
/// `pressure_<name>.csv` (time, the mean normal force since the previous output, and the
/// windowed pressure of each triangle). Frames are written at t = 0, every `output.every` and
/// at the end; `observer` is called after each and every 0.5 % of the steps. Stream sources
/// insert after each step; a shortfall is a warning in the summary. On a DEM failure the outputs up to the last good
/// state and a summary with `"status": "failed"` are written, and the error is returned.
pub fn run<F>(
    scene: &Scene,
    out_dir: &Path,
    options: &RunOptions,
    observer: F,
) -> Result<Summary, RunError>
where
    F: FnMut(Progress) + Send,
{
    run_with(scene, out_dir, options, RunControl::default(), observer)
}

/// [`run()`] with checkpoints, an interrupt and a resume ([`RunControl`]): a fresh run also
/// writes `run_scene.yaml` (the scene text it runs) and, on the schedule of
/// `output.checkpoint_every`, `checkpoint.bin`; an interrupted run writes a checkpoint and a
/// summary with `"status": "interrupted"` and returns [`RunError::Interrupted`]; a resumed
/// one continues bitwise as the run that wrote the checkpoint.
pub fn run_with<F>(
    scene: &Scene,
    out_dir: &Path,
    options: &RunOptions,
    control: RunControl,
    observer: F,
) -> Result<Summary, RunError>
where
    F: FnMut(Progress) + Send,
{
    let (pool, threads) = thread_pool(out_dir, options, scene.threads)?;
    pool.install(|| run_in_pool(scene, out_dir, threads, control, observer))
}

/// Creates `out_dir` and the worker pool of a run (the option's threads, else the scene's,
/// else all cores); returns the pool and its size.
pub(crate) fn thread_pool(
    out_dir: &Path,
    options: &RunOptions,
    scene_threads: Option<usize>,
) -> Result<(rayon::ThreadPool, usize), RunError> {
    let (pool, threads) = worker_pool(options.threads.or(scene_threads))?;
    std::fs::create_dir_all(out_dir).map_err(|e| IoError::Os {
        path: out_dir.to_path_buf(),
        source: e,
    })?;
    Ok((pool, threads))
}

/// A pool of `threads` workers (all cores if `None`) and its size.
pub(crate) fn worker_pool(threads: Option<usize>) -> Result<(rayon::ThreadPool, usize), RunError> {
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Threads {
            threads,
            reason: e.to_string(),
        })?;
    Ok((pool, threads))
}

/// The output files of a run.
struct Writers {
    dir: std::path::PathBuf,
    pvd: Option<PvdSeries>,
    /// `energy.csv`, if the contacts book energies.
    energy: Option<CsvSeries>,
    walls: CsvSeries,
    meshes: Vec<MeshWriter>,
    frames: usize,
}

/// The pressure outputs of one mesh wall and the ledger at its previous output.
struct MeshWriter {
    pvd: Option<PvdSeries>,
    pressure: CsvSeries,
    /// Per-triangle normal impulse at the previous output \[N s\].
    impulse: Vec<f64>,
    /// Total normal impulse at the previous output \[N s\].
    total: f64,
    /// Time of the previous output \[s\].
    time: f64,
}

impl Writers {
    /// The outputs of `scene` with the simulation's `walls` (a coupled run's plate
    /// included); `energy.csv` of the DEM ledger if `energy_csv` and the contacts book it.
    /// New files, or with `resume` (the section [`Observe::save_state`] wrote) the existing
    /// ones cut back to the checkpoint, the frames after it removed.
    fn open(
        scene: &Scene,
        walls: &WallSet,
        dir: &Path,
        energy_csv: bool,
        mut resume: Option<&mut StateReader>,
    ) -> Result<Self, IoError> {
        let mut energy_header = vec!["time"];
        energy_header.extend(EnergyLedger::COLUMNS);
        let mut wall_header = vec!["time".to_string()];
        for w in &walls.walls {
            for c in ["fx", "fy", "fz", "fn", "jx", "jy", "jz", "jn"] {
                wall_header.push(format!("{}_{c}", w.name));
            }
        }
        for m in &walls.meshes {
            for c in ["fx", "fy", "fz", "fn", "jx", "jy", "jz", "jn"] {
                wall_header.push(format!("{}_{c}", m.name));
            }
        }
        let wall_header: Vec<&str> = wall_header.iter().map(String::as_str).collect();
        let vtk = scene.output.vtk;
        let pvd = match vtk {
            true => Some(open_collection(
                dir.join("particles.pvd"),
                resume.as_deref_mut(),
            )?),
            false => None,
        };
        let energy = if scene.contact.no_energy_ledger || !energy_csv {
            None
        } else {
            let path = dir.join("energy.csv");
            Some(open_series(path, &energy_header, resume.as_deref_mut())?)
        };
        let walls_csv = open_series(dir.join("walls.csv"), &wall_header, resume.as_deref_mut())?;
        let mut meshes = Vec::new();
        for m in &walls.meshes {
            let mut header = vec!["time".to_string(), "mean_normal_force".to_string()];
            header.extend((0..m.mesh.triangle_count()).map(|t| format!("p{t}")));
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            let pvd = match vtk {
                true => Some(open_collection(
                    dir.join(format!("wall_{}.pvd", m.name)),
                    resume.as_deref_mut(),
                )?),
                false => None,
            };
            let path = dir.join(format!("pressure_{}.csv", m.name));
            let pressure = open_series(path, &header, resume.as_deref_mut())?;
            let (impulse, total, time) = match resume.as_deref_mut() {
                None => (m.triangle_normal_impulse.clone(), m.normal_impulse(), 0.0),
                Some(r) => (
                    r.f64s().map_err(unfit)?,
                    r.f64().map_err(unfit)?,
                    r.f64().map_err(unfit)?,
                ),
            };
            if impulse.len() != m.mesh.triangle_count() {
                return Err(IoError::Format {
                    path: dir.join(CHECKPOINT_FILE),
                    reason: format!(
                        "mesh wall {}: the impulses do not fit its triangles",
                        m.name
                    ),
                });
            }
            meshes.push(MeshWriter {
                pvd,
                pressure,
                impulse,
                total,
                time,
            });
        }
        let frames = match resume {
            None => 0,
            Some(r) => {
                let frames = r.u64().map_err(unfit)? as usize;
                remove_frames_from(dir, frames, |k| format!("particles_{k:06}.vtp"));
                for m in &walls.meshes {
                    remove_frames_from(dir, frames, |k| format!("wall_{}_{k:06}.vtu", m.name));
                }
                frames
            }
        };
        Ok(Writers {
            dir: dir.to_path_buf(),
            pvd,
            energy,
            walls: walls_csv,
            meshes,
            frames,
        })
    }

    /// Syncs and appends the outputs' state in the order [`Writers::open`] reads it.
    fn save_state(&mut self, w: &mut StateWriter) -> Result<(), IoError> {
        self.sync()?;
        if let Some(pvd) = &self.pvd {
            save_collection(w, pvd);
        }
        if let Some(energy) = &self.energy {
            save_series(w, energy);
        }
        save_series(w, &self.walls);
        for m in &self.meshes {
            if let Some(pvd) = &m.pvd {
                save_collection(w, pvd);
            }
            save_series(w, &m.pressure);
            w.f64s(&m.impulse);
            w.f64(m.total);
            w.f64(m.time);
        }
        w.u64(self.frames as u64);
        Ok(())
    }

    /// Writes one frame and one row of each CSV.
    fn frame(&mut self, sim: &Simulation) -> Result<(), IoError> {
        let t = sim.time();
        if let Some(pvd) = &mut self.pvd {
            let name = format!("particles_{:06}.vtp", self.frames);
            write_frame(&self.dir.join(&name), sim.particles())?;
            pvd.push(t, &name)?;
        }
        self.frames += 1;
        if let Some(energy) = &mut self.energy {
            let mut row = vec![t];
            row.extend(sim.energy().values());
            energy.push(&row)?;
        }
        let mut row = vec![t];
        for w in &sim.walls().walls {
            row.extend(w.force.iter());
            row.push(w.normal_force);
            row.extend(w.impulse.iter());
            row.push(w.normal_impulse);
        }
        for m in &sim.walls().meshes {
            row.extend(m.force().iter());
            row.push(m.normal_force());
            row.extend(m.impulse().iter());
            row.push(m.normal_impulse());
        }
        self.walls.push(&row)?;
        for (m, out) in sim.walls().meshes.iter().zip(&mut self.meshes) {
            out.frame(&self.dir, self.frames - 1, t, m)?;
        }
        Ok(())
    }

    /// Writes out every pending CSV row and fsyncs the CSV and `.pvd` files: the end of a
    /// run, successful or not.
    fn sync(&mut self) -> Result<(), IoError> {
        self.walls.sync()?;
        if let Some(energy) = &mut self.energy {
            energy.sync()?;
        }
        for pvd in self
            .pvd
            .iter_mut()
            .chain(self.meshes.iter_mut().filter_map(|m| m.pvd.as_mut()))
        {
            pvd.sync()?;
        }
        for m in &mut self.meshes {
            m.pressure.sync()?;
        }
        Ok(())
    }
}

impl MeshWriter {
    /// Writes the window since the previous output (zeros at the first) as a CSV row and,
    /// with VTK on, as frame `frame` of the wall.
    fn frame(&mut self, dir: &Path, frame: usize, t: f64, m: &MeshWall) -> Result<(), IoError> {
        let window = t - self.time;
        let (pressure, mean_force) = if window > 0.0 {
            (
                m.pressure_since(&self.impulse, window),
                (m.normal_impulse() - self.total) / window,
            )
        } else {
            (vec![0.0; m.mesh.triangle_count()], 0.0)
        };
        let mut row = vec![t, mean_force];
        row.extend(&pressure);
        self.pressure.push(&row)?;
        if let Some(pvd) = &mut self.pvd {
            let name = format!("wall_{}_{frame:06}.vtu", m.name);
            let points: Vec<[f64; 3]> = m.mesh.vertices().iter().map(|&x| x.into()).collect();
            let force: Vec<[f64; 3]> = m.triangle_force.iter().map(|&f| f.into()).collect();
            write_unstructured_vtu(
                &dir.join(&name),
                &points,
                &Cells::Triangle(m.mesh.triangles()),
                &[],
                &[
                    NamedField::scalar("pressure", &pressure),
                    NamedField::scalar("normal_impulse", &m.triangle_normal_impulse),
                    NamedField::vector("force", &force),
                ],
            )?;
            pvd.push(t, &name)?;
        }
        self.impulse.clone_from(&m.triangle_normal_impulse);
        self.total = m.normal_impulse();
        self.time = t;
        Ok(())
    }
}

/// Writes the particles, in id order, as a `.vtp` frame.
fn write_frame(path: &Path, p: &Particles) -> Result<(), IoError> {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by_key(|&i| p.id[i]);
    let v3 = |v: &[Vector3<f64>]| -> Vec<[f64; 3]> { order.iter().map(|&i| v[i].into()).collect() };
    let points = v3(&p.position);
    let (velocity, angular_velocity, force) =
        (v3(&p.velocity), v3(&p.angular_velocity), v3(&p.force));
    let id: Vec<i64> = order.iter().map(|&i| p.id[i] as i64).collect();
    let material: Vec<i64> = order.iter().map(|&i| p.material[i].0 as i64).collect();
    let radius: Vec<f64> = order.iter().map(|&i| p.radius[i]).collect();
    write_points_vtp(
        path,
        &points,
        &[
            NamedField::int("id", &id),
            NamedField::scalar("radius", &radius),
            NamedField::vector("velocity", &velocity),
            NamedField::vector("angular_velocity", &angular_velocity),
            NamedField::vector("force", &force),
            NamedField::int("material", &material),
        ],
    )
}

impl<D: Dem> Observe<DemRun<'_, D>> for Writers {
    fn observe(&mut self, run: &DemRun<'_, D>) -> Result<(), IoError> {
        self.frame(run.engine.simulation())
    }

    fn sync(&mut self) -> Result<(), IoError> {
        Writers::sync(self)
    }

    fn save_state(&mut self, w: &mut StateWriter) -> Result<(), IoError> {
        Writers::save_state(self, w)
    }
}

fn run_in_pool<F: FnMut(Progress)>(
    scene: &Scene,
    dir: &Path,
    threads: usize,
    control: RunControl,
    observer: F,
) -> Result<Summary, RunError> {
    let sim = scene.build_simulation()?;
    let out = run_dem(scene, sim, &mut (), true, dir, threads, control, observer)?;
    finish_run(dir, out.summary, out.stop)
}

/// Writes `summary.json` of a run that ended with `stop` and returns the summary, or the
/// failure or interrupt.
pub(crate) fn finish_run(
    dir: &Path,
    summary: Summary,
    stop: Stop<RunError>,
) -> Result<Summary, RunError> {
    write_json_atomic(&dir.join("summary.json"), &summary)?;
    match stop {
        Stop::Done => Ok(summary),
        Stop::Failed(e) => Err(e),
        Stop::Interrupted => Err(RunError::Interrupted {
            time: summary.simulated_time,
            checkpoint: dir.join(CHECKPOINT_FILE),
            dir: dir.to_path_buf(),
        }),
    }
}

/// What [`run_dem`] ends with: the summary (not yet written), the run's final state and how
/// the loop stopped.
pub(crate) struct DemOutcome<'s, D> {
    pub(crate) summary: Summary,
    pub(crate) run: DemRun<'s, D>,
    pub(crate) stop: Stop<RunError>,
}

/// Runs `engine` (built from `scene`) through the run loop with the particle, energy
/// (`energy_csv`) and wall outputs and the `extra` one (`()` for none; resumed by the
/// caller from section `output.1`), checkpointing and resuming as `control` says.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_dem<'s, D: Dem, E: Observe<DemRun<'s, D>>, F: FnMut(Progress)>(
    scene: &'s Scene,
    engine: D,
    extra: &mut E,
    energy_csv: bool,
    dir: &Path,
    threads: usize,
    control: RunControl,
    mut observer: F,
) -> Result<DemOutcome<'s, D>, RunError> {
    let start = Instant::now();
    let sim = engine.simulation();
    // the initial energy of the scene, also for a resumed run (built from the same scene)
    let initial = sim.energy();
    let mut section = match control.resume {
        Some(cp) => Some(cp.section("output.0")?),
        None => {
            write_scene_copy(dir, &scene.source)?;
            None
        }
    };
    let mut out = Writers::open(scene, sim.walls(), dir, energy_csv, section.as_mut())?;
    if let Some(r) = section {
        r.finish()?;
    }
    let dt = scene.time_step.step;
    let mut run = DemRun::new(scene, engine, start)?;
    let resume = match control.resume {
        Some(cp) => {
            let mut r = cp.section("system")?;
            run.restore_state(&mut r)?;
            r.finish()?;
            Some(loop_state(cp)?)
        }
        None => None,
    };
    let schedule = Schedule {
        total: scene.step_count(),
        step: dt,
        every: scene.output.every,
        checkpoint_every: scene.output.checkpoint_every,
    };
    let mut write = |run: &DemRun<'s, D>,
                     outputs: &mut [&mut dyn Observe<DemRun<'s, D>>],
                     state: &LoopState| {
        let scene_text = (scene.file.as_path(), scene.source.as_str());
        write_checkpoint(dir, scene_text, state, |w| run.save_state(w), outputs)
    };
    let stop = drive(
        &mut run,
        schedule,
        &mut [&mut out, extra],
        &mut |fraction, run| {
            observer(Progress {
                fraction,
                simulation: run.engine.simulation(),
            })
        },
        Control {
            interrupt: control.interrupt,
            resume,
            write: &mut write,
        },
    )?;
    let sim = run.engine.simulation();
    let (streams, reasons, inserted_energy, particle_steps) = (
        &run.streams,
        &run.reasons,
        run.inserted_energy,
        run.particle_steps,
    );
    let wall_clock_seconds = run.wall_clock_seconds();
    let mut warnings = scene.warnings.clone();
    let mut sources: Vec<SourceSummary> = scene
        .packs
        .iter()
        .map(|p| SourceSummary {
            source: p.label.clone(),
            requested: p.requested,
            inserted: p.inserted,
            shortfall: p.requested.saturating_sub(p.inserted),
        })
        .collect();
    for (k, (stream, s)) in streams.iter().zip(&scene.streams).enumerate() {
        let shortfall = stream.backlog();
        let inserted = stream.inserted_total();
        if shortfall > 0 {
            let mut w = format!(
                "{}: {inserted} of {} due particles inserted, shortfall {shortfall}",
                s.label,
                inserted + shortfall
            );
            if let Some(r) = &reasons[k] {
                w += &format!("; last: {r}");
            }
            warnings.push(w);
        }
        sources.push(SourceSummary {
            source: s.label.clone(),
            requested: inserted + shortfall,
            inserted,
            shortfall,
        });
    }
    let time = sim.time();
    let end = sim.energy();
    let left = sim.left_domain();
    let left_energy: f64 = left.iter().map(|l| l.energy).sum();
    if let Some(first) = left.first() {
        let (x, v) = (first.position, first.velocity);
        warnings.push(format!(
            "{} particles left the domain and were removed; the first, particle {} at step {}, at [{:.4e}, {:.4e}, {:.4e}] m moving at [{:.4e}, {:.4e}, {:.4e}] m/s",
            left.len(), first.id, first.step, x.x, x.y, x.z, v.x, v.y, v.z
        ));
    }
    let booked = !scene.contact.no_energy_ledger;
    let scale = initial
        .total()
        .abs()
        .max(initial.kinetic_translational + initial.kinetic_rotational + initial.potential.abs())
        .max(inserted_energy.abs());
    let summary = Summary {
        provenance: Provenance::current(),
        status: match stop {
            Stop::Done => "ok",
            Stop::Failed(_) => "failed",
            Stop::Interrupted => "interrupted",
        },
        error: match &stop {
            Stop::Failed(RunError::Dem(e)) => Some(e.to_string()),
            Stop::Failed(e) => Some(e.to_string()),
            _ => None,
        },
        steps: sim.steps(),
        simulated_time: sim.time(),
        time_step: dt,
        rayleigh_time: scene.time_step.rayleigh_time,
        hertz_time: scene.time_step.hertz_time,
        wall_clock_seconds,
        particle_count: sim.particles().len(),
        particle_mass: (0..sim.particles().len())
            .map(|i| sim.particles().mass(i))
            .sum(),
        particle_steps,
        particle_steps_per_second: particle_steps as f64 / wall_clock_seconds.max(1e-12),
        neighbor_builds: sim.neighbor_builds(),
        left_domain: left.len(),
        max_overlap_fraction: sim.max_overlap_fraction(),
        threads,
        final_energy: EnergySummary {
            ledger: end,
            booked,
        },
        inserted_energy,
        left_energy,
        energy_balance_relative_error: booked.then(|| {
            if scale > 0.0 {
                (end.total() + left_energy - initial.total() - inserted_energy).abs() / scale
            } else {
                0.0
            }
        }),
        walls: sim
            .walls()
            .walls
            .iter()
            .map(|w| WallSummary {
                name: w.name.clone(),
                force: w.force.into(),
                normal_force: w.normal_force,
                impulse: w.impulse.into(),
                normal_impulse: w.normal_impulse,
            })
            .collect(),
        mesh_walls: sim
            .walls()
            .meshes
            .iter()
            .map(|m| {
                let area: f64 = m.mesh.areas().iter().sum();
                let per_second = if time > 0.0 { 1.0 / time } else { 0.0 };
                MeshWallSummary {
                    name: m.name.clone(),
                    triangles: m.mesh.triangle_count(),
                    area,
                    impulse: m.impulse().into(),
                    normal_impulse: m.normal_impulse(),
                    normal_force: m.normal_force(),
                    mean_normal_force: m.normal_impulse() * per_second,
                    mean_pressure: m.normal_impulse() * per_second / area,
                }
            })
            .collect(),
        sources,
        warnings,
        plate: None,
    };
    Ok(DemOutcome { summary, run, stop })
}
