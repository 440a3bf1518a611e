//! The plate's record of the DEM contacts on its wall, from which it integrates the wall
//! side of their normal dashpots (`dashpot.rs`) and, for `implicit`, of their normal springs
//! (`spring.rs`), and returns the impulses to the particles.
use super::V3;
use crate::surface::LoadedSurface;
use tephra_dem::walls::ContactLoad;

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
    /// The closed contacts of `loads` (positive γ_n), their particles named by `ids`
    /// (index → id), evaluated at fraction `theta` of the interval with trapezoidal `weight`
    /// [s], after a DEM step of `step` [s].
    pub(super) fn of_loads<'a>(
        loads: &'a [ContactLoad],
        ids: &'a [u32],
        (step, theta, weight): (f64, f64, f64),
    ) -> impl Iterator<Item = PlateContact> + 'a {
        loads
            .iter()
            .filter(|c| c.dashpot > 0.0)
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
pub(super) struct ParticleLookup<'a> {
    ids: &'a [u32],
    by_id: Option<Vec<(u32, u32)>>,
}

impl<'a> ParticleLookup<'a> {
    /// The lookup over the particles' ids now (`ids`: index → id).
    pub(super) fn new(ids: &'a [u32]) -> Self {
        Self { ids, by_id: None }
    }

    /// The present index of `contact`'s particle.
    pub(super) fn find(&mut self, contact: &PlateContact) -> Option<u32> {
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
