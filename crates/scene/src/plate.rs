//! A plate on its own (no particles): the `plate:` section converted into an assembled
//! [`FemModel`] with its constraints, loads, probes and analysis (physics.md §11).
use crate::error::SceneError;
use crate::scene::{find_key, find_line_key, find_token, line_column, Builder, OutputSchedule};
use crate::schema::{vec3, ElementDto, NonNegative, PlateDto, SceneDto, StepDto};
use std::path::PathBuf;
use std::time::Instant;
use tephra_fem::prelude::{
    add_nodal_force, box_mesh, critical_time_step, read_msh_file, BoxFace, Constraints,
    ElasticMaterial, ElementKind, FemModel, Probe, RayleighDamping, TetMesh,
};

/// Default fraction of the critical step for an explicit `step: auto`.
pub const DEFAULT_SAFETY: f64 = 0.9;

/// A fixed node set.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FixedSet {
    /// Node-set name.
    pub set: String,
    /// Fixed components `[x, y, z]`.
    pub components: [bool; 3],
}

/// A named probe point, located in the mesh.
#[derive(Debug, Clone)]
pub struct NamedProbe {
    /// Probe name.
    pub name: String,
    /// The point \[m\].
    pub point: [f64; 3],
    /// Its element and interpolation weights.
    pub probe: Probe,
}

/// The analysis of a plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Analysis {
    /// Linear static `K u = f`.
    Static,
    /// Implicit Newmark (average acceleration), load applied suddenly at t = 0.
    Newmark {
        /// Δt \[s\].
        step: f64,
        /// Simulated duration \[s\].
        duration: f64,
        /// Rayleigh damping.
        damping: RayleighDamping,
    },
    /// Explicit central difference with lumped mass, load applied suddenly at t = 0.
    Explicit {
        /// Δt \[s\].
        step: f64,
        /// Estimated critical step 2/ω_max \[s\].
        critical_step: f64,
        /// Whether Δt came from `step: auto`.
        auto: bool,
        /// Simulated duration \[s\].
        duration: f64,
        /// Rayleigh damping.
        damping: RayleighDamping,
    },
    /// The lowest natural modes.
    Modal {
        /// Number of modes.
        count: usize,
    },
}

impl Analysis {
    /// `static`, `newmark`, `explicit` or `modal`.
    pub fn name(&self) -> &'static str {
        match self {
            Analysis::Static => "static",
            Analysis::Newmark { .. } => "newmark",
            Analysis::Explicit { .. } => "explicit",
            Analysis::Modal { .. } => "modal",
        }
    }

    /// (Δt, duration) of a dynamic analysis.
    pub fn stepping(&self) -> Option<(f64, f64)> {
        match *self {
            Analysis::Newmark { step, duration, .. }
            | Analysis::Explicit { step, duration, .. } => Some((step, duration)),
            Analysis::Static | Analysis::Modal { .. } => None,
        }
    }
}

/// A validated plate scene: the assembled model, its load and the analysis to run.
#[derive(Debug)]
pub struct PlateScene {
    /// The scene file.
    pub file: PathBuf,
    /// The assembled model (its mesh holds every named node set).
    pub model: FemModel,
    /// The fixed sets, in file order.
    pub fixed: Vec<FixedSet>,
    /// The external load, a full DOF vector \[N\].
    pub load: Vec<f64>,
    /// The analysis.
    pub analysis: Analysis,
    /// Probe points, in name order.
    pub probes: Vec<NamedProbe>,
    /// Output schedule; without `output:` every = ∞ (frames at t = 0 and the end) and vtk on.
    pub output: OutputSchedule,
    /// Threads requested by the scene.
    pub threads: Option<usize>,
    /// Wall-clock time of the assembly \[s\].
    pub assembly_seconds: f64,
}

impl PlateScene {
    /// `tet4` or `tet10`.
    pub fn element(&self) -> &'static str {
        match self.model.mesh().kind() {
            ElementKind::Tet4 => "tet4",
            ElementKind::Tet10 => "tet10",
        }
    }

    /// Σ f of the applied load \[N\].
    pub fn applied_load(&self) -> [f64; 3] {
        node_sum(&self.load)
    }

    /// Number of steps of a dynamic analysis (0 otherwise).
    pub fn step_count(&self) -> u64 {
        self.analysis.stepping().map_or(0, |(step, duration)| {
            (duration / step - 1e-9).ceil().max(0.0) as u64
        })
    }

    /// The critical explicit step \[s\] (computed here unless the analysis is explicit).
    pub fn critical_step(&self) -> f64 {
        match self.analysis {
            Analysis::Explicit { critical_step, .. } => critical_step,
            _ => critical_time_step(&self.model),
        }
    }
}

impl Builder<'_> {
    /// Position of the first `set: name` after the key `section` inside `plate:`.
    fn set_reference(&self, section: &str, name: &str) -> Option<(usize, usize)> {
        let plate = find_line_key(self.source, "plate")?;
        let mut at = find_key(self.source, plate, section, false)?;
        while let Some(v) = find_key(self.source, at, "set", true) {
            let value = self.source[v..].trim_start_matches(['"', '\'']);
            let starts = value.starts_with(name)
                && !value[name.len()..].starts_with(|c: char| c.is_alphanumeric() || c == '_');
            if starts {
                return Some(line_column(self.source, v));
            }
            at = v;
        }
        None
    }

    /// Position of whole-word `token` after the key `key` inside `plate:`.
    fn plate_token(&self, key: &str, token: &str) -> Option<(usize, usize)> {
        let plate = find_line_key(self.source, "plate")?;
        let at = find_key(self.source, plate, key, false)?;
        find_token(self.source, at, token).map(|k| line_column(self.source, k))
    }

    /// The node set `name` of `mesh`, or an error at its `set:` reference in `section`.
    fn node_set<'m>(
        &self,
        mesh: &'m TetMesh,
        section: &str,
        name: &str,
        field: String,
    ) -> Result<&'m [usize], SceneError> {
        mesh.node_set(name).map_err(|_| {
            let known: Vec<&str> = mesh.node_sets().keys().map(String::as_str).collect();
            SceneError::at(
                self.file,
                self.set_reference(section, name),
                field,
                format!("unknown node set `{name}` (defined: {})", known.join(", ")),
            )
        })
    }

    /// Builds the plate scene of a scene without particles.
    pub(crate) fn plate(&self, dto: &SceneDto, plate: PlateDto) -> Result<PlateScene, SceneError> {
        let particle_only = [
            ("time", dto.time.is_some()),
            ("gravity", dto.gravity.is_some()),
            ("materials", !dto.materials.is_empty()),
            ("pairs", !dto.pairs.is_empty()),
            ("walls", !dto.walls.is_empty()),
        ];
        if let Some((key, _)) = particle_only.iter().find(|(_, present)| *present) {
            return Err(self.error(
                key,
                0,
                key,
                (*key).into(),
                format!("`{key}` applies to particle scenes; a plate alone takes its material and time from `plate`"),
            ));
        }
        let threads = self.threads(dto.threads)?;
        let m = &plate.material;
        let material = ElasticMaterial::try_new(m.youngs_modulus.0, m.poisson_ratio.0, m.density.0)
            .map_err(|e| {
                self.error(
                    "plate",
                    0,
                    "material",
                    "plate.material".into(),
                    e.to_string(),
                )
            })?;

        // Mesh.
        let mut mesh = match (&plate.mesh.box_mesh, &plate.mesh.file) {
            (Some(b), None) => {
                let kind = match b.element {
                    ElementDto::Tet4 => ElementKind::Tet4,
                    ElementDto::Tet10 => ElementKind::Tet10,
                };
                let size = [b.size[0].0, b.size[1].0, b.size[2].0];
                let divisions = [b.divisions[0].0, b.divisions[1].0, b.divisions[2].0];
                box_mesh(kind, size, divisions).map_err(|e| {
                    self.error("plate", 0, "box", "plate.mesh.box".into(), e.to_string())
                })?
            }
            (None, Some(file)) => {
                let path = crate::paths::resolve(self.file, file).map_err(|reason| {
                    SceneError::at(
                        self.file,
                        self.plate_token("mesh", file),
                        "plate.mesh.file",
                        reason,
                    )
                })?;
                let mut mesh = read_msh_file(&path).map_err(|e| {
                    SceneError::at(
                        self.file,
                        self.plate_token("mesh", file),
                        "plate.mesh.file",
                        format!("{}: {e}", path.display()),
                    )
                })?;
                let (lo, hi) = mesh.bounding_box();
                let diagonal = (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
                for face in BoxFace::ALL {
                    if !mesh.node_sets().contains_key(face.name()) {
                        let nodes = mesh.nodes_on_box_face(face, 1e-6 * diagonal);
                        mesh.insert_node_set(face.name(), nodes)
                            .expect("face nodes are mesh nodes");
                    }
                }
                mesh
            }
            _ => {
                return Err(self.error(
                    "plate",
                    0,
                    "mesh",
                    "plate.mesh".into(),
                    "give exactly one of `box` and `file`".into(),
                ))
            }
        };

        // Extra node sets.
        for (name, set) in &plate.sets {
            let field = format!("plate.sets.{name}");
            let at = self.plate_token("sets", name);
            if mesh.node_sets().contains_key(name) {
                return Err(SceneError::at(
                    self.file,
                    at,
                    field,
                    format!("node set `{name}` already exists (from the mesh)"),
                ));
            }
            let nodes = mesh.nodes_in_box(vec3(&set.region.min), vec3(&set.region.max));
            if nodes.is_empty() {
                return Err(SceneError::at(
                    self.file,
                    at,
                    field,
                    "the box contains no mesh node",
                ));
            }
            mesh.insert_node_set(name.clone(), nodes)
                .expect("box nodes are mesh nodes");
        }

        // Constraints.
        let mut constraints = Constraints::new();
        let mut fixed = Vec::new();
        for (k, f) in plate.fixed.iter().enumerate() {
            let nodes = self.node_set(&mesh, "fixed", &f.set, format!("plate.fixed[{k}].set"))?;
            let components = match &f.components {
                None => [true; 3],
                Some(list) => {
                    let mut c = [false; 3];
                    for component in list {
                        c[*component as usize] = true;
                    }
                    c
                }
            };
            constraints.fix(nodes, components);
            fixed.push(FixedSet {
                set: f.set.clone(),
                components,
            });
        }
        let start = Instant::now();
        let model = FemModel::try_new(mesh, material, &constraints)
            .map_err(|e| self.error("plate", 0, "fixed", "plate.fixed".into(), e.to_string()))?;
        let assembly_seconds = start.elapsed().as_secs_f64();
        let mesh = model.mesh();

        // Loads.
        let mut load = vec![0.0; model.dofs().n_dofs()];
        for (k, l) in plate.loads.iter().enumerate() {
            match (&l.pressure, &l.nodal) {
                (Some(p), None) => {
                    let field = format!("plate.loads[{k}].pressure.set");
                    let nodes = self.node_set(mesh, "loads", &p.set, field.clone())?;
                    if model.surface().triangles_in_set(nodes).is_empty() {
                        return Err(SceneError::at(
                            self.file,
                            self.set_reference("loads", &p.set),
                            field,
                            format!("node set `{}` covers no boundary face", p.set),
                        ));
                    }
                    let f = model.pressure_load(nodes, p.value.0);
                    load.iter_mut().zip(f).for_each(|(a, b)| *a += b);
                }
                (None, Some(n)) => {
                    let field = format!("plate.loads[{k}].nodal.set");
                    let nodes = self.node_set(mesh, "loads", &n.set, field)?;
                    add_nodal_force(&mut load, nodes, vec3(&n.force));
                }
                _ => {
                    return Err(SceneError::at(
                        self.file,
                        self.plate_token("plate", "loads"),
                        format!("plate.loads[{k}]"),
                        "give exactly one of `pressure` and `nodal`",
                    ))
                }
            }
        }

        // Probes.
        let mut probes = Vec::new();
        for (name, point) in &plate.probes {
            let point = vec3(point);
            let probe = model.locate(point).ok_or_else(|| {
                SceneError::at(
                    self.file,
                    self.plate_token("probes", name),
                    format!("plate.probes.{name}"),
                    format!("the point {point:?} lies outside the mesh"),
                )
            })?;
            probes.push(NamedProbe {
                name: name.clone(),
                point,
                probe,
            });
        }

        // Analysis.
        let damping = |alpha: Option<NonNegative>, beta: Option<NonNegative>| RayleighDamping {
            alpha: alpha.map_or(0.0, |a| a.0),
            beta: beta.map_or(0.0, |b| b.0),
        };
        let a = &plate.analysis;
        let analysis = match (&a.static_analysis, &a.newmark, &a.explicit, &a.modal) {
            (Some(_), None, None, None) if fixed.is_empty() => {
                return Err(SceneError::at(
                    self.file,
                    self.plate_token("analysis", "static"),
                    "plate.analysis.static",
                    "the plate has no `fixed` node set: its stiffness is singular (free \
                     rigid-body motion) and a static solve has no solution; fix a set",
                ))
            }
            (Some(_), None, None, None) => Analysis::Static,
            (None, Some(n), None, None) => Analysis::Newmark {
                step: n.step.0,
                duration: n.duration.0,
                damping: damping(n.alpha, n.beta),
            },
            (None, None, Some(e), None) => {
                let critical_step = critical_time_step(&model);
                let (step, auto) = match (e.step, e.safety) {
                    (StepDto::Auto, s) => (s.map_or(DEFAULT_SAFETY, |s| s.0) * critical_step, true),
                    (StepDto::Given(dt), None) => (dt.0, false),
                    (StepDto::Given(_), Some(_)) => {
                        return Err(SceneError::at(
                            self.file,
                            self.plate_token("analysis", "safety"),
                            "plate.analysis.explicit.safety",
                            "applies to `step: auto` only",
                        ))
                    }
                };
                if step > critical_step {
                    return Err(SceneError::at(
self.file,
                        self.plate_token("analysis", "step"),
                        "plate.analysis.explicit.step",
                        format!(
                            "Δt = {step:.4e} s is above the critical step Δt_crit = {critical_step:.4e} s of central difference (lumped mass): use `step: auto` ({DEFAULT_SAFETY} Δt_crit) or a smaller step"
                        ),
                    ));
                }
                Analysis::Explicit {
                    step,
                    critical_step,
                    auto,
                    duration: e.duration.0,
                    damping: damping(e.alpha, e.beta),
                }
            }
            (None, None, None, Some(m)) => {
                let free = model.dofs().n_free();
                if m.count.0 > free {
                    return Err(SceneError::at(
                        self.file,
                        self.plate_token("analysis", "count"),
                        "plate.analysis.modal.count",
                        format!("cannot compute {} modes of {free} free DOFs", m.count.0),
                    ));
                }
                Analysis::Modal { count: m.count.0 }
            }
            _ => {
                return Err(SceneError::at(
                    self.file,
                    self.plate_token("plate", "analysis"),
                    "plate.analysis",
                    "give exactly one of `static`, `newmark`, `explicit` and `modal`",
                ))
            }
        };
        let output = dto.output.as_ref().map_or(
            OutputSchedule {
                every: f64::INFINITY,
                vtk: true,
            },
            |o| OutputSchedule {
                every: o.every.0,
                vtk: o.vtk,
            },
        );
        Ok(PlateScene {
            file: self.file.to_path_buf(),
            model,
            fixed,
            load,
            analysis,
            probes,
            output,
            threads,
            assembly_seconds,
        })
    }
}

/// Σ over the nodes of a full DOF vector (3 components per node).
pub(crate) fn node_sum(v: &[f64]) -> [f64; 3] {
    v.chunks_exact(3)
        .fold([0.0; 3], |a, f| [a[0] + f[0], a[1] + f[1], a[2] + f[2]])
}
