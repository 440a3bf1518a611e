//! The time step: Δt chosen and checked against every sub-model's bound ([`crate::time_step`]).
use super::Builder;
use crate::error::SceneError;
use crate::scene::{Scene, TimeStep};
use crate::schema;

impl Builder<'_> {
    /// Chooses Δt and checks it against every sub-model's bound (`crate::time_step`), the
    /// errors located at the scene's `time:` section.
    pub(super) fn time_step(
        &self,
        scene: &Scene,
        time: &schema::TimeDto,
        warnings: &mut Vec<String>,
    ) -> Result<TimeStep, SceneError> {
        crate::time_step::choose(scene, time, warnings)
            .map_err(|(field, path, reason)| self.error("time", 0, field, path, reason))
    }
}
