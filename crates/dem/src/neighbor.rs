//! Cell-grid neighbour search with a Verlet skin.
//!
//! At every rebuild the particles are sorted by cell, with the longest axis of the grid as the
//! slowest index. Cells are at least one cutoff wide, so a pair (i, j > i) of the half list
//! lies in one cell layer ("slab") or in two adjacent ones. The force loop exploits this: it
//! processes even slabs in parallel, then odd slabs, each writing only to its own slab and the
//! next one, so that forces are summed in a fixed order whatever the thread count.
//!
//! Contact history (tangential springs) is carried across rebuilds: every pair whose history
//! is not the default moves, in place, to the slot of the same pair in the new list.
//!
//! Each row is split into a near tier, the pairs closer than r_i + r_j + `near_skin` (an
//! eighth of the skin) at the rebuild or the last split or holding a history, and the rest.
//! While no particle has moved far enough to bring a pair of the rest within reach, the force
//! loop scans the near tiers alone (in a resting bed about two thirds of the list), and only
//! they have history slots: no pair of the rest can touch, so that it needs none. Both tiers
//! keep their pairs in ascending j, so that the pairs the force loop meets come in the same
//! order either way. When the particles move too fast for the tiers to last, every row is
//! scanned whole and every pair has a history slot.
use crate::contact::ContactHistory;
use crate::integrator::split_mut;
use crate::particles::Particles;
use crate::walls::WallShape;
use nalgebra::Vector3;
use rayon::prelude::*;

mod join;

/// Rows per task of the rebuild's and the split's parallel passes (fewer in the unit tests,
/// so that their lists span several tasks).
const ROWS_PER_TASK: usize = if cfg!(test) { 64 } else { 1024 };

/// Width of the near tier as a fraction of the skin: the narrower, the fewer pairs the force
/// loop reads while it lasts, and the sooner the particles' motion ends it (at a displacement of
/// half its width).
const NEAR_FRACTION: f64 = 0.125;

/// The rows `0..rows` in ranges of [`ROWS_PER_TASK`].
fn row_tasks(rows: usize) -> Vec<std::ops::Range<usize>> {
    (0..rows)
        .step_by(ROWS_PER_TASK)
        .map(|a| a..(a + ROWS_PER_TASK).min(rows))
        .collect()
}

/// The first slot of each task's `rows` in a layout whose row i starts at slot `start[i]`,
/// then the end of the last row: the cuts that split the layout's array between the tasks.
fn task_cuts(rows: &[std::ops::Range<usize>], start: &[u32]) -> Vec<usize> {
    rows.iter()
        .map(|r| start[r.start] as usize)
        .chain([start.last().map_or(0, |&end| end as usize)])
        .collect()
}

/// Whether two spheres of radii `r_i`, `r_j` [m] at squared centre distance `d2` [m²] are
/// closer than r_i + r_j + `margin` [m]; the one test of the list's cuts.
#[inline]
fn closer_than(d2: f64, r_i: f64, r_j: f64, margin: f64) -> bool {
    let cut = r_i + r_j + margin;
    d2 < cut * cut
}

/// The pair (i < j) after a rebuild's sort of the pair of particles `a`, `b` before it, from
/// the index after the sort of every index before it.
#[inline]
fn sorted_pair(new_index: &[u32], a: usize, b: usize) -> (usize, usize) {
    let (a, b) = (new_index[a], new_index[b]);
    (a.min(b) as usize, a.max(b) as usize)
}

/// Half neighbour list in compressed rows, with one history slot per scanned pair.
#[derive(Debug, Clone, Default)]
pub struct NeighborList<H> {
    /// Verlet skin [m].
    pub skin: f64,
    /// Row i holds pairs `row_start[i] .. row_start[i + 1]`.
    pub row_start: Vec<u32>,
    /// Partner j > i of each pair, ascending within each tier of a row (near tier first).
    pub partner: Vec<u32>,
    /// The force loop scans the first `history_start[i + 1] − history_start[i]` pairs of row
    /// i, whose histories are `history[history_start[i] .. history_start[i + 1]]`: the near
    /// tier while `near_only`, else the whole row (then `history_start` equals `row_start`).
    pub history_start: Vec<u32>,
    /// Width of the near tier [m].
    pub near_skin: f64,
    /// Whether the near tiers hold every pair that can be within reach (from a split until a
    /// particle has moved too far, see [`NeighborList::update_near`]).
    pub near_only: bool,
    /// Contact history of each scanned pair (see `history_start`).
    pub history: Vec<H>,
    /// Slab k holds particles `slab_start[k] .. slab_start[k + 1]`.
    pub slab_start: Vec<u32>,
    /// Positions at the last rebuild or split of the near tiers [m], from which the integrator
    /// measures the displacements, in single precision: the skin tests need them only to a
    /// small fraction of the skin, and add [`NeighborList::reference_rounding`].
    pub reference_position: Vec<[f32; 3]>,
    /// Bound on the single-precision rounding of every reference position [m], added to the
    /// displacements measured from them.
    pub reference_rounding: f64,
    /// Bound on every particle's displacement from its position at the last rebuild to its
    /// reference position [m] (the sum of the displacements at each split since).
    pub displacement_before: f64,
    /// Number of rebuilds so far.
    pub builds: u64,
}

/// Candidate particles of one wall (those within the skin at the last rebuild) and their
/// contact history.
#[derive(Debug, Clone, Default)]
pub struct WallCandidates<H> {
    /// Particle indices, ascending.
    pub particle: Vec<u32>,
    /// Contact history of each candidate.
    pub history: Vec<H>,
}

struct Grid {
    origin: Vector3<f64>,
    cell: Vector3<f64>,
    /// Cells along (major, middle, minor) axes.
    dims: [usize; 3],
    /// World axis of the major, middle and minor grid axes.
    axes: [usize; 3],
}

impl Grid {
    fn new(particles: &Particles, cutoff: f64) -> Grid {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for x in &particles.position {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
        let extent = hi - lo;
        let mut cell = cutoff;
        let cap = 4 * particles.len() + 64;
        let count =
            |c: f64| -> [usize; 3] { [0, 1, 2].map(|a| ((extent[a] / c).floor() as usize).max(1)) };
        let mut n = count(cell);
        while n[0].saturating_mul(n[1]).saturating_mul(n[2]) > cap {
            cell *= 1.26;
            n = count(cell);
        }
        let mut axes = [0usize, 1, 2];
        axes.sort_by_key(|&a| std::cmp::Reverse(n[a]));
        let cellv = Vector3::from_fn(|a, _| extent[a].max(cutoff) / n[a] as f64);
        Grid {
            origin: lo,
            cell: cellv,
            dims: axes.map(|a| n[a]),
            axes,
        }
    }

    /// Grid coordinates (major, middle, minor) of a position.
    #[inline]
    fn coords(&self, x: &Vector3<f64>) -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            let a = self.axes[k];
            let v = ((x[a] - self.origin[a]) / self.cell[a]) as usize;
            c[k] = v.min(self.dims[k] - 1);
        }
        c
    }

    #[inline]
    fn linear(&self, c: [usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// The neighbour cells of cell `c` that can hold a partner j > i of a particle i in `c`
    /// (the particles are sorted by cell, so such a j lies in a cell of no smaller linear
    /// index), as at most five runs of consecutive linear cell indices in ascending order:
    /// `c` and the next cell along the minor axis, then the three-cell rows at middle + 1
    /// and at major + 1, middle − 1 ..= middle + 1. Visiting them in this order lists the
    /// partners in ascending j.
    #[inline]
    fn forward_rows(&self, c: [usize; 3]) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        let [d0, d1, d2] = self.dims;
        let (lo2, hi2) = (c[2].saturating_sub(1), (c[2] + 1).min(d2 - 1));
        let row = move |c0: usize, c1: usize, from: usize| {
            self.linear([c0, c1, from])..self.linear([c0, c1, hi2]) + 1
        };
        let own = std::iter::once(row(c[0], c[1], c[2]));
        let middle = (c[1] + 1 < d1).then(|| row(c[0], c[1] + 1, lo2));
        let major = (c[0] + 1 < d0)
            .then(|| {
                (c[1].saturating_sub(1)..(c[1] + 2).min(d1)).map(move |c1| row(c[0] + 1, c1, lo2))
            })
            .into_iter()
            .flatten();
        own.chain(middle).chain(major)
    }
}

impl<H: ContactHistory> NeighborList<H> {
    /// An empty list with the given skin [m].
    pub fn new(skin: f64) -> Self {
        NeighborList {
            skin,
            near_skin: NEAR_FRACTION * skin,
            ..Default::default()
        }
    }

    /// Whether the list may miss a pair or a wall candidate, given the largest displacement
    /// of a particle from its (rounded) reference position, `displacement` [m], the distance a
    /// contact can close within half a step, `reach` [m], and how far the walls have moved
    /// since the rebuild, `wall_travel` [m].
    pub fn needs_rebuild(&self, displacement: f64, reach: f64, wall_travel: f64) -> bool {
        let since_rebuild = self.displacement_before + displacement + self.reference_rounding;
        2.0 * (since_rebuild + reach) + wall_travel >= self.skin
    }

    /// Whether near tiers split with this `reach` [m] last some steps: a reach below a
    /// sixteenth of the near skin, so that at least seven steps pass before a pair of the rest
    /// can come within reach.
    fn tiers_last(&self, reach: f64) -> bool {
        16.0 * reach < self.near_skin
    }

    /// Keeps the scanned part of every row valid for the next evaluation, given the largest
    /// displacement of a particle from its (rounded) reference position, `displacement` [m],
    /// and the distance a contact can close within half a step, `reach` [m]. A pair of the
    /// rest was at least r_i + r_j + `near_skin` apart at the split and has closed by at most
    /// twice the displacement; once that could bring it within reach, the rows are split anew
    /// from the `position`s and `radius`es [m] if the tiers would last (a reach below a
    /// sixteenth of the near skin, so that at least seven steps pass before a pair of the rest
    /// can come within reach), else scanned whole.
    pub fn update_near(
        &mut self,
        displacement: f64,
        reach: f64,
        position: &[Vector3<f64>],
        radius: &[f64],
    ) {
        let displacement = displacement + self.reference_rounding;
        if self.near_only && 2.0 * (displacement + reach) < self.near_skin {
            return;
        }
        if self.tiers_last(reach) {
            self.displacement_before += displacement;
            self.split_near(position, radius);
            self.set_reference(position);
        } else if self.near_only {
            self.scan_whole_rows();
        }
    }

    /// Takes `position` [m] as the reference positions.
    fn set_reference(&mut self, position: &[Vector3<f64>]) {
        self.reference_position.clear();
        self.reference_position.par_extend(
            position
                .par_iter()
                .map(|x| [x.x as f32, x.y as f32, x.z as f32]),
        );
        // |x − fl32(x)| ≤ |x| ε₃₂/2 per component, so ε₃₂ max|x| bounds the vector's
        let largest = position.iter().fold(0.0f64, |m, x| m.max(x.amax()));
        self.reference_rounding = 2.0 * largest * f32::EPSILON as f64;
    }

    /// The row and the history slot of every history of the rows `rows` that is not the
    /// default, in the layout `history_start`.
    fn held_histories<'s>(
        &'s self,
        history_start: &'s [u32],
        rows: std::ops::Range<usize>,
    ) -> impl Iterator<Item = (usize, usize)> + 's {
        rows.flat_map(move |i| {
            (history_start[i] as usize..history_start[i + 1] as usize)
                .filter(|&h| !self.history[h].is_empty())
                .map(move |h| (i, h))
        })
    }

    /// Sorts the particles by cell, rebuilds the half list and the wall candidates, and
    /// carries every non-default history over to the new lists. The rows are split into near
    /// tiers at once if they would last with this `reach` [m] (see
    /// [`NeighborList::update_near`]), else scanned whole. Returns the index after the sort of
    /// every index before it (for other per-particle state to follow the particles).
    pub fn rebuild(
        &mut self,
        particles: &mut Particles,
        walls: &[WallShape],
        wall_candidates: &mut [WallCandidates<H>],
        reach: f64,
    ) -> Vec<u32> {
        self.rebuild_keeping(particles, walls, wall_candidates, reach, None)
    }

    /// [`NeighborList::rebuild`] that first removes the particles whose `keep` entry is
    /// false (with their pair and wall histories); their entry of the returned map is
    /// [`REMOVED`]. The kept particles keep their relative order before the sort, so that
    /// the list is that of a rebuild of the kept particles alone.
    pub fn rebuild_keeping(
        &mut self,
        particles: &mut Particles,
        walls: &[WallShape],
        wall_candidates: &mut [WallCandidates<H>],
        reach: f64,
        keep: Option<&[bool]>,
    ) -> Vec<u32> {
        let listed = particles.len();
        // the index after the removal of each index before it
        let removal = keep.map(|keep| {
            let (kept, gone): (Vec<u32>, Vec<u32>) =
                (0..listed as u32).partition(|&i| keep[i as usize]);
            let mut after = vec![REMOVED; listed];
            for (k, &old) in kept.iter().enumerate() {
                after[old as usize] = k as u32;
            }
            let n = kept.len();
            particles.permute(&[kept, gone].concat());
            particles.truncate(n);
            after
        });
        let n = particles.len();
        self.builds += 1;
        // wall histories to carry, by particle index before the sort
        let mut carried_walls: Vec<Vec<(u32, H)>> = wall_candidates
            .iter()
            .map(|w| {
                w.particle
                    .iter()
                    .zip(&w.history)
                    .filter(|(_, h)| !h.is_empty())
                    .map(|(&p, &h)| (p, h))
                    .collect()
            })
            .collect();

        let r_max = particles.radius.iter().cloned().fold(0.0, f64::max);
        if n == 0 {
            self.row_start = vec![0];
            self.history_start = vec![0];
            self.partner.clear();
            self.history.clear();
            self.slab_start = vec![0, 0];
            self.near_only = false;
            self.reference_position.clear();
            for cand in wall_candidates.iter_mut() {
                cand.particle.clear();
                cand.history.clear();
            }
            return vec![REMOVED; listed];
        }
        // the old list stays until its histories have moved; its particle indices still name
        // the same particles until the sort below (particles are only appended between
        // rebuilds)
        let old_row_start = std::mem::take(&mut self.row_start);
        let old_history_start = std::mem::take(&mut self.history_start);
        let mut old_partner = std::mem::take(&mut self.partner);
        let old_rows = old_row_start.len().saturating_sub(1);
        // only the partners of the scanned pairs are needed, one per history slot (a history
        // slot never lies after the partner slot of its pair, so that they move down in place)
        for i in 0..old_rows {
            let (k0, h0) = (old_row_start[i] as usize, old_history_start[i] as usize);
            for h in h0..old_history_start[i + 1] as usize {
                old_partner[h] = old_partner[k0 + h - h0];
            }
        }
        old_partner.truncate(self.history.len());
        old_partner.shrink_to_fit();
        drop(old_row_start);
        // taken anew from the sorted positions below: released now, it lowers the rebuild's
        // peak memory
        self.reference_position = Vec::new();
        let cutoff = 2.0 * r_max + self.skin;
        let grid = Grid::new(particles, cutoff);
        let mut keys: Vec<u64> = (0..n)
            .into_par_iter()
            .map(|i| ((grid.linear(grid.coords(&particles.position[i])) as u64) << 32) | i as u64)
            .collect();
        // the keys are distinct, so that any sort gives the same order
        keys.par_sort_unstable();
        let order: Vec<u32> = keys.iter().map(|k| *k as u32).collect();
        particles.permute(&order);
        // the index after the sort of each index before it
        let mut new_index = vec![0u32; n];
        for (k, &old) in order.iter().enumerate() {
            new_index[old as usize] = k as u32;
        }
        drop(order);
        // indexed from here by the index before the removal
        if let Some(after) = removal {
            new_index = after
                .iter()
                .map(|&k| {
                    if k == REMOVED {
                        REMOVED
                    } else {
                        new_index[k as usize]
                    }
                })
                .collect();
        }

        let n_cells = grid.dims[0] * grid.dims[1] * grid.dims[2];
        let mut cell_start = vec![0u32; n_cells + 1];
        for key in &keys {
            cell_start[(key >> 32) as usize + 1] += 1;
        }
        drop(keys);
        for c in 0..n_cells {
            cell_start[c + 1] += cell_start[c];
        }
        self.slab_start = (0..=grid.dims[0])
            .map(|s| cell_start[(s * grid.dims[1] * grid.dims[2]).min(n_cells)])
            .collect();

        let pos = &particles.position;
        let rad = &particles.radius;
        let (skin, near_skin) = (self.skin, self.near_skin);
        let split = self.tiers_last(reach);
        // the pairs that hold a history but lie beyond the near cut (new indices, smaller
        // first): they join the near tiers, as at a split
        let mut held_apart: Vec<(u32, u32)> = if split {
            let (old_partner, new_index) = (&old_partner, &new_index);
            let held = |rows| self.held_histories(&old_history_start, rows);
            row_tasks(old_rows)
                .into_par_iter()
                .flat_map_iter(|rows| {
                    held(rows).filter_map(move |(old_i, h)| {
                        let (i, j) = sorted_pair(new_index, old_i, old_partner[h] as usize);
                        if j >= n {
                            // a removed particle's
                            return None;
                        }
                        let d2 = (pos[i] - pos[j]).norm_squared();
                        (!closer_than(d2, rad[i], rad[j], near_skin))
                            .then_some((i as u32, j as u32))
                    })
                })
                .collect()
        } else {
            Vec::new()
        };
        held_apart.sort_unstable();
        // whether pair (i, j) at squared distance `d2` belongs to the near tier
        let near = |i: usize, j: usize, d2: f64| {
            !split
                || closer_than(d2, rad[i], rad[j], near_skin)
                || (!held_apart.is_empty()
                    && held_apart.binary_search(&(i as u32, j as u32)).is_ok())
        };
        // the pairs (i, j > i) within reach, in ascending j, with their squared distances
        let for_each_partner = |i: usize, visit: &mut dyn FnMut(usize, f64)| {
            for cells in grid.forward_rows(grid.coords(&pos[i])) {
                let (a, b) = (
                    cell_start[cells.start] as usize,
                    cell_start[cells.end] as usize,
                );
                for j in a.max(i + 1)..b {
                    let d2 = (pos[i] - pos[j]).norm_squared();
                    if closer_than(d2, rad[i], rad[j], skin) {
                        visit(j, d2);
                    }
                }
            }
        };
        // counted, then written, in parallel, a range of rows per task: the list is the same
        // for any thread count and is allocated once at its exact final size (a doubling growth
        // would leave spare capacity resident); these are new arrays, since the old list is
        // held until its springs have moved
        self.row_start = vec![0; n + 1];
        self.history_start = vec![0; n + 1];
        self.row_start[1..]
            .par_iter_mut()
            .zip(self.history_start[1..].par_iter_mut())
            .enumerate()
            .for_each(|(i, (count, near_count))| {
                for_each_partner(i, &mut |j, d2| {
                    *count += 1;
                    *near_count += near(i, j, d2) as u32;
                });
            });
        for i in 0..n {
            self.row_start[i + 1] += self.row_start[i];
            self.history_start[i + 1] += self.history_start[i];
        }
        let rows = row_tasks(n);
        let cuts = task_cuts(&rows, &self.row_start);
        self.partner = vec![0; cuts[rows.len()]];
        let (row_start, history_start) = (&self.row_start, &self.history_start);
        split_mut(&mut self.partner, &cuts)
            .into_par_iter()
            .zip(rows)
            .for_each(|(out, rows)| {
                let base = row_start[rows.start] as usize;
                for i in rows {
                    // the near tier from the row's start, the rest after it
                    let first = row_start[i] as usize - base;
                    let near_len = (history_start[i + 1] - history_start[i]) as usize;
                    let (mut to_near, mut to_rest) = (first, first + near_len);
                    for_each_partner(i, &mut |j, d2| {
                        let to = if near(i, j, d2) {
                            &mut to_near
                        } else {
                            &mut to_rest
                        };
                        out[*to] = j as u32;
                        *to += 1;
                    });
                }
            });
        drop(held_apart);
        self.displacement_before = 0.0;
        self.near_only = split;

        // each history's destination, written over the old partner of its pair
        let old_cuts = task_cuts(&row_tasks(old_rows), &old_history_start);
        let (row_start, partner, history_start) =
            (&self.row_start, &self.partner, &self.history_start);
        let held = |rows| self.held_histories(&old_history_start, rows);
        let mut destination = old_partner;
        split_mut(&mut destination, &old_cuts)
            .into_par_iter()
            .zip(row_tasks(old_rows))
            .for_each(|(destination, rows)| {
                let base = old_history_start[rows.start] as usize;
                let mut ended = base;
                for (old_i, h) in held(rows) {
                    // the slots since the last history hold none
                    destination[ended - base..h - base].fill(NONE);
                    ended = h + 1;
                    let slot = &mut destination[h - base];
                    let (i, j) = sorted_pair(&new_index, old_i, *slot as usize);
                    if j >= n {
                        // a removed particle's history ends with it
                        *slot = NONE;
                        continue;
                    }
                    let j = j as u32;
                    // a history lies in the near tier (the whole row, without a split)
                    let (first, h0) = (row_start[i] as usize, history_start[i]);
                    let tier = &partner[first..first + (history_start[i + 1] - h0) as usize];
                    *slot = tier.binary_search(&j).map_or(NONE, |s| h0 + s as u32);
                }
                destination[ended - base..].fill(NONE);
            });
        relocate(
            &mut self.history,
            &mut destination,
            self.history_start[n] as usize,
        );
        drop((old_history_start, destination));
        self.set_reference(pos);

        for ((shape, cand), carried) in walls
            .iter()
            .zip(wall_candidates.iter_mut())
            .zip(carried_walls.iter_mut())
        {
            cand.particle.clear();
            cand.particle.par_extend(
                (0..n)
                    .into_par_iter()
                    .filter(|&i| shape.distance(&pos[i]).0 < rad[i] + skin)
                    .map(|i| i as u32),
            );
            cand.history.clear();
            cand.history.resize(cand.particle.len(), H::default());
            for (old, h) in carried.drain(..) {
                if let Ok(k) = cand.particle.binary_search(&new_index[old as usize]) {
                    cand.history[k] = h;
                }
            }
        }
        new_index
    }

    /// Orders every row into its near tier, from the current `position`s and `radius`es [m],
    /// and the rest, each in ascending j, keeps one history slot per pair of the near tiers
    /// (none of the rest holds a history) and puts the near tiers in use.
    fn split_near(&mut self, position: &[Vector3<f64>], radius: &[f64]) {
        let n = self.row_start.len() - 1;
        debug_assert!(n <= MAX_PARTICLES, "checked where particles are added");
        let near_skin = self.near_skin;
        let (row_start, history_start, history) =
            (&self.row_start, &self.history_start, &self.history);
        let rows = row_tasks(n);
        let pair_cuts = task_cuts(&rows, row_start);
        // each row in its tiers, the pairs holding a history marked, with its near tier's
        // length in `new_start`
        let mut new_start = vec![0u32; n + 1];
        split_mut(&mut self.partner, &pair_cuts)
            .into_par_iter()
            .zip(new_start[1..].par_chunks_mut(ROWS_PER_TASK))
            .zip(rows.clone())
            .for_each(|((partner, near_lens), rows)| {
                let base = row_start[rows.start] as usize;
                let (mut to_near, mut rest) = (Vec::new(), Vec::new());
                for (i, near_len) in rows.zip(near_lens) {
                    let (a, b) = (
                        row_start[i] as usize - base,
                        row_start[i + 1] as usize - base,
                    );
                    let (h0, h1) = (history_start[i] as usize, history_start[i + 1] as usize);
                    let row = &mut partner[a..b];
                    // the near tier: the pairs within the near cut or holding a history
                    for (q, &j) in row.iter().enumerate() {
                        let h = h0 + q;
                        let held = h < h1 && !history[h].is_empty();
                        let d2 = (position[i] - position[j as usize]).norm_squared();
                        if held || closer_than(d2, radius[i], radius[j as usize], near_skin) {
                            to_near.push(if held { j | HELD } else { j });
                        } else {
                            rest.push(j);
                        }
                    }
                    // each is made of at most two ascending runs, the tiers of the last split,
                    // which the stable sort merges
                    to_near.sort_by_key(|&j| j & !HELD);
                    rest.sort();
                    *near_len = to_near.len() as u32;
                    row[..to_near.len()].copy_from_slice(&to_near);
                    row[to_near.len()..].copy_from_slice(&rest);
                    to_near.clear();
                    rest.clear();
                }
            });
        for i in 0..n {
            new_start[i + 1] += new_start[i];
        }
        self.move_held_histories(&new_start, rows, &pair_cuts);
        self.history_start = new_start;
        self.near_only = true;
    }

    /// Moves the histories to the near tiers that [`NeighborList::split_near`] has ordered,
    /// laid out by `new_start`, and clears its marks; `rows` are its tasks' rows and
    /// `pair_cuts` their [`task_cuts`] in the partners. A history keeps its place
    /// in the order of the slots, as its pair keeps its place among the marked pairs: the k-th
    /// history that is not the default goes to the k-th marked pair. In place, a task per range
    /// of rows: each first keeps aside its histories that lie outside its new slots, where
    /// other tasks write, then sweeps its new slots, keeping in a queue each history not yet
    /// moved whose slot it is about to write (as many as its largest shift to higher slots).
    fn move_held_histories(
        &mut self,
        new_start: &[u32],
        rows: Vec<std::ops::Range<usize>>,
        pair_cuts: &[usize],
    ) {
        let (old_len, new_len) = (self.history.len(), new_start[new_start.len() - 1] as usize);
        let (old_cuts, new_cuts) = (
            task_cuts(&rows, &self.history_start),
            task_cuts(&rows, new_start),
        );
        debug_assert_eq!(old_cuts.last(), Some(&old_len));
        // each task's old slots that it writes itself
        let kept = |c: usize| {
            let new = new_cuts[c]..new_cuts[c + 1];
            old_cuts[c].clamp(new.start, new.end)..old_cuts[c + 1].clamp(new.start, new.end)
        };
        let history = &mut self.history;
        // an exact growth: a doubling one would leave spare capacity for good
        history.reserve_exact(new_len.saturating_sub(old_len));
        history.resize(old_len.max(new_len), H::default());
        let held =
            |slots: &[H]| -> Vec<H> { slots.iter().filter(|h| !h.is_empty()).copied().collect() };
        let aside: Vec<(Vec<H>, Vec<H>)> = (0..rows.len())
            .into_par_iter()
            .map(|c| {
                let (old, kept) = (old_cuts[c]..old_cuts[c + 1], kept(c));
                let (below, above) = (
                    kept.start.clamp(old.start, old.end),
                    kept.end.clamp(old.start, old.end),
                );
                (
                    held(&history[old.start..below]),
                    held(&history[above..old.end]),
                )
            })
            .collect();
        let row_start = &self.row_start;
        split_mut(history, &new_cuts)
            .into_par_iter()
            .zip(split_mut(&mut self.partner, pair_cuts))
            .zip(aside)
            .zip(rows)
            .enumerate()
            .for_each(|(c, (((out, partner), (below, above)), rows))| {
                let (base, pair_base) = (new_cuts[c], pair_cuts[c]);
                let kept = kept(c);
                let kept = kept.start - base..kept.end - base;
                let (mut below, mut above) = (below.into_iter(), above.into_iter());
                let mut waiting = std::collections::VecDeque::new();
                // the first kept slot not yet read
                let mut unread = kept.start;
                for i in rows {
                    let tier = new_start[i] as usize - base..new_start[i + 1] as usize - base;
                    let first = row_start[i] as usize - pair_base;
                    for (d, j) in tier.clone().zip(&mut partner[first..first + tier.len()]) {
                        let moving = if *j & HELD != 0 {
                            *j &= !HELD;
                            below
                                .next()
                                .or_else(|| waiting.pop_front())
                                .or_else(|| {
                                    let next = (unread..kept.end).find(|&s| !out[s].is_empty());
                                    unread = next.map_or(kept.end, |s| s + 1);
                                    next.map(|s| out[s])
                                })
                                .or_else(|| above.next())
                                .expect("a history for every marked pair")
                        } else {
                            H::default()
                        };
                        if kept.contains(&d) && unread <= d {
                            if !out[d].is_empty() {
                                waiting.push_back(out[d]);
                            }
                            unread = d + 1;
                        }
                        out[d] = moving;
                    }
                }
                debug_assert!(waiting.is_empty() && below.next().is_none());
                debug_assert!(above.next().is_none());
            });
        history.truncate(new_len);
        history.shrink_to_fit();
    }

    /// Leaves the near tiers: every row is scanned whole, with one history slot per pair.
    fn scan_whole_rows(&mut self) {
        let n = self.row_start.len() - 1;
        let mut destination = vec![NONE; self.history.len()];
        for (i, h) in self.held_histories(&self.history_start, 0..n) {
            destination[h] = self.row_start[i] + (h as u32 - self.history_start[i]);
        }
        relocate(&mut self.history, &mut destination, self.partner.len());
        self.history_start.clone_from(&self.row_start);
        self.near_only = false;
    }
}

/// Marks a slot without a destination.
const NONE: u32 = u32::MAX;

/// The entry of a removed particle in the map [`NeighborList::rebuild_keeping`] returns.
pub const REMOVED: u32 = u32::MAX;

/// Marks, in the partner slot of a near-tier pair, a pair holding a history, from
/// [`NeighborList::split_near`]'s ordering of the rows until its histories have moved (particle
/// indices stay below it).
const HELD: u32 = 1 << 31;

/// The most particles a list can hold (2³¹): the top bit of a `u32` partner index marks a pair
/// during a near-tier split.
pub const MAX_PARTICLES: usize = HELD as usize;

/// Moves every history to its `destination` slot (a slot receives at most one history; one
/// without a destination, [`NONE`], ends) and makes `history` `len` slots long, every slot
/// that receives none holding the default. In place: a history moves along a chain (it
/// displaces the history at its destination, which moves on to its own), so that no copy of
/// the histories is made; `destination` is used up.
fn relocate<H: ContactHistory>(history: &mut Vec<H>, destination: &mut [u32], len: usize) {
    let old_len = history.len();
    debug_assert_eq!(destination.len(), old_len);
    // an exact growth: a doubling one would leave spare capacity for good
    history.reserve_exact(len.saturating_sub(old_len));
    history.resize(old_len.max(len), H::default());
    for (h, &d) in history.iter_mut().zip(destination.iter()) {
        if d == NONE {
            *h = H::default();
        }
    }
    for start in 0..old_len {
        if destination[start] == NONE {
            continue;
        }
        let mut moving = std::mem::take(&mut history[start]);
        let mut at = std::mem::replace(&mut destination[start], NONE) as usize;
        loop {
            let displaced = std::mem::replace(&mut history[at], moving);
            // a slot past the old list, or one whose history has moved or ended, held the
            // default
            if at >= old_len || destination[at] == NONE {
                break;
            }
            moving = displaced;
            at = std::mem::replace(&mut destination[at], NONE) as usize;
        }
    }
    history.truncate(len);
    history.shrink_to_fit();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::{Material, MaterialId, MaterialTable};
    use std::collections::HashMap;

    /// Uniform numbers in [0, 1) from a linear congruential generator started at `seed`.
    fn uniform_numbers(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Pushes a sphere at a uniformly random place in the cube [0, `side`]³ with a radius
    /// uniform in [`r_min`, `r_min` + `r_span`) [m], drawing x, y, z and then the radius from
    /// `uniform`.
    fn push_random(
        p: &mut Particles,
        uniform: &mut dyn FnMut() -> f64,
        side: f64,
        (r_min, r_span): (f64, f64),
        mat: &MaterialTable,
    ) {
        let x = Vector3::new(side * uniform(), side * uniform(), side * uniform());
        p.push(
            x,
            Vector3::zeros(),
            r_min + r_span * uniform(),
            MaterialId(0),
            mat,
        );
    }

    /// A pair's ids, smaller first.
    fn key(p: &Particles, i: usize, j: usize) -> (u32, u32) {
        let (a, b) = (p.id[i], p.id[j]);
        (a.min(b), a.max(b))
    }

    /// The history slot of the pair in partner slot `row_start[i] + q`, if it has one.
    fn history_slot(list: &NeighborList<[f64; 2]>, i: usize, q: usize) -> Option<usize> {
        let h = list.history_start[i] as usize + q;
        (h < list.history_start[i + 1] as usize).then_some(h)
    }

    /// Every listed pair of `list` with its history (the default without a slot), by ids.
    fn pairs(list: &NeighborList<[f64; 2]>, p: &Particles) -> HashMap<(u32, u32), [f64; 2]> {
        assert_eq!(list.history.len(), list.history_start[p.len()] as usize);
        let mut out = HashMap::new();
        for i in 0..p.len() {
            for (q, k) in (list.row_start[i] as usize..list.row_start[i + 1] as usize).enumerate() {
                let j = list.partner[k] as usize;
                assert!(j > i, "half list: partner {j} of row {i}");
                let h = history_slot(list, i, q).map_or_else(Default::default, |h| list.history[h]);
                assert!(out.insert(key(p, i, j), h).is_none());
            }
        }
        out
    }

    /// Across rebuilds that reorder the particles, drop pairs, add pairs and add particles,
    /// with and without near tiers, every listed pair that was listed before keeps its
    /// history (in the near tier if there is one, even beyond the near cut), every other
    /// slot holds the default, the near tiers hold exactly the pairs within the near cut or
    /// holding a history, no pair within reach is missed, and the returned index map follows
    /// every particle.
    #[test]
    fn rebuild_moves_every_history_to_its_pair() {
        let mat = MaterialTable::new(vec![Material::new(1e7, 0.3, 2500.0).unwrap()]);
        let mut uniform = uniform_numbers(12345);
        let mut p = Particles::default();
        let add = |p: &mut Particles, count: usize, uniform: &mut dyn FnMut() -> f64| {
            for _ in 0..count {
                push_random(p, uniform, 12.0, (0.5, 0.5), &mat);
            }
        };
        add(&mut p, 400, &mut uniform);
        let mut list = NeighborList::<[f64; 2]>::new(0.3);
        list.rebuild(&mut p, &[], &mut [], 1.0);
        // (largest move per component, reach): moves beyond the skin or within the near
        // tiers, a reach that lets the tiers last (0) or not (1)
        let (big, small) = (0.8, list.near_skin / 8.0);
        let rounds = [
            (big, 0.0),
            (small, 0.0),
            (big, 1.0),
            (small, 0.0),
            (small, 1.0),
        ];
        let (mut kept, mut dropped, mut held_apart) = (0, 0, 0);
        for (round, &(moves, reach)) in rounds.iter().enumerate() {
            // a history on two scanned pairs of three, naming its pair; none on the others
            let mut expected = HashMap::new();
            for i in 0..p.len() {
                for (q, k) in (list.row_start[i]..list.row_start[i + 1]).enumerate() {
                    let (a, b) = key(&p, i, list.partner[k as usize] as usize);
                    if let Some(h) = history_slot(&list, i, q) {
                        list.history[h] = if (a + b + round as u32) % 3 != 0 {
                            expected.insert((a, b), [a as f64 + 1.0, b as f64 + 1.0]);
                            [a as f64 + 1.0, b as f64 + 1.0]
                        } else {
                            Default::default()
                        };
                    }
                }
            }
            for x in p.position.iter_mut() {
                *x += Vector3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5) * 2.0 * moves;
            }
            add(&mut p, 25, &mut uniform);
            let ids_before = p.id.clone();
            let new_index = list.rebuild(&mut p, &[], &mut [], reach);
            // the returned map follows every particle, the appended ones included
            for (old, &id) in ids_before.iter().enumerate() {
                assert_eq!(p.id[new_index[old] as usize], id);
            }
            assert_eq!(list.near_only, reach == 0.0, "round {round}");
            let now = pairs(&list, &p);
            for (pair, h) in &now {
                assert_eq!(
                    *h,
                    expected.get(pair).copied().unwrap_or_default(),
                    "{pair:?}"
                );
            }
            for pair in expected.keys() {
                if now.contains_key(pair) {
                    kept += 1;
                } else {
                    dropped += 1;
                }
            }
            // the list holds exactly the pairs within reach, the near tiers exactly those
            // within the near cut or holding a history, each tier in ascending j
            let mut within = 0;
            for i in 0..p.len() {
                let (a, b) = (list.row_start[i] as usize, list.row_start[i + 1] as usize);
                let near_end = a + (list.history_start[i + 1] - list.history_start[i]) as usize;
                for tier in [a..near_end, near_end..b] {
                    assert!(list.partner[tier].windows(2).all(|w| w[0] < w[1]));
                }
                for k in a..b {
                    let j = list.partner[k] as usize;
                    let cut = p.radius[i] + p.radius[j] + list.near_skin;
                    let close = (p.position[i] - p.position[j]).norm() < cut;
                    let held = expected.contains_key(&key(&p, i, j));
                    assert_eq!(k < near_end, !list.near_only || close || held);
                    held_apart += (list.near_only && held && !close) as usize;
                }
                for j in i + 1..p.len() {
                    let reach = p.radius[i] + p.radius[j] + list.skin;
                    if (p.position[i] - p.position[j]).norm_squared() < reach * reach {
                        within += 1;
                        assert!(now.contains_key(&key(&p, i, j)));
                    }
                }
            }
            assert_eq!(within, now.len());
        }
        // the rounds test something: histories kept and dropped, some held beyond the near cut
        assert!(
            kept > 500 && dropped > 100 && held_apart > 20,
            "kept {kept}, dropped {dropped}, held apart {held_apart}"
        );
    }

    /// One row of a layout for [`NeighborList::move_held_histories`].
    struct Tiers {
        /// Length of the old near tier.
        old: usize,
        /// Slots of the old near tier that hold a history, ascending.
        held: Vec<usize>,
        /// Length of the new near tier.
        new: usize,
        /// Pairs of the new near tier that are marked, as many, ascending.
        marked: Vec<usize>,
    }

    /// `k` of the numbers `0..len`, drawn at random, ascending.
    fn subset(uniform: &mut impl FnMut() -> f64, len: usize, k: usize) -> Vec<usize> {
        let mut all: Vec<usize> = (0..len).collect();
        for a in 0..k {
            let b = a + (uniform() * (len - a) as f64) as usize;
            all.swap(a, b);
        }
        all.truncate(k);
        all.sort();
        all
    }

    /// Moves the histories of the layout `rows` and checks that, row by row, the k-th history
    /// lands on the k-th marked pair, every other slot holds the default and no mark is left.
    fn check_moves(rows: &[Tiers]) {
        let mut list = NeighborList::<[f64; 2]>::new(1.0);
        let (mut row_start, mut new_start) = (vec![0u32], vec![0u32]);
        list.history_start = vec![0];
        let mut expected = Vec::new();
        for (i, row) in rows.iter().enumerate() {
            let first = list.partner.len();
            let len = row.old.max(row.new) + i % 3;
            list.partner.extend((i + 1..i + 1 + len).map(|j| j as u32));
            let (mut old, mut new) = (vec![[0.0; 2]; row.old], vec![[0.0; 2]; row.new]);
            for (k, (&h, &m)) in row.held.iter().zip(&row.marked).enumerate() {
                let history = [i as f64 + 1.0, k as f64 + 1.0];
                (old[h], new[m]) = (history, history);
                list.partner[first + m] |= HELD;
            }
            list.history.extend(old);
            expected.extend(new);
            row_start.push(list.partner.len() as u32);
            list.history_start.push(list.history.len() as u32);
            new_start.push(expected.len() as u32);
        }
        let unmarked: Vec<u32> = list.partner.iter().map(|j| j & !HELD).collect();
        let tasks = row_tasks(rows.len());
        let pair_cuts = task_cuts(&tasks, &row_start);
        list.row_start = row_start;
        list.move_held_histories(&new_start, tasks, &pair_cuts);
        assert_eq!(list.history, expected);
        assert_eq!(list.partner, unmarked);
    }

    #[test]
    fn moved_histories_keep_their_pairs() {
        let mut uniform = uniform_numbers(99);
        // random tiers; then rows at the start that grow or shrink by more slots than a task
        // holds, so that every task's new slots lie beyond its old ones
        for layout in 0..3 {
            let rows: Vec<Tiers> = (0..300)
                .map(|i| {
                    let (old, new) = match layout {
                        0 => ((uniform() * 6.0) as usize, (uniform() * 6.0) as usize),
                        1 if i < 20 => (1, 40),
                        2 if i < 20 => (40, 1),
                        _ => (3, 3),
                    };
                    let k = (uniform() * (old.min(new) + 1) as f64) as usize;
                    Tiers {
                        old,
                        held: subset(&mut uniform, old, k),
                        new,
                        marked: subset(&mut uniform, new, k),
                    }
                })
                .collect();
            assert!(row_tasks(rows.len()).len() > 3);
            check_moves(&rows);
        }
    }

    /// Particles drifting at steady speeds, slower and then faster than the near tiers allow
    /// (a sixteenth of the near skin per step), with a history on every touching pair as the
    /// force loop keeps it: at every step the scanned part of the rows holds every pair within
    /// reach and every history, each tier ascends in j, and the steps exercise the near tiers,
    /// their splits, the whole rows and the rebuilds.
    #[test]
    fn near_tiers_hold_every_pair_within_reach() {
        let mat = MaterialTable::new(vec![Material::new(1e7, 0.3, 2500.0).unwrap()]);
        let mut uniform = uniform_numbers(777);
        let mut p = Particles::default();
        let mut velocity = Vec::new();
        for _ in 0..500 {
            push_random(&mut p, &mut uniform, 8.0, (0.4, 0.2), &mat);
            let v = Vector3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
            velocity.push(v / v.norm());
        }
        let mut list = NeighborList::<[f64; 2]>::new(0.4);
        let (mut near_steps, mut whole_steps, mut splits, mut rebuilds) = (0, 0, 0, 0);
        let mut displacement = 0.0f64;
        let mut held = HashMap::new();
        list.rebuild(&mut p, &[], &mut [], 0.0);
        for step in 0..400 {
            // displacement per step: 0.3 and then 2 sixteenths of the near skin
            let speed = if (250..300).contains(&step) { 2.0 } else { 0.3 } * list.near_skin / 16.0;
            let reach = speed;
            if list.needs_rebuild(displacement, reach, 0.0) {
                let new_index = list.rebuild(&mut p, &[], &mut [], reach);
                let old = velocity.clone();
                for (k, v) in old.into_iter().enumerate() {
                    velocity[new_index[k] as usize] = v;
                }
                rebuilds += 1;
                displacement = 0.0;
            }
            let before = (list.near_only, list.displacement_before);
            list.update_near(displacement, reach, &p.position, &p.radius);
            if list.near_only && (!before.0 || list.displacement_before != before.1) {
                splits += 1;
            }
            if list.near_only {
                near_steps += 1;
            } else {
                whole_steps += 1;
            }
            // every history survives the rebuilds, the splits and the changes of layout
            let now = pairs(&list, &p);
            for (pair, h) in held.drain() {
                assert_eq!(now.get(&pair), Some(&h), "step {step}: history of {pair:?}");
            }
            let mut scanned = HashMap::new();
            for i in 0..p.len() {
                let (a, b) = (list.row_start[i] as usize, list.row_start[i + 1] as usize);
                let near_end = a + (list.history_start[i + 1] - list.history_start[i]) as usize;
                if list.near_only {
                    for tier in [a..near_end, near_end..b] {
                        assert!(
                            list.partner[tier.clone()].windows(2).all(|w| w[0] < w[1]),
                            "step {step} row {i} {:?} {:?}",
                            tier,
                            &list.partner[a..b],
                        );
                    }
                } else {
                    assert_eq!(near_end, b);
                }
                for (q, k) in (a..near_end).enumerate() {
                    let j = list.partner[k] as usize;
                    scanned.insert((i, j), k);
                    // a history naming its pair, held while closer than r_i + r_j plus two
                    // near skins (as one that outlives the contact would be)
                    let gap = (p.position[i] - p.position[j]).norm() - p.radius[i] - p.radius[j];
                    let h = history_slot(&list, i, q).expect("a scanned pair has a slot");
                    list.history[h] = if gap < 2.0 * list.near_skin {
                        let (a, b) = key(&p, i, j);
                        held.insert((a, b), [a as f64 + 1.0, b as f64 + 1.0]);
                        [a as f64 + 1.0, b as f64 + 1.0]
                    } else {
                        Default::default()
                    };
                }
            }
            for i in 0..p.len() {
                for j in i + 1..p.len() {
                    let cut = p.radius[i] + p.radius[j] + reach;
                    if (p.position[i] - p.position[j]).norm_squared() < cut * cut {
                        assert!(
                            scanned.contains_key(&(i, j)),
                            "step {step}: pair ({i}, {j})"
                        );
                    }
                }
            }
            // drift, and the displacement from the reference positions as the integrator
            // measures it
            for (x, v) in p.position.iter_mut().zip(&velocity) {
                *x += speed * v;
            }
            displacement = p
                .position
                .iter()
                .zip(&list.reference_position)
                .map(|(x, r)| (x - Vector3::new(r[0] as f64, r[1] as f64, r[2] as f64)).norm())
                .fold(0.0, f64::max);
        }
        assert!(
            near_steps > 200 && whole_steps > 20 && splits > 10 && rebuilds > 2,
            "near {near_steps}, whole {whole_steps}, splits {splits}, rebuilds {rebuilds}"
        );
    }
}
