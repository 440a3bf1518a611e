//! The boundary surface of a tetrahedral mesh (3-node or 6-node triangles, outward
//! orientation) and consistent surface loads on it.

use crate::element::{ElementKind, MAX_NODES};
use crate::mesh::TetMesh;
use crate::quadrature::TRI_3;

/// Boundary triangles of a mesh. `triangles` indexes into `nodes` (local surface
/// numbering), `nodes_per_triangle` entries each: corners counter-clockwise seen from
/// outside, then (6-node) the mid-side nodes of sides 01, 12, 20.
#[derive(Debug, Clone)]
pub struct BoundarySurface {
    /// Mesh node index of each surface vertex (sorted).
    pub nodes: Vec<usize>,
    /// Flat triangle connectivity in local surface numbering.
    pub triangles: Vec<usize>,
    /// 3 (TET4 meshes) or 6 (TET10 meshes).
    pub nodes_per_triangle: usize,
    /// For each triangle, the owning element and its local face (see [`crate::element::FACES`]).
    pub faces: Vec<(usize, usize)>,
}

impl BoundarySurface {
    /// Extracts the faces that belong to exactly one element.
    pub fn extract(mesh: &TetMesh) -> Self {
        let kind = mesh.kind();
        let mut keys: Vec<([usize; 3], usize, usize)> = Vec::with_capacity(4 * mesh.n_elements());
        for e in 0..mesh.n_elements() {
            let conn = mesh.element(e);
            for k in 0..4 {
                let (f, _) = kind.face(k);
                let mut key = [conn[f[0]], conn[f[1]], conn[f[2]]];
                key.sort_unstable();
                keys.push((key, e, k));
            }
        }
        keys.sort_unstable();
        let mut boundary = Vec::new();
        let mut i = 0;
        while i < keys.len() {
            let mut j = i + 1;
            while j < keys.len() && keys[j].0 == keys[i].0 {
                j += 1;
            }
            if j == i + 1 {
                boundary.push((keys[i].1, keys[i].2));
            }
            i = j;
        }
        boundary.sort_unstable();
        let npt = kind.face_nodes();
        let mut global = Vec::with_capacity(boundary.len() * npt);
        for &(e, k) in &boundary {
            let (f, n) = kind.face(k);
            global.extend(f[..n].iter().map(|&a| mesh.element(e)[a]));
        }
        let mut nodes = global.clone();
        nodes.sort_unstable();
        nodes.dedup();
        let triangles = global
            .iter()
            .map(|g| nodes.binary_search(g).expect("surface node"))
            .collect();
        Self {
            nodes,
            triangles,
            nodes_per_triangle: npt,
            faces: boundary,
        }
    }

    /// Number of triangles.
    pub fn n_triangles(&self) -> usize {
        self.faces.len()
    }

    /// Mesh node indices of triangle `t`.
    pub fn triangle_mesh_nodes(&self, t: usize) -> impl Iterator<Item = usize> + '_ {
        let n = self.nodes_per_triangle;
        self.triangles[t * n..(t + 1) * n]
            .iter()
            .map(|&l| self.nodes[l])
    }

    /// 3-node triangles (local numbering) for contact: each 6-node triangle is split into 4.
    pub fn linear_triangles(&self) -> Vec<[usize; 3]> {
        let n = self.nodes_per_triangle;
        self.triangles
            .chunks_exact(n)
            .flat_map(|t| {
                if n == 3 {
                    vec![[t[0], t[1], t[2]]]
                } else {
                    vec![
                        [t[0], t[3], t[5]],
                        [t[3], t[1], t[4]],
                        [t[5], t[4], t[2]],
                        [t[3], t[4], t[5]],
                    ]
                }
            })
            .collect()
    }

    /// Unit outward normal of triangle `t` (plane of its corners) for node positions `points` \[m\].
    pub fn normal(&self, t: usize, points: &[[f64; 3]]) -> [f64; 3] {
        let c: Vec<[f64; 3]> = self
            .triangle_mesh_nodes(t)
            .take(3)
            .map(|n| points[n])
            .collect();
        let nrm = cross(sub(c[1], c[0]), sub(c[2], c[0]));
        let len = nrm.iter().map(|v| v * v).sum::<f64>().sqrt();
        nrm.map(|v| v / len)
    }

    /// Triangles whose nodes all belong to the (sorted) node set `set`.
    pub fn triangles_in_set(&self, set: &[usize]) -> Vec<usize> {
        (0..self.n_triangles())
            .filter(|&t| {
                self.triangle_mesh_nodes(t)
                    .all(|n| set.binary_search(&n).is_ok())
            })
            .collect()
    }

    /// Adds the consistent nodal forces \[N\] of a uniform pressure `p` \[Pa\] (positive pushes
    /// against the outward normal) on the triangles `tris` to the full DOF vector `f`.
    pub fn add_pressure_load(&self, points: &[[f64; 3]], tris: &[usize], p: f64, f: &mut [f64]) {
        let n = self.nodes_per_triangle;
        let kind = if n == 3 {
            ElementKind::Tet4
        } else {
            ElementKind::Tet10
        };
        for &t in tris {
            let nodes: Vec<usize> = self.triangle_mesh_nodes(t).collect();
            for (q, w) in TRI_3.points.iter().zip(TRI_3.weights) {
                let (mut s, mut ds) = ([0.0; MAX_NODES], [[0.0; 2]; MAX_NODES]);
                triangle_shape(kind, *q, &mut s, &mut ds);
                let mut xs = [0.0; 3];
                let mut xt = [0.0; 3];
                for a in 0..n {
                    for d in 0..3 {
                        xs[d] += points[nodes[a]][d] * ds[a][0];
                        xt[d] += points[nodes[a]][d] * ds[a][1];
                    }
                }
                let area_normal = cross(xs, xt);
                for a in 0..n {
                    for d in 0..3 {
                        f[3 * nodes[a] + d] -= p * w * s[a] * area_normal[d];
                    }
                }
            }
        }
    }
}

/// Shape functions and (s, t) derivatives of the 3- or 6-node triangle (the face of `kind`).
fn triangle_shape(kind: ElementKind, [s, t]: [f64; 2], n: &mut [f64], d: &mut [[f64; 2]]) {
    let l = [1.0 - s - t, s, t];
    let dl = [[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
    match kind {
        ElementKind::Tet4 => {
            n[..3].copy_from_slice(&l);
            d[..3].copy_from_slice(&dl);
        }
        ElementKind::Tet10 => {
            for i in 0..3 {
                n[i] = l[i] * (2.0 * l[i] - 1.0);
                d[i] = dl[i].map(|v| (4.0 * l[i] - 1.0) * v);
                let j = (i + 1) % 3;
                n[3 + i] = 4.0 * l[i] * l[j];
                d[3 + i] = std::array::from_fn(|c| 4.0 * (l[i] * dl[j][c] + l[j] * dl[i][c]));
            }
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|d| a[d] - b[d])
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::box_mesh;

    #[test]
    fn closed_surface_area_normals_and_pressure() {
        for kind in [ElementKind::Tet4, ElementKind::Tet10] {
            let mesh = box_mesh(kind, [2.0, 1.0, 0.5], [2, 2, 1]).unwrap();
            let s = BoundarySurface::extract(&mesh);
            assert_eq!(s.n_triangles(), 2 * (2 * 2 * 2 + 2 * 2 + 2 * 2));
            let top = s.triangles_in_set(mesh.node_set("z_max").unwrap());
            assert_eq!(top.len(), 8);
            for &t in &top {
                assert!((s.normal(t, mesh.points())[2] - 1.0).abs() < 1e-14);
            }
            let mut f = vec![0.0; 3 * mesh.n_nodes()];
            s.add_pressure_load(mesh.points(), &top, 3.0, &mut f);
            let fz: f64 = f.iter().skip(2).step_by(3).sum();
            assert!((fz + 3.0 * 2.0).abs() < 1e-13);
            if kind == ElementKind::Tet10 {
                // corner nodes of uniformly loaded 6-node triangles get zero
                let t = s.triangles_in_set(mesh.node_set("z_max").unwrap())[0];
                let corner = s.triangle_mesh_nodes(t).next().unwrap();
                let p = mesh.points()[corner];
                if p[0] > 0.0 && p[0] < 2.0 && p[1] > 0.0 && p[1] < 1.0 {
                    assert!(f[3 * corner + 2].abs() < 1e-14);
                }
            }
            // pressure on the whole closed surface is self-equilibrated
            let all: Vec<usize> = (0..s.n_triangles()).collect();
            let mut g = vec![0.0; 3 * mesh.n_nodes()];
            s.add_pressure_load(mesh.points(), &all, 1.0, &mut g);
            for d in 0..3 {
                assert!(g.iter().skip(d).step_by(3).sum::<f64>().abs() < 1e-13);
            }
        }
    }

    #[test]
    fn six_node_triangle_load_split() {
        // single TET10: loaded face gets 0 at corners and A/3 at each mid-side node
        let mesh = box_mesh(ElementKind::Tet10, [1.0, 1.0, 1.0], [1, 1, 1]).unwrap();
        let s = BoundarySurface::extract(&mesh);
        let t = s.triangles_in_set(mesh.node_set("z_max").unwrap())[0];
        let mut f = vec![0.0; 3 * mesh.n_nodes()];
        s.add_pressure_load(mesh.points(), &[t], 1.0, &mut f);
        let nodes: Vec<usize> = s.triangle_mesh_nodes(t).collect();
        for (a, &n) in nodes.iter().enumerate() {
            let expect = if a < 3 { 0.0 } else { -0.5 / 3.0 };
            assert!((f[3 * n + 2] - expect).abs() < 1e-15);
        }
    }
}
