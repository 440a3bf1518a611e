//! Loading a scene: parse, cross-check and convert the DTOs into the DEM's domain types, and
//! choose and check the time step (physics.md §6).
use crate::error::SceneError;
use crate::plate::PlateScene;
use crate::schema::{
    self, vec3, CohesionDto, DistributionDto, FractionBasisDto, NormalDto, RollingDto, SceneDto,
    TangentialDto, VelocityDto,
};
pub use crate::time_step::{TimeStep, DEFAULT_STEP_FACTOR};
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use tephra_dem::insertion::{
    Boundaries, FractionBasis, InsertionFace, InsertionRegion, Pack, PackTarget, SizeClass,
    SizeDistribution, StreamRate, StreamSpec,
};
use tephra_dem::mesh::closest_point_on_triangle;
use tephra_dem::prelude::*;
use tephra_dem::simulation::OVERLAP_LIMIT;
use tephra_dem::walls::{Wall, WallShape};

/// Default viscous damping ratio η_r of `rolling: epsd` (Ai et al. 2011).
pub const DEFAULT_ROLLING_DAMPING: f64 = 0.3;

/// Default position trials per particle of a pack.
pub const DEFAULT_PACK_ATTEMPTS: u64 = 1000;

/// Default position trials per particle and step of a stream.
pub const DEFAULT_STREAM_ATTEMPTS: u64 = 100;

/// Vertices \[m\] and triangles of a surface read from an STL file.
type Surface = (Vec<Vector3<f64>>, Vec<[u32; 3]>);

/// A `stream:` source, inserted by the run loop.
#[derive(Debug, Clone)]
pub struct SceneStream {
    /// Where it is in the scene (`particles[2].stream`).
    pub label: String,
    /// The stream's input (its `end` is at most the duration).
    pub spec: StreamSpec,
}

/// How a `pack:` source went when the scene was loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct PackResult {
    /// Where it is in the scene (`particles[0].pack`).
    pub label: String,
    /// Particles asked for (the count, or the estimate that reaches the volume fraction).
    pub requested: usize,
    /// Particles placed (clear of walls, mesh walls included).
    pub inserted: usize,
}

/// The output schedule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputSchedule {
    /// Simulated seconds between frames and CSV rows.
    pub every: f64,
    /// Whether `.vtp` frames are written.
    pub vtk: bool,
}

/// One row of the pair table (for `tephra check`).
#[derive(Debug, Clone, PartialEq)]
pub struct PairRow {
    /// The two material names.
    pub materials: [String; 2],
    /// The pair's properties.
    pub properties: PairProperties,
}

/// A validated scene, ready to build a [`Simulation`].
#[derive(Debug, Clone)]
pub struct Scene {
    /// The scene file.
    pub file: PathBuf,
    /// Step, gravity and skin.
    pub config: SimulationConfig,
    /// Contact sub-models.
    pub contact: ContactChoice,
    /// Materials and pair properties.
    pub materials: MaterialTable,
    /// Material names, indexed by [`MaterialId`].
    pub material_names: Vec<String>,
    /// The pairs as given in the file.
    pub pairs: Vec<PairRow>,
    /// Initial particles (lattice, list, CSV and pack sources).
    pub particles: Particles,
    /// The pack sources' counts.
    pub packs: Vec<PackResult>,
    /// The stream sources, inserted during the run.
    pub streams: Vec<SceneStream>,
    /// Walls.
    pub walls: WallSet,
    /// Simulated duration \[s\].
    pub duration: f64,
    /// Output schedule.
    pub output: OutputSchedule,
    /// Threads requested by the scene.
    pub threads: Option<usize>,
    /// The time step and its bounds.
    pub time_step: TimeStep,
    /// Non-fatal findings (a step above the customary fractions, initial overlaps, …).
    pub warnings: Vec<String>,
}

impl Scene {
    /// Reads and validates the scene file at `path`.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let source = std::fs::read_to_string(path)
            .map_err(|e| SceneError::at(path, None, "", format!("cannot read the scene: {e}")))?;
        Scene::parse(&source, path)
    }

    /// Validates the particle scene text `source`; `file` names it in errors and anchors
    /// relative paths. A plate scene is an error here: load it with [`SceneFile::parse`].
    pub fn parse(source: &str, file: &Path) -> Result<Scene, SceneError> {
        match SceneFile::parse(source, file)? {
            SceneFile::Particles(scene) => Ok(*scene),
            SceneFile::Plate(_) => Err(Builder { source, file }.error(
                "plate",
                0,
                "plate",
                "plate".into(),
                "a plate scene without particles: load it with `SceneFile`".into(),
            )),
        }
    }

    /// Builds the DEM simulation of this scene (the initial state; the scene is unchanged).
    pub fn build_simulation(&self) -> Result<Simulation, DemError> {
        Simulation::build(
            self.config,
            self.contact,
            self.materials.clone(),
            self.particles.clone(),
            self.walls.clone(),
        )
    }

    /// Number of steps to reach the duration.
    pub fn step_count(&self) -> u64 {
        (self.duration / self.time_step.step - 1e-9).ceil().max(0.0) as u64
    }

    /// Rough memory need of the run \[bytes\]: 420 B per particle (streamed ones included at
    /// their particle rate), between the heap peak (411 B) and the growth of the peak resident
    /// memory from 10 000 to 50 625 particles (428 B) per particle measured on the settled-bed
    /// benchmark with the energy ledger, as scenes book it by default (outputs not counted).
    pub fn memory_estimate(&self) -> usize {
        let streamed: f64 = self
            .streams
            .iter()
            .map(|s| match s.spec.rate {
                StreamRate::ParticlesPerSecond(r) => r * (s.spec.end - s.spec.start),
                StreamRate::KilogramsPerSecond(_) => 0.0,
            })
            .sum();
        420 * (self.particles.len() + streamed as usize)
    }
}

/// A validated scene file: particles (the DEM) or a plate on its own.
#[derive(Debug)]
pub enum SceneFile {
    /// A particle scene.
    Particles(Box<Scene>),
    /// A plate without particles.
    Plate(Box<PlateScene>),
}

impl SceneFile {
    /// Reads and validates the scene file at `path`.
    pub fn load(path: &Path) -> Result<SceneFile, SceneError> {
        let source = std::fs::read_to_string(path)
            .map_err(|e| SceneError::at(path, None, "", format!("cannot read the scene: {e}")))?;
        SceneFile::parse(&source, path)
    }

    /// Validates the scene text `source`; `file` names it in errors and anchors relative paths.
    pub fn parse(source: &str, file: &Path) -> Result<SceneFile, SceneError> {
        let mut dto = deserialize(source, file)?;
        let builder = Builder { source, file };
        match (dto.particles.take(), dto.plate.take()) {
            (Some(particles), None) => Ok(SceneFile::Particles(Box::new(
                builder.build(dto, particles)?,
            ))),
            (None, Some(plate)) => Ok(SceneFile::Plate(Box::new(builder.plate(&dto, plate)?))),
            (Some(_), Some(_)) => Err(builder.error(
                "plate",
                0,
                "plate",
                "plate".into(),
                "a plate with particles (coupling) is not supported yet: remove `particles` to run the plate alone".into(),
            )),
            (None, None) => Err(SceneError::at(
                file,
                None,
                "",
                "the scene has neither `particles` nor `plate`: give one of them",
            )),
        }
    }
}

/// Deserialises the DTOs, turning serde errors into [`SceneError`]s with path and position.
fn deserialize(source: &str, file: &Path) -> Result<SceneDto, SceneError> {
    let de = yaml_serde::Deserializer::from_str(source);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let field = e.path().to_string();
        let field = if field == "." { String::new() } else { field };
        let inner = e.inner();
        let mut reason = inner.to_string();
        if let Some(i) = reason.rfind(" at line ") {
            reason.truncate(i);
        }
        // yaml_serde prefixes the path of the enclosing map; ours is more precise.
        if let Some(i) = reason.find(": ") {
            if !reason[..i].contains(' ') {
                reason = reason[i + 2..].to_string();
            }
        }
        if let Some(hint) = crate::overrides::did_you_mean(&reason) {
            reason.push_str(&hint);
        }
        let mut position = inner.location().map(|l| (l.line(), l.column()));
        // yaml_serde reports a value error at its enclosing map: find the key itself.
        if let (Some((line, column)), Some(key)) = (position, last_key(&field)) {
            let start = offset(source, line, column);
            let unknown = reason.starts_with("unknown field");
            if let Some(at) = find_key(source, start, key, !unknown) {
                position = Some(line_column(source, at));
            }
        }
        SceneError::at(file, position, field, reason)
    })
}

/// The last map key of a dotted path (`a.b[2].c` → `c`), if the path ends in a key.
fn last_key(path: &str) -> Option<&str> {
    let last = path.rsplit('.').next()?;
    (!last.is_empty() && !last.ends_with(']')).then_some(last)
}

/// Byte offset of the 1-based (line, column).
fn offset(source: &str, line: usize, column: usize) -> usize {
    let start: usize = source
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    (start + column.saturating_sub(1)).min(source.len())
}

/// 1-based (line, column) of a byte offset.
pub(crate) fn line_column(source: &str, at: usize) -> (usize, usize) {
    let before = &source[..at];
    let line = before.matches('\n').count() + 1;
    let column = at - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

/// Offset of the first `key:` at or after `from` (of its value if `value`).
pub(crate) fn find_key(source: &str, from: usize, key: &str, value: bool) -> Option<usize> {
    let mut at = from;
    while let Some(k) = find_token(source, at, key) {
        let after = source[k + key.len()..].trim_start_matches([' ', '\t']);
        if let Some(v) = after.strip_prefix(':') {
            return Some(if value {
                source.len() - v.trim_start_matches([' ', '\t']).len()
            } else {
                k
            });
        }
        at = k + key.len();
    }
    None
}

fn is_word(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// Offset of the first whole-word `token` at or after `from`.
pub(crate) fn find_token(source: &str, from: usize, token: &str) -> Option<usize> {
    let b = source.as_bytes();
    let mut at = from;
    while let Some(i) = source[at..].find(token) {
        let k = at + i;
        let end = k + token.len();
        if (k == 0 || !is_word(b[k - 1])) && (end == b.len() || !is_word(b[end])) {
            return Some(k);
        }
        at = end;
    }
    None
}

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

    fn build(&self, dto: SceneDto, sources: Vec<schema::SourceDto>) -> Result<Scene, SceneError> {
        let time = self.required(&dto.time, "time", "{step: auto, duration: …}")?;
        let output = self.required(&dto.output, "output", "{every: …}")?;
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
        let materials: Vec<Material> = dto
            .materials
            .values()
            .map(|m| Material {
                youngs_modulus: m.youngs_modulus.0,
                poisson_ratio: m.poisson_ratio.0,
                density: m.density.0,
            })
            .collect();
        let mut table = MaterialTable::new(materials);
        // Occurrence counters so that repeated names are located at the right entry.
        let mut seen = std::collections::HashMap::<(String, String), usize>::new();
        let mut lookup =
            |section: &str, name: &str, field: String| -> Result<MaterialId, SceneError> {
                let n = seen
                    .entry((section.to_string(), name.to_string()))
                    .or_default();
                let here = *n;
                *n += 1;
                match names.iter().position(|m| m == name) {
                    Some(i) => Ok(MaterialId(i as u16)),
                    None => Err(self.error(
                        section,
                        here,
                        name,
                        field,
                        format!("unknown material `{name}` (defined: {})", names.join(", ")),
                    )),
                }
            };

        // Pairs.
        let mut pairs = Vec::new();
        for (k, p) in dto.pairs.iter().enumerate() {
            let a = lookup("pairs", &p.materials[0], format!("pairs[{k}].materials"))?;
            let b = lookup("pairs", &p.materials[1], format!("pairs[{k}].materials"))?;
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

        // Walls.
        let mut walls = WallSet::default();
        let mut wall_materials = Vec::new();
        for (k, w) in dto.walls.iter().enumerate() {
            let field = |f: &str| format!("walls[{k}].{f}");
            let material = lookup("walls", &w.material, field("material"))?;
            wall_materials.push(material);
            let wall_material = WallMaterial {
                material,
                rigid: w.rigid,
            };
            if walls.walls.iter().any(|o| o.name == w.name)
                || walls.meshes.iter().any(|o| o.name == w.name)
            {
                return Err(self.error(
                    "walls",
                    1,
                    &w.name,
                    field("name"),
                    format!("wall name `{}` is used twice", w.name),
                ));
            }
            if w.mesh.is_none() && (w.motion.is_some() || w.surface_velocity.is_some()) {
                return Err(self.error(
                    "walls",
                    0,
                    &w.name,
                    field(if w.motion.is_some() {
                        "motion"
                    } else {
                        "surface_velocity"
                    }),
                    "`motion` and `surface_velocity` apply to a `mesh` wall only".into(),
                ));
            }
            let shape = match (&w.plane, &w.cylinder, &w.mesh) {
                (None, None, Some(m)) => {
                    walls
                        .meshes
                        .push(self.mesh_wall(w, m, wall_material, &field)?);
                    continue;
                }
                (Some(p), None, None) => {
                    let plane = PlaneWall {
                        point: v3(&p.point),
                        normal: self.unit(&p.normal, &w.name, field("plane.normal"))?,
                        velocity: w.velocity.as_ref().map_or(Vector3::zeros(), v3),
                    };
                    if let Some(v_n) = plane.normal_velocity() {
                        return Err(self.error(
                            "walls",
                            0,
                            &w.name,
                            field("velocity"),
                            format!(
                                "a plane cannot move: its velocity has the normal part {v_n} m/s; \
                                 give a surface velocity in the plane"
                            ),
                        ));
                    }
                    WallShape::Plane(plane)
                }
                (None, Some(c), None) => {
                    if w.velocity.is_some() {
                        return Err(self.error(
                            "walls",
                            0,
                            &w.name,
                            field("velocity"),
                            "a cylinder takes `angular_velocity`, not `velocity`".into(),
                        ));
                    }
                    WallShape::Cylinder(CylinderWall {
                        axis_point: v3(&c.axis_point),
                        axis: self.unit(&c.axis, &w.name, field("cylinder.axis"))?,
                        radius: c.radius.0,
                        angular_velocity: c.angular_velocity.map_or(0.0, |a| a.0),
                    })
                }
                _ => {
                    return Err(self.error(
                        "walls",
                        0,
                        &w.name,
                        format!("walls[{k}]"),
                        "give exactly one of `plane`, `cylinder` and `mesh`".into(),
                    ))
                }
            };
            walls.push(Wall::new(w.name.clone(), shape, wall_material));
        }
        let shapes: Vec<WallShape> = walls.walls.iter().map(|w| w.shape).collect();

        // Particles.
        let mut particles = Particles::default();
        let mut warnings = Vec::new();
        let (mut packs, mut streams) = (Vec::new(), Vec::new());
        let mut stream_materials = Vec::new();
        let mut max_radius: f64 = 0.0;
        // sources placed as given (lattice, list, csv) are checked against the walls; the
        // counts of each kind so far locate a source's line
        let (mut lattices, mut list_entries, mut csvs) = (0, 0, 0);
        for (k, s) in sources.iter().enumerate() {
            let field = format!("particles[{k}]");
            let first = particles.len();
            match (&s.lattice, &s.list, &s.csv, &s.pack, &s.stream) {
                (None, None, None, Some(pk), None) => {
                    let label = format!("{field}.pack");
                    let n = packs.len();
                    let distribution = self.distribution(&pk.distribution, &label, &mut lookup)?;
                    let region = match (&pk.region.box_region, &pk.region.cylinder) {
                        (Some(b), None) => InsertionRegion::Box {
                            min: v3(&b.min),
                            max: v3(&b.max),
                        },
                        (None, Some(c)) => InsertionRegion::Cylinder {
                            base_center: v3(&c.base_center),
                            axis: v3(&c.axis),
                            radius: c.radius.0,
                            height: c.height.0,
                        },
                        _ => {
                            return Err(self.error(
                                "particles",
                                n,
                                "region",
                                format!("{label}.region"),
                                "give exactly one of `box` and `cylinder`".into(),
                            ))
                        }
                    };
                    let target = match (pk.count, pk.volume_fraction) {
                        (Some(c), None) => PackTarget::Count(c as usize),
                        (None, Some(f)) => PackTarget::VolumeFraction(f.0),
                        _ => {
                            return Err(self.error(
                                "particles",
                                n,
                                "pack",
                                label,
                                "give exactly one of `count` and `volume_fraction`".into(),
                            ))
                        }
                    };
                    let pack = Pack {
                        region,
                        target,
                        distribution,
                        velocity: pk.velocity.as_ref().map_or(Vector3::zeros(), v3),
                        seed: pk.seed,
                        max_attempts: pk.max_attempts.unwrap_or(DEFAULT_PACK_ATTEMPTS) as usize,
                    };
                    let meshes: Vec<&TriangleMesh> = walls.meshes.iter().map(|m| &m.mesh).collect();
                    let boundaries = Boundaries {
                        shapes: &shapes,
                        meshes: &meshes,
                    };
                    let report = pack
                        .generate(&particles.position, &particles.radius, boundaries, &table)
                        .map_err(|e| {
                            self.error("particles", n, "pack", label.clone(), e.to_string())
                        })?;
                    if let Some(reason) = &report.shortfall_reason {
                        warnings.push(format!(
                            "{label}: placed {} of {}: {reason}",
                            report.inserted, report.requested
                        ));
                    }
                    for t in &report.particles {
                        particles.push(t.position, t.velocity, t.radius, t.material, &table);
                    }
                    packs.push(PackResult {
                        label,
                        requested: report.requested,
                        inserted: report.particles.len(),
                    });
                }
                (None, None, None, None, Some(st)) => {
                    let label = format!("{field}.stream");
                    let n = streams.len();
                    let distribution = self.distribution(&st.distribution, &label, &mut lookup)?;
                    max_radius = max_radius.max(distribution.max_radius());
                    stream_materials.extend(
                        crate::time_step::distribution_minima(&distribution)
                            .into_iter()
                            .map(|r| r.0),
                    );
                    let face = self.face(&st.face, &label, n)?;
                    let rate = match (st.rate.particles_per_second, st.rate.kilograms_per_second) {
                        (Some(r), None) => StreamRate::ParticlesPerSecond(r.0),
                        (None, Some(r)) => StreamRate::KilogramsPerSecond(r.0),
                        _ => return Err(self.error(
                            "particles",
                            n,
                            "rate",
                            format!("{label}.rate"),
                            "give exactly one of `particles_per_second` and `kilograms_per_second`"
                                .into(),
                        )),
                    };
                    let start = st.start.map_or(0.0, |s| s.0);
                    let end = st.end.map_or(time.duration.0, |e| e.0.min(time.duration.0));
                    let spec = StreamSpec {
                        face,
                        extrusion: st.extrusion.0,
                        rate,
                        velocity: st.velocity.as_ref().map_or(Vector3::zeros(), v3),
                        distribution,
                        seed: st.seed,
                        start,
                        end: end.max(start),
                        max_attempts_per_particle: st
                            .max_attempts
                            .unwrap_or(DEFAULT_STREAM_ATTEMPTS)
                            as usize,
                    };
                    // The stream checks its own input (fractions, room in the extrusion, …).
                    tephra_dem::insertion::Stream::new(spec.clone(), &table).map_err(|e| {
                        self.error("particles", n, "stream", label.clone(), e.to_string())
                    })?;
                    streams.push(SceneStream { label, spec });
                }
                (Some(l), None, None, None, None) => {
                    let m = lookup(
                        "particles",
                        &l.material,
                        format!("{field}.lattice.material"),
                    )?;
                    let jitter = l.jitter.map_or(0.0, |j| j.0);
                    if l.spacing.0 - 2.0 * jitter < 2.0 * l.radius.0 {
                        warnings.push(format!(
                            "{field}.lattice: spacing {} − 2 × jitter {} is less than the diameter {}: spheres may overlap initially",
                            l.spacing.0, jitter, 2.0 * l.radius.0
                        ));
                    }
                    let mut rng = rand_pcg::Pcg64::seed_from_u64(l.seed);
                    let (o, v) = (
                        v3(&l.origin),
                        l.velocity.as_ref().map_or(Vector3::zeros(), v3),
                    );
                    for z in 0..l.counts[2] {
                        for y in 0..l.counts[1] {
                            for x in 0..l.counts[0] {
                                let mut p =
                                    o + Vector3::new(x as f64, y as f64, z as f64) * l.spacing.0;
                                if jitter > 0.0 {
                                    p +=
                                        Vector3::from_fn(|_, _| rng.random_range(-jitter..=jitter));
                                }
                                particles.push(p, v, l.radius.0, m, &table);
                            }
                        }
                    }
                    let at = |_| (format!("{field}.lattice"), "lattice", lattices);
                    self.clear_of_walls(&particles, first, &walls, at, &mut warnings)?;
                    lattices += 1;
                }
                (None, Some(list), None, None, None) => {
                    for (i, p) in list.iter().enumerate() {
                        let m = lookup(
                            "particles",
                            &p.material,
                            format!("{field}.list[{i}].material"),
                        )?;
                        let v = p.velocity.as_ref().map_or(Vector3::zeros(), v3);
                        particles.push(v3(&p.position), v, p.radius.0, m, &table);
                    }
                    let at = |i| (format!("{field}.list[{i}]"), "position", list_entries + i);
                    self.clear_of_walls(&particles, first, &walls, at, &mut warnings)?;
                    list_entries += list.len();
                }
                (None, None, Some(c), None, None) => {
                    let m = lookup("particles", &c.material, format!("{field}.csv.material"))?;
                    let path = self.file.parent().unwrap_or(Path::new("")).join(&c.file);
                    let bed = tephra_io::csv::read_particle_csv(&path).map_err(|e| {
                        self.error(
                            "particles",
                            0,
                            &c.file,
                            format!("{field}.csv.file"),
                            e.to_string(),
                        )
                    })?;
                    for i in 0..bed.len() {
                        let v = bed.velocity.as_ref().map_or([0.0; 3], |v| v[i]);
                        particles.push(bed.position[i].into(), v.into(), bed.radius[i], m, &table);
                    }
                    let at = |i| (format!("{field}.csv[{i}]"), "csv", csvs);
                    self.clear_of_walls(&particles, first, &walls, at, &mut warnings)?;
                    csvs += 1;
                }
                _ => {
                    return Err(self.error(
                        "particles",
                        0,
                        "particles",
                        field,
                        "give exactly one of `lattice`, `list`, `csv`, `pack` and `stream`".into(),
                    ))
                }
            }
        }
        if particles.is_empty() && streams.is_empty() {
            return Err(self.error(
                "particles",
                0,
                "particles",
                "particles".into(),
                "the scene has no particles".into(),
            ));
        }
        let max_radius = particles.radius.iter().copied().fold(max_radius, f64::max);

        // Every pair in use must be given; wall–wall pairs never meet, so they get placeholders.
        let mut used_particle: Vec<MaterialId> = particles.material.clone();
        used_particle.extend(stream_materials);
        used_particle.sort();
        used_particle.dedup();
        let mut used_wall = wall_materials.clone();
        used_wall.sort();
        used_wall.dedup();
        for &a in &used_particle {
            for &b in used_particle.iter().chain(&used_wall) {
                if table.pair(a, b).is_none() {
                    let (na, nb) = (&names[a.0 as usize], &names[b.0 as usize]);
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

        let contact = ContactChoice {
            normal: match (dto.contact.normal, dto.contact.characteristic_velocity) {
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
            tangential: match dto.contact.tangential {
                TangentialDto::History => TangentialChoice::History,
                TangentialDto::None => TangentialChoice::None,
            },
            no_attraction: dto.contact.no_attraction,
            no_tangential_damping: !dto.contact.tangential_damping.unwrap_or(true),
            no_energy_ledger: !dto.contact.energy_ledger.unwrap_or(true),
            velocity: match dto.contact.velocity {
                VelocityDto::Lagged => ContactVelocity::Lagged,
                VelocityDto::Predicted => ContactVelocity::Predicted,
            },
            cohesion: match dto.contact.cohesion {
                CohesionDto::None => CohesionChoice::None,
                CohesionDto::Sjkr => CohesionChoice::Sjkr,
            },
            rolling: match (dto.contact.rolling, dto.contact.rolling_damping) {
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
        };
        contact_warnings(&contact, &pairs, &mut warnings);
        let gravity = dto
            .gravity
            .as_ref()
            .map_or(Vector3::new(0.0, 0.0, -9.81), v3);
        let threads = self.threads(dto.threads)?;

        let mut scene = Scene {
            file: self.file.to_path_buf(),
            config: SimulationConfig {
                time_step: 0.0,
                gravity,
                skin: dto.neighbor.skin.map(|s| s.0),
                max_radius: Some(max_radius),
            },
            contact,
            materials: table,
            material_names: names,
            pairs,
            particles,
            packs,
            streams,
            walls,
            duration: time.duration.0,
            output: OutputSchedule {
                every: output.every.0,
                vtk: output.vtk,
            },
            threads,
            time_step: TimeStep {
                step: 0.0,
                auto: true,
                rayleigh_time: 0.0,
                hertz_time: None,
                max_speed: 0.0,
                bounds: Default::default(),
            },
            warnings,
        };
        let mut w = Vec::new();
        scene.time_step = self.time_step(&scene, &time, &mut w)?;
        scene.warnings.extend(w);
        scene.config.time_step = scene.time_step.step;
        Ok(scene)
    }

    /// Checks the particles from `first` on, placed as the scene gives them, against the
    /// `walls`: a particle whose centre lies behind a wall, or that overlaps one by more than
    /// [`OVERLAP_LIMIT`] of its radius (the run would stop at its first step), is an error
    /// naming the wall, the particle (`at(i)` of its `i`-th particle in the source: field
    /// path, and the token and its occurrence after `particles:` that locate its line) and
    /// the overlap; a smaller overlap is a warning. Mesh walls are two-sided: only the overlap
    /// counts.
    fn clear_of_walls(
        &self,
        particles: &Particles,
        first: usize,
        walls: &WallSet,
        at: impl Fn(usize) -> (String, &'static str, usize),
        warnings: &mut Vec<String>,
    ) -> Result<(), SceneError> {
        let mut scratch = Vec::new();
        for i in first..particles.len() {
            let (x, r) = (particles.position[i], particles.radius[i]);
            // per wall: name, distance from the surface to the centre [m] (negative behind)
            let planes = walls
                .walls
                .iter()
                .map(|w| (&w.name, w.shape.distance(&x).0));
            let meshes = walls.meshes.iter().map(|m| {
                m.mesh.candidates(&x, r, &mut scratch);
                let d = scratch
                    .iter()
                    .map(|&t| {
                        let [a, b, c] =
                            m.mesh.triangles()[t as usize].map(|v| m.mesh.vertices()[v as usize]);
                        (closest_point_on_triangle(&x, &a, &b, &c).0 - x).norm()
                    })
                    .fold(f64::INFINITY, f64::min);
                (&m.name, d)
            });
            for (name, d) in planes.chain(meshes).collect::<Vec<_>>() {
                let overlap = r - d;
                if overlap <= 0.0 {
                    continue;
                }
                let (field, token, n) = at(i - first);
                let place = format!("the particle at {:?} (radius {r})", x.as_slice());
                let reason = if d < 0.0 {
                    format!(
                        "{place} lies behind wall `{name}`: its centre is {:e} m on the far side",
                        -d
                    )
                } else {
                    format!("{place} overlaps wall `{name}` by {overlap:e} m")
                };
                if overlap > OVERLAP_LIMIT * r {
                    return Err(self.error(
                        "particles",
                        n,
                        token,
                        field,
                        format!("{reason}, more than {OVERLAP_LIMIT} of its radius: the run would stop at its first step; move it clear of the wall"),
                    ));
                }
                warnings.push(format!(
                    "{field}: {reason}: the wall pushes it out at the first step"
                ));
            }
        }
        Ok(())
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

    /// The vertices (scaled, then translated) and triangles of the STL `file` (relative to
    /// the scene file); an error in `section` names the file.
    fn read_mesh(
        &self,
        section: &str,
        file: &str,
        scale: Option<schema::Positive>,
        translate: Option<&schema::Vec3>,
        field: String,
    ) -> Result<Surface, SceneError> {
        let path = self.file.parent().unwrap_or(Path::new("")).join(file);
        let mesh = tephra_io::stl::read_stl(&path).map_err(|e| {
            self.error(
                section,
                0,
                file,
                field,
                format!("cannot read the mesh `{file}`: {e}"),
            )
        })?;
        let (scale, offset) = (
            scale.map_or(1.0, |s| s.0),
            translate.map_or(Vector3::zeros(), v3),
        );
        let vertices = mesh
            .vertices
            .iter()
            .map(|x| Vector3::from(*x) * scale + offset)
            .collect();
        Ok((vertices, mesh.triangles))
    }

    /// The mesh wall of entry `w` (`m` its `mesh:`).
    fn mesh_wall(
        &self,
        w: &schema::WallDto,
        m: &schema::MeshFileDto,
        material: WallMaterial,
        field: &dyn Fn(&str) -> String,
    ) -> Result<MeshWall, SceneError> {
        if w.velocity.is_some() {
            return Err(self.error(
                "walls",
                0,
                &w.name,
                field("velocity"),
                "a mesh takes `motion` or `surface_velocity`, not `velocity`".into(),
            ));
        }
        let (vertices, triangles) = self.read_mesh(
            "walls",
            &m.file,
            m.scale,
            m.translate.as_ref(),
            field("mesh.file"),
        )?;
        let mut mesh = TriangleMesh::try_new(vertices, triangles).map_err(|e| {
            self.error(
                "walls",
                0,
                &m.file,
                field("mesh.file"),
                format!("the mesh `{}` is unusable: {e}", m.file),
            )
        })?;
        if let Some(v) = &w.surface_velocity {
            mesh.set_surface_velocity(v3(v));
        }
        let motion = match &w.motion {
            None => MeshMotion::Static,
            Some(schema::MotionDto {
                rotation: Some(r),
                translation: None,
            }) => MeshMotion::Rotation {
                point: v3(&r.point),
                axis: self.unit(&r.axis, &w.name, field("motion.rotation.axis"))?,
                angular_velocity: r.angular_velocity.0,
            },
            Some(schema::MotionDto {
                rotation: None,
                translation: Some(t),
            }) => MeshMotion::Translation {
                velocity: v3(&t.velocity),
            },
            Some(_) => {
                return Err(self.error(
                    "walls",
                    0,
                    &w.name,
                    field("motion"),
                    "give exactly one of `rotation` and `translation`".into(),
                ))
            }
        };
        Ok(MeshWall::new(w.name.clone(), mesh, material, motion))
    }

    /// The size distribution of source `label`, materials resolved through `lookup`.
    fn distribution(
        &self,
        d: &DistributionDto,
        label: &str,
        lookup: &mut dyn FnMut(&str, &str, String) -> Result<MaterialId, SceneError>,
    ) -> Result<SizeDistribution, SceneError> {
        let field = format!("{label}.distribution");
        let mut material = |name: &str, f: &str| lookup("particles", name, format!("{field}.{f}"));
        Ok(
            match (
                (&d.radius, &d.material),
                &d.discrete,
                &d.uniform,
                &d.normal,
                &d.lognormal,
            ) {
                ((Some(r), Some(m)), None, None, None, None) => SizeDistribution::Discrete {
                    classes: vec![SizeClass {
                        radius: r.0,
                        material: material(m, "material")?,
                        fraction: 1.0,
                    }],
                    by: FractionBasis::Number,
                },
                ((None, None), Some(c), None, None, None) => SizeDistribution::Discrete {
                    classes: c
                        .classes
                        .iter()
                        .enumerate()
                        .map(|(i, c)| {
                            Ok(SizeClass {
                                radius: c.radius.0,
                                material: material(
                                    &c.material,
                                    &format!("discrete.classes[{i}].material"),
                                )?,
                                fraction: c.fraction.0,
                            })
                        })
                        .collect::<Result<_, SceneError>>()?,
                    by: match c.by {
                        FractionBasisDto::Mass => FractionBasis::Mass,
                        FractionBasisDto::Number => FractionBasis::Number,
                    },
                },
                ((None, None), None, Some(u), None, None) => SizeDistribution::Uniform {
                    min: u.min.0,
                    max: u.max.0,
                    material: material(&u.material, "uniform.material")?,
                },
                ((None, None), None, None, Some(n), None) => SizeDistribution::Normal {
                    mean: n.mean.0,
                    std: n.std.0,
                    min: n.min.0,
                    max: n.max.0,
                    material: material(&n.material, "normal.material")?,
                },
                ((None, None), None, None, None, Some(l)) => SizeDistribution::LogNormal {
                    median: l.median.0,
                    sigma: l.sigma.0,
                    min: l.min.0,
                    max: l.max.0,
                    material: material(&l.material, "lognormal.material")?,
                },
                _ => {
                    return Err(self.error(
                        "particles",
                        0,
                        "distribution",
                        field,
                        "give `radius` with `material`, or exactly one of `discrete`, `uniform`, `normal` and `lognormal`".into(),
                    ))
                }
            },
        )
    }

    /// The insertion face of the `n`-th stream `label`.
    fn face(
        &self,
        f: &schema::FaceDto,
        label: &str,
        n: usize,
    ) -> Result<InsertionFace, SceneError> {
        Ok(match (&f.rectangle, &f.disk, &f.mesh_triangle) {
            (Some(r), None, None) => InsertionFace::Rectangle {
                center: v3(&r.center),
                u: v3(&r.u),
                v: v3(&r.v),
                normal: v3(&r.normal),
            },
            (None, Some(d), None) => InsertionFace::Disk {
                center: v3(&d.center),
                normal: v3(&d.normal),
                radius: d.radius.0,
            },
            (None, None, Some(m)) => {
                let field = format!("{label}.face.mesh_triangle");
                let (vertices, triangles) = self.read_mesh(
                    "particles",
                    &m.file,
                    m.scale,
                    m.translate.as_ref(),
                    format!("{field}.file"),
                )?;
                let Some(t) = triangles.get(m.index as usize) else {
                    return Err(self.error(
                        "particles",
                        0,
                        "index",
                        format!("{field}.index"),
                        format!(
                            "the mesh `{}` has {} triangles (0-based index)",
                            m.file,
                            triangles.len()
                        ),
                    ));
                };
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                InsertionFace::Triangle { a, b, c }
            }
            _ => {
                return Err(self.error(
                    "particles",
                    n,
                    "face",
                    format!("{label}.face"),
                    "give exactly one of `rectangle`, `disk` and `mesh_triangle`".into(),
                ))
            }
        })
    }

    /// `v` normalised, or an error for a zero vector.
    fn unit(
        &self,
        v: &schema::Vec3,
        wall: &str,
        field: String,
    ) -> Result<Vector3<f64>, SceneError> {
        let v = v3(v);
        let n = v.norm();
        if n == 0.0 {
            return Err(self.error(
                "walls",
                0,
                wall,
                field,
                "must not be the zero vector".into(),
            ));
        }
        Ok(v / n)
    }

    /// Chooses Δt and checks it against every sub-model's bound (`crate::time_step`).
    fn time_step(
        &self,
        scene: &Scene,
        time: &schema::TimeDto,
        warnings: &mut Vec<String>,
    ) -> Result<TimeStep, SceneError> {
        crate::time_step::choose(scene, time, warnings)
            .map_err(|(field, path, reason)| self.error("time", 0, field, path, reason))
    }
}

/// Warnings for a contact model whose pair parameters are all zero, and the converse.
fn contact_warnings(contact: &ContactChoice, pairs: &[PairRow], warnings: &mut Vec<String>) {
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

/// Offset of a top-level `key:` at the start of a line.
pub(crate) fn find_line_key(source: &str, key: &str) -> Option<usize> {
    let mut at = 0;
    for line in source.split_inclusive('\n') {
        if line
            .strip_prefix(key)
            .is_some_and(|r| r.trim_start().starts_with(':'))
        {
            return Some(at);
        }
        at += line.len();
    }
    None
}

fn v3(v: &schema::Vec3) -> Vector3<f64> {
    Vector3::from(vec3(v))
}
