//! Compressed rows of triangle indices: the edge → triangles and vertex → triangles adjacency
//! and the triangles of each bin cell.

/// Compressed rows of triangle indices, each row ascending.
#[derive(Debug, Clone, Default)]
pub(super) struct Csr {
    pub(super) start: Vec<u32>,
    pub(super) items: Vec<u32>,
}

impl Csr {
    /// Rebuilds the table for `rows` rows from `sources` items; `keys(s, emit)` emits the rows
    /// of item `s` (each at most once). Reuses the buffers.
    pub(super) fn rebuild(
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

    pub(super) fn row(&self, r: usize) -> &[u32] {
        &self.items[self.start[r] as usize..self.start[r + 1] as usize]
    }
}
