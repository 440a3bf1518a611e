//! The repository stands alone (issue 25, item 9): every `physics.md §N` that a source file,
//! test or document cites is a section of the repository's own `docs/physics.md`, and no
//! file points outside the repository (`../shared/`), where a fresh clone has nothing.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The repository's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every `.rs`, `.md`, `.yaml`, `.sh` and `.py` file under `dir`, skipping build output.
fn text_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') {
                text_files(&path, out);
            }
        } else if ["rs", "md", "yaml", "sh", "py"]
            .iter()
            .any(|ext| name.ends_with(&format!(".{ext}")))
        {
            out.push(path);
        }
    }
}

/// The section labels (`7b`, `11`) cited as `physics.md §…` in `text`, with their lines.
fn cited_sections(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        for (at, _) in line.match_indices("physics.md §") {
            let rest = &line[at + "physics.md §".len()..];
            let mut label: String = rest.chars().take_while(char::is_ascii_digit).collect();
            if !label.is_empty() && rest[label.len()..].starts_with('b') {
                label.push('b');
            }
            if !label.is_empty() {
                out.push((i + 1, label));
            }
        }
    }
    out
}

#[test]
fn every_cited_physics_section_exists_and_nothing_points_outside_the_repository() {
    let root = root();
    let physics = std::fs::read_to_string(root.join("docs/physics.md")).unwrap();
    let sections: BTreeSet<String> = physics
        .lines()
        .filter_map(|l| l.strip_prefix("## "))
        .filter_map(|l| l.split_once(". ").map(|(n, _)| n.to_string()))
        .collect();
    assert!(
        sections.contains("6b") && sections.contains("12"),
        "docs/physics.md sections read: {sections:?}"
    );
    let mut files = Vec::new();
    for dir in ["crates", "docs", "examples", "scripts", "tests", "bench"] {
        text_files(&root.join(dir), &mut files);
    }
    files.push(root.join("README.md"));
    let this_file = Path::new(file!()).file_name().unwrap();
    let mut problems = Vec::new();
    let mut citations = 0;
    for file in &files {
        if file.file_name() == Some(this_file) {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(file) else {
            continue;
        };
        let shown = file.strip_prefix(&root).unwrap_or(file).display();
        for (line, label) in cited_sections(&text) {
            citations += 1;
            if !sections.contains(&label) {
                problems.push(format!(
                    "{shown}:{line}: physics.md §{label} does not exist"
                ));
            }
        }
        for (i, l) in text.lines().enumerate() {
            if l.contains("../shared/") {
                problems.push(format!("{shown}:{}: points outside the repository", i + 1));
            }
        }
    }
    assert!(citations > 100, "only {citations} citations found");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
