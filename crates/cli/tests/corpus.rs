//! The corpus of broken input (issue 25, item 7): every `tests/corpus/NAME.yaml` (a broken
//! scene, or a scene naming a broken mesh or particle CSV beside it) makes `tephra check`
//! exit with code 2 and print each line of `NAME.expect` (substrings of its message: what
//! is wrong and where). Every other file of the corpus is named by one of its scenes.
#![cfg(unix)]

use std::path::Path;
use std::process::Command;

#[test]
fn every_broken_input_gives_its_message_and_exit_code_2() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/corpus");
    let mut names: Vec<String> = std::fs::read_dir(&corpus)
        .expect("tests/corpus exists")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let scenes: Vec<&String> = names.iter().filter(|n| n.ends_with(".yaml")).collect();
    assert!(scenes.len() >= 40, "{} corpus scenes", scenes.len());
    let mut texts = String::new();
    let mut failures = Vec::new();
    for scene in &scenes {
        let path = corpus.join(scene);
        texts.push_str(&String::from_utf8_lossy(&std::fs::read(&path).unwrap()));
        let expect_path = path.with_extension("expect");
        let expect = std::fs::read_to_string(&expect_path)
            .unwrap_or_else(|_| panic!("{} has no .expect", path.display()));
        let o = Command::new(env!("CARGO_BIN_EXE_tephra"))
            .arg("check")
            .arg(&path)
            .output()
            .expect("tephra starts");
        let stderr = String::from_utf8_lossy(&o.stderr);
        let missing: Vec<&str> = expect
            .lines()
            .filter(|l| !l.trim().is_empty() && !stderr.contains(l.trim()))
            .collect();
        if o.status.code() != Some(2) || !missing.is_empty() {
            failures.push(format!(
                "{scene}: exit {:?}, missing {missing:?}, stderr:\n{stderr}",
                o.status.code()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    for data in names
        .iter()
        .filter(|n| !n.ends_with(".yaml") && !n.ends_with(".expect"))
    {
        assert!(
            texts.contains(data.as_str()),
            "tests/corpus/{data} is named by no scene"
        );
    }
}
