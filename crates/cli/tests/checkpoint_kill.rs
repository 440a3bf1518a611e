//! Issue 25 items 2 and 6 through the `tephra` binary: a run killed with SIGKILL (in the
//! middle of a checkpoint write, and at other moments, a resumed run killed again) or stopped
//! with SIGINT (Ctrl-C) and then resumed with `tephra resume` ends with outputs byte for byte
//! those of the uninterrupted run, and what a kill leaves behind is valid: every CSV is a
//! prefix of the uninterrupted run's ending with a whole row, every `.pvd` a complete
//! collection of the uninterrupted run's first entries. A damaged checkpoint or a changed
//! scene is refused with exit code 2 and a message naming the file. These are exact
//! properties (determinism), so there is no tolerance.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

/// Glass spheres streamed onto a floor against the STL wall `meshes/paddle.stl` (`PADDLE`,
/// vertical at x = 0.17 m), a frame every 2 ms and a checkpoint every 10 ms of 0.1 s.
const SCENE: &str = "\
time: {step: auto, duration: 0.1}
gravity: [0, 0, -9.81]
contact: {normal: hertz, tangential: history}
materials:
  glass: {youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}
pairs:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.5}
walls:
  - {name: floor, plane: {point: [0, 0, 0], normal: [0, 0, 1]}, material: glass}
  - {name: paddle, mesh: {file: PADDLE}, material: glass}
particles:
  - stream: {face: {rectangle: {center: [0.12, 0.1, 0.05], u: [0.03, 0, 0], v: [0, 0.03, 0], normal: [0, 0, 1]}},
             extrusion: 0.012, rate: {particles_per_second: 1500}, velocity: [1.5, 0, -1.5],
             distribution: {radius: 0.004, material: glass}, seed: 5}
output: {every: 0.002, vtk: true, checkpoint_every: 0.01}
";

/// A fresh folder `base` with the scene; the scene file, `base` and the uninterrupted
/// run's output `base/whole`, run.
fn setup(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let base = std::env::temp_dir().join(format!("tephra-kill-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let paddle = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../meshes/paddle.stl");
    let scene = base.join("scene.yaml");
    let text = SCENE.replace("PADDLE", &paddle.display().to_string());
    std::fs::write(&scene, text).unwrap();
    let whole = base.join("whole");
    let status = spawn_run(&scene, &whole, None).wait().unwrap();
    assert!(status.success());
    (scene, base, whole)
}

/// `tephra ARGS` with checkpoint writes pausing `pause` seconds before their rename (if any).
fn tephra(args: &[&std::ffi::OsStr], pause: Option<f64>) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tephra"));
    c.args(args).args(["--threads", "1", "--quiet"]);
    if let Some(p) = pause {
        c.env("TEPHRA_TEST_CHECKPOINT_PAUSE", p.to_string());
    }
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

/// Starts `tephra run scene --out out`.
fn spawn_run(scene: &Path, out: &Path, pause: Option<f64>) -> Child {
    let args = [
        "run".as_ref(),
        scene.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ];
    tephra(&args, pause).spawn().unwrap()
}

/// Runs `tephra resume dir` to its end.
fn resume(dir: &Path) -> Output {
    tephra(&["resume".as_ref(), dir.as_os_str()], None)
        .output()
        .unwrap()
}

/// Waits (up to 60 s) until `ready` holds, the child still running.
fn wait_for(child: &mut Child, what: &str, ready: impl Fn() -> bool) {
    let start = Instant::now();
    while !ready() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before {what}"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no {what} in 60 s"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Whether `dir` holds a checkpoint being written (its temporary file).
fn writing_checkpoint(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries.filter_map(Result::ok).any(|e| {
            let name = e.file_name().into_string().unwrap_or_default();
            name.starts_with(".checkpoint.bin.") && name.ends_with(".tmp")
        })
    })
}

/// SIGKILLs `child` and waits for it.
fn kill(child: &mut Child) -> ExitStatus {
    child.kill().unwrap();
    child.wait().unwrap()
}

/// The data files (CSV, `.pvd`, `.vtp`, `.vtu`) of `dir`, sorted.
fn data_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| {
            [".csv", ".pvd", ".vtp", ".vtu"]
                .iter()
                .any(|s| n.ends_with(s))
        })
        .collect();
    names.sort();
    names
}

const PVD_FOOTER: &str = "  </Collection>\n</VTKFile>\n";

/// Checks what a killed run left in `dir` against the uninterrupted run in `whole`: each
/// CSV a prefix of the whole run's ending with a row, each `.pvd` complete and a prefix of
/// the whole run's entries. Returns the rows of `walls.csv`.
fn check_killed(dir: &Path, whole: &Path) -> usize {
    let mut walls_rows = 0;
    for name in data_files(dir) {
        let (part, full) = (
            std::fs::read_to_string(dir.join(&name)).unwrap(),
            std::fs::read_to_string(whole.join(&name)).unwrap(),
        );
        if name.ends_with(".csv") {
            assert!(part.ends_with('\n'), "{name} ends inside a row");
            assert!(full.starts_with(&part), "{name} is not the whole run's");
            if name == "walls.csv" {
                walls_rows = part.lines().count() - 1;
            }
        } else if name.ends_with(".pvd") {
            let body = part.strip_suffix(PVD_FOOTER).expect("a complete .pvd");
            assert!(full.starts_with(body), "{name} is not the whole run's");
        }
    }
    walls_rows
}

/// Resumes the run in `out` to its end, asserts its outputs those of `whole` and removes
/// the test's folder `base`.
fn resume_to_the_end(out: &Path, whole: &Path, base: &Path) {
    let done = resume(out);
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert!(done.status.success(), "{stderr}");
    assert_same_outputs(out, whole);
    std::fs::remove_dir_all(base).unwrap();
}

/// Asserts that `dir` holds byte for byte the outputs of `whole`.
fn assert_same_outputs(dir: &Path, whole: &Path) {
    let names = data_files(whole);
    assert_eq!(names, data_files(dir));
    assert!(names.len() > 100, "{} files", names.len());
    for name in names {
        let same =
            std::fs::read(dir.join(&name)).unwrap() == std::fs::read(whole.join(&name)).unwrap();
        assert!(same, "{name} differs from the uninterrupted run's");
    }
}

#[test]
fn killed_runs_resume_to_the_uninterrupted_outputs() {
    let (scene, base, whole) = setup("sigkill");

    // killed in the middle of the second checkpoint write (after the temporary file's fsync,
    // before its rename): the first checkpoint stays whole
    let out = base.join("out");
    let mut child = spawn_run(&scene, &out, Some(0.3));
    let first = out.join("checkpoint.bin");
    wait_for(&mut child, "the first checkpoint", || first.exists());
    wait_for(&mut child, "the second checkpoint write", || {
        writing_checkpoint(&out)
    });
    kill(&mut child);
    let rows = check_killed(&out, &whole);
    println!("killed during a checkpoint write with {rows} rows in walls.csv");
    // resumed, and the resumed run killed again 50 ms after its next checkpoint lands
    let before = std::fs::metadata(&first).unwrap().modified().unwrap();
    let mut child = tephra(&["resume".as_ref(), out.as_os_str()], None)
        .spawn()
        .unwrap();
    wait_for(&mut child, "a checkpoint of the resumed run", || {
        std::fs::metadata(&first).is_ok_and(|m| m.modified().unwrap() > before)
    });
    std::thread::sleep(Duration::from_millis(50));
    if child.try_wait().unwrap().is_none() {
        kill(&mut child);
    }
    let rows = check_killed(&out, &whole);
    println!("resumed run killed with {rows} rows in walls.csv");
    resume_to_the_end(&out, &whole, &base);
}

#[test]
fn sigint_checkpoints_and_the_resumed_run_ends_as_the_uninterrupted_one() {
    let (scene, base, whole) = setup("sigint");
    let out = base.join("out");
    let mut child = spawn_run(&scene, &out, None);
    wait_for(&mut child, "the first checkpoint", || {
        out.join("checkpoint.bin").exists()
    });
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("continue with `tephra resume"), "{stderr}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"interrupted\""), "{summary}");
    check_killed(&out, &whole);
    resume_to_the_end(&out, &whole, &base);
}

/// A second SIGINT while the first one's checkpoint is being written (held 30 s before its
/// rename by the test hook) exits at once with 130 and leaves valid outputs, the unfinished
/// checkpoint not in place (this run had none whole yet, so `checkpoint.bin` is absent).
#[test]
fn a_second_sigint_exits_at_once_and_loses_nothing() {
    let (scene, base, whole) = setup("sigint2");
    let out = base.join("out");
    let mut child = spawn_run(&scene, &out, Some(30.0));
    wait_for(&mut child, "a checkpoint write", || {
        writing_checkpoint(&out)
    });
    let interrupt = || {
        let sent = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
    };
    let start = Instant::now();
    interrupt();
    std::thread::sleep(Duration::from_millis(200));
    interrupt();
    let output = child.wait_with_output().unwrap();
    let elapsed = start.elapsed();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("second interrupt: exiting now"), "{stderr}");
    // the checkpoint write it interrupted would have held the run for 30 s
    assert!(elapsed < Duration::from_secs(20), "{elapsed:?}");
    assert!(
        !out.join("checkpoint.bin").exists(),
        "the first checkpoint never landed"
    );
    check_killed(&out, &whole);
    std::fs::remove_dir_all(&base).unwrap();
}

/// A cut checkpoint, a garbled one and a changed scene copy are refused with exit code 2
/// and a message naming the file and what does not match.
#[test]
fn a_damaged_checkpoint_or_a_changed_scene_is_refused() {
    let (_, base, out) = setup("refused");
    let checkpoint = out.join("checkpoint.bin");
    let good = std::fs::read(&checkpoint).unwrap();
    let refused = |expected: &str| {
        let o = resume(&out);
        let stderr = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(expected), "{stderr}");
    };
    std::fs::write(&checkpoint, &good[..good.len() / 2]).unwrap();
    refused("checkpoint.bin: not a usable checkpoint: the checksum does not match (the file is cut short or damaged)");
    let mut garbled = good.clone();
    garbled[good.len() / 3] ^= 0xff;
    std::fs::write(&checkpoint, &garbled).unwrap();
    refused("checkpoint.bin: not a usable checkpoint: the checksum does not match");
    std::fs::write(&checkpoint, b"not a checkpoint").unwrap();
    refused("checkpoint.bin: not a usable checkpoint: it does not start with the magic `TEPHRACK`");
    std::fs::write(&checkpoint, &good).unwrap();
    let copy = out.join("run_scene.yaml");
    let text = std::fs::read_to_string(&copy).unwrap();
    std::fs::write(&copy, text.replace("seed: 5", "seed: 6")).unwrap();
    refused("run_scene.yaml changed since the checkpoint was written");
    std::fs::remove_dir_all(&base).unwrap();
}
