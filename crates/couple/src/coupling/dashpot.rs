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
use super::V3;
use crate::surface::LoadedSurface;
use tephra_dem::walls::{ContactLoad, WallImpulse};
use tephra_fem::solver::DamperKick;

/// A contact with a dashpot on the plate, booked at one DEM step of the interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct DashpotContact {
    /// Wall triangle and barycentric coordinates of the contact point.
    pub(super) triangle: u32,
    pub(super) barycentric: [f64; 3],
    /// Index of the particle when it was booked, and its id
    /// ([`tephra_dem::particles::Particles::id`]), which finds it after a re-sort.
    pub(super) particle: u32,
    pub(super) particle_id: u32,
    /// Contact normal, from the wall toward the particle.
    pub(super) normal: V3,
    /// γ_n [kg/s].
    pub(super) gamma: f64,
    /// How long it acts: the DEM step it was booked at [s].
    pub(super) duration: f64,
}

impl DashpotContact {
    /// The contacts of `loads` with a positive γ_n, each acting for `duration` [s], their
    /// particles named by `ids` (index → id).
    pub(super) fn of_loads<'a>(
        loads: &'a [ContactLoad],
        ids: &'a [u32],
        duration: f64,
    ) -> impl Iterator<Item = DashpotContact> + 'a {
        loads
            .iter()
            .filter(|c| c.dashpot > 0.0)
            .map(move |c| DashpotContact {
                triangle: c.triangle,
                barycentric: c.barycentric,
                particle: c.particle,
                particle_id: ids[c.particle as usize],
                normal: c.normal,
                gamma: c.dashpot,
                duration,
            })
    }
}

/// The wall side of one contact's normal dashpot.
#[derive(Debug)]
struct Dashpot {
    contact: DashpotContact,
    /// Wall vertex and shape-function weight of each face node.
    vertices: Vec<(u32, f64)>,
    /// Weighted DOFs g: mesh DOF and weight × normal component.
    dofs: Vec<(usize, f64)>,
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
    /// The dashpots of `contacts`, in their order.
    pub(super) fn new(surface: &LoadedSurface, contacts: &[DashpotContact]) -> Self {
        let items = contacts
            .iter()
            .map(|&c| {
                let (face, weights) = surface.weights(c.triangle, &c.barycentric);
                let vertices: Vec<(u32, f64)> = surface
                    .face_vertices(face)
                    .iter()
                    .zip(weights)
                    .map(|(&v, w)| (v, w))
                    .collect();
                let dofs = vertices
                    .iter()
                    .flat_map(|&(v, w)| {
                        let node = surface.nodes()[v as usize];
                        (0..3).map(move |d| (3 * node + d, w * c.normal[d]))
                    })
                    .collect();
                Dashpot {
                    contact: c,
                    vertices,
                    dofs,
                    impulse: 0.0,
                }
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
            let kick = damp(&d.dofs, d.contact.gamma, fraction * d.contact.duration);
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
            for &(v, w) in &d.vertices {
                nodal[v as usize] += w * d.impulse * d.contact.normal;
            }
        }
    }

    /// Adds the dampers' mean force over an interval of `tau` [s] to the full-DOF `load` [N].
    pub(super) fn add_mean_force(&self, load: &mut [f64], tau: f64) {
        for d in &self.items {
            for &(dof, g) in &d.dofs {
                load[dof] += g * d.impulse / tau;
            }
        }
    }

    /// The particles' impulses: the opposite of what each damper gave the plate, to the
    /// particle of each contact (`ids`: index → id; where a rebuild has re-sorted the
    /// particles since the contact was booked, found by its id); a particle that left the
    /// domain within the interval takes none.
    pub(super) fn particle_impulses(&self, ids: &[u32]) -> Vec<WallImpulse> {
        let mut by_id: Option<Vec<(u32, u32)>> = None;
        self.items
            .iter()
            .filter_map(|d| {
                let c = &d.contact;
                let particle = if ids.get(c.particle as usize) == Some(&c.particle_id) {
                    c.particle
                } else {
                    let by_id = by_id.get_or_insert_with(|| {
                        let mut map: Vec<(u32, u32)> = ids
                            .iter()
                            .enumerate()
                            .map(|(i, &id)| (id, i as u32))
                            .collect();
                        map.sort_unstable();
                        map
                    });
                    let k = by_id.binary_search_by_key(&c.particle_id, |e| e.0).ok()?;
                    by_id[k].1
                };
                Some(WallImpulse {
                    particle,
                    triangle: c.triangle,
                    normal: c.normal,
                    impulse: -d.impulse * c.normal,
                })
            })
            .collect()
    }
}
