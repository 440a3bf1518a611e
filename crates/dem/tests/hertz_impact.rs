//! Chung & Ooi (2011) tests 1 and 2 against the elastic Hertz solution (physics.md §7, §7b):
//! peak force, maximum overlap and contact duration within 1 %.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

struct Measured {
    peak_force: f64,
    max_overlap: f64,
    contact_time: f64,
    rebound: f64,
}

/// Runs until the contact has ended; overlap from `overlap(sim)`, force on particle 0.
fn measure(mut sim: Simulation, overlap: impl Fn(&Simulation) -> f64, dt: f64) -> Measured {
    let (mut peak_force, mut max_overlap) = (0.0f64, 0.0f64);
    let (mut t_start, mut t_end) = (None, None);
    let mut prev = overlap(&sim);
    while t_end.is_none() {
        sim.step().unwrap();
        let d = overlap(&sim);
        let t = sim.time();
        if prev <= 0.0 && d > 0.0 {
            t_start = Some(t - dt * d / (d - prev));
        }
        if prev > 0.0 && d <= 0.0 {
            t_end = Some(t - dt * d / (d - prev));
        }
        prev = d;
        let id0 = sim.particles().index_of_id()[0] as usize;
        peak_force = peak_force.max(sim.particles().force[id0].norm());
        max_overlap = max_overlap.max(d);
    }
    let id0 = sim.particles().index_of_id()[0] as usize;
    Measured {
        peak_force,
        max_overlap,
        contact_time: t_end.unwrap() - t_start.unwrap(),
        rebound: sim.particles().velocity[id0].norm(),
    }
}

fn elastic() -> ContactChoice {
    ContactChoice {
        tangential: TangentialChoice::None,
        ..Default::default()
    }
}

fn test1(e_mod: f64, nu: f64, rho: f64, expected: (f64, f64, f64)) {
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
    let got = measure(
        sim,
        |s| {
            let p = s.particles();
            2.0 * r - (p.position[0] - p.position[1]).norm()
        },
        dt,
    );
    let (f, d, t) = expected;
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    println!(
        "F {:.5e} vs {f:e}, δ {:.5e} vs {d:e}, t_c {:.5e} vs {t:e}",
        got.peak_force, got.max_overlap, got.contact_time
    );
    assert!(
        rel(got.peak_force, f) < 0.01,
        "peak force {} vs {f}",
        got.peak_force
    );
    assert!(
        rel(got.max_overlap, d) < 0.01,
        "max overlap {} vs {d}",
        got.max_overlap
    );
    assert!(
        rel(got.contact_time, t) < 0.01,
        "contact time {} vs {t}",
        got.contact_time
    );
    assert!(
        rel(got.rebound, 10.0) < 1e-4,
        "rebound speed {}",
        got.rebound
    );
}

/// Test 1, glass: 10.70 kN, 274.1 µm, 40.3 µs (physics.md §7b).
#[test]
fn chung_ooi_test1_glass() {
    test1(48e9, 0.2, 2800.0, (10.70e3, 274.1e-6, 40.3e-6));
}

/// Test 1, limestone: 7.11 kN, 368 µm, 54.2 µs (physics.md §7b).
#[test]
fn chung_ooi_test1_limestone() {
    test1(20e9, 0.25, 2500.0, (7.11e3, 368.3e-6, 54.2e-6));
}

/// Test 2: aluminium alloy sphere R = 0.1 m at 0.2 m/s on a rigid plane: 11.37 kN, 49.7 µm,
/// 0.732 ms (physics.md §7b). The wall is rigid: no compliance term in Y*.
#[test]
fn chung_ooi_test2_rigid_plane() {
    let r = 0.1;
    let mat = single_material(70e9, 0.3, 2700.0, 1.0, 0.0);
    let m = 2700.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let y = 70e9 / (1.0 - 0.09);
    let (_, _, tc) = hertz_elastic(y, r, m, 0.2);
    let dt = tc / 2000.0;
    let mut p = Particles::default();
    p.push(
        Vector3::new(0.0, 0.0, r + 1e-6),
        Vector3::new(0.0, 0.0, -0.2),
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
    let got = measure(sim, |s| r - s.particles().position[0].z, dt);
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    println!(
        "F {:.5e}, δ {:.5e}, t_c {:.5e}",
        got.peak_force, got.max_overlap, got.contact_time
    );
    assert!(
        rel(got.peak_force, 11.37e3) < 0.01,
        "peak force {}",
        got.peak_force
    );
    assert!(
        rel(got.max_overlap, 49.7e-6) < 0.01,
        "max overlap {}",
        got.max_overlap
    );
    assert!(
        rel(got.contact_time, 0.732e-3) < 0.01,
        "contact time {}",
        got.contact_time
    );
}
