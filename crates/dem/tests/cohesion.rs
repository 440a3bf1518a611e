//! Cohesion, SJKR (physics.md §4: F_c = k_c A, A the area of the contact circle), checked
//! against references computed in this file from physics.md's formulas, never through
//! tephra's contact code:
//! - a cohesive sphere hanging under a horizontal wall settles at the overlap where
//!   k_c π(2Rδ − δ²) balances gravity plus the Hertz repulsion (4/3) Y* √R δ^{3/2} (root by
//!   bisection); at rest the balance is exact: tolerance 1e-12 (measured 5e-14);
//! - two cohesive spheres of different radii (5 and 10 mm), free and without gravity, settle at
//!   the overlap where k_c A(d), with the two-sphere lens area A(d) of §4, balances the Hertz
//!   repulsion at R* (§1); tolerance 1e-11 (measured 2.5e-12, the damped oscillation's rest);
//! - the same pair colliding head-on sticks below and separates above a critical approach speed,
//!   which an RK4 integration of the contact ODE (§2 damping, §4 cohesion) written here gives to
//!   1.2e-6; tephra's run sticks at 0.02 % below and separates at 0.02 % above it (its own
//!   bisection lands 3.4e-5 above the ODE value at Δt = 2 µs ≈ t_c/580, `critical_speed_study`).
mod common;
use common::*;
use std::f64::consts::PI;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

/// Y = 5e6, ν = 0.45, ρ = 1200, e = 0.3, μ = 0.7 and cohesion energy density 1e5 J/m³: the
/// cohesive drum material of physics.md §12.
const DRUM: (f64, f64, f64, f64, f64) = (5e6, 0.45, 1200.0, 0.3, 1e5);

fn drum_material() -> MaterialTable {
    let (e_mod, nu, rho, e, kc) = DRUM;
    let mut t = MaterialTable::new(vec![Material::new(e_mod, nu, rho).unwrap()]);
    let p = PairProperties {
        cohesion_energy_density: kc,
        ..PairProperties::new(e, 0.7)
    };
    t.set_pair(MaterialId(0), MaterialId(0), p).unwrap();
    t
}

fn cohesive() -> ContactChoice {
    // the critical speed is that of the exact contact ODE: the accurate (predicted) contact
    // velocities, whose damping is centred in time (docs/stability.md)
    ContactChoice {
        cohesion: CohesionChoice::Sjkr,
        velocity: ContactVelocity::Predicted,
        ..Default::default()
    }
}

/// Where `f` turns false in [lo, hi] (f(lo) true, f(hi) false), bisected to 1e-12 relative.
fn bisect(f: impl Fn(f64) -> bool, mut lo: f64, mut hi: f64) -> f64 {
    assert!(f(lo) && !f(hi), "bracket");
    while hi - lo > 1e-12 * hi {
        let mid = 0.5 * (lo + hi);
        if f(mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// Area [m²] of the contact circle of two spheres of radii `a`, `b` [m] at overlap `d` [m]:
/// physics.md §4 at centre distance a + b − d.
fn lens_area(a: f64, b: f64, d: f64) -> f64 {
    let s = a + b - d;
    PI / 4.0 * (a + b - s) * (s + a - b) * (s - a + b) * (s + a + b) / (s * s)
}

/// The drum pair of radii `a`, `b` [m]: (Y* [Pa], R* [m], m* [kg]) of physics.md §1.
fn pair_constants(a: f64, b: f64) -> (f64, f64, f64) {
    let (e_mod, nu, rho, _, _) = DRUM;
    let mass = |r: f64| rho * 4.0 / 3.0 * PI * r.powi(3);
    (
        e_mod / (2.0 * (1.0 - nu * nu)),
        a * b / (a + b),
        mass(a) * mass(b) / (mass(a) + mass(b)),
    )
}

/// Two drum spheres of radii 5 and 10 mm on the x axis, `gap` [m] apart, approaching each
/// other at relative speed `v` [m/s] (momentum zero), without gravity, at Δt [s].
fn pair(gap: f64, v: f64, dt: f64) -> Simulation {
    let (a, b): (f64, f64) = (0.005, 0.01);
    let mat = drum_material();
    let (ma, mb) = (a.powi(3), b.powi(3));
    let mut p = Particles::default();
    p.push(
        Vector3::new(-a - 0.5 * gap, 0.0, 0.0),
        Vector3::new(v * mb / (ma + mb), 0.0, 0.0),
        a,
        MaterialId(0),
        &mat,
    );
    p.push(
        Vector3::new(b + 0.5 * gap, 0.0, 0.0),
        Vector3::new(-v * ma / (ma + mb), 0.0, 0.0),
        b,
        MaterialId(0),
        &mat,
    );
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::zeros(),
        skin: Some(1e-3),
        max_radius: None,
    };
    Simulation::build(cfg, cohesive(), mat, p, WallSet::default()).unwrap()
}

/// Overlap [m] of the two spheres of [`pair`].
fn pair_overlap(sim: &Simulation) -> f64 {
    let p = sim.particles();
    p.radius[0] + p.radius[1] - (p.position[0] - p.position[1]).norm()
}

#[test]
fn cohesive_sphere_hangs_at_the_analytic_overlap() {
    let (e_mod, nu, rho, _, kc) = DRUM;
    let (r, g): (f64, f64) = (0.005, 9.81);
    let m = rho * 4.0 / 3.0 * PI * r.powi(3);
    // a ceiling of the same material: 1/Y* = 2 (1 − ν²)/Y (physics.md §1)
    let y = e_mod / (2.0 * (1.0 - nu * nu));
    let net = |d: f64| {
        kc * PI * (2.0 * r * d - d * d) - m * g - 4.0 / 3.0 * y * r.sqrt() * d.powf(1.5) > 0.0
    };
    // the stable root: above it the repulsion wins; [5e-5, 5e-4] holds only that root
    let expected = bisect(net, 5e-5, 5e-4);
    let mat = drum_material();
    let mut p = Particles::default();
    p.push(
        Vector3::new(0.0, 0.0, -(r - 5e-5)),
        Vector3::zeros(),
        r,
        MaterialId(0),
        &mat,
    );
    let mut walls = WallSet::default();
    walls.push(plane("ceiling", [0.0; 3], [0.0, 0.0, -1.0], 0, false));
    let cfg = SimulationConfig {
        time_step: 4e-5,
        gravity: Vector3::new(0.0, 0.0, -g),
        skin: Some(1e-3),
        max_radius: None,
    };
    let mut sim = Simulation::build(cfg, cohesive(), mat, p, walls).unwrap();
    sim.run_steps(10_000).unwrap();
    let overlap = r + sim.particles().position[0].z;
    let err = (overlap - expected).abs() / expected;
    println!("hanging overlap {overlap:.12e} m, analytic {expected:.12e} m, rel. error {err:.1e}");
    // at rest the force balance holds exactly; 1e-12 is 20 × the measured 5e-14 (round-off
    // and the last decay of the damped oscillation after 0.4 s)
    assert!(err < 1e-12);
}

#[test]
fn cohesive_spheres_of_different_radii_settle_at_the_lens_area_balance() {
    let (a, b, kc) = (0.005, 0.01, DRUM.4);
    let (y, r_eff, _) = pair_constants(a, b);
    let net = |d: f64| kc * lens_area(a, b, d) - 4.0 / 3.0 * y * r_eff.sqrt() * d.powf(1.5) > 0.0;
    let expected = bisect(net, 1e-9, 0.5 * a);
    // at rest 0.1 µm into contact: the attraction pulls the pair in, damping (e = 0.3)
    // settles it
    let mut sim = pair(-1e-7, 0.0, 2e-6);
    sim.run_steps(25_000).unwrap();
    let overlap = pair_overlap(&sim);
    let err = (overlap - expected).abs() / expected;
    println!("pair overlap {overlap:.12e} m, analytic {expected:.12e} m, rel. error {err:.1e}");
    // exact at rest; 1e-11 is 4 × the measured 2.5e-12 left of the damped oscillation after
    // 50 ms. The area with R_i for both radii would settle at (A_wrong/A)² ≈ 0.56 or 2.0 times
    // this overlap.
    assert!(err < 1e-11);
}

/// Whether the contact ODE of physics.md §2 and §4 for the pair of [`pair`], integrated with
/// RK4 at `steps_per_ms` steps per millisecond from first touch at approach speed `v`
/// [m/s], captures the pair (true) or lets it separate.
fn ode_sticks(v: f64, steps_per_ms: f64) -> bool {
    let (a, b) = (0.005, 0.01);
    let (e, kc) = (DRUM.3, DRUM.4);
    let (y, r_eff, m) = pair_constants(a, b);
    let beta = e.ln() / (e.ln().powi(2) + PI * PI).sqrt();
    // δ'' = −F_n/m*, F_n = (4/3) Y* √R* δ^{3/2} − γ_n v_n − k_c A, v_n = −δ'
    let accel = |d: f64, u: f64| {
        if d <= 0.0 {
            return 0.0;
        }
        let s_n = 2.0 * y * (r_eff * d).sqrt();
        let gamma = -2.0 * (5.0f64 / 6.0).sqrt() * beta * (s_n * m).sqrt();
        -(4.0 / 3.0 * y * r_eff.sqrt() * d.powf(1.5) + gamma * u - kc * lens_area(a, b, d)) / m
    };
    let h = 1e-3 / steps_per_ms;
    let (mut d, mut u) = (0.0f64, v);
    let mut rebounding = false;
    loop {
        let (k1d, k1u) = (u, accel(d, u));
        let (k2d, k2u) = (
            u + 0.5 * h * k1u,
            accel(d + 0.5 * h * k1d, u + 0.5 * h * k1u),
        );
        let (k3d, k3u) = (
            u + 0.5 * h * k2u,
            accel(d + 0.5 * h * k2d, u + 0.5 * h * k2u),
        );
        let (k4d, k4u) = (u + h * k3u, accel(d + h * k3d, u + h * k3u));
        d += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        let u_new = u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        if d <= 0.0 {
            return false;
        }
        if u_new < 0.0 {
            rebounding = true;
        } else if rebounding {
            // the separation turned back inside the contact: the energy lies below the rim
            // of the cohesive well at δ = 0, so the pair never leaves it
            return true;
        }
        u = u_new;
    }
}

/// Whether tephra's pair of [`pair`] colliding at approach speed `v` [m/s] is still in
/// contact after 30 ms (some 25 contact durations).
fn tephra_sticks(v: f64) -> bool {
    let mut sim = pair(2e-6, v, 2e-6);
    sim.run_steps(15_000).unwrap();
    pair_overlap(&sim) > 0.0
}

/// The critical approach speed [m/s] of the contact ODE, bisected on [0.01, 2] m/s.
fn ode_critical_speed(steps_per_ms: f64) -> f64 {
    bisect(|v| ode_sticks(v, steps_per_ms), 0.01, 2.0)
}

#[test]
fn cohesive_pair_sticks_below_the_critical_speed_of_the_contact_ode() {
    // RK4 at 1e4 steps per ms (elastic t_c ≈ 1.2 ms, physics.md §7): the value agrees with
    // 2e4 steps per ms to 1.2e-6 (`critical_speed_study`), far inside the margin below
    let v_c = ode_critical_speed(1e4);
    println!("critical approach speed of the contact ODE {v_c:.8} m/s");
    // margin 2e-4: six times the 3.4e-5 by which tephra's own bisection lies above v_c at
    // Δt = 2 µs (the integrator's restitution error, physics.md §8)
    let margin = 2e-4;
    assert!(tephra_sticks(v_c * (1.0 - margin)), "must stick below v_c");
    assert!(
        !tephra_sticks(v_c * (1.0 + margin)),
        "must separate above v_c"
    );
}

/// The study behind the margin: tephra's critical speed bisected to 1e-5, against the
/// ODE's at two step sizes. Run with `cargo test -p tephra-dem --test cohesion -- --ignored
/// --nocapture`.
#[test]
#[ignore = "study, ~5 s"]
fn critical_speed_study() {
    let (fine, finer) = (ode_critical_speed(1e4), ode_critical_speed(2e4));
    let (mut lo, mut hi) = (fine * 0.98, fine * 1.02);
    assert!(tephra_sticks(lo) && !tephra_sticks(hi));
    while hi / lo > 1.0 + 1e-5 {
        let mid = 0.5 * (lo + hi);
        if tephra_sticks(mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    println!(
        "ODE {fine:.9} (h/2: {finer:.9}, rel. {:.1e}); tephra [{lo:.6}, {hi:.6}], rel. {:.2e}",
        (fine - finer).abs() / finer,
        (0.5 * (lo + hi) - fine) / fine
    );
}
