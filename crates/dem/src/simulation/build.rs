//! Building the engine: the dispatch of the sub-model choice to types, and the checks and
//! tables of [`Simulation::build`].
use super::wall_contacts::MeshCandidates;
use super::{
    uniform_material, within_particle_limit, Engine, EngineImpl, Limits, SimulationConfig, V3,
};
use crate::contact::{
    CohesionChoice, CohesionModel, ContactChoice, ContactLaw, ContactVelocity, Frictionless,
    Ledger, MindlinHistory, NoCohesion, NoLedger, NoRolling, NormalModel, PairCoefficients,
    PairTable, Rolling, RollingChoice, RollingModel, Sjkr, TangentialChoice, TangentialModel,
};
use crate::diagnostics::rayleigh_time;
use crate::error::DemError;
use crate::materials::{MaterialId, MaterialTable};
use crate::neighbor::{NeighborList, WallCandidates};
use crate::particles::Particles;
use crate::walls::{Wall, WallMaterial, WallSet, WallShape};

/// The inputs of [`Simulation::build`], carried through the sub-model dispatch.
pub(super) struct Parts {
    pub(super) config: SimulationConfig,
    pub(super) choice: ContactChoice,
    pub(super) materials: MaterialTable,
    pub(super) particles: Particles,
    pub(super) walls: WallSet,
}

// The one place where the scene's sub-model choice becomes types: each function matches one
// family and hands a concrete type to the next, so the inner loop is monomorphised.
pub(super) fn with_tangential<N: NormalModel>(
    n: N,
    parts: Parts,
) -> Result<Box<dyn Engine>, DemError> {
    let ledger = !parts.choice.no_energy_ledger;
    let velocity = parts.choice.velocity;
    match (parts.choice.tangential, ledger) {
        (TangentialChoice::None, true) => {
            with_cohesion(n, Frictionless::<Ledger>::default(), parts)
        }
        (TangentialChoice::None, false) => {
            with_cohesion(n, Frictionless::<NoLedger>::default(), parts)
        }
        (TangentialChoice::History, true) => {
            with_cohesion(n, MindlinHistory::<Ledger>::new(velocity), parts)
        }
        (TangentialChoice::History, false) => {
            with_cohesion(n, MindlinHistory::<NoLedger>::new(velocity), parts)
        }
    }
}

fn with_cohesion<N: NormalModel, T: TangentialModel>(
    n: N,
    t: T,
    parts: Parts,
) -> Result<Box<dyn Engine>, DemError> {
    match parts.choice.cohesion {
        CohesionChoice::None => with_rolling(n, t, NoCohesion, parts),
        CohesionChoice::Sjkr => with_rolling(n, t, Sjkr, parts),
    }
}

fn with_rolling<N: NormalModel, T: TangentialModel, C: CohesionModel>(
    normal: N,
    tangential: T,
    cohesion: C,
    parts: Parts,
) -> Result<Box<dyn Engine>, DemError> {
    Ok(match parts.choice.rolling {
        RollingChoice::None => Box::new(EngineImpl::new(
            ContactLaw {
                normal,
                tangential,
                cohesion,
                rolling: NoRolling,
            },
            parts,
        )?),
        RollingChoice::ConstantTorque => Box::new(EngineImpl::new(
            ContactLaw {
                normal,
                tangential,
                cohesion,
                rolling: Rolling::ConstantTorque,
            },
            parts,
        )?),
        RollingChoice::ElasticPlastic { .. } => Box::new(EngineImpl::new(
            ContactLaw {
                normal,
                tangential,
                cohesion,
                rolling: Rolling::ElasticPlastic,
            },
            parts,
        )?),
    })
}

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> EngineImpl<N, T, C, R> {
    pub(super) fn new(law: ContactLaw<N, T, C, R>, parts: Parts) -> Result<Self, DemError> {
        let Parts {
            config,
            choice,
            materials,
            mut particles,
            mut walls,
        } = parts;
        let choice = &choice;
        particles.shrink_to_fit();
        within_particle_limit(particles.len())?;
        let dt = config.time_step;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DemError::InvalidParameter(format!(
                "time step must be positive, got {dt}"
            )));
        }
        if !config.gravity.iter().all(|g| g.is_finite()) {
            return Err(DemError::InvalidParameter("gravity must be finite".into()));
        }
        for (i, &r) in particles.radius.iter().enumerate() {
            if !(r.is_finite() && r > 0.0) {
                return Err(DemError::InvalidParameter(format!(
                    "particle {i}: radius must be positive, got {r}"
                )));
            }
            if !particles.position[i]
                .iter()
                .chain(particles.velocity[i].iter())
                .all(|v| v.is_finite())
            {
                return Err(DemError::InvalidParameter(format!(
                    "particle {i}: position and velocity must be finite"
                )));
            }
        }
        walls.walls.iter().try_for_each(Wall::check)?;
        let mut particle_materials: Vec<MaterialId> = particles.material.clone();
        particle_materials.sort();
        particle_materials.dedup();
        let mut wall_materials: Vec<MaterialId> = walls
            .walls
            .iter()
            .map(|w| w.material.material)
            .chain(walls.meshes.iter().map(|m| m.material.material))
            .collect();
        wall_materials.sort();
        wall_materials.dedup();
        for &m in particle_materials.iter().chain(&wall_materials) {
            if m.0 as usize >= materials.len() {
                return Err(DemError::InvalidParameter(format!(
                    "material index {} is not defined",
                    m.0
                )));
            }
        }
        materials.validate(&particle_materials, &wall_materials)?;
        let pairs = PairTable::build(&materials, choice)?;
        // coefficients of every particle material against one wall material
        let against = |w: &WallMaterial| -> Vec<PairCoefficients> {
            let wm = materials.material(w.material);
            let (cn, cs) = if w.rigid {
                (0.0, 0.0)
            } else {
                (wm.normal_compliance(), wm.shear_compliance())
            };
            (0..materials.len())
                .map(|pm| {
                    let p = materials.material(MaterialId(pm as u16));
                    match materials.pair(MaterialId(pm as u16), w.material) {
                        Some(pp) => PairCoefficients::new(
                            p.normal_compliance() + cn,
                            p.shear_compliance() + cs,
                            &pp,
                            choice,
                        ),
                        None => PairCoefficients::default(),
                    }
                })
                .collect()
        };
        let wall_coeffs: Vec<_> = walls.walls.iter().map(|w| against(&w.material)).collect();
        let mesh_coeffs: Vec<_> = walls.meshes.iter().map(|m| against(&m.material)).collect();
        let r_max = particles
            .radius
            .iter()
            .cloned()
            .fold(config.max_radius.unwrap_or(0.0), f64::max);
        if !(r_max.is_finite() && r_max > 0.0) {
            return Err(DemError::InvalidParameter(
                "no particles and no max_radius: the neighbour grid needs a particle size".into(),
            ));
        }
        let skin = config.skin.unwrap_or(0.4 * r_max);
        if !(skin.is_finite() && skin > 0.0) {
            return Err(DemError::InvalidParameter(format!(
                "skin must be positive, got {skin}"
            )));
        }
        let critical_dt = particles
            .radius
            .iter()
            .zip(&particles.material)
            .map(|(&r, &m)| rayleigh_time(r, materials.material(m)))
            .fold(f64::INFINITY, f64::min);
        for m in &mut walls.meshes {
            m.mesh.build_index(r_max + skin);
        }
        let shapes: Vec<WallShape> = walls.walls.iter().map(|w| w.shape).collect();
        let wall_speed = walls
            .walls
            .iter()
            .map(|w| match w.shape {
                WallShape::Plane(p) => p.velocity.norm(),
                WallShape::Cylinder(c) => c.angular_velocity.abs() * c.radius,
            })
            .fold(0.0, f64::max)
            .max(
                walls
                    .meshes
                    .iter()
                    .map(|m| m.max_surface_speed())
                    .fold(0.0, f64::max),
            );
        let n = particles.len();
        let nw = walls.walls.len();
        let nm = walls.meshes.len();
        let mesh_triangle_forces = walls
            .meshes
            .iter()
            .map(|m| {
                (
                    vec![V3::zeros(); m.mesh.triangle_count()],
                    vec![0.0; m.mesh.triangle_count()],
                )
            })
            .collect();
        let mut engine = EngineImpl {
            law,
            pairs,
            materials,
            max_radius: r_max,
            wall_coeffs,
            uniform_material: uniform_material(&particles),
            particles,
            walls,
            shapes,
            list: NeighborList::new(skin),
            wall_candidates: vec![WallCandidates::default(); nw],
            colour_cost: Default::default(),
            ledger_forces: Vec::new(),
            mesh_coeffs,
            mesh_candidates: vec![MeshCandidates::default(); nm],
            mesh_scratch: vec![Vec::new(); nm],
            mesh_triangle_forces,
            wall_travel: 0.0,
            dt,
            gravity: config.gravity,
            time: 0.0,
            step: 0,
            elastic: 0.0,
            dissipated_damping: 0.0,
            dissipated_friction: 0.0,
            cohesion_potential: 0.0,
            wall_work: 0.0,
            wall_power: 0.0,
            mesh_power: 0.0,
            dashpot_power: 0.0,
            mesh_dashpot_power: 0.0,
            reach: 0.0,
            wall_speed,
            critical_dt,
            predict: choice.velocity == ContactVelocity::Predicted,
            limits: Limits::default(),
            deepest_fraction: 0.0,
            last_deepest: None,
            left: Vec::new(),
            #[cfg(test)]
            injected_panic: None,
        };
        engine.reach = engine.max_speed() * dt + engine.wall_speed * dt;
        // the rebuild splits the rows into near tiers if they would last at this reach
        engine.rebuild();
        engine.contacts(0.0, None)?;
        for k in 0..n {
            let weight = engine.gravity * engine.particles.mass(k);
            engine.particles.force[k] += weight;
        }
        engine.book_first_half_kick();
        Ok(engine)
    }
}
