//! The run loop: advance a scene to its duration, writing the particle series, the energy and
//! wall CSVs on the output schedule, and `summary.json` at the end (also on failure).
use crate::scene::Scene;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;
use tephra_dem::prelude::*;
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
    /// Writing the output failed.
    #[error("output failed: {0}")]
    Io(#[from] IoError),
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
/// and the total) as a JSON object, in ledger order \[J\].
#[derive(Debug, Clone, Copy)]
pub struct EnergySummary(pub EnergyLedger);

impl Serialize for EnergySummary {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(EnergyLedger::COLUMNS.len()))?;
        for (name, value) in EnergyLedger::COLUMNS.iter().zip(self.0.values()) {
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

/// The content of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// `"ok"` or `"failed"`.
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
    /// Wall-clock time of the stepping and output \[s\].
    pub wall_clock_seconds: f64,
    /// Number of particles.
    pub particle_count: usize,
    /// Particles × steps per wall-clock second.
    pub particle_steps_per_second: f64,
    /// Neighbour-list rebuilds.
    pub neighbor_builds: u64,
    /// Worker threads.
    pub threads: usize,
    /// The energy ledger at the end.
    pub final_energy: EnergySummary,
    /// |total_end − total_start| / max(|total_start|, kinetic + |potential| at the start).
    pub energy_balance_relative_error: f64,
    /// The walls' forces and impulses at the end.
    pub walls: Vec<WallSummary>,
    /// The scene's warnings.
    pub warnings: Vec<String>,
}

/// Runs `scene` to its duration, writing into `out_dir` (created if needed):
/// `particles_NNNNNN.vtp` frames and `particles.pvd` (if `output.vtk`), `energy.csv`,
/// `walls.csv` and `summary.json`. Frames are written at t = 0, every `output.every` and at
/// the end; `observer` is called after each
/// and every 0.5 % of the steps. On a DEM failure the outputs up to the last good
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
    let (pool, threads) = thread_pool(out_dir, options, scene.threads)?;
    pool.install(|| run_in_pool(scene, out_dir, threads, observer))
}

/// Creates `out_dir` and the worker pool of a run (the option's threads, else the scene's,
/// else all cores); returns the pool and its size.
pub(crate) fn thread_pool(
    out_dir: &Path,
    options: &RunOptions,
    scene_threads: Option<usize>,
) -> Result<(rayon::ThreadPool, usize), RunError> {
    let threads = options
        .threads
        .or(scene_threads)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Threads {
            threads,
            reason: e.to_string(),
        })?;
    std::fs::create_dir_all(out_dir).map_err(|e| IoError::Os {
        path: out_dir.to_path_buf(),
        source: e,
    })?;
    Ok((pool, threads))
}

/// The output files of a run.
struct Writers {
    dir: std::path::PathBuf,
    pvd: Option<PvdSeries>,
    energy: CsvSeries,
    walls: CsvSeries,
    frames: usize,
}

impl Writers {
    fn new(scene: &Scene, dir: &Path) -> Result<Self, IoError> {
        let mut energy_header = vec!["time"];
        energy_header.extend(EnergyLedger::COLUMNS);
        let mut wall_header = vec!["time".to_string()];
        for w in &scene.walls.walls {
            for c in ["fx", "fy", "fz", "fn", "jx", "jy", "jz", "jn"] {
                wall_header.push(format!("{}_{c}", w.name));
            }
        }
        let wall_header: Vec<&str> = wall_header.iter().map(String::as_str).collect();
        Ok(Writers {
            dir: dir.to_path_buf(),
            pvd: if scene.output.vtk {
                Some(PvdSeries::new(dir.join("particles.pvd"))?)
            } else {
                None
            },
            energy: CsvSeries::new(dir.join("energy.csv"), &energy_header)?,
            walls: CsvSeries::new(dir.join("walls.csv"), &wall_header)?,
            frames: 0,
        })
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
        let mut row = vec![t];
        row.extend(sim.energy().values());
        self.energy.push(&row)?;
        let mut row = vec![t];
        for w in &sim.walls().walls {
            row.extend(w.force.iter());
            row.push(w.normal_force);
            row.extend(w.impulse.iter());
            row.push(w.normal_impulse);
        }
        self.walls.push(&row)?;
        self.energy.flush()?;
        self.walls.flush()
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

fn run_in_pool<F: FnMut(Progress)>(
    scene: &Scene,
    dir: &Path,
    threads: usize,
    mut observer: F,
) -> Result<Summary, RunError> {
    let start = Instant::now();
    let mut sim = scene.build_simulation()?;
    let mut out = Writers::new(scene, dir)?;
    let initial = sim.energy();
    out.frame(&sim)?;
    observer(Progress {
        fraction: 0.0,
        simulation: &sim,
    });
    let total = scene.step_count();
    let dt = scene.time_step.step;
    let mut next_output = scene.output.every;
    let report_every = (total / 200).max(1);
    let mut failure = None;
    while sim.steps() < total {
        if let Err(e) = sim.step() {
            failure = Some(e);
            break;
        }
        let last = sim.steps() == total;
        let frame = last || sim.time() >= next_output - 1e-6 * dt;
        if frame {
            while next_output <= sim.time() + 1e-6 * dt {
                next_output += scene.output.every;
            }
            out.frame(&sim)?;
        }
        if frame || sim.steps() % report_every == 0 {
            observer(Progress {
                fraction: sim.steps() as f64 / total as f64,
                simulation: &sim,
            });
        }
    }
    let wall_clock_seconds = start.elapsed().as_secs_f64();
    let end = sim.energy();
    let scale = initial
        .total()
        .abs()
        .max(initial.kinetic_translational + initial.kinetic_rotational + initial.potential.abs());
    let summary = Summary {
        status: if failure.is_some() { "failed" } else { "ok" },
        error: failure.as_ref().map(|e| e.to_string()),
        steps: sim.steps(),
        simulated_time: sim.time(),
        time_step: dt,
        rayleigh_time: scene.time_step.rayleigh_time,
        hertz_time: scene.time_step.hertz_time,
        wall_clock_seconds,
        particle_count: sim.particles().len(),
        particle_steps_per_second: sim.particles().len() as f64 * sim.steps() as f64
            / wall_clock_seconds.max(1e-12),
        neighbor_builds: sim.neighbor_builds(),
        threads,
        final_energy: EnergySummary(end),
        energy_balance_relative_error: if scale > 0.0 {
            (end.total() - initial.total()).abs() / scale
        } else {
            0.0
        },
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
        warnings: scene.warnings.clone(),
    };
    write_json_atomic(&dir.join("summary.json"), &summary)?;
    match failure {
        Some(e) => Err(e.into()),
        None => Ok(summary),
    }
}
