//! Dissimilar materials (physics.md §1, §2, §7): Y*, G*, R*, m* computed here by hand from
//! each side's E, ν, ρ and R, and the tephra contact they must produce:
//! - elastic impacts (e = 1) of a sphere of one material on a compliant plane wall and on a
//!   compliant mesh wall of another (sand on aluminium, the thesis scenes of §12; nylon on
//!   steel, §7b), and of two spheres of different materials and radii head-on: δ_max, F_max
//!   and t_c against the exact Hertz values (t_c = 2.943275 δ_max/v_0) within 1e-6, and the
//!   rebound velocity against v_0 (wall) or the elastic two-body collision (pair) within 3e-8.
//!   At Δt = t_c/2000 the agreement measured is 1.9e-7 (δ_max, F_max, t_c) and 7.5e-9
//!   (rebound), as in `hertz_impact.rs`: the tolerances are about five times that;
//! - G*: a sphere resting on a compliant wall of another material, nudged sideways below the
//!   sticking limit, oscillates on its Mindlin spring with the period
//!   T = 2π / √(k_t (1/m + ℓ²/I)), k_t = 8 G* √(R δ_s), ℓ = R − δ_s/2 the lever arm to the
//!   contact point, at the static Hertz overlap δ_s = (3 m g / (4 Y* √R))^{2/3} (§2, §6b);
//!   within 3e-5 (measured −6.6e-6 at Δt = T/1000 in all four cases, plane and mesh alike).
//!
//! With the walls taking material 0's moduli instead of their own (the bug of issue 22,
//! injected by hand in a copy), sand on aluminium is off by 2.6 % in F_max and 2.7 % in δ_max,
//! nylon on steel by 24 % and 31 %, and the period test fails too; the pair test, whose
//! mixing is not the walls', passes.
mod common;
use common::*;
use tephra_dem::prelude::*;

/// An elastic material [Pa, -, kg/m³].
#[derive(Clone, Copy)]
struct Elastic {
    e: f64,
    nu: f64,
    rho: f64,
}

const SAND: Elastic = Elastic {
    e: 66.3e9,
    nu: 0.15,
    rho: 2700.0,
};
const ALUMINIUM: Elastic = Elastic {
    e: 69e9,
    nu: 0.334,
    rho: 2700.0,
};
const NYLON: Elastic = Elastic {
    e: 2.5e9,
    nu: 0.4,
    rho: 1000.0,
};
const STEEL: Elastic = Elastic {
    e: 208e9,
    nu: 0.3,
    rho: 7850.0,
};
const GLASS: Elastic = Elastic {
    e: 48e9,
    nu: 0.2,
    rho: 2800.0,
};

/// Y* [Pa] of two materials, physics.md §1.
fn y_eff(a: Elastic, b: Elastic) -> f64 {
    1.0 / ((1.0 - a.nu * a.nu) / a.e + (1.0 - b.nu * b.nu) / b.e)
}

/// G* [Pa] of two materials, physics.md §1.
fn g_eff(a: Elastic, b: Elastic) -> f64 {
    1.0 / (2.0 * (2.0 - a.nu) * (1.0 + a.nu) / a.e + 2.0 * (2.0 - b.nu) * (1.0 + b.nu) / b.e)
}

fn sphere_mass(m: Elastic, r: f64) -> f64 {
    m.rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// Material 0 (the particles) and material 1 (the wall or the second sphere), every pair
/// elastic with friction `mu`.
fn table(a: Elastic, b: Elastic, mu: f64) -> MaterialTable {
    let mut t = MaterialTable::new(vec![
        Material::new(a.e, a.nu, a.rho).unwrap(),
        Material::new(b.e, b.nu, b.rho).unwrap(),
    ]);
    for (i, j) in [(0, 0), (0, 1), (1, 1)] {
        t.set_pair(MaterialId(i), MaterialId(j), PairProperties::new(1.0, mu))
            .unwrap();
    }
    t
}

/// The floor z = 0 of material 1, compliant: a plane or a mesh of two triangles.
fn compliant_floor(mesh: bool) -> WallSet {
    let mut walls = WallSet::default();
    if mesh {
        let material = WallMaterial {
            material: MaterialId(1),
            rigid: false,
        };
        walls.meshes.push(MeshWall::new(
            "floor",
            floor_mesh(0.1, 1),
            material,
            MeshMotion::Static,
        ));
    } else {
        walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 1, false));
    }
    walls
}

fn config(time_step: f64, gravity: f64) -> SimulationConfig {
    SimulationConfig {
        time_step,
        gravity: Vector3::new(0.0, 0.0, -gravity),
        skin: None,
        max_radius: None,
    }
}

/// Asserts an impact's Hertz numbers (relative errors from [`hertz_errors`]) and its rebound.
fn assert_impact(label: &str, errors: [f64; 3], rebound: f64) {
    println!(
        "{label}: δ_max {:+.1e}, F_max {:+.1e}, t_c {:+.1e}, rebound {rebound:+.1e}",
        errors[0], errors[1], errors[2]
    );
    for (name, err) in ["δ_max", "F_max", "t_c"].iter().zip(errors) {
        assert!(err.abs() < 1e-6, "{label}: {name} off by {err:e}");
    }
    assert!(rebound.abs() < 3e-8, "{label}: rebound off by {rebound:e}");
}

/// A sphere of `particle` (radius `r` [m]) hits the compliant floor of `wall` at `v0` [m/s].
fn wall_impact(label: &str, particle: Elastic, wall: Elastic, r: f64, v0: f64, mesh: bool) {
    let mat = table(particle, wall, 0.0);
    let (y, m) = (y_eff(particle, wall), sphere_mass(particle, r));
    let (_, _, tc) = hertz_elastic(y, r, m, v0);
    let dt = tc / 2000.0;
    let mut p = Particles::default();
    // inside one triangle of the mesh, away from its diagonal
    p.push(
        Vector3::new(0.03, -0.02, r + 1e-6),
        Vector3::new(0.0, 0.0, -v0),
        r,
        MaterialId(0),
        &mat,
    );
    let sim = Simulation::build(config(dt, 0.0), elastic(), mat, p, compliant_floor(mesh)).unwrap();
    let got = impact(sim, |s| r - s.particles().position[0].z, dt);
    assert_impact(
        label,
        hertz_errors(&got, y, r, m, v0),
        got.rebound / v0 - 1.0,
    );
}

/// Sand (66.3 GPa, 0.15) on an aluminium (69 GPa, 0.334) plane, the thesis pair, at the
/// 8 m/s of its insertion (physics.md §12): Y* = 36.2 GPa.
#[test]
fn sand_on_compliant_aluminium_plane_and_mesh() {
    for mesh in [false, true] {
        let label = if mesh {
            "sand on mesh"
        } else {
            "sand on plane"
        };
        wall_impact(label, SAND, ALUMINIUM, 0.02, 8.0, mesh);
    }
}

/// Nylon (2.5 GPa, 0.4) on steel (208 GPa, 0.3), strongly dissimilar (physics.md §7b):
/// Y* = 2.96 GPa, set by the nylon.
#[test]
fn nylon_on_compliant_steel_plane_and_mesh() {
    for mesh in [false, true] {
        let label = if mesh {
            "nylon on mesh"
        } else {
            "nylon on plane"
        };
        wall_impact(label, NYLON, STEEL, 0.01, 1.0, mesh);
    }
}

/// A glass sphere (R = 10 mm) and a steel one (R = 4 mm) head-on at a closing speed of
/// 2 m/s: R* = 2.86 mm, m* = 1.79 g; the glass sphere leaves at
/// ((m_g − m_s) v_g + 2 m_s v_s) / (m_g + m_s).
#[test]
fn glass_and_steel_spheres_of_different_radii_head_on() {
    let (r_g, r_s, v_g, v_s) = (0.01, 0.004, 0.5, -1.5);
    let mat = table(GLASS, STEEL, 0.0);
    let (m_g, m_s) = (sphere_mass(GLASS, r_g), sphere_mass(STEEL, r_s));
    let (y, r, m, v0) = (
        y_eff(GLASS, STEEL),
        r_g * r_s / (r_g + r_s),
        m_g * m_s / (m_g + m_s),
        v_g - v_s,
    );
    let (_, _, tc) = hertz_elastic(y, r, m, v0);
    let dt = tc / 2000.0;
    let mut p = Particles::default();
    p.push(
        Vector3::new(-r_g - 1e-6, 0.0, 0.0),
        Vector3::new(v_g, 0.0, 0.0),
        r_g,
        MaterialId(0),
        &mat,
    );
    p.push(
        Vector3::new(r_s + 1e-6, 0.0, 0.0),
        Vector3::new(v_s, 0.0, 0.0),
        r_s,
        MaterialId(1),
        &mat,
    );
    let sim = Simulation::build(config(dt, 0.0), elastic(), mat, p, WallSet::default()).unwrap();
    let got = impact(
        sim,
        |s| {
            let p = s.particles();
            r_g + r_s - (p.position[0] - p.position[1]).norm()
        },
        dt,
    );
    let v_out = ((m_g - m_s) * v_g + 2.0 * m_s * v_s) / (m_g + m_s);
    assert_impact(
        "glass on steel",
        hertz_errors(&got, y, r, m, v0),
        got.rebound / v_out.abs() - 1.0,
    );
}

/// Measured and analytic period [s] of the sticking oscillation of a sphere of `particle`
/// (radius `r` [m]) resting on the compliant floor of `wall`, over ten half periods.
fn rocking_period(particle: Elastic, wall: Elastic, r: f64, mesh: bool) -> (f64, f64) {
    let (g, mu) = (9.81, 0.6);
    let mat = table(particle, wall, mu);
    let m = sphere_mass(particle, r);
    let overlap = (3.0 * m * g / (4.0 * y_eff(particle, wall) * r.sqrt())).powf(2.0 / 3.0);
    let k_t = 8.0 * g_eff(particle, wall) * (r * overlap).sqrt();
    let lever = r - 0.5 * overlap;
    let omega = (k_t * (1.0 / m + lever * lever / (0.4 * m * r * r))).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega;
    // the spring force k_t v0/ω stays at 5 % of the Coulomb limit μ m g
    let v0 = 0.05 * mu * m * g * omega / k_t;
    let mut p = Particles::default();
    p.push(
        Vector3::new(0.03, -0.02, r - overlap),
        Vector3::new(v0, 0.0, 0.0),
        r,
        MaterialId(0),
        &mat,
    );
    let dt = period / 1000.0;
    let choice = tephra_dem::contact::ContactChoice::default();
    let mut sim = Simulation::build(config(dt, g), choice, mat, p, compliant_floor(mesh)).unwrap();
    // the contact point's velocity along x, v_x − ℓ ω_y: the rate of the spring ξ
    let slip = |s: &Simulation| {
        let p = s.particles();
        p.velocity[0].x - lever * p.angular_velocity[0].y
    };
    let mut crossings = Vec::new();
    let mut last = slip(&sim);
    while crossings.len() < 11 {
        sim.step().unwrap();
        let now = slip(&sim);
        if (last > 0.0) != (now > 0.0) {
            crossings.push(sim.time() - dt * now / (now - last));
        }
        last = now;
    }
    (2.0 * (crossings[10] - crossings[0]) / 10.0, period)
}

/// G* of dissimilar pairs through the Mindlin period, on compliant planes and meshes.
#[test]
fn sticking_oscillation_period_on_compliant_walls_of_another_material() {
    for (label, particle, wall, r) in [
        ("sand on aluminium", SAND, ALUMINIUM, 0.02),
        ("nylon on steel", NYLON, STEEL, 0.01),
    ] {
        for mesh in [false, true] {
            let (measured, period) = rocking_period(particle, wall, r, mesh);
            let err = measured / period - 1.0;
            println!("{label}, mesh {mesh}: period {measured:.6e} s, analytic {period:.6e} s, {err:+.1e}");
            assert!(
                err.abs() < 3e-5,
                "{label}, mesh {mesh}: {measured} vs {period}"
            );
        }
    }
}
