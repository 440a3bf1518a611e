//! `tephra check` speaks the user's words (issue 25, item 9): on every example, its output
//! holds no Rust debug formatting (`{`, `}`, `[[`, `Some(`, `None`, CamelCase names such as
//! `ParticlesPerSecond`, unit variants such as `Static`), and a stream shows the particles
//! it will insert rather than `particles: 0`.
use std::path::Path;
use std::process::Command;

/// Words that are Rust enum variants printed by `{:?}`, not the user's.
const VARIANTS: [&str; 10] = [
    "Static",
    "Rotation",
    "Translation",
    "Lagged",
    "Predicted",
    "History",
    "Sjkr",
    "Rectangle",
    "Explicit",
    "Newmark",
];

/// The debug names in `text`: `{`, `}`, `[[`, `Some(`, `None`, a CamelCase ASCII word (an
/// upper-case letter after a lower-case one, four letters or more), an enum variant.
fn debug_names(text: &str) -> Vec<String> {
    let mut found: Vec<String> = ["{", "}", "[[", "Some(", "None"]
        .iter()
        .filter(|p| text.contains(*p))
        .map(|p| p.to_string())
        .collect();
    for word in text.split(|c: char| !c.is_ascii_alphabetic()) {
        let camel = word.len() >= 4
            && word.starts_with(|c: char| c.is_ascii_uppercase())
            && word
                .as_bytes()
                .windows(2)
                .any(|w| w[0].is_ascii_lowercase() && w[1].is_ascii_uppercase());
        if camel || VARIANTS.contains(&word) {
            found.push(word.to_string());
        }
    }
    found
}

#[test]
fn check_prints_no_debug_names_on_any_example() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut paths: Vec<_> = std::fs::read_dir(&examples)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 10, "{} examples", paths.len());
    for path in paths {
        let o = Command::new(env!("CARGO_BIN_EXE_tephra"))
            .args(["check", "--probe", "0.05"])
            .arg(&path)
            .output()
            .unwrap();
        let text =
            String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{}: {text}", path.display());
        let found = debug_names(&text);
        assert!(found.is_empty(), "{}: {found:?} in\n{text}", path.display());
    }
}

#[test]
fn a_stream_shows_the_particles_it_will_insert() {
    // sand_impact: 300 kg/s of r = 20 mm sand spheres (2700 kg/m³: 90.48 g each) from 0 to
    // 0.6032 s: 180.96 kg, 2000 spheres
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sand_impact.yaml");
    let o = Command::new(env!("CARGO_BIN_EXE_tephra"))
        .args(["check", "--probe", "0"])
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("particles: 0 at the start, 2000 expected at the end"),
        "{text}"
    );
    assert!(
        text.contains("particles[0].stream: 2000 particles, 300 kg/s"),
        "{text}"
    );
}

#[test]
fn debug_names_are_found() {
    assert_eq!(
        debug_names("ParticlesPerSecond(8000.0)"),
        ["ParticlesPerSecond"]
    );
    assert_eq!(debug_names("Rotation { point: [[0.0]] }").len(), 4);
    assert_eq!(debug_names("motion Static"), ["Static"]);
    assert!(debug_names("LIGGGHTS, Hertz impact, 846.7 kB, T_R, ω_tΔt").is_empty());
}
