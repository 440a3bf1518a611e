//! Loading a scene: parse, cross-check and convert the DTOs into the DEM's domain types, and
//! choose and check the time step (physics.md §6).
use crate::build::Builder;
pub use crate::build::{DEFAULT_PACK_ATTEMPTS, DEFAULT_ROLLING_DAMPING, DEFAULT_STREAM_ATTEMPTS};
use crate::coupled::CoupledScene;
use crate::error::SceneError;
use crate::plate::PlateScene;
use crate::schema::SceneDto;
pub use crate::time_step::{TimeStep, DEFAULT_STEP_FACTOR};
use std::path::{Path, PathBuf};
use tephra_dem::insertion::StreamSpec;
use tephra_dem::prelude::*;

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
    /// The region it filled.
    pub region: tephra_dem::insertion::InsertionRegion,
}

/// The output schedule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputSchedule {
    /// Simulated seconds between frames and CSV rows.
    pub every: f64,
    /// Whether `.vtp` frames are written.
    pub vtk: bool,
    /// Simulated seconds between checkpoints \[s\] (`None`: only on an interrupt).
    pub checkpoint_every: Option<f64>,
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
    /// The scene file, which relative paths resolve against.
    pub file: PathBuf,
    /// The text the scene was parsed from (overrides applied): what a run writes to
    /// `run_scene.yaml` and its checkpoints identify by hash.
    pub source: String,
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
    /// What stops the run besides a non-finite state (`limits:`, `domain:`).
    pub limits: tephra_dem::simulation::Limits,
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
    /// relative paths. A plate scene, alone or coupled, is an error here: load it with
    /// [`SceneFile::parse`].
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
            SceneFile::Coupled(_) => Err(Builder { source, file }.error(
                "plate",
                0,
                "plate",
                "plate".into(),
                "a plate with particles (coupled): load it with `SceneFile`".into(),
            )),
        }
    }

    /// Builds the DEM simulation of this scene (the initial state; the scene is unchanged).
    pub fn build_simulation(&self) -> Result<Simulation, DemError> {
        let mut sim = Simulation::build(
            self.config,
            self.contact,
            self.materials.clone(),
            self.particles.clone(),
            self.walls.clone(),
        )?;
        sim.set_limits(self.limits)?;
        Ok(sim)
    }

    /// Number of steps to reach the duration.
    pub fn step_count(&self) -> u64 {
        (self.duration / self.time_step.step - 1e-9).ceil().max(0.0) as u64
    }
}

/// A validated scene file: particles (the DEM) or a plate on its own.
#[derive(Debug)]
pub enum SceneFile {
    /// A particle scene.
    Particles(Box<Scene>),
    /// A plate without particles.
    Plate(Box<PlateScene>),
    /// Particles on a plate, coupled.
    Coupled(Box<CoupledScene>),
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
            (Some(_), None) if dto.coupling.is_some() => Err(builder.error(
                "coupling",
                0,
                "coupling",
                "coupling".into(),
                "`coupling` needs a `plate:` section to couple the particles to".into(),
            )),
            (Some(particles), None) => Ok(SceneFile::Particles(Box::new(
                builder.build(dto, particles)?,
            ))),
            (None, Some(plate)) => Ok(SceneFile::Plate(Box::new(builder.plate(&dto, plate)?))),
            (Some(particles), Some(plate)) => Ok(SceneFile::Coupled(Box::new(
                builder.coupled(dto, particles, plate)?,
            ))),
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
    crate::yaml_check::precheck(source, file)?;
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
    // the parser counts columns in characters: the byte offset of the column's character, so
    // that the offset never falls inside a multi-byte character
    let rest = &source[start.min(source.len())..];
    let column = rest
        .char_indices()
        .nth(column.saturating_sub(1))
        .map_or(rest.len(), |(i, _)| i);
    (start + column).min(source.len())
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
