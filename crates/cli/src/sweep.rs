//! `tephra sweep`: every combination of `--set path=v1,v2,...` run as its own `tephra run`
//! child process in a directory of its own, and `sweep.csv` with one row per run.
use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use tephra_scene::overrides::{apply, Override};

/// What `tephra sweep` was asked to do.
pub struct SweepArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// The directory that receives one sub-directory per run and `sweep.csv`.
    pub out: PathBuf,
    /// `path=v1,v2,...` arguments, one per swept value.
    pub sets: Vec<String>,
    /// Runs at a time.
    pub jobs: usize,
    /// Threads of each run (`tephra run --threads`).
    pub threads: Option<usize>,
}

/// One swept path and its values.
struct Axis {
    path: String,
    values: Vec<String>,
}

/// Splits `v1,v2,...` at the commas outside brackets, braces and quotes, so that inline YAML
/// (`[0, 0, -9.81]`) stays one value.
fn split_values(list: &str) -> Vec<String> {
    let mut values = Vec::new();
    let mut depth = 0i32;
    let mut quote = None;
    let mut current = String::new();
    for c in list.chars() {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                values.push(current.trim().to_string());
                current.clear();
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    values.push(current.trim().to_string());
    values
}

/// A directory-name-safe rendering of `path=value` (characters other than letters, digits,
/// `.`, `-`, `+` and `=` become `_`).
fn safe(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '+' | '=') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Quotes a CSV field if it holds a comma, quote or line break.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Every number in `value` under its key path (`steps`, `final_energy.kinetic_translational`,
/// `walls.bottom.normal_impulse`, `plate.impulse_from_particles.z`): objects by key, arrays of
/// named objects by their `name`, 3-vectors by `x`, `y`, `z`, other arrays by index.
fn numeric_leaves(value: &serde_json::Value, path: String, out: &mut BTreeMap<String, String>) {
    use serde_json::Value;
    let join = |key: &str| {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    };
    match value {
        Value::Number(n) => {
            out.insert(path, n.to_string());
        }
        Value::Object(map) => {
            for (key, v) in map {
                numeric_leaves(v, join(key), out);
            }
        }
        Value::Array(items) => {
            let vector = items.len() == 3 && items.iter().all(Value::is_number);
            for (i, v) in items.iter().enumerate() {
                let key = match (v.get("name").and_then(Value::as_str), vector) {
                    (Some(name), _) => name.to_string(),
                    (None, true) => ["x", "y", "z"][i].to_string(),
                    (None, false) => i.to_string(),
                };
                numeric_leaves(v, join(&key), out);
            }
        }
        _ => {}
    }
}

/// The text of `scene` and the path of this `tephra` binary, what every child run needs.
pub(crate) fn child_inputs(scene: &Path) -> Result<(String, PathBuf), String> {
    let source = std::fs::read_to_string(scene)
        .map_err(|e| format!("{}: cannot read the scene: {e}", scene.display()))?;
    let exe = std::env::current_exe().map_err(|e| format!("cannot find the tephra binary: {e}"))?;
    Ok((source, exe))
}

/// One child run and what it gave.
pub(crate) struct Outcome {
    /// `ok`, or `exit N` / `killed` for a failed run.
    pub(crate) status: String,
    /// Every numeric value of its `summary.json` by key path ([`numeric_leaves`]).
    numbers: BTreeMap<String, String>,
    /// The run's error message, if it failed.
    pub(crate) error: String,
}

/// Runs `scene` (its text `source`) with the overrides `sets` as a `tephra run` child process
/// of the binary at `exe` (with `threads` worker threads if given), its outputs, the
/// overridden scene (`scene.yaml`) and its log (`run.log`) in `dir`.
pub(crate) fn run_child(
    exe: &Path,
    scene: &Path,
    threads: Option<usize>,
    source: &str,
    sets: &[Override],
    dir: &Path,
) -> Outcome {
    let failed = |error: String| Outcome {
        status: "not run".into(),
        numbers: BTreeMap::new(),
        error,
    };
    if let Err(e) = std::fs::create_dir_all(dir) {
        return failed(format!("cannot create {}: {e}", dir.display()));
    }
    // The overridden scene next to its outputs, for the record; the child reads the original
    // file, so that relative paths resolve against its folder.
    if let Ok(text) = apply(source, sets) {
        let header = format!(
            "# {} with {}\n# (relative paths resolve against {})\n",
            scene.display(),
            sets.iter()
                .map(|o| o.to_string())
                .collect::<Vec<_>>()
                .join(" "),
            scene
                .parent()
                .map_or(".".into(), |p| p.display().to_string())
        );
        if let Err(e) = std::fs::write(dir.join("scene.yaml"), header + &text) {
            return failed(format!("cannot write scene.yaml: {e}"));
        }
    }
    let summary = dir.join("summary.json");
    let _ = std::fs::remove_file(&summary);
    let log_path = dir.join("run.log");
    let log = match File::create(&log_path) {
        Ok(f) => f,
        Err(e) => return failed(format!("cannot create {}: {e}", log_path.display())),
    };
    let mut command = Command::new(exe);
    command
        .arg("run")
        .arg(scene)
        .arg("--out")
        .arg(dir)
        .arg("--quiet");
    if let Some(t) = threads {
        command.arg("--threads").arg(t.to_string());
    }
    for o in sets {
        command.arg("--set").arg(&o.argument);
    }
    let stderr = match log.try_clone() {
        Ok(f) => f,
        Err(e) => return failed(format!("cannot share {}: {e}", log_path.display())),
    };
    let status = command
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(stderr)
        .status();
    let status = match status {
        Ok(s) => s,
        Err(e) => return failed(format!("cannot start {}: {e}", exe.display())),
    };
    let mut numbers = BTreeMap::new();
    if let Ok(text) = std::fs::read_to_string(&summary) {
        if let Ok(json) = serde_json::from_str(&text) {
            numeric_leaves(&json, String::new(), &mut numbers);
        }
    }
    let error = if status.success() {
        String::new()
    } else {
        let log = std::fs::read_to_string(&log_path).unwrap_or_default();
        log.lines()
            .filter_map(|l| l.strip_prefix("error: "))
            .next_back()
            .unwrap_or("failed without a message")
            .to_string()
    };
    Outcome {
        status: match status.code() {
            Some(0) => "ok".into(),
            Some(c) => format!("exit {c}"),
            None => "killed".into(),
        },
        numbers,
        error,
    }
}

/// Runs the sweep; exit code 0 if every run succeeded, 1 if any failed, 2 for bad arguments.
pub fn sweep(args: &SweepArgs) -> ExitCode {
    let mut axes = Vec::new();
    for s in &args.sets {
        match s.split_once('=') {
            Some((path, list)) if !path.trim().is_empty() => axes.push(Axis {
                path: path.trim().to_string(),
                values: split_values(list),
            }),
            _ => {
                eprintln!("error: --set {s}: not of the form path=v1,v2,...");
                return ExitCode::from(2);
            }
        }
    }
    let (source, exe) = match child_inputs(&args.scene) {
        Ok(inputs) => inputs,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    // Every combination, the first axis varying slowest.
    let mut combos: Vec<Vec<&str>> = vec![Vec::new()];
    for axis in &axes {
        combos = combos
            .iter()
            .flat_map(|c| {
                axis.values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push(v.as_str());
                    c
                })
            })
            .collect();
    }
    let runs: Vec<(PathBuf, Vec<Override>)> = combos
        .iter()
        .map(|values| {
            let sets: Vec<Override> = axes
                .iter()
                .zip(values)
                .map(|(a, v)| Override {
                    argument: format!("{}={v}", a.path),
                    path: a.path.clone(),
                    value: v.to_string(),
                })
                .collect();
            let name = sets
                .iter()
                .map(|o| safe(&o.argument))
                .collect::<Vec<_>>()
                .join("__");
            let name = if name.is_empty() { "base".into() } else { name };
            (args.out.join(name), sets)
        })
        .collect();
    let outcomes: Vec<Mutex<Option<Outcome>>> = runs.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..args.jobs.max(1).min(runs.len()) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some((dir, sets)) = runs.get(i) else {
                    break;
                };
                let outcome = run_child(&exe, &args.scene, args.threads, &source, sets, dir);
                eprintln!("{}: {}", dir.display(), outcome.status);
                *outcomes[i].lock().expect("no panic while holding it") = Some(outcome);
            });
        }
    });
    let outcomes: Vec<Outcome> = outcomes
        .into_iter()
        .map(|m| m.into_inner().expect("no panic").expect("every run done"))
        .collect();
    let mut columns: Vec<&str> = Vec::new();
    for o in &outcomes {
        for key in o.numbers.keys() {
            if !columns.contains(&key.as_str()) {
                columns.push(key);
            }
        }
    }
    let mut csv: Vec<String> = axes.iter().map(|a| csv_field(&a.path)).collect();
    csv.push("directory".into());
    csv.push("status".into());
    csv.extend(columns.iter().map(|c| csv_field(c)));
    csv.push("error".into());
    let mut text = csv.join(",") + "\n";
    for ((dir, sets), o) in runs.iter().zip(&outcomes) {
        let mut row: Vec<String> = sets.iter().map(|s| csv_field(&s.value)).collect();
        let name = dir
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        row.push(csv_field(&name));
        row.push(o.status.clone());
        row.extend(
            columns
                .iter()
                .map(|c| o.numbers.get(*c).cloned().unwrap_or_default()),
        );
        row.push(csv_field(&o.error));
        text += &(row.join(",") + "\n");
    }
    let csv_path = args.out.join("sweep.csv");
    if let Err(e) = std::fs::create_dir_all(&args.out).and_then(|_| std::fs::write(&csv_path, text))
    {
        eprintln!("error: cannot write {}: {e}", csv_path.display());
        return ExitCode::from(1);
    }
    let failed = outcomes.iter().filter(|o| o.status != "ok").count();
    println!(
        "sweep: {} runs, {failed} failed; table {}",
        runs.len(),
        csv_path.display()
    );
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_split_at_top_level_commas_only() {
        assert_eq!(split_values("0.1,0.3"), ["0.1", "0.3"]);
        assert_eq!(
            split_values("[0, 0, -9.81], {a: 1, b: 2},'x,y'"),
            ["[0, 0, -9.81]", "{a: 1, b: 2}", "'x,y'"]
        );
        assert_eq!(safe("pairs[0].restitution=0.3"), "pairs_0_.restitution=0.3");
    }
}
