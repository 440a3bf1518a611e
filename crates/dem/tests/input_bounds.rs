//! The admissible ranges of material and pair input, at their boundaries (killing the
//! cargo-mutants survivors of `materials.rs`, `docs/mutants.md`):
//! - an isotropic elastic solid is stable only for Y > 0 and −1 < ν < 1/2 (positive shear
//!   modulus G = Y/(2(1 + ν)) and bulk modulus K = Y/(3(1 − 2ν)); at ν = 1/2 the solid is
//!   incompressible and K is infinite), and a density must be positive: the bounds themselves
//!   are rejected, values just inside accepted;
//! - a coefficient of restitution lies in (0, 1] (physics.md §2: β = ln e / √(ln² e + π²)
//!   needs e > 0, and e > 1 would create energy), friction, rolling friction and cohesion
//!   energy density are non-negative, and zero is admissible for each;
//! - a pair of materials that can meet must have its properties, and the error names it.
//!
//! The mixing rules of physics.md §1 for two different materials are checked against
//! numbers computed here by hand from the Chung & Ooi glass and steel (physics.md §7b).
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::materials::{effective_shear_modulus, effective_youngs_modulus};
use tephra_dem::prelude::*;

/// Glass of physics.md §7b: Y [Pa], ν, ρ [kg/m³].
const GLASS: (f64, f64, f64) = (48e9, 0.20, 2800.0);
/// Steel of physics.md §7b.
const STEEL: (f64, f64, f64) = (208e9, 0.30, 7850.0);

fn material(m: (f64, f64, f64)) -> Material {
    Material::new(m.0, m.1, m.2).unwrap()
}

#[test]
fn material_moduli_and_density_are_checked_at_their_bounds() {
    let ok = |y: f64, nu: f64, rho: f64| Material::new(y, nu, rho).is_ok();
    // Young's modulus: positive and finite
    assert!(ok(1e7, 0.3, 2500.0));
    assert!(ok(1e-300, 0.3, 2500.0));
    for y in [0.0, -1e7, f64::INFINITY, f64::NAN] {
        assert!(!ok(y, 0.3, 2500.0), "Y = {y} accepted");
    }
    // Poisson ratio: the open interval (−1, 1/2)
    for nu in [-0.999, -0.5, 0.0, 0.499] {
        assert!(ok(1e7, nu, 2500.0), "ν = {nu} rejected");
    }
    for nu in [-1.0, -1.5, 0.5, 0.6, f64::NAN] {
        assert!(!ok(1e7, nu, 2500.0), "ν = {nu} accepted");
    }
    // density: positive and finite
    assert!(ok(1e7, 0.3, 1e-3));
    for rho in [0.0, -2500.0, f64::INFINITY, f64::NAN] {
        assert!(!ok(1e7, 0.3, rho), "ρ = {rho} accepted");
    }
    let err = Material::new(1e7, 0.5, 2500.0).unwrap_err().to_string();
    assert!(err.contains("Poisson"), "{err}");
}

#[test]
fn a_table_with_an_invalid_material_is_rejected_when_the_simulation_is_built() {
    // a struct literal bypasses `Material::new`; the table's validation must still catch it
    let bad = Material {
        youngs_modulus: 1e7,
        poisson_ratio: 0.5,
        density: 2500.0,
    };
    let mut mat = MaterialTable::new(vec![bad]);
    mat.set_pair(MaterialId(0), MaterialId(0), PairProperties::new(0.5, 0.3))
        .unwrap();
    assert_eq!(mat.len(), 1);
    assert!(!mat.is_empty());
    assert!(MaterialTable::new(vec![]).is_empty());
    let (p, walls) = sphere_on_floor(&mat, 0.01, 0.0, 0.0, true);
    let err = Simulation::build(config(), ContactChoice::default(), mat, p, walls).unwrap_err();
    assert!(err.to_string().contains("Poisson"), "{err}");
}

fn config() -> SimulationConfig {
    SimulationConfig {
        time_step: 1e-6,
        gravity: Vector3::zeros(),
        skin: Some(1e-3),
        max_radius: None,
    }
}

#[test]
fn pair_properties_are_checked_at_their_bounds() {
    let mut mat = MaterialTable::new(vec![material(GLASS), material(STEEL)]);
    let (a, b) = (MaterialId(0), MaterialId(1));
    let props = |e: f64, mu: f64, mu_r: f64, k_c: f64| PairProperties {
        restitution: e,
        friction: mu,
        rolling_friction: mu_r,
        cohesion_energy_density: k_c,
    };
    let mut set = |p: PairProperties| mat.set_pair(a, b, p).is_ok();
    // zero friction, rolling friction and cohesion, and e = 1, are admissible
    assert!(set(props(1.0, 0.0, 0.0, 0.0)));
    assert!(set(props(1e-6, 0.5, 0.1, 1e5)));
    for e in [0.0, -0.5, 1.0 + 1e-12, 2.0, f64::NAN] {
        assert!(!set(props(e, 0.5, 0.0, 0.0)), "e = {e} accepted");
    }
    for bad in [-1e-12, f64::INFINITY, f64::NAN] {
        assert!(!set(props(0.5, bad, 0.0, 0.0)), "μ = {bad} accepted");
        assert!(!set(props(0.5, 0.5, bad, 0.0)), "μ_r = {bad} accepted");
        assert!(!set(props(0.5, 0.5, 0.0, bad)), "k_c = {bad} accepted");
    }
    // unknown materials on either side
    let p = props(0.5, 0.5, 0.0, 0.0);
    assert!(mat.set_pair(MaterialId(2), b, p).is_err());
    assert!(mat.set_pair(a, MaterialId(2), p).is_err());
    // the pair is stored for (a, b) and (b, a), and no other pair is set
    let q = props(0.7, 0.25, 0.0, 0.0);
    mat.set_pair(a, b, q).unwrap();
    assert_eq!(mat.pair(a, b), Some(q));
    assert_eq!(mat.pair(b, a), Some(q));
    assert_eq!(mat.pair(a, a), None);
    assert_eq!(mat.pair(b, b), None);
    let r = props(0.3, 0.1, 0.0, 0.0);
    mat.set_pair(b, b, r).unwrap();
    assert_eq!(mat.pair(b, b), Some(r));
    assert_eq!(mat.pair(a, b), Some(q));
}

#[test]
fn a_missing_pair_between_a_particle_and_a_wall_material_is_named() {
    // glass spheres (material 0) on a steel floor (material 1), glass–glass set, glass–steel not
    let mut mat = MaterialTable::new(vec![material(GLASS), material(STEEL)]);
    mat.set_pair(MaterialId(0), MaterialId(0), PairProperties::new(0.5, 0.3))
        .unwrap();
    let (p, _) = sphere_on_floor(&mat, 0.01, 0.0, 0.0, true);
    let mut walls = WallSet::default();
    walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 1, false));
    let err = Simulation::build(config(), ContactChoice::default(), mat, p, walls).unwrap_err();
    match err {
        DemError::InvalidPair { a, b, .. } => assert_eq!((a, b), (0, 1)),
        other => panic!("expected the glass–steel pair to be named, got {other}"),
    }
}

/// physics.md §1 for glass on steel, by hand: 1/Y* = 0.96/48e9 + 0.91/208e9 = 2.4375e-11 /Pa,
/// 1/G* = 2·1.8·1.2/48e9 + 2·1.7·1.3/208e9 = 1.1125e-10 /Pa; the shear modulus of glass
/// G = 48e9/2.4 = 20 GPa. Exact decimal arithmetic: tolerance 1e-14 (round-off).
#[test]
fn glass_on_steel_effective_moduli_by_hand() {
    let (g, s) = (material(GLASS), material(STEEL));
    let y = effective_youngs_modulus(g.normal_compliance(), s.normal_compliance());
    let sh = effective_shear_modulus(g.shear_compliance(), s.shear_compliance());
    assert!((y * 2.4375e-11 - 1.0).abs() < 1e-14, "Y* = {y}");
    assert!((sh * 1.1125e-10 - 1.0).abs() < 1e-14, "G* = {sh}");
    assert!((g.shear_modulus() / 20e9 - 1.0).abs() < 1e-14);
    assert!((s.shear_modulus() / 80e9 - 1.0).abs() < 1e-14);
}
