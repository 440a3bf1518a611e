//! A plate with particles: the `plate:` section's `loaded`, `wall_material` and `damping`,
//! and the `coupling:` schedule.
use super::Builder;
use crate::coupled::{CoupledPlate, CoupledScene};
use crate::error::SceneError;
use crate::plate::DEFAULT_SAFETY;
use crate::schema::{self, CouplingDto, CouplingName, PlateDto, SceneDto};
use crate::time_step::TimeStep;
use tephra_couple::prelude::{LoadedSurface, Schedule};
use tephra_fem::prelude::RayleighDamping;

impl Builder<'_> {
    /// The scene of `dto` with particle `sources` on `plate`.
    pub(crate) fn coupled(
        &self,
        dto: SceneDto,
        sources: Vec<schema::SourceDto>,
        plate: PlateDto,
    ) -> Result<CoupledScene, SceneError> {
        let at_plate = |key: &str, reason: String| {
            SceneError::at(
                self.file,
                self.plate_token("plate", key),
                format!("plate.{key}"),
                reason,
            )
        };
        if plate.analysis.is_some() || !plate.loads.is_empty() {
            let key = if plate.analysis.is_some() {
                "analysis"
            } else {
                "loads"
            };
            return Err(at_plate(
                key,
                format!("`{key}` applies to a plate alone; with particles the load is the particles' and the time the scene's"),
            ));
        }
        let Some(coupling) = dto.coupling else {
            return Err(SceneError::at(
                self.file,
                None,
                "coupling",
                "missing: a plate with particles needs `coupling: rigid | explicit | {implicit: {every: k}} | {modal: {modes: n, every: k}} | {quasi_static: {every: k}}`",
            ));
        };
        let Some(loaded) = plate.loaded.clone() else {
            return Err(at_plate(
                "plate",
                "missing `loaded`: the node set whose faces the particles touch (e.g. `loaded: z_max`)".into(),
            ));
        };
        let Some(wall_material) = plate.wall_material.clone() else {
            return Err(at_plate(
                "plate",
                "missing `wall_material`: the entry of `materials:` the particles' contact law uses on the plate".into(),
            ));
        };
        let (model, fixed, _) = self.plate_model(&plate)?;
        let probes = self.probes(&model, &plate)?;
        let loaded_nodes = self
            .node_set(model.mesh(), "loaded", &loaded, "plate.loaded".into())?
            .to_vec();
        let surface = LoadedSurface::try_new(&model, &loaded_nodes)
            .map_err(|e| at_plate("loaded", e.to_string()))?;
        let damping = plate
            .damping
            .map_or(RayleighDamping::default(), |d| RayleighDamping {
                alpha: d.alpha.map_or(0.0, |a| a.0),
                beta: d.beta.map_or(0.0, |b| b.0),
            });
        let schedule = match coupling {
            CouplingDto::Named(CouplingName::Rigid) => Schedule::Rigid,
            CouplingDto::Named(CouplingName::Explicit) => Schedule::Explicit {
                safety: DEFAULT_SAFETY,
            },
            CouplingDto::Implicit { implicit } => Schedule::Implicit {
                every: implicit.every.0 as u32,
            },
            CouplingDto::Modal { modal } => Schedule::Modal {
                modes: modal.modes.0,
                every: modal.every.0 as u32,
            },
            CouplingDto::QuasiStatic { quasi_static } => Schedule::QuasiStatic {
                every: quasi_static.every.0 as u32,
            },
        };
        let (mut scene, material) =
            self.build_on(dto, sources, Some((&surface, &wall_material)))?;
        if let Some(w) = implicit_interval_warning(schedule, &scene.time_step) {
            scene.warnings.push(w);
        }
        let plate = CoupledPlate {
            model,
            fixed,
            loaded,
            loaded_nodes,
            material: material.expect("a plate wall"),
            damping,
            schedule,
            probes,
        };
        Ok(CoupledScene { scene, plate })
    }
}

/// The longest `implicit` interval, as a fraction of the Hertz contact time of the fastest
/// expected impact, that the contact springs' correction holds (docs/coupling.md, "The
/// contact spring in the plate's solve"): sand_on_plate at 1e-5 s closes its balance to
/// 2.4e-3 at 0.12 t_c and 1.4e-2 at 0.37 t_c, and diverges at 0.61 t_c and 1.2 t_c.
pub const IMPLICIT_CONTACT_FRACTION: f64 = 0.25;

/// The warning for an `implicit` interval k Δt longer than [`IMPLICIT_CONTACT_FRACTION`] of
/// the scene's Hertz contact time: a contact then opens and closes within a few plate steps,
/// and the correction of its force to the plate's motion reaches the particle too late.
fn implicit_interval_warning(schedule: Schedule, time_step: &TimeStep) -> Option<String> {
    let Schedule::Implicit { every } = schedule else {
        return None;
    };
    let t_c = time_step.hertz_time?;
    let interval = every as f64 * time_step.step;
    (interval > IMPLICIT_CONTACT_FRACTION * t_c).then(|| {
        format!(
            "coupling: the implicit interval k Δt = {every} × {:.4e} s = {interval:.4e} s is {:.2} of the Hertz contact time t_c = {t_c:.4e} s of the fastest expected impact, beyond {IMPLICIT_CONTACT_FRACTION}: the plate's correction of each contact's force reaches the particle an interval late (sand on the plate at the thesis step diverges at 0.61 t_c); take every ≤ {} or `explicit` or `modal`",
            time_step.step,
            interval / t_c,
            ((IMPLICIT_CONTACT_FRACTION * t_c / time_step.step).floor() as u32).max(1),
        )
    })
}
