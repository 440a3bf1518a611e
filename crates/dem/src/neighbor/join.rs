//! Particles that join the neighbour list between rebuilds.
//!
//! A particle appended to the end of the particle arrays (an insertion) is listed at once, without
//! a rebuild, if it lies farther than r_i + r_k + skin from every particle that was listed
//! before it: then no pair with those can come within reach before the displacement test of
//! [`NeighborList::needs_rebuild`] calls for the rebuild anyway, exactly as for a pair the last
//! rebuild left out (the newcomer's reference is its position at the join, and the displacement
//! it makes from there is counted like everyone's). The newcomers' pairs among themselves go in
//! rows of their own at the end of the last slab, all in the near tier: a pair (k, l > k) of
//! newcomers lies within that slab, so that the slab colouring of the force loop holds.
use super::{closer_than, NeighborList};
use crate::contact::ContactHistory;
use nalgebra::Vector3;
use rayon::prelude::*;

impl<H: ContactHistory> NeighborList<H> {
    /// Lists the particles `row_start.len() − 1 ..` of `position` [m] and `radius` [m] (appended
    /// since the list was last built or joined) without a rebuild, if each is farther than
    /// r_i + r_k + skin from every listed particle; returns whether it did (if not, the list
    /// is unchanged and needs a rebuild). The caller lists them as wall candidates.
    pub fn join(&mut self, position: &[Vector3<f64>], radius: &[f64]) -> bool {
        let listed = self.row_start.len().saturating_sub(1);
        let n = position.len();
        if listed == 0 {
            return false;
        }
        debug_assert_eq!(self.history.len(), self.history_start[listed] as usize);
        let skin = self.skin;
        let (old, new) = (&position[..listed], &position[listed..]);
        let (old_radius, new_radius) = (&radius[..listed], &radius[listed..]);
        let clear = new.par_iter().zip(new_radius).all(|(x, &r)| {
            old.iter()
                .zip(old_radius)
                .all(|(y, &q)| !closer_than((x - y).norm_squared(), r, q, skin))
        });
        if !clear {
            return false;
        }
        for k in listed..n {
            // the near tier holds the whole row, so that every pair has its history slot
            for l in k + 1..n {
                let d2 = (position[k] - position[l]).norm_squared();
                if closer_than(d2, radius[k], radius[l], skin) {
                    self.partner.push(l as u32);
                    self.history.push(H::default());
                }
            }
            self.row_start.push(self.partner.len() as u32);
            let scanned =
                self.history_start[k] as usize + (self.partner.len() - self.row_start[k] as usize);
            self.history_start.push(scanned as u32);
        }
        if let Some(end) = self.slab_start.last_mut() {
            *end = n as u32;
        }
        self.reference_position
            .extend(new.iter().map(|x| [x.x as f32, x.y as f32, x.z as f32]));
        let largest = new.iter().fold(0.0f64, |m, x| m.max(x.amax()));
        self.reference_rounding = self
            .reference_rounding
            .max(2.0 * largest * f32::EPSILON as f64);
        true
    }
}
