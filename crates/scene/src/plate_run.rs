//! The run of a plate on its own: a static, Newmark, explicit or modal analysis writing
//! `plate_NNNNNN.vtu` frames, `plate.pvd`, `plate.csv` (dynamic) and `summary.json`.
use crate::driver::{drive, Control, Observe, Schedule, Stepped, Stop};
use crate::plate::{node_sum, Analysis, PlateScene};
use crate::run::{thread_pool, RunError, RunOptions};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tephra_fem::prelude::{
    natural_frequencies_with, recover_stress, CentralDifference, ElementKind, FemError, FemModel,
    Newmark, StaticSolver, TimeIntegrator,
};
use tephra_io::checkpoint::StateWriter;
use tephra_io::prelude::*;

/// Tolerance of the modal subspace iteration (relative, eigenvalue).
const MODAL_TOLERANCE: f64 = 1e-8;

/// Progress of a plate run, reported after each output frame and every 0.5 % of the steps.
#[derive(Debug, Clone, Copy)]
pub struct PlateProgress {
    /// Fraction done, in [0, 1].
    pub fraction: f64,
    /// Simulated time \[s\] (0 for static and modal runs).
    pub time: f64,
    /// The phase a static or modal run (or a Newmark run before its first step) has just
    /// begun: `factorising`, `solving` or `writing`; `None` while time stepping.
    pub phase: Option<&'static str>,
}

/// Wall-clock seconds per phase.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct PhaseSeconds {
    /// Assembly of stiffness and mass (while loading the scene).
    pub assembly: f64,
    /// Cholesky factorisation (static, Newmark, modal).
    pub factorisation: f64,
    /// Solve, time stepping or eigen-iteration, without output.
    pub solve: f64,
    /// Writing frames and CSV rows.
    pub output: f64,
}

/// A scalar history: final value, and for dynamic runs its peak and when it occurred.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Peak {
    /// Value at the end \[m\].
    pub last: f64,
    /// Largest value (dynamic runs) \[m\].
    pub peak: Option<f64>,
    /// Time of the peak (dynamic runs) \[s\].
    pub peak_time: Option<f64>,
}

/// One probe in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeSummary {
    /// Probe name.
    pub name: String,
    /// The point \[m\].
    pub point: [f64; 3],
    /// Displacement at the end \[m\].
    pub displacement: [f64; 3],
    /// Displacement magnitude |u| (final, peak and its time for dynamic runs) \[m\].
    pub magnitude: Peak,
}

/// The reaction sum of one fixed set.
#[derive(Debug, Clone, Serialize)]
pub struct ReactionSummary {
    /// Node-set name.
    pub set: String,
    /// Σ (K u − f) over the set's constrained DOFs \[N\] (a node in several sets counts in each).
    pub force: [f64; 3],
}

/// The content of a plate run's `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PlateSummary {
    /// Schema version, tephra version and git commit (flattened into the top level).
    #[serde(flatten)]
    pub provenance: crate::run::Provenance,
    /// `"ok"` or `"failed"`.
    pub status: &'static str,
    /// The error message of a failed run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// `static`, `newmark`, `explicit` or `modal`.
    pub analysis: &'static str,
    /// `tet4` or `tet10`.
    pub element: &'static str,
    /// Mesh nodes.
    pub nodes: usize,
    /// Mesh elements.
    pub elements: usize,
    /// DOFs (3 per node).
    pub dofs: usize,
    /// Free (unconstrained) DOFs.
    pub free_dofs: usize,
    /// Δt of a dynamic run \[s\].
    pub time_step: Option<f64>,
    /// Critical explicit step of an explicit run \[s\].
    pub critical_time_step: Option<f64>,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Wall-clock seconds per phase.
    pub wall_clock_seconds: PhaseSeconds,
    /// Worker threads.
    pub threads: usize,
    /// Σ f of the applied load \[N\].
    pub applied_load: [f64; 3],
    /// Load-weighted deflection fᵀu / |Σ f| \[m\] (the load-averaged displacement along the
    /// load; null for modal runs or a self-balanced load).
    pub load_weighted_deflection: Option<Peak>,
    /// Probes, in name order (empty for modal runs).
    pub probes: Vec<ProbeSummary>,
    /// Reaction sums per fixed set at the end (elastic K u − f; empty for modal runs).
    pub reactions: Vec<ReactionSummary>,
    /// Σ (K u − f) over every constrained DOF once \[N\].
    pub reaction_total: Option<[f64; 3]>,
    /// Natural frequencies \[Hz\] of a modal run, ascending.
    pub frequencies: Option<Vec<f64>>,
}

/// Runs the plate scene into `out_dir` (created if needed): `plate_NNNNNN.vtu` frames listed
/// in `plate.pvd` (if `output.vtk`; for modal runs one frame per mode, its pvd time the mode
/// number), `plate.csv` (dynamic runs: time and each probe's displacement on the output
/// schedule) and `summary.json`, which is also written, with `"status": "failed"`, when the
/// analysis fails.
pub fn run_plate<F>(
    scene: &PlateScene,
    out_dir: &Path,
    options: &RunOptions,
    observer: F,
) -> Result<PlateSummary, RunError>
where
    F: FnMut(PlateProgress) + Send,
{
    let (pool, threads) = thread_pool(out_dir, options, scene.threads)?;
    pool.install(|| {
        let mut summary = base_summary(scene, threads);
        let result = analyse(scene, out_dir, &mut summary, observer);
        if let Err(e) = &result {
            summary.status = "failed";
            summary.error = Some(e.to_string());
        }
        write_json_atomic(&out_dir.join("summary.json"), &summary)?;
        result.map(|()| summary)
    })
}

fn base_summary(scene: &PlateScene, threads: usize) -> PlateSummary {
    let model = &scene.model;
    PlateSummary {
        provenance: crate::run::Provenance::current(),
        status: "ok",
        error: None,
        analysis: scene.analysis.name(),
        element: scene.element(),
        nodes: model.mesh().n_nodes(),
        elements: model.mesh().n_elements(),
        dofs: model.dofs().n_dofs(),
        free_dofs: model.dofs().n_free(),
        time_step: scene.analysis.stepping().map(|s| s.0),
        critical_time_step: match scene.analysis {
            Analysis::Explicit { critical_step, .. } => Some(critical_step),
            _ => None,
        },
        steps: 0,
        simulated_time: 0.0,
        wall_clock_seconds: PhaseSeconds {
            assembly: scene.assembly_seconds,
            ..Default::default()
        },
        threads,
        applied_load: scene.applied_load(),
        load_weighted_deflection: None,
        probes: Vec::new(),
        reactions: Vec::new(),
        reaction_total: None,
        frequencies: None,
    }
}

fn norm(v: [f64; 3]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The peak tracking of a dynamic run: the probes' |u| and the load-weighted deflection.
struct Tracker {
    probes: Vec<(f64, f64)>,
    deflection: (f64, f64),
}

impl Tracker {
    fn update(&mut self, scene: &PlateScene, t: f64, u: &[f64], scale: f64) {
        for (p, best) in scene.probes.iter().zip(&mut self.probes) {
            let m = norm(p.probe.value(u));
            if m > best.0 {
                *best = (m, t);
            }
        }
        let d = dot(&scene.load, u) / scale;
        if d > self.deflection.0 {
            self.deflection = (d, t);
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Fills the state-dependent parts of the summary from the final displacement `u`.
fn finish(scene: &PlateScene, u: &[f64], tracker: Option<&Tracker>, summary: &mut PlateSummary) {
    let model = &scene.model;
    let scale = norm(summary.applied_load);
    summary.load_weighted_deflection = (scale > 0.0).then(|| Peak {
        last: dot(&scene.load, u) / scale,
        peak: tracker.map(|t| t.deflection.0),
        peak_time: tracker.map(|t| t.deflection.1),
    });
    summary.probes = scene
        .probes
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let displacement = p.probe.value(u);
            ProbeSummary {
                name: p.name.clone(),
                point: p.point,
                displacement,
                magnitude: Peak {
                    last: norm(displacement),
                    peak: tracker.map(|t| t.probes[i].0),
                    peak_time: tracker.map(|t| t.probes[i].1),
                },
            }
        })
        .collect();
    let r = model.reactions(u, &scene.load);
    let mesh = model.mesh();
    summary.reactions = scene
        .fixed
        .iter()
        .map(|f| {
            let nodes = mesh.node_set(&f.set).expect("fixed sets exist");
            let mut force = [0.0; 3];
            for &n in nodes {
                for c in 0..3 {
                    if f.components[c] {
                        force[c] += r[3 * n + c];
                    }
                }
            }
            ReactionSummary {
                set: f.set.clone(),
                force,
            }
        })
        .collect();
    summary.reaction_total = Some(node_sum(&r));
}

/// The output files of a plate run.
struct PlateWriter {
    dir: PathBuf,
    pvd: Option<PvdSeries>,
    csv: Option<CsvSeries>,
    frames: usize,
    seconds: f64,
}

impl PlateWriter {
    fn new(scene: &PlateScene, dir: &Path, dynamic: bool) -> Result<Self, IoError> {
        let csv = if dynamic {
            let mut header = vec!["time".to_string()];
            for p in &scene.probes {
                header.extend(["ux", "uy", "uz"].map(|c| format!("{}_{c}", p.name)));
            }
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            Some(CsvSeries::new(dir.join("plate.csv"), &header)?)
        } else {
            None
        };
        Ok(PlateWriter {
            dir: dir.to_path_buf(),
            pvd: if scene.output.vtk {
                Some(PvdSeries::new(dir.join("plate.pvd"))?)
            } else {
                None
            },
            csv,
            frames: 0,
            seconds: 0.0,
        })
    }

    /// Writes a frame at `time` (the pvd time) and, for dynamic runs, a CSV row.
    fn frame(
        &mut self,
        scene: &PlateScene,
        time: f64,
        u: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<(), IoError> {
        let start = Instant::now();
        if let Some(csv) = &mut self.csv {
            let mut row = vec![time];
            for p in &scene.probes {
                row.extend(p.probe.value(u));
            }
            csv.push(&row)?;
        }
        if let Some(pvd) = &mut self.pvd {
            let name = format!("plate_{:06}.vtu", self.frames);
            write_plate_vtu(&self.dir.join(&name), &scene.model, u, velocity)?;
            pvd.push(time, &name)?;
        }
        self.frames += 1;
        self.seconds += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// Writes out the pending CSV rows and fsyncs `plate.csv` and `plate.pvd`.
    fn sync(&mut self) -> Result<(), IoError> {
        let start = Instant::now();
        if let Some(csv) = &mut self.csv {
            csv.sync()?;
        }
        if let Some(pvd) = &mut self.pvd {
            pvd.sync()?;
        }
        self.seconds += start.elapsed().as_secs_f64();
        Ok(())
    }
}

/// Writes the plate (undeformed points) with displacement, velocity, nodal and element von
/// Mises stress and the element stress components.
pub(crate) fn write_plate_vtu(
    path: &Path,
    model: &FemModel,
    u: &[f64],
    velocity: Option<&[f64]>,
) -> Result<(), IoError> {
    let mesh = model.mesh();
    let vectors =
        |v: &[f64]| -> Vec<[f64; 3]> { v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect() };
    let stress = recover_stress(model, u);
    let displacement = vectors(u);
    let velocity = velocity.map(vectors);
    let mut point_data = vec![NamedField::vector("displacement", &displacement)];
    if let Some(v) = &velocity {
        point_data.push(NamedField::vector("velocity", v));
    }
    point_data.push(NamedField::scalar("von_mises", &stress.nodal_von_mises));
    const COMPONENTS: [&str; 6] = [
        "stress_xx",
        "stress_yy",
        "stress_zz",
        "stress_yz",
        "stress_xz",
        "stress_xy",
    ];
    let components: Vec<Vec<f64>> = (0..6)
        .map(|c| stress.element_stress.iter().map(|s| s[c]).collect())
        .collect();
    let mut cell_data = vec![NamedField::scalar("von_mises", &stress.element_von_mises)];
    for (name, values) in COMPONENTS.iter().zip(&components) {
        cell_data.push(NamedField::scalar(name, values));
    }
    let conn: Vec<u32> = mesh.connectivity().iter().map(|&n| n as u32).collect();
    let tet4: Vec<[u32; 4]>;
    let tet10: Vec<[u32; 10]>;
    let cells = match mesh.kind() {
        ElementKind::Tet4 => {
            tet4 = conn
                .chunks_exact(4)
                .map(|c| c.try_into().expect("4 nodes"))
                .collect();
            Cells::Tetra(&tet4)
        }
        ElementKind::Tet10 => {
            tet10 = conn
                .chunks_exact(10)
                .map(|c| c.try_into().expect("10 nodes"))
                .collect();
            Cells::QuadraticTetra(&tet10)
        }
    };
    write_unstructured_vtu(path, mesh.points(), &cells, &point_data, &cell_data)
}

fn analyse<F: FnMut(PlateProgress)>(
    scene: &PlateScene,
    dir: &Path,
    summary: &mut PlateSummary,
    mut observer: F,
) -> Result<(), RunError> {
    let model = &scene.model;
    let dynamic = scene.analysis.stepping().is_some();
    let mut out = PlateWriter::new(scene, dir, dynamic)?;
    let seconds = &mut summary.wall_clock_seconds;
    let mut phase = |name| {
        observer(PlateProgress {
            fraction: 0.0,
            time: 0.0,
            phase: Some(name),
        })
    };
    match scene.analysis {
        Analysis::Static => {
            phase("factorising");
            let start = Instant::now();
            let solver = StaticSolver::try_new(model)?;
            seconds.factorisation = start.elapsed().as_secs_f64();
            phase("solving");
            let start = Instant::now();
            let u = solver.solve(model, &scene.load);
            seconds.solve = start.elapsed().as_secs_f64();
            phase("writing");
            out.frame(scene, 0.0, &u, None)?;
            out.sync()?;
            finish(scene, &u, None, summary);
        }
        Analysis::Modal { count } => {
            phase("factorising");
            let start = Instant::now();
            let factor = model.factorize(model.stiffness_values())?;
            seconds.factorisation = start.elapsed().as_secs_f64();
            phase("solving");
            let start = Instant::now();
            let modes = natural_frequencies_with(model, &factor, count, MODAL_TOLERANCE)?;
            seconds.solve = start.elapsed().as_secs_f64();
            phase("writing");
            for (k, shape) in modes.shapes.iter().enumerate() {
                out.frame(scene, (k + 1) as f64, shape, None)?;
            }
            out.sync()?;
            summary.frequencies = Some(modes.frequencies);
        }
        Analysis::Newmark { step, damping, .. } => {
            phase("factorising");
            let start = Instant::now();
            let integrator = Newmark::try_new(model, step, damping)?;
            seconds.factorisation = start.elapsed().as_secs_f64();
            step_in_time(scene, integrator, &mut out, summary, &mut observer)?;
        }
        Analysis::Explicit { step, damping, .. } => {
            let mut integrator = CentralDifference::new(model, step, damping);
            let zero = vec![0.0; model.dofs().n_dofs()];
            integrator.set_initial_state(model, &zero, &zero, &scene.load);
            step_in_time(scene, integrator, &mut out, summary, &mut observer)?;
        }
    }
    summary.wall_clock_seconds.output = out.seconds;
    observer(PlateProgress {
        fraction: 1.0,
        time: summary.simulated_time,
        phase: None,
    });
    Ok(())
}

/// A dynamic plate analysis as the run loop steps it: from rest under the constant load,
/// the peaks tracked at every step.
struct PlateRun<'s, I> {
    scene: &'s PlateScene,
    integrator: I,
    tracker: Tracker,
    /// |Σ f| of the load (at least the smallest positive number) \[N\].
    scale: f64,
    steps: u64,
}

impl<I: TimeIntegrator> Stepped for PlateRun<'_, I> {
    type Failure = FemError;

    fn steps(&self) -> u64 {
        self.steps
    }

    fn time(&self) -> f64 {
        self.integrator.time()
    }

    fn advance(&mut self, n: u64) -> Result<(), FemError> {
        for _ in 0..n {
            self.integrator.step(&self.scene.model, &self.scene.load)?;
            self.steps += 1;
            let t = self.integrator.time();
            let u = self.integrator.displacement();
            self.tracker.update(self.scene, t, u, self.scale);
        }
        Ok(())
    }
}

impl<I: TimeIntegrator> Observe<PlateRun<'_, I>> for PlateWriter {
    fn observe(&mut self, run: &PlateRun<'_, I>) -> Result<(), IoError> {
        let i = &run.integrator;
        self.frame(run.scene, i.time(), i.displacement(), Some(i.velocity()))
    }

    fn sync(&mut self) -> Result<(), IoError> {
        PlateWriter::sync(self)
    }

    fn save_state(&mut self, w: &mut StateWriter) -> Result<(), IoError> {
        self.sync()?;
        if let Some(csv) = &self.csv {
            w.u64(csv.written());
            w.len(csv.rows());
        }
        if let Some(pvd) = &self.pvd {
            w.u64(pvd.tail());
            w.len(pvd.len());
        }
        w.len(self.frames);
        Ok(())
    }
}

/// Steps a dynamic analysis from rest under the constant load, on the output schedule.
fn step_in_time<I: TimeIntegrator, F: FnMut(PlateProgress)>(
    scene: &PlateScene,
    integrator: I,
    out: &mut PlateWriter,
    summary: &mut PlateSummary,
    observer: &mut F,
) -> Result<(), RunError> {
    let (dt, _) = scene.analysis.stepping().expect("a dynamic analysis");
    let mut run = PlateRun {
        scene,
        integrator,
        tracker: Tracker {
            probes: vec![(0.0, 0.0); scene.probes.len()],
            deflection: (0.0, 0.0),
        },
        scale: norm(summary.applied_load).max(f64::MIN_POSITIVE),
        steps: 0,
    };
    let schedule = Schedule {
        total: scene.step_count(),
        step: dt,
        every: scene.output.every,
        checkpoint_every: None,
    };
    let (start, output_before) = (Instant::now(), out.seconds);
    // a plate on its own has no checkpoints (the scene refuses `checkpoint_every`) and no
    // interrupt: the writer is never called
    let control = Control {
        interrupt: None,
        resume: None,
        write: &mut |_, _, _| Ok(()),
    };
    let stop = drive(
        &mut run,
        schedule,
        &mut [out],
        &mut |fraction, run| {
            observer(PlateProgress {
                fraction,
                time: run.time(),
                phase: None,
            })
        },
        control,
    )?;
    if let Stop::Failed(e) = stop {
        return Err(e.into());
    }
    summary.wall_clock_seconds.solve =
        start.elapsed().as_secs_f64() - (out.seconds - output_before);
    summary.steps = run.steps;
    summary.simulated_time = run.integrator.time();
    finish(
        scene,
        run.integrator.displacement(),
        Some(&run.tracker),
        summary,
    );
    Ok(())
}
