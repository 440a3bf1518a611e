//! `tephra plot` and `tephra run --plot` through the binary (issue 25, item 3): a sphere
//! dropped on a mesh floor next to a plane wall, a short dynamic plate and a two-run sweep
//! each give PNGs (checked by their signature and IHDR size, 1024 × 640); a garbled, cut or
//! missing CSV gives exit code 2 and an error naming the file and line.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A 4 mm sphere 2 cm above the 0.4 m × 0.4 m mesh square `bottom` (z = 0), next to a plane
/// wall `side` it never reaches.
fn drop_scene(mesh: &Path) -> String {
    format!(
        "\
time: {{step: auto, duration: 0.08}}
gravity: [0, 0, -9.81]
materials:
  glass: {{youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}}
pairs:
  - {{materials: [glass, glass], restitution: 0.5, friction: 0.3}}
walls:
  - {{name: bottom, mesh: {{file: {}}}, material: glass}}
  - {{name: side, plane: {{point: [-0.1, 0, 0], normal: [1, 0, 0]}}, material: glass}}
particles:
  - list: [{{position: [0, 0, 0.02], velocity: [0, 0, 0], radius: 0.004, material: glass}}]
output: {{every: 0.01, vtk: true}}
threads: 1
",
        mesh.display()
    )
}

/// A 4 × 4 × 1 tet4 plate under a sudden pressure, 20 Newmark steps with a centre probe.
const PLATE: &str = "\
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [4, 4, 1], element: tet4}}
  fixed: [{set: x_min}, {set: x_max}]
  loads: [{pressure: {set: z_max, value: 1.0e4}}]
  analysis: {newmark: {step: 1.0e-5, duration: 2.0e-4}}
  probes: {centre: [0.2, 0.2, 0.005]}
output: {every: 2.0e-5, vtk: false}
threads: 1
";

/// Two glass spheres approaching each other, for a sweep over the restitution.
const PAIR: &str = "\
time: {step: 1.0e-6, duration: 1.0e-3}
gravity: [0, 0, 0]
materials:
  glass: {youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}
pairs:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.3}
particles:
  - list: [{position: [-0.0021, 0, 0], velocity: [0.1, 0, 0], radius: 0.002, material: glass},
           {position: [0.0021, 0, 0], velocity: [-0.1, 0, 0], radius: 0.002, material: glass}]
output: {every: 5.0e-4, vtk: false}
threads: 1
";

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tephra-plot-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn tephra(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tephra"))
        .args(args)
        .output()
        .expect("tephra starts")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Asserts that `path` is a PNG of 1024 × 640 pixels with some content: the 8-byte signature,
/// then the IHDR chunk with the big-endian width and height.
fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    assert_eq!(&bytes[12..16], b"IHDR", "{}", path.display());
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    assert_eq!((be(16), be(20)), (1024, 640), "{}", path.display());
    // A blank white 1024 × 640 PNG compresses to ~3 kB; axes, labels and curves add more.
    assert!(
        bytes.len() > 10_000,
        "{}: {} bytes",
        path.display(),
        bytes.len()
    );
}

#[test]
fn a_run_with_plot_writes_every_kind_of_particle_plot() {
    let dir = scratch("run");
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../meshes/box_bottom.stl");
    std::fs::write(dir.join("drop.yaml"), drop_scene(&mesh)).unwrap();
    let out = dir.join("run");
    let o = tephra(&[
        "run",
        dir.join("drop.yaml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--plot",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for name in [
        "energy",
        "wall_bottom",
        "pressure_bottom",
        "wall_side",
        "speed_histograms",
    ] {
        assert_png(&out.join("plots").join(format!("{name}.png")));
        assert!(
            text(&o.stdout).contains(&format!("plots/{name}.png")),
            "{}",
            text(&o.stdout)
        );
    }

    // A field that is not a number, at its line and column.
    std::fs::write(
        out.join("energy.csv"),
        "time,kinetic_translational\n0,0\n0.01,abc\n",
    )
    .unwrap();
    let o = tephra(&["plot", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr)
            .contains("energy.csv:3: column `kinetic_translational`: `abc` is not a number"),
        "{}",
        text(&o.stderr)
    );
    // A file cut in the middle of a row.
    std::fs::remove_file(out.join("energy.csv")).unwrap();
    let walls = std::fs::read_to_string(out.join("walls.csv")).unwrap();
    std::fs::write(out.join("walls.csv"), &walls[..walls.len() - 40]).unwrap();
    let o = tephra(&["plot", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let lines = walls.lines().count();
    assert!(
        text(&o.stderr).contains(&format!("walls.csv:{lines}: "))
            && text(&o.stderr).contains("fields, the header has 17"),
        "{}",
        text(&o.stderr)
    );
    // An empty file and a directory without outputs.
    std::fs::write(out.join("walls.csv"), "").unwrap();
    let o = tephra(&["plot", out.to_str().unwrap()]);
    assert!(
        text(&o.stderr).contains("walls.csv: empty: no header line"),
        "{}",
        text(&o.stderr)
    );
    let o = tephra(&["plot", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("no tephra output to plot"),
        "{}",
        text(&o.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_plate_run_plots_its_probe_and_says_the_support_reaction_is_absent() {
    let dir = scratch("plate");
    std::fs::write(dir.join("plate.yaml"), PLATE).unwrap();
    let out = dir.join("run");
    let o = tephra(&[
        "run",
        dir.join("plate.yaml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = tephra(&["plot", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_png(&out.join("plots/plate_deflection.png"));
    assert!(
        text(&o.stdout).contains("no plate_support.csv"),
        "{}",
        text(&o.stdout)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_plots_each_headline_number_against_the_swept_value() {
    let dir = scratch("sweep");
    std::fs::write(dir.join("pair.yaml"), PAIR).unwrap();
    let out = dir.join("sweep");
    let o = tephra(&[
        "sweep",
        dir.join("pair.yaml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "pairs[0].restitution=0.3,0.6,0.9",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = tephra(&["plot", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_png(&out.join("plots/sweep_final_energy_kinetic_translational.png"));
    assert_png(&out.join("plots/sweep_energy_balance_relative_error.png"));
    // The step count is the same in every run: no plot, and the report says why.
    assert!(!out.join("plots/sweep_steps.png").exists());
    let said = text(&o.stdout) + &text(&o.stderr);
    assert!(
        said.contains("sweep `steps`: the same in every run"),
        "{said}"
    );
    // A sweep.csv that is not one.
    std::fs::write(out.join("sweep.csv"), "a,b\n1,2\n").unwrap();
    let o = tephra(&["plot", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("sweep.csv:1: no `directory` column"),
        "{}",
        text(&o.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
