//! A run killed with SIGKILL leaves every output series valid up to its last complete row
//! (issue 23, item 8). Runs of a small bed on a mesh floor, writing a frame at every step
//! (`energy.csv`, `walls.csv`, `pressure_bottom.csv`, `particles.pvd`, `wall_bottom.pvd` and
//! the `.vtp`/`.vtu` frames), are killed at several moments once their series have rows.
//! Every CSV must then parse as whole rows of numbers, one per header column, with strictly
//! increasing time; every `.pvd` must be a complete collection whose entries have strictly
//! increasing times and name complete VTK files. These are exact properties, so there is no
//! tolerance. (Linux can end an append at a page boundary inside a row only if the kill lands
//! while the kernel copies a batch, microseconds per write; see `tephra_io::csv::CsvSeries`.)
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A bed of 4 × 4 × 4 spheres falling onto the repository's two-triangle mesh floor beside a
/// plane wall, with a frame at every step, for far longer than the test lets it run.
fn scene(dir: &Path) -> PathBuf {
    let stl = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../meshes/box_bottom.stl");
    let text = format!(
        "\
time: {{step: auto, duration: 100.0}}
gravity: [0, 0, -9.81]
contact: {{normal: hertz, tangential: history}}
materials:
  glass: {{youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}}
pairs:
  - {{materials: [glass, glass], restitution: 0.5, friction: 0.5}}
walls:
  - {{name: bottom, mesh: {{file: {}}}, material: glass}}
  - {{name: x_min, plane: {{point: [-0.01, 0, 0], normal: [1, 0, 0]}}, material: glass}}
particles:
  - lattice: {{material: glass, radius: 0.002, origin: [0, 0, 0.01], spacing: 0.0045,
              counts: [4, 4, 4], jitter: 0.0002, seed: 7}}
output: {{every: 1.0e-9, vtk: true}}
",
        stl.display()
    );
    let path = dir.join("scene.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A `tephra run` child process, killed (if still running) when dropped, so that a failed
/// assertion leaves no run behind.
struct Run(Child);

impl Run {
    /// Starts `tephra run` on `scene` into `out`.
    fn spawn(scene: &Path, out: &Path) -> Self {
        let child = Command::new(env!("CARGO_BIN_EXE_tephra"))
            .arg("run")
            .arg(scene)
            .arg("--out")
            .arg(out)
            .args(["--threads", "1", "--quiet"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("tephra starts");
        Run(child)
    }

    /// Whether the run is still going.
    fn running(&mut self) -> bool {
        self.0.try_wait().unwrap().is_none()
    }

    /// Sends SIGKILL and waits for the process to end.
    fn kill(&mut self) {
        self.0.kill().unwrap();
        self.0.wait().unwrap();
    }
}

impl Drop for Run {
    fn drop(&mut self) {
        if self.running() {
            self.kill();
        }
    }
}

/// Data rows in `path` so far (0 while it does not exist).
fn rows(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count().saturating_sub(1))
}

/// Checks that the CSV at `path` is whole rows of numbers with increasing first column;
/// returns the number of rows.
fn check_csv(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path.display();
    assert!(text.ends_with('\n'), "{name} ends inside a row");
    let mut lines = text.lines();
    let columns = lines.next().expect("a header").split(',').count();
    let mut last = f64::NEG_INFINITY;
    let mut count = 0;
    for (i, line) in lines.enumerate() {
        let values: Vec<f64> = line
            .split(',')
            .map(|v| {
                v.parse()
                    .unwrap_or_else(|_| panic!("{name} row {}: `{v}`", i + 1))
            })
            .collect();
        assert_eq!(values.len(), columns, "{name} row {}", i + 1);
        assert!(values[0] > last, "{name} row {}: time {}", i + 1, values[0]);
        last = values[0];
        count += 1;
    }
    count
}

/// Checks that the `.pvd` at `path` is a complete collection of complete files with
/// increasing times; returns the number of entries.
fn check_pvd(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path.display();
    let body = text
        .strip_prefix("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n")
        .unwrap_or_else(|| panic!("{name}: no collection header"))
        .strip_suffix("  </Collection>\n</VTKFile>\n")
        .unwrap_or_else(|| panic!("{name}: no closing tags"));
    let mut last = f64::NEG_INFINITY;
    let mut count = 0;
    for line in body.lines() {
        let rest = line
            .strip_prefix("    <DataSet timestep=\"")
            .unwrap_or_else(|| panic!("{name}: `{line}`"));
        let (time, rest) = rest.split_once('"').unwrap();
        let time: f64 = time.parse().unwrap();
        assert!(time > last, "{name}: time {time} after {last}");
        last = time;
        let file = rest
            .strip_prefix(" group=\"\" part=\"0\" file=\"")
            .and_then(|r| r.strip_suffix("\"/>"))
            .unwrap_or_else(|| panic!("{name}: `{line}`"));
        let frame = std::fs::read(path.with_file_name(file)).unwrap();
        assert!(frame.ends_with(b"</VTKFile>\n"), "{file} is incomplete");
        count += 1;
    }
    count
}

#[test]
fn killed_runs_leave_whole_rows_and_complete_collections() {
    let dir = std::env::temp_dir().join(format!("tephra-killed-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = scene(&dir);
    // Two runs at once, killed 0 and 0.5 s after their CSVs have rows.
    let runs: Vec<(PathBuf, Run, f64)> = [0.0, 0.5]
        .iter()
        .enumerate()
        .map(|(k, &delay)| {
            let out = dir.join(format!("out{k}"));
            let run = Run::spawn(&scene, &out);
            (out, run, delay)
        })
        .collect();
    let start = Instant::now();
    for (out, mut run, delay) in runs {
        let csvs = ["energy.csv", "walls.csv", "pressure_bottom.csv"].map(|f| out.join(f));
        while csvs.iter().any(|f| rows(f) == 0) {
            assert!(run.running(), "the run ended early");
            assert!(start.elapsed() < Duration::from_secs(60), "no rows in 60 s");
            std::thread::sleep(Duration::from_millis(5));
        }
        std::thread::sleep(Duration::from_secs_f64(delay));
        assert!(run.running(), "the run ended early");
        run.kill();
        assert!(!out.join("summary.json").exists());
        let mut counts = Vec::new();
        for entry in std::fs::read_dir(&out).unwrap() {
            let path = entry.unwrap().path();
            match path.extension().and_then(|e| e.to_str()) {
                Some("csv") => counts.push((path.clone(), check_csv(&path))),
                Some("pvd") => counts.push((path.clone(), check_pvd(&path))),
                _ => {}
            }
        }
        counts.sort();
        println!("killed {delay} s after the first rows: {counts:?}");
        assert_eq!(counts.len(), 5, "{counts:?}");
        assert!(counts.iter().all(|&(_, n)| n > 0), "{counts:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
