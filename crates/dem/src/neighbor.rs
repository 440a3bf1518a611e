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
//! eighth of the skin) at the rebuild or holding a history, and the rest. While no particle has
//! moved far enough to bring a pair of the rest within reach, the force loop scans the near
//! tiers alone: in a resting bed it reads about two thirds of the list. Both tiers keep their
//! pairs in ascending j, so that the pairs the force loop meets come in the same order either
//! way.
use crate::contact::ContactHistory;
use crate::integrator::split_mut;
use crate::particles::Particles;
use crate::walls::WallShape;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Rows per task of the rebuild's parallel passes.
const ROWS_PER_TASK: usize = 1024;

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

/// Half neighbour list in compressed rows, with one history slot per pair.
#[derive(Debug, Clone, Default)]
pub struct NeighborList<H> {
    /// Verlet skin [m].
    pub skin: f64,
    /// Row i holds pairs `row_start[i] .. row_start[i + 1]`.
    pub row_start: Vec<u32>,
    /// Partner j > i of each pair, ascending within each tier of a row.
    pub partner: Vec<u32>,
    /// Row i's near tier is `row_start[i] .. near_end[i]`: the pairs closer than r_i + r_j +
    /// `near_skin` at the last split, or holding a history (the whole row until the first
    /// split after a rebuild).
    pub near_end: Vec<u32>,
    /// Width of the near tier [m].
    pub near_skin: f64,
    /// Whether the near tiers hold every pair that can be within reach (from a split until a
    /// particle has moved too far, see [`NeighborList::update_near`]).
    pub near_only: bool,
    /// Contact history of each pair.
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

    /// Keeps the near tiers valid for the next evaluation, given the largest displacement of a
    /// particle from its (rounded) reference position, `displacement` [m], and the distance a
    /// contact can close within half a step, `reach` [m]. A pair of the rest was
    /// at least r_i + r_j + `near_skin` apart at the split and has closed by at most twice the
    /// displacement; once that could bring it within reach, the rows are split anew from the
    /// `position`s and `radius`es [m] if the reach is small enough for the split to last some
    /// steps (a sixteenth of the near skin, at least seven), else scanned whole.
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
        if 16.0 * reach < self.near_skin {
            self.displacement_before += displacement;
            self.split_near(position, radius);
            self.set_reference(position);
        } else {
            self.near_only = false;
        }
    }

    /// End of the part of each row the force loop scans, from the fields `near_only`,
    /// `near_end` and `row_start` (separate, so that a caller may hold the histories mutably):
    /// the near tier while it holds every pair within reach, else the whole row.
    pub fn scan_end<'a>(near_only: bool, near_end: &'a [u32], row_start: &'a [u32]) -> &'a [u32] {
        if near_only {
            near_end
        } else {
            &row_start[1..]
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

    /// Sorts the particles by cell, rebuilds the half list and the wall candidates, and
    /// carries every non-default history over to the new lists. Returns the index after the
    /// sort of every index before it (for other per-particle state to follow the particles).
    pub fn rebuild(
        &mut self,
        particles: &mut Particles,
        walls: &[WallShape],
        wall_candidates: &mut [WallCandidates<H>],
    ) -> Vec<u32> {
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
            self.partner.clear();
            self.history.clear();
            self.slab_start = vec![0, 0];
            self.near_end.clear();
            self.near_only = false;
            self.reference_position.clear();
            for cand in wall_candidates.iter_mut() {
                cand.particle.clear();
                cand.history.clear();
            }
            return Vec::new();
        }
        // the old list stays until its histories have moved; its particle indices still name
        // the same particles until the sort below (particles are only appended between
        // rebuilds)
        let old_row_start = std::mem::take(&mut self.row_start);
        let mut old_partner = std::mem::take(&mut self.partner);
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

        // the pairs (i, j > i) within reach, in ascending j
        let pos = &particles.position;
        let rad = &particles.radius;
        let skin = self.skin;
        let for_each_partner = |i: usize, visit: &mut dyn FnMut(usize)| {
            for cells in grid.forward_rows(grid.coords(&pos[i])) {
                let (a, b) = (
                    cell_start[cells.start] as usize,
                    cell_start[cells.end] as usize,
                );
                for j in a.max(i + 1)..b {
                    let reach = rad[i] + rad[j] + skin;
                    if (pos[i] - pos[j]).norm_squared() < reach * reach {
                        visit(j);
                    }
                }
            }
        };
        // counted, then written, in parallel, a range of rows per task: the list is the same
        // for any thread count and is allocated once at its exact final size (a doubling growth
        // would leave spare capacity resident); these are new arrays, since the old list is
        // held until its springs have moved
        self.row_start = vec![0; n + 1];
        self.row_start[1..]
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, count)| {
                for_each_partner(i, &mut |_| *count += 1);
            });
        for i in 0..n {
            self.row_start[i + 1] += self.row_start[i];
        }
        let rows = row_tasks(n);
        let cuts: Vec<usize> = rows
            .iter()
            .map(|r| self.row_start[r.start] as usize)
            .chain([self.row_start[n] as usize])
            .collect();
        self.partner = vec![0; cuts[rows.len()]];
        split_mut(&mut self.partner, &cuts)
            .into_par_iter()
            .zip(rows)
            .for_each(|(out, rows)| {
                let mut out = out.iter_mut();
                for i in rows {
                    for_each_partner(i, &mut |j| {
                        if let Some(slot) = out.next() {
                            *slot = j as u32;
                        }
                    });
                }
            });
        self.set_reference(pos);
        self.displacement_before = 0.0;
        // one tier per row, scanned whole, until `update_near` splits them
        self.near_end.clear();
        self.near_end.extend_from_slice(&self.row_start[1..]);
        self.near_only = false;

        self.move_histories(&old_row_start, &mut old_partner, &new_index);
        drop((old_row_start, old_partner));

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
    /// and the rest, each in ascending j, the histories moving with their pairs (none of the
    /// rest holds one), records the tiers' ends and puts the near tiers in use.
    fn split_near(&mut self, position: &[Vector3<f64>], radius: &[f64]) {
        let n = self.row_start.len() - 1;
        let rows = row_tasks(n);
        let cuts: Vec<usize> = rows
            .iter()
            .map(|r| self.row_start[r.start] as usize)
            .chain([self.partner.len()])
            .collect();
        self.near_end.clear();
        self.near_end.resize(n, 0);
        let (row_start, near_skin) = (&self.row_start, self.near_skin);
        split_mut(&mut self.partner, &cuts)
            .into_par_iter()
            .zip(split_mut(&mut self.history, &cuts))
            .zip(self.near_end.par_chunks_mut(ROWS_PER_TASK))
            .zip(rows)
            .for_each(|(((partner, history), near_end), rows)| {
                let base = row_start[rows.start] as usize;
                let (mut near, mut rest) = (Vec::new(), Vec::new());
                for (i, end) in rows.zip(near_end) {
                    let (a, b) = (
                        row_start[i] as usize - base,
                        row_start[i + 1] as usize - base,
                    );
                    for k in a..b {
                        let j = partner[k] as usize;
                        let cut = radius[i] + radius[j] + near_skin;
                        let d2 = (position[i] - position[j]).norm_squared();
                        if d2 < cut * cut || !history[k].is_empty() {
                            near.push((partner[k], history[k]));
                        } else {
                            rest.push(partner[k]);
                        }
                    }
                    // each is made of at most two ascending runs, the tiers of the last split,
                    // which the stable sort merges
                    near.sort_by_key(|e| e.0);
                    rest.sort();
                    *end = (base + a + near.len()) as u32;
                    for (k, (j, h)) in (a..).zip(near.drain(..)) {
                        partner[k] = j;
                        history[k] = h;
                    }
                    for (k, j) in (b - rest.len()..).zip(rest.drain(..)) {
                        partner[k] = j;
                        history[k] = H::default();
                    }
                }
            });
        self.near_only = true;
    }

    /// Moves every history from its slot in the old list (`old_row_start`, `old_partner`,
    /// in the particle indices before the rebuild's sort, which `new_index` maps to the current
    /// ones) to the slot of the same pair in the new list, and resets the others. In place:
    /// `old_partner` is overwritten by the destinations, and a history moves along a chain
    /// (it displaces the history at its destination, which moves on to its own), so that the
    /// rebuild holds no copy of the histories.
    fn move_histories(
        &mut self,
        old_row_start: &[u32],
        old_partner: &mut [u32],
        new_index: &[u32],
    ) {
        const NONE: u32 = u32::MAX;
        let old_rows = row_tasks(old_row_start.len().saturating_sub(1));
        let cuts: Vec<usize> = old_rows
            .iter()
            .map(|r| old_row_start[r.start] as usize)
            .chain([old_partner.len()])
            .collect();
        let (row_start, partner, history) = (&self.row_start, &self.partner, &self.history);
        split_mut(old_partner, &cuts)
            .into_par_iter()
            .zip(old_rows)
            .for_each(|(destination, rows)| {
                let base = old_row_start[rows.start] as usize;
                for old_i in rows {
                    for k in old_row_start[old_i] as usize..old_row_start[old_i + 1] as usize {
                        let slot = &mut destination[k - base];
                        *slot = if history[k].is_empty() {
                            NONE
                        } else {
                            let (a, b) = (new_index[old_i], new_index[*slot as usize]);
                            let (i, j) = (a.min(b) as usize, a.max(b));
                            let first = row_start[i];
                            let row = &partner[first as usize..row_start[i + 1] as usize];
                            row.binary_search(&j).map_or(NONE, |s| first + s as u32)
                        };
                    }
                }
            });
        let destination = old_partner;
        let history = &mut self.history;
        let old_len = history.len();
        // an exact growth: a doubling one would leave spare capacity for good
        history.reserve_exact(partner.len().saturating_sub(old_len));
        history.resize(old_len.max(partner.len()), H::default());
        // histories of pairs that left the list end here (a slot receives at most one history,
        // so that every slot ends with the one it receives or the default)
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
        history.truncate(partner.len());
    }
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

    /// A pair's ids, smaller first.
    fn key(p: &Particles, i: usize, j: usize) -> (u32, u32) {
        let (a, b) = (p.id[i], p.id[j]);
        (a.min(b), a.max(b))
    }

    /// Every listed pair of `list` with its history, by ids.
    fn pairs(list: &NeighborList<[f64; 2]>, p: &Particles) -> HashMap<(u32, u32), [f64; 2]> {
        let mut out = HashMap::new();
        for i in 0..p.len() {
            for k in list.row_start[i] as usize..list.row_start[i + 1] as usize {
                let j = list.partner[k] as usize;
                assert!(j > i, "half list: partner {j} of row {i}");
                assert!(out.insert(key(p, i, j), list.history[k]).is_none());
            }
        }
        out
    }

    /// Across rebuilds that reorder the particles, drop pairs, add pairs and add particles,
    /// every listed pair that was listed before keeps its history, every other slot holds
    /// the default, no listed pair within reach is missed, and the returned index map
    /// follows every particle.
    #[test]
    fn rebuild_moves_every_history_to_its_pair() {
        let mat = MaterialTable::new(vec![Material::new(1e7, 0.3, 2500.0).unwrap()]);
        let mut uniform = uniform_numbers(12345);
        let mut p = Particles::default();
        let add = |p: &mut Particles, count: usize, uniform: &mut dyn FnMut() -> f64| {
            for _ in 0..count {
                let x = Vector3::new(12.0 * uniform(), 12.0 * uniform(), 12.0 * uniform());
                p.push(
                    x,
                    Vector3::zeros(),
                    0.5 + 0.5 * uniform(),
                    MaterialId(0),
                    &mat,
                );
            }
        };
        add(&mut p, 400, &mut uniform);
        let mut list = NeighborList::<[f64; 2]>::new(0.3);
        list.rebuild(&mut p, &[], &mut []);
        for round in 0..4 {
            // a history on two pairs of three, naming its pair; none on the others
            let mut expected = HashMap::new();
            for i in 0..p.len() {
                for k in list.row_start[i] as usize..list.row_start[i + 1] as usize {
                    let (a, b) = key(&p, i, list.partner[k] as usize);
                    if (a + b + round) % 3 != 0 {
                        list.history[k] = [a as f64 + 1.0, b as f64 + 1.0];
                        expected.insert((a, b), list.history[k]);
                    } else {
                        list.history[k] = Default::default();
                    }
                }
            }
            // moves of up to 0.8 (beyond the skin), and new particles
            for x in p.position.iter_mut() {
                *x += Vector3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5) * 1.6;
            }
            add(&mut p, 25, &mut uniform);
            let ids_before = p.id.clone();
            let new_index = list.rebuild(&mut p, &[], &mut []);
            // the returned map follows every particle, the appended ones included
            for (old, &id) in ids_before.iter().enumerate() {
                assert_eq!(p.id[new_index[old] as usize], id);
            }
            let now = pairs(&list, &p);
            assert_eq!(list.history.len(), list.partner.len());
            let (mut kept, mut dropped) = (0, 0);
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
            // the rounds test something: histories kept and histories dropped
            assert!(kept > 100 && dropped > 20, "kept {kept}, dropped {dropped}");
            // the list holds exactly the pairs within reach
            let mut within = 0;
            for i in 0..p.len() {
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
            let x = Vector3::new(8.0 * uniform(), 8.0 * uniform(), 8.0 * uniform());
            p.push(
                x,
                Vector3::zeros(),
                0.4 + 0.2 * uniform(),
                MaterialId(0),
                &mat,
            );
            let v = Vector3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
            velocity.push(v / v.norm());
        }
        let mut list = NeighborList::<[f64; 2]>::new(0.4);
        let (mut near_steps, mut whole_steps, mut splits, mut rebuilds) = (0, 0, 0, 0);
        let mut displacement = 0.0f64;
        list.rebuild(&mut p, &[], &mut []);
        for step in 0..400 {
            // displacement per step: 0.3 and then 2 sixteenths of the near skin
            let speed = if (250..300).contains(&step) { 2.0 } else { 0.3 } * list.near_skin / 16.0;
            let reach = speed;
            if list.needs_rebuild(displacement, reach, 0.0) {
                let new_index = list.rebuild(&mut p, &[], &mut []);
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
            let scan_end =
                NeighborList::<[f64; 2]>::scan_end(list.near_only, &list.near_end, &list.row_start)
                    .to_vec();
            let mut scanned = HashMap::new();
            for i in 0..p.len() {
                let (a, near, b) = (
                    list.row_start[i] as usize,
                    list.near_end[i] as usize,
                    list.row_start[i + 1] as usize,
                );
                for tier in [a..near, near..b] {
                    assert!(
                        list.partner[tier.clone()].windows(2).all(|w| w[0] < w[1]),
                        "step {step} row {i} {:?} {:?} near_only {}",
                        tier,
                        &list.partner[a..b],
                        list.near_only
                    );
                }
                for k in a..b {
                    let j = list.partner[k] as usize;
                    if k < scan_end[i] as usize {
                        scanned.insert((i, j), k);
                        // the force loop's history: kept while touching
                        let touching =
                            (p.position[i] - p.position[j]).norm() < p.radius[i] + p.radius[j];
                        list.history[k] = if touching {
                            [1.0, 1.0]
                        } else {
                            Default::default()
                        };
                    } else {
                        assert!(list.history[k].is_empty(), "history beyond the scan");
                    }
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
