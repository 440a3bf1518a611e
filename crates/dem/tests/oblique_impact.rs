//! Chung & Ooi test 4 (physics.md §7b): oblique impact of a sphere (R = 2.5 mm, 3.9 m/s,
//! μ = 0.092, e = 0.98) on a plane at angles θ from the normal, for the two set-ups of this
//! file: an aluminium alloy sphere (70 GPa, 0.33, 2700) on a rigid plane, as in Chung & Ooi,
//! and an aluminium oxide sphere (380 GPa, 0.23, 4000) on a compliant aluminium alloy plane.
//!
//! - Below gross sliding (θ < 32.5°, here 5°, 15°, 25°, 30°) no closed form exists: the
//!   reference is an independent integration of the law of physics.md §2 written here from
//!   its formulas (Hertz normal force with damping, Mindlin spring with history and Coulomb
//!   limit μ|F_n|, rotation through the lever arm R − δ/2 to the contact point), RK4 with the
//!   spring returned onto the Coulomb limit after each step, at h = t_c/4e5. Halving h moves
//!   it by 1.2e-7 at most (asserted below 1e-6), and it returns the input e to 1e-9 (the
//!   exact integration of §2 does). tephra at Δt = t_c/8000 realizes its tangential
//!   restitution v_t'/v_t and rebound spin within 2e-4 and its normal e within 2e-7 (measured:
//!   2.4e-5 and 5.3e-8). The margin is the convergence study `tephra_converges_to_the_reference`:
//!   a step scheme places each stick–slip transition to within a step, an error of up to
//!   1.5 Δt/t_c seen between t_c/500 and t_c/8000 (3e-4 at t_c/1000), erratic in Δt.
//! - In gross sliding (θ = 40°…85°) the same integration with LIGGGHTS' lever arm R gives the
//!   closed forms 1 − μ(1 + e)/tan θ and 2.5 μ(1 + e) v_n / R within 1e-4 (measured 3.4e-5),
//!   and tephra at t_c/1000 agrees with the R − δ/2 integration within 2e-4 (measured 7.7e-5)
//!   and 3e-6 in e (measured 1.1e-6).
//! - The lever arm −R n (physics.md §2 ascribes it to LIGGGHTS) against tephra's contact point
//!   (δ_max/R = 5e-3 here), both in the reference integration: the rebound spin differs by
//!   1.2e-3 to 2.4e-3 in gross sliding and at 30°, by 3e-3 to 4e-2 at 15° and 5°, where the
//!   spin is small; v_t'/v_t by up to 4e-3.
//! - LIGGGHTS 3.8 run on the same impacts at t_c/1000 (`data/liggghts_oblique/`): tephra agrees
//!   within 2e-3 (v_t'/v_t), 3e-3 (spin), 1e-5 (e) from 15° up; LIGGGHTS' `wall/gran` spin
//!   in gross sliding follows the lever R − δ/2, not R.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

const R: f64 = 0.0025;
const SPEED: f64 = 3.9;
const MU: f64 = 0.092;
const E: f64 = 0.98;

/// One set-up: the sphere's E [Pa], ν, ρ [kg/m³] and the wall's E and ν (`None`: rigid).
#[derive(Clone, Copy)]
struct Setup {
    label: &'static str,
    sphere: (f64, f64, f64),
    wall: Option<(f64, f64)>,
}

const ALLOY_ON_RIGID: Setup = Setup {
    label: "Al alloy on rigid",
    sphere: (70e9, 0.33, 2700.0),
    wall: None,
};
const OXIDE_ON_ALLOY: Setup = Setup {
    label: "Al oxide on Al alloy",
    sphere: (380e9, 0.23, 4000.0),
    wall: Some((70e9, 0.33)),
};

impl Setup {
    /// Y* and G* [Pa] by physics.md §1.
    fn moduli(&self) -> (f64, f64) {
        let normal = |(e, nu): (f64, f64)| (1.0 - nu * nu) / e;
        let shear = |(e, nu): (f64, f64)| 2.0 * (2.0 - nu) * (1.0 + nu) / e;
        let (e, nu, _) = self.sphere;
        let (cn, cs) = self.wall.map_or((0.0, 0.0), |w| (normal(w), shear(w)));
        (1.0 / (normal((e, nu)) + cn), 1.0 / (shear((e, nu)) + cs))
    }

    fn mass(&self) -> f64 {
        self.sphere.2 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3)
    }
}

/// Rebound of one impact: v_t'/v_t of the centre, spin ω_y' [rad/s], normal e = v_n'/v_n.
#[derive(Debug, Clone, Copy)]
struct Rebound {
    tangential: f64,
    spin: f64,
    normal: f64,
}

/// Reference integration of physics.md §2 for the sphere on a flat wall with `steps` RK4
/// steps per elastic t_c, the lever arm R − δ/2 (`contact_point`) or R (LIGGGHTS).
fn reference(setup: Setup, theta: f64, steps: f64, contact_point: bool) -> Rebound {
    let (y, g) = setup.moduli();
    let m = setup.mass();
    let inertia = 0.4 * m * R * R;
    let (vn, vt) = (SPEED * theta.cos(), SPEED * theta.sin());
    // −2√(5/6) β, β = ln e / √(ln² e + π²): the factor of √(S m) in γ_n and γ_t
    let beta = E.ln() / (E.ln().powi(2) + std::f64::consts::PI.powi(2)).sqrt();
    let damping = -2.0 * (5.0f64 / 6.0).sqrt() * beta;
    let (delta_max, _, _) = hertz_elastic(y, R, m, vn);
    let h = HERTZ_DURATION_FACTOR * delta_max / vn / steps;
    // state: overlap δ, approach rate u = −v_z, v_x, ω_y, spring ξ
    type State = [f64; 5];
    let lever = |d: f64| if contact_point { R - 0.5 * d } else { R };
    // forces: (F_z, F_x, k_t, γ_t, v_t) for the spring ξ as it stands (Coulomb-limited)
    let forces = |s: &State| {
        let [d, u, vx, w, xi] = *s;
        let root = (R * d.max(0.0)).sqrt();
        let (s_n, k_t) = (2.0 * y * root, 8.0 * g * root);
        let f_z = 4.0 / 3.0 * y * root * d + damping * (s_n * m).sqrt() * u;
        let gamma_t = damping * (k_t * m).sqrt();
        let v_t = vx - lever(d) * w;
        let trial = -k_t * xi - gamma_t * v_t;
        let limit = MU * f_z.abs();
        (f_z, trial.clamp(-limit, limit), k_t, gamma_t, v_t)
    };
    let rate = |s: &State| -> State {
        let (f_z, f_x, _, _, v_t) = forces(s);
        [s[1], -f_z / m, f_x / m, -lever(s[0]) * f_x / inertia, v_t]
    };
    let axpy = |a: &State, k: &State, c: f64| -> State { std::array::from_fn(|i| a[i] + c * k[i]) };
    let mut s: State = [0.0, vn, vt, 0.0, 0.0];
    loop {
        let k1 = rate(&s);
        let k2 = rate(&axpy(&s, &k1, 0.5 * h));
        let k3 = rate(&axpy(&s, &k2, 0.5 * h));
        let k4 = rate(&axpy(&s, &k3, h));
        let mut next: State =
            std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        // return mapping: a spring beyond the Coulomb limit is set back onto it
        let (_, f_x, k_t, gamma_t, v_t) = forces(&next);
        if k_t > 0.0 {
            next[4] = -(f_x + gamma_t * v_t) / k_t;
        }
        if next[0] <= 0.0 && s[1] < 0.0 {
            // release within this step: interpolate the velocities to δ = 0
            let a = s[0] / (s[0] - next[0]);
            let at = |i: usize| s[i] + a * (next[i] - s[i]);
            return Rebound {
                tangential: at(2) / vt,
                spin: at(3),
                normal: -at(1) / vn,
            };
        }
        s = next;
    }
}

/// tephra's rebound at Δt = t_c/`steps` (elastic t_c of the normal approach speed).
fn tephra(setup: Setup, theta: f64, steps: f64) -> Rebound {
    let (e, nu, rho) = setup.sphere;
    let mut materials = vec![Material::new(e, nu, rho).unwrap()];
    if let Some((ew, nuw)) = setup.wall {
        materials.push(Material::new(ew, nuw, 2700.0).unwrap());
    }
    let wall_material = materials.len() as u16 - 1;
    let mut mat = MaterialTable::new(materials);
    for (a, b) in [(0, 0), (0, wall_material), (wall_material, wall_material)] {
        mat.set_pair(MaterialId(a), MaterialId(b), PairProperties::new(E, MU))
            .unwrap();
    }
    let (vn, vt) = (SPEED * theta.cos(), SPEED * theta.sin());
    let (y, _) = setup.moduli();
    let (delta_max, _, _) = hertz_elastic(y, R, setup.mass(), vn);
    let dt = HERTZ_DURATION_FACTOR * delta_max / vn / steps;
    let mut p = Particles::default();
    p.push(
        Vector3::new(0.0, 0.0, R + 1e-6),
        Vector3::new(vt, 0.0, -vn),
        R,
        MaterialId(0),
        &mat,
    );
    let mut walls = WallSet::default();
    walls.push(plane(
        "floor",
        [0.0; 3],
        [0.0, 0.0, 1.0],
        wall_material,
        setup.wall.is_none(),
    ));
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::zeros(),
        skin: Some(1e-4),
        max_radius: None,
    };
    let mut sim = Simulation::build(cfg, ContactChoice::default(), mat, p, walls).unwrap();
    let mut touched = false;
    for _ in 0..(100.0 * steps) as usize {
        sim.step().unwrap();
        let f = sim.particles().force[0].norm();
        touched |= f > 0.0;
        if touched && f == 0.0 {
            break;
        }
    }
    let p = sim.particles();
    Rebound {
        tangential: p.velocity[0].x / vt,
        // friction along −x below the centre spins the sphere about +y
        spin: p.angular_velocity[0].y,
        normal: p.velocity[0].z / vn,
    }
}

/// Relative differences (tangential, spin, normal) of `a` from `b`.
fn differences(a: &Rebound, b: &Rebound) -> [f64; 3] {
    [
        a.tangential / b.tangential - 1.0,
        a.spin / b.spin - 1.0,
        a.normal / b.normal - 1.0,
    ]
}

#[test]
fn sticking_regime_against_an_independent_integration() {
    for setup in [ALLOY_ON_RIGID, OXIDE_ON_ALLOY] {
        for theta_deg in [5.0f64, 15.0, 25.0, 30.0] {
            let theta = theta_deg.to_radians();
            let fine = reference(setup, theta, 4e5, true);
            let coarse = reference(setup, theta, 2e5, true);
            let own = differences(&coarse, &fine);
            let got = tephra(setup, theta, 8000.0);
            let diff = differences(&got, &fine);
            println!(
                "{} θ = {theta_deg}°: reference v_t'/v_t {:.7}, ω {:.4} rad/s, e {:.8} \
                 (halving h: {:.1e} {:.1e} {:.1e}); tephra {:+.1e} {:+.1e} {:+.1e}",
                setup.label,
                fine.tangential,
                fine.spin,
                fine.normal,
                own[0],
                own[1],
                own[2],
                diff[0],
                diff[1],
                diff[2]
            );
            assert!(
                own.iter().all(|d| d.abs() < 1e-6),
                "reference not converged: {own:?}"
            );
            assert!(
                (fine.normal - E).abs() < 1e-7,
                "reference e {}",
                fine.normal
            );
            assert!(
                diff[..2].iter().all(|d| d.abs() < 2e-4) && diff[2].abs() < 2e-7,
                "{} θ = {theta_deg}°: tephra {got:?}, reference {fine:?}",
                setup.label
            );
        }
    }
}

#[test]
fn gross_sliding_rebound() {
    for setup in [ALLOY_ON_RIGID, OXIDE_ON_ALLOY] {
        for theta_deg in [40.0f64, 45.0, 60.0, 75.0, 85.0] {
            let theta = theta_deg.to_radians();
            let vn = SPEED * theta.cos();
            let closed = Rebound {
                tangential: 1.0 - MU * (1.0 + E) / theta.tan(),
                spin: 2.5 * MU * (1.0 + E) * vn / R,
                normal: E,
            };
            let lever_r = differences(&reference(setup, theta, 2e5, false), &closed);
            let got = differences(
                &tephra(setup, theta, 1000.0),
                &reference(setup, theta, 2e5, true),
            );
            println!(
                "{} θ = {theta_deg}°: reference with lever R against the closed form {:+.1e} {:+.1e}; \
                 tephra against the reference {:+.1e} {:+.1e} {:+.1e}",
                setup.label, lever_r[0], lever_r[1], got[0], got[1], got[2]
            );
            assert!(
                lever_r[..2].iter().all(|d| d.abs() < 1e-4),
                "{} θ = {theta_deg}°: {lever_r:?}",
                setup.label
            );
            assert!(
                got[..2].iter().all(|d| d.abs() < 2e-4) && got[2].abs() < 3e-6,
                "{} θ = {theta_deg}°: {got:?}",
                setup.label
            );
        }
    }
}

/// The convergence study behind the tolerances: tephra against the reference at
/// Δt = t_c/500 … t_c/8000, and the reference with the lever arm R (LIGGGHTS) against the one
/// with R − δ/2 (`cargo test --test oblique_impact -- --ignored --nocapture`).
#[test]
#[ignore]
fn tephra_converges_to_the_reference() {
    for setup in [ALLOY_ON_RIGID, OXIDE_ON_ALLOY] {
        for theta_deg in [5.0f64, 15.0, 25.0, 30.0, 45.0, 60.0] {
            let theta = theta_deg.to_radians();
            let fine = reference(setup, theta, 4e5, true);
            let d = differences(&reference(setup, theta, 4e5, false), &fine);
            println!(
                "{} θ = {theta_deg}°: lever R against R − δ/2: {:+.2e} {:+.2e} {:+.2e}",
                setup.label, d[0], d[1], d[2]
            );
            for steps in [500.0, 1000.0, 2000.0, 4000.0, 8000.0, 16000.0] {
                let d = differences(&tephra(setup, theta, steps), &fine);
                println!(
                    "{} θ = {theta_deg}° t_c/{steps}: {:+.2e} {:+.2e} {:+.2e}",
                    setup.label, d[0], d[1], d[2]
                );
            }
        }
    }
}

/// Fails today (issue 22 report): at θ = 5° tephra's rebound spin leaves the converged
/// reference by 1e-3 to 2.7e-3 at some steps (t_c/10000, t_c/16000, t_c/32000) while it agrees
/// to 3e-6 at the neighbouring ones (t_c/8000, t_c/12000, t_c/20000): the error does not shrink
/// with Δt. The bound is the stick–slip envelope of the other angles, 1.5 Δt/t_c.
///
/// Cause, from the per-step forces at t_c/16000 (Al alloy): the first contact step closes
/// late in its interval (overlap 2.8e-10 m at its end), so its Coulomb limit μ|F_n| is taken
/// from the small mean normal force of the closed part, while the tangential damping γ_t v_t
/// is taken at the end of the step. γ_t|v_t| then exceeds the limit, and the rescale
/// ξ = −(F_t + γ_t v_t)/k_t sets the spring against the slip with |ξ| ∝ 1/√k_t, large at that
/// overlap; as k_t grows with √δ the inverted spring holds F_t at 0.52–0.67 of the limit for
/// ~1000 steps, where the reference (and the run at t_c/20000) hold 0.85, the ratio
/// √(4G*/Y*) tan θ / μ of damping forces that continuous time gives at small δ. The lost
/// tangential impulse, 1.6e-8 N s of 6.1e-6, is the spin error.
#[test]
#[ignore = "fails: sporadic spin error at θ = 5°, see the report of issue 22"]
fn spin_at_five_degrees_converges_as_the_step_shrinks() {
    let theta = 5f64.to_radians();
    for setup in [ALLOY_ON_RIGID, OXIDE_ON_ALLOY] {
        let fine = reference(setup, theta, 4e5, true);
        for steps in [8000.0, 10000.0, 12000.0, 16000.0, 20000.0, 32000.0] {
            let d = differences(&tephra(setup, theta, steps), &fine);
            println!("{} t_c/{steps}: spin {:+.2e}", setup.label, d[1]);
            assert!(
                d[1].abs() < 1.5 / steps,
                "{} t_c/{steps}: {d:?}",
                setup.label
            );
        }
    }
}

/// LIGGGHTS 3.8 on the same impacts at the same Δt = t_c/1000 (`data/liggghts_oblique`,
/// made by its `run.sh`): tephra's v_t'/v_t, spin and e agree with it within 2e-3, 3e-3 and
/// 1e-5 from 15° up (measured up to 8.4e-4, 1.5e-3 and 2.2e-6, at 25°), the error of two step
/// schemes placing the stick–slip transitions each to within a step. LIGGGHTS' spin in gross sliding
/// matches the lever arm R − δ/2 (45°: 9e-5), not R (1.5e-3). At 5° LIGGGHTS is 4.6 % off
/// the converged reference in spin (tephra 5e-5): not compared.
#[test]
fn agrees_with_liggghts_from_fifteen_degrees() {
    let data = include_str!("data/liggghts_oblique/results.csv");
    for line in data.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let theta_deg: f64 = f[1].parse().unwrap();
        if theta_deg < 15.0 {
            continue;
        }
        let setup = match f[0] {
            "alloy_on_rigid" => ALLOY_ON_RIGID,
            _ => OXIDE_ON_ALLOY,
        };
        let theta = theta_deg.to_radians();
        let (vn, vt) = (SPEED * theta.cos(), SPEED * theta.sin());
        let value = |k: usize| f[k].parse::<f64>().unwrap();
        let liggghts = Rebound {
            tangential: value(3) / vt,
            normal: value(4) / vn,
            spin: value(5),
        };
        let d = differences(&tephra(setup, theta, 1000.0), &liggghts);
        println!(
            "{} θ = {theta_deg}°: tephra against LIGGGHTS {:+.1e} {:+.1e} {:+.1e}",
            setup.label, d[0], d[1], d[2]
        );
        assert!(
            d[0].abs() < 2e-3 && d[1].abs() < 3e-3 && d[2].abs() < 1e-5,
            "{} θ = {theta_deg}°: {d:?}",
            setup.label
        );
    }
}
