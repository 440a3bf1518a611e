//! The YAML schema as serde DTOs. Every struct denies unknown keys; range checks happen
//! during deserialisation (validated newtypes), so that their errors carry line and column.
use serde::{Deserialize, Deserializer};
use std::collections::BTreeMap;

/// Defines a validated `f64` newtype deserialised through `TryFrom<f64>`.
macro_rules! checked_f64 {
    ($(#[$doc:meta])* $name:ident, $ok:expr, $what:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Deserialize)]
        #[serde(try_from = "f64")]
        pub struct $name(pub f64);

        impl TryFrom<f64> for $name {
            type Error = String;
            fn try_from(v: f64) -> Result<Self, String> {
                let ok: fn(f64) -> bool = $ok;
                if ok(v) {
                    Ok($name(v))
                } else {
                    Err(format!(concat!("must ", $what, ", got {}"), v))
                }
            }
        }
    };
}

checked_f64!(
    /// A finite number > 0.
    Positive, |v| v.is_finite() && v > 0.0, "be positive and finite"
);
checked_f64!(
    /// A finite number ≥ 0.
    NonNegative, |v| v.is_finite() && v >= 0.0, "be non-negative and finite"
);
checked_f64!(
    /// A coefficient of restitution in (0, 1].
    Restitution, |v| v > 0.0 && v <= 1.0, "lie in (0, 1]"
);
checked_f64!(
    /// A Poisson ratio in (−1, 0.5).
    PoissonRatio, |v| v > -1.0 && v < 0.5, "lie in (-1, 0.5)"
);
checked_f64!(
    /// A finite real number.
    Finite, |v| v.is_finite(), "be finite"
);

/// A 3-vector of finite numbers.
pub type Vec3 = [Finite; 3];

/// The time step: `auto` (a fraction of the Rayleigh time) or a value in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepDto {
    /// `step: auto`.
    Auto,
    /// `step: 1.0e-6` \[s\].
    Given(Positive),
}

impl<'de> Deserialize<'de> for StepDto {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = StepDto;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("`auto` or a positive time step in seconds")
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<StepDto, E> {
                if s == "auto" {
                    Ok(StepDto::Auto)
                } else {
                    Err(E::custom(format!(
                        "must be `auto` or a positive number of seconds, got `{s}`"
                    )))
                }
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<StepDto, E> {
                Positive::try_from(v).map(StepDto::Given).map_err(E::custom)
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<StepDto, E> {
                self.visit_f64(v as f64)
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<StepDto, E> {
                self.visit_f64(v as f64)
            }
        }
        d.deserialize_any(V)
    }
}

/// `time:` — step, step factor and duration.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeDto {
    /// `auto` or Δt \[s\].
    pub step: StepDto,
    /// Fraction of the Rayleigh time for `step: auto` (default 0.15).
    pub step_factor: Option<Positive>,
    /// Simulated duration \[s\].
    pub duration: Positive,
}

/// `contact.normal`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalDto {
    /// Hertz (physics.md §2).
    #[default]
    Hertz,
    /// Hooke (physics.md §3), needs `characteristic_velocity`.
    Hooke,
}

/// `contact.tangential`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TangentialDto {
    /// Mindlin with history.
    #[default]
    History,
    /// No tangential force.
    None,
}

/// `contact.velocity`: the velocities the contact forces are evaluated with
/// (`docs/stability.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityDto {
    /// Half-step velocities, as LIGGGHTS: velocity Verlet's stability region.
    #[default]
    Lagged,
    /// Predicted end-of-step velocities: the input restitution, a smaller stable step.
    Predicted,
}

/// `contact.cohesion`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CohesionDto {
    /// No cohesion.
    #[default]
    None,
    /// SJKR with the pairs' `cohesion_energy_density` (physics.md §4).
    Sjkr,
}

/// `contact.rolling`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RollingDto {
    /// No rolling resistance.
    #[default]
    None,
    /// Constant directional torque (physics.md §5).
    Cdt,
    /// Elastic–plastic spring–dashpot (physics.md §5), damped by `rolling_damping`.
    Epsd,
}

/// `contact:` — the sub-models.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactDto {
    /// Normal model, default `hertz`.
    #[serde(default)]
    pub normal: NormalDto,
    /// Tangential model, default `history`.
    #[serde(default)]
    pub tangential: TangentialDto,
    /// Clamp F_n ≥ 0, default false.
    #[serde(default)]
    pub no_attraction: bool,
    /// Viscous damping of the tangential spring, default true (LIGGGHTS
    /// `tangential_damping`).
    pub tangential_damping: Option<bool>,
    /// Book the contact energies and write `energy.csv`, default true; false skips that
    /// arithmetic (a faster run, 8 bytes less per neighbour pair) and reports only the
    /// kinetic and potential energy.
    pub energy_ledger: Option<bool>,
    /// Hooke's characteristic impact speed \[m/s\].
    pub characteristic_velocity: Option<Positive>,
    /// Velocities of the contact forces, default `lagged` (the robust choice).
    #[serde(default)]
    pub velocity: VelocityDto,
    /// Cohesion model, default `none`.
    #[serde(default)]
    pub cohesion: CohesionDto,
    /// Rolling-resistance model, default `none`.
    #[serde(default)]
    pub rolling: RollingDto,
    /// Viscous damping ratio η_r of `rolling: epsd` \[-\], default 0.3.
    pub rolling_damping: Option<NonNegative>,
}

/// `neighbor:` — the Verlet skin.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NeighborDto {
    /// Skin \[m\], default 0.4 r_max.
    pub skin: Option<Positive>,
}

/// One entry of `materials:`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDto {
    /// Young's modulus \[Pa\].
    pub youngs_modulus: Positive,
    /// Poisson ratio \[-\].
    pub poisson_ratio: PoissonRatio,
    /// Density \[kg/m³\].
    pub density: Positive,
}

/// One entry of `pairs:`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairDto {
    /// The two material names.
    pub materials: [String; 2],
    /// Coefficient of restitution.
    pub restitution: Restitution,
    /// Coulomb friction coefficient.
    pub friction: NonNegative,
    /// Rolling friction coefficient μ_r \[-\], default 0.
    pub rolling_friction: Option<NonNegative>,
    /// SJKR cohesion energy density k_c \[J/m³\], default 0.
    pub cohesion_energy_density: Option<NonNegative>,
}

/// `plane:` of a wall.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneDto {
    /// A point of the plane \[m\].
    pub point: Vec3,
    /// Normal into the particle side (normalised on load).
    pub normal: Vec3,
}

/// `cylinder:` of a wall.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderDto {
    /// A point of the axis \[m\].
    pub axis_point: Vec3,
    /// Axis direction (normalised on load).
    pub axis: Vec3,
    /// Radius \[m\].
    pub radius: Positive,
    /// Angular velocity about the axis \[rad/s\], default 0.
    pub angular_velocity: Option<Finite>,
}

/// An STL file, relative to the scene file, scaled then translated.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshFileDto {
    /// ASCII or binary STL file relative to the scene file.
    pub file: String,
    /// Factor applied to every coordinate \[-\], default 1.
    pub scale: Option<Positive>,
    /// Offset added after scaling \[m\], default 0.
    pub translate: Option<Vec3>,
}

/// `rotation:` motion of a mesh wall.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotationDto {
    /// A point of the axis \[m\].
    pub point: Vec3,
    /// Axis direction (normalised on load; right-hand rule).
    pub axis: Vec3,
    /// Angular velocity \[rad/s\].
    pub angular_velocity: Finite,
}

/// `translation:` motion of a mesh wall.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TranslationDto {
    /// Velocity \[m/s\].
    pub velocity: Vec3,
}

/// `motion:` of a mesh wall; exactly one of `rotation` and `translation`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionDto {
    /// Rigid rotation about an axis.
    pub rotation: Option<RotationDto>,
    /// Rigid translation.
    pub translation: Option<TranslationDto>,
}

/// One entry of `walls:`; exactly one of `plane`, `cylinder` and `mesh`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallDto {
    /// Name for output.
    pub name: String,
    /// A plane wall.
    pub plane: Option<PlaneDto>,
    /// A cylinder wall (particles inside).
    pub cylinder: Option<CylinderDto>,
    /// A triangle-mesh wall from an STL file.
    pub mesh: Option<MeshFileDto>,
    /// Prescribed motion of a mesh wall, default static.
    pub motion: Option<MotionDto>,
    /// Surface velocity of a mesh wall (a conveyor belt) \[m/s\], default 0.
    pub surface_velocity: Option<Vec3>,
    /// Material name.
    pub material: String,
    /// Rigid (no compliance), default false.
    #[serde(default)]
    pub rigid: bool,
    /// Surface velocity of a plane \[m/s\], default 0.
    pub velocity: Option<Vec3>,
}

/// `lattice:` particle source.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeDto {
    /// Material name.
    pub material: String,
    /// Radius \[m\].
    pub radius: Positive,
    /// Centre of the first sphere \[m\].
    pub origin: Vec3,
    /// Centre-to-centre spacing \[m\].
    pub spacing: Positive,
    /// Spheres along x, y, z.
    pub counts: [u32; 3],
    /// Initial velocity \[m/s\], default 0.
    pub velocity: Option<Vec3>,
    /// Maximum random displacement per axis \[m\], default 0.
    pub jitter: Option<NonNegative>,
    /// Seed of the jitter RNG, default 0.
    #[serde(default)]
    pub seed: u64,
}

/// One sphere of a `list:` source.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListParticleDto {
    /// Centre \[m\].
    pub position: Vec3,
    /// Velocity \[m/s\], default 0.
    pub velocity: Option<Vec3>,
    /// Radius \[m\].
    pub radius: Positive,
    /// Material name.
    pub material: String,
}

/// `csv:` particle source.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvDto {
    /// File relative to the scene file (`x,y,z,radius[,vx,vy,vz]`, plain or gzip).
    pub file: String,
    /// Material name of every sphere in the file.
    pub material: String,
}

/// A volume fraction in (0, 1).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "f64")]
pub struct Fraction(pub f64);

impl TryFrom<f64> for Fraction {
    type Error = String;
    fn try_from(v: f64) -> Result<Self, String> {
        if v > 0.0 && v < 1.0 {
            Ok(Fraction(v))
        } else {
            Err(format!("must lie in (0, 1), got {v}"))
        }
    }
}

/// One class of a `discrete:` distribution.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizeClassDto {
    /// Radius \[m\].
    pub radius: Positive,
    /// Material name.
    pub material: String,
    /// Share \[-\]; the shares of all classes sum to 1.
    pub fraction: NonNegative,
}

/// Basis of a discrete distribution's fractions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FractionBasisDto {
    /// Share of the mass.
    Mass,
    /// Share of the count.
    Number,
}

/// `discrete:` size distribution.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscreteDto {
    /// The classes.
    pub classes: Vec<SizeClassDto>,
    /// Basis of the fractions.
    pub by: FractionBasisDto,
}

/// `uniform:` radius distribution.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UniformDto {
    /// Smallest radius \[m\].
    pub min: Positive,
    /// Largest radius \[m\].
    pub max: Positive,
    /// Material name.
    pub material: String,
}

/// `normal:` radius distribution, truncated to [min, max].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalRadiusDto {
    /// Mean \[m\].
    pub mean: Positive,
    /// Standard deviation \[m\].
    pub std: Positive,
    /// Smallest radius \[m\].
    pub min: Positive,
    /// Largest radius \[m\].
    pub max: Positive,
    /// Material name.
    pub material: String,
}

/// `lognormal:` radius distribution, truncated to [min, max].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogNormalDto {
    /// Median \[m\].
    pub median: Positive,
    /// Standard deviation of ln r \[-\].
    pub sigma: Positive,
    /// Smallest radius \[m\].
    pub min: Positive,
    /// Largest radius \[m\].
    pub max: Positive,
    /// Material name.
    pub material: String,
}

/// `distribution:`; `radius` with `material` (one size), or exactly one of `discrete`,
/// `uniform`, `normal` and `lognormal`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistributionDto {
    /// The one radius \[m\].
    pub radius: Option<Positive>,
    /// Material of the one size.
    pub material: Option<String>,
    /// Discrete classes.
    pub discrete: Option<DiscreteDto>,
    /// Uniform radius.
    pub uniform: Option<UniformDto>,
    /// Truncated normal radius.
    pub normal: Option<NormalRadiusDto>,
    /// Truncated lognormal radius.
    pub lognormal: Option<LogNormalDto>,
}

/// `cylinder:` region of a pack.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderRegionDto {
    /// Centre of the base disk \[m\].
    pub base_center: Vec3,
    /// Axis direction (any length).
    pub axis: Vec3,
    /// Radius \[m\].
    pub radius: Positive,
    /// Height along the axis \[m\].
    pub height: Positive,
}

/// `region:` of a pack; exactly one of `box` and `cylinder`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionDto {
    /// An axis-aligned box.
    #[serde(rename = "box")]
    pub box_region: Option<BoxRegionDto>,
    /// A cylinder.
    pub cylinder: Option<CylinderRegionDto>,
}

/// `pack:` particle source: fill a region at once; exactly one of `count` and `volume_fraction`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackDto {
    /// Where (whole spheres inside).
    pub region: RegionDto,
    /// Number of particles.
    pub count: Option<u64>,
    /// Solid volume / region volume, in (0, 1).
    pub volume_fraction: Option<Fraction>,
    /// Sizes and materials.
    pub distribution: DistributionDto,
    /// Initial velocity \[m/s\], default 0.
    pub velocity: Option<Vec3>,
    /// Seed, default 0.
    #[serde(default)]
    pub seed: u64,
    /// Position trials per particle, default 1000.
    pub max_attempts: Option<u64>,
}

/// `rectangle:` insertion face `center ± u ± v`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectangleDto {
    /// Centre \[m\].
    pub center: Vec3,
    /// First half-extent vector \[m\].
    pub u: Vec3,
    /// Second half-extent vector \[m\], perpendicular to `u`.
    pub v: Vec3,
    /// Extrusion direction (any length).
    pub normal: Vec3,
}

/// `disk:` insertion face.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiskDto {
    /// Centre \[m\].
    pub center: Vec3,
    /// Extrusion direction (any length).
    pub normal: Vec3,
    /// Radius \[m\].
    pub radius: Positive,
}

/// `mesh_triangle:` insertion face: one triangle of an STL file (extruded along its normal).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshTriangleDto {
    /// STL file relative to the scene file.
    pub file: String,
    /// 0-based triangle index.
    pub index: u64,
    /// Factor applied to every coordinate \[-\], default 1.
    pub scale: Option<Positive>,
    /// Offset added after scaling \[m\], default 0.
    pub translate: Option<Vec3>,
}

/// `face:` of a stream; exactly one of `rectangle`, `disk` and `mesh_triangle`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaceDto {
    /// A rectangle.
    pub rectangle: Option<RectangleDto>,
    /// A disk.
    pub disk: Option<DiskDto>,
    /// A triangle of an STL mesh.
    pub mesh_triangle: Option<MeshTriangleDto>,
}

/// `rate:` of a stream; exactly one of the two.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateDto {
    /// Particles per second \[1/s\].
    pub particles_per_second: Option<Positive>,
    /// Mass per second \[kg/s\].
    pub kilograms_per_second: Option<Positive>,
}

/// `stream:` particle source: a continuous inflow through an extruded face.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StreamDto {
    /// The insertion face.
    pub face: FaceDto,
    /// Extrusion depth along the face normal \[m\], at least the largest diameter.
    pub extrusion: Positive,
    /// Insertion rate.
    pub rate: RateDto,
    /// Initial velocity \[m/s\], default 0.
    pub velocity: Option<Vec3>,
    /// Sizes and materials.
    pub distribution: DistributionDto,
    /// Seed, default 0.
    #[serde(default)]
    pub seed: u64,
    /// Start time \[s\], default 0.
    pub start: Option<NonNegative>,
    /// End time \[s\], default the end of the run.
    pub end: Option<NonNegative>,
    /// Position trials per particle and step, default 100.
    pub max_attempts: Option<u64>,
    /// Interval between batch insertions \[s\] (LIGGGHTS' `insert_every`), default none: each
    /// particle joins at the step it becomes due.
    pub every: Option<Positive>,
}

/// One entry of `particles:`; exactly one of `lattice`, `list`, `csv`, `pack` and `stream`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceDto {
    /// A lattice block.
    pub lattice: Option<LatticeDto>,
    /// An explicit list.
    pub list: Option<Vec<ListParticleDto>>,
    /// A CSV file.
    pub csv: Option<CsvDto>,
    /// A region filled at load time.
    pub pack: Option<PackDto>,
    /// A stream inserting during the run.
    pub stream: Option<StreamDto>,
}

/// `output:` — the schedule.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputDto {
    /// Simulated seconds between frames and CSV rows.
    pub every: Positive,
    /// Write `.vtp` frames (and mesh-wall `.vtu` frames), default true.
    #[serde(default = "yes")]
    pub vtk: bool,
    /// Simulated seconds between checkpoints (`checkpoint.bin`, for `tephra resume`),
    /// default none (a checkpoint only on Ctrl-C).
    pub checkpoint_every: Option<Positive>,
}

fn yes() -> bool {
    true
}

/// `element:` of a generated plate mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ElementDto {
    /// Linear 4-node tetrahedron.
    Tet4,
    /// Quadratic 10-node tetrahedron.
    Tet10,
}

/// A division count ≥ 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(try_from = "u64")]
pub struct Divisions(pub usize);

impl TryFrom<u64> for Divisions {
    type Error = String;
    fn try_from(v: u64) -> Result<Self, String> {
        match usize::try_from(v) {
            Ok(n) if n >= 1 => Ok(Divisions(n)),
            _ => Err(format!("must be at least 1, got {v}")),
        }
    }
}

/// `box:` — a structured mesh of `[0, size]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxMeshDto {
    /// Edge lengths \[m\].
    pub size: [Positive; 3],
    /// Cells along x, y, z (6 tetrahedra per cell).
    pub divisions: [Divisions; 3],
    /// Element type.
    pub element: ElementDto,
}

/// `plate.mesh:`; exactly one of `box` and `file`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateMeshDto {
    /// A generated box mesh.
    #[serde(rename = "box")]
    pub box_mesh: Option<BoxMeshDto>,
    /// A Gmsh `.msh` file relative to the scene file.
    pub file: Option<String>,
}

/// A displacement component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ComponentDto {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

/// One entry of `plate.fixed:`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedDto {
    /// Node-set name.
    pub set: String,
    /// Fixed components, default all.
    pub components: Option<Vec<ComponentDto>>,
}

/// `pressure:` load.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureDto {
    /// Node set whose boundary faces carry the pressure.
    pub set: String,
    /// Pressure \[Pa\], positive pushes into the body.
    pub value: Finite,
}

/// `nodal:` load.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodalDto {
    /// Node set.
    pub set: String,
    /// Force on each node of the set \[N\].
    pub force: Vec3,
}

/// One entry of `plate.loads:`; exactly one of `pressure` and `nodal`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadDto {
    /// Uniform pressure on a set's boundary faces.
    pub pressure: Option<PressureDto>,
    /// The same force on every node of a set.
    pub nodal: Option<NodalDto>,
}

/// `box:` region of a node set.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxRegionDto {
    /// Lower corner \[m\].
    pub min: Vec3,
    /// Upper corner \[m\].
    pub max: Vec3,
}

/// One entry of `plate.sets:`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetDto {
    /// The nodes inside a closed box.
    #[serde(rename = "box")]
    pub region: BoxRegionDto,
}

/// `static:` analysis (no parameters).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticDto {}

/// `newmark:` analysis (average acceleration, load applied suddenly at t = 0).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NewmarkDto {
    /// Δt \[s\].
    pub step: Positive,
    /// Simulated duration \[s\].
    pub duration: Positive,
    /// Rayleigh mass coefficient α \[1/s\] of C = αM + βK, default 0.
    pub alpha: Option<NonNegative>,
    /// Rayleigh stiffness coefficient β \[s\], default 0.
    pub beta: Option<NonNegative>,
}

/// A safety factor in (0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "f64")]
pub struct Safety(pub f64);

impl TryFrom<f64> for Safety {
    type Error = String;
    fn try_from(v: f64) -> Result<Self, String> {
        if v > 0.0 && v <= 1.0 {
            Ok(Safety(v))
        } else {
            Err(format!("must lie in (0, 1], got {v}"))
        }
    }
}

/// `explicit:` analysis (central difference, lumped mass).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplicitDto {
    /// `auto` (safety × critical step) or Δt \[s\].
    pub step: StepDto,
    /// Fraction of the critical step for `step: auto`, default 0.9.
    pub safety: Option<Safety>,
    /// Simulated duration \[s\].
    pub duration: Positive,
    /// Rayleigh mass coefficient α \[1/s\], default 0.
    pub alpha: Option<NonNegative>,
    /// Rayleigh stiffness coefficient β \[s\], default 0.
    pub beta: Option<NonNegative>,
}

/// `modal:` analysis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalDto {
    /// Number of lowest modes.
    pub count: Divisions,
}

/// `plate.analysis:`; exactly one of `static`, `newmark`, `explicit` and `modal`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisDto {
    /// Linear static.
    #[serde(rename = "static")]
    pub static_analysis: Option<StaticDto>,
    /// Implicit Newmark.
    pub newmark: Option<NewmarkDto>,
    /// Explicit central difference.
    pub explicit: Option<ExplicitDto>,
    /// Lowest natural modes.
    pub modal: Option<ModalDto>,
}

/// `plate:` — a linear-elastic solid on its own.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateDto {
    /// Elastic material.
    pub material: MaterialDto,
    /// The mesh.
    pub mesh: PlateMeshDto,
    /// Fixed node sets.
    #[serde(default)]
    pub fixed: Vec<FixedDto>,
    /// Loads.
    #[serde(default)]
    pub loads: Vec<LoadDto>,
    /// Extra named node sets.
    #[serde(default)]
    pub sets: BTreeMap<String, SetDto>,
    /// The analysis (a plate alone only).
    pub analysis: Option<AnalysisDto>,
    /// Node set whose boundary faces the particles touch (a plate with particles only).
    pub loaded: Option<String>,
    /// The DEM material of the loaded surface in `materials:` (a plate with particles only).
    pub wall_material: Option<String>,
    /// Rayleigh damping C = αM + βK of a plate with particles.
    pub damping: Option<DampingDto>,
    /// Named probe points \[m\].
    #[serde(default)]
    pub probes: BTreeMap<String, Vec3>,
}

/// `plate.damping:` — Rayleigh damping C = αM + βK.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingDto {
    /// Mass-proportional coefficient α \[1/s\], default 0.
    pub alpha: Option<NonNegative>,
    /// Stiffness-proportional coefficient β \[s\], default 0.
    pub beta: Option<NonNegative>,
}

/// `coupling:` — how a plate with particles advances: `rigid`, `explicit`,
/// `{implicit: {every: k}}`, `{modal: {modes: n, every: k}}` or `{quasi_static: {every: k}}`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(untagged)]
pub enum CouplingDto {
    /// `rigid` or `explicit`.
    Named(CouplingName),
    /// `{implicit: {every: k}}`.
    Implicit {
        /// Newmark average acceleration every `every` DEM steps.
        implicit: ImplicitCouplingDto,
    },
    /// `{modal: {modes: n, every: k}}`.
    Modal {
        /// The lowest `modes` natural modes, advanced every `every` DEM steps.
        modal: ModalCouplingDto,
    },
    /// `{quasi_static: {every: k}}`.
    QuasiStatic {
        /// A static solve of the interval's mean load every `every` DEM steps (slow filling).
        quasi_static: ImplicitCouplingDto,
    },
}

/// The schedules without parameters.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CouplingName {
    /// No FEM in the loop: the loaded surface is a fixed mesh wall.
    Rigid,
    /// Central difference with lumped mass, sub-stepped in each DEM step.
    Explicit,
}

/// `implicit:` of `coupling:`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImplicitCouplingDto {
    /// DEM steps per coupling interval.
    pub every: Divisions,
}

/// `modal:` of `coupling:`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalCouplingDto {
    /// Number of modes.
    pub modes: Divisions,
    /// DEM steps per coupling interval.
    pub every: Divisions,
}

/// The whole scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneDto {
    /// Time stepping (particle scenes).
    pub time: Option<TimeDto>,
    /// Gravity \[m/s²\], default (0, 0, −9.81).
    pub gravity: Option<Vec3>,
    /// Contact sub-models.
    #[serde(default)]
    pub contact: ContactDto,
    /// Neighbour search.
    #[serde(default)]
    pub neighbor: NeighborDto,
    /// Worker threads.
    pub threads: Option<u32>,
    /// Materials by name.
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialDto>,
    /// Pair properties.
    #[serde(default)]
    pub pairs: Vec<PairDto>,
    /// Walls.
    #[serde(default)]
    pub walls: Vec<WallDto>,
    /// Particle sources.
    pub particles: Option<Vec<SourceDto>>,
    /// A plate, on its own or under the particles.
    pub plate: Option<PlateDto>,
    /// The coupling of a plate with particles.
    pub coupling: Option<CouplingDto>,
    /// Output schedule.
    pub output: Option<OutputDto>,
    /// What stops a run (overlap, leaving the domain).
    pub limits: Option<LimitsDto>,
    /// The box the particles must stay in.
    pub domain: Option<DomainDto>,
}

/// `limits:` — what stops a run besides a non-finite state.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsDto {
    /// Largest (overlap + the step's reach) / smaller radius \[-\], default 0.5.
    pub max_overlap: Option<Positive>,
    /// Whether a particle leaving `domain` stops the run (default: it is removed).
    pub fail_on_leaving: Option<bool>,
}

/// `domain:` — the box \[m\] the particle centres must stay in.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainDto {
    /// Lower corner \[m\].
    pub min: Vec3,
    /// Upper corner \[m\].
    pub max: Vec3,
}

/// The plain value of a [`Vec3`].
pub fn vec3(v: &Vec3) -> [f64; 3] {
    [v[0].0, v[1].0, v[2].0]
}
