//! Chung & Ooi (2011) tests 1 and 2 against the elastic Hertz solution (physics.md §7, §7b):
//! peak force, maximum overlap and contact duration
//! - against the exact Hertz values computed from E, ν, ρ, R and v_0 (t_c = 2.943275 δ_max/v_0)
//!   within 1e-6: at Δt = t_c/2000 tephra agrees to 2.0e-7 (δ_max, F_max) and 6.4e-8 (t_c),
//!   measured with `-- --nocapture` (was 1 % against the published values);
//! - against the published values within half a unit of their last printed digit, plus the
//!   1e-6 of the integration;
//! - the elastic rebound speed equals the impact speed within 3e-8 (measured 2.5e-9 at most;
//!   e = 1 conserves energy to the integrator's O(Δt²) error, physics.md §7; was 1e-4).
mod common;
use common::*;
use tephra_dem::prelude::*;

/// Asserts one impact against the exact values and the published (δ_max [m], F_max [N],
/// t_c [s]), each with half a unit of its last printed digit.
fn check(label: &str, got: &Impact, exact: [f64; 3], published: [(f64, f64); 3], v0: f64) {
    let measured = [got.max_overlap, got.peak_force, got.contact_time];
    for (k, name) in ["δ_max", "F_max", "t_c"].iter().enumerate() {
        let (value, half_unit) = published[k];
        let against_published = (measured[k] / value - 1.0).abs();
        let allowed = half_unit / value + 1e-6;
        println!(
            "{label} {name}: {:.6e}, exact {:+.1e}, published {value:e} {against_published:.1e} (allowed {allowed:.1e})",
            measured[k], exact[k]
        );
        assert!(exact[k].abs() < 1e-6, "{label} {name}: {exact:?}");
        assert!(
            against_published < allowed,
            "{label} {name}: {}",
            measured[k]
        );
    }
    let rebound = (got.rebound / v0 - 1.0).abs();
    println!("{label} rebound: {rebound:.1e}");
    assert!(rebound < 3e-8, "{label} rebound speed {}", got.rebound);
}

fn test1(label: &str, e_mod: f64, nu: f64, rho: f64, published: [(f64, f64); 3]) {
    let r = 0.01;
    let mat = single_material(e_mod, nu, rho, 1.0, 0.0);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let y = e_mod / (2.0 * (1.0 - nu * nu));
    let (_, _, tc) = hertz_elastic(y, r / 2.0, m / 2.0, 20.0);
    let dt = tc / 2000.0;
    let mut p = Particles::default();
    p.push(
        Vector3::new(-r - 1e-5, 0.0, 0.0),
        Vector3::new(10.0, 0.0, 0.0),
        r,
        MaterialId(0),
        &mat,
    );
    p.push(
        Vector3::new(r + 1e-5, 0.0, 0.0),
        Vector3::new(-10.0, 0.0, 0.0),
        r,
        MaterialId(0),
        &mat,
    );
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::zeros(),
        skin: None,
        max_radius: None,
    };
    let sim = Simulation::build(cfg, elastic(), mat, p, WallSet::default()).unwrap();
    let got = impact(
        sim,
        |s| {
            let p = s.particles();
            2.0 * r - (p.position[0] - p.position[1]).norm()
        },
        dt,
    );
    let exact = hertz_errors(&got, y, r / 2.0, m / 2.0, 20.0);
    check(label, &got, exact, published, 10.0);
}

/// Test 1, glass: 274.1 µm, 10.70 kN, 40.3 µs (physics.md §7b).
#[test]
fn chung_ooi_test1_glass() {
    test1(
        "glass",
        48e9,
        0.2,
        2800.0,
        [(274.1e-6, 0.05e-6), (10.70e3, 5.0), (40.3e-6, 0.05e-6)],
    );
}

/// Test 1, limestone: 368.3 µm, 7.11 kN, 54.2 µs (physics.md §7b).
#[test]
fn chung_ooi_test1_limestone() {
    test1(
        "limestone",
        20e9,
        0.25,
        2500.0,
        [(368.3e-6, 0.05e-6), (7.11e3, 5.0), (54.2e-6, 0.05e-6)],
    );
}

/// Test 2: a sphere R = 0.1 m at 0.2 m/s on a rigid plane: the wall adds no compliance to Y*.
fn test2(label: &str, e_mod: f64, nu: f64, rho: f64, published: [(f64, f64); 3]) {
    let (r, v0) = (0.1, 0.2);
    let mat = single_material(e_mod, nu, rho, 1.0, 0.0);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let y = e_mod / (1.0 - nu * nu);
    let (_, _, tc) = hertz_elastic(y, r, m, v0);
    let dt = tc / 2000.0;
    let mut p = Particles::default();
    p.push(
        Vector3::new(0.0, 0.0, r + 1e-6),
        Vector3::new(0.0, 0.0, -v0),
        r,
        MaterialId(0),
        &mat,
    );
    let mut walls = WallSet::default();
    walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 0, true));
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::zeros(),
        skin: None,
        max_radius: None,
    };
    let sim = Simulation::build(cfg, elastic(), mat, p, walls).unwrap();
    let got = impact(sim, |s| r - s.particles().position[0].z, dt);
    let exact = hertz_errors(&got, y, r, m, v0);
    check(label, &got, exact, published, v0);
}

/// Test 2, aluminium alloy (70 GPa, 0.30, 2700): 49.7 µm, 11.37 kN, 0.732 ms (physics.md §7b).
#[test]
fn chung_ooi_test2_aluminium_alloy_on_rigid_plane() {
    test2(
        "aluminium alloy",
        70e9,
        0.3,
        2700.0,
        [(49.7e-6, 0.05e-6), (11.37e3, 5.0), (0.732e-3, 0.0005e-3)],
    );
}

/// Test 2, magnesium alloy (40 GPa, 0.35, 1800): 52.1 µm, 7.23 kN, 0.767 ms (physics.md §7b).
#[test]
fn chung_ooi_test2_magnesium_alloy_on_rigid_plane() {
    test2(
        "magnesium alloy",
        40e9,
        0.35,
        1800.0,
        [(52.1e-6, 0.05e-6), (7.23e3, 5.0), (0.767e-3, 0.0005e-3)],
    );
}
