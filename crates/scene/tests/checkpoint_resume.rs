//! Issue 25 item 2: a run stopped at about half its duration (the interrupt a Ctrl-C sets,
//! which writes a checkpoint after the current steps) and resumed from its checkpoint gives
//! results bitwise identical to the uninterrupted run: every CSV byte for byte, the physics
//! numbers of `summary.json`, the last VTK frame of the particles, of the mesh walls and of
//! the plate. Bitwise equality is the property (the checkpoint holds every state bit a step
//! reads), so there is no tolerance. The scenes hold every kind of state the checkpoint
//! carries: a stream (its generators, backlog and counts), a rotating STL mesh wall
//! (`meshes/paddle.stl`, vertical at x = 0.17 m: moved vertices, incrementally rotated
//! normals, contact slots), the contact histories of the
//! neighbour list, and a damped plate coupled with Newmark every 7 DEM steps (its integrator and
//! the energy its Rayleigh damping dissipated, in energy.csv's `plate_damping`, the
//! interval's pending impulse and the sub-step counter: the stop falls inside an interval);
//! the DEM-only scene is stopped on 2 threads and resumed on 1 (the determinism rule).
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use tephra_scene::prelude::*;

/// Glass spheres streamed in at 1500/s, thrown towards the rotating wall; `floor` is the
/// floor (a plane wall, or the plate: `plate` and `coupling` sections).
fn scene(floor: &str) -> String {
    let paddle = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../meshes/paddle.stl")
        .display()
        .to_string();
    format!(
        "\
time: {{step: auto, duration: 0.05}}
gravity: [0, 0, -9.81]
contact: {{normal: hertz, tangential: history}}
materials:
  glass: {{youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}}
  aluminium: {{youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}}
pairs:
  - {{materials: [glass, glass], restitution: 0.5, friction: 0.5}}
  - {{materials: [glass, aluminium], restitution: 0.4, friction: 0.4}}
walls:
  - {{name: x_min, plane: {{point: [0, 0, 0], normal: [1, 0, 0]}}, material: aluminium}}
  - name: paddle
    mesh: {{file: {paddle}}}
    material: aluminium
    motion: {{rotation: {{point: [0.17, 0.1, 0], axis: [0, 0, 1], angular_velocity: 0.5}}}}
{floor}
particles:
  - stream: {{face: {{rectangle: {{center: [0.12, 0.1, 0.06], u: [0.03, 0, 0], v: [0, 0.03, 0], normal: [0, 0, 1]}}}},
              extrusion: 0.012, rate: {{particles_per_second: 1500}}, velocity: [1.5, 0, -1.5],
              distribution: {{radius: 0.004, material: glass}}, seed: 11}}
output: {{every: 0.005, vtk: true, checkpoint_every: 0.01}}
"
    )
}

/// The coupled floor: a clamped aluminium plate under the particles, Newmark every 7 steps.
const PLATE: &str = "\
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.2, 0.2, 0.01], divisions: [4, 4, 1], element: tet4}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  loaded: z_max
  wall_material: aluminium
  damping: {alpha: 100.0, beta: 1.0e-6}
coupling: {implicit: {every: 7}}";

/// The DEM-only floor: a plane at the plate's surface height.
const PLANE: &str =
    "  - {name: floor, plane: {point: [0, 0, 0.01], normal: [0, 0, 1]}, material: aluminium}";

/// A fresh folder holding the scene `text`; the scene file's path.
fn folder(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tephra-resume-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("scene.yaml");
    std::fs::write(&file, text).unwrap();
    file
}

/// Runs `scene` into `out` on `threads` threads under `control`, stopping it (the interrupt)
/// once the progress passes `stop_at` of the duration.
fn run(
    scene: SceneFile,
    out: &Path,
    threads: usize,
    stop_at: f64,
    resume: Option<&tephra_io::checkpoint::Checkpoint>,
) -> Result<Summary, RunError> {
    let flag = AtomicBool::new(false);
    let control = RunControl {
        interrupt: Some(&flag),
        resume,
    };
    let options = RunOptions {
        threads: Some(threads),
    };
    let observer = |p: Progress| {
        if p.fraction >= stop_at {
            flag.store(true, Ordering::Relaxed);
        }
    };
    match scene {
        SceneFile::Particles(s) => run_with(&s, out, &options, control, observer),
        SceneFile::Coupled(c) => run_coupled_with(*c, out, &options, control, observer),
        SceneFile::Plate(_) => unreachable!("a particle scene"),
    }
}

/// `summary.json` without what depends on the wall clock, the thread count or the stop.
fn physics(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let map = v.as_object_mut().unwrap();
    for key in ["wall_clock_seconds", "particle_steps_per_second", "threads"] {
        map.remove(key).expect("a summary key");
    }
    v
}

/// `wall_clock_seconds` of `dir`'s `summary.json` [s].
fn wall_clock(dir: &Path) -> f64 {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    v["wall_clock_seconds"].as_f64().unwrap()
}

/// The files of `dir` whose names end in `suffix`, sorted.
fn files(dir: &Path, suffix: &str) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(suffix))
        .collect();
    names.sort();
    names
}

/// Wall clocks of a stopped and resumed run [s].
struct Clocks {
    /// `wall_clock_seconds` of the interrupted run's summary.
    interrupted: f64,
    /// `wall_clock_seconds` of the resumed run's summary.
    resumed: f64,
    /// The resumed process's own time, measured around its run.
    resume_process: f64,
}

/// Runs `text` uninterrupted on 1 thread and stopped at half on `threads_first`, resumed on
/// `threads_resume`; asserts the outputs bitwise equal. Returns the uninterrupted summary,
/// the steps taken before the stop and the wall clocks.
fn stop_and_resume(
    name: &str,
    text: &str,
    threads_first: usize,
    threads_resume: usize,
) -> (Value, u64, Clocks) {
    let file = folder(name, text);
    let base = file.parent().unwrap();
    let (whole, parts) = (base.join("whole"), base.join("parts"));
    let summary = run(
        SceneFile::load(&file).unwrap(),
        &whole,
        1,
        f64::INFINITY,
        None,
    )
    .unwrap();
    assert_eq!(summary.status, "ok");
    let stopped = run(
        SceneFile::load(&file).unwrap(),
        &parts,
        threads_first,
        0.5,
        None,
    );
    let Err(RunError::Interrupted { time, .. }) = stopped else {
        panic!("{name}: the run was not interrupted: {stopped:?}");
    };
    assert!(time > 0.02 && time < 0.04, "{name}: stopped at {time} s");
    let interrupted_clock = wall_clock(&parts);
    let interrupted = physics(&parts);
    assert_eq!(interrupted["status"], "interrupted");
    let stop = interrupted["steps"].as_u64().unwrap();
    println!("{name}: stopped after {stop} steps");
    let Resume { scene, checkpoint } = read_resume(&parts).unwrap();
    let resume_start = std::time::Instant::now();
    let resumed = run(
        scene,
        &parts,
        threads_resume,
        f64::INFINITY,
        Some(&checkpoint),
    )
    .unwrap();
    let clocks = Clocks {
        interrupted: interrupted_clock,
        resumed: resumed.wall_clock_seconds,
        resume_process: resume_start.elapsed().as_secs_f64(),
    };
    assert_eq!(resumed.status, "ok");
    assert_eq!(resumed.steps, summary.steps);
    let csvs = files(&whole, ".csv");
    assert!(csvs.len() >= 3, "{csvs:?}");
    assert_eq!(csvs, files(&parts, ".csv"));
    for csv in &csvs {
        let (a, b) = (
            std::fs::read(whole.join(csv)).unwrap(),
            std::fs::read(parts.join(csv)).unwrap(),
        );
        assert!(a == b, "{name}: {csv} differs");
    }
    for pvd in files(&whole, ".pvd") {
        let a = std::fs::read(whole.join(&pvd)).unwrap();
        assert!(
            a == std::fs::read(parts.join(&pvd)).unwrap(),
            "{name}: {pvd} differs"
        );
    }
    // the last frame of every series: particles, each mesh wall, the plate
    for suffix in [".vtp", ".vtu"] {
        let frames = files(&whole, suffix);
        assert_eq!(frames, files(&parts, suffix), "{name}: the frames differ");
        let mut last: Vec<&String> = Vec::new();
        for f in &frames {
            let series = f.rsplit_once('_').unwrap().0;
            match last.last() {
                Some(l) if l.rsplit_once('_').unwrap().0 == series => *last.last_mut().unwrap() = f,
                _ => last.push(f),
            }
        }
        for f in last {
            let a = std::fs::read(whole.join(f)).unwrap();
            assert!(
                a == std::fs::read(parts.join(f)).unwrap(),
                "{name}: {f} differs"
            );
        }
    }
    let (a, b) = (physics(&whole), physics(&parts));
    assert_eq!(a, b, "{name}: summary.json differs");
    std::fs::remove_dir_all(base).unwrap();
    (a, stop, clocks)
}

#[test]
fn a_coupled_run_with_a_stream_and_a_mesh_wall_resumes_bitwise() {
    let (summary, stop, _) = stop_and_resume("coupled", &scene(PLATE), 1, 1);
    assert_ne!(stop % 7, 0, "the stop falls inside a coupling interval");
    // the scene does what it is meant to test: particles inserted, on the paddle and the plate
    let mesh = summary["mesh_walls"].as_array().unwrap();
    let impulse = |name: &str| {
        mesh.iter()
            .find(|m| m["name"] == name)
            .map(|m| m["normal_impulse"].as_f64().unwrap())
            .unwrap()
    };
    assert!(
        summary["particle_count"].as_u64().unwrap() > 40,
        "{summary}"
    );
    assert!(impulse("paddle") > 0.0, "{summary}");
    assert!(impulse("plate") > 0.0, "{summary}");
}

#[test]
fn a_dem_run_stopped_on_two_threads_resumes_bitwise_on_one() {
    let (summary, _, clocks) = stop_and_resume("dem", &scene(PLANE), 2, 1);
    // the resumed summary's wall clock includes the first process's: the checkpoint, written
    // as that process stopped, carries its time (without it, the resumed run's clock is less
    // than its own process's time, and particle_steps_per_second counts the whole run's
    // particle-steps over the second half's time)
    let earlier = clocks.resumed - clocks.resume_process;
    assert!(
        earlier > 0.5 * clocks.interrupted && earlier <= clocks.interrupted,
        "resumed {} s, of which its own process {} s; the interrupted run {} s",
        clocks.resumed,
        clocks.resume_process,
        clocks.interrupted
    );
    assert!(
        summary["particle_count"].as_u64().unwrap() > 40,
        "{summary}"
    );
}
