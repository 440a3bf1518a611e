//! The plate's loaded surface as a DEM mesh wall, and contact forces to nodal forces.
//!
//! The boundary faces of the finite-element mesh whose nodes all lie in a node set (for
//! example `z_max`) become the wall: a 3-node face (TET4) is one triangle; a 6-node face
//! (TET10) is split through its mid-side nodes into four flat sub-triangles, so that every
//! face node, mid-sides included, is a wall vertex.
//!
//! A contact at barycentric coordinates b on a wall triangle lies at natural coordinates
//! L = Σₖ bₖ L(vₖ) of the parent face, L(vₖ) those of the sub-triangle's vertices ((1,0,0) for
//! corner 0, (½,½,0) for the mid-side of side 01, …). Its force F goes to the face nodes as
//! Nₐ(L) F with the face's own shape functions: Nₐ = Lₐ (3-node face), or
//! Nₐ = Lₐ(2Lₐ − 1) at the corners and 4 LₐL_{a+1} at the mid-sides (6-node face). The Nₐ
//! sum to one, so the nodal forces sum to F; and Σ Nₐ xₐ is the point of the parent face at L,
//! which is the contact point while the face is flat with its mid-side nodes at mid-side, so
//! the nodal forces have the moment of F about any point.
use crate::error::CoupleError;
use nalgebra::Vector3;
use tephra_dem::walls::mesh::TriangleMesh;
use tephra_dem::walls::{ContactLoad, MeshMotion, MeshWall, WallMaterial};
use tephra_fem::model::FemModel;

type V3 = Vector3<f64>;

/// Face nodes (corners 0, 1, 2, mid-sides of 01, 12, 20) of each sub-triangle of a 6-node face.
const SUB_TRIANGLES: [[usize; 3]; 4] = [[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]];

/// Natural coordinates (L₀, L₁, L₂) of the six nodes of a face.
const NODE_COORDINATES: [[f64; 3]; 6] = [
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.5, 0.5, 0.0],
    [0.0, 0.5, 0.5],
    [0.5, 0.0, 0.5],
];

/// The loaded faces of a plate as wall triangles, with the map from a contact to nodal loads.
#[derive(Debug, Clone)]
pub struct LoadedSurface {
    /// Mesh node of each wall vertex, ascending.
    nodes: Vec<usize>,
    /// 3 or 6.
    nodes_per_face: usize,
    /// Wall vertices of each loaded face (`nodes_per_face` each, the face's node order).
    face_vertices: Vec<[u32; 6]>,
    /// Parent face and sub-triangle (0 for a 3-node face) of each wall triangle.
    parent: Vec<(u32, u8)>,
    /// Wall triangles (wall vertex indices), counter-clockwise seen from outside the solid.
    triangles: Vec<[u32; 3]>,
    /// Wall vertex positions of the undeformed mesh [m].
    reference: Vec<V3>,
}

impl LoadedSurface {
    /// The boundary faces of `model` whose nodes all lie in `set` (mesh node indices, any
    /// order); an error if there are none.
    pub fn try_new(model: &FemModel, set: &[usize]) -> Result<Self, CoupleError> {
        let mut set = set.to_vec();
        set.sort_unstable();
        set.dedup();
        let surface = model.surface();
        let faces = surface.triangles_in_set(&set);
        if faces.is_empty() {
            return Err(CoupleError::InvalidInput(
                "the node set contains no boundary face of the plate".into(),
            ));
        }
        let npf = surface.nodes_per_triangle;
        let mut nodes: Vec<usize> = faces
            .iter()
            .flat_map(|&t| surface.triangle_mesh_nodes(t))
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        let vertex = |n: usize| nodes.binary_search(&n).expect("a face node") as u32;
        let face_vertices: Vec<[u32; 6]> = faces
            .iter()
            .map(|&t| {
                let mut v = [0; 6];
                for (slot, n) in v.iter_mut().zip(surface.triangle_mesh_nodes(t)) {
                    *slot = vertex(n);
                }
                v
            })
            .collect();
        let subs: &[[usize; 3]] = if npf == 3 {
            &[[0, 1, 2]]
        } else {
            &SUB_TRIANGLES
        };
        let (mut parent, mut triangles) = (Vec::new(), Vec::new());
        for (f, v) in face_vertices.iter().enumerate() {
            for (s, sub) in subs.iter().enumerate() {
                parent.push((f as u32, s as u8));
                triangles.push(sub.map(|a| v[a]));
            }
        }
        let points = model.mesh().points();
        let reference = nodes.iter().map(|&n| V3::from(points[n])).collect();
        Ok(Self {
            nodes,
            nodes_per_face: npf,
            face_vertices,
            parent,
            triangles,
            reference,
        })
    }

    /// Mesh node of each wall vertex (ascending).
    pub fn nodes(&self) -> &[usize] {
        &self.nodes
    }

    /// Nodes per loaded face: 3 (TET4) or 6 (TET10).
    pub fn nodes_per_face(&self) -> usize {
        self.nodes_per_face
    }

    /// Number of loaded faces.
    pub fn face_count(&self) -> usize {
        self.face_vertices.len()
    }

    /// Wall vertices of loaded face `f`, in the face's node order.
    pub fn face_vertices(&self, f: usize) -> &[u32] {
        &self.face_vertices[f][..self.nodes_per_face]
    }

    /// Wall triangles (wall vertex indices), counter-clockwise seen from outside the solid.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Parent face of wall triangle `t`.
    pub fn parent_face(&self, t: u32) -> usize {
        self.parent[t as usize].0 as usize
    }

    /// Wall vertex positions of the undeformed plate [m].
    pub fn reference_positions(&self) -> &[V3] {
        &self.reference
    }

    /// The undeformed surface as a mesh wall with static motion that logs its contacts.
    pub fn mesh_wall(
        &self,
        name: impl Into<String>,
        material: WallMaterial,
    ) -> Result<MeshWall, CoupleError> {
        let mesh = TriangleMesh::try_new(self.reference.clone(), self.triangles.clone())
            .map_err(|e| CoupleError::InvalidInput(format!("loaded surface: {e}")))?;
        Ok(MeshWall::new(name, mesh, material, MeshMotion::Static).log_contacts())
    }

    /// Natural coordinates (L₀, L₁, L₂) on the parent face of the point with `barycentric`
    /// coordinates in wall triangle `t`.
    pub fn natural_coordinates(&self, t: u32, barycentric: &[f64; 3]) -> [f64; 3] {
        if self.nodes_per_face == 3 {
            return *barycentric;
        }
        let sub = SUB_TRIANGLES[self.parent[t as usize].1 as usize];
        let mut l = [0.0; 3];
        for (b, &a) in barycentric.iter().zip(&sub) {
            for (li, ni) in l.iter_mut().zip(NODE_COORDINATES[a]) {
                *li += b * ni;
            }
        }
        l
    }

    /// The parent face of wall triangle `t` and the shape-function weights of its nodes
    /// ([`LoadedSurface::face_vertices`] order; the first `nodes_per_face` are used) at the
    /// point with `barycentric` coordinates.
    pub fn weights(&self, t: u32, barycentric: &[f64; 3]) -> (usize, [f64; 6]) {
        let l = self.natural_coordinates(t, barycentric);
        let mut n = [0.0; 6];
        if self.nodes_per_face == 3 {
            n[..3].copy_from_slice(&l);
        } else {
            for i in 0..3 {
                n[i] = l[i] * (2.0 * l[i] - 1.0);
                n[3 + i] = 4.0 * l[i] * l[(i + 1) % 3];
            }
        }
        (self.parent_face(t), n)
    }

    /// Adds the nodal forces of the contacts `loads` [N] to `out` (one per wall vertex) [N].
    pub fn add_nodal_forces(&self, loads: &[ContactLoad], out: &mut [V3]) {
        for load in loads {
            let (f, n) = self.weights(load.triangle, &load.barycentric);
            for (&v, w) in self.face_vertices(f).iter().zip(n) {
                out[v as usize] += w * load.force;
            }
        }
    }
}
