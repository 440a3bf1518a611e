//! Structured box mesher: each hexahedral cell is split conformingly into the six Kuhn
//! tetrahedra around its main diagonal.

use super::TetMesh;
use crate::element::{ElementKind, EDGES};
use crate::error::{FemError, Result};

/// Meshes the box `[0, size[0]] × [0, size[1]] × [0, size[2]]` \[m\] with `divisions` hex cells
/// per direction, 6 tetrahedra each (TET10 mid-edge nodes shared), and adds the node sets
/// `x_min` … `z_max` (tolerance 1e-9 × smallest cell size).
pub fn box_mesh(kind: ElementKind, size: [f64; 3], divisions: [usize; 3]) -> Result<TetMesh> {
    if divisions.contains(&0) || size.iter().any(|&s| s.is_nan() || s <= 0.0) {
        return Err(FemError::InvalidInput(
            "box mesh needs positive size and divisions".into(),
        ));
    }
    let m = if kind == ElementKind::Tet10 { 2 } else { 1 };
    let g = divisions.map(|n| m * n + 1);
    let index = |p: [usize; 3]| p[0] + g[0] * (p[1] + g[1] * p[2]);
    let mut points = Vec::with_capacity(g[0] * g[1] * g[2]);
    for k in 0..g[2] {
        for j in 0..g[1] {
            for i in 0..g[0] {
                let q = [i, j, k];
                points.push(std::array::from_fn(|d| {
                    size[d] * q[d] as f64 / (m * divisions[d]) as f64
                }));
            }
        }
    }
    const PERMS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [1, 2, 0],
        [2, 0, 1],
        [0, 2, 1],
        [2, 1, 0],
        [1, 0, 2],
    ];
    let nen = kind.nodes();
    let [nx, ny, nz] = divisions;
    let mut conn = Vec::with_capacity(6 * nx * ny * nz * nen);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                for (pi, p) in PERMS.iter().enumerate() {
                    let mut c = [[i, j, k]; 4];
                    for s in 1..4 {
                        c[s] = c[s - 1];
                        c[s][p[s - 1]] += 1;
                    }
                    if pi >= 3 {
                        c.swap(1, 2); // odd permutation: restore positive orientation
                    }
                    let corners = c.map(|q| q.map(|v| m * v));
                    for q in corners {
                        conn.push(index(q));
                    }
                    if kind == ElementKind::Tet10 {
                        for [a, b] in EDGES {
                            conn.push(index(std::array::from_fn(|d| {
                                (corners[a][d] + corners[b][d]) / 2
                            })));
                        }
                    }
                }
            }
        }
    }
    let mut mesh = TetMesh::try_new(kind, points, conn)?;
    let hmin = (0..3)
        .map(|d| size[d] / divisions[d] as f64)
        .fold(f64::INFINITY, f64::min);
    mesh.add_box_face_sets(1e-9 * hmin);
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_volume_and_counts() {
        for kind in [ElementKind::Tet4, ElementKind::Tet10] {
            let mesh = box_mesh(kind, [2.0, 1.0, 0.5], [3, 2, 2]).unwrap();
            assert_eq!(mesh.n_elements(), 72);
            assert!((mesh.volume() - 1.0).abs() < 1e-13);
            let m = if kind == ElementKind::Tet10 { 2 } else { 1 };
            assert_eq!(mesh.n_nodes(), (3 * m + 1) * (2 * m + 1) * (2 * m + 1));
            assert_eq!(
                mesh.node_set("z_max").unwrap().len(),
                (3 * m + 1) * (2 * m + 1)
            );
        }
    }
}
