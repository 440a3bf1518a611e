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
use super::contacts::{FaceDofs, ParticleLookup, PlateContact};
use super::V3;
use crate::surface::LoadedSurface;
use tephra_dem::walls::WallImpulse;
use tephra_fem::solver::DamperKick;

/// The wall side of one contact's normal dashpot.
#[derive(Debug)]
struct Dashpot {
    contact: PlateContact,
    /// Its face nodes and weighted DOFs.
    face: FaceDofs,
    /// Impulse per unit weight the plate has received from it so far [N s].
    impulse: f64,
}

/// The dashpots of one interval's contacts on the plate, and what they did.
#[derive(Debug, Default)]
pub(super) struct Dashpots {
    items: Vec<Dashpot>,
    /// Kinetic energy the dampers removed from the plate [J].
    pub(super) dissipated: f64,
}

impl Dashpots {
    /// The dashpots of `contacts` (those with a positive γ_n), in their order.
    pub(super) fn new(surface: &LoadedSurface, contacts: &[PlateContact]) -> Self {
        let items = contacts
            .iter()
            .filter(|c| c.gamma > 0.0)
            .map(|&c| Dashpot {
                contact: c,
                face: c.face_dofs(surface),
                impulse: 0.0,
            })
            .collect();
        Self {
            items,
            dissipated: 0.0,
        }
    }

    /// Whether there is no dashpot.
    pub(super) fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Lets each dashpot act alone for `fraction` of its duration, one after the other in
    /// order, through `damp` (the integrator's exact damper along weighted DOFs: DOFs, γ, τ).
    pub(super) fn act(
        &mut self,
        fraction: f64,
        mut damp: impl FnMut(&[(usize, f64)], f64, f64) -> DamperKick,
    ) {
        for d in &mut self.items {
            let kick = damp(&d.face.dofs, d.contact.gamma, fraction * d.contact.duration);
            d.impulse += kick.impulse;
            self.dissipated += kick.dissipated;
        }
    }

    /// Total impulse the plate received from the dampers [N s] (the weights of a contact sum
    /// to one).
    pub(super) fn total_impulse(&self) -> V3 {
        self.items
            .iter()
            .map(|d| d.contact.normal * d.impulse)
            .sum()
    }

    /// Adds each damper's impulse to the wall vertices' `nodal` impulses [N s].
    pub(super) fn add_nodal_impulses(&self, nodal: &mut [V3]) {
        for d in &self.items {
            for &(v, w) in &d.face.vertices {
                nodal[v as usize] += w * d.impulse * d.contact.normal;
            }
        }
    }

    /// Adds the dampers' mean force over an interval of `tau` [s] to the full-DOF `load` [N].
    pub(super) fn add_mean_force(&self, load: &mut [f64], tau: f64) {
        for d in &self.items {
            for &(dof, g) in &d.face.dofs {
                load[dof] += g * d.impulse / tau;
            }
        }
    }

    /// The particles' impulses: the opposite of what each damper gave the plate, to the
    /// particle of each contact (`ids`: index → id; where a rebuild has re-sorted the
    /// particles since the contact was booked, found by its id); a particle that left the
    /// domain within the interval takes none.
    pub(super) fn particle_impulses(&self, ids: &[u32]) -> Vec<WallImpulse> {
        let mut lookup = ParticleLookup::new(ids);
        self.items
            .iter()
            .filter_map(|d| {
                let c = &d.contact;
                Some(WallImpulse {
                    particle: lookup.find(c)?,
                    triangle: c.triangle,
                    normal: c.normal,
                    impulse: -d.impulse * c.normal,
                })
            })
            .collect()
    }
}
