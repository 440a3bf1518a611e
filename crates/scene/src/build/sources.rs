//! Particle sources: lattice, list, CSV, pack and stream, their size distributions and
//! insertion faces, and the check of placed particles against the walls.
use super::{v3, Builder, MaterialNames};
use crate::error::SceneError;
use crate::overlap::deep_overlap;
use crate::scene::{PackResult, SceneStream};
use crate::schema::{self, DistributionDto, FractionBasisDto};
use rand::{Rng, SeedableRng};
use tephra_dem::insertion::{
    Boundaries, FractionBasis, InsertionFace, InsertionRegion, Pack, PackTarget, SizeClass,
    SizeDistribution, StreamRate, StreamSpec,
};
use tephra_dem::mesh::closest_point_on_triangle;
use tephra_dem::prelude::*;
use tephra_dem::simulation::OVERLAP_LIMIT;
use tephra_dem::walls::WallShape;

/// Default position trials per particle of a pack.
pub const DEFAULT_PACK_ATTEMPTS: u64 = 1000;

/// Default position trials per particle and step of a stream.
pub const DEFAULT_STREAM_ATTEMPTS: u64 = 100;

/// What the particle sources give at load time.
pub(super) struct Placed {
    /// The initial particles (lattice, list, CSV and pack sources).
    pub(super) particles: Particles,
    /// The pack sources' counts.
    pub(super) packs: Vec<PackResult>,
    /// The stream sources.
    pub(super) streams: Vec<SceneStream>,
    /// The materials the streams can insert.
    pub(super) stream_materials: Vec<MaterialId>,
    /// The largest radius any source can give \[m\].
    pub(super) max_radius: f64,
    /// Non-fatal findings (shortfalls, initial overlaps).
    pub(super) warnings: Vec<String>,
}

impl Builder<'_> {
    /// The `particles:` sources, placed clear of `walls`; streams end at most at `duration`
    /// \[s\].
    pub(super) fn sources(
        &self,
        sources: &[schema::SourceDto],
        walls: &WallSet,
        names: &mut MaterialNames,
        table: &MaterialTable,
        duration: f64,
    ) -> Result<Placed, SceneError> {
        let shapes: Vec<WallShape> = walls.walls.iter().map(|w| w.shape).collect();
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
                    let distribution = self.distribution(&pk.distribution, &label, names)?;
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
                        .generate(&particles.position, &particles.radius, boundaries, table)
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
                        particles.push(t.position, t.velocity, t.radius, t.material, table);
                    }
                    packs.push(PackResult {
                        label,
                        requested: report.requested,
                        inserted: report.particles.len(),
                        region,
                    });
                }
                (None, None, None, None, Some(st)) => {
                    let label = format!("{field}.stream");
                    let n = streams.len();
                    let distribution = self.distribution(&st.distribution, &label, names)?;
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
                    let end = st.end.map_or(duration, |e| e.0.min(duration));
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
                        batch_interval: st.every.map(|e| e.0),
                    };
                    // The stream checks its own input (fractions, room in the extrusion, …).
                    tephra_dem::insertion::Stream::new(spec.clone(), table).map_err(|e| {
                        self.error("particles", n, "stream", label.clone(), e.to_string())
                    })?;
                    streams.push(SceneStream { label, spec });
                }
                (Some(l), None, None, None, None) => {
                    let m = names.id(
                        self,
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
                                particles.push(p, v, l.radius.0, m, table);
                            }
                        }
                    }
                    let at = |_| (format!("{field}.lattice"), "lattice", lattices);
                    self.clear_of_walls(&particles, first, walls, at, &mut warnings)?;
                    lattices += 1;
                }
                (None, Some(list), None, None, None) => {
                    for (i, p) in list.iter().enumerate() {
                        let m = names.id(
                            self,
                            "particles",
                            &p.material,
                            format!("{field}.list[{i}].material"),
                        )?;
                        let v = p.velocity.as_ref().map_or(Vector3::zeros(), v3);
                        particles.push(v3(&p.position), v, p.radius.0, m, table);
                    }
                    let at = |i| (format!("{field}.list[{i}]"), "position", list_entries + i);
                    self.clear_of_walls(&particles, first, walls, at, &mut warnings)?;
                    let centres: Vec<[f64; 3]> =
                        list.iter().map(|p| schema::vec3(&p.position)).collect();
                    let radii: Vec<f64> = list.iter().map(|p| p.radius.0).collect();
                    if let Some((i, j, overlap)) = deep_overlap(&centres, &radii, OVERLAP_LIMIT) {
                        return Err(self.error(
                            "particles",
                            list_entries + j,
                            "position",
                            format!("{field}.list[{j}]"),
                            format!("overlaps list[{i}] by {overlap:.4e} m, more than {OVERLAP_LIMIT} of the smaller radius (the run would stop at its first step)"),
                        ));
                    }
                    list_entries += list.len();
                }
                (None, None, Some(c), None, None) => {
                    let m = names.id(
                        self,
                        "particles",
                        &c.material,
                        format!("{field}.csv.material"),
                    )?;
                    let path = crate::paths::resolve(self.file, &c.file).map_err(|reason| {
                        self.error("particles", 0, &c.file, format!("{field}.csv.file"), reason)
                    })?;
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
                        particles.push(bed.position[i].into(), v.into(), bed.radius[i], m, table);
                    }
                    let at = |i| (format!("{field}.csv[{i}]"), "csv", csvs);
                    self.clear_of_walls(&particles, first, walls, at, &mut warnings)?;
                    if let Some((i, j, overlap)) =
                        deep_overlap(&bed.position, &bed.radius, OVERLAP_LIMIT)
                    {
                        return Err(self.error(
                            "particles",
                            csvs,
                            "csv",
                            format!("{field}.csv.file"),
                            format!("{}: the spheres of data rows {} and {} overlap by {overlap:.4e} m, more than {OVERLAP_LIMIT} of the smaller radius (the run would stop at its first step)", path.display(), i + 1, j + 1),
                        ));
                    }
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
        Ok(Placed {
            particles,
            packs,
            streams,
            stream_materials,
            max_radius,
            warnings,
        })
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

    /// The size distribution of source `label`, materials resolved through `names`.
    fn distribution(
        &self,
        d: &DistributionDto,
        label: &str,
        names: &mut MaterialNames,
    ) -> Result<SizeDistribution, SceneError> {
        let field = format!("{label}.distribution");
        let mut material =
            |name: &str, f: &str| names.id(self, "particles", name, format!("{field}.{f}"));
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
}
