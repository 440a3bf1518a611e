//! `tephra`: run or check a DEM scene or a plate on its own, sweep a scene's values, or plot
//! a run's outputs.
//!
//! Exit codes: 0 success, 1 simulation failure (for `sweep`: a run failed), 2 bad input.
mod check;
mod sweep;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use tephra_dem::prelude::{
    CohesionChoice, ContactVelocity, DemError, NormalChoice, RollingChoice, TangentialChoice,
};
use tephra_dem::walls::WallShape;
use tephra_fem::prelude::FemError;
use tephra_scene::prelude::*;

/// tephra: DEM–FEM co-simulation.
#[derive(Debug, Parser)]
#[command(version, about)]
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
    /// Validate a scene and print its models, materials, walls and time step (for a plate:
    /// element, nodes, DOFs, node sets and the critical explicit step).
    Check {
        /// The scene file (YAML).
        scene: PathBuf,
        /// Change a scene value by its YAML path, `pairs[0].restitution=0.3` (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<Override>,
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
        Command::Run { scene, set, .. } | Command::Check { scene, set } => (scene, set),
        Command::Plot { dir, times, bins } => {
            let options = tephra_plot::PlotOptions {
                histogram_times: times.clone(),
                bins: *bins,
            };
            return plot(dir, &options);
        }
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
        (Command::Check { .. }, SceneFile::Particles(scene)) => {
            check(&scene);
            ExitCode::SUCCESS
        }
        (Command::Check { .. }, SceneFile::Plate(plate)) => {
            check_plate(&plate);
            ExitCode::SUCCESS
        }
        (Command::Check { .. }, SceneFile::Coupled(coupled)) => {
            check(&coupled.scene);
            ExitCode::SUCCESS
        }
        (Command::Sweep { .. } | Command::Plot { .. }, _) => {
            unreachable!("a sweep or plot returns above")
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
            let result = match scene {
                SceneFile::Particles(scene) => run_scene(&scene, None, &out, threads, quiet),
                SceneFile::Coupled(c) => {
                    let CoupledScene { scene, plate } = *c;
                    run_scene(&scene, Some(plate), &out, threads, quiet)
                }
                SceneFile::Plate(plate) => run_plate_scene(&plate, &out, threads, quiet),
            };
            match result {
                Ok(()) if with_plot => plot(&out, &tephra_plot::PlotOptions::default()),
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {e}");
                    // A scene rejected before the first step is bad input too.
                    let bad_input = match &e {
                        RunError::Threads { .. } => true,
                        RunError::Dem(d) => !matches!(
                            d,
                            DemError::Unstable { .. }
                                | DemError::Panicked { .. }
                                | DemError::LeftDomain { .. }
                        ),
                        RunError::Fem(f) => matches!(f, FemError::NotPositiveDefinite { .. }),
                        RunError::Io(_) | RunError::Couple(_) => false,
                    };
                    ExitCode::from(if bad_input { 2 } else { 1 })
                }
            }
        }
    }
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

/// The progress bar of a run (hidden if `quiet`).
fn progress_bar(quiet: bool) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    let template = "{bar:40} {percent:>3}% t = {msg} [{elapsed_precise} < {eta}]";
    bar.set_style(ProgressStyle::with_template(template).expect("a valid progress template"));
    bar
}

/// Runs a particle scene, on `plate` (coupled) if given, and prints its summary.
fn run_scene(
    scene: &Scene,
    plate: Option<CoupledPlate>,
    out: &std::path::Path,
    threads: Option<usize>,
    quiet: bool,
) -> Result<(), RunError> {
    let bar = progress_bar(quiet);
    let progress = |p: Progress| {
        bar.set_position((p.fraction * 1000.0).round() as u64);
        bar.set_message(format!("{:.4e} s", p.simulation.time()));
    };
    let options = RunOptions { threads };
    let result = match plate {
        None => tephra_scene::run(scene, out, &options, progress),
        Some(plate) => {
            let coupled = CoupledScene {
                scene: scene.clone(),
                plate,
            };
            run_coupled(coupled, out, &options, progress)
        }
    };
    bar.finish_and_clear();
    print_warnings(scene);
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

fn check(scene: &Scene) {
    let c = &scene.contact;
    let normal = match c.normal {
        NormalChoice::Hertz => "hertz".to_string(),
        NormalChoice::Hooke {
            characteristic_velocity,
        } => format!("hooke (characteristic velocity {characteristic_velocity} m/s)"),
    };
    let tangential = match c.tangential {
        TangentialChoice::History => "history (Mindlin, Coulomb limit)",
        TangentialChoice::None => "none",
    };
    let cohesion = match c.cohesion {
        CohesionChoice::None => "none",
        CohesionChoice::Sjkr => "sjkr",
    };
    let rolling = match c.rolling {
        RollingChoice::None => "none".to_string(),
        RollingChoice::ConstantTorque => "cdt".to_string(),
        RollingChoice::ElasticPlastic { damping_ratio } => {
            format!("epsd (damping ratio {damping_ratio})")
        }
    };
    let velocity = match c.velocity {
        ContactVelocity::Lagged => {
            "lagged (half-step velocities as LIGGGHTS: velocity Verlet's stable step; restitution short of the input at coarse steps)"
        }
        ContactVelocity::Predicted => {
            "predicted (end-of-step velocities: the input restitution; a smaller stable step, docs/stability.md)"
        }
    };
    println!("scene: {}", scene.file.display());
    println!(
        "contact: normal {normal}, tangential {tangential}, cohesion {cohesion}, rolling {rolling}, no_attraction {}",
        c.no_attraction
    );
    println!("contact velocity: {velocity}");
    println!("materials:");
    for (i, name) in scene.material_names.iter().enumerate() {
        let m = scene
            .materials
            .material(tephra_dem::prelude::MaterialId(i as u16));
        println!(
            "  {name}: E = {:.4e} Pa, ν = {}, ρ = {} kg/m³",
            m.youngs_modulus, m.poisson_ratio, m.density
        );
    }
    println!("pairs:");
    for p in &scene.pairs {
        println!(
            "  [{}, {}]: e = {}, μ = {}, μ_r = {}, k_c = {} J/m³",
            p.materials[0],
            p.materials[1],
            p.properties.restitution,
            p.properties.friction,
            p.properties.rolling_friction,
            p.properties.cohesion_energy_density
        );
    }
    println!("walls:");
    for w in &scene.walls.walls {
        let material = &scene.material_names[w.material.material.0 as usize];
        let rigid = if w.material.rigid { ", rigid" } else { "" };
        match w.shape {
            WallShape::Plane(p) => println!(
                "  {}: plane through {:?}, normal {:?}, material {material}{rigid}",
                w.name,
                <[f64; 3]>::from(p.point),
                <[f64; 3]>::from(p.normal)
            ),
            WallShape::Cylinder(cy) => println!(
                "  {}: cylinder axis {:?} through {:?}, radius {} m, ω = {} rad/s, material {material}{rigid}",
                w.name,
                <[f64; 3]>::from(cy.axis),
                <[f64; 3]>::from(cy.axis_point),
                cy.radius,
                cy.angular_velocity
            ),
        }
    }
    for m in &scene.walls.meshes {
        let material = &scene.material_names[m.material.material.0 as usize];
        let rigid = if m.material.rigid { ", rigid" } else { "" };
        let area: f64 = m.mesh.areas().iter().sum();
        println!(
            "  {}: mesh of {} triangles, area {area:.4e} m², {:?}, surface velocity {:?}, material {material}{rigid}",
            m.name,
            m.mesh.triangle_count(),
            m.motion,
            <[f64; 3]>::from(m.mesh.surface_velocity())
        );
    }
    println!("particles: {}", scene.particles.len());
    for p in &scene.packs {
        println!("  {}: {} of {} placed", p.label, p.inserted, p.requested);
    }
    for s in &scene.streams {
        println!(
            "  {}: {:?} from t = {} s to {} s, velocity {:?}",
            s.label,
            s.spec.rate,
            s.spec.start,
            s.spec.end,
            <[f64; 3]>::from(s.spec.velocity)
        );
    }
    check::print_time_step(&scene.time_step);
    println!(
        "duration: {} s, {} steps, output every {} s",
        scene.duration,
        scene.step_count(),
        scene.output.every
    );
    println!("memory estimate: {} bytes", scene.memory_estimate());
    print_warnings(scene);
}

fn run_plate_scene(
    scene: &PlateScene,
    out: &std::path::Path,
    threads: Option<usize>,
    quiet: bool,
) -> Result<(), RunError> {
    let bar = progress_bar(quiet);
    let result = run_plate(scene, out, &RunOptions { threads }, |p| {
        bar.set_position((p.fraction * 1000.0).round() as u64);
        bar.set_message(format!("{:.4e} s", p.time));
    });
    bar.finish_and_clear();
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
        println!("probe {}: u = {:?} m{peak}", p.name, p.displacement);
    }
    if let Some(r) = s.reaction_total {
        println!(
            "applied load {:?} N, reaction total {r:?} N",
            s.applied_load
        );
    }
    if let Some(f) = &s.frequencies {
        println!("frequencies [Hz]: {f:.2?}");
    }
    Ok(())
}

fn check_plate(scene: &PlateScene) {
    let model = &scene.model;
    let mesh = model.mesh();
    println!("scene: {}", scene.file.display());
    println!(
        "plate: {} elements {}, {} nodes, {} DOFs ({} free)",
        mesh.n_elements(),
        scene.element(),
        mesh.n_nodes(),
        model.dofs().n_dofs(),
        model.dofs().n_free()
    );
    println!("node sets:");
    for (name, nodes) in mesh.node_sets() {
        println!("  {name}: {} nodes", nodes.len());
    }
    for f in &scene.fixed {
        let c: String = ["x", "y", "z"]
            .iter()
            .zip(f.components)
            .filter_map(|(n, on)| on.then_some(*n))
            .collect();
        println!("fixed: {} ({c})", f.set);
    }
    println!("applied load: {:?} N", scene.applied_load());
    for p in &scene.probes {
        println!("probe {}: {:?} m", p.name, p.point);
    }
    println!("analysis: {}", scene.analysis.name());
    if let Some((dt, duration)) = scene.analysis.stepping() {
        println!(
            "time step: {dt:.4e} s, duration {duration} s, {} steps",
            scene.step_count()
        );
    }
    println!("critical explicit step: {:.4e} s", scene.critical_step());
}
