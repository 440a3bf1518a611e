//! The coupled step's interface bound (docs/coupling.md, "The interface bound"). A contact
//! on the plate is evaluated once per DEM step; its normal dashpot γ_n (physics.md §2: the
//! restitution against a rigid wall, with the particle's mass) acts on the surface nodes
//! through the booked impulse. A node that a contact's force moves with mass M_c (its own
//! mass plus its stiffness over the step, M + K Δt²/4) is stable under it only for
//! γ_n Δt / M_c < 2. Surface nodes are far lighter than a grain (sand_on_plate: 4.2e-4 kg
//! against 0.09 kg), so the DEM takes the node's side of the dashpot backward Euler, which
//! limits it to γ_n / (1 + γ_n Δt / M_c): a gain per step below 1 at any step, γ_n itself on a
//! stiff plate or as Δt → 0, and less damping than the scene names where the step is past
//! 2M_c/γ_n. (Its one-step delay still pumps the plate's fast modes: docs/coupling.md, "The
//! contact dashpot pumps the plate".)
use crate::coupled::CoupledPlate;
use crate::scene::Scene;
use tephra_couple::prelude::{LoadedSurface, Schedule};
use tephra_dem::time_step::{impact_normal_damping, ContactClass};

/// Fraction of γ_n below which the limited dashpot is a warning.
const LIMITED_DAMPING_WARNING: f64 = 0.9;

/// The warning for a coupled scene whose limited dashpot keeps less than
/// [`LIMITED_DAMPING_WARNING`] of γ_n at the lightest loaded node, with the class, its
/// damping, the node's mass and the fraction kept; `None` otherwise, and for `rigid` and
/// `quasi_static`, whose surface has no inertia in the loop.
pub(crate) fn interface_warning(
    scene: &Scene,
    plate: &CoupledPlate,
    surface: &LoadedSurface,
    classes: &[ContactClass],
) -> Option<String> {
    if matches!(
        plate.schedule,
        Schedule::Rigid | Schedule::QuasiStatic { .. }
    ) {
        return None;
    }
    let dt = scene.time_step.step;
    // the lightest loaded node, as the explicit schedule's wall masses take it
    let model = &plate.model;
    let mass = surface
        .vertex_masses(model, model.lumped_mass(), dt)
        .into_iter()
        .filter(|m| m.is_finite())
        .reduce(f64::min)?;
    let (class, gamma) = classes
        .iter()
        .filter(|c| c.speed > 0.0)
        .map(|c| (c, impact_normal_damping(c, scene.contact.normal)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let kept = 1.0 / (1.0 + gamma * dt / mass);
    (kept < LIMITED_DAMPING_WARNING).then(|| {
        format!(
            "coupling: the plate's surface nodes are light against the grains: the DEM limits the normal damping of {} at {:.4} m/s, γ_n = {gamma:.4e} kg/s, to γ_n/(1 + γ_n Δt/M) on the plate (M the mass a contact's force moves within a step, M + K Δt²/4 = {mass:.4e} kg at the lightest loaded node), which keeps {kept:.3} of γ_n there at Δt = {dt:.4e} s: the plate's contacts damp less than the restitution names (docs/coupling.md, 'The interface bound'); a smaller step brings it back",
            class.label,
            class.speed,
        )
    })
}
