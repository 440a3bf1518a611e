//! The plate's record of the DEM contacts on its wall, from which it integrates the wall
//! side of their normal dashpots (`dashpot.rs`) and, for `implicit`, of their normal springs
//! (`spring.rs`), and returns the impulses to the particles.
use super::V3;
use crate::surface::LoadedSurface;
use tephra_dem::walls::{ContactLoad, WallImpulse};

/// A contact on the plate at one DEM evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PlateContact {
    /// Wall triangle and barycentric coordinates of the contact point.
    pub(super) triangle: u32,
    pub(super) barycentric: [f64; 3],
    /// Index of the particle at the evaluation, and its id
    /// ([`tephra_dem::particles::Particles::id`]), which finds it after a re-sort.
    pub(super) particle: u32,
    pub(super) particle_id: u32,
    /// Contact normal, from the wall toward the particle.
    pub(super) normal: V3,
    /// γ_n [kg/s]; zero for a record that carries only the spring.
    pub(super) gamma: f64,
    /// How long the dashpot acts: the DEM step of the evaluation [s].
    pub(super) duration: f64,
    /// Tangent normal stiffness [N/m].
    pub(super) stiffness: f64,
    /// Where in the coupling interval the evaluation lies, θ ∈ [0, 1].
    pub(super) theta: f64,
    /// The evaluation's trapezoidal weight in the interval's impulse [s].
    pub(super) weight: f64,
}

impl PlateContact {
    /// The closed contacts of `loads` (a positive γ_n or stiffness: an elastic contact has no
    /// dashpot but its spring), their particles named by `ids`
    /// (index → id), evaluated at fraction `theta` of the interval with trapezoidal `weight`
    /// [s], after a DEM step of `step` [s].
    pub(super) fn of_loads<'a>(
        loads: &'a [ContactLoad],
        ids: &'a [u32],
        (step, theta, weight): (f64, f64, f64),
    ) -> impl Iterator<Item = PlateContact> + 'a {
        loads
            .iter()
            .filter(|c| c.dashpot > 0.0 || c.stiffness > 0.0)
            .map(move |c| PlateContact {
                triangle: c.triangle,
                barycentric: c.barycentric,
                particle: c.particle,
                particle_id: ids[c.particle as usize],
                normal: c.normal,
                gamma: c.dashpot,
                duration: step,
                stiffness: c.stiffness,
                theta,
                weight,
            })
    }

    /// The record of the same evaluation in the next interval, at its start (θ = 0), for the
    /// spring alone: an evaluation at an interval's end is half in each interval's impulse.
    pub(super) fn carried(&self) -> PlateContact {
        PlateContact {
            gamma: 0.0,
            theta: 0.0,
            ..*self
        }
    }

    /// The face nodes of the contact point and its weighted DOFs.
    pub(super) fn face_dofs(&self, surface: &LoadedSurface) -> FaceDofs {
        let (face, weights) = surface.weights(self.triangle, &self.barycentric);
        let vertices: Vec<(u32, f64)> = surface
            .face_vertices(face)
            .iter()
            .zip(weights)
            .map(|(&v, w)| (v, w))
            .collect();
        let n = self.normal;
        let dofs = vertices
            .iter()
            .flat_map(|&(v, w)| {
                let node = surface.nodes()[v as usize];
                (0..3).map(move |d| (3 * node + d, w * n[d]))
            })
            .collect();
        FaceDofs { vertices, dofs }
    }
}

/// Where a contact's force goes on the plate.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct FaceDofs {
    /// Wall vertex and shape-function weight of each face node.
    pub(super) vertices: Vec<(u32, f64)>,
    /// Weighted DOFs g: mesh DOF and weight × normal component.
    pub(super) dofs: Vec<(usize, f64)>,
}

/// Finds the particles of contacts booked earlier in the interval: by index where it still
/// holds the same id, else by id (a rebuild re-sorted the particles); `None` for a particle
/// that has left.
struct ParticleLookup<'a> {
    ids: &'a [u32],
    by_id: Option<Vec<(u32, u32)>>,
}

impl<'a> ParticleLookup<'a> {
    /// The lookup over the particles' ids now (`ids`: index → id).
    fn new(ids: &'a [u32]) -> Self {
        Self { ids, by_id: None }
    }

    /// The present index of `contact`'s particle.
    fn find(&mut self, contact: &PlateContact) -> Option<u32> {
        if self.ids.get(contact.particle as usize) == Some(&contact.particle_id) {
            return Some(contact.particle);
        }
        let ids = self.ids;
        let by_id = self.by_id.get_or_insert_with(|| {
            let mut map: Vec<(u32, u32)> = ids
                .iter()
                .enumerate()
                .map(|(i, &id)| (id, i as u32))
                .collect();
            map.sort_unstable();
            map
        });
        let k = by_id
            .binary_search_by_key(&contact.particle_id, |e| e.0)
            .ok()?;
        Some(by_id[k].1)
    }
}

/// One contact's share of what the plate integrates itself, and the impulse along its
/// normal it has given the plate.
#[derive(Debug)]
pub(super) struct ContactImpulse {
    pub(super) contact: PlateContact,
    /// Its face nodes and weighted DOFs.
    pub(super) face: FaceDofs,
    /// Impulse per unit weight the plate has received from it [N s].
    pub(super) impulse: f64,
}

/// The impulses one of the plate's contact sub-models (the dashpots, the springs) gave the
/// plate over an interval, contact by contact; the particles take the opposite.
#[derive(Debug, Default)]
pub(super) struct ContactImpulses {
    pub(super) items: Vec<ContactImpulse>,
}

impl ContactImpulses {
    /// The `contacts` that `keep` selects, in their order, with no impulse yet.
    pub(super) fn new(
        surface: &LoadedSurface,
        contacts: &[PlateContact],
        keep: impl Fn(&PlateContact) -> bool,
    ) -> Self {
        let items = contacts
            .iter()
            .filter(|c| keep(c))
            .map(|&contact| ContactImpulse {
                contact,
                face: contact.face_dofs(surface),
                impulse: 0.0,
            })
            .collect();
        Self { items }
    }

    /// Whether there is no contact.
    pub(super) fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Total impulse the plate received [N s] (the weights of a contact sum to one).
    pub(super) fn total_impulse(&self) -> V3 {
        self.items
            .iter()
            .map(|c| c.contact.normal * c.impulse)
            .sum()
    }

    /// Adds each contact's impulse to the wall vertices' `nodal` impulses [N s].
    pub(super) fn add_nodal_impulses(&self, nodal: &mut [V3]) {
        for c in &self.items {
            for &(v, w) in &c.face.vertices {
                nodal[v as usize] += w * c.impulse * c.contact.normal;
            }
        }
    }

    /// Adds the mean force over an interval of `tau` [s] to the full-DOF `load` [N].
    pub(super) fn add_mean_force(&self, load: &mut [f64], tau: f64) {
        for c in &self.items {
            for &(dof, g) in &c.face.dofs {
                load[dof] += g * c.impulse / tau;
            }
        }
    }

    /// The particles' impulses: the opposite of what each contact gave the plate, to its
    /// particle (`ids`: index → id; where a rebuild has re-sorted the particles since the
    /// contact was booked, found by its id); a particle that left the domain within the
    /// interval takes none.
    pub(super) fn particle_impulses(&self, ids: &[u32]) -> Vec<WallImpulse> {
        let mut lookup = ParticleLookup::new(ids);
        self.items
            .iter()
            .filter_map(|i| {
                let c = &i.contact;
                Some(WallImpulse {
                    particle: lookup.find(c)?,
                    triangle: c.triangle,
                    normal: c.normal,
                    impulse: -i.impulse * c.normal,
                })
            })
            .collect()
    }
}
