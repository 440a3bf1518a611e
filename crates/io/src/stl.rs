//! STL triangle meshes: reading (ASCII or binary) and writing ASCII.
//!
//! STL stores `f32` coordinates, so values pass through single precision.
//!
//! ```
//! use tephra_io::stl::{read_stl, write_stl_ascii, TriangleMesh};
//! let path = std::env::temp_dir().join(format!("tephra-io-doc-stl-{}.stl", std::process::id()));
//! let mesh = TriangleMesh {
//!     vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
//!     triangles: vec![[0, 1, 2]],
//! };
//! write_stl_ascii(&path, &mesh)?;
//! assert_eq!(read_stl(&path)?, mesh);
//! # std::fs::remove_file(&path).unwrap();
//! # Ok::<(), tephra_io::IoError>(())
//! ```

use std::collections::HashMap;
use std::path::Path;

use crate::atomic::write_atomic;
use crate::num::push_f64;
use crate::{IoError, Result};

/// An indexed triangle mesh; triangle winding (counter-clockwise seen from outside) gives
/// the orientation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions \[m\].
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as 0-based indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// Reads an ASCII or binary STL file, merging bitwise-coincident vertices (in order of first
/// appearance).
///
/// A file is binary if its size is exactly 84 + 50 n bytes for the n triangles its header
/// counts, else ASCII if it starts with `solid`. Fails, saying which, on an empty file, a
/// binary header that claims more (or fewer) triangles than the file holds, a file that is
/// neither form, an ASCII line that is not the STL grammar (naming the line), a non-finite
/// coordinate, a file with no triangles, and a degenerate triangle (repeated vertex, or
/// area below 1e-12 times its longest edge squared), naming its 0-based index. Stored facet
/// normals are ignored.
pub fn read_stl(path: &Path) -> Result<TriangleMesh> {
    let bytes = std::fs::read(path).map_err(|e| IoError::os(path, e))?;
    let facets = stl_facets(&bytes).map_err(|reason| IoError::format(path, reason))?;
    if facets.is_empty() {
        return Err(IoError::format(path, "the STL file has no triangles"));
    }
    let index =
        |i: usize| u32::try_from(i).map_err(|_| IoError::format(path, "more than 2^32 vertices"));
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut by_bits: HashMap<[u32; 3], usize> = HashMap::new();
    let mut triangles = Vec::with_capacity(facets.len());
    for (t, facet) in facets.iter().enumerate() {
        let mut corners = [0; 3];
        for (corner, v) in corners.iter_mut().zip(facet) {
            let i = *by_bits.entry(v.map(f32::to_bits)).or_insert(vertices.len());
            if i == vertices.len() {
                vertices.push(v.map(f64::from));
            }
            *corner = i;
        }
        let [a, b, c] = corners;
        if is_degenerate(vertices[a], vertices[b], vertices[c]) {
            return Err(IoError::DegenerateTriangle {
                path: path.to_path_buf(),
                triangle: t,
            });
        }
        triangles.push([index(a)?, index(b)?, index(c)?]);
    }
    Ok(TriangleMesh {
        vertices,
        triangles,
    })
}

/// The corners of each facet of an STL file's bytes, or what is wrong with them.
fn stl_facets(bytes: &[u8]) -> std::result::Result<Vec<[[f32; 3]; 3]>, String> {
    if bytes.is_empty() {
        return Err("the file is empty (0 bytes), not an STL mesh".into());
    }
    let claimed = (bytes.len() >= 84)
        .then(|| u32::from_le_bytes(bytes[80..84].try_into().expect("4 bytes")) as u64);
    let binary_size = claimed.map(|n| 84 + 50 * n);
    if binary_size == Some(bytes.len() as u64) {
        return binary_facets(&bytes[84..]);
    }
    let text_start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(0);
    if bytes[text_start..].starts_with(b"solid") {
        return match std::str::from_utf8(bytes) {
            Ok(text) => ascii_facets(text),
            Err(e) => Err(format!(
                "starts like an ASCII STL (`solid`) but byte {} is not text, and as a binary STL \
                 its size {} bytes does not match {}",
                e.valid_up_to(),
                bytes.len(),
                claimed.map_or("the 84-byte header it lacks".into(), |n| format!(
                    "the {n} triangles its header claims"
                ))
            )),
        };
    }
    match (claimed, binary_size) {
        (Some(n), Some(size)) if size > bytes.len() as u64 => Err(format!(
            "a binary STL whose header claims {n} triangles ({size} bytes) but the file holds \
             {} bytes: {} whole triangles (cut short, or not an STL file)",
            bytes.len(),
            (bytes.len() - 84) / 50
        )),
        (Some(n), Some(size)) => Err(format!(
            "a binary STL whose header claims {n} triangles ({size} bytes) but the file holds \
             {} bytes, {} more (not an STL file?)",
            bytes.len(),
            bytes.len() as u64 - size
        )),
        _ => Err(format!(
            "{} bytes: too short for a binary STL (an 80-byte header and a 4-byte triangle \
             count) and not an ASCII STL (no `solid` at the start)",
            bytes.len()
        )),
    }
}

/// The facets of a binary STL's body: 50 bytes each (normal, three corners, attribute).
fn binary_facets(body: &[u8]) -> std::result::Result<Vec<[[f32; 3]; 3]>, String> {
    body.chunks_exact(50)
        .enumerate()
        .map(|(t, chunk)| {
            let f = |k: usize| f32::from_le_bytes(chunk[k..k + 4].try_into().expect("4 bytes"));
            let corners = [0, 1, 2].map(|c| [0, 1, 2].map(|x| f(12 + 12 * c + 4 * x)));
            match corners.iter().flatten().find(|x| !x.is_finite()) {
                Some(x) => Err(format!("triangle {t}: coordinate {x} is not finite")),
                None => Ok(corners),
            }
        })
        .collect()
}

/// The facets of an ASCII STL (`solid`, then `facet normal`, `outer loop`, three `vertex x y
/// z`, `endloop`, `endfacet` per facet, then `endsolid`); an error names the line.
fn ascii_facets(text: &str) -> std::result::Result<Vec<[[f32; 3]; 3]>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split_whitespace().collect::<Vec<_>>()))
        .filter(|(_, words)| !words.is_empty());
    let last = text.lines().count();
    let mut next = |what: &str| -> std::result::Result<(usize, Vec<&str>), String> {
        lines.next().ok_or_else(|| {
            format!("line {last}: the file ends where `{what}` is expected (cut short?)")
        })
    };
    let expect = |(line, words): (usize, Vec<&str>), what: &str| {
        if words.join(" ") == what {
            Ok(())
        } else {
            Err(format!(
                "line {line}: expected `{what}`, found `{}`",
                words.join(" ")
            ))
        }
    };
    next("solid")?;
    let mut facets = Vec::new();
    loop {
        let (line, words) = next("facet normal")?;
        match words[0] {
            "endsolid" => return Ok(facets),
            "facet" if words.get(1) == Some(&"normal") => {}
            _ => {
                return Err(format!(
                    "line {line}: expected `facet normal nx ny nz` or `endsolid`, found `{}`",
                    words.join(" ")
                ))
            }
        }
        expect(next("outer loop")?, "outer loop")?;
        let mut corners = [[0.0f32; 3]; 3];
        for corner in &mut corners {
            let (line, words) = next("vertex x y z")?;
            if words.len() != 4 || words[0] != "vertex" {
                return Err(format!(
                    "line {line}: expected `vertex x y z`, found `{}`",
                    words.join(" ")
                ));
            }
            for (x, word) in corner.iter_mut().zip(&words[1..]) {
                *x = word
                    .parse::<f32>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        format!("line {line}: vertex coordinate `{word}` is not a finite number")
                    })?;
            }
        }
        expect(next("endloop")?, "endloop")?;
        expect(next("endfacet")?, "endfacet")?;
        facets.push(corners);
    }
}

/// Whether triangle `abc` has zero area relative to its size.
fn is_degenerate(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let sub = |p: [f64; 3], q: [f64; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let norm2 = |v: [f64; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let (u, v, w) = (sub(b, a), sub(c, a), sub(c, b));
    let cross = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let longest2 = norm2(u).max(norm2(v)).max(norm2(w));
    // |u × v| = 2·area; compare squared to avoid the square root.
    norm2(cross) <= (1e-12 * longest2) * (1e-12 * longest2) || longest2 == 0.0
}

/// Writes `mesh` as an ASCII STL file (solid `tephra`), atomically, with facet normals from
/// the winding; every index must be `< mesh.vertices.len()`.
pub fn write_stl_ascii(path: &Path, mesh: &TriangleMesh) -> Result<()> {
    let n = mesh.vertices.len();
    let mut s = String::from("solid tephra\n");
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let Some(&bad) = tri.iter().find(|&&i| i as usize >= n) else {
            let [a, b, c] = tri.map(|i| mesh.vertices[i as usize]);
            push_facet(&mut s, a, b, c);
            continue;
        };
        return Err(IoError::invalid(
            path,
            format!("triangle {t} refers to vertex {bad}, but there are {n} vertices"),
        ));
    }
    s.push_str("endsolid tephra\n");
    write_atomic(path, s.as_bytes())
}

/// Appends one ASCII STL facet with its unit normal (zero for a degenerate triangle).
fn push_facet(s: &mut String, a: [f64; 3], b: [f64; 3], c: [f64; 3]) {
    let (u, v) = (
        [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
        [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
    );
    let cross = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let len = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
    let normal = if len > 0.0 {
        cross.map(|x| x / len)
    } else {
        [0.0; 3]
    };
    let push_xyz = |s: &mut String, p: [f64; 3]| {
        for x in p {
            s.push(' ');
            push_f64(s, x);
        }
        s.push('\n');
    };
    s.push_str("  facet normal");
    push_xyz(s, normal);
    s.push_str("    outer loop\n");
    for p in [a, b, c] {
        s.push_str("      vertex");
        push_xyz(s, p);
    }
    s.push_str("    endloop\n  endfacet\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::TempDir;

    /// A unit cube's surface, 8 vertices and 12 outward triangles.
    fn cube() -> TriangleMesh {
        let vertices = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        let triangles = vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        TriangleMesh {
            vertices,
            triangles,
        }
    }

    /// The triangles as coordinate triples: the geometry, independent of vertex numbering.
    fn facets(mesh: &TriangleMesh) -> Vec<[[f64; 3]; 3]> {
        mesh.triangles
            .iter()
            .map(|t| t.map(|i| mesh.vertices[i as usize]))
            .collect()
    }

    /// Reading gives back the same facets, with the 8 corners merged.
    fn assert_same_cube(read: &TriangleMesh, mesh: &TriangleMesh) {
        assert_eq!(read.vertices.len(), 8);
        assert_eq!(facets(read), facets(mesh));
    }

    #[test]
    fn ascii_round_trip_merges_vertices() {
        let dir = TempDir::new("stl-ascii");
        let path = dir.path().join("cube.stl");
        let mesh = cube();
        write_stl_ascii(&path, &mesh).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with("solid tephra\n  facet normal 0 0 -1\n"),
            "{text}"
        );
        assert_same_cube(&read_stl(&path).unwrap(), &mesh);
    }

    #[test]
    fn binary_round_trip() {
        let dir = TempDir::new("stl-binary");
        let path = dir.path().join("cube.stl");
        let mesh = cube();
        let facets: Vec<stl_io::Triangle> = mesh
            .triangles
            .iter()
            .map(|t| stl_io::Triangle {
                normal: stl_io::Vector::new([0.0; 3]),
                vertices: t
                    .map(|i| stl_io::Vector::new(mesh.vertices[i as usize].map(|x| x as f32))),
            })
            .collect();
        let mut bytes = Vec::new();
        stl_io::write_stl(&mut bytes, facets.iter()).unwrap();
        std::fs::write(&path, bytes).unwrap();
        assert_same_cube(&read_stl(&path).unwrap(), &mesh);
    }

    #[test]
    fn degenerate_triangle_is_named() {
        let dir = TempDir::new("stl-degenerate");
        let path = dir.path().join("bad.stl");
        let mut mesh = cube();
        mesh.vertices.push([2.0, 0.0, 0.0]);
        mesh.triangles.push([0, 1, 8]); // collinear: (0,0,0), (1,0,0), (2,0,0)
        write_stl_ascii(&path, &mesh).unwrap();
        let err = read_stl(&path).unwrap_err();
        assert!(
            matches!(err, IoError::DegenerateTriangle { triangle: 12, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("bad.stl: triangle 12"), "{err}");
    }

    #[test]
    fn empty_random_and_short_binary_files_say_which() {
        let dir = TempDir::new("stl-which");
        let read = |name: &str, bytes: &[u8]| {
            let path = dir.path().join(name);
            std::fs::write(&path, bytes).unwrap();
            read_stl(&path).unwrap_err().to_string()
        };
        let empty = read("empty.stl", b"");
        assert!(
            empty.ends_with("the file is empty (0 bytes), not an STL mesh"),
            "{empty}"
        );
        // 200 bytes whose count field (bytes 80..84) reads 0x53525150 triangles.
        let random: Vec<u8> = (0..200u32).map(|i| (i % 256) as u8).collect();
        let random = read("random.stl", &random);
        assert!(
            random.contains("header claims 1397903696 triangles"),
            "{random}"
        );
        // A header counting 12 triangles over a body of 2: 84 + 100 bytes, not 684.
        let mut short = vec![b' '; 80];
        short.extend(12u32.to_le_bytes());
        short.extend([0u8; 100]);
        let short = read("short.stl", &short);
        assert!(
            short.contains(
                "claims 12 triangles (684 bytes) but the file holds 184 bytes: 2 whole triangles"
            ),
            "{short}"
        );
    }

    #[test]
    fn invalid_files_and_meshes_are_errors() {
        let dir = TempDir::new("stl-invalid");
        let path = dir.path().join("junk.stl");
        std::fs::write(&path, "solid x\n facet oops\n").unwrap();
        assert!(read_stl(&path)
            .unwrap_err()
            .to_string()
            .contains("junk.stl"));
        let mut mesh = cube();
        mesh.triangles.push([0, 1, 99]);
        let err = write_stl_ascii(&path, &mesh).unwrap_err();
        assert!(
            err.to_string().contains("triangle 12 refers to vertex 99"),
            "{err}"
        );
    }
}
