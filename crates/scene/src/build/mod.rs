//! The scene builder: converts the DTOs into the DEM's domain types section by section
//! (materials and pairs, walls, particle sources, the time step; the plate in
//! [`crate::plate`]) and reports cross-reference errors at their place in the source.
mod coupling;
mod insertion_checks;
mod limits;
mod materials;
mod plate;
mod sources;
mod time_step;
mod walls;

use crate::error::SceneError;
use crate::scene::{find_line_key, find_token, line_column, OutputSchedule, Scene, TimeStep};
use crate::schema::{self, vec3, SceneDto};
use std::path::Path;
use tephra_couple::prelude::LoadedSurface;
use tephra_dem::insertion::InsertionRegion;
use tephra_dem::prelude::*;

/// Name of the plate's mesh wall in a coupled scene (as `tephra-couple` names it).
pub const PLATE_WALL: &str = "plate";

pub(crate) use materials::MaterialNames;
pub use materials::DEFAULT_ROLLING_DAMPING;
pub use sources::{DEFAULT_PACK_ATTEMPTS, DEFAULT_STREAM_ATTEMPTS};

/// Converts the DTOs and reports cross-reference errors at their place in the source.
pub(crate) struct Builder<'a> {
    /// The scene text.
    pub(crate) source: &'a str,
    /// The scene file.
    pub(crate) file: &'a Path,
}

impl Builder<'_> {
    /// An error at the `n`-th (0-based) whole-word occurrence of `token` after the top-level
    /// `section:` key (or at the key, or nowhere, if not found).
    pub(crate) fn error(
        &self,
        section: &str,
        n: usize,
        token: &str,
        field: String,
        reason: String,
    ) -> SceneError {
        let start = find_line_key(self.source, section);
        let mut at = start;
        if let Some(s) = start {
            let mut from = s;
            for _ in 0..=n {
                match find_token(self.source, from, token) {
                    Some(k) => {
                        at = Some(k);
                        from = k + token.len();
                    }
                    None => break,
                }
            }
        }
        SceneError::at(
            self.file,
            at.map(|a| line_column(self.source, a)),
            field,
            reason,
        )
    }

    /// The required particle-scene section `key`, or an error naming it.
    fn required<T: Clone>(
        &self,
        value: &Option<T>,
        key: &str,
        example: &str,
    ) -> Result<T, SceneError> {
        value.clone().ok_or_else(|| {
            SceneError::at(
                self.file,
                None,
                key,
                format!("missing: a particle scene needs `{key}: {example}`"),
            )
        })
    }

    /// The particle scene of `dto` with its particle `sources`.
    pub(crate) fn build(
        &self,
        dto: SceneDto,
        sources: Vec<schema::SourceDto>,
    ) -> Result<Scene, SceneError> {
        Ok(self.build_on(dto, sources, None)?.0)
    }

    /// The particle scene of `dto` with its `sources`, on the loaded `plate` surface (with
    /// the name of its DEM material) if given: the surface is a mesh wall `plate` while the
    /// sources are placed and the time step is bounded, and is left out of the scene's walls
    /// (the coupled run adds it); returns the plate wall's material.
    pub(crate) fn build_on(
        &self,
        dto: SceneDto,
        sources: Vec<schema::SourceDto>,
        plate: Option<(&LoadedSurface, &str)>,
    ) -> Result<(Scene, Option<WallMaterial>), SceneError> {
        let time = self.required(&dto.time, "time", "{step: auto, duration: …}")?;
        let output = self.required(&dto.output, "output", "{every: …}")?;
        let mut names = self.material_names(&dto)?;
        let mut table = names.table(&dto);
        let pairs = self.pairs(&dto.pairs, &mut names, &mut table)?;
        let (mut walls, mut wall_materials) = self.walls(&dto.walls, &mut names)?;
        let plate_material = match plate {
            Some((surface, name)) => {
                let material = WallMaterial {
                    material: names.id(self, "plate", name, "plate.wall_material".into())?,
                    rigid: false,
                };
                if walls.meshes.iter().any(|m| m.name == PLATE_WALL)
                    || walls.walls.iter().any(|w| w.name == PLATE_WALL)
                {
                    return Err(self.error(
                        "walls",
                        0,
                        PLATE_WALL,
                        "walls".into(),
                        format!("the wall name `{PLATE_WALL}` is the plate's: rename the wall"),
                    ));
                }
                let wall = surface.mesh_wall(PLATE_WALL, material).map_err(|e| {
                    self.error("plate", 0, "loaded", "plate.loaded".into(), e.to_string())
                })?;
                walls.meshes.push(wall);
                wall_materials.push(material.material);
                Some(material)
            }
            None => None,
        };
        let placed = self.sources(&sources, &walls, &mut names, &table, time.duration.0)?;
        self.complete_pairs(
            &placed.particles.material,
            &placed.stream_materials,
            &wall_materials,
            &names,
            &mut table,
        )?;
        let contact = self.contact(&dto.contact)?;
        let mut warnings = placed.warnings;
        materials::contact_warnings(&contact, &pairs, &mut warnings);
        let gravity = dto
            .gravity
            .as_ref()
            .map_or(Vector3::new(0.0, 0.0, -9.81), v3);
        let threads = self.threads(dto.threads)?;
        let limits = self.limits(&dto, &placed.particles)?;

        let mut scene = Scene {
            file: self.file.to_path_buf(),
            source: self.source.to_string(),
            config: SimulationConfig {
                time_step: 0.0,
                gravity,
                skin: dto.neighbor.skin.map(|s| s.0),
                max_radius: Some(placed.max_radius),
            },
            contact,
            materials: table,
            material_names: names.into_names(),
            pairs,
            particles: placed.particles,
            packs: placed.packs,
            streams: placed.streams,
            walls,
            duration: time.duration.0,
            output: OutputSchedule {
                every: output.every.0,
                vtk: output.vtk,
                checkpoint_every: output.checkpoint_every.map(|c| c.0),
            },
            threads,
            limits,
            time_step: TimeStep {
                step: 0.0,
                auto: true,
                rayleigh_time: 0.0,
                hertz_time: None,
                max_speed: 0.0,
                bounds: Default::default(),
                skin: 0.0,
                skin_given: false,
                travel_speed: 0.0,
            },
            warnings,
        };
        let mut w = Vec::new();
        scene.time_step = self.time_step(&scene, &time, &mut w)?;
        scene.config.time_step = scene.time_step.step;
        // the plate's surface is still among the mesh walls here: a region crossing it counts
        let regions = scene.packs.iter().map(|p| (&p.label, p.region));
        let streams = scene.streams.iter().map(|s| {
            let face = s.spec.face;
            (
                &s.label,
                InsertionRegion::Extruded {
                    face,
                    depth: s.spec.extrusion,
                },
            )
        });
        for (label, region) in regions.chain(streams) {
            insertion_checks::crossing_warnings(label, &region, &scene.walls, &mut w);
        }
        let expected = crate::forecast::ExpectedParticles::of(&scene);
        insertion_checks::shortfall_warnings(&scene, &expected.streams, &mut w);
        scene.warnings.extend(w);
        // a skin sized to the step only where the default is too thin for it (elsewhere the
        // DEM's default, bitwise as before)
        let r_max = scene.config.max_radius.unwrap_or(0.0);
        if scene.time_step.skin > crate::time_step::SKIN_RADIUS_FRACTION * r_max {
            scene.config.skin = Some(scene.time_step.skin);
        }
        // the plate's wall was the scene's while its time step was bounded; the coupled run
        // adds its own
        if plate_material.is_some() {
            scene.walls.meshes.pop();
        }
        Ok((scene, plate_material))
    }

    /// The scene's `threads`, which must be at least 1.
    pub(crate) fn threads(&self, threads: Option<u32>) -> Result<Option<usize>, SceneError> {
        if threads == Some(0) {
            return Err(self.error(
                "threads",
                0,
                "threads",
                "threads".into(),
                "must be at least 1".into(),
            ));
        }
        Ok(threads.map(|t| t as usize))
    }
}

/// The YAML 3-vector `v` as a nalgebra vector.
fn v3(v: &schema::Vec3) -> Vector3<f64> {
    Vector3::from(vec3(v))
}
