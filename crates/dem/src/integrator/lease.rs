//! Leases of contiguous runs of slabs of one [`ParticleRange`], exclusive and checked at run
//! time, so that the tasks of both pair colours can run without a barrier between the colours.
//!
//! A first-colour task needs slabs k and k + 1 (k even), a second-colour task slabs k and
//! k + 1 (k odd): no fixed split of the arrays gives both, and a task needs its slabs as one
//! contiguous range, as the pair kernel indexes them. The scheduler starts a second-colour task
//! only once the first-colour tasks that share its slabs are done; a lease checks this, so that
//! a scheduling error is a panic, never two mutable references to one particle. This is the one
//! module of the crate with `unsafe` code.
#![allow(unsafe_code)]

use super::{LedgerForces, ParticleRange, V3};
use crate::materials::MaterialId;
use std::marker::PhantomData;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

/// One mutable array of a [`SlabLeases`], as a pointer and a length.
#[derive(Clone, Copy)]
struct RawArray<X> {
    ptr: *mut X,
    len: usize,
}

impl<X> RawArray<X> {
    fn new(s: &mut [X]) -> Self {
        RawArray {
            ptr: s.as_mut_ptr(),
            len: s.len(),
        }
    }

    /// The elements `range` of the array (nothing if the array is empty: one that is not
    /// kept).
    ///
    /// # Safety
    /// No other reference to these elements may live as long as the slice.
    unsafe fn slice<'l>(self, range: Range<usize>) -> &'l mut [X] {
        if self.len == 0 {
            return &mut [];
        }
        assert!(range.start <= range.end && range.end <= self.len);
        // SAFETY: in bounds (checked above) of an array borrowed mutably for the life of the
        // `SlabLeases`; exclusive by the caller's guarantee.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(range.start), range.len()) }
    }
}

/// A [`ParticleRange`] of all particles, cut into slabs that tasks lease in contiguous runs.
pub(crate) struct SlabLeases<'a> {
    position: RawArray<V3>,
    velocity: RawArray<V3>,
    angular_velocity: RawArray<V3>,
    force: RawArray<V3>,
    torque: RawArray<V3>,
    ledger: RawArray<LedgerForces>,
    predictor_force: RawArray<[f32; 3]>,
    predictor_torque: RawArray<[f32; 3]>,
    radius: &'a [f64],
    material: &'a [MaterialId],
    mass_coefficient: &'a [f64],
    reference_position: &'a [[f32; 3]],
    /// First particle of each slab, and the particle count.
    slab_start: Vec<usize>,
    /// Whether each slab is leased.
    held: Vec<AtomicBool>,
    /// The mutable arrays stay borrowed for `'a`.
    _borrow: PhantomData<&'a mut [V3]>,
}

// SAFETY: the mutable arrays are reached only through a `Lease`, which holds the `held` flags
// of its slabs, so no two threads reach the same element; the element types are `Send`.
unsafe impl Sync for SlabLeases<'_> {}

impl<'a> SlabLeases<'a> {
    /// Takes `all` (the range of all particles, offset 0) and the slab starts `slab_start`
    /// (first 0, never decreasing, last the particle count).
    ///
    /// # Panics
    /// If the slab starts are not such a table: the leases' exclusivity stands on the slabs
    /// being disjoint and covering the particles, and a decreasing start would make two
    /// slabs overlap.
    pub fn new(all: ParticleRange<'a>, slab_start: &[usize]) -> Self {
        assert_eq!(all.offset, 0);
        assert_eq!(slab_start.first().copied(), Some(0), "slabs start at 0");
        assert!(
            slab_start.windows(2).all(|w| w[0] <= w[1]),
            "slab starts decrease: {slab_start:?}"
        );
        assert_eq!(slab_start.last().copied(), Some(all.position.len()));
        SlabLeases {
            position: RawArray::new(all.position),
            velocity: RawArray::new(all.velocity),
            angular_velocity: RawArray::new(all.angular_velocity),
            force: RawArray::new(all.force),
            torque: RawArray::new(all.torque),
            ledger: RawArray::new(all.ledger),
            predictor_force: RawArray::new(all.predictor_force),
            predictor_torque: RawArray::new(all.predictor_torque),
            radius: all.radius,
            material: all.material,
            mass_coefficient: all.mass_coefficient,
            reference_position: all.reference_position,
            held: (1..slab_start.len())
                .map(|_| AtomicBool::new(false))
                .collect(),
            slab_start: slab_start.to_vec(),
            _borrow: PhantomData,
        }
    }

    /// Leases the slabs `slabs`. Panics if one of them is leased (a scheduling error).
    pub fn lease(&self, slabs: Range<usize>) -> Lease<'_, 'a> {
        for (k, flag) in self.held[slabs.clone()].iter().enumerate() {
            if flag.swap(true, Ordering::Acquire) {
                // release what this call took, then report
                for f in &self.held[slabs.start..slabs.start + k] {
                    f.store(false, Ordering::Release);
                }
                panic!("slab {} leased twice", slabs.start + k);
            }
        }
        Lease {
            leases: self,
            slabs,
        }
    }
}

/// Exclusive use of a contiguous run of slabs until dropped.
pub(crate) struct Lease<'l, 'a> {
    leases: &'l SlabLeases<'a>,
    slabs: Range<usize>,
}

impl Lease<'_, '_> {
    /// The leased particles as a range.
    pub fn range(&mut self) -> ParticleRange<'_> {
        let s = self.leases;
        let r = s.slab_start[self.slabs.start]..s.slab_start[self.slabs.end];
        // SAFETY: this lease holds the flags of these slabs until it is dropped, and the range
        // borrows the lease mutably, so no other reference to these elements lives as long.
        unsafe {
            ParticleRange {
                offset: r.start,
                position: s.position.slice(r.clone()),
                velocity: s.velocity.slice(r.clone()),
                angular_velocity: s.angular_velocity.slice(r.clone()),
                force: s.force.slice(r.clone()),
                torque: s.torque.slice(r.clone()),
                ledger: s.ledger.slice(r.clone()),
                predictor_force: s.predictor_force.slice(r.clone()),
                predictor_torque: s.predictor_torque.slice(r.clone()),
                radius: &s.radius[r.clone()],
                material: &s.material[r.clone()],
                mass_coefficient: s.mass_coefficient,
                reference_position: &s.reference_position[r],
            }
        }
    }
}

impl Drop for Lease<'_, '_> {
    fn drop(&mut self) {
        for flag in &self.leases.held[self.slabs.clone()] {
            flag.store(false, Ordering::Release);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::{Material, MaterialTable};
    use crate::particles::Particles;

    fn particles(n: usize) -> Particles {
        let materials = MaterialTable::new(vec![Material::new(1e7, 0.3, 2500.0).unwrap()]);
        let mut p = Particles::default();
        for k in 0..n {
            let x = V3::new(k as f64, 0.0, 0.0);
            p.push(x, V3::zeros(), 0.1, MaterialId(0), &materials);
        }
        p
    }

    #[test]
    fn leases_cover_their_slabs_and_overlaps_panic() {
        let mut p = particles(6);
        let reference = vec![[0.0f32; 3]; 6];
        let all = ParticleRange::all(&mut p, &reference, &mut []);
        let leases = SlabLeases::new(all, &[0, 2, 3, 6]);
        {
            let mut a = leases.lease(0..2);
            let r = a.range();
            assert_eq!((r.offset, r.position.len()), (0, 3));
            assert_eq!(r.position[2].x, 2.0);
            assert!(r.ledger.is_empty());
            // slab 2 is free, slab 1 is not
            drop(leases.lease(2..3));
            let overlap =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| leases.lease(1..3)));
            assert!(overlap.is_err());
        }
        // all released: the overlapping run can be leased now
        let mut b = leases.lease(1..3);
        assert_eq!(b.range().offset, 2);
    }

    /// A slab table that does not start at 0, decreases or does not end at the particle count
    /// is refused where the leases are made: with [0, 4, 2, 6], slab 0 (particles 0..4) and
    /// slab 2 (particles 2..6) would be two live `&mut` ranges over particles 2 and 3.
    #[test]
    fn slab_tables_that_do_not_cover_the_particles_in_order_panic() {
        let mut p = particles(6);
        let reference = vec![[0.0f32; 3]; 6];
        for bad in [
            &[1, 3, 6][..],
            &[0, 4, 2, 6],
            &[0, 3, 3, 2, 6],
            &[0, 3, 5],
            &[],
        ] {
            let all = ParticleRange::all(&mut p, &reference, &mut []);
            let made = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                drop(SlabLeases::new(all, bad))
            }));
            assert!(made.is_err(), "{bad:?} accepted");
        }
        // empty slabs are fine
        let all = ParticleRange::all(&mut p, &reference, &mut []);
        let leases = SlabLeases::new(all, &[0, 0, 3, 3, 6]);
        assert_eq!(leases.lease(1..3).range().position.len(), 3);
    }
}
