//! A plate with particles: the `plate:` section's `loaded`, `wall_material` and `damping`,
//! and the `coupling:` schedule.
use super::Builder;
use crate::coupled::{CoupledPlate, CoupledScene};
use crate::error::SceneError;
use crate::plate::DEFAULT_SAFETY;
use crate::schema::{self, CouplingDto, CouplingName, PlateDto, SceneDto};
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
        let (scene, material) = self.build_on(dto, sources, Some((&surface, &wall_material)))?;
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
