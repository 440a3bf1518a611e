//! The coupled step's interface bound (docs/coupling.md, "The interface bound"). A contact
//! on the plate is evaluated once per DEM step; its normal dashpot γ_n (physics.md §2: the
//! restitution against a rigid wall, with the particle's mass) acts on the surface nodes
//! through the booked impulse. A node of lumped mass M under a dashpot held over a step is
//! stable only for γ_n Δt / M < 2, the explicit bound of a damper on a mass. Surface nodes
//! are far lighter than a grain (sand_on_plate: 4.2e-4 kg against 0.09 kg), so that the bound
//! is far below the particles' own; past it the plate gains energy the particles did not
//! give it (a 9.7 m/s sand sphere at e = 0.1 put 3.1 J into the plate from 4.3 J, the
//! coupled balance off by 65 %).
use crate::coupled::CoupledPlate;
use crate::scene::Scene;
use tephra_couple::prelude::Schedule;
use tephra_dem::time_step::{impact_normal_damping, ContactClass};

/// The lightest lumped mass of a loaded node with a free DOF \[kg\] (`None` if all fixed).
fn lightest_loaded_node(plate: &CoupledPlate) -> Option<f64> {
    let (model, dofs) = (&plate.model, plate.model.dofs());
    plate
        .loaded_nodes
        .iter()
        .filter_map(|&n| {
            (0..3)
                .map(|d| 3 * n + d)
                .find(|&dof| !dofs.is_constrained(dof))
                .map(|dof| model.lumped_mass()[dofs.equation(dof)])
        })
        .reduce(f64::min)
}

/// The warning for a coupled scene whose step exceeds the interface bound 2M/γ_n, with the
/// class, its damping, the node mass and the factor; `None` within it, and for `rigid` and
/// `quasi_static`, whose surface has no inertia in the loop.
pub(crate) fn interface_warning(
    scene: &Scene,
    plate: &CoupledPlate,
    classes: &[ContactClass],
) -> Option<String> {
    if matches!(
        plate.schedule,
        Schedule::Rigid | Schedule::QuasiStatic { .. }
    ) {
        return None;
    }
    let mass = lightest_loaded_node(plate)?;
    let (class, gamma) = classes
        .iter()
        .filter(|c| c.speed > 0.0)
        .map(|c| (c, impact_normal_damping(c, scene.contact.normal)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let bound = 2.0 * mass / gamma;
    let dt = scene.time_step.step;
    (dt > bound).then(|| {
        format!(
            "coupling: the normal damping of {} at {:.4} m/s, γ_n = {gamma:.4e} kg/s, acts on the plate's lightest loaded node, {mass:.4e} kg, through the booked impulse: stable for Δt < 2M/γ_n = {bound:.4e} s, and Δt = {dt:.4e} s is {:.1} × that: expect the plate to gain energy the particles did not give it (docs/coupling.md, 'The interface bound': a 9.7 m/s sand sphere at e = 0.1 gave the plate 3.1 J of its 4.3 J, the balance off by 65 %); a smaller step, a higher restitution against the plate, or `rigid` for the DEM-side numbers",
            class.label,
            class.speed,
            dt / bound
        )
    })
}
