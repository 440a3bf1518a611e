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

use std::fs::File;
use std::io::BufReader;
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
/// Fails on a file with no triangles, and on a degenerate triangle (repeated vertex, or area
/// below 1e-12 times its longest edge squared), naming its 0-based index. Stored facet
/// normals are ignored.
pub fn read_stl(path: &Path) -> Result<TriangleMesh> {
    let file = File::open(path).map_err(|e| IoError::os(path, e))?;
    let indexed = stl_io::read_stl(&mut BufReader::new(file))
        .map_err(|e| IoError::format(path, format!("not a valid STL file: {e}")))?;
    if indexed.faces.is_empty() {
        return Err(IoError::format(path, "the STL file has no triangles"));
    }
    let vertices: Vec<[f64; 3]> = indexed
        .vertices
        .iter()
        .map(|v| v.0.map(f64::from))
        .collect();
    let index =
        |i: usize| u32::try_from(i).map_err(|_| IoError::format(path, "more than 2^32 vertices"));
    let mut triangles = Vec::with_capacity(indexed.faces.len());
    for (t, face) in indexed.faces.iter().enumerate() {
        let [a, b, c] = face.vertices;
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
