//! The wall side of the contacts' normal dashpots, integrated in the plate's own steps
//! (docs/coupling.md, "The dashpot in the plate's step").
//!
//! A contact's normal dashpot acts on the relative normal velocity, γ_n n·(v_p − v_w). The
//! DEM takes the particle's part (the plate's wall is built with
//! [`MeshWall::with_structure_dashpot`](tephra_dem::walls::MeshWall::with_structure_dashpot)),
//! whose force on the plate is booked with the other contact forces. The wall's part,
//! −γ_n n (n·v_w) on the plate, is a damper on the plate's own velocity: computed from the
//! wall's velocity of the last step and held over the next, it would act one step late and
//! pump every plate mode with cos ωΔt < 0. Here it acts inside the plate's steps, exactly
//! for each contact alone (w = gᵀv → w e^{−γ s τ}, g the contact's face-node weights times
//! its normal), so that it only ever removes energy; the particle takes the opposite of the
//! impulse the damper gave, after the plate's advance.
use super::contacts::{ContactImpulses, PlateContact};
use crate::surface::LoadedSurface;
use tephra_fem::solver::DamperKick;

/// The dashpots of one interval's contacts on the plate, and what they did.
#[derive(Debug, Default)]
pub(super) struct Dashpots {
    /// What each dashpot gave the plate.
    pub(super) impulses: ContactImpulses,
    /// Kinetic energy the dampers removed from the plate [J].
    pub(super) dissipated: f64,
}

impl Dashpots {
    /// The dashpots of `contacts` (those with a positive γ_n), in their order.
    pub(super) fn new(surface: &LoadedSurface, contacts: &[PlateContact]) -> Self {
        Self {
            impulses: ContactImpulses::new(surface, contacts, |c| c.gamma > 0.0),
            dissipated: 0.0,
        }
    }

    /// Lets each dashpot act alone for `fraction` of its duration, one after the other in
    /// order, through `damp` (the integrator's exact damper along weighted DOFs: DOFs, γ, τ).
    pub(super) fn act(
        &mut self,
        fraction: f64,
        mut damp: impl FnMut(&[(usize, f64)], f64, f64) -> DamperKick,
    ) {
        for d in &mut self.impulses.items {
            let kick = damp(&d.face.dofs, d.contact.gamma, fraction * d.contact.duration);
            d.impulse += kick.impulse;
            self.dissipated += kick.dissipated;
        }
    }
}
