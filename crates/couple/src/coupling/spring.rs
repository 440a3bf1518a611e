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
use super::contacts::{ContactImpulse, ContactImpulses, PlateContact};
use super::V3;
use crate::surface::LoadedSurface;
use tephra_fem::solver::GroundSpring;

/// Σ_a N_a n · x_a over the face's vertices of the contact `c`, for per-vertex vectors `x`.
fn along(c: &ContactImpulse, x: impl Fn(usize) -> V3) -> f64 {
    let n = c.contact.normal;
    c.face
        .vertices
        .iter()
        .map(|&(v, w)| w * n.dot(&x(v as usize)))
        .sum()
}

/// The springs of one interval's contacts on the plate.
#[derive(Debug, Default)]
pub(super) struct Springs {
    /// What each spring gave the plate, −w k (n · Δ) per unit weight, once settled.
    pub(super) impulses: ContactImpulses,
}

impl Springs {
    /// The springs of `contacts` with a positive stiffness, in their order.
    pub(super) fn new(surface: &LoadedSurface, contacts: &[PlateContact]) -> Self {
        Self {
            impulses: ContactImpulses::new(surface, contacts, |c| c.stiffness > 0.0),
        }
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
        for s in &self.impulses.items {
            let c = &s.contact;
            let known = along(s, |v| {
                (current[v] - previous[v]) - c.theta * (2.0 * current[v] - previous[v])
            });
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
        self.impulses
            .items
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

    /// Takes each spring's impulse, −w k (n · Δ), with the plate's new surface state `next`
    /// [m].
    pub(super) fn settle(&mut self, (previous, current, next): (&[V3], &[V3], &[V3])) {
        for s in &mut self.impulses.items {
            let theta = s.contact.theta;
            let stretch = along(s, |v| {
                (current[v] - previous[v]) + theta * (next[v] - 2.0 * current[v] + previous[v])
            });
            s.impulse = -s.contact.weight * s.contact.stiffness * stretch;
        }
    }
}
