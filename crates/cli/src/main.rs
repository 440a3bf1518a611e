//! `tephra`: run or check a DEM scene or a plate on its own, sweep a scene's values, compare
//! a coupled scene against its rigid twin, or plot a run's outputs.
//!
//! Exit codes: 0 success, 1 simulation failure (for `sweep`: a run failed), 2 bad input,
//! 130 interrupted (Ctrl-C during `run` or `resume`: the current steps are finished, a
//! checkpoint and the summary are written; `tephra resume OUT` continues).
mod check;
mod compare;
mod progress;
mod sweep;

use clap::{Parser, Subcommand};
use progress::RunProgress;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use tephra_dem::prelude::DemError;
use tephra_fem::prelude::FemError;
use tephra_scene::prelude::*;

/// tephra: DEM–FEM co-simulation.
#[derive(Debug, Parser)]
#[command(
    version,
    about,
    after_help = "Exit codes: 0 success, 1 simulation failure, 2 bad input, 130 interrupted \
                  (Ctrl-C: a checkpoint and the summary are written; `tephra resume OUT` continues)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scene (particles, or a plate on its own) and write its output.
    Run {
        /// The scene file (YAML).
        scene: PathBuf,
        /// Output directory (created if needed).
        #[arg(long)]
        out: PathBuf,
        /// Worker threads (overrides the scene's `threads`).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Change a scene value by its YAML path, `pairs[0].restitution=0.3` (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<Override>,
        /// Plot the outputs at the end (as `tephra plot OUT`).
        #[arg(long)]
        plot: bool,
    },
    /// Continue the run in DIR from its last checkpoint (`checkpoint.bin`, written every
    /// `output.checkpoint_every` and on Ctrl-C), with the scene it ran (`run_scene.yaml`):
    /// its outputs are cut back to the checkpoint and the results are bitwise those of an
    /// uninterrupted run.
    Resume {
        /// The output directory of the interrupted run.
        dir: PathBuf,
        /// Worker threads (overrides the scene's `threads`).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Validate a scene and print its models, materials, walls and time step (for a plate:
    /// element, nodes, DOFs, node sets and the critical explicit step).
    Check {
        /// The scene file (YAML).
        scene: PathBuf,
        /// Change a scene value by its YAML path, `pairs[0].restitution=0.3` (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<Override>,
        /// Wall-clock seconds of the timed probe of the first steps that estimates the run
        /// time (0: no probe).
        #[arg(long, value_name = "SECONDS", default_value_t = 1.0)]
        probe: f64,
        /// Worker threads of the probe (as `run --threads`).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Run every combination of the `--set` values, each in its own directory under `--out`,
    /// and write `sweep.csv` (one row per run: the values, the numbers of its summary.json).
    Sweep {
        /// The scene file (YAML).
        scene: PathBuf,
        /// Output directory (created if needed).
        #[arg(long)]
        out: PathBuf,
        /// A swept value, `pairs[0].restitution=0.1,0.3,0.6` (repeatable; every combination).
        #[arg(long = "set", value_name = "PATH=V1,V2,...")]
        set: Vec<String>,
        /// Runs at a time (each its own process).
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Worker threads of each run.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Run a coupled scene as written and with `coupling: rigid`, one after the other, into
    /// OUT/deformable and OUT/rigid, and write OUT/comparison.csv and comparison.md
    /// (momentum transferred, peak and mean pressure, deflection, contact duration, support
    /// reaction, wall clock).
    Compare {
        /// The coupled scene file (YAML).
        scene: PathBuf,
        /// Output directory (created if needed).
        #[arg(long)]
        out: PathBuf,
        /// Worker threads of both runs.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Draw PNG plots of a run or sweep directory into DIR/plots (energy ledger, wall forces
    /// and pressures, speed histograms, plate deflection and support, sweep numbers).
    Plot {
        /// The output directory of `tephra run` or `tephra sweep`.
        dir: PathBuf,
        /// Times of the speed histograms [s], comma-separated (default: four frames spread
        /// over the run).
        #[arg(long, value_delimiter = ',')]
        times: Vec<f64>,
        /// Bins of each speed histogram.
        #[arg(long, default_value_t = 30)]
        bins: usize,
    },
}

fn main() -> ExitCode {
    tephra_io::memory::map_large_blocks();
    let cli = Cli::parse();
    let (scene_path, sets) = match &cli.command {
        Command::Run { scene, set, .. } | Command::Check { scene, set, .. } => (scene, set),
        Command::Plot { dir, times, bins } => {
            let options = tephra_plot::PlotOptions {
                histogram_times: times.clone(),
                bins: *bins,
            };
            return plot(dir, &options);
        }
        Command::Compare {
            scene,
            out,
            threads,
        } => {
            return compare::compare(&compare::CompareArgs {
                scene: scene.clone(),
                out: out.clone(),
                threads: *threads,
            })
        }
        Command::Resume {
            dir,
            threads,
            quiet,
        } => return resume(dir, *threads, *quiet),
        Command::Sweep {
            scene,
            out,
            set,
            jobs,
            threads,
        } => {
            return sweep::sweep(&sweep::SweepArgs {
                scene: scene.clone(),
                out: out.clone(),
                sets: set.clone(),
                jobs: *jobs,
                threads: *threads,
            })
        }
    };
    let scene = match load_with_overrides(scene_path, sets) {
        Ok((s, _)) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    match (cli.command, scene) {
        (Command::Check { probe, threads, .. }, SceneFile::Particles(scene)) => {
            check::particles(&scene, None, threads, probe);
            ExitCode::SUCCESS
        }
        (Command::Check { .. }, SceneFile::Plate(plate)) => {
            check::plate(&plate);
            ExitCode::SUCCESS
        }
        (Command::Check { probe, threads, .. }, SceneFile::Coupled(coupled)) => {
            let CoupledScene { scene, plate } = *coupled;
            check::particles(&scene, Some(plate), threads, probe);
            ExitCode::SUCCESS
        }
        (
            Command::Sweep { .. }
            | Command::Plot { .. }
            | Command::Compare { .. }
            | Command::Resume { .. },
            _,
        ) => {
            unreachable!("a sweep, plot, comparison or resume returns above")
        }
        (
            Command::Run {
                out,
                threads,
                quiet,
                plot: with_plot,
                ..
            },
            scene,
        ) => {
            let control = RunControl {
                interrupt: interrupt_flag(),
                resume: None,
            };
            let result = match scene {
                SceneFile::Particles(scene) => {
                    run_scene(&scene, None, &out, (threads, quiet), control)
                }
                SceneFile::Coupled(c) => {
                    let CoupledScene { scene, plate } = *c;
                    run_scene(&scene, Some(plate), &out, (threads, quiet), control)
                }
                SceneFile::Plate(plate) => run_plate_scene(&plate, &out, threads, quiet),
            };
            match result {
                Ok(()) if with_plot => plot(&out, &tephra_plot::PlotOptions::default()),
                result => exit_code(result),
            }
        }
    }
}

/// Exit code 130 of an interrupted run (Ctrl-C, SIGINT: 128 + 2, as shells report it).
const INTERRUPTED: u8 = 130;

/// The exit code of a run's `result`, its error printed: 1 a simulation failure, 2 bad
/// input (also a scene rejected before the first step, or a checkpoint that does not fit),
/// 130 an interrupt.
fn exit_code(result: Result<(), RunError>) -> ExitCode {
    let Err(e) = result else {
        return ExitCode::SUCCESS;
    };
    if let RunError::Interrupted { .. } = e {
        eprintln!("{e}");
        return ExitCode::from(INTERRUPTED);
    }
    eprintln!("error: {e}");
    let bad_input = match &e {
        RunError::Threads { .. } | RunError::Checkpoint(_) => true,
        RunError::Dem(d) => !matches!(
            d,
            DemError::Unstable { .. } | DemError::Panicked { .. } | DemError::LeftDomain { .. }
        ),
        RunError::Fem(f) => matches!(f, FemError::NotPositiveDefinite { .. }),
        RunError::Io(_) | RunError::Couple(_) | RunError::Interrupted { .. } => false,
    };
    ExitCode::from(if bad_input { 2 } else { 1 })
}

/// The flag a SIGINT (Ctrl-C) sets, the handler installed on the first call; `None` (with a
/// warning) if it cannot be installed. A second SIGINT exits at once with 130, without the
/// checkpoint the first one asked for: every series is valid up to its last whole row, and an
/// unfinished checkpoint never replaces the last one (it is renamed into place only whole).
/// The `ctrlc` crate's handler runs on a thread of its own, so no code runs in signal
/// context and no `unsafe` is needed here.
fn interrupt_flag() -> Option<&'static AtomicBool> {
    static FLAG: AtomicBool = AtomicBool::new(false);
    let handler = || {
        if FLAG.swap(true, Ordering::Relaxed) {
            eprintln!(
                "second interrupt: exiting now; the outputs hold every whole row written, \
                 and the last complete checkpoint (if any) is the one `tephra resume` takes"
            );
            std::process::exit(INTERRUPTED.into());
        }
        eprintln!("interrupt: stopping after this chunk of steps with a checkpoint (Ctrl-C again exits at once)");
    };
    match ctrlc::set_handler(handler) {
        Ok(()) => Some(&FLAG),
        Err(e) => {
            eprintln!("warning: Ctrl-C will not checkpoint the run: {e}");
            None
        }
    }
}

/// `tephra resume DIR`: continues the run in `dir` from its checkpoint; exit codes as `run`.
fn resume(dir: &std::path::Path, threads: Option<usize>, quiet: bool) -> ExitCode {
    let Resume { scene, checkpoint } = match read_resume(dir) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let control = RunControl {
        interrupt: interrupt_flag(),
        resume: Some(&checkpoint),
    };
    let result = match scene {
        SceneFile::Particles(scene) => run_scene(&scene, None, dir, (threads, quiet), control),
        SceneFile::Coupled(c) => {
            let CoupledScene { scene, plate } = *c;
            run_scene(&scene, Some(plate), dir, (threads, quiet), control)
        }
        SceneFile::Plate(_) => {
            eprintln!("error: a plate on its own has no checkpoints to resume from");
            return ExitCode::from(2);
        }
    };
    exit_code(result)
}

/// `tephra plot`: the PNGs of `dir`, one line each, and the plots left out; exit code 2 if a
/// file is missing or malformed.
fn plot(dir: &std::path::Path, options: &tephra_plot::PlotOptions) -> ExitCode {
    match tephra_plot::plot_dir(dir, options) {
        Ok(report) => {
            for p in &report.written {
                println!("plot: {}", p.display());
            }
            for s in &report.skipped {
                println!("not plotted: {s}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn print_warnings(scene: &Scene) {
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
}

/// Runs a particle scene, on `plate` (coupled) if given, and prints its summary.
fn run_scene(
    scene: &Scene,
    plate: Option<CoupledPlate>,
    out: &std::path::Path,
    (threads, quiet): (Option<usize>, bool),
    control: RunControl,
) -> Result<(), RunError> {
    print_warnings(scene);
    let mut bar = RunProgress::new(quiet, scene.step_count());
    let progress = |p: Progress| {
        let sim = p.simulation;
        bar.update(
            p.fraction,
            sim.time(),
            sim.steps(),
            Some(sim.particles().len()),
        );
    };
    let options = RunOptions { threads };
    let result = match plate {
        None => tephra_scene::run_with(scene, out, &options, control, progress),
        Some(plate) => {
            let coupled = CoupledScene {
                scene: scene.clone(),
                plate,
            };
            run_coupled_with(coupled, out, &options, control, progress)
        }
    };
    bar.finish();
    let summary = result?;
    println!("output: {}", out.display());
    println!(
        "{} particles, {} steps of {:.4e} s to t = {:.4e} s in {:.2} s wall clock on {} thread(s)",
        summary.particle_count,
        summary.steps,
        summary.time_step,
        summary.simulated_time,
        summary.wall_clock_seconds,
        summary.threads
    );
    println!(
        "{:.3e} particle-steps/s, {} neighbour builds, {}",
        summary.particle_steps_per_second,
        summary.neighbor_builds,
        match summary.energy_balance_relative_error {
            Some(e) => format!("energy balance error {e:.3e}"),
            None => "no energy ledger".to_string(),
        }
    );
    for s in &summary.sources {
        println!(
            "source {}: {} of {} inserted, shortfall {}",
            s.source, s.inserted, s.requested, s.shortfall
        );
    }
    for m in &summary.mesh_walls {
        println!(
            "mesh wall {}: normal impulse {:.4e} N s, mean normal force {:.4e} N, mean pressure {:.4e} Pa",
            m.name, m.normal_impulse, m.mean_normal_force, m.mean_pressure
        );
    }
    if let Some(p) = &summary.plate {
        println!(
            "plate ({}): impulse from particles {:.6e} N s (z), to structure {:.6e} N s, support reaction {:.4e} N (z), max deflection {:.4e} m",
            p.schedule,
            p.impulse_from_particles[2],
            p.impulse_to_structure[2],
            p.support_reaction_final[2],
            p.max_deflection
        );
    }
    for w in &summary.warnings[scene.warnings.len()..] {
        eprintln!("warning: {w}");
    }
    Ok(())
}

fn run_plate_scene(
    scene: &PlateScene,
    out: &std::path::Path,
    threads: Option<usize>,
    quiet: bool,
) -> Result<(), RunError> {
    let mut bar = RunProgress::new(quiet, scene.step_count());
    let dt = scene.analysis.stepping().map_or(0.0, |(dt, _)| dt);
    let result = run_plate(scene, out, &RunOptions { threads }, |p| match p.phase {
        Some(name) => bar.phase(name),
        None => {
            let steps = if dt > 0.0 {
                (p.time / dt).round() as u64
            } else {
                0
            };
            bar.update(p.fraction, p.time, steps, None);
        }
    });
    bar.finish();
    let s = result?;
    println!("output: {}", out.display());
    let t = &s.wall_clock_seconds;
    println!(
        "{} analysis, {} {} nodes, {} DOFs ({} free); assembly {:.3} s, factorisation {:.3} s, solve {:.3} s, output {:.3} s",
        s.analysis, s.element, s.nodes, s.dofs, s.free_dofs, t.assembly, t.factorisation, t.solve, t.output
    );
    if let Some(dt) = s.time_step {
        println!(
            "{} steps of {dt:.4e} s to t = {:.4e} s",
            s.steps, s.simulated_time
        );
    }
    for p in &s.probes {
        let peak = p.magnitude.peak.map_or(String::new(), |m| {
            format!(
                ", peak |u| {m:.5e} m at t = {:.4e} s",
                p.magnitude.peak_time.unwrap_or(0.0)
            )
        });
        println!("probe {}: u = {} m{peak}", p.name, triple(&p.displacement));
    }
    if let Some(r) = s.reaction_total {
        println!(
            "applied load {} N, reaction total {} N",
            triple(&s.applied_load),
            triple(&r)
        );
    }
    if let Some(f) = &s.frequencies {
        println!("frequencies [Hz]: {f:.2?}");
    }
    Ok(())
}

/// A 3-vector as a reader writes it: `(x, y, z)` to five significant digits.
fn triple(v: &[f64; 3]) -> String {
    format!("({:.4e}, {:.4e}, {:.4e})", v[0], v[1], v[2])
}
