//! `docs/outputs.md` cannot fall behind the outputs (issue 25, item 8): short runs of the
//! examples (a plane-walled box, a stream onto a mesh wall, a sphere on a coupled plate, the
//! three plate analyses, a sweep) write files, CSV columns, VTK arrays and `summary.json` keys,
//! and each must be named in the doc: every file in its table of files, every column or array
//! in the table of the section whose heading names the file, every summary key (nested ones as
//! `walls[].name`) in the `summary.json` sections. A name in the doc may hold placeholders
//! (`<wall>_fx`), each standing for one or more characters. The plates are coarsened to a
//! 2 × 2 × 1 TET4 box so that each run takes well under a second in debug.
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A section of the doc: the names its heading gives in backticks and the names in the first
/// cell of its table rows.
struct Section {
    title: String,
    heading: Vec<String>,
    names: Vec<String>,
}

/// The text between backticks in `s`.
fn backticked(s: &str) -> Vec<String> {
    s.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The doc's sections (split at `#` headings).
fn sections() -> Vec<Section> {
    let text = std::fs::read_to_string(repo().join("docs/outputs.md")).expect("docs/outputs.md");
    let mut out: Vec<Section> = Vec::new();
    for line in text.lines() {
        if line.starts_with('#') {
            out.push(Section {
                title: line.trim_start_matches('#').trim().to_string(),
                heading: backticked(line),
                names: Vec::new(),
            });
        } else if let (Some(s), Some(row)) = (out.last_mut(), line.strip_prefix('|')) {
            let first = row.split('|').next().unwrap_or("");
            s.names.extend(backticked(first));
        }
    }
    out
}

/// Whether `name` matches `pattern`, whose `<...>` placeholders each match one or more
/// characters.
fn matches(pattern: &str, name: &str) -> bool {
    match pattern.find('<') {
        None => pattern == name,
        Some(open) => {
            let Some(close) = pattern[open..].find('>').map(|c| open + c) else {
                return pattern == name;
            };
            let (literal, rest) = (&pattern[..open], &pattern[close + 1..]);
            let Some(tail) = name.strip_prefix(literal) else {
                return false;
            };
            (1..=tail.len())
                .filter(|&k| tail.is_char_boundary(k))
                .any(|k| matches(rest, &tail[k..]))
        }
    }
}

/// The names of the sections whose heading names a pattern matching `file`.
fn documented(sections: &[Section], file: &str) -> Vec<String> {
    sections
        .iter()
        .filter(|s| s.heading.iter().any(|h| matches(h, file)))
        .flat_map(|s| s.names.clone())
        .collect()
}

/// Every key path of a JSON value: `a`, `a.b`, `list[].c`.
fn key_paths(value: &serde_json::Value, prefix: &str, out: &mut BTreeSet<String>) {
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.insert(path.clone());
                key_paths(v, &path, out);
            }
        }
        serde_json::Value::Array(items) => {
            for v in items {
                key_paths(v, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

/// The `Name`s of the data arrays of a VTK XML file's point and cell data.
fn vtk_arrays(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for tag in ["PointData", "CellData"] {
        let mut rest = text;
        while let Some(start) = rest.find(&format!("<{tag}")) {
            let open_end = rest[start..].find('>').map_or(rest.len(), |e| start + e);
            if rest[..open_end].ends_with('/') {
                // an empty element, `<CellData/>`
                rest = &rest[open_end..];
                continue;
            }
            let end = rest[start..]
                .find(&format!("</{tag}>"))
                .map_or(rest.len(), |e| start + e);
            for piece in rest[start..end].split("<DataArray").skip(1) {
                if let Some(name) = piece.split("Name=\"").nth(1) {
                    out.extend(name.split('"').next().map(str::to_string));
                }
            }
            rest = &rest[end..];
        }
    }
    out
}

/// Asserts that every file under `dir` (and its run folders), every CSV column, VTK array and
/// summary key is in the doc; `swept` is the number of leading swept-value columns of
/// `sweep.csv`, whose names are the user's paths.
fn assert_documented(dir: &Path, swept: usize) {
    let sections = sections();
    let files: Vec<String> = sections
        .iter()
        .filter(|s| s.title == "Files")
        .flat_map(|s| s.names.clone())
        .collect();
    assert!(!files.is_empty(), "docs/outputs.md has no `## Files` table");
    let mut missing = Vec::new();
    let mut paths: Vec<PathBuf> = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            paths.extend(std::fs::read_dir(&path).unwrap().map(|e| e.unwrap().path()));
        } else {
            paths.push(path);
        }
    }
    let mut checked = 0;
    for path in paths {
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        if !files.iter().any(|p| matches(p, &file)) {
            missing.push(format!("file {file}"));
            continue;
        }
        let names = documented(&sections, &file);
        let mut check = |what: &str, name: &str| {
            checked += 1;
            if !names.iter().any(|p| matches(p, name)) {
                missing.push(format!("{what} `{name}` of {file}"));
            }
        };
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        match ext.as_deref() {
            Some("csv") => {
                let text = std::fs::read_to_string(&path).unwrap();
                let header = text.lines().next().unwrap_or("");
                let skip = if file == "sweep.csv" { swept } else { 0 };
                for column in header.split(',').skip(skip) {
                    check("column", column);
                }
            }
            Some("vtp" | "vtu") => {
                for array in vtk_arrays(&std::fs::read_to_string(&path).unwrap()) {
                    check("array", &array);
                }
            }
            Some("json") => {
                let text = std::fs::read_to_string(&path).unwrap();
                let json: serde_json::Value = serde_json::from_str(&text).unwrap();
                let mut keys = BTreeSet::new();
                key_paths(&json, "", &mut keys);
                for key in keys {
                    check("key", &key);
                }
            }
            _ => {}
        }
    }
    assert!(
        missing.is_empty(),
        "not in docs/outputs.md:\n{}",
        missing.join("\n")
    );
    assert!(checked > 0, "no column, array or key checked in {dir:?}");
}

/// Runs `tephra ARGS` (in the repository, so that example paths resolve) and asserts success.
fn tephra(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_tephra"))
        .current_dir(repo())
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "tephra {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A fresh scratch directory for the test `tag`.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tephra-outputs-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `example` into a scratch folder with `sets` and checks its outputs against the doc.
fn run_example(example: &str, sets: &[&str]) {
    let out = scratch(example);
    let scene = format!("examples/{example}.yaml");
    let mut args = vec!["run", &scene, "--quiet", "--out", out.to_str().unwrap()];
    for s in sets {
        args.extend(["--set", s]);
    }
    tephra(&args);
    assert_documented(&out, 0);
    std::fs::remove_dir_all(&out).unwrap();
}

/// A plate coarse enough for a debug test.
const COARSE: [&str; 2] = [
    "plate.mesh.box.divisions=[2,2,1]",
    "plate.mesh.box.element=tet4",
];

#[test]
fn a_box_of_plane_walls_writes_only_documented_outputs() {
    run_example(
        "settle_box",
        &["time.duration=2.0e-4", "output.every=1.0e-4"],
    );
}

#[test]
fn a_stream_onto_a_mesh_wall_writes_only_documented_outputs() {
    run_example(
        "sand_impact",
        &["time.duration=1.0e-4", "output.every=5.0e-5"],
    );
}

#[test]
fn a_coupled_plate_writes_only_documented_outputs() {
    let mut sets = vec!["time.duration=2.0e-5", "output.every=1.0e-5"];
    sets.extend(COARSE);
    run_example("sphere_on_plate", &sets);
}

#[test]
fn the_plate_analyses_write_only_documented_outputs() {
    run_example("plate_static", &COARSE);
    run_example("plate_modal", &COARSE);
    let mut sets = vec!["plate.analysis.newmark.duration=1.0e-4"];
    sets.extend(COARSE);
    run_example("plate_step_load", &sets);
}

#[test]
fn a_sweep_writes_only_documented_outputs() {
    let out = scratch("sweep");
    tephra(&[
        "sweep",
        "examples/chung_ooi_test1.yaml",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "pairs[0].restitution=0.5,0.9",
        "--set",
        "time.duration=2.0e-5",
    ]);
    assert_documented(&out, 2);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn placeholders_stand_for_one_or_more_characters() {
    assert!(matches("<wall>_fx", "floor_fx"));
    assert!(matches("<wall>_fx", "a_b_fx"));
    assert!(!matches("<wall>_fx", "_fx"));
    assert!(!matches("<wall>_fx", "floor_fy"));
    assert!(matches("particles_<frame>.vtp", "particles_000001.vtp"));
    assert!(!matches("time", "times"));
}
