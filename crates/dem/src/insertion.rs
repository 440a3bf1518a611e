//! Particle insertion: size distributions, insertion regions, packs and streams.
//!
//! Pure generators of particle [`Template`]s; the engine adds them to its [`Particles`]
//! (`crate::particles::Particles`). Placement is random sequential addition: a candidate centre
//! is drawn uniformly where the whole sphere lies inside the region, and rejected if it overlaps
//! an already placed or existing sphere (looked up in a hash grid) or penetrates a wall
//! (`WallShape::distance(x).0 < r`) or a triangle mesh (a triangle closer than r; see
//! [`Boundaries`]). Attempts are bounded and every shortfall is reported.
//!
//! Everything is seeded: sizes and positions come from two `Pcg64` generators derived from the
//! seed, so the same seed and the same calls give bitwise identical templates.
//!
//! [`Particles`]: crate::particles::Particles
use crate::error::DemError;
use crate::materials::{MaterialId, MaterialTable};
use crate::mesh::TriangleMesh;
use crate::particles::{self, mass_coefficient};
use crate::walls::WallShape;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::collections::HashMap;
use std::f64::consts::{PI, SQRT_2};
use stream_state::CountedPcg;

mod stream_state;

/// Smallest share of a normal or lognormal distribution that its truncation window may hold
/// (bounds the expected rejections per sample to 1000).
const MIN_WINDOW_PROBABILITY: f64 = 1e-3;

/// Fraction of a batch interval by which a time short of a batch's start still belongs to it
/// (a run's time, a sum of steps, can fall a rounding short).
const BATCH_ROUNDING: f64 = 1e-9;

/// Relative tolerance of geometric orthogonality checks and of the fraction sum.
const TOLERANCE: f64 = 1e-9;

fn invalid(reason: String) -> DemError {
    DemError::InvalidParameter(format!("insertion: {reason}"))
}

fn positive(value: f64, what: &str) -> Result<(), DemError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(format!(
            "{what} must be positive and finite, got {value}"
        )))
    }
}

fn finite_vector(v: &Vector3<f64>, what: &str) -> Result<(), DemError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(invalid(format!("{what} must be finite, got {v:?}")))
    }
}

fn sphere_volume(radius: f64) -> f64 {
    4.0 / 3.0 * PI * radius.powi(3)
}

/// Mass [kg] of a sphere of radius `radius` [m] and `material`: the mass it has as a particle.
fn sphere_mass(radius: f64, material: MaterialId, materials: &MaterialTable) -> f64 {
    particles::sphere_mass(
        mass_coefficient(materials.material(material).density),
        radius,
    )
}

/// A particle to be added: centre [m], velocity [m/s], radius [m] and material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Template {
    /// Centre position [m].
    pub position: Vector3<f64>,
    /// Initial velocity [m/s].
    pub velocity: Vector3<f64>,
    /// Radius [m].
    pub radius: f64,
    /// Material.
    pub material: MaterialId,
}

/// What a pack or a stream step produced, with any shortfall explained.
#[derive(Debug, Clone, PartialEq)]
pub struct InsertionReport {
    /// The placed particles, in placement order.
    pub particles: Vec<Template>,
    /// Particles asked for: the count target; for a volume-fraction pack the count that reached
    /// the target, or when short an estimate (inserted + missing solid volume / mean sampled
    /// particle volume); for a stream step the particles due now plus the carried backlog.
    pub requested: usize,
    /// Particles placed (`particles.len()`).
    pub inserted: usize,
    /// Candidate positions tried.
    pub attempts: usize,
    /// Solid volume of the placed particles [m³].
    pub solid_volume: f64,
    /// Mass of the placed particles [kg].
    pub mass: f64,
    /// Why fewer than `requested` were placed; `None` when all were.
    pub shortfall_reason: Option<String>,
}

/// Whether the fractions of a discrete distribution are shares of mass or of number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FractionBasis {
    /// Share of the total mass; number ∝ fraction / (ρ r³).
    Mass,
    /// Share of the particle count.
    Number,
}

/// One class of a discrete size distribution: radius [m], material and fraction [-].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeClass {
    /// Radius [m], positive.
    pub radius: f64,
    /// Material of the class.
    pub material: MaterialId,
    /// Fraction [-], non-negative; the fractions of all classes sum to 1 within 1e-9.
    pub fraction: f64,
}

/// A distribution of particle radii [m] (and materials).
#[derive(Debug, Clone, PartialEq)]
pub enum SizeDistribution {
    /// Discrete classes with fractions by mass or by number (summing to 1 within 1e-9; no
    /// silent normalisation).
    Discrete {
        /// The classes.
        classes: Vec<SizeClass>,
        /// Basis of the fractions.
        by: FractionBasis,
    },
    /// Radius uniform in [min, max] [m] (by number).
    Uniform {
        /// Smallest radius [m].
        min: f64,
        /// Largest radius [m].
        max: f64,
        /// Material.
        material: MaterialId,
    },
    /// Normal radius of `mean` and `std` [m], truncated to [min, max] [m] by rejection.
    Normal {
        /// Mean of the untruncated distribution [m].
        mean: f64,
        /// Standard deviation of the untruncated distribution [m].
        std: f64,
        /// Smallest radius [m].
        min: f64,
        /// Largest radius [m].
        max: f64,
        /// Material.
        material: MaterialId,
    },
    /// Lognormal radius: ln r normal with mean ln `median` [m] and deviation `sigma` [-],
    /// truncated to [min, max] [m] by rejection.
    LogNormal {
        /// Median of the untruncated distribution [m].
        median: f64,
        /// Standard deviation of ln r [-].
        sigma: f64,
        /// Smallest radius [m].
        min: f64,
        /// Largest radius [m].
        max: f64,
        /// Material.
        material: MaterialId,
    },
}

/// Standard normal CDF Φ(x) through erf of Abramowitz & Stegun 7.1.26 (|error| < 1.5e-7).
fn standard_normal_cdf(x: f64) -> f64 {
    let z = x.abs() / SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-z * z).exp();
    0.5 * (1.0 + erf.copysign(x))
}

/// A standard normal deviate by Box–Muller (one of the pair).
fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// A normal deviate of mean `mu` and deviation `s` truncated to [lo, hi], by rejection.
fn truncated_normal<R: Rng + ?Sized>(rng: &mut R, mu: f64, s: f64, lo: f64, hi: f64) -> f64 {
    loop {
        let x = mu + s * standard_normal(rng);
        if (lo..=hi).contains(&x) {
            return x;
        }
    }
}

/// Checks a truncated normal: positive deviation, lo < hi, and enough probability in [lo, hi].
fn validate_truncated_normal(
    mu: f64,
    s: f64,
    lo: f64,
    hi: f64,
    what: &str,
) -> Result<(), DemError> {
    if !mu.is_finite() {
        return Err(invalid(format!("{what}: centre must be finite, got {mu}")));
    }
    positive(s, &format!("{what}: deviation"))?;
    let p = standard_normal_cdf((hi - mu) / s) - standard_normal_cdf((lo - mu) / s);
    if p < MIN_WINDOW_PROBABILITY {
        return Err(invalid(format!(
            "{what}: the truncation window holds only {p:.2e} of the distribution (at least {MIN_WINDOW_PROBABILITY:e} needed)"
        )));
    }
    Ok(())
}

impl SizeDistribution {
    /// Checks radii (positive, min < max), fractions (non-negative, sum 1 within 1e-9),
    /// truncation windows and that every material exists in `materials`.
    pub fn validate(&self, materials: &MaterialTable) -> Result<(), DemError> {
        let known = |m: MaterialId| {
            if (m.0 as usize) < materials.len() {
                Ok(())
            } else {
                Err(invalid(format!("unknown material {}", m.0)))
            }
        };
        let range = |min: f64, max: f64| {
            positive(min, "minimum radius")?;
            positive(max, "maximum radius")?;
            if min < max {
                Ok(())
            } else {
                Err(invalid(format!(
                    "minimum radius {min} must be below maximum {max}"
                )))
            }
        };
        match self {
            SizeDistribution::Discrete { classes, .. } => {
                if classes.is_empty() {
                    return Err(invalid("a discrete distribution needs a class".into()));
                }
                for (k, c) in classes.iter().enumerate() {
                    positive(c.radius, &format!("radius of class {k}"))?;
                    known(c.material)?;
                    if !(c.fraction.is_finite() && c.fraction >= 0.0) {
                        return Err(invalid(format!(
                            "fraction of class {k} must be non-negative, got {}",
                            c.fraction
                        )));
                    }
                }
                let sum: f64 = classes.iter().map(|c| c.fraction).sum();
                if (sum - 1.0).abs() > TOLERANCE {
                    return Err(invalid(format!(
                        "fractions must sum to 1 within {TOLERANCE:e}, they sum to {sum}"
                    )));
                }
                Ok(())
            }
            SizeDistribution::Uniform { min, max, material } => {
                range(*min, *max)?;
                known(*material)
            }
            SizeDistribution::Normal {
                mean,
                std,
                min,
                max,
                material,
            } => {
                range(*min, *max)?;
                validate_truncated_normal(*mean, *std, *min, *max, "normal radius")?;
                known(*material)
            }
            SizeDistribution::LogNormal {
                median,
                sigma,
                min,
                max,
                material,
            } => {
                range(*min, *max)?;
                positive(*median, "lognormal median")?;
                validate_truncated_normal(
                    median.ln(),
                    *sigma,
                    min.ln(),
                    max.ln(),
                    "lognormal radius",
                )?;
                known(*material)
            }
        }
    }

    /// Largest radius the distribution can give [m].
    pub fn max_radius(&self) -> f64 {
        match self {
            SizeDistribution::Discrete { classes, .. } => {
                classes.iter().map(|c| c.radius).fold(0.0, f64::max)
            }
            SizeDistribution::Uniform { max, .. }
            | SizeDistribution::Normal { max, .. }
            | SizeDistribution::LogNormal { max, .. } => *max,
        }
    }

    /// Draws a radius [m] and its material. The distribution must have passed
    /// [`SizeDistribution::validate`] (an unchecked truncation window may never be hit).
    pub fn sample<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        materials: &MaterialTable,
    ) -> (f64, MaterialId) {
        match self {
            SizeDistribution::Discrete { classes, by } => {
                let weight = |c: &SizeClass| match by {
                    FractionBasis::Number => c.fraction,
                    FractionBasis::Mass => {
                        c.fraction / sphere_mass(c.radius, c.material, materials)
                    }
                };
                let total: f64 = classes.iter().map(weight).sum();
                let mut u = rng.random::<f64>() * total;
                for c in classes {
                    u -= weight(c);
                    if u < 0.0 {
                        return (c.radius, c.material);
                    }
                }
                let last = classes
                    .iter()
                    .rev()
                    .find(|c| c.fraction > 0.0)
                    .unwrap_or(&classes[0]);
                (last.radius, last.material)
            }
            SizeDistribution::Uniform { min, max, material } => {
                (min + (max - min) * rng.random::<f64>(), *material)
            }
            SizeDistribution::Normal {
                mean,
                std,
                min,
                max,
                material,
            } => (truncated_normal(rng, *mean, *std, *min, *max), *material),
            SizeDistribution::LogNormal {
                median,
                sigma,
                min,
                max,
                material,
            } => (
                truncated_normal(rng, median.ln(), *sigma, min.ln(), max.ln())
                    .exp()
                    .clamp(*min, *max),
                *material,
            ),
        }
    }
}

/// A planar insertion face; its extrusion runs along its unit normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InsertionFace {
    /// A rectangle `center ± u ± v` [m]; `u` ⟂ `v` are half-extent vectors [m] and `normal`
    /// (any length, ⟂ both) gives the extrusion direction.
    Rectangle {
        /// Centre [m].
        center: Vector3<f64>,
        /// First half-extent vector [m].
        u: Vector3<f64>,
        /// Second half-extent vector [m], perpendicular to `u`.
        v: Vector3<f64>,
        /// Extrusion direction (normalised internally).
        normal: Vector3<f64>,
    },
    /// A disk of `radius` [m] about `center` [m] perpendicular to `normal` (any length).
    Disk {
        /// Centre [m].
        center: Vector3<f64>,
        /// Extrusion direction (normalised internally).
        normal: Vector3<f64>,
        /// Radius [m].
        radius: f64,
    },
    /// A triangle (e.g. one of an STL mesh) [m]; extruded along (b − a) × (c − a).
    Triangle {
        /// First vertex [m].
        a: Vector3<f64>,
        /// Second vertex [m].
        b: Vector3<f64>,
        /// Third vertex [m].
        c: Vector3<f64>,
    },
}

/// Two unit vectors completing the unit `n` to a right-handed orthonormal basis.
fn perpendicular_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = n.cross(&helper).normalize();
    (e1, n.cross(&e1))
}

/// A point uniform in the disk of radius `radius` about `center` perpendicular to unit `n`.
fn point_in_disk<R: Rng + ?Sized>(
    rng: &mut R,
    center: &Vector3<f64>,
    n: &Vector3<f64>,
    radius: f64,
) -> Vector3<f64> {
    let (e1, e2) = perpendicular_basis(n);
    let rho = radius * rng.random::<f64>().sqrt();
    let theta = 2.0 * PI * rng.random::<f64>();
    center + (e1 * theta.cos() + e2 * theta.sin()) * rho
}

impl InsertionFace {
    /// Unit normal: the extrusion direction.
    pub fn unit_normal(&self) -> Vector3<f64> {
        match self {
            InsertionFace::Rectangle { normal, .. } | InsertionFace::Disk { normal, .. } => {
                normal.normalize()
            }
            InsertionFace::Triangle { a, b, c } => (b - a).cross(&(c - a)).normalize(),
        }
    }

    /// Area [m²].
    pub fn area(&self) -> f64 {
        match self {
            InsertionFace::Rectangle { u, v, .. } => 4.0 * u.norm() * v.norm(),
            InsertionFace::Disk { radius, .. } => PI * radius * radius,
            InsertionFace::Triangle { a, b, c } => 0.5 * (b - a).cross(&(c - a)).norm(),
        }
    }

    /// Largest distance a point can keep from the face's edges [m] (inradius).
    fn inradius(&self) -> f64 {
        match self {
            InsertionFace::Rectangle { u, v, .. } => u.norm().min(v.norm()),
            InsertionFace::Disk { radius, .. } => *radius,
            InsertionFace::Triangle { a, b, c } => {
                2.0 * self.area() / ((b - a).norm() + (c - b).norm() + (a - c).norm())
            }
        }
    }

    fn validate(&self) -> Result<(), DemError> {
        let orthogonal = |p: &Vector3<f64>, q: &Vector3<f64>, what: &str| {
            if p.dot(q).abs() <= TOLERANCE * p.norm() * q.norm() {
                Ok(())
            } else {
                Err(invalid(format!("rectangle: {what} must be perpendicular")))
            }
        };
        match self {
            InsertionFace::Rectangle {
                center,
                u,
                v,
                normal,
            } => {
                finite_vector(center, "rectangle centre")?;
                positive(u.norm(), "rectangle half-extent |u|")?;
                positive(v.norm(), "rectangle half-extent |v|")?;
                positive(normal.norm(), "rectangle normal length")?;
                orthogonal(u, v, "u and v")?;
                orthogonal(u, normal, "u and the normal")?;
                orthogonal(v, normal, "v and the normal")
            }
            InsertionFace::Disk {
                center,
                normal,
                radius,
            } => {
                finite_vector(center, "disk centre")?;
                positive(normal.norm(), "disk normal length")?;
                positive(*radius, "disk radius")
            }
            InsertionFace::Triangle { a, b, c } => {
                for (p, name) in [(a, "a"), (b, "b"), (c, "c")] {
                    finite_vector(p, &format!("triangle vertex {name}"))?;
                }
                positive(self.area(), "triangle area")
            }
        }
    }

    /// A point uniform in the face shrunk by `inset` [m] from its edges.
    fn sample_point<R: Rng + ?Sized>(&self, rng: &mut R, inset: f64) -> Vector3<f64> {
        match self {
            InsertionFace::Rectangle { center, u, v, .. } => {
                let su = (1.0 - inset / u.norm()) * (2.0 * rng.random::<f64>() - 1.0);
                let sv = (1.0 - inset / v.norm()) * (2.0 * rng.random::<f64>() - 1.0);
                center + u * su + v * sv
            }
            InsertionFace::Disk {
                center,
                normal,
                radius,
            } => point_in_disk(rng, center, &normal.normalize(), radius - inset),
            InsertionFace::Triangle { a, b, c } => {
                // The inset triangle is the triangle scaled about its incentre.
                let (la, lb, lc) = ((c - b).norm(), (a - c).norm(), (b - a).norm());
                let incentre = (a * la + b * lb + c * lc) / (la + lb + lc);
                let scale = 1.0 - inset / self.inradius();
                let s = rng.random::<f64>().sqrt();
                let t = rng.random::<f64>();
                let p = a * (1.0 - s) + b * (s * (1.0 - t)) + c * (s * t);
                incentre + (p - incentre) * scale
            }
        }
    }

    /// Points whose bounding box contains the face [m].
    pub fn bounding_points(&self) -> Vec<Vector3<f64>> {
        match self {
            InsertionFace::Rectangle { center, u, v, .. } => {
                vec![
                    center + u + v,
                    center + u - v,
                    center - u + v,
                    center - u - v,
                ]
            }
            InsertionFace::Disk { center, radius, .. } => {
                let d = Vector3::repeat(*radius);
                vec![center + d, center - d]
            }
            InsertionFace::Triangle { a, b, c } => vec![*a, *b, *c],
        }
    }
}

/// A volume particles are placed in, whole spheres inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InsertionRegion {
    /// Axis-aligned box between corners `min` and `max` [m].
    Box {
        /// Lower corner [m].
        min: Vector3<f64>,
        /// Upper corner [m].
        max: Vector3<f64>,
    },
    /// Cylinder from `base_center` [m] along `axis` (any length) for `height` [m].
    Cylinder {
        /// Centre of the base disk [m].
        base_center: Vector3<f64>,
        /// Axis direction (normalised internally).
        axis: Vector3<f64>,
        /// Radius [m].
        radius: f64,
        /// Height [m].
        height: f64,
    },
    /// A face extruded by `depth` [m] along its unit normal.
    Extruded {
        /// The face.
        face: InsertionFace,
        /// Extrusion depth [m].
        depth: f64,
    },
}

impl InsertionRegion {
    /// The region as a face extruded along its unit normal by a depth [m]: a box is its
    /// bottom rectangle extruded along +z, a cylinder its base disk extruded along the axis.
    pub fn extruded(&self) -> (InsertionFace, f64) {
        match *self {
            InsertionRegion::Box { min, max } => {
                let half = (max - min) * 0.5;
                (
                    InsertionFace::Rectangle {
                        center: Vector3::new(min.x + half.x, min.y + half.y, min.z),
                        u: Vector3::x() * half.x,
                        v: Vector3::y() * half.y,
                        normal: Vector3::z(),
                    },
                    max.z - min.z,
                )
            }
            InsertionRegion::Cylinder {
                base_center,
                axis,
                radius,
                height,
            } => (
                InsertionFace::Disk {
                    center: base_center,
                    normal: axis,
                    radius,
                },
                height,
            ),
            InsertionRegion::Extruded { face, depth } => (face, depth),
        }
    }

    /// Volume [m³].
    pub fn volume(&self) -> f64 {
        let (face, depth) = self.extruded();
        face.area() * depth
    }

    /// Checks the geometry and that a sphere of `max_radius` [m] fits inside.
    pub fn validate(&self, max_radius: f64) -> Result<(), DemError> {
        let fits = |room: f64, what: &str| {
            if max_radius <= room {
                Ok(())
            } else {
                Err(invalid(format!(
                    "a particle of radius {max_radius} m does not fit: {what} allows radii up to {room} m"
                )))
            }
        };
        if let InsertionRegion::Box { min, max } = self {
            finite_vector(min, "box corner min")?;
            finite_vector(max, "box corner max")?;
            positive((max - min).min(), "box extent max − min (every axis)")?;
        }
        let (face, depth) = self.extruded();
        face.validate()?;
        positive(depth, "extrusion depth (height)")?;
        fits(face.inradius(), "the cross-section's inradius")?;
        fits(0.5 * depth, "half the extrusion depth (height)")
    }

    /// A centre uniform among those whose sphere of `radius` [m] lies inside the region.
    fn sample_center<R: Rng + ?Sized>(&self, rng: &mut R, radius: f64) -> Vector3<f64> {
        let (face, depth) = self.extruded();
        let on_face = face.sample_point(rng, radius);
        on_face + face.unit_normal() * (radius + (depth - 2.0 * radius) * rng.random::<f64>())
    }

    /// Corners (lower, upper) of an axis-aligned box containing the region [m].
    fn bounding_box(&self) -> (Vector3<f64>, Vector3<f64>) {
        let (face, depth) = self.extruded();
        let shift = face.unit_normal() * depth;
        let points = face.bounding_points();
        points.iter().flat_map(|p| [*p, p + shift]).fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.inf(&p), hi.sup(&p)),
        )
    }
}

/// Spheres for the overlap test: small ones (radius ≤ half a cell) in a hash grid of cubic
/// cells, larger ones in a list tested one by one.
struct SphereIndex {
    cell: f64,
    cells: HashMap<[i64; 3], Vec<usize>>,
    large: Vec<usize>,
    centres: Vec<Vector3<f64>>,
    radii: Vec<f64>,
}

impl SphereIndex {
    /// An index for candidates of radius ≤ `max_radius` [m].
    fn new(max_radius: f64) -> Self {
        SphereIndex {
            cell: 2.0 * max_radius,
            cells: HashMap::new(),
            large: Vec::new(),
            centres: Vec::new(),
            radii: Vec::new(),
        }
    }

    fn key(&self, x: &Vector3<f64>) -> [i64; 3] {
        [0, 1, 2].map(|i| (x[i] / self.cell).floor() as i64)
    }

    fn insert(&mut self, x: Vector3<f64>, radius: f64) {
        let k = self.centres.len();
        if radius <= 0.5 * self.cell {
            self.cells.entry(self.key(&x)).or_default().push(k);
        } else {
            self.large.push(k);
        }
        self.centres.push(x);
        self.radii.push(radius);
    }

    /// Whether a sphere at `x` of `radius` ≤ half a cell overlaps a stored one. Stored small
    /// spheres are within one cell per axis of any sphere they overlap.
    fn overlaps(&self, x: &Vector3<f64>, radius: f64) -> bool {
        let hits = |k: &usize| {
            let reach = radius + self.radii[*k];
            (self.centres[*k] - x).norm_squared() < reach * reach
        };
        if self.large.iter().any(hits) {
            return true;
        }
        let [i, j, l] = self.key(x);
        (-1..=1).any(|di| {
            (-1..=1).any(|dj| {
                (-1..=1).any(|dl| {
                    self.cells
                        .get(&[i + di, j + dj, l + dl])
                        .is_some_and(|list| list.iter().any(hits))
                })
            })
        })
    }
}

/// What a placed sphere must stay clear of.
#[derive(Debug, Clone, Copy, Default)]
pub struct Boundaries<'a> {
    /// Plane and cylinder walls.
    pub shapes: &'a [WallShape],
    /// Triangle-mesh walls.
    pub meshes: &'a [&'a TriangleMesh],
}

impl Boundaries<'_> {
    /// Whether a sphere (`center` [m], `radius` [m]) penetrates a wall or a mesh.
    fn penetrated(&self, center: &Vector3<f64>, radius: f64, scratch: &mut Vec<u32>) -> bool {
        self.shapes.iter().any(|w| w.distance(center).0 < radius)
            || self
                .meshes
                .iter()
                .any(|m| m.overlaps_sphere(center, radius, scratch))
    }
}

/// Random sequential addition into one region against walls and indexed spheres.
struct Placer<'a> {
    region: &'a InsertionRegion,
    walls: Boundaries<'a>,
    index: SphereIndex,
    attempts: usize,
    /// Candidate triangles of a mesh query.
    scratch: Vec<u32>,
}

impl<'a> Placer<'a> {
    /// Indexes the existing spheres that can reach the region for candidates up to
    /// `max_radius` [m].
    fn new(
        region: &'a InsertionRegion,
        walls: Boundaries<'a>,
        positions: &[Vector3<f64>],
        radii: &[f64],
        max_radius: f64,
    ) -> Self {
        assert_eq!(
            positions.len(),
            radii.len(),
            "insertion: existing positions and radii differ in length"
        );
        let mut index = SphereIndex::new(max_radius);
        let (lo, hi) = region.bounding_box();
        for (x, &r) in positions.iter().zip(radii) {
            let reach = r + max_radius;
            if (0..3).all(|i| x[i] + reach >= lo[i] && x[i] - reach <= hi[i]) {
                index.insert(*x, r);
            }
        }
        Placer {
            region,
            walls,
            index,
            attempts: 0,
            scratch: Vec::new(),
        }
    }

    /// Places a sphere of `radius` [m] in at most `max_attempts` trials.
    fn place<R: Rng + ?Sized>(
        &mut self,
        rng: &mut R,
        radius: f64,
        max_attempts: usize,
    ) -> Option<Vector3<f64>> {
        for _ in 0..max_attempts {
            self.attempts += 1;
            let x = self.region.sample_center(rng, radius);
            if self.walls.penetrated(&x, radius, &mut self.scratch)
                || self.index.overlaps(&x, radius)
            {
                continue;
            }
            self.index.insert(x, radius);
            return Some(x);
        }
        None
    }
}

/// The size and position generators of a seed.
fn generators(seed: u64) -> (Pcg64, Pcg64) {
    (
        Pcg64::seed_from_u64(seed),
        Pcg64::seed_from_u64(seed ^ 0x9E37_79B9_7F4A_7C15),
    )
}

/// Collects placed templates into a report.
struct Tally<'m> {
    materials: &'m MaterialTable,
    particles: Vec<Template>,
    solid_volume: f64,
    mass: f64,
}

impl<'m> Tally<'m> {
    fn new(materials: &'m MaterialTable) -> Self {
        Tally {
            materials,
            particles: Vec::new(),
            solid_volume: 0.0,
            mass: 0.0,
        }
    }

    fn push(&mut self, template: Template) {
        self.solid_volume += sphere_volume(template.radius);
        self.mass += sphere_mass(template.radius, template.material, self.materials);
        self.particles.push(template);
    }

    fn report(
        self,
        requested: usize,
        attempts: usize,
        shortfall_reason: Option<String>,
    ) -> InsertionReport {
        InsertionReport {
            inserted: self.particles.len(),
            particles: self.particles,
            requested,
            attempts,
            solid_volume: self.solid_volume,
            mass: self.mass,
            shortfall_reason,
        }
    }
}

/// What a pack fills its region to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PackTarget {
    /// A number of particles.
    Count(usize),
    /// Solid volume / region volume [-], in (0, 1); the last particle is added when it brings
    /// the fraction nearer to the target.
    VolumeFraction(f64),
}

/// Fills a region at once by random sequential addition.
#[derive(Debug, Clone, PartialEq)]
pub struct Pack {
    /// Where to place (whole spheres inside).
    pub region: InsertionRegion,
    /// How much to place.
    pub target: PackTarget,
    /// Sizes and materials.
    pub distribution: SizeDistribution,
    /// Initial velocity of every particle [m/s].
    pub velocity: Vector3<f64>,
    /// Seed of the generators.
    pub seed: u64,
    /// Position trials per particle; the pack stops short when one particle exhausts them.
    pub max_attempts: usize,
}

impl Pack {
    /// Places the particles around the `existing` spheres (centres [m], radii [m]) and inside
    /// the walls; errors on invalid input, reports any shortfall.
    ///
    /// # Panics
    /// If `existing_positions` and `existing_radii` differ in length.
    pub fn generate(
        &self,
        existing_positions: &[Vector3<f64>],
        existing_radii: &[f64],
        walls: Boundaries,
        materials: &MaterialTable,
    ) -> Result<InsertionReport, DemError> {
        self.distribution.validate(materials)?;
        let max_radius = self.distribution.max_radius();
        self.region.validate(max_radius)?;
        finite_vector(&self.velocity, "pack velocity")?;
        if self.max_attempts == 0 {
            return Err(invalid("pack max_attempts must be at least 1".into()));
        }
        let target_volume = match self.target {
            PackTarget::Count(_) => f64::INFINITY,
            PackTarget::VolumeFraction(phi) if phi > 0.0 && phi < 1.0 => phi * self.region.volume(),
            PackTarget::VolumeFraction(phi) => {
                return Err(invalid(format!(
                    "volume fraction must lie in (0, 1), got {phi}"
                )))
            }
        };
        let count = match self.target {
            PackTarget::Count(n) => n,
            PackTarget::VolumeFraction(_) => usize::MAX,
        };
        let (mut sizes, mut positions) = generators(self.seed);
        let mut placer = Placer::new(
            &self.region,
            walls,
            existing_positions,
            existing_radii,
            max_radius,
        );
        let mut tally = Tally::new(materials);
        let (mut sampled, mut sampled_volume) = (0usize, 0.0);
        while tally.particles.len() < count {
            let (radius, material) = self.distribution.sample(&mut sizes, materials);
            let volume = sphere_volume(radius);
            if tally.solid_volume + 0.5 * volume > target_volume {
                break;
            }
            sampled += 1;
            sampled_volume += volume;
            match placer.place(&mut positions, radius, self.max_attempts) {
                Some(position) => tally.push(Template {
                    position,
                    velocity: self.velocity,
                    radius,
                    material,
                }),
                None => {
                    let inserted = tally.particles.len();
                    let phi = tally.solid_volume / self.region.volume();
                    let requested = match self.target {
                        PackTarget::Count(n) => n,
                        PackTarget::VolumeFraction(_) => {
                            let mean = sampled_volume / sampled as f64;
                            inserted + ((target_volume - tally.solid_volume) / mean).ceil() as usize
                        }
                    };
                    let reason = format!(
                        "particle {} (radius {radius:.4e} m) found no free position in {} attempts; \
                         stopped at {inserted} particles, volume fraction {phi:.4} (random sequential \
                         addition of equal spheres jams near 0.38 in bulk, lower along the region's boundary)",
                        inserted + 1,
                        self.max_attempts
                    );
                    let attempts = placer.attempts;
                    return Ok(tally.report(requested, attempts, Some(reason)));
                }
            }
        }
        let inserted = tally.particles.len();
        let attempts = placer.attempts;
        Ok(tally.report(inserted, attempts, None))
    }
}

/// Rate of a stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StreamRate {
    /// Particles per second [1/s].
    ParticlesPerSecond(f64),
    /// Mass per second [kg/s], converted through the sampled particle masses.
    KilogramsPerSecond(f64),
}

/// The input of a [`Stream`].
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSpec {
    /// Insertion face; particles are placed in it extruded along its unit normal.
    pub face: InsertionFace,
    /// Extrusion depth [m], at least the largest diameter.
    pub extrusion: f64,
    /// Insertion rate.
    pub rate: StreamRate,
    /// Initial velocity of every particle [m/s].
    pub velocity: Vector3<f64>,
    /// Sizes and materials.
    pub distribution: SizeDistribution,
    /// Seed of the generators.
    pub seed: u64,
    /// Time the stream starts [s].
    pub start: f64,
    /// Time the stream ends [s] (may be infinite).
    pub end: f64,
    /// Position trials per particle and step before it is carried over.
    pub max_attempts_per_particle: usize,
    /// Interval between insertions [s], as LIGGGHTS' `insert_every`: at start + k × interval
    /// the particles due by start + (k + 1) × interval (or the end) are placed at once. `None`
    /// places each particle at the step it becomes due.
    pub batch_interval: Option<f64>,
}

/// A continuous inflow through an extruded face; particles that find no room are carried
/// over to later steps.
#[derive(Debug, Clone)]
pub struct Stream {
    spec: StreamSpec,
    region: InsertionRegion,
    materials: MaterialTable,
    sizes: CountedPcg,
    positions: CountedPcg,
    /// The next sampled particle, not yet due.
    next: Option<(f64, MaterialId)>,
    /// Due but not yet placed, in order.
    backlog: Vec<(f64, MaterialId)>,
    /// Particles (or kilograms) made due so far.
    consumed: f64,
    inserted_total: usize,
    inserted_mass: f64,
}

impl Stream {
    /// A stream of `spec`, checked, with the materials it samples masses from.
    pub fn new(spec: StreamSpec, materials: &MaterialTable) -> Result<Self, DemError> {
        spec.distribution.validate(materials)?;
        let region = InsertionRegion::Extruded {
            face: spec.face,
            depth: spec.extrusion,
        };
        region.validate(spec.distribution.max_radius())?;
        let (StreamRate::ParticlesPerSecond(rate) | StreamRate::KilogramsPerSecond(rate)) =
            spec.rate;
        positive(rate, "stream rate")?;
        finite_vector(&spec.velocity, "stream velocity")?;
        if !(spec.start.is_finite() && spec.end >= spec.start) {
            return Err(invalid(format!(
                "stream times need a finite start ≤ end, got start {} and end {}",
                spec.start, spec.end
            )));
        }
        if spec.max_attempts_per_particle == 0 {
            return Err(invalid(
                "stream max_attempts_per_particle must be at least 1".into(),
            ));
        }
        if let Some(interval) = spec.batch_interval {
            positive(interval, "stream batch interval")?;
        }
        let (sizes, positions) = CountedPcg::pair(spec.seed);
        Ok(Stream {
            spec,
            region,
            materials: materials.clone(),
            sizes,
            positions,
            next: None,
            backlog: Vec::new(),
            consumed: 0.0,
            inserted_total: 0,
            inserted_mass: 0.0,
        })
    }

    /// The input of the stream.
    pub fn spec(&self) -> &StreamSpec {
        &self.spec
    }

    /// Makes due the particles whose share of rate × (min(t, end) − start) has accrued by time
    /// `t` [s] and adds them to the backlog; returns how many became due. The allowance is
    /// computed from the absolute time, so the cumulative count (or mass, to within one
    /// particle) is exact however the calls are spaced; repeated times add nothing.
    ///
    /// # Panics
    /// If `t` is not finite.
    pub fn due(&mut self, t: f64) -> usize {
        assert!(
            t.is_finite(),
            "insertion: stream time must be finite, got {t}"
        );
        let allowance = self.rate() * self.active_time(t);
        let mut count = 0;
        loop {
            let (next, cost) = self.peek();
            if self.consumed + cost > allowance + TOLERANCE * cost {
                return count;
            }
            self.consumed += cost;
            self.backlog.push(next);
            self.next = None;
            count += 1;
        }
    }

    /// The earliest time [s] at which [`Stream::due`] makes another particle due; infinite
    /// once the stream has ended. Samples the next particle if it is not yet (the one `due`
    /// takes next, so that the particles are the same).
    pub fn next_due_time(&mut self) -> f64 {
        let (_, cost) = self.peek();
        // the active time after which the next particle is due
        let needed = (self.consumed + cost - TOLERANCE * cost) / self.rate();
        let t = match self.spec.batch_interval {
            None => self.spec.start + needed,
            Some(interval) => {
                // the first batch whose allowance reaches it, unless the end comes first
                let batch = ((needed / interval).ceil() - 1.0).max(0.0);
                if needed > self.spec.end - self.spec.start {
                    return f64::INFINITY;
                }
                self.spec.start + batch * interval
            }
        };
        if t > self.spec.end {
            f64::INFINITY
        } else {
            t
        }
    }

    /// The time [s] whose share of the rate has accrued by time `t` [s]: min(t, end) − start,
    /// or with batches the end of the batch interval `t` lies in (capped at the end).
    fn active_time(&self, t: f64) -> f64 {
        let (start, end) = (self.spec.start, self.spec.end);
        match self.spec.batch_interval {
            _ if t < start => 0.0,
            None => t.min(end) - start,
            Some(interval) => {
                // a time a rounding short of a batch's start belongs to that batch
                let batch = ((t - start) / interval + BATCH_ROUNDING).floor();
                ((batch + 1.0) * interval).min(end - start)
            }
        }
    }

    /// Particles [1/s] or kilograms [kg/s] per second.
    fn rate(&self) -> f64 {
        let (StreamRate::ParticlesPerSecond(rate) | StreamRate::KilogramsPerSecond(rate)) =
            self.spec.rate;
        rate
    }

    /// The next particle (radius [m], material), sampled once and kept until it is due, and
    /// its cost against the rate: 1, or its mass [kg].
    fn peek(&mut self) -> ((f64, MaterialId), f64) {
        let (radius, material) = *self.next.get_or_insert_with(|| {
            self.spec
                .distribution
                .sample(&mut self.sizes, &self.materials)
        });
        let cost = match self.spec.rate {
            StreamRate::ParticlesPerSecond(_) => 1.0,
            StreamRate::KilogramsPerSecond(_) => sphere_mass(radius, material, &self.materials),
        };
        ((radius, material), cost)
    }

    /// Makes due the particles up to time `t` [s] ([`Stream::due`]) and places the backlog
    /// around the `existing` spheres (centres [m], radii [m]) and inside the walls; the ones
    /// that find no room stay in the backlog and are reported.
    ///
    /// # Panics
    /// If `t` is not finite or `existing_positions` and `existing_radii` differ in length.
    pub fn insert_step(
        &mut self,
        t: f64,
        existing_positions: &[Vector3<f64>],
        existing_radii: &[f64],
        walls: Boundaries,
    ) -> InsertionReport {
        self.due(t);
        let requested = self.backlog.len();
        let mut placer = Placer::new(
            &self.region,
            walls,
            existing_positions,
            existing_radii,
            self.spec.distribution.max_radius(),
        );
        let mut tally = Tally::new(&self.materials);
        let mut left = Vec::new();
        for (radius, material) in std::mem::take(&mut self.backlog) {
            match placer.place(
                &mut self.positions,
                radius,
                self.spec.max_attempts_per_particle,
            ) {
                Some(position) => tally.push(Template {
                    position,
                    velocity: self.spec.velocity,
                    radius,
                    material,
                }),
                None => left.push((radius, material)),
            }
        }
        let reason = (!left.is_empty()).then(|| {
            format!(
                "{} of {requested} due particles found no free position in {} attempts each \
                 (the extruded volume is too crowded for the rate); carried over to the next step",
                left.len(),
                self.spec.max_attempts_per_particle
            )
        });
        self.backlog = left;
        self.inserted_total += tally.particles.len();
        self.inserted_mass += tally.mass;
        let attempts = placer.attempts;
        tally.report(requested, attempts, reason)
    }

    /// Particles due but not yet placed: the cumulative shortfall.
    pub fn backlog(&self) -> usize {
        self.backlog.len()
    }

    /// Particles placed since the start.
    pub fn inserted_total(&self) -> usize {
        self.inserted_total
    }

    /// Mass placed since the start [kg].
    pub fn inserted_mass(&self) -> f64 {
        self.inserted_mass
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::Material;
    use crate::walls::PlaneWall;

    fn glass() -> MaterialTable {
        MaterialTable::new(vec![Material::new(48e9, 0.2, 2500.0).unwrap()])
    }

    fn one_size(radius: f64) -> SizeDistribution {
        SizeDistribution::Discrete {
            classes: vec![SizeClass {
                radius,
                material: MaterialId(0),
                fraction: 1.0,
            }],
            by: FractionBasis::Number,
        }
    }

    /// All pairs, including the existing spheres.
    fn assert_no_overlaps(spheres: &[(Vector3<f64>, f64)]) {
        for i in 0..spheres.len() {
            for j in i + 1..spheres.len() {
                let d = (spheres[i].0 - spheres[j].0).norm();
                assert!(
                    d >= spheres[i].1 + spheres[j].1 - 1e-12,
                    "pair ({i}, {j}) overlaps"
                );
            }
        }
    }

    fn cube(side: f64) -> InsertionRegion {
        InsertionRegion::Box {
            min: Vector3::zeros(),
            max: Vector3::repeat(side),
        }
    }

    #[test]
    fn pack_of_500_in_a_box_is_free_of_overlaps_inside_and_reproducible() {
        let materials = glass();
        let floor = [WallShape::Plane(PlaneWall {
            point: Vector3::new(0.0, 0.0, 0.02),
            normal: Vector3::z(),
            velocity: Vector3::zeros(),
        })];
        let walls = Boundaries {
            shapes: &floor,
            meshes: &[],
        };
        let (big_x, big_r) = (Vector3::new(0.05, 0.05, 0.06), 0.02);
        let pack = |seed| Pack {
            region: cube(0.1),
            target: PackTarget::Count(500),
            distribution: SizeDistribution::Uniform {
                min: 0.003,
                max: 0.005,
                material: MaterialId(0),
            },
            velocity: Vector3::new(0.0, 0.0, -1.0),
            seed,
            max_attempts: 10_000,
        };
        let report = pack(7)
            .generate(&[big_x], &[big_r], walls, &materials)
            .unwrap();
        assert_eq!((report.inserted, report.requested), (500, 500));
        assert!(report.shortfall_reason.is_none());
        let mut spheres: Vec<_> = report
            .particles
            .iter()
            .map(|p| (p.position, p.radius))
            .collect();
        for p in &report.particles {
            assert!((0..3)
                .all(|i| p.position[i] - p.radius >= -1e-12
                    && p.position[i] + p.radius <= 0.1 + 1e-12));
            assert!(p.position.z - p.radius >= 0.02, "particle below the wall");
            assert_eq!(p.velocity, Vector3::new(0.0, 0.0, -1.0));
        }
        spheres.push((big_x, big_r));
        assert_no_overlaps(&spheres);
        let again = pack(7)
            .generate(&[big_x], &[big_r], walls, &materials)
            .unwrap();
        assert_eq!(again.particles, report.particles);
        let other = pack(8)
            .generate(&[big_x], &[big_r], walls, &materials)
            .unwrap();
        assert_ne!(other.particles, report.particles);
    }

    /// A triangle-mesh wall that cuts the region diagonally (a tilted square of two
    /// triangles, fine index) is penetrated by no placed sphere, and the pack still reaches its
    /// count: positions that touch the mesh are retried, not dropped.
    #[test]
    fn pack_stays_clear_of_a_mesh_wall() {
        let (l, r) = (0.1, 0.003);
        // the plane z = x / 2 + 0.02 over the region's footprint, extended past it
        let z = |x: f64| 0.5 * x + 0.02;
        let vertices = vec![
            Vector3::new(-0.05, -0.05, z(-0.05)),
            Vector3::new(0.15, -0.05, z(0.15)),
            Vector3::new(0.15, 0.15, z(0.15)),
            Vector3::new(-0.05, 0.15, z(-0.05)),
        ];
        let mut mesh = TriangleMesh::try_new(vertices, vec![[0, 1, 2], [0, 2, 3]]).unwrap();
        mesh.build_index(r);
        let pack = Pack {
            region: cube(l),
            target: PackTarget::Count(300),
            distribution: one_size(r),
            velocity: Vector3::zeros(),
            seed: 3,
            max_attempts: 10_000,
        };
        let boundaries = Boundaries {
            shapes: &[],
            meshes: &[&mesh],
        };
        let report = pack.generate(&[], &[], boundaries, &glass()).unwrap();
        assert_eq!((report.inserted, report.requested), (300, 300));
        // distance to the plane z − x/2 − 0.02 = 0 (unit normal (−1/2, 0, 1)/√1.25)
        let mut above = 0;
        for p in &report.particles {
            let d = (p.position.z - z(p.position.x)) / 1.25f64.sqrt();
            assert!(
                d.abs() >= r - 1e-12,
                "sphere at {:?} penetrates the mesh",
                p.position
            );
            above += (d > 0.0) as usize;
        }
        // both sides of the cut are filled
        assert!(above > 0 && above < 300, "{above} of 300 above the mesh");
    }

    /// Packs 4 mm spheres at rest into an 8 cm cube, without walls, to `fraction`; returns the
    /// report and the cube's volume [m³].
    fn pack_cube_to(fraction: f64, seed: u64, max_attempts: usize) -> (InsertionReport, f64) {
        let region = cube(0.08);
        let pack = Pack {
            region,
            target: PackTarget::VolumeFraction(fraction),
            distribution: one_size(0.004),
            velocity: Vector3::zeros(),
            seed,
            max_attempts,
        };
        let report = pack
            .generate(&[], &[], Boundaries::default(), &glass())
            .unwrap();
        (report, region.volume())
    }

    #[test]
    fn pack_reaches_volume_fraction_0_3() {
        let (report, volume) = pack_cube_to(0.3, 1, 20_000);
        let phi = report.solid_volume / volume;
        assert!(
            report.shortfall_reason.is_none(),
            "{:?}",
            report.shortfall_reason
        );
        assert!((phi - 0.3).abs() < 0.02 * 0.3, "phi = {phi}");
    }

    #[test]
    fn pack_beyond_random_close_packing_reports_a_shortfall() {
        let (report, volume) = pack_cube_to(0.7, 2, 5000);
        let reason = report
            .shortfall_reason
            .expect("a shortfall must be reported");
        assert!(reason.contains("no free position"), "{reason}");
        assert!(report.requested > report.inserted);
        assert!(report.solid_volume / volume < 0.45);
    }

    #[test]
    fn by_mass_fractions_become_number_fractions() {
        let materials = glass();
        let class = |radius| SizeClass {
            radius,
            material: MaterialId(0),
            fraction: 0.5,
        };
        let dist = SizeDistribution::Discrete {
            classes: vec![class(0.015), class(0.03)],
            by: FractionBasis::Mass,
        };
        dist.validate(&materials).unwrap();
        let mut rng = Pcg64::seed_from_u64(3);
        let small = (0..20_000)
            .filter(|_| dist.sample(&mut rng, &materials).0 == 0.015)
            .count();
        // Number ratio 8:1 (the ratio's sampling deviation is ~2.2 % at 20 000 samples), and
        // the number fraction 8/9 of the small class within ~4 of its deviations (0.25 %).
        let ratio = small as f64 / (20_000 - small) as f64;
        assert!((ratio - 8.0).abs() < 0.03 * 8.0, "ratio = {ratio}");
        let fraction = small as f64 / 20_000.0;
        assert!(
            (fraction - 8.0 / 9.0).abs() < 0.01 * 8.0 / 9.0,
            "fraction = {fraction}"
        );
    }

    #[test]
    fn normal_and_lognormal_means_match() {
        let materials = glass();
        let mean_of = |dist: &SizeDistribution| {
            dist.validate(&materials).unwrap();
            let mut rng = Pcg64::seed_from_u64(4);
            (0..20_000)
                .map(|_| dist.sample(&mut rng, &materials).0)
                .sum::<f64>()
                / 20_000.0
        };
        let normal = SizeDistribution::Normal {
            mean: 0.01,
            std: 0.002,
            min: 0.001,
            max: 0.05,
            material: MaterialId(0),
        };
        let m = mean_of(&normal);
        assert!((m - 0.01).abs() < 0.02 * 0.01, "normal mean {m}");
        let lognormal = SizeDistribution::LogNormal {
            median: 0.01,
            sigma: 0.3,
            min: 1e-4,
            max: 1.0,
            material: MaterialId(0),
        };
        let expected = 0.01 * (0.5 * 0.3f64 * 0.3).exp();
        let m = mean_of(&lognormal);
        assert!((m - expected).abs() < 0.02 * expected, "lognormal mean {m}");
    }

    #[test]
    fn invalid_inputs_are_rejected_with_reasons() {
        let materials = glass();
        let bad_sum = SizeDistribution::Discrete {
            classes: vec![SizeClass {
                radius: 0.01,
                material: MaterialId(0),
                fraction: 0.9,
            }],
            by: FractionBasis::Mass,
        };
        let reason = |d: &SizeDistribution| d.validate(&materials).unwrap_err().to_string();
        assert!(reason(&bad_sum).contains("sum"));
        let reversed = SizeDistribution::Uniform {
            min: 0.02,
            max: 0.01,
            material: MaterialId(0),
        };
        assert!(reversed.validate(&materials).is_err());
        let far_window = SizeDistribution::Normal {
            mean: 0.01,
            std: 0.001,
            min: 0.02,
            max: 0.03,
            material: MaterialId(0),
        };
        assert!(reason(&far_window).contains("window"));
        let unknown = SizeDistribution::Uniform {
            min: 0.01,
            max: 0.02,
            material: MaterialId(3),
        };
        assert!(unknown.validate(&materials).is_err());
        assert!(cube(0.01)
            .validate(0.006)
            .unwrap_err()
            .to_string()
            .contains("does not fit"));
    }

    fn stream(face: InsertionFace, rate: StreamRate, distribution: SizeDistribution) -> Stream {
        let spec = StreamSpec {
            face,
            extrusion: 0.012,
            rate,
            velocity: Vector3::new(0.0, 0.0, -3.0),
            distribution,
            seed: 5,
            start: 0.0,
            end: 1.0,
            max_attempts_per_particle: 1000,
            batch_interval: None,
        };
        Stream::new(spec, &glass()).unwrap()
    }

    /// Runs a stream for 1.2 s with the inserted particles moving at their velocity.
    fn run(stream: &mut Stream, dt: f64) -> Vec<Template> {
        let mut all: Vec<Template> = Vec::new();
        for k in 1..=(1.2 / dt).round() as usize {
            for p in &mut all {
                p.position += p.velocity * dt;
            }
            let positions: Vec<_> = all.iter().map(|p| p.position).collect();
            let radii: Vec<_> = all.iter().map(|p| p.radius).collect();
            let report =
                stream.insert_step(k as f64 * dt, &positions, &radii, Boundaries::default());
            assert!(
                report.shortfall_reason.is_none(),
                "{:?}",
                report.shortfall_reason
            );
            all.extend(report.particles);
        }
        all
    }

    fn disk(radius: f64) -> InsertionFace {
        InsertionFace::Disk {
            center: Vector3::new(0.0, 0.0, 1.0),
            normal: Vector3::new(0.0, 0.0, -1.0),
            radius,
        }
    }

    #[test]
    fn stream_of_1000_per_second_delivers_1000_without_overlaps() {
        let mut s = stream(
            disk(0.05),
            StreamRate::ParticlesPerSecond(1000.0),
            one_size(0.002),
        );
        let all = run(&mut s, 1e-3);
        assert!(all.len().abs_diff(1000) <= 1, "{} inserted", all.len());
        assert_eq!((s.inserted_total(), s.backlog()), (all.len(), 0));
        assert!(all
            .iter()
            .all(|p| p.velocity == Vector3::new(0.0, 0.0, -3.0)));
        let spheres: Vec<_> = all.iter().map(|p| (p.position, p.radius)).collect();
        assert_no_overlaps(&spheres);
    }

    #[test]
    fn kilogram_stream_delivers_its_mass_rate() {
        let dist = SizeDistribution::Uniform {
            min: 0.002,
            max: 0.004,
            material: MaterialId(0),
        };
        let mut s = stream(disk(0.1), StreamRate::KilogramsPerSecond(0.5), dist);
        let all = run(&mut s, 1e-3);
        let materials = glass();
        let mass: f64 = all
            .iter()
            .map(|p| sphere_mass(p.radius, p.material, &materials))
            .sum();
        assert!((mass - 0.5).abs() < 0.02 * 0.5, "mass {mass}");
        assert!((s.inserted_mass() - mass).abs() < 1e-12);
    }

    /// `next_due_time` names the time at which `due` makes the next particle due, for a
    /// number and a mass rate, and infinity once the stream has ended: a run may step
    /// without looking until then.
    #[test]
    fn next_due_time_is_when_the_next_particle_becomes_due() {
        let dist = SizeDistribution::Uniform {
            min: 0.002,
            max: 0.004,
            material: MaterialId(0),
        };
        for rate in [
            StreamRate::ParticlesPerSecond(1000.0),
            StreamRate::KilogramsPerSecond(0.5),
        ] {
            let mut s = stream(disk(0.05), rate, dist.clone());
            let mut due = 0;
            while due < 200 {
                let t = s.next_due_time();
                assert!(t.is_finite() && t <= 1.0);
                assert_eq!(s.due(t * (1.0 - 1e-6)), 0, "before {t}");
                let now = s.due(t * (1.0 + 1e-6));
                assert!(now >= 1, "none due at {t}");
                due += now;
            }
            s.due(1.0);
            assert_eq!(s.next_due_time(), f64::INFINITY);
        }
    }

    #[test]
    fn triangle_face_places_points_inside_the_triangle() {
        let (a, b, c) = (
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.1, 0.0, 0.05),
            Vector3::new(0.02, 0.1, 0.0),
        );
        let face = InsertionFace::Triangle { a, b, c };
        let mut s = stream(face, StreamRate::ParticlesPerSecond(300.0), one_size(0.001));
        let report = s.insert_step(1.0, &[], &[], Boundaries::default());
        assert_eq!(report.inserted, 300);
        let n = face.unit_normal();
        for p in &report.particles {
            let depth = (p.position - a).dot(&n);
            assert!(depth >= p.radius - 1e-12 && depth <= 0.012 - p.radius + 1e-12);
            let q = p.position - n * depth;
            for (u, v) in [(a, b), (b, c), (c, a)] {
                // Distance of q from edge (u, v), positive inside.
                let dist = (v - u).cross(&(q - u)).dot(&n) / (v - u).norm();
                assert!(dist >= p.radius - 1e-12, "outside edge by {dist}");
            }
        }
    }
}
