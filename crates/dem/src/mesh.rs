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
use nalgebra::{Rotation3, Unit, Vector3};
use std::collections::HashMap;

type V3 = Vector3<f64>;

/// Points closer than this fraction of the sphere radius are the same contact point.
const SAME_POINT: f64 = 1e-8;
/// A triangle whose doubled area is below this fraction of its longest edge squared is degenerate.
const DEGENERATE: f64 = 1e-12;
/// Default [`TriangleMesh::coplanar_angle`]: 20° [rad].
pub const DEFAULT_COPLANAR_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;
/// Bin cells allowed per triangle; coarser cells are used beyond that.
const CELLS_PER_TRIANGLE: usize = 8;
/// Relative padding of the bin boxes against rounding [fraction of the cell size].
const BIN_PAD: f64 = 1e-9;
/// Relative padding of the bounding-disc rejection of [`TriangleMesh::sphere_contacts`]
/// against rounding (far above it, far below any distance that matters).
const DISC_PAD: f64 = 1e-9;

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

/// Where on a triangle a closest point lies. Edge `k` joins local vertices `k` and `(k + 1) % 3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    /// The interior of the triangle.
    Face,
    /// Local edge 0 (a–b), 1 (b–c) or 2 (c–a).
    Edge(u8),
    /// Local vertex 0 (a), 1 (b) or 2 (c).
    Vertex(u8),
}

impl MeshContact {
    /// Whether this contact replaces `other` when both are one (rule 3 and 4 of the module
    /// docs): the lower-dimensional feature, then the deeper.
    fn supersedes(&self, other: &MeshContact) -> bool {
        let (d, e) = (self.feature.dimension(), other.feature.dimension());
        d < e || (d == e && self.overlap > other.overlap)
    }
}

impl Feature {
    /// Dimension of the feature: merged contacts keep the lowest.
    fn dimension(self) -> u8 {
        match self {
            Feature::Vertex(_) => 0,
            Feature::Edge(_) => 1,
            Feature::Face => 2,
        }
    }
}

/// One contact of a sphere with a mesh surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// Radius minus distance from the centre to `point` [m]; positive when touching.
    pub overlap: f64,
    /// Unit normal from the surface toward the sphere centre.
    pub normal: V3,
    /// Closest point on the surface [m].
    pub point: V3,
    /// Triangle the contact is reported on.
    pub triangle: u32,
    /// Barycentric coordinates of `point` in `triangle` (weights of its vertices a, b, c).
    pub barycentric: [f64; 3],
    /// Feature of `triangle` the point lies on; [`TriangleMesh::owners`] lists its triangles.
    pub feature: Feature,
}

/// Closest point to `p` on triangle (a, b, c), its barycentric coordinates and the feature it
/// lies on (Ericson, *Real-Time Collision Detection*, §5.1.5, Voronoi regions) [m].
pub fn closest_point_on_triangle(p: &V3, a: &V3, b: &V3, c: &V3) -> (V3, [f64; 3], Feature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (*a, [1.0, 0.0, 0.0], Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (*b, [0.0, 1.0, 0.0], Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, [1.0 - v, v, 0.0], Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (*c, [0.0, 0.0, 1.0], Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, [1.0 - w, 0.0, w], Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, [0.0, 1.0 - w, w], Feature::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, [1.0 - v - w, v, w], Feature::Face)
}

/// Compressed rows of triangle indices, each row ascending.
#[derive(Debug, Clone, Default)]
struct Csr {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Csr {
    /// Rebuilds the table for `rows` rows from `sources` items; `keys(s, emit)` emits the rows
    /// of item `s` (each at most once). Reuses the buffers.
    fn rebuild(
        &mut self,
        rows: usize,
        sources: usize,
        keys: impl Fn(usize, &mut dyn FnMut(usize)),
    ) {
        let Csr { start, items } = self;
        start.clear();
        start.resize(rows + 1, 0);
        for s in 0..sources {
            keys(s, &mut |r| start[r] += 1);
        }
        let mut total = 0;
        for count in start.iter_mut() {
            total += *count;
            *count = total;
        }
        items.clear();
        items.resize(total as usize, 0);
        for s in (0..sources).rev() {
            keys(s, &mut |r| {
                start[r] -= 1;
                items[start[r] as usize] = s as u32;
            });
        }
    }

    fn row(&self, r: usize) -> &[u32] {
        &self.items[self.start[r] as usize..self.start[r + 1] as usize]
    }
}

/// Uniform cubic bins; each triangle is registered in every cell its bounding box overlaps, and
/// a query visits the cells its box overlaps.
#[derive(Debug, Clone)]
struct BinIndex {
    /// Query radius the cells are sized for (0: the mean triangle extent) [m].
    query_radius: f64,
    origin: V3,
    cell: f64,
    dims: [usize; 3],
    bins: Csr,
    /// Per item of `bins`: bit k is set if the cell's coordinate k is the first the item's
    /// triangle is registered in. A query takes a triangle only in the first of its cells the
    /// query range covers, so it meets each once without sorting and merging.
    first: Vec<u8>,
    /// Per triangle, what a query needs before the closest point.
    near: Vec<NearTest>,
    /// Per cell, the union of the padded boxes of its triangles (empty: inverted): a query box
    /// that misses it skips the cell (a flat floor fills only a sliver of its cells).
    cell_boxes: Vec<(V3, V3)>,
}

/// Per-triangle data of the cheap tests of [`TriangleMesh::sphere_contacts`].
#[derive(Debug, Clone, Copy)]
struct NearTest {
    /// Bounding disc: centre in the triangle's plane [m].
    centre: V3,
    /// Bounding disc radius, padded against rounding [m].
    radius: f64,
}

impl BinIndex {
    /// Cells overlapping the box `lo..hi` (inclusive ranges), or `None` outside the grid.
    fn cell_range(&self, lo: &V3, hi: &V3) -> Option<([usize; 3], [usize; 3])> {
        let mut first = [0; 3];
        let mut last = [0; 3];
        for k in 0..3 {
            // Unfloored: the casts of the non-negative values floor them.
            let l = (lo[k] - self.origin[k]) / self.cell;
            let u = (hi[k] - self.origin[k]) / self.cell;
            if u < 0.0 || l >= self.dims[k] as f64 {
                return None;
            }
            first[k] = l.max(0.0) as usize;
            last[k] = (u as usize).min(self.dims[k] - 1);
        }
        Some((first, last))
    }

    /// Whether the box `lo..hi` meets the box of the triangles of `cell`.
    fn cell_meets(&self, cell: usize, lo: &V3, hi: &V3) -> bool {
        let (clo, chi) = &self.cell_boxes[cell];
        (0..3).all(|k| lo[k] <= chi[k] && hi[k] >= clo[k])
    }

    /// Calls `f` with the id of every cell of the range.
    fn for_cells(&self, (first, last): ([usize; 3], [usize; 3]), mut f: impl FnMut(usize)) {
        for z in first[2]..=last[2] {
            for y in first[1]..=last[1] {
                for x in first[0]..=last[0] {
                    f(x + self.dims[0] * (y + self.dims[1] * z));
                }
            }
        }
    }

    /// Bounding box of a triangle, padded against rounding.
    fn triangle_box(&self, vertices: &[V3], tri: &[u32; 3]) -> (V3, V3) {
        let [a, b, c] = tri.map(|i| vertices[i as usize]);
        let pad = V3::repeat(BIN_PAD * self.cell);
        (a.inf(&b).inf(&c) - pad, a.sup(&b).sup(&c) + pad)
    }

    /// Chooses the grid for the current positions and registers the triangles.
    fn rebuild(&mut self, vertices: &[V3], triangles: &[[u32; 3]]) {
        let first = vertices[triangles[0][0] as usize];
        let (mut lo, mut hi) = (first, first);
        let mut extent = 0.0;
        for tri in triangles {
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            let (tlo, thi) = (a.inf(&b).inf(&c), a.sup(&b).sup(&c));
            extent += (thi - tlo).max();
            lo = lo.inf(&tlo);
            hi = hi.sup(&thi);
        }
        self.cell = if self.query_radius > 0.0 {
            self.query_radius
        } else {
            extent / triangles.len() as f64
        };
        let cap = CELLS_PER_TRIANGLE * triangles.len();
        loop {
            // Beyond the padded triangle boxes, so that none falls off the grid.
            let margin = V3::repeat(2.0 * BIN_PAD * self.cell);
            let size = hi - lo + 2.0 * margin;
            self.dims = [0, 1, 2].map(|k| ((size[k] / self.cell).ceil() as usize).max(1));
            if self.dims.iter().product::<usize>() <= cap {
                self.origin = lo - margin;
                break;
            }
            self.cell *= 1.5;
        }
        let cells = self.dims.iter().product();
        self.near.clear();
        let mut first_cells = Vec::with_capacity(triangles.len());
        for tri in triangles {
            let (blo, bhi) = self.triangle_box(vertices, tri);
            first_cells.push(
                self.cell_range(&blo, &bhi)
                    .map_or([usize::MAX; 3], |(f, _)| f),
            );
            let (centre, radius) = bounding_disc(tri.map(|i| vertices[i as usize]));
            self.near.push(NearTest { centre, radius });
        }
        let mut bins = std::mem::take(&mut self.bins);
        bins.rebuild(cells, triangles.len(), |t, emit| {
            let (blo, bhi) = self.triangle_box(vertices, &triangles[t]);
            if let Some(range) = self.cell_range(&blo, &bhi) {
                self.for_cells(range, &mut *emit);
            }
        });
        let mut cell_boxes = std::mem::take(&mut self.cell_boxes);
        cell_boxes.clear();
        cell_boxes.resize(
            cells,
            (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY)),
        );
        for tri in triangles {
            let (blo, bhi) = self.triangle_box(vertices, tri);
            if let Some(range) = self.cell_range(&blo, &bhi) {
                self.for_cells(range, |cell| {
                    let (lo, hi) = &mut cell_boxes[cell];
                    *lo = lo.inf(&blo);
                    *hi = hi.sup(&bhi);
                });
            }
        }
        self.cell_boxes = cell_boxes;
        let mut flags = std::mem::take(&mut self.first);
        flags.clear();
        flags.resize(bins.items.len(), 0);
        let dims = self.dims;
        self.for_cells(([0; 3], dims.map(|d| d - 1)), |cell| {
            let coords = [
                cell % dims[0],
                (cell / dims[0]) % dims[1],
                cell / (dims[0] * dims[1]),
            ];
            let span = bins.start[cell] as usize..bins.start[cell + 1] as usize;
            for (flag, &t) in flags[span.clone()].iter_mut().zip(&bins.items[span]) {
                let f = first_cells[t as usize];
                *flag = (0..3).map(|k| ((coords[k] == f[k]) as u8) << k).sum();
            }
        });
        self.first = flags;
        self.bins = bins;
    }
}

/// Smallest disc around a triangle: centre (in its plane) and radius [m], padded against
/// rounding so that every vertex lies inside.
fn bounding_disc([a, b, c]: [V3; 3]) -> (V3, f64) {
    let (ab, bc, ca) = (
        (b - a).norm_squared(),
        (c - b).norm_squared(),
        (a - c).norm_squared(),
    );
    // The longest edge and the opposite vertex.
    let (p, q, o) = if ab >= bc && ab >= ca {
        (a, b, c)
    } else if bc >= ca {
        (b, c, a)
    } else {
        (c, a, b)
    };
    let mid = 0.5 * (p + q);
    let centre = if (o - mid).norm_squared() <= 0.25 * (q - p).norm_squared() {
        mid
    } else {
        // Acute: the circumcentre.
        let (u, w) = (b - a, c - a);
        let n = u.cross(&w);
        a + (n.cross(&u) * w.norm_squared() + w.cross(&n) * u.norm_squared())
            / (2.0 * n.norm_squared())
    };
    let radius = [a, b, c]
        .iter()
        .map(|x| (x - centre).norm())
        .fold(0.0, f64::max);
    let scale = centre.abs().max() + radius;
    (centre, radius * (1.0 + DISC_PAD) + 1e-12 * scale)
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

    /// Moves the vertices to `positions` [m] (a deforming surface), recomputing normals, areas
    /// and the index. On error (wrong length, a degenerate triangle) the mesh is unchanged.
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

    /// Triangles sharing the feature of `contact`: its triangle for a face, the edge's
    /// triangles for an edge, the vertex's triangles for a vertex (ascending).
    pub fn owners<'a>(&'a self, contact: &'a MeshContact) -> &'a [u32] {
        self.feature_owners(contact.triangle as usize, contact.feature)
            .unwrap_or(std::slice::from_ref(&contact.triangle))
    }

    /// Owners of an edge or vertex feature of triangle `t`; `None` for a face.
    fn feature_owners(&self, t: usize, feature: Feature) -> Option<&[u32]> {
        match feature {
            Feature::Face => None,
            Feature::Edge(k) => Some(
                self.edge_owners
                    .row(self.triangle_edges[t][k as usize] as usize),
            ),
            Feature::Vertex(k) => Some(
                self.vertex_owners
                    .row(self.triangles[t][k as usize] as usize),
            ),
        }
    }

    /// Writes into `out`, ascending and once each, the triangles that may lie within `radius`
    /// [m] of `center` [m] (all that do, and a few more).
    pub fn candidates(&self, center: &V3, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let half = V3::repeat(radius);
        let (lo, hi) = (center - half, center + half);
        let Some(range) = self.index.cell_range(&lo, &hi) else {
            return;
        };
        self.index.for_cells(range, |cell| {
            if self.index.cell_meets(cell, &lo, &hi) {
                out.extend_from_slice(self.index.bins.row(cell))
            }
        });
        if range.0 != range.1 {
            out.sort_unstable();
            out.dedup();
        }
    }

    /// Whether a sphere (`center` [m], `radius` [m]) penetrates the surface: some triangle
    /// lies closer than `radius` to the centre. `scratch` holds the candidate triangles.
    pub fn overlaps_sphere(&self, center: &V3, radius: f64, scratch: &mut Vec<u32>) -> bool {
        self.candidates(center, radius, scratch);
        scratch.iter().any(|&k| {
            let [a, b, c] = self.triangles[k as usize].map(|i| self.vertices[i as usize]);
            let (q, _, _) = closest_point_on_triangle(center, &a, &b, &c);
            (q - center).norm() < radius
        })
    }

    /// Writes into `out` the contacts of a sphere (`center` [m], `radius` [m]) with the surface
    /// whose overlap exceeds `−reach` [m], one per touched feature (module docs). `scratch`
    /// holds the candidate triangles (ascending; the index's candidates less those whose
    /// bounding disc and plane keep them beyond `radius + reach`); neither allocates once grown.
    pub fn sphere_contacts(
        &self,
        center: &V3,
        radius: f64,
        reach: f64,
        scratch: &mut Vec<u32>,
        out: &mut Vec<MeshContact>,
    ) {
        self.near_candidates(center, radius + reach, scratch);
        self.contacts_among(center, radius, reach, scratch, out);
    }

    /// [`TriangleMesh::candidates`] less the triangles that certainly lie farther than
    /// `radius` [m] from `center` [m], ascending and once each.
    fn near_candidates(&self, center: &V3, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let half = V3::repeat(radius);
        let index = &self.index;
        let (box_lo, box_hi) = (center - half, center + half);
        let Some((lo, hi)) = index.cell_range(&box_lo, &box_hi) else {
            return;
        };
        let q = radius * (1.0 + DISC_PAD);
        let q2 = q * q;
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    let cell = x + index.dims[0] * (y + index.dims[1] * z);
                    if !index.cell_meets(cell, &box_lo, &box_hi) {
                        continue;
                    }
                    // A triangle is met in every cell it shares with the query; take it in the
                    // first, max(its first cell, the query's first cell) per axis: where the
                    // cell is not the query's first, it must be the triangle's.
                    let need =
                        (x != lo[0]) as u8 | ((y != lo[1]) as u8) << 1 | ((z != lo[2]) as u8) << 2;
                    let span = index.bins.start[cell] as usize..index.bins.start[cell + 1] as usize;
                    for (&t, &first) in index.bins.items[span.clone()]
                        .iter()
                        .zip(&index.first[span])
                    {
                        if first & need != need {
                            continue;
                        }
                        let near = &index.near[t as usize];
                        // The triangle lies in the ball around its disc centre.
                        let (d, r_disc) = (center - near.centre, near.radius);
                        let d2 = d.norm_squared();
                        if d2 > (q + r_disc) * (q + r_disc) {
                            continue;
                        }
                        // Distance² to the triangle ≥ (height over its plane)² + (in-plane
                        // distance to its bounding disc)².
                        let n = self.normals[t as usize];
                        let h = n.dot(&d);
                        let h2 = h * h;
                        if h2 > q2 {
                            continue;
                        }
                        let gap = (d - h * n).norm() - r_disc;
                        if gap > 0.0 && h2 + gap * gap > q2 {
                            continue;
                        }
                        out.push(t);
                    }
                }
            }
        }
        if out.len() > 1 {
            out.sort_unstable();
        }
    }

    /// [`TriangleMesh::sphere_contacts`] over the given candidate triangles.
    fn contacts_among(
        &self,
        center: &V3,
        radius: f64,
        reach: f64,
        candidates: &[u32],
        out: &mut Vec<MeshContact>,
    ) {
        out.clear();
        let tol = SAME_POINT * radius;
        for &t in candidates {
            let (point, barycentric, feature) = self.closest_point(center, t as usize);
            let offset = center - point;
            let distance = offset.norm();
            if radius - distance <= -reach
                || !self.is_local_minimum(center, t, feature, &point, tol)
            {
                continue;
            }
            let n = self.normals[t as usize];
            let normal = if feature == Feature::Face || distance <= tol {
                if offset.dot(&n) < 0.0 {
                    -n
                } else {
                    n
                }
            } else {
                offset / distance
            };
            let contact = MeshContact {
                overlap: radius - distance,
                normal,
                point,
                triangle: t,
                barycentric,
                feature,
            };
            let same_point = |c: &MeshContact| (c.point - point).norm() <= tol;
            let coplanar = |c: &MeshContact| c.normal.dot(&normal) >= self.coplanar_cos;
            match out.iter_mut().find(|c| same_point(c) || coplanar(c)) {
                // rule 3 at one point, rule 4 (the deeper) between nearly coplanar patches
                Some(c) if same_point(c) && contact.supersedes(c) => *c = contact,
                Some(c) if !same_point(c) && contact.overlap > c.overlap => *c = contact,
                Some(_) => {}
                None => out.push(contact),
            }
        }
    }

    fn closest_point(&self, p: &V3, t: usize) -> (V3, [f64; 3], Feature) {
        let [a, b, c] = self.triangles[t].map(|i| &self.vertices[i as usize]);
        closest_point_on_triangle(p, a, b, c)
    }

    /// Rule 2 of the module docs: a face point always counts; an edge or vertex point only if
    /// every triangle sharing the feature has its closest point there too.
    /// `tol` [m] is the same-point tolerance.
    fn is_local_minimum(
        &self,
        center: &V3,
        t: u32,
        feature: Feature,
        point: &V3,
        tol: f64,
    ) -> bool {
        self.feature_owners(t as usize, feature)
            .is_none_or(|owners| {
                owners.iter().all(|&o| {
                    o == t || (self.closest_point(center, o as usize).0 - point).norm() <= tol
                })
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    fn v(x: f64, y: f64, z: f64) -> V3 {
        V3::new(x, y, z)
    }

    /// xorshift64*, uniform in [0, 1).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn contacts(mesh: &TriangleMesh, c: V3, r: f64, reach: f64) -> Vec<MeshContact> {
        let (mut scratch, mut out) = (Vec::new(), Vec::new());
        mesh.sphere_contacts(&c, r, reach, &mut scratch, &mut out);
        out
    }

    /// Unit square in z = 0, diagonal 0–2.
    fn square() -> TriangleMesh {
        let verts = vec![v(0., 0., 0.), v(1., 0., 0.), v(1., 1., 0.), v(0., 1., 0.)];
        TriangleMesh::try_new(verts, vec![[0, 1, 2], [0, 2, 3]]).unwrap()
    }

    /// `n × n` squares of side `1/n` in z = 0, interior vertices jittered in the plane.
    fn floor(n: usize, jitter: f64, rng: &mut Rng) -> TriangleMesh {
        let h = 1.0 / n as f64;
        let mut verts = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let interior = i > 0 && i < n && j > 0 && j < n;
                let (dx, dy) = if interior {
                    (
                        jitter * h * (rng.next() - 0.5),
                        jitter * h * (rng.next() - 0.5),
                    )
                } else {
                    (0.0, 0.0)
                };
                verts.push(v(i as f64 * h + dx, j as f64 * h + dy, 0.0));
            }
        }
        let id = |i: usize, j: usize| (i + (n + 1) * j) as u32;
        let mut tris = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if (i + j) % 2 == 0 {
                    tris.extend([[a, b, c], [a, c, d]]);
                } else {
                    tris.extend([[a, b, d], [b, c, d]]);
                }
            }
        }
        TriangleMesh::try_new(verts, tris).unwrap()
    }

    fn unit_cube() -> TriangleMesh {
        let verts: Vec<V3> = (0..8)
            .map(|i| v((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let tris = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        TriangleMesh::try_new(verts, tris).unwrap()
    }

    #[test]
    fn closest_point_regions() {
        let (a, b, c) = (v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.));
        let cases = [
            (
                v(-1., -1., 1.),
                v(0., 0., 0.),
                [1., 0., 0.],
                Feature::Vertex(0),
            ),
            (
                v(2., -1., 0.),
                v(1., 0., 0.),
                [0., 1., 0.],
                Feature::Vertex(1),
            ),
            (
                v(-1., 2., 5.),
                v(0., 1., 0.),
                [0., 0., 1.],
                Feature::Vertex(2),
            ),
            (
                v(0.5, -1., 3.),
                v(0.5, 0., 0.),
                [0.5, 0.5, 0.],
                Feature::Edge(0),
            ),
            (
                v(1., 1., 0.),
                v(0.5, 0.5, 0.),
                [0., 0.5, 0.5],
                Feature::Edge(1),
            ),
            (
                v(-1., 0.25, 2.),
                v(0., 0.25, 0.),
                [0.75, 0., 0.25],
                Feature::Edge(2),
            ),
            (
                v(0.25, 0.25, -2.),
                v(0.25, 0.25, 0.),
                [0.5, 0.25, 0.25],
                Feature::Face,
            ),
        ];
        for (p, q, bary, feature) in cases {
            let (got, got_bary, got_feature) = closest_point_on_triangle(&p, &a, &b, &c);
            assert!((got - q).norm() < 1e-15, "{p:?}: {got:?}");
            assert_eq!(got_feature, feature, "{p:?}");
            for k in 0..3 {
                assert!((got_bary[k] - bary[k]).abs() < 1e-15, "{p:?}: {got_bary:?}");
            }
        }
    }

    #[test]
    fn rejects_bad_meshes() {
        let verts = vec![v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.), v(2., 0., 0.)];
        assert_eq!(
            TriangleMesh::try_new(verts.clone(), vec![[0, 1, 2], [0, 1, 7]]).unwrap_err(),
            MeshError::IndexOutOfRange {
                triangle: 1,
                index: 7,
                vertices: 4
            }
        );
        let err = TriangleMesh::try_new(verts.clone(), vec![[0, 1, 2], [0, 1, 3]]).unwrap_err();
        assert!(
            matches!(err, MeshError::Degenerate { triangle: 1, .. }),
            "{err}"
        );
        let err = TriangleMesh::try_new(verts.clone(), vec![[0, 2, 2]]).unwrap_err();
        assert!(
            matches!(err, MeshError::Degenerate { triangle: 0, .. }),
            "{err}"
        );
        assert_eq!(
            TriangleMesh::try_new(verts, vec![]).unwrap_err(),
            MeshError::Empty
        );
        let mut mesh = square();
        let moved = [v(0., 0., 0.), v(1., 0., 0.), v(2., 0., 0.), v(0., 1., 0.)];
        let err = mesh.set_vertex_positions(&moved).unwrap_err();
        assert!(
            matches!(err, MeshError::Degenerate { triangle: 0, .. }),
            "{err}"
        );
        assert_eq!(mesh.vertices()[2], v(1., 1., 0.));
        assert_eq!(mesh.normals()[0], v(0., 0., 1.));
        assert_eq!(
            mesh.set_vertex_velocities(&[V3::zeros()]).unwrap_err(),
            MeshError::LengthMismatch {
                expected: 4,
                got: 1
            }
        );
    }

    #[test]
    fn square_floor_gives_one_contact_on_diagonal_corner_and_face() {
        let mesh = square();
        let (r, h) = (0.1, 0.093);
        let spots = [
            (v(0.5, 0.5, h), Feature::Edge(2), vec![0, 1]),
            (v(0.0, 0.0, h), Feature::Vertex(0), vec![0, 1]),
            (v(1.0, 1.0, h), Feature::Vertex(2), vec![0, 1]),
            (v(2. / 3., 1. / 3., h), Feature::Face, vec![0]),
            (v(0.3, 0.3, -h), Feature::Edge(2), vec![0, 1]),
        ];
        for (c, feature, owners) in spots {
            let found = contacts(&mesh, c, r, 0.0);
            assert_eq!(found.len(), 1, "{c:?}: {found:?}");
            let k = found[0];
            assert!((k.overlap - (r - h)).abs() < 1e-12, "{c:?}: {k:?}");
            assert!((k.normal - v(0., 0., c.z.signum())).norm() < 1e-12, "{c:?}");
            assert!((k.point - v(c.x, c.y, 0.0)).norm() < 1e-12, "{c:?}");
            assert_eq!(k.feature, feature, "{c:?}");
            assert_eq!(mesh.owners(&k), &owners[..], "{c:?}");
        }
        // Within reach but not touching; beyond reach.
        assert_eq!(contacts(&mesh, v(0.5, 0.5, 0.12), r, 0.03).len(), 1);
        assert!(contacts(&mesh, v(0.5, 0.5, 0.12), r, 0.01).is_empty());
    }

    #[test]
    fn rolling_across_a_jittered_floor_has_one_plane_contact() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut mesh = floor(20, 0.6, &mut rng);
        assert_eq!(mesh.triangle_count(), 800);
        let (r, reach) = (0.03, 0.004);
        mesh.build_index(r + reach);
        let (mut scratch, mut out) = (Vec::new(), Vec::new());
        let steps = 20_000;
        let mut features = [0usize; 3];
        let (mut crossings, mut last) = (0usize, u32::MAX);
        for s in 0..=steps {
            let f = s as f64 / steps as f64;
            let h = 0.0285 + 0.001 * (7.0 * f).sin();
            let c = v(0.07 + 0.86 * f, 0.11 + 0.8 * f * f, h);
            mesh.sphere_contacts(&c, r, reach, &mut scratch, &mut out);
            assert_eq!(out.len(), 1, "step {s} {c:?}: {out:?}");
            let k = out[0];
            assert!((k.overlap - (r - h)).abs() < 1e-12, "step {s}: {k:?}");
            assert!((k.normal - v(0., 0., 1.)).norm() < 1e-12, "step {s}: {k:?}");
            assert!(
                (k.point - v(c.x, c.y, 0.)).norm() < 1e-12,
                "step {s}: {k:?}"
            );
            features[k.feature.dimension() as usize] += 1;
            crossings += (k.triangle != last) as usize;
            last = k.triangle;
        }
        assert!(crossings > 40, "{crossings}");
        // Exactly over a vertex and an edge, where every owner reports the same point.
        let vtx = mesh.vertices()[5 + 21 * 7];
        let edge = 0.5 * (mesh.vertices()[5 + 21 * 7] + mesh.vertices()[6 + 21 * 7]);
        for p in [vtx, edge] {
            let c = p + v(0., 0., 0.02);
            mesh.sphere_contacts(&c, r, reach, &mut scratch, &mut out);
            assert_eq!(out.len(), 1, "{out:?}");
            assert!((out[0].overlap - 0.01).abs() < 1e-12);
            assert!(out[0].feature != Feature::Face, "{out:?}");
            features[out[0].feature.dimension() as usize] += 1;
        }
        println!(
            "rolling: {steps} steps, {crossings} triangles visited, contacts by feature \
             [vertex, edge, face] = {features:?}"
        );
    }

    #[test]
    fn concave_corner_gives_two_contacts() {
        // Floor z = 0 and wall x = 0 sharing the edge x = z = 0.
        let verts = vec![
            v(0., 0., 0.),
            v(1., 0., 0.),
            v(1., 1., 0.),
            v(0., 1., 0.),
            v(0., 0., 1.),
            v(0., 1., 1.),
        ];
        let tris = vec![[0, 1, 2], [0, 2, 3], [0, 3, 5], [0, 5, 4]];
        let mesh = TriangleMesh::try_new(verts, tris).unwrap();
        let (r, h) = (0.1, 0.08);
        let found = contacts(&mesh, v(h, 0.5, h), r, 0.0);
        assert_eq!(found.len(), 2, "{found:?}");
        let mut normals: Vec<V3> = found.iter().map(|k| k.normal).collect();
        normals.sort_by(|a, b| a.x.total_cmp(&b.x));
        assert!((normals[0] - v(0., 0., 1.)).norm() < 1e-12);
        assert!((normals[1] - v(1., 0., 0.)).norm() < 1e-12);
        for k in &found {
            assert!((k.overlap - (r - h)).abs() < 1e-12, "{k:?}");
            assert_eq!(k.feature, Feature::Face);
        }
        // Far from the wall, only the floor.
        assert_eq!(contacts(&mesh, v(0.5, 0.5, h), r, 0.0).len(), 1);
    }

    #[test]
    fn shallow_concave_fold_gives_the_deeper_contact() {
        // Two facets folded up by ±5° about the y axis (a drum seen from inside).
        let t = 5f64.to_radians();
        let verts = vec![
            v(0., 0., 0.),
            v(0., 1., 0.),
            v(t.cos(), 0., t.sin()),
            v(t.cos(), 1., t.sin()),
            v(-t.cos(), 0., t.sin()),
            v(-t.cos(), 1., t.sin()),
        ];
        let tris = vec![[0, 2, 3], [0, 3, 1], [0, 1, 5], [0, 5, 4]];
        let mut mesh = TriangleMesh::try_new(verts, tris).unwrap();
        let r = 0.1;
        let plane = |c: V3, sign: f64| (c - v(0., 0., 0.)).dot(&v(-sign * t.sin(), 0., t.cos()));
        let mut previous: Option<f64> = None;
        for k in 0..=200 {
            let c = v(-0.05 + 0.1 * k as f64 / 200.0, 0.5, 0.09);
            let found = contacts(&mesh, c, r, 0.0);
            assert_eq!(found.len(), 1, "{c:?}: {found:?}");
            let expected = r - plane(c, 1.0).min(plane(c, -1.0));
            assert!(
                (found[0].overlap - expected).abs() < 1e-12,
                "{c:?}: {found:?}"
            );
            if let Some(p) = previous {
                assert!((found[0].overlap - p).abs() < 1e-4, "jump at {c:?}");
            }
            previous = Some(found[0].overlap);
        }
        mesh.set_coplanar_angle(0.0);
        assert_eq!(contacts(&mesh, v(0., 0.5, 0.09), r, 0.0).len(), 2);
    }

    #[test]
    fn nearly_flat_saddle_gives_one_contact() {
        // Four triangles around a vertex, the outer vertices alternately raised and lowered by
        // 1 % of their distance: a saddle (convex ridges along x, concave valleys along y)
        // whose face normals differ by 1.6°, far below the coplanar angle. A sphere anywhere
        // over it presses on one surface patch, as on a plane; two contacts (an edge or vertex
        // on a ridge and a face beside it) would count its overlap twice.
        let e = 0.01;
        let verts = vec![
            v(0., 0., 0.),
            v(1., 0., e),
            v(0., 1., -e),
            v(-1., 0., e),
            v(0., -1., -e),
        ];
        let tris = vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]];
        let mesh = TriangleMesh::try_new(verts, tris).unwrap();
        let r = 0.1;
        let mut counts = [0usize; 3];
        for i in 0..=40 {
            for j in 0..=40 {
                let (x, y) = (-0.2 + 0.01 * i as f64, -0.2 + 0.01 * j as f64);
                let found = contacts(&mesh, v(x, y, 0.095), r, 0.0);
                counts[found.len().min(2)] += 1;
            }
        }
        assert_eq!(counts, [0, 41 * 41, 0], "spheres with [0, 1, ≥ 2] contacts");
    }

    #[test]
    fn convex_box_edge_and_corner_give_one_contact() {
        let mesh = unit_cube();
        let (r, a) = (0.3, 0.1);
        let s = 2f64.sqrt();
        let spots = [
            (v(1. + a, 0.5, 1. + a), a * s, v(1., 0., 1.) / s),
            (v(1. + a, 0.37, 1. + a), a * s, v(1., 0., 1.) / s),
            (
                v(1. + a, 1. + a, 1. + a),
                a * 3f64.sqrt(),
                v(1., 1., 1.) / 3f64.sqrt(),
            ),
            (v(0.9, 0.6, 1. + a), a, v(0., 0., 1.)),
            (v(0.5, -a, 0.5), a, v(0., -1., 0.)),
        ];
        for (c, d, n) in spots {
            let found = contacts(&mesh, c, r, 0.0);
            assert_eq!(found.len(), 1, "{c:?}: {found:?}");
            assert!(
                (found[0].overlap - (r - d)).abs() < 1e-12,
                "{c:?}: {found:?}"
            );
            assert!((found[0].normal - n).norm() < 1e-12, "{c:?}: {found:?}");
        }
        let edge = contacts(&mesh, v(1. + a, 0.5, 1. + a), r, 0.0)[0];
        assert_eq!(mesh.owners(&edge).len(), 2);
        let corner = contacts(&mesh, v(1. + a, 1. + a, 1. + a), r, 0.0)[0];
        assert!(matches!(corner.feature, Feature::Vertex(_)));
        assert!(mesh.owners(&corner).len() >= 3);
    }

    /// A bumpy height field of `2 nx ny` triangles over [0, 2] × [0, 1].
    fn bumpy(nx: usize, ny: usize) -> TriangleMesh {
        let mut verts = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                let (x, y) = (2.0 * i as f64 / nx as f64, j as f64 / ny as f64);
                verts.push(v(x, y, 0.05 * (9.0 * x).sin() * (7.0 * y).cos()));
            }
        }
        let id = |i: usize, j: usize| (i + (nx + 1) * j) as u32;
        let tris = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .flat_map(|(i, j)| {
                [
                    [id(i, j), id(i + 1, j), id(i + 1, j + 1)],
                    [id(i, j), id(i + 1, j + 1), id(i, j + 1)],
                ]
            })
            .collect();
        TriangleMesh::try_new(verts, tris).unwrap()
    }

    #[test]
    fn index_matches_brute_force() {
        let mut mesh = bumpy(100, 50);
        assert_eq!(mesh.triangle_count(), 10_000);
        let (r_max, reach) = (0.02, 0.002);
        let all: Vec<u32> = (0..mesh.triangle_count() as u32).collect();
        let mut rng = Rng(12345);
        let (mut scratch, mut indexed, mut brute) = (Vec::new(), Vec::new(), Vec::new());
        for radius in [r_max + reach, 0.0] {
            mesh.build_index(radius);
            let (mut tested, mut touching, queries) = (0usize, 0usize, 10_000);
            let (mut t_index, mut t_brute) = (Duration::ZERO, Duration::ZERO);
            for _ in 0..queries {
                let c = v(
                    2.2 * rng.next() - 0.1,
                    1.2 * rng.next() - 0.1,
                    0.14 * rng.next() - 0.07,
                );
                let r = r_max * (0.25 + 0.75 * rng.next());
                let start = Instant::now();
                mesh.sphere_contacts(&c, r, reach, &mut scratch, &mut indexed);
                t_index += start.elapsed();
                tested += scratch.len();
                assert!(scratch.windows(2).all(|w| w[0] < w[1]));
                let start = Instant::now();
                mesh.contacts_among(&c, r, reach, &all, &mut brute);
                t_brute += start.elapsed();
                assert_eq!(indexed, brute, "{c:?} {r}");
                touching += !indexed.is_empty() as usize;
            }
            println!(
                "index radius {radius}: cell {:.4} m, dims {:?}, mean triangles tested {:.2} \
                 of 10000, {touching} of {queries} queries touching; {:.3} µs per query \
                 (brute force {:.1} µs)",
                mesh.index.cell,
                mesh.index.dims,
                tested as f64 / queries as f64,
                t_index.as_secs_f64() * 1e6 / queries as f64,
                t_brute.as_secs_f64() * 1e6 / queries as f64,
            );
            assert!(tested < 40 * queries);
        }
    }

    #[test]
    fn moving_the_mesh_moves_the_contacts() {
        let mut mesh = square();
        mesh.build_index(0.2);
        let (r, h) = (0.1, 0.06);
        let c = v(0.3, 0.6, h);
        let before = contacts(&mesh, c, r, 0.0)[0];
        let dx = v(0.3, -0.2, 0.5);
        mesh.translate(&dx);
        assert!(contacts(&mesh, c, r, 0.0).is_empty());
        let moved = contacts(&mesh, c + dx, r, 0.0);
        assert_eq!(moved.len(), 1);
        assert!((moved[0].point - (before.point + dx)).norm() < 1e-12);
        assert!((moved[0].overlap - before.overlap).abs() < 1e-12);
        // A quarter turn about the x axis through dx: the floor becomes the plane y = dx.y.
        mesh.rotate_about_axis(&dx, &v(2., 0., 0.), std::f64::consts::FRAC_PI_2);
        assert!((mesh.normals()[0] - v(0., -1., 0.)).norm() < 1e-12);
        let rot = contacts(&mesh, dx + v(0.3, -h, 0.6), r, 0.0);
        assert_eq!(rot.len(), 1, "{rot:?}");
        assert!((rot[0].overlap - (r - h)).abs() < 1e-12);
        assert!((rot[0].normal - v(0., -1., 0.)).norm() < 1e-12);
        assert!((rot[0].point - (dx + v(0.3, 0., 0.6))).norm() < 1e-12);
        assert!(contacts(&mesh, c, r, 0.0).is_empty());
        // Deforming: lift one corner.
        let mut lifted = mesh.vertices().to_vec();
        lifted[1] -= v(0., 0.5, 0.);
        mesh.set_vertex_positions(&lifted).unwrap();
        assert!((mesh.areas()[0] - 0.5 * 1.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn surface_velocity_is_interpolated_and_tangential() {
        let mut mesh = square();
        let vel = [v(1., 0., 0.), v(2., 0., 1.), v(3., 0., 0.), v(0., 0., 0.)];
        mesh.set_vertex_velocities(&vel).unwrap();
        let got = mesh.velocity_at(0, &[0.5, 0.25, 0.25]);
        assert!((got - v(1.75, 0., 0.25)).norm() < 1e-15);
        mesh.set_surface_velocity(v(0., 2., 5.));
        let got = mesh.velocity_at(0, &[0.5, 0.25, 0.25]);
        assert!((got - v(1.75, 2., 0.25)).norm() < 1e-15);
    }
}
