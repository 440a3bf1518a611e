//! The wall side of the contacts' normal springs for `implicit` (docs/coupling.md, "The
//! contact spring in the plate's solve").
//!
//! Over a coupling interval the wall sits where the plate was one interval before: the DEM
//! evaluates each contact at time t with the wall at u_seen(t), interpolated between the last
//! two plate states u_{n−k} and u_n, while the plate moves from u_n to u_{n+k}. A stiff
//! contact on light surface nodes then acts through a force one interval late, which the
//! Newmark step (unlike the central-difference sub-steps, which resolve the nodes) cannot
//! hold. So the plate takes the spring's response to its own motion: at each evaluation the
//! contact's force on the plate is corrected to first order by −k n (n · Δ), Δ the wall's
//! displacement at the contact point on the plate's own trajectory, u_n + θ (u_{n+k} − u_n),
//! less the one the DEM saw, and k the tangent normal stiffness. The correction, weighted as
//! the contact's force is in the booked impulse, is part of the load held over the Newmark
//! step, its u_{n+k} part solved with the step ([`Newmark::step_with_springs`]); the particle
//! takes the opposite impulse after the advance. For k = 1 the contact's force on the plate
//! is then the trapezoid of its end values at the plate's own positions, the scheme
//! unconditionally stable for any contact stiffness.
//!
//! [`Newmark::step_with_springs`]: tephra_fem::solver::Newmark::step_with_springs
use super::contacts::{FaceDofs, ParticleLookup, PlateContact};
use super::V3;
use crate::surface::LoadedSurface;
use tephra_dem::walls::WallImpulse;
use tephra_fem::solver::GroundSpring;

/// The wall side of one contact's normal spring at one evaluation.
#[derive(Debug)]
struct Spring {
    contact: PlateContact,
    /// Its face nodes and weighted DOFs.
    face: FaceDofs,
    /// n · Δ at the contact point once the plate has advanced [m].
    stretch: f64,
}

impl Spring {
    /// Σ_a N_a n · x_a over the face's vertices of the per-vertex vectors `x`.
    fn along(&self, x: impl Fn(usize) -> V3) -> f64 {
        let n = self.contact.normal;
        self.face
            .vertices
            .iter()
            .map(|&(v, w)| w * n.dot(&x(v as usize)))
            .sum()
    }

    /// The impulse it gives the plate per unit weight, −w k (n · Δ) [N s].
    fn impulse(&self) -> f64 {
        -self.contact.weight * self.contact.stiffness * self.stretch
    }
}

/// The springs of one interval's contacts on the plate.
#[derive(Debug, Default)]
pub(super) struct Springs {
    items: Vec<Spring>,
}

impl Springs {
    /// The springs of `contacts` with a positive stiffness, in their order.
    pub(super) fn new(surface: &LoadedSurface, contacts: &[PlateContact]) -> Self {
        let items = contacts
            .iter()
            .filter(|c| c.stiffness > 0.0)
            .map(|&contact| Spring {
                contact,
                face: contact.face_dofs(surface),
                stretch: 0.0,
            })
            .collect();
        Self { items }
    }

    /// Whether there is no spring.
    pub(super) fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Adds to the wall vertices' `forces` [N] the part of the springs' mean force over an
    /// interval of `tau` [s] that the last two surface states (`previous`, `current`, per
    /// vertex [m]) fix: −(w k/τ) n·((u_n − u_{n−k}) − θ (2 u_n − u_{n−k})) per spring.
    pub(super) fn add_known_forces(
        &self,
        (previous, current): (&[V3], &[V3]),
        tau: f64,
        forces: &mut [[f64; 3]],
    ) {
        for s in &self.items {
            let c = &s.contact;
            let known = s
                .along(|v| (current[v] - previous[v]) - c.theta * (2.0 * current[v] - previous[v]));
            let f = -c.weight * c.stiffness * known / tau;
            for &(v, w) in &s.face.vertices {
                let fv = &mut forces[v as usize];
                (0..3).for_each(|d| fv[d] += w * f * c.normal[d]);
            }
        }
    }

    /// The springs on the plate's end displacement, κ = w θ k/τ for an interval of `tau` [s]
    /// (evaluations at the interval's start have none).
    pub(super) fn ground_springs(&self, tau: f64) -> Vec<GroundSpring> {
        self.items
            .iter()
            .filter(|s| s.contact.theta > 0.0)
            .map(|s| {
                let c = &s.contact;
                GroundSpring {
                    dofs: s.face.dofs.clone(),
                    stiffness: c.weight * c.theta * c.stiffness / tau,
                }
            })
            .collect()
    }

    /// Takes each spring's stretch with the plate's new surface state `next` [m].
    pub(super) fn settle(&mut self, (previous, current, next): (&[V3], &[V3], &[V3])) {
        for s in &mut self.items {
            let theta = s.contact.theta;
            s.stretch = s.along(|v| {
                (current[v] - previous[v]) + theta * (next[v] - 2.0 * current[v] + previous[v])
            });
        }
    }

    /// Total impulse the plate received from the springs [N s] (the weights of a contact sum
    /// to one).
    pub(super) fn total_impulse(&self) -> V3 {
        self.items
            .iter()
            .map(|s| s.contact.normal * s.impulse())
            .sum()
    }

    /// Adds each spring's impulse to the wall vertices' `nodal` impulses [N s].
    pub(super) fn add_nodal_impulses(&self, nodal: &mut [V3]) {
        for s in &self.items {
            for &(v, w) in &s.face.vertices {
                nodal[v as usize] += w * s.impulse() * s.contact.normal;
            }
        }
    }

    /// Adds the springs' mean force over an interval of `tau` [s] to the full-DOF `load` [N].
    pub(super) fn add_mean_force(&self, load: &mut [f64], tau: f64) {
        for s in &self.items {
            for &(dof, g) in &s.face.dofs {
                load[dof] += g * s.impulse() / tau;
            }
        }
    }

    /// The particles' impulses: the opposite of what each spring gave the plate (`ids`:
    /// index → id, as [`ParticleLookup`] finds them).
    pub(super) fn particle_impulses(&self, ids: &[u32]) -> Vec<WallImpulse> {
        let mut lookup = ParticleLookup::new(ids);
        self.items
            .iter()
            .filter_map(|s| {
                let c = &s.contact;
                Some(WallImpulse {
                    particle: lookup.find(c)?,
                    triangle: c.triangle,
                    normal: c.normal,
                    impulse: -s.impulse() * c.normal,
                })
            })
            .collect()
    }
}
