//! Rolling friction (physics.md §5), against analytic results derived here:
//! - constant directional torque (CDT, τ_r = μ_r |F_n| R*): a sphere rolling without slip on a
//!   plane decelerates at (5/7) μ_r g; tolerance 1e-3 (measured 3.3e-4, the normal and
//!   tangential contact oscillations left from the start);
//! - EPSD (Ai et al. 2011, k_r = 2.25 k_n μ_r² R*², with physics.md §2's secant
//!   k_n = (4/3) Y* √(R* δ), as LIGGGHTS' `epsd2` takes it): a sphere rocking on a plane with the
//!   spring below its limit. Coordinates x (centre) and θ (rotation about the rolling axis),
//!   lever arm ℓ = R − δ/2 to the contact point (physics.md §2): the tangential spring k_t acts
//!   on the slip x − ℓθ, the rolling spring on θ, so K = [[k_t, −k_t ℓ], [−k_t ℓ, k_t ℓ² + k_r]]
//!   and M = diag(m, I), I = (2/5) m R². The slow root λ of det(K − λM) = 0 tends to
//!   k_r / (I + m ℓ²) = k_r / I_r as k_t → ∞ (the rocking period 2π √(I_r / k_r)); here k_r /
//!   (k_t ℓ²) = 0.02, so the exact two-mode value is the reference, and the sphere is started on
//!   the slow eigenvector. Tolerance 5e-6 (measured 1.3e-6 at Δt = T_t/100, T_t the period
//!   of the tangential mode: leapfrog's (ωΔt)²/24 on the slow mode is 1e-6);
//! - EPSD's torque limit μ_r R* |F_n|: a sphere at rest on an incline α holds the friction
//!   force m g sin α at the contact point, a torque ℓ m g sin α about its centre, which the
//!   rolling spring balances up to μ_r R m g cos α: it starts to roll at tan α_c = μ_r R / ℓ, and
//!   beyond rolls without slip at a = g (sin α − μ_r R cos α / ℓ) / (1 + I / (m ℓ²)). Asserted:
//!   at rest at tan α_c (1 − 2e-4) and at tan α = μ_r (lever arm R instead of ℓ: 4.8e-4 below
//!   α_c), rolling at tan α_c (1 + 2e-4); a at tan α = 2 μ_r within 1e-10 (measured 2e-13: a
//!   constant acceleration, which leapfrog integrates exactly).
mod common;
use common::*;
use std::f64::consts::PI;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

/// Radius [m], Young's modulus [Pa], Poisson ratio, density [kg/m³] of the sphere: the drum
/// material of physics.md §12 (R = 5 mm).
const SPHERE: (f64, f64, f64, f64) = (0.005, 5e6, 0.45, 1200.0);
const G: f64 = 9.81;

/// The drum material (e = 0.3, μ = 0.7) with rolling friction `mu_r`.
fn drum_material(mu_r: f64) -> MaterialTable {
    let (_, e_mod, nu, rho) = SPHERE;
    let mut t = MaterialTable::new(vec![Material::new(e_mod, nu, rho).unwrap()]);
    let p = PairProperties {
        rolling_friction: mu_r,
        ..PairProperties::new(0.3, 0.7)
    };
    t.set_pair(MaterialId(0), MaterialId(0), p).unwrap();
    t
}

/// Mass [kg] of the sphere.
fn mass() -> f64 {
    let (r, _, _, rho) = SPHERE;
    rho * 4.0 / 3.0 * PI * r.powi(3)
}

/// On a rigid floor (physics.md §1: the sphere's moduli alone): (Y* [Pa], G* [Pa]).
fn rigid_floor_moduli() -> (f64, f64) {
    let (_, e_mod, nu, _) = SPHERE;
    (
        e_mod / (1.0 - nu * nu),
        e_mod / (2.0 * (2.0 - nu) * (1.0 + nu)),
    )
}

/// Hertz overlap [m] under the normal load `f` [N] on the rigid floor.
fn static_overlap(f: f64) -> f64 {
    let (y, _) = rigid_floor_moduli();
    (f / (4.0 / 3.0 * y * SPHERE.0.sqrt())).powf(2.0 / 3.0)
}

/// The sphere on a rigid floor at the static overlap of its weight's normal part, gravity
/// tilted by `alpha` [rad] toward +x (an incline), moving along x at `v0` [m/s] and spinning
/// about y at `w0` [rad/s].
fn sphere_on_incline(
    mu_r: f64,
    alpha: f64,
    (v0, w0): (f64, f64),
    dt: f64,
    choice: ContactChoice,
) -> Simulation {
    let mat = drum_material(mu_r);
    let overlap = static_overlap(mass() * G * alpha.cos());
    let (mut p, walls) = sphere_on_floor(&mat, SPHERE.0, overlap, v0, true);
    p.angular_velocity[0].y = w0;
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::new(G * alpha.sin(), 0.0, -G * alpha.cos()),
        skin: Some(1e-3),
        max_radius: None,
    };
    Simulation::build(cfg, choice, mat, p, walls).unwrap()
}

fn rolling(model: RollingChoice) -> ContactChoice {
    ContactChoice {
        rolling: model,
        ..Default::default()
    }
}

#[test]
fn constant_torque_rolling_decelerates_at_five_sevenths_mu_r_g() {
    let (r, mu_r, v0) = (SPHERE.0, 0.05, 0.5);
    let choice = rolling(RollingChoice::ConstantTorque);
    let mut sim = sphere_on_incline(mu_r, 0.0, (v0, 0.0), 4e-5, choice);
    // let the sphere pick up its rolling spin by friction, then measure
    sim.run_steps(2_500).unwrap();
    let (t1, v1) = (sim.time(), sim.particles().velocity[0].x);
    sim.run_steps(10_000).unwrap();
    let (t2, v2) = (sim.time(), sim.particles().velocity[0].x);
    let w = sim.particles().angular_velocity[0].y;
    assert!(v2 > 0.0, "still rolling");
    assert!(
        (w * r - v2).abs() < 1e-3 * v2,
        "rolling without slip: ω R = {} vs v = {v2}",
        w * r
    );
    let decel = (v1 - v2) / (t2 - t1);
    let expected = 5.0 / 7.0 * mu_r * G;
    let err = (decel - expected).abs() / expected;
    println!("deceleration {decel:.6} m/s², analytic {expected:.6} m/s², rel. error {err:.1e}");
    // 3 × the measured 3.3e-4 (the lever arm R − δ/2 and the contact oscillations)
    assert!(err < 1e-3);
}

/// EPSD (physics.md §5, "preferred where a pile must come to rest"): the same rolling sphere
/// comes to rest instead of rocking about ω = 0.
#[test]
fn elastic_plastic_rolling_brings_a_sphere_to_rest() {
    let r = SPHERE.0;
    let choice = rolling(RollingChoice::ElasticPlastic { damping_ratio: 0.3 });
    let mut sim = sphere_on_incline(0.2, 0.0, (0.05, 0.0), 4e-5, choice);
    sim.run_steps(25_000).unwrap();
    let v = sim.particles().velocity[0].norm();
    let w = sim.particles().angular_velocity[0].norm();
    println!("after 1 s: v = {v:.3e} m/s, ω = {w:.3e} rad/s");
    // a qualitative check: rocking undamped, the speed would keep its initial 0.05 m/s scale
    assert!(
        v < 1e-5 && w * r < 1e-5,
        "not at rest: v {v}, ω R {}",
        w * r
    );
}

/// The rocking sphere with EPSD's k_r from the secant k_n = (4/3) Y* √(R δ) of physics.md §2:
/// (analytic period of the slow mode [s], measured period [s]).
fn rocking() -> (f64, f64) {
    let (r, mu_r) = (SPHERE.0, 0.1);
    let (y, g_eff) = rigid_floor_moduli();
    let m = mass();
    let inertia = 0.4 * m * r * r;
    let delta = static_overlap(m * G);
    let lever = r - 0.5 * delta;
    let root = (r * delta).sqrt();
    let (k_t, k_r) = (
        8.0 * g_eff * root,
        2.25 * (4.0 / 3.0) * y * root * mu_r * mu_r * r * r,
    );
    // det(K − λM) = m I λ² − (m (k_t ℓ² + k_r) + I k_t) λ + k_t k_r = 0, slow root
    let b = m * (k_t * lever * lever + k_r) + inertia * k_t;
    let lambda = (b - (b * b - 4.0 * m * inertia * k_t * k_r).sqrt()) / (2.0 * m * inertia);
    let period = 2.0 * PI / lambda.sqrt();
    // the slow eigenvector (u_x, u_θ) ∝ (k_t ℓ, k_t − λ m), as velocities, spring torque a
    // tenth of the limit μ_r R m g
    let fast_period = 2.0 * PI * (2.0 * m / (7.0 * k_t)).sqrt();
    let w0 = 0.1 * mu_r * r * m * G * lambda.sqrt() / k_r;
    let v0 = w0 * k_t * lever / (k_t - lambda * m);
    let choice = ContactChoice {
        rolling: RollingChoice::ElasticPlastic { damping_ratio: 0.0 },
        no_tangential_damping: true,
        ..Default::default()
    };
    let dt = fast_period / 100.0;
    let mut sim = sphere_on_incline(mu_r, 0.0, (v0, w0), dt, choice);
    let spin = |s: &Simulation| s.particles().angular_velocity[0].y;
    let mut crossings = Vec::new();
    let mut last = spin(&sim);
    while crossings.len() < 11 {
        sim.step().unwrap();
        let now = spin(&sim);
        if last.signum() != now.signum() && last != 0.0 {
            crossings.push(sim.time() - dt * now / (now - last));
        }
        last = now;
        assert!(sim.time() < 20.0 * period, "no rocking");
    }
    let measured = (crossings[10] - crossings[0]) / 5.0;
    (period, measured)
}

#[test]
fn epsd_sphere_rocks_at_the_period_of_its_rolling_spring() {
    let (period, measured) = rocking();
    let err = (measured - period).abs() / period;
    println!("rocking period {measured:.8e} s, analytic {period:.8e} s, rel. error {err:.1e}");
    // 4 × the measured 1.3e-6 (leapfrog's 1e-6); the tangent stiffness 2 Y* √(R* δ) in k_r
    // (1.5 × k_r) would be 0.18 off, 0.5 for 2.25 a factor 2.1
    assert!(err < 5e-6);
}

/// Speed [m/s] of a sphere left at rest on an incline with tan α = `tan_alpha`, after 0.3 s.
fn speed_on_incline(tan_alpha: f64) -> f64 {
    // overdamped, so that the suddenly applied slope loads the spring without overshoot
    let choice = rolling(RollingChoice::ElasticPlastic { damping_ratio: 2.0 });
    let mut sim = sphere_on_incline(0.1, tan_alpha.atan(), (0.0, 0.0), 2e-5, choice);
    sim.run_steps(15_000).unwrap();
    sim.particles().velocity[0].norm()
}

/// tan α_c = μ_r R / ℓ, ℓ = R − δ/2 at the normal load m g cos α_c, by fixed-point iteration.
fn critical_tan(mu_r: f64) -> f64 {
    let r = SPHERE.0;
    let mut t = mu_r;
    for _ in 0..20 {
        let cos = 1.0 / (1.0 + t * t).sqrt();
        t = mu_r * r / (r - 0.5 * static_overlap(mass() * G * cos));
    }
    t
}

#[test]
fn epsd_sphere_starts_to_roll_at_the_torque_limit_tilt() {
    let tc = critical_tan(0.1);
    let (below, at_mu_r, above) = (
        speed_on_incline(tc * (1.0 - 2e-4)),
        speed_on_incline(0.1),
        speed_on_incline(tc * (1.0 + 2e-4)),
    );
    println!("tan α_c = {tc:.7}: speed after 0.3 s {below:.2e} (−2e-4), {at_mu_r:.2e} (tan α = μ_r), {above:.2e} m/s (+2e-4)");
    // rolling at +2e-4 accelerates at ≈ 2e-4 g μ_r / 1.4 = 1.4e-4 m/s² (measured 2.2e-5 m/s
    // after 0.3 s, the spring taking its first tens of ms to load); at rest, the overdamped
    // rolling spring leaves 1.6e-11 m/s
    assert!(
        below < 1e-9 && at_mu_r < 1e-9,
        "must stay at rest below α_c"
    );
    assert!(above > 1e-5, "must roll above α_c");
}

#[test]
fn epsd_sphere_beyond_the_limit_rolls_at_the_analytic_acceleration() {
    let (r, mu_r): (f64, f64) = (SPHERE.0, 0.1);
    let alpha = (2.0 * mu_r).atan();
    let choice = rolling(RollingChoice::ElasticPlastic { damping_ratio: 0.3 });
    let mut sim = sphere_on_incline(mu_r, alpha, (0.0, 0.0), 2e-5, choice);
    sim.run_steps(5_000).unwrap();
    let (t1, v1) = (sim.time(), sim.particles().velocity[0].x);
    sim.run_steps(10_000).unwrap();
    let (t2, v2) = (sim.time(), sim.particles().velocity[0].x);
    let a = (v2 - v1) / (t2 - t1);
    let lever = r - 0.5 * static_overlap(mass() * G * alpha.cos());
    let expected =
        G * (alpha.sin() - mu_r * r * alpha.cos() / lever) / (1.0 + 0.4 * r * r / (lever * lever));
    let err = (a - expected).abs() / expected;
    println!("acceleration {a:.7} m/s², analytic {expected:.7} m/s², rel. error {err:.1e}");
    // constant torque and force: exact up to round-off (measured 2e-13)
    assert!(err < 1e-10);
}
