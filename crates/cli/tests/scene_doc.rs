//! Every ```yaml example of `docs/scene.md` passes `tephra check` without an error or a
//! warning (issue 25, item 4). The examples are written to `<tmp>/docs/` next to a link
//! `<tmp>/meshes` to the repository's meshes, so that their `../meshes/...` paths resolve
//! as they do from the repository's `docs/`. An unknown key gets the nearest valid one.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The body of every fenced block opened by ```yaml in `text`, with its 1-based line.
fn yaml_examples(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        match (&mut current, line.trim_end()) {
            (None, "```yaml") => current = Some((i + 1, String::new())),
            (Some(_), "```") => out.extend(current.take()),
            (Some((_, body)), line) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, _) => {}
        }
    }
    assert!(
        current.is_none(),
        "docs/scene.md: an unclosed ```yaml block"
    );
    out
}

/// A scratch folder of its own for the test `tag` (the tests run in parallel).
fn setup(tag: &str) -> (PathBuf, Vec<(usize, String)>) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(repo.join("docs/scene.md")).expect("docs/scene.md exists");
    let dir = std::env::temp_dir().join(format!("tephra-scene-doc-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("docs")).unwrap();
    std::os::unix::fs::symlink(
        repo.join("meshes").canonicalize().unwrap(),
        dir.join("meshes"),
    )
    .unwrap();
    (dir, yaml_examples(&doc))
}

#[test]
fn every_example_of_the_scene_doc_passes_check() {
    let (dir, examples) = setup("check");
    // One per section: time, gravity, contact, neighbor/threads, materials/pairs, walls,
    // lattice/list, pack, stream, output, and the plate's; counted so that none is lost to
    // a broken fence.
    assert!(examples.len() >= 13, "{} examples", examples.len());
    for (line, body) in &examples {
        let path = dir.join(format!("docs/example_line_{line}.yaml"));
        std::fs::write(&path, body).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_tephra"))
            .arg("check")
            .arg(&path)
            .output()
            .expect("tephra starts");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(
            o.status.success() && !stderr.contains("warning:"),
            "docs/scene.md:{line}: the example fails `tephra check`:\n{stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_misspelt_key_gets_the_nearest_valid_one() {
    let (dir, examples) = setup("typo");
    let (_, first) = &examples[0];
    let typo = first.replacen("youngs_modulus", "youngs_modulu", 1);
    let path = dir.join("docs/typo.yaml");
    std::fs::write(&path, typo).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_tephra"))
        .arg("check")
        .arg(&path)
        .output()
        .expect("tephra starts");
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("typo.yaml:3:11: materials.glass.youngs_modulu: unknown field")
            && stderr.contains("(did you mean `youngs_modulus`?)"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
