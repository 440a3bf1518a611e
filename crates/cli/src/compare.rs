//! `tephra compare`: a coupled scene run as written (the deformable plate) and with
//! `coupling: rigid` (the same triangles held fixed), one after the other with the same
//! threads, and one table of what the plate's deformability changes: `comparison.csv` and a
//! markdown copy `comparison.md` (issue 24, item 8).
use crate::sweep::{child_inputs, run_child, Outcome};
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tephra_plot::table::Table;
use tephra_scene::overrides::Override;

/// What `tephra compare` was asked to do.
pub struct CompareArgs {
    /// The coupled scene file.
    pub scene: PathBuf,
    /// The directory that receives `deformable/`, `rigid/` and the tables.
    pub out: PathBuf,
    /// Worker threads of both runs.
    pub threads: Option<usize>,
}

/// The headline numbers of one run, in [`QUANTITIES`] order.
type Numbers = [f64; 9];

/// Name, unit and meaning of each compared quantity.
const QUANTITIES: [(&str, &str, &str); 9] = [
    (
        "momentum_transferred",
        "N s",
        "|impulse the particles gave the plate|",
    ),
    (
        "peak_pressure",
        "Pa",
        "largest mean pressure over one output window (normal impulse / (area × window))",
    ),
    (
        "mean_pressure",
        "Pa",
        "normal impulse / (area × simulated time)",
    ),
    (
        "peak_deflection",
        "m",
        "largest nodal |u| over the output frames",
    ),
    ("final_deflection", "m", "largest nodal |u| at the end"),
    (
        "contact_duration",
        "s",
        "from the start of the first to the end of the last output window with a load on the plate (± one window)",
    ),
    (
        "support_reaction_peak",
        "N",
        "largest |support reaction| over the output frames",
    ),
    (
        "energy_balance_error",
        "-",
        "relative error of the coupled energy balance",
    ),
    (
        "wall_clock",
        "s",
        "wall-clock time of the stepping and output",
    ),
];

/// A located failure to read a run's outputs.
fn read_error(path: &Path, what: &str) -> String {
    format!("{}: {what}", path.display())
}

/// The plate's headline numbers of the run in `dir`, from its `summary.json` and
/// `pressure_plate.csv`.
fn numbers(dir: &Path) -> Result<Numbers, String> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| read_error(&path, &e.to_string()))?;
    let summary: Value =
        serde_json::from_str(&text).map_err(|e| read_error(&path, &e.to_string()))?;
    let number = |v: &Value, key: &str| {
        v.get(key)
            .and_then(Value::as_f64)
            .ok_or_else(|| read_error(&path, &format!("no number `{key}`")))
    };
    let plate = summary
        .get("plate")
        .ok_or_else(|| read_error(&path, "no `plate` object: not a coupled run"))?;
    let momentum = plate
        .get("impulse_from_particles")
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .filter_map(Value::as_f64)
                .map(|x| x * x)
                .sum::<f64>()
        })
        .ok_or_else(|| read_error(&path, "no `plate.impulse_from_particles`"))?
        .sqrt();
    let wall = summary
        .get("mesh_walls")
        .and_then(Value::as_array)
        .and_then(|walls| {
            walls
                .iter()
                .find(|w| w.get("name").and_then(Value::as_str) == Some("plate"))
        })
        .ok_or_else(|| read_error(&path, "no mesh wall `plate`"))?;
    let area = number(wall, "area")?;
    let pressure_path = dir.join("pressure_plate.csv");
    let table = Table::read(&pressure_path).map_err(|e| e.to_string())?;
    let time = table.require("time").map_err(|e| e.to_string())?;
    let force = table
        .require("mean_normal_force")
        .map_err(|e| e.to_string())?;
    let peak_pressure = force.iter().fold(0.0f64, |m, &f| m.max(f)) / area;
    let loaded: Vec<usize> = (1..force.len()).filter(|&i| force[i] > 0.0).collect();
    let contact_duration = match (loaded.first(), loaded.last()) {
        (Some(&first), Some(&last)) => time[last] - time[first - 1],
        _ => 0.0,
    };
    Ok([
        momentum,
        peak_pressure,
        number(wall, "mean_pressure")?,
        number(plate, "max_deflection")?,
        number(plate, "final_deflection")?,
        contact_duration,
        number(plate, "support_reaction_peak")?,
        number(plate, "energy_balance_error")?,
        number(&summary, "wall_clock_seconds")?,
    ])
}

/// `comparison.csv` and `comparison.md` of the two runs' numbers.
fn tables(schedule: &str, deformable: &Numbers, rigid: &Numbers) -> (String, String) {
    let mut csv = String::from("quantity,unit,deformable,rigid,deformable_over_rigid\n");
    let mut md = format!(
        "| quantity | unit | deformable ({schedule}) | rigid | deformable / rigid |\n|---|---|---|---|---|\n"
    );
    for (((name, unit, _), d), r) in QUANTITIES.iter().zip(deformable).zip(rigid) {
        let ratio = if *r != 0.0 {
            format!("{:.4}", d / r)
        } else {
            String::new()
        };
        let _ = writeln!(csv, "{name},{unit},{d:e},{r:e},{ratio}");
        let _ = writeln!(md, "| {name} | {unit} | {d:.4e} | {r:.4e} | {ratio} |");
    }
    md.push('\n');
    for (name, unit, meaning) in QUANTITIES {
        let _ = writeln!(md, "- `{name}` [{unit}]: {meaning}.");
    }
    (csv, md)
}

/// The schedule the scene names, from the deformable run's summary.
fn schedule(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .and_then(|v| v.pointer("/plate/schedule")?.as_str().map(str::to_string))
        .unwrap_or_else(|| "as written".into())
}

/// Runs the comparison; exit code 0 on success, 1 if a run failed, 2 for bad input.
pub fn compare(args: &CompareArgs) -> ExitCode {
    let scene = match tephra_scene::prelude::load_with_overrides(&args.scene, &[]) {
        Ok((scene, _)) => scene,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    match scene {
        tephra_scene::prelude::SceneFile::Coupled(c)
            if tephra_scene::coupled::schedule_name(c.plate.schedule) != "rigid" => {}
        _ => {
            eprintln!(
                "error: {}: `tephra compare` needs a scene with a `plate` and a deformable \
                 `coupling` (explicit, implicit, modal or quasi_static) to run against `rigid`",
                args.scene.display()
            );
            return ExitCode::from(2);
        }
    }
    let (source, exe) = match child_inputs(&args.scene) {
        Ok(inputs) => inputs,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let rigid = [Override {
        argument: "coupling=rigid".into(),
        path: "coupling".into(),
        value: "rigid".into(),
    }];
    let mut results = Vec::new();
    for (name, sets) in [("deformable", &[][..]), ("rigid", &rigid[..])] {
        let dir = args.out.join(name);
        let outcome: Outcome = run_child(&exe, &args.scene, args.threads, &source, sets, &dir);
        eprintln!("{}: {}", dir.display(), outcome.status);
        if outcome.status != "ok" {
            eprintln!("error: the {name} run failed: {}", outcome.error);
            return ExitCode::from(1);
        }
        match numbers(&dir) {
            Ok(n) => results.push(n),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    }
    let (csv, md) = tables(
        &schedule(&args.out.join("deformable")),
        &results[0],
        &results[1],
    );
    for (file, text) in [("comparison.csv", &csv), ("comparison.md", &md)] {
        let path = args.out.join(file);
        if let Err(e) = tephra_io::prelude::write_atomic(&path, text.as_bytes()) {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    }
    print!("{md}");
    ExitCode::SUCCESS
}
