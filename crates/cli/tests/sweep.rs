//! `tephra sweep` through the binary (issue 25, item 1): a 2 × 2 sweep over Young's modulus
//! and a given time step of two glass spheres approaching each other, run with `--jobs 2`.
//! One combination, the stiff material at the large step, fails validation because the step
//! exceeds the stability limit of its normal contact mode (physics.md §6b, lagged velocity
//! Verlet: ω Δt < 2 (√(1 + ζ²) − ζ), ζ = √(5/6) ζ(e = 0.5) = 0.197, ω from the Hertz tangent
//! stiffness 2 Y* √(R* δ_max) at the 0.2 m/s approach, §7): 1.2325e-4 s at E = 5e7 Pa and
//! 1.9535e-5 s at E = 5e9 Pa (R = 2 mm, ν = 0.2, ρ = 2500), against steps of 1e-6 and 4e-5 s.
//! The sweep must still give four directories, each with its `scene.yaml`, and a
//! `sweep.csv` of four rows, the failed one with its error, and every number of the runs'
//! summaries by its key path. Step counts are exact
//! (duration / step).
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::Command;

const SCENE: &str = "\
time: {step: 1.0e-6, duration: 2.0e-3}
gravity: [0, 0, 0]
materials:
  glass: {youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}
pairs:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.3}
particles:
  - list: [{position: [-0.0021, 0, 0], velocity: [0.1, 0, 0], radius: 0.002, material: glass},
           {position: [0.0021, 0, 0], velocity: [-0.1, 0, 0], radius: 0.002, material: glass}]
output: {every: 1.0e-3, vtk: false}
threads: 1
";

/// A fresh scratch directory for the test `tag`.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tephra-sweep-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The rows of a CSV without quoted commas, as field lists (header first).
fn rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            // The error column is last and may be quoted with commas inside.
            let (head, tail) = match l.find(",\"") {
                Some(i) => (&l[..i], Some(l[i + 1..].to_string())),
                None => (l, None),
            };
            let mut fields: Vec<String> = head.split(',').map(String::from).collect();
            fields.extend(tail);
            fields
        })
        .collect()
}

#[test]
fn a_two_by_two_sweep_gives_four_runs_and_a_row_for_the_one_that_fails() {
    let dir = scratch("grid");
    let scene = dir.join("pair.yaml");
    std::fs::write(&scene, SCENE).unwrap();
    let out = dir.join("sweep");
    let status = Command::new(env!("CARGO_BIN_EXE_tephra"))
        .arg("sweep")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .args([
            "--set",
            "materials.glass.youngs_modulus=5.0e7,5.0e9",
            "--set",
            "time.step=1.0e-6,4.0e-5",
            "--jobs",
            "2",
        ])
        .status()
        .expect("tephra starts");
    // A failed run makes the sweep's exit code 1, after the table is written.
    assert_eq!(status.code(), Some(1));
    let table = rows(&out.join("sweep.csv"));
    assert_eq!(table.len(), 5, "{table:?}");
    let header = &table[0];
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (e, dt, name, status, steps, error) = (
        column("materials.glass.youngs_modulus"),
        column("time.step"),
        column("directory"),
        column("status"),
        column("steps"),
        header.len() - 1,
    );
    assert_eq!(header[error], "error");
    let expected = [
        ("5.0e7", "1.0e-6", "ok", "2000"),
        ("5.0e7", "4.0e-5", "ok", "50"),
        ("5.0e9", "1.0e-6", "ok", "2000"),
        ("5.0e9", "4.0e-5", "exit 2", ""),
    ];
    for (row, (y, step, st, n)) in table[1..].iter().zip(expected) {
        assert_eq!(
            (row[e].as_str(), row[dt].as_str(), row[status].as_str()),
            (y, step, st),
            "{row:?}"
        );
        let run = out.join(&row[name]);
        assert!(run.is_dir(), "{}", run.display());
        let written = std::fs::read_to_string(run.join("scene.yaml")).unwrap();
        assert!(
            written.contains(&format!("--set materials.glass.youngs_modulus={y}")),
            "{written}"
        );
        let modulus: f64 = written
            .split("youngs_modulus: ")
            .nth(1)
            .and_then(|t| t.split([',', '}', '\n']).next())
            .and_then(|t| t.trim().parse().ok())
            .unwrap();
        assert_eq!(modulus, y.parse::<f64>().unwrap(), "{written}");
        if st == "ok" {
            assert_eq!(row[steps], n, "{row:?}");
            assert!(row[error].is_empty(), "{row:?}");
        } else {
            assert!(row[error].contains("beyond stability"), "{row:?}");
            assert!(row[error].contains("--set time.step=4.0e-5"), "{row:?}");
        }
    }
    // Nested summary numbers are columns by key path. The soft, finely stepped run (Δt =
    // 1e-6 s, about t_c/300 of the 0.2 m/s Hertz impact, physics.md §7) keeps e² = 0.25 of
    // the kinetic energy ½ · 2 m (0.1 m/s)², m = (4/3)π (2 mm)³ · 2500 kg/m³: the lagged
    // scheme's restitution loss is 0.2 % at t_c/50 and shrinks with Δt (§8), so 0.5 %.
    let kinetic = column("final_energy.kinetic_translational");
    let mass = 4.0 / 3.0 * std::f64::consts::PI * 0.002f64.powi(3) * 2500.0;
    let ratio = table[1][kinetic].parse::<f64>().unwrap() / (mass * 0.1 * 0.1);
    assert!(
        (ratio - 0.25).abs() < 0.25 * 5e-3,
        "kinetic energy ratio {ratio}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The summary without its wall-clock fields (the only ones that differ between two
/// invocations of the same scene).
fn summary_without_timing(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.contains("wall_clock_seconds") && !l.contains("per_second"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Issue 25's verification: a sweep of four restitutions with `--jobs 2` gives, run for run,
/// the outputs of four separate `tephra run --set` invocations bitwise (energy.csv and
/// walls.csv byte for byte, summary.json but for its wall clock), and a sweep.csv of four rows.
#[test]
fn a_sweep_gives_the_runs_of_separate_invocations_bitwise() {
    let dir = scratch("bitwise");
    let scene = dir.join("pair.yaml");
    std::fs::write(&scene, SCENE).unwrap();
    let values = ["0.2", "0.4", "0.6", "0.8"];
    let out = dir.join("sweep");
    let status = Command::new(env!("CARGO_BIN_EXE_tephra"))
        .arg("sweep")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .args([
            "--set",
            &format!("pairs[0].restitution={}", values.join(",")),
        ])
        .args(["--jobs", "2"])
        .status()
        .expect("tephra starts");
    assert_eq!(status.code(), Some(0));
    let table = rows(&out.join("sweep.csv"));
    assert_eq!(table.len(), 1 + values.len(), "{table:?}");
    let name = table[0].iter().position(|h| h == "directory").unwrap();
    for (row, value) in table[1..].iter().zip(values) {
        let single = dir.join(format!("single_{value}"));
        let status = Command::new(env!("CARGO_BIN_EXE_tephra"))
            .arg("run")
            .arg(&scene)
            .args(["--quiet", "--out"])
            .arg(&single)
            .args(["--set", &format!("pairs[0].restitution={value}")])
            .status()
            .expect("tephra starts");
        assert_eq!(status.code(), Some(0));
        let swept = out.join(&row[name]);
        for file in ["energy.csv", "walls.csv"] {
            let (a, b) = (
                std::fs::read(swept.join(file)).unwrap(),
                std::fs::read(single.join(file)).unwrap(),
            );
            assert!(a == b, "{file} of restitution {value} differs");
        }
        assert_eq!(
            summary_without_timing(&swept.join("summary.json")),
            summary_without_timing(&single.join("summary.json")),
            "restitution {value}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
