//! Triangle-mesh walls: geometry, prescribed motion, a bin index and sphere contacts.
//!
//! A [`TriangleMesh`] holds indexed (welded) triangles, per-vertex velocities, per-triangle
//! unit normals and areas, and the edge → triangles and vertex → triangles adjacency. A
//! uniform bin index ([`TriangleMesh::build_index`]) keeps the cost of a query proportional to
//! the number of triangles near the sphere.
//!
//! # One contact per surface feature
//!
//! [`TriangleMesh::sphere_contacts`] finds the closest point on every candidate triangle
//! ([`closest_point_on_triangle`]) and keeps it under this rule:
//!
//! 1. A face point (the foot lies inside the triangle) is always a contact.
//! 2. An edge or vertex point is a contact only if it is a local minimum of the distance over
//!    the whole surface: every triangle that shares the feature must have its own closest point
//!    at the same place. If one owner has a different (hence strictly closer, a triangle being
//!    convex) closest point, the sphere is really touching that owner, and that owner's contact
//!    is the one that counts. This is what removes the spurious edge and vertex contacts of the
//!    neighbours on a flat or concave surface, and of the far triangles around a convex edge.
//! 3. Contacts at the same point (within `1e-8 × radius`) are merged into one, reported on the
//!    lowest-dimensional feature (vertex, then edge, then face; then the deeper, then the lowest
//!    triangle index): a sphere exactly above a shared edge or vertex of a flat floor, which
//!    every owner reports, feels it once.
//! 4. Contacts whose normals differ by less than [`TriangleMesh::coplanar_angle`]
//!    (default 20°) are one contact, the deepest: the two feet lie nearly on one line through
//!    the centre, so the sphere really presses on one patch. This holds for an edge or vertex
//!    beside a face as for two faces: on a nearly flat saddle (a bent plate) a convex ridge
//!    gives an edge contact and the concave face beside it a face contact. Without this, a sphere in the
//!    shallow concave fold between two facets of a tessellated drum would feel two full contacts.
//!    Since the deeper of two continuous overlaps is continuous, the force magnitude does not
//!    jump as the sphere crosses the fold (its direction turns by the fold angle).
//!
//! Consequences: on a flat triangulated surface there is exactly one contact, at the foot of
//! the perpendicular, whose overlap and normal are the plane's, and it moves continuously from
//! triangle to triangle; a convex edge or vertex gives one contact; faces of a concave corner
//! sharper than the coplanar angle each give their own (a sphere in a 90° corner touches both
//! walls).
//!
//! The surface is two-sided: a face normal is the triangle normal turned toward the sphere
//! centre, an edge or vertex normal is (centre − point)/distance (the turned triangle normal if
//! the centre lies on the surface). Meshes must be welded (shared vertices indexed once, as
//! `stl_io` delivers them): the adjacency is what rule 2 consults.
//!
//! Files: `closest_point.rs` (the closest point on one triangle and its feature), `csr.rs` (the
//! compressed adjacency rows), `bin_index.rs` (the bin index and its candidate queries),
//! `sphere_contacts.rs` (the contact rules above); this file holds the mesh and its motion.
use crate::checkpoint::{
    restore_f64s_of, restore_v3s_of, save_v3s, CheckpointError, StateReader, StateWriter,
};
use nalgebra::{Rotation3, Unit, Vector3};
use std::collections::HashMap;

mod bin_index;
mod closest_point;
mod csr;
mod sphere_contacts;
#[cfg(test)]
mod tests;

use bin_index::{BinIndex, DRIVEN_SLACK};
pub use closest_point::{closest_point_on_triangle, Feature};
use csr::Csr;
pub use sphere_contacts::MeshContact;

type V3 = Vector3<f64>;

/// Points closer than this fraction of the sphere radius are the same contact point.
const SAME_POINT: f64 = 1e-8;
/// A triangle whose doubled area is below this fraction of its longest edge squared is degenerate.
const DEGENERATE: f64 = 1e-12;
/// Default [`TriangleMesh::coplanar_angle`]: 20° [rad].
pub const DEFAULT_COPLANAR_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Why a mesh was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The mesh has no triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle}: vertex index {index} out of range ({vertices} vertices)")]
    IndexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The offending vertex index.
        index: u32,
        /// Number of vertices.
        vertices: usize,
    },
    /// A triangle has (nearly) zero area, or non-finite coordinates.
    #[error("triangle {triangle} is degenerate (area {area:e} m²)")]
    Degenerate {
        /// Index of the triangle.
        triangle: usize,
        /// Its area [m²].
        area: f64,
    },
    /// A per-vertex array has the wrong length.
    #[error("expected {expected} per-vertex values, got {got}")]
    LengthMismatch {
        /// Number of vertices.
        expected: usize,
        /// Length given.
        got: usize,
    },
}

/// A triangle-mesh wall surface: positions, velocities, normals, areas, adjacency and index.
#[derive(Debug, Clone)]
pub struct TriangleMesh {
    vertices: Vec<V3>,
    triangles: Vec<[u32; 3]>,
    velocities: Vec<V3>,
    surface_velocity: V3,
    /// Face contacts whose normals differ by less than this are one contact [rad].
    coplanar_angle: f64,
    coplanar_cos: f64,
    normals: Vec<V3>,
    areas: Vec<f64>,
    /// Global edge id of each triangle's local edges.
    triangle_edges: Vec<[u32; 3]>,
    edge_owners: Csr,
    vertex_owners: Csr,
    index: BinIndex,
}

/// Unit normals (right-hand rule a → b → c) and areas of all triangles, or the first
/// degenerate one.
fn compute_geometry(
    vertices: &[V3],
    triangles: &[[u32; 3]],
    normals: &mut Vec<V3>,
    areas: &mut Vec<f64>,
) -> Result<(), MeshError> {
    normals.clear();
    areas.clear();
    for (t, tri) in triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|i| vertices[i as usize]);
        let cross = (b - a).cross(&(c - a));
        let doubled = cross.norm();
        let longest = (b - a)
            .norm_squared()
            .max((c - b).norm_squared())
            .max((a - c).norm_squared());
        // False for NaN coordinates too.
        let well_shaped = doubled > DEGENERATE * longest;
        if !well_shaped {
            return Err(MeshError::Degenerate {
                triangle: t,
                area: 0.5 * doubled,
            });
        }
        normals.push(cross / doubled);
        areas.push(0.5 * doubled);
    }
    Ok(())
}

impl TriangleMesh {
    /// A mesh from vertex positions [m] and triangles (vertex indices, counter-clockwise seen
    /// from the normal side), at rest; the index starts with cells of the mean triangle size
    /// (call [`TriangleMesh::build_index`] with the largest query radius).
    pub fn try_new(vertices: Vec<V3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(MeshError::IndexOutOfRange {
                    triangle: t,
                    index,
                    vertices: vertices.len(),
                });
            }
        }
        let (mut normals, mut areas) = (Vec::new(), Vec::new());
        compute_geometry(&vertices, &triangles, &mut normals, &mut areas)?;
        let mut edge_ids = HashMap::new();
        let triangle_edges: Vec<[u32; 3]> = triangles
            .iter()
            .map(|tri| {
                [0, 1, 2].map(|k| {
                    let (i, j) = (tri[k], tri[(k + 1) % 3]);
                    let next = edge_ids.len() as u32;
                    *edge_ids.entry((i.min(j), i.max(j))).or_insert(next)
                })
            })
            .collect();
        let mut edge_owners = Csr::default();
        edge_owners.rebuild(edge_ids.len(), triangles.len(), |t, emit| {
            triangle_edges[t].iter().for_each(|&e| emit(e as usize))
        });
        let mut vertex_owners = Csr::default();
        vertex_owners.rebuild(vertices.len(), triangles.len(), |t, emit| {
            triangles[t].iter().for_each(|&v| emit(v as usize))
        });
        let mut mesh = TriangleMesh {
            velocities: vec![V3::zeros(); vertices.len()],
            vertices,
            triangles,
            surface_velocity: V3::zeros(),
            coplanar_angle: DEFAULT_COPLANAR_ANGLE,
            coplanar_cos: DEFAULT_COPLANAR_ANGLE.cos(),
            normals,
            areas,
            triangle_edges,
            edge_owners,
            vertex_owners,
            index: BinIndex {
                query_radius: 0.0,
                origin: V3::zeros(),
                cell: 1.0,
                dims: [1; 3],
                bins: Csr::default(),
                first: Vec::new(),
                near: Vec::new(),
                cell_boxes: Vec::new(),
                slack_fraction: 0.0,
                anchor: Vec::new(),
            },
        };
        mesh.index.rebuild(&mesh.vertices, &mesh.triangles);
        Ok(mesh)
    }

    /// Vertex positions [m].
    pub fn vertices(&self) -> &[V3] {
        &self.vertices
    }

    /// Triangles as vertex indices.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Vertex velocities [m/s].
    pub fn vertex_velocities(&self) -> &[V3] {
        &self.velocities
    }

    /// Unit triangle normals (right-hand rule over the vertex order).
    pub fn normals(&self) -> &[V3] {
        &self.normals
    }

    /// Triangle areas [m²].
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }

    /// Uniform surface velocity [m/s] whose tangential part is added at contact points.
    pub fn surface_velocity(&self) -> V3 {
        self.surface_velocity
    }

    /// Sets the uniform surface velocity [m/s] (a conveyor belt, LIGGGHTS `surfacevel`); only
    /// its part tangential to each triangle acts.
    pub fn set_surface_velocity(&mut self, velocity: V3) {
        self.surface_velocity = velocity;
    }

    /// Angle [rad] below which two face contacts of one sphere count as the same surface
    /// patch and only the deeper is kept (rule 4 of the module docs).
    pub fn coplanar_angle(&self) -> f64 {
        self.coplanar_angle
    }

    /// Sets [`TriangleMesh::coplanar_angle`] [rad]; 0 keeps every face contact.
    pub fn set_coplanar_angle(&mut self, angle: f64) {
        self.coplanar_angle = angle;
        self.coplanar_cos = if angle > 0.0 {
            angle.cos()
        } else {
            f64::INFINITY
        };
    }

    /// Query radius [m] the bin cells are sized for (0 before [`TriangleMesh::build_index`]:
    /// cells of the mean triangle extent). Any query radius gives the right candidates.
    pub fn index_radius(&self) -> f64 {
        self.index.query_radius
    }

    /// Rebuilds the bin index with cells of edge `max_query_radius` [m] (sphere radius plus
    /// reach; 0 or negative: the mean triangle extent), coarser if that would exceed 8 cells
    /// per triangle. Motion keeps this choice.
    pub fn build_index(&mut self, max_query_radius: f64) {
        self.index.query_radius = max_query_radius.max(0.0);
        self.index.rebuild(&self.vertices, &self.triangles);
    }

    /// Moves the vertices to `positions` [m] (a deforming surface), recomputing normals and
    /// areas. The index is built with a slack of a quarter cell on the first call and rebuilt
    /// only once a vertex has travelled farther than that since the last build. On error
    /// (wrong length, a degenerate triangle) the mesh is unchanged.
    pub fn set_vertex_positions(&mut self, positions: &[V3]) -> Result<(), MeshError> {
        self.check_length(positions)?;
        if let Err(e) = compute_geometry(
            positions,
            &self.triangles,
            &mut self.normals,
            &mut self.areas,
        ) {
            compute_geometry(
                &self.vertices,
                &self.triangles,
                &mut self.normals,
                &mut self.areas,
            )?;
            return Err(e);
        }
        self.vertices.copy_from_slice(positions);
        if self.index.slack_fraction == 0.0 {
            self.index.slack_fraction = DRIVEN_SLACK;
        } else if self.index.holds_for(&self.vertices) {
            return Ok(());
        }
        self.index.rebuild(&self.vertices, &self.triangles);
        Ok(())
    }

    /// Appends the state motion changes (vertex positions and velocities, normals, areas) to
    /// a checkpoint section.
    pub(crate) fn save_state(&self, w: &mut StateWriter) {
        save_v3s(w, &self.vertices);
        save_v3s(w, &self.velocities);
        save_v3s(w, &self.normals);
        w.f64s(&self.areas);
    }

    /// Restores the state written by [`TriangleMesh::save_state`] bitwise (normals as they
    /// were, not recomputed) and rebuilds the index from it.
    pub(crate) fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        let (nv, nt) = (self.vertices.len(), self.triangles.len());
        let vertices = restore_v3s_of(r, nv, "vertices")?;
        let velocities = restore_v3s_of(r, nv, "vertex velocities")?;
        let normals = restore_v3s_of(r, nt, "normals")?;
        let areas = restore_f64s_of(r, nt, "areas")?;
        (self.vertices, self.velocities, self.normals, self.areas) =
            (vertices, velocities, normals, areas);
        self.index.rebuild(&self.vertices, &self.triangles);
        Ok(())
    }

    /// Sets the vertex velocities [m/s].
    pub fn set_vertex_velocities(&mut self, velocities: &[V3]) -> Result<(), MeshError> {
        self.check_length(velocities)?;
        self.velocities.copy_from_slice(velocities);
        Ok(())
    }

    fn check_length(&self, values: &[V3]) -> Result<(), MeshError> {
        if values.len() == self.vertices.len() {
            Ok(())
        } else {
            Err(MeshError::LengthMismatch {
                expected: self.vertices.len(),
                got: values.len(),
            })
        }
    }

    /// Translates all vertices by `dx` [m] and refreshes the index (velocities unchanged).
    pub fn translate(&mut self, dx: &V3) {
        self.vertices.iter_mut().for_each(|v| *v += dx);
        self.index.rebuild(&self.vertices, &self.triangles);
    }

    /// Rotates all vertices by `angle` [rad] about the axis through `point` [m] along `axis`
    /// (right-hand rule; nonzero, need not be unit), rotates the normals and refreshes the index
    /// (velocities unchanged).
    pub fn rotate_about_axis(&mut self, point: &V3, axis: &V3, angle: f64) {
        let rotation = Rotation3::from_axis_angle(&Unit::new_normalize(*axis), angle);
        self.vertices
            .iter_mut()
            .for_each(|v| *v = point + rotation * (*v - point));
        self.normals.iter_mut().for_each(|n| *n = rotation * *n);
        self.index.rebuild(&self.vertices, &self.triangles);
    }

    /// Velocity of the surface at the point with `barycentric` coordinates in `triangle`
    /// [m/s]: the interpolated vertex velocity plus the tangential part of the surface velocity.
    pub fn velocity_at(&self, triangle: u32, barycentric: &[f64; 3]) -> V3 {
        let t = triangle as usize;
        let n = self.normals[t];
        let interpolated: V3 = (0..3)
            .map(|k| self.velocities[self.triangles[t][k] as usize] * barycentric[k])
            .sum();
        interpolated + self.surface_velocity - n * n.dot(&self.surface_velocity)
    }
}
