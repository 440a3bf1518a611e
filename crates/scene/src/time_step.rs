//! Choosing and checking a scene's time step (physics.md §6, docs/stability.md §7): the
//! contact classes of the scene, every sub-model's bound ([`tephra_dem::time_step`]), the
//! step `auto` takes, and the warnings and the error for a given step.
use crate::scene::Scene;
use crate::schema::{StepDto, TimeDto};
use tephra_dem::contact::PairCoefficients;
use tephra_dem::insertion::{SizeDistribution, StreamSpec};
use tephra_dem::particles::{mass_coefficient, sphere_mass};
use tephra_dem::prelude::*;
use tephra_dem::time_step::{impact_overlap, step_bounds, ContactClass, StepBound, StepBounds};
use tephra_dem::walls::WallShape;

/// Default fraction of the Rayleigh time for `step: auto`.
pub const DEFAULT_STEP_FACTOR: f64 = 0.15;

/// The customary largest step as a fraction of the Rayleigh time (physics.md §6).
pub const CUSTOMARY_RAYLEIGH_FRACTION: f64 = 0.2;

/// Energy-balance error, relative to the dissipated energy, of a cohesive bed (SJKR with EPSD rolling, settling) at
/// Δt = 0.15 T_R: 0.32 % (docs/benchmarks.md, `dem/tests/energy_ledger.rs`); it grows as Δt²
/// (3.03 % at 0.47 T_R, 0.32 % × (0.47/0.15)² = 3.1 %).
pub const COHESIVE_LEDGER_ERROR: f64 = 0.0032;

/// Energy-balance error above which a cohesive scene's step is too coarse for its ledger.
pub const LEDGER_TOLERANCE: f64 = 0.01;

/// The expected energy-balance error of a cohesive scene at Δt = `fraction` × T_R.
pub fn cohesive_ledger_error(fraction: f64) -> f64 {
    COHESIVE_LEDGER_ERROR * (fraction / 0.15).powi(2)
}

/// The time step chosen and the bounds it was checked against (physics.md §6).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeStep {
    /// Δt \[s\].
    pub step: f64,
    /// Whether Δt came from `step: auto`.
    pub auto: bool,
    /// Smallest Rayleigh time T_R over the smallest particle of each material \[s\].
    pub rayleigh_time: f64,
    /// Smallest Hertz time T_H over the pairs in use, each at its largest expected speed
    /// \[s\]; `None` if no pair has a speed.
    pub hertz_time: Option<f64>,
    /// Largest expected relative speed at first touch over the pairs in use \[m/s\]
    /// (see [`contact_classes`]).
    pub max_speed: f64,
    /// Every sub-model's bound and the stability limit.
    pub bounds: StepBounds,
    /// The neighbour skin the run uses \[m\] and whether the scene gave it (else
    /// [`auto_skin`]).
    pub skin: f64,
    /// Whether `neighbor.skin` was given.
    pub skin_given: bool,
    /// Largest expected particle speed plus wall surface speed \[m/s\]: what one step may
    /// carry a particle toward another or a wall.
    pub travel_speed: f64,
}

/// Default skin as a fraction of the largest radius (the DEM's default).
pub const SKIN_RADIUS_FRACTION: f64 = 0.4;

/// Margin of the skin over twice a step's travel: the run stops when a particle moves half
/// the skin in one step (contacts could close unseen); the skin is kept at least twice that.
pub const SKIN_TRAVEL_MARGIN: f64 = 2.0;

/// The skin of a scene that gives none \[m\]: 0.4 × the largest radius `r_max`, or
/// 2 × (2 v Δt) if a step of `dt` \[s\] at the expected speed `travel_speed` \[m/s\] carries
/// a particle farther, so that a soft scene with a large step runs (as LIGGGHTS runs it,
/// rebuilding its list) rather than stopping at its first step.
pub fn auto_skin(r_max: f64, travel_speed: f64, dt: f64) -> f64 {
    (SKIN_RADIUS_FRACTION * r_max).max(SKIN_TRAVEL_MARGIN * 2.0 * travel_speed * dt)
}

/// An error of the `time:` section: (field, path, reason).
pub(crate) type TimeError = (&'static str, String, String);

/// Chooses Δt: `step: auto` takes the smallest bound of [`step_bounds`] (the Rayleigh one at
/// `step_factor`, default [`DEFAULT_STEP_FACTOR`]); a given step is kept, with a warning for
/// each bound it exceeds, and is an error above the stability limit.
pub(crate) fn choose(
    scene: &Scene,
    time: &TimeDto,
    warnings: &mut Vec<String>,
) -> Result<TimeStep, TimeError> {
    let factor = match (time.step, time.step_factor) {
        (StepDto::Given(_), Some(_)) => {
            return Err((
                "step_factor",
                "time.step_factor".into(),
                "applies to `step: auto` only".into(),
            ))
        }
        (_, f) => f.map_or(DEFAULT_STEP_FACTOR, |f| f.0),
    };
    let rayleigh_time = smallest_rayleigh_time(scene);
    let classes = contact_classes(scene);
    let bounds = step_bounds(&classes, &scene.contact, rayleigh_time, factor);
    let hertz_time = classes
        .iter()
        .filter(|c| c.speed > 0.0)
        .map(|c| hertz_time(c.m_eff, c.r_eff, c.coefficients.youngs_eff, c.speed))
        .reduce(f64::min);
    let max_speed = classes.iter().map(|c| c.speed).fold(0.0, f64::max);
    let travel_speed = travel_speed(scene);
    let mut bounds = bounds;
    // a given skin bounds the step: one step may carry a particle at most half of it
    if let Some(skin) = scene.config.skin.filter(|_| travel_speed > 0.0) {
        bounds.bounds.push(StepBound {
            name: "skin travel",
            value_s: skin / (SKIN_TRAVEL_MARGIN * 2.0 * travel_speed),
            reason: format!(
                "neighbor.skin {skin:.4e} m / ({SKIN_TRAVEL_MARGIN} × 2 × {travel_speed:.4} m/s, the largest expected particle and wall speed)"
            ),
        });
    }
    let (step, auto) = match time.step {
        StepDto::Auto => (
            bounds.controlling().map_or(f64::INFINITY, |b| b.value_s),
            true,
        ),
        StepDto::Given(dt) => (dt.0, false),
    };
    if let Some(skin) = scene.config.skin {
        if 2.0 * travel_speed * step >= skin {
            return Err((
                "step",
                "time.step".into(),
                format!(
                    "Δt = {step:.4e} s carries a particle at the expected {travel_speed:.4} m/s by {:.4e} m per step, half the neighbor.skin {skin:.4e} m or more: the run would stop at its first step; take a smaller step, or a skin of at least {:.4e} m (or none: tephra then sizes it)",
                    travel_speed * step,
                    SKIN_TRAVEL_MARGIN * 2.0 * travel_speed * step
                ),
            ));
        }
    }
    if let Some(s) = bounds.stability.as_ref().filter(|s| step > s.value_s) {
        return Err((
            "step",
            "time.step".into(),
            format!(
                "Δt = {step:.4e} s is beyond stability: it exceeds the {} step {:.4e} s ({})",
                s.name, s.value_s, s.reason
            ),
        ));
    }
    let limit = scene.limits.max_overlap;
    for c in &classes {
        let overlap = impact_overlap(c, scene.contact.normal);
        if overlap > limit * c.min_radius {
            warnings.push(format!(
                "the impact of {} at {:.4} m/s reaches an overlap of {overlap:.4e} m, {:.2} of the radius {:.4e} m (more than limits.max_overlap = {limit}): the material is too soft for that speed, and the run stops as a blow-up at any step",
                c.label,
                c.speed,
                overlap / c.min_radius,
                c.min_radius
            ));
        }
    }
    let fraction = step / rayleigh_time;
    if auto && fraction > CUSTOMARY_RAYLEIGH_FRACTION {
        warnings.push(format!(
            "time.step_factor {factor} puts Δt = {step:.4e} s at {fraction:.3} T_R, above the customary {CUSTOMARY_RAYLEIGH_FRACTION} T_R (physics.md §6)"
        ));
    }
    let cohesive = scene.contact.cohesion == CohesionChoice::Sjkr
        && scene
            .pairs
            .iter()
            .any(|p| p.properties.cohesion_energy_density > 0.0);
    let ledger_error = cohesive_ledger_error(fraction);
    if cohesive && !scene.contact.no_energy_ledger && ledger_error > LEDGER_TOLERANCE {
        warnings.push(format!(
            "Δt = {fraction:.3} T_R is too coarse for the energy ledger of a cohesive scene: expect the ledger to close only to about {:.1} % of the dissipated energy (measured {:.2} % at 0.15 T_R, growing as Δt², docs/benchmarks.md); a step below {:.3} T_R keeps it within {:.0} %",
            100.0 * ledger_error,
            100.0 * COHESIVE_LEDGER_ERROR,
            0.15 * (LEDGER_TOLERANCE / COHESIVE_LEDGER_ERROR).sqrt(),
            100.0 * LEDGER_TOLERANCE
        ));
    }
    if !auto {
        for b in bounds.exceeded(step) {
            warnings.push(format!(
                "time step Δt = {step:.4e} s exceeds the {} bound {:.4e} s ({:.2} ×): {}",
                b.name,
                b.value_s,
                step / b.value_s,
                b.reason
            ));
        }
    }
    let r_max = scene.config.max_radius.unwrap_or(0.0);
    Ok(TimeStep {
        step,
        auto,
        rayleigh_time,
        hertz_time,
        max_speed,
        bounds,
        skin: scene
            .config
            .skin
            .unwrap_or_else(|| auto_skin(r_max, travel_speed, step)),
        skin_given: scene.config.skin.is_some(),
        travel_speed,
    })
}

/// Largest expected speed of a particle, √(max|v₀|² + 2|g|H) (the fall over the scene's
/// height, see [`contact_classes`]), plus the largest wall surface speed \[m/s\].
fn travel_speed(scene: &Scene) -> f64 {
    let (_, v_max, fall) = expected_speeds(scene);
    let surface = wall_surfaces(scene).map(|(.., s)| s).fold(0.0, f64::max);
    (v_max * v_max + fall).sqrt() + surface
}

/// The spread of the initial and inserted velocities together with rest (at most
/// 2 max|v₀|) \[m/s\], max|v₀| \[m/s\], and 2|g|H \[m²/s²\] with H the scene's extent along
/// gravity.
fn expected_speeds(scene: &Scene) -> (f64, f64, f64) {
    let velocities: Vec<Vector3<f64>> = scene
        .particles
        .velocity
        .iter()
        .copied()
        .chain(scene.streams.iter().map(|s| s.spec.velocity))
        .chain([Vector3::zeros()])
        .collect();
    let (lo, hi) = velocities.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), v| (lo.inf(v), hi.sup(v)),
    );
    let v_max = velocities.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let spread = (hi - lo).norm().min(2.0 * v_max);
    (
        spread,
        v_max,
        2.0 * scene.config.gravity.norm() * fall_height(scene),
    )
}

/// Every plane, cylinder and mesh wall: its name, material and largest surface speed
/// \[m/s\].
fn wall_surfaces(scene: &Scene) -> impl Iterator<Item = (&str, WallMaterial, f64)> {
    let planes = scene.walls.walls.iter().map(|w| {
        let surface = match w.shape {
            WallShape::Plane(p) => p.velocity.norm(),
            WallShape::Cylinder(c) => c.angular_velocity.abs() * c.radius,
        };
        (w.name.as_str(), w.material, surface)
    });
    let meshes = scene
        .walls
        .meshes
        .iter()
        .map(|m| (m.name.as_str(), m.material, m.max_surface_speed()));
    planes.chain(meshes)
}

/// The smallest radius of each material in use, initial particles and streams \[m\].
fn smallest_radii(scene: &Scene) -> Vec<Option<f64>> {
    let p = &scene.particles;
    let mut smallest: Vec<Option<f64>> = vec![None; scene.materials.len()];
    let streamed = scene
        .streams
        .iter()
        .flat_map(|s| distribution_minima(&s.spec.distribution));
    for (m, r) in p
        .material
        .iter()
        .copied()
        .zip(p.radius.iter().copied())
        .chain(streamed)
    {
        let s = &mut smallest[m.0 as usize];
        *s = Some(s.map_or(r, |x: f64| x.min(r)));
    }
    smallest
}

/// Smallest Rayleigh time over the smallest particle of each material \[s\] (∞ without
/// particles).
fn smallest_rayleigh_time(scene: &Scene) -> f64 {
    smallest_radii(scene)
        .iter()
        .enumerate()
        .filter_map(|(m, r)| {
            r.map(|r| rayleigh_time(r, scene.materials.material(MaterialId(m as u16))))
        })
        .fold(f64::INFINITY, f64::min)
}

/// The scene's extent along gravity \[m\]: particles, walls, mesh vertices and stream regions
/// (0 without gravity).
fn fall_height(scene: &Scene) -> f64 {
    let g = scene.config.gravity;
    if g.norm() == 0.0 {
        return 0.0;
    }
    let down = g / g.norm();
    let p = &scene.particles;
    let heights = p
        .position
        .iter()
        .zip(&p.radius)
        .flat_map(|(x, r)| [x.dot(&down) - r, x.dot(&down) + r])
        .chain(scene.walls.walls.iter().map(|w| match w.shape {
            WallShape::Plane(pl) => pl.point.dot(&down),
            WallShape::Cylinder(c) => c.axis_point.dot(&down),
        }))
        .chain(
            scene
                .walls
                .meshes
                .iter()
                .flat_map(|m| m.mesh.vertices().iter().map(|x| x.dot(&down))),
        )
        .chain(
            scene
                .streams
                .iter()
                .flat_map(|s| stream_points(&s.spec))
                .map(|x| x.dot(&down)),
        );
    let (lo, hi) = heights.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
        (lo.min(h), hi.max(h))
    });
    (hi - lo).max(0.0)
}

/// The contact classes of a scene: every pair of particle materials and every particle
/// material against every wall, at the smallest particle of each material. The speed at
/// first touch is v = √(v_rel² + 2|g|H), H the scene's extent along gravity, with v_rel for
/// two particles the spread of the initial and inserted velocities (their bounding box
/// together with rest, at most 2 max|v₀|) and against a wall max|v₀| plus the wall's largest
/// surface speed: a particle falling the whole height onto one at rest or onto the wall.
pub fn contact_classes(scene: &Scene) -> Vec<ContactClass> {
    let table = &scene.materials;
    let (spread, v_max, fall) = expected_speeds(scene);
    let speed = |v_rel: f64| (v_rel * v_rel + fall).sqrt();
    let smallest = smallest_radii(scene);
    let used: Vec<(MaterialId, f64)> = smallest
        .iter()
        .enumerate()
        .filter_map(|(m, r)| r.map(|r| (MaterialId(m as u16), r)))
        .collect();
    let mass = |m: MaterialId, r: f64| sphere_mass(mass_coefficient(table.material(m).density), r);
    let name = |m: MaterialId| scene.material_names[m.0 as usize].as_str();
    let mut classes = Vec::new();
    for (i, &(a, ra)) in used.iter().enumerate() {
        let (ma, pa) = (mass(a, ra), table.material(a));
        let (spin_a, roll_a) = (0.4 * ma * ra * ra, 1.4 * ma * ra * ra);
        for &(b, rb) in &used[i..] {
            let Some(props) = table.pair(a, b) else {
                continue;
            };
            let (mb, pb) = (mass(b, rb), table.material(b));
            let (spin_b, roll_b) = (0.4 * mb * rb * rb, 1.4 * mb * rb * rb);
            classes.push(ContactClass {
                label: format!("{}–{}", name(a), name(b)),
                coefficients: PairCoefficients::new(
                    pa.normal_compliance() + pb.normal_compliance(),
                    pa.shear_compliance() + pb.shear_compliance(),
                    &props,
                    &scene.contact,
                ),
                r_eff: ra * rb / (ra + rb),
                min_radius: ra.min(rb),
                m_eff: ma * mb / (ma + mb),
                spin_inertia: spin_a * spin_b / (spin_a + spin_b),
                rolling_inertia: roll_a * roll_b / (roll_a + roll_b),
                speed: speed(spread),
            });
        }
        for (wall, wm, surface) in wall_surfaces(scene) {
            let Some(props) = table.pair(a, wm.material) else {
                continue;
            };
            let w = table.material(wm.material);
            let (cn, cs) = if wm.rigid {
                (0.0, 0.0)
            } else {
                (w.normal_compliance(), w.shear_compliance())
            };
            classes.push(ContactClass {
                label: format!("{}–{} (wall {wall})", name(a), name(wm.material)),
                coefficients: PairCoefficients::new(
                    pa.normal_compliance() + cn,
                    pa.shear_compliance() + cs,
                    &props,
                    &scene.contact,
                ),
                r_eff: ra,
                min_radius: ra,
                m_eff: ma,
                spin_inertia: spin_a,
                rolling_inertia: roll_a,
                speed: speed(v_max + surface),
            });
        }
    }
    classes
}

/// The smallest radius of each material a distribution can give \[m\].
pub(crate) fn distribution_minima(d: &SizeDistribution) -> Vec<(MaterialId, f64)> {
    match d {
        SizeDistribution::Discrete { classes, .. } => classes
            .iter()
            .filter(|c| c.fraction > 0.0)
            .map(|c| (c.material, c.radius))
            .collect(),
        SizeDistribution::Uniform { min, material, .. }
        | SizeDistribution::Normal { min, material, .. }
        | SizeDistribution::LogNormal { min, material, .. } => vec![(*material, *min)],
    }
}

/// Points bounding the extruded insertion region of a stream \[m\].
fn stream_points(spec: &StreamSpec) -> Vec<Vector3<f64>> {
    let face = spec.face.bounding_points();
    let depth = spec.face.unit_normal() * spec.extrusion;
    face.iter().flat_map(|x| [*x, x + depth]).collect()
}
