//! The `plate:` section: the mesh, node sets, constraints, loads, probes and analysis of a
//! plate (physics.md §11).
use super::Builder;
use crate::error::SceneError;
use crate::plate::{Analysis, FixedSet, NamedProbe, PlateScene, DEFAULT_SAFETY};
use crate::scene::{find_key, find_line_key, find_token, line_column, OutputSchedule};
use crate::schema::{vec3, ElementDto, NonNegative, PlateDto, SceneDto, StepDto};
use std::time::Instant;
use tephra_fem::prelude::{
    add_nodal_force, box_mesh, damped_critical_time_step, read_msh_file, BoxFace, Constraints,
    ElasticMaterial, ElementKind, FemModel, RayleighDamping, TetMesh,
};

impl Builder<'_> {
    /// Position of the first `set: name` after the key `section` inside `plate:`.
    pub(super) fn set_reference(&self, section: &str, name: &str) -> Option<(usize, usize)> {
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
    pub(super) fn plate_token(&self, key: &str, token: &str) -> Option<(usize, usize)> {
        let plate = find_line_key(self.source, "plate")?;
        let at = find_key(self.source, plate, key, false)?;
        find_token(self.source, at, token).map(|k| line_column(self.source, k))
    }

    /// The node set `name` of `mesh`, or an error at its `set:` reference in `section`.
    pub(super) fn node_set<'m>(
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
        let coupled_only = [
            ("coupling", dto.coupling.is_some()),
            ("loaded", plate.loaded.is_some()),
            ("wall_material", plate.wall_material.is_some()),
            ("damping", plate.damping.is_some()),
        ];
        if let Some((key, _)) = coupled_only.iter().find(|(_, present)| *present) {
            return Err(self.error(
                if *key == "coupling" { key } else { "plate" },
                0,
                key,
                if *key == "coupling" { (*key).into() } else { format!("plate.{key}") },
                format!("`{key}` applies to a plate with particles; a plate alone takes its loads from `loads` and its damping from `analysis`"),
            ));
        }
        let Some(a) = &plate.analysis else {
            return Err(SceneError::at(
                self.file,
                self.plate_token("plate", "plate"),
                "plate.analysis",
                "missing: a plate alone needs `analysis: {static: {}}` (or newmark, explicit, modal)",
            ));
        };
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
        let (model, fixed, assembly_seconds) = self.plate_model(&plate)?;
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

        let probes = self.probes(&model, &plate)?;

        // Analysis.
        let damping = |alpha: Option<NonNegative>, beta: Option<NonNegative>| RayleighDamping {
            alpha: alpha.map_or(0.0, |a| a.0),
            beta: beta.map_or(0.0, |b| b.0),
        };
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
                let critical_step = damped_critical_time_step(&model, damping(e.alpha, e.beta));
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
                            "Δt = {step:.4e} s is above the critical step Δt_crit = {critical_step:.4e} s of central difference (lumped mass, Rayleigh damping included): use `step: auto` ({DEFAULT_SAFETY} Δt_crit) or a smaller step"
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
        if dto
            .output
            .as_ref()
            .is_some_and(|o| o.checkpoint_every.is_some())
        {
            return Err(self.error(
                "output",
                0,
                "checkpoint_every",
                "output.checkpoint_every".into(),
                "a plate on its own is not checkpointed: checkpoints are written for particle scenes, alone or coupled".into(),
            ));
        }
        let output = dto.output.as_ref().map_or(
            OutputSchedule {
                every: f64::INFINITY,
                vtk: true,
                checkpoint_every: None,
            },
            |o| OutputSchedule {
                every: o.every.0,
                vtk: o.vtk,
                checkpoint_every: None,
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

    /// The plate's model (mesh, extra node sets, constraints, assembled), its fixed sets and
    /// the assembly's wall-clock time \[s\].
    pub(crate) fn plate_model(
        &self,
        plate: &PlateDto,
    ) -> Result<(FemModel, Vec<FixedSet>, f64), SceneError> {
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
        Ok((model, fixed, assembly_seconds))
    }

    /// The plate's probes, located in `model`, in name order.
    pub(crate) fn probes(
        &self,
        model: &FemModel,
        plate: &PlateDto,
    ) -> Result<Vec<NamedProbe>, SceneError> {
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

        Ok(probes)
    }
}
