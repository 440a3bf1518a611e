//! Materials and pairs: the material table, the pair properties, the pairs in use and the
//! contact sub-models.
use super::Builder;
use crate::error::SceneError;
use crate::scene::{find_line_key, line_column, PairRow};
use crate::schema::{
    self, CohesionDto, NormalDto, RollingDto, SceneDto, TangentialDto, VelocityDto,
};
use tephra_dem::prelude::*;

/// Default viscous damping ratio η_r of `rolling: epsd` (Ai et al. 2011).
pub const DEFAULT_ROLLING_DAMPING: f64 = 0.3;

/// The scene's material names, resolved to [`MaterialId`]s; counts the occurrences of each
/// name per section so that an error locates the right entry.
pub(crate) struct MaterialNames {
    /// Material names, indexed by [`MaterialId`].
    names: Vec<String>,
    /// Occurrences so far of (section, name).
    seen: std::collections::HashMap<(String, String), usize>,
}

impl MaterialNames {
    /// The id of material `name` referenced in `section` (`field` names the reference), or
    /// an error at that reference listing the defined names.
    pub(crate) fn id(
        &mut self,
        builder: &Builder,
        section: &str,
        name: &str,
        field: String,
    ) -> Result<MaterialId, SceneError> {
        let n = self
            .seen
            .entry((section.to_string(), name.to_string()))
            .or_default();
        let here = *n;
        *n += 1;
        match self.names.iter().position(|m| m == name) {
            Some(i) => Ok(MaterialId(i as u16)),
            None => Err(builder.error(
                section,
                here,
                name,
                field,
                format!(
                    "unknown material `{name}` (defined: {})",
                    self.names.join(", ")
                ),
            )),
        }
    }

    /// The name of material `id`.
    pub(crate) fn name(&self, id: MaterialId) -> &str {
        &self.names[id.0 as usize]
    }

    /// The material table of `dto`'s materials (no pairs yet).
    pub(crate) fn table(&self, dto: &SceneDto) -> MaterialTable {
        MaterialTable::new(
            dto.materials
                .values()
                .map(|m| Material {
                    youngs_modulus: m.youngs_modulus.0,
                    poisson_ratio: m.poisson_ratio.0,
                    density: m.density.0,
                })
                .collect(),
        )
    }

    /// The names, indexed by [`MaterialId`].
    pub(crate) fn into_names(self) -> Vec<String> {
        self.names
    }
}

impl Builder<'_> {
    /// The material names of `dto` (at most `u16::MAX`).
    pub(crate) fn material_names(&self, dto: &SceneDto) -> Result<MaterialNames, SceneError> {
        let names: Vec<String> = dto.materials.keys().cloned().collect();
        if names.len() > u16::MAX as usize {
            return Err(self.error(
                "materials",
                0,
                "materials",
                "materials".into(),
                "too many materials".into(),
            ));
        }
        Ok(MaterialNames {
            names,
            seen: Default::default(),
        })
    }

    /// Sets the `pairs:` entries into `table` (each pair at most once); the rows as given.
    pub(crate) fn pairs(
        &self,
        entries: &[schema::PairDto],
        names: &mut MaterialNames,
        table: &mut MaterialTable,
    ) -> Result<Vec<PairRow>, SceneError> {
        let mut pairs = Vec::new();
        for (k, p) in entries.iter().enumerate() {
            let a = names.id(
                self,
                "pairs",
                &p.materials[0],
                format!("pairs[{k}].materials"),
            )?;
            let b = names.id(
                self,
                "pairs",
                &p.materials[1],
                format!("pairs[{k}].materials"),
            )?;
            let properties = PairProperties {
                rolling_friction: p.rolling_friction.map_or(0.0, |r| r.0),
                cohesion_energy_density: p.cohesion_energy_density.map_or(0.0, |c| c.0),
                ..PairProperties::new(p.restitution.0, p.friction.0)
            };
            if table.pair(a, b).is_some() {
                return Err(self.error(
                    "pairs",
                    0,
                    &p.materials[0],
                    format!("pairs[{k}]"),
                    format!(
                        "the pair [{}, {}] is given twice",
                        p.materials[0], p.materials[1]
                    ),
                ));
            }
            table.set_pair(a, b, properties).map_err(|e| {
                SceneError::at(self.file, None, format!("pairs[{k}]"), e.to_string())
            })?;
            pairs.push(PairRow {
                materials: p.materials.clone(),
                properties,
            });
        }
        Ok(pairs)
    }

    /// Checks that every pair in use is given (particle materials, streamed ones included,
    /// against each other and the walls'); wall–wall pairs never meet and get placeholders.
    pub(crate) fn complete_pairs(
        &self,
        particle_materials: &[MaterialId],
        stream_materials: &[MaterialId],
        wall_materials: &[MaterialId],
        names: &MaterialNames,
        table: &mut MaterialTable,
    ) -> Result<(), SceneError> {
        let mut used_particle: Vec<MaterialId> = particle_materials.to_vec();
        used_particle.extend_from_slice(stream_materials);
        used_particle.sort();
        used_particle.dedup();
        let mut used_wall = wall_materials.to_vec();
        used_wall.sort();
        used_wall.dedup();
        for &a in &used_particle {
            for &b in used_particle.iter().chain(&used_wall) {
                if table.pair(a, b).is_none() {
                    let (na, nb) = (names.name(a), names.name(b));
                    return Err(SceneError::at(
                        self.file,
                        find_line_key(self.source, "pairs").map(|o| line_column(self.source, o)),
                        "pairs",
                        format!("no entry for the materials in use [{na}, {nb}]: add `- {{materials: [{na}, {nb}], restitution: …, friction: …}}`"),
                    ));
                }
            }
        }
        for &a in &used_wall {
            for &b in &used_wall {
                if table.pair(a, b).is_none() {
                    let placeholder = PairProperties::new(1.0, 0.0);
                    table
                        .set_pair(a, b, placeholder)
                        .expect("valid placeholder pair");
                }
            }
        }
        Ok(())
    }

    /// The contact sub-models of `contact:`.
    pub(crate) fn contact(
        &self,
        contact: &schema::ContactDto,
    ) -> Result<ContactChoice, SceneError> {
        Ok(ContactChoice {
            normal: match (contact.normal, contact.characteristic_velocity) {
                (NormalDto::Hertz, None) => NormalChoice::Hertz,
                (NormalDto::Hooke, Some(v)) => NormalChoice::Hooke {
                    characteristic_velocity: v.0,
                },
                (NormalDto::Hertz, Some(_)) => {
                    return Err(self.error(
                        "contact",
                        0,
                        "characteristic_velocity",
                        "contact.characteristic_velocity".into(),
                        "applies to `normal: hooke` only".into(),
                    ))
                }
                (NormalDto::Hooke, None) => {
                    return Err(self.error(
                        "contact",
                        0,
                        "hooke",
                        "contact.characteristic_velocity".into(),
                        "`normal: hooke` needs `characteristic_velocity: <m/s>`".into(),
                    ))
                }
            },
            tangential: match contact.tangential {
                TangentialDto::History => TangentialChoice::History,
                TangentialDto::None => TangentialChoice::None,
            },
            no_attraction: contact.no_attraction,
            no_tangential_damping: !contact.tangential_damping.unwrap_or(true),
            no_energy_ledger: !contact.energy_ledger.unwrap_or(true),
            velocity: match contact.velocity {
                VelocityDto::Lagged => ContactVelocity::Lagged,
                VelocityDto::Predicted => ContactVelocity::Predicted,
            },
            cohesion: match contact.cohesion {
                CohesionDto::None => CohesionChoice::None,
                CohesionDto::Sjkr => CohesionChoice::Sjkr,
            },
            rolling: match (contact.rolling, contact.rolling_damping) {
                (RollingDto::None, None) => RollingChoice::None,
                (RollingDto::Cdt, None) => RollingChoice::ConstantTorque,
                (RollingDto::Epsd, d) => RollingChoice::ElasticPlastic {
                    damping_ratio: d.map_or(DEFAULT_ROLLING_DAMPING, |d| d.0),
                },
                (_, Some(_)) => {
                    return Err(self.error(
                        "contact",
                        0,
                        "rolling_damping",
                        "contact.rolling_damping".into(),
                        "applies to `rolling: epsd` only".into(),
                    ))
                }
            },
        })
    }
}

/// Warnings for a contact model whose pair parameters are all zero, and the converse.
pub(crate) fn contact_warnings(
    contact: &ContactChoice,
    pairs: &[PairRow],
    warnings: &mut Vec<String>,
) {
    let any_cohesion = pairs
        .iter()
        .any(|p| p.properties.cohesion_energy_density > 0.0);
    let any_rolling = pairs.iter().any(|p| p.properties.rolling_friction > 0.0);
    match (contact.cohesion, any_cohesion) {
        (CohesionChoice::Sjkr, false) => warnings.push(
            "contact.cohesion: sjkr, but every pair has cohesion_energy_density 0: no cohesion acts"
                .into(),
        ),
        (CohesionChoice::None, true) => warnings.push(
            "pairs give cohesion_energy_density, but contact.cohesion is none: it is ignored"
                .into(),
        ),
        _ => {}
    }
    match (contact.rolling, any_rolling) {
        (RollingChoice::None, true) => warnings.push(
            "pairs give rolling_friction, but contact.rolling is none: it is ignored".into(),
        ),
        (RollingChoice::None, false) | (_, true) => {}
        (_, false) => warnings.push(
            "contact.rolling is set, but every pair has rolling_friction 0: no rolling resistance acts"
                .into(),
        ),
    }
}
