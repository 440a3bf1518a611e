//! Property tests of the input readers (issue 25, item 7): arbitrary bytes and mangled valid
//! documents fed to the scene (YAML), STL, Gmsh `.msh` and particle-CSV readers never panic,
//! and every failure is an error that names the file it concerns. Bounded to a few hundred
//! cases per reader (about a second each with the test profile); a case that ever fails
//! goes into `tests/corpus/` as a regression file.
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use tephra_scene::prelude::*;

/// A valid particle scene (the first example of docs/scene.md) to mangle.
const SCENE: &str = "\
time: {step: auto, duration: 0.05}
materials:
  glass: {youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}
pairs:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.5}
walls:
  - {name: floor, plane: {point: [0, 0, 0], normal: [0, 0, 1]}, material: glass}
particles:
  - lattice: {material: glass, radius: 0.002, origin: [0.003, 0.003, 0.003], spacing: 0.0045,
              counts: [4, 4, 4]}
output: {every: 0.01}
";

/// A valid ASCII STL square (two triangles) to mangle.
const STL: &str = "solid sq\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid sq\n";

/// A valid particle bed to mangle.
const CSV: &str = "x,y,z,radius,vx,vy,vz\n0,0,0.01,0.002,0,0,-1\n0.01,0,0.01,0.002,0,0,0\n";

fn msh() -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fem/tests/data/box_tet4_v2.2_ascii.msh"),
    )
    .expect("the Gmsh test mesh")
}

/// A scratch file of its own for one case (the tests run in parallel threads).
fn scratch(name: &str, bytes: &[u8]) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let case = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("tephra-fuzz-{}-{case}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Removes the folder of a [`scratch`] file.
fn done(path: &Path) {
    let _ = std::fs::remove_dir_all(path.parent().unwrap());
}

/// One edit of a document: cut at a point, delete a range, insert bytes, or overwrite a byte.
#[derive(Debug, Clone)]
enum Edit {
    Cut(usize),
    Delete(usize, usize),
    Insert(usize, Vec<u8>),
    Overwrite(usize, u8),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        any::<usize>().prop_map(Edit::Cut),
        (any::<usize>(), 1usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(a, b)| Edit::Insert(a, b)),
        (
            any::<usize>(),
            prop::sample::select(b" \t\n-:{}[],.#e0-9nax\"'".to_vec())
        )
            .prop_map(|(a, b)| Edit::Overwrite(a, b)),
    ];
    prop::collection::vec(edit, 1..4)
}

fn mangle(doc: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut d = doc.to_vec();
    for e in edits {
        let at = |a: usize, d: &Vec<u8>| if d.is_empty() { 0 } else { a % d.len() };
        match e {
            Edit::Cut(a) => d.truncate(at(*a, &d)),
            Edit::Delete(a, n) => {
                let s = at(*a, &d);
                d.drain(s..(s + n).min(d.len()));
            }
            Edit::Insert(a, b) => {
                let s = at(*a, &d);
                d.splice(s..s, b.iter().copied());
            }
            Edit::Overwrite(a, b) => {
                if !d.is_empty() {
                    let s = at(*a, &d);
                    d[s] = *b;
                }
            }
        }
    }
    d
}

/// The scene reader: an error always names the scene file.
fn check_scene(bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    if let Err(e) = SceneFile::parse(&text, Path::new("fuzz.yaml")) {
        assert_eq!(e.file, Path::new("fuzz.yaml"));
        assert!(!e.reason.is_empty());
    }
}

fn check_stl(bytes: &[u8]) {
    let path = scratch("fuzz.stl", bytes);
    let result = tephra_io::stl::read_stl(&path);
    done(&path);
    if let Err(e) = result {
        assert!(e.to_string().contains("fuzz.stl"), "{e}");
    }
}

fn check_msh(bytes: &[u8]) {
    // The reader takes a stream: it names no file, the scene adds it (msh_*.yaml in
    // tests/corpus); an error must still say something.
    if let Err(e) = tephra_fem::prelude::read_msh(bytes) {
        assert!(!e.to_string().is_empty());
    }
}

fn check_csv(bytes: &[u8]) {
    let path = scratch("fuzz.csv", bytes);
    let result = tephra_io::csv::read_particle_csv(&path);
    done(&path);
    if let Err(e) = result {
        assert!(e.to_string().contains("fuzz.csv"), "{e}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        check_scene(&bytes);
        check_stl(&bytes);
        check_msh(&bytes);
        check_csv(&bytes);
    }

    #[test]
    fn a_mangled_scene_never_panics(e in edits()) {
        check_scene(&mangle(SCENE.as_bytes(), &e));
    }

    #[test]
    fn a_mangled_stl_never_panics(e in edits()) {
        check_stl(&mangle(STL.as_bytes(), &e));
    }

    #[test]
    fn a_mangled_msh_never_panics(e in edits()) {
        check_msh(&mangle(&msh(), &e));
    }

    #[test]
    fn a_mangled_particle_csv_never_panics(e in edits()) {
        check_csv(&mangle(CSV.as_bytes(), &e));
    }
}

/// A case the proptest run found (CI, 2026-12-24): a non-ASCII character before the located
/// error made the error's byte offset fall inside it (the parser counts columns in
/// characters), and the location code panicked. Each variant must give a located error.
#[test]
fn a_multibyte_character_before_the_error_is_located() {
    for mangled in [
        SCENE.replacen("[glass, glass]", "[glass, gla\u{fffd}]ss]", 1),
        SCENE.replacen("[glass, glass]", "[glass, glass\u{fffd}]]", 1),
    ] {
        check_scene(mangled.as_bytes());
    }
}
