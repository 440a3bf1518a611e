//! Shared set-ups of the coupling tests: a glass sphere on a small clamped aluminium plate.
#![allow(dead_code)]
use tephra_couple::prelude::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;
use tephra_fem::prelude::*;

/// Sphere radius R [m].
pub const RADIUS: f64 = 0.005;
/// Plate side a [m] and thickness h [m] (h/a = 0.05).
pub const SIDE: f64 = 0.1;
/// Plate thickness h [m].
pub const THICKNESS: f64 = 0.005;
/// Aluminium of physics.md §11: Young's modulus [Pa], Poisson ratio, density [kg/m³].
pub const ALUMINIUM: (f64, f64, f64) = (69e9, 0.334, 2700.0);
/// Glass of physics.md §7b.
pub const GLASS: (f64, f64, f64) = (48e9, 0.2, 2800.0);

/// Glass (material 0) and aluminium (material 1); glass–glass and glass–aluminium pairs with
/// restitution `restitution` and friction `friction`.
pub fn materials(restitution: f64, friction: f64) -> MaterialTable {
    let m = |(e, nu, rho): (f64, f64, f64)| Material::new(e, nu, rho).unwrap();
    let mut t = MaterialTable::new(vec![m(GLASS), m(ALUMINIUM)]);
    for other in [0, 1] {
        let pair = PairProperties::new(restitution, friction);
        t.set_pair(MaterialId(0), MaterialId(other), pair).unwrap();
    }
    t
}

/// Effective modulus Y* [Pa] of glass on aluminium (physics.md §1).
pub fn youngs_eff() -> f64 {
    let c = |(e, nu, _): (f64, f64, f64)| (1.0 - nu * nu) / e;
    1.0 / (c(GLASS) + c(ALUMINIUM))
}

/// Sphere mass [kg].
pub fn sphere_mass() -> f64 {
    GLASS.2 * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3)
}

/// The a × a × h plate with `divisions` cells per side (one through the thickness), of
/// aluminium with Young's modulus `youngs` [Pa], clamped on its four side faces, loaded on
/// `z_max`; its contact material is aluminium (material 1, not rigid).
pub fn plate(kind: ElementKind, youngs: f64, divisions: usize) -> Plate {
    let mesh = box_mesh(kind, [SIDE, SIDE, THICKNESS], [divisions, divisions, 1]).unwrap();
    let mut bc = Constraints::new();
    for side in ["x_min", "x_max", "y_min", "y_max"] {
        bc.fix(mesh.node_set(side).unwrap(), [true; 3]);
    }
    let loaded_nodes = mesh.node_set("z_max").unwrap().to_vec();
    let (_, nu, rho) = ALUMINIUM;
    let material = ElasticMaterial::try_new(youngs, nu, rho).unwrap();
    Plate {
        model: FemModel::try_new(mesh, material, &bc).unwrap(),
        loaded_nodes,
        material: WallMaterial {
            material: MaterialId(1),
            rigid: false,
        },
        damping: RayleighDamping::default(),
    }
}

/// One glass sphere at `position` [m] with `velocity` [m/s] over `plate`, no gravity, step
/// `dt` [s], Hertz–Mindlin contacts (with history) of `restitution` and `friction`.
pub fn sphere_over_plate(
    plate: Plate,
    schedule: Schedule,
    position: [f64; 3],
    velocity: [f64; 3],
    dt: f64,
    (restitution, friction): (f64, f64),
) -> Coupling {
    let mats = materials(restitution, friction);
    let mut p = Particles::default();
    p.push(
        Vector3::from(position),
        Vector3::from(velocity),
        RADIUS,
        MaterialId(0),
        &mats,
    );
    let config = SimulationConfig {
        time_step: dt,
        gravity: Vector3::zeros(),
        ..Default::default()
    };
    Coupling::build(
        config,
        ContactChoice::default(),
        mats,
        p,
        WallSet::default(),
        plate,
        schedule,
    )
    .unwrap()
}

/// Rigid-flat Hertz contact time t_c = 2.87 (m*² / (R* Y*² v₀))^{1/5} [s] of the sphere at
/// `v0` [m/s] (physics.md §7).
pub fn hertz_contact_time(v0: f64) -> f64 {
    let (m, y) = (sphere_mass(), youngs_eff());
    2.87 * (m * m / (RADIUS * y * y * v0)).powf(0.2)
}

/// What a normal impact on the plate's centre gave.
#[derive(Debug, Clone, Copy)]
pub struct Impact {
    /// Rebound speed over impact speed [-].
    pub rebound: f64,
    /// Duration of the first contact [s] (steps with a positive normal force × Δt).
    pub contact_time: f64,
    /// Largest |E − E₀| / E₀ of the coupled energy (DEM ledger plus plate) over the run [-].
    pub energy_error: f64,
    /// DEM steps taken.
    pub steps: u64,
    /// Energy the plate's damping dissipated [J].
    pub damping_dissipated: f64,
}

/// Drops the sphere at `v0` [m/s] onto the centre of `plate` (no damping, no friction),
/// starting 2 v₀Δt above it, and runs until the first contact has ended.
pub fn drop_on_centre(plate: Plate, schedule: Schedule, v0: f64, dt: f64) -> Impact {
    let z = THICKNESS + RADIUS + 2.0 * v0 * dt;
    let mut c = sphere_over_plate(
        plate,
        schedule,
        [0.5 * SIDE, 0.5 * SIDE, z],
        [0.0, 0.0, -v0],
        dt,
        (1.0, 0.0),
    );
    let total = |c: &Coupling| c.energy().total();
    let e0 = total(&c);
    let (mut touched, mut contact_steps, mut energy_error) = (false, 0u64, 0.0f64);
    let limit = (20.0 * hertz_contact_time(v0) / dt) as u64;
    while c.simulation().steps() < limit {
        c.step().unwrap();
        energy_error = energy_error.max((total(&c) - e0).abs() / e0);
        let wall = &c.simulation().walls().meshes[c.plate_wall()];
        if wall.normal_force() > 0.0 {
            touched = true;
            contact_steps += 1;
        } else if touched {
            break;
        }
    }
    assert!(touched, "the sphere never reached the plate");
    Impact {
        rebound: c.simulation().particles().velocity[0].z / v0,
        contact_time: contact_steps as f64 * dt,
        energy_error,
        steps: c.simulation().steps(),
        damping_dissipated: c.energy().plate.damping,
    }
}
