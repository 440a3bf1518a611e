//! The uniform bin index of a mesh and the candidate queries of [`TriangleMesh`].
use super::{Csr, TriangleMesh};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Bin cells allowed per triangle; coarser cells are used beyond that.
const CELLS_PER_TRIANGLE: usize = 8;
/// Relative padding of the bin boxes against rounding [fraction of the cell size].
const BIN_PAD: f64 = 1e-9;
/// Slack of a driven mesh's index [fraction of the cell size]: each triangle is registered
/// with its box grown by it, so that the index stays valid until a vertex has travelled that
/// far from where it was at the last build.
pub(super) const DRIVEN_SLACK: f64 = 0.25;
/// Relative padding of the bounding-disc rejection of [`TriangleMesh::sphere_contacts`]
/// against rounding (far above it, far below any distance that matters).
const DISC_PAD: f64 = 1e-9;

/// Uniform cubic bins; each triangle is registered in every cell its bounding box overlaps, and
/// a query visits the cells its box overlaps.
#[derive(Debug, Clone)]
pub(super) struct BinIndex {
    /// Query radius the cells are sized for (0: the mean triangle extent) [m].
    pub(super) query_radius: f64,
    pub(super) origin: V3,
    pub(super) cell: f64,
    pub(super) dims: [usize; 3],
    pub(super) bins: Csr,
    /// Per item of `bins`: bit k is set if the cell's coordinate k is the first the item's
    /// triangle is registered in. A query takes a triangle only in the first of its cells the
    /// query range covers, so it meets each once without sorting and merging.
    pub(super) first: Vec<u8>,
    /// Per triangle, what a query needs before the closest point.
    pub(super) near: Vec<NearTest>,
    /// Per cell, the union of the padded boxes of its triangles (empty: inverted): a query box
    /// that misses it skips the cell (a flat floor fills only a sliver of its cells).
    pub(super) cell_boxes: Vec<(V3, V3)>,
    /// Slack of the registered boxes [fraction of the cell size]: 0 for a mesh that moves
    /// only rigidly or not at all, [`DRIVEN_SLACK`] once it is driven vertex by vertex.
    pub(super) slack_fraction: f64,
    /// The vertex positions at the last build [m] (driven meshes).
    pub(super) anchor: Vec<V3>,
}

/// Per-triangle data of the cheap tests of [`TriangleMesh::sphere_contacts`], for the
/// triangle as it was at the last build (a driven triangle has since moved by at most the
/// slack, which the tests add to the query radius).
#[derive(Debug, Clone, Copy)]
pub(super) struct NearTest {
    /// Bounding disc: centre in the triangle's plane [m].
    centre: V3,
    /// Bounding disc radius, padded against rounding [m].
    radius: f64,
    /// Unit normal of the triangle's plane.
    normal: V3,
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

    /// The slack of the registered boxes [m].
    fn slack(&self) -> f64 {
        self.slack_fraction * self.cell
    }

    /// Bounding box of a triangle, padded against rounding and by the slack.
    fn triangle_box(&self, vertices: &[V3], tri: &[u32; 3]) -> (V3, V3) {
        let [a, b, c] = tri.map(|i| vertices[i as usize]);
        let pad = V3::repeat(BIN_PAD * self.cell + self.slack());
        (a.inf(&b).inf(&c) - pad, a.sup(&b).sup(&c) + pad)
    }

    /// Whether the index still holds for `vertices`: every one within the slack of where it
    /// was at the last build (never for an index without slack). Every point of a triangle
    /// has then moved by at most the slack too.
    pub(super) fn holds_for(&self, vertices: &[V3]) -> bool {
        let slack = self.slack();
        slack > 0.0
            && self.anchor.len() == vertices.len()
            && vertices
                .iter()
                .zip(&self.anchor)
                .all(|(v, a)| (v - a).norm() <= slack)
    }

    /// Chooses the grid for the current positions and registers the triangles.
    pub(super) fn rebuild(&mut self, vertices: &[V3], triangles: &[[u32; 3]]) {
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
            let margin = V3::repeat(2.0 * BIN_PAD * self.cell + self.slack());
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
            let corners = tri.map(|i| vertices[i as usize]);
            let (centre, radius) = bounding_disc(corners);
            let [a, b, c] = corners;
            let normal = (b - a).cross(&(c - a)).normalize();
            self.near.push(NearTest {
                centre,
                radius,
                normal,
            });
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
        if self.slack_fraction > 0.0 {
            self.anchor.clear();
            self.anchor.extend_from_slice(vertices);
        }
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

impl TriangleMesh {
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
    /// [`TriangleMesh::candidates`] less the triangles that certainly lie farther than
    /// `radius` [m] from `center` [m], ascending and once each.
    pub(super) fn near_candidates(&self, center: &V3, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let half = V3::repeat(radius);
        let index = &self.index;
        let (box_lo, box_hi) = (center - half, center + half);
        let Some((lo, hi)) = index.cell_range(&box_lo, &box_hi) else {
            return;
        };
        // the triangles as they were at the build, within the slack of where they are
        let q = radius * (1.0 + DISC_PAD) + index.slack();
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
                        let n = near.normal;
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
}
