//! The largest stable step of tephra's contact integration, against the one-step amplification
//! matrices of `docs/stability.md` (computed by `docs/stability/amplification.py`, physics.md
//! §6b): a single damped Hooke and Hertz contact (the Hertz one linearized about its static
//! overlap, ω from the tangent stiffness 2 Y* √(R δ), ζ_lin = √(5/6) ζ), the sticking tangential
//! spring coupled to the rotation (sphere on a wall, modal mass m I/(I + m l²)), the normal mode
//! of a sphere sliding under Coulomb friction, and a sphere pressed by several contacts at once
//! (stiffest mode ω √a, ζ √a).
//!
//! Each case is run on both sides of its bound: at 0.97 × the matrix bound a small
//! perturbation must decay, at 1.03 × it must grow. The margin: the bisection of the ignored
//! `measured_bounds_match_the_matrices` puts tephra's measured bound within 0.3 % of the
//! matrix value in every case (docs/stability.md), so 3 % on either side is ten times the
//! agreement measured, while the growth rate there (|λ| − 1 ≳ 5e-3 per step) decides the
//! outcome within the run's 3000 steps by orders of magnitude.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

const PI: f64 = std::f64::consts::PI;
/// Sphere radius [m], density [kg/m³], Young's modulus [Pa], Poisson ratio, gravity [m/s²].
const R: f64 = 0.01;
const RHO: f64 = 2500.0;
const E_MOD: f64 = 1e9;
const NU: f64 = 0.25;
const G: f64 = 9.81;
/// Hooke's characteristic impact speed [m/s].
const V_C: f64 = 1.0;
/// Steps per run.
const STEPS: usize = 3000;

/// The damping ratio of restitution e, ζ = −ln e / √(π² + ln² e) (physics.md §6b).
fn zeta(e: f64) -> f64 {
    -e.ln() / (PI * PI + e.ln().powi(2)).sqrt()
}

fn mass() -> f64 {
    RHO * 4.0 / 3.0 * PI * R.powi(3)
}

/// Y* of the sphere on a rigid wall (physics.md §1).
fn y_eff() -> f64 {
    E_MOD / (1.0 - NU * NU)
}

/// G* of the sphere on a rigid wall (physics.md §1).
fn g_eff() -> f64 {
    E_MOD / (2.0 * (2.0 - NU) * (1.0 + NU))
}

/// Hooke's stiffness on a rigid wall (physics.md §3) [N/m].
fn hooke_k() -> f64 {
    let sy = R.sqrt() * y_eff();
    16.0 / 15.0 * sy * (15.0 * mass() * V_C * V_C / (16.0 * sy)).powf(0.2)
}

/// Static Hertz overlap under gravity, δ = (3 m g / (4 Y* √R))^{2/3} [m].
fn hertz_overlap() -> f64 {
    (3.0 * mass() * G / (4.0 * y_eff() * R.sqrt())).powf(2.0 / 3.0)
}

/// The velocities the forces see, as a contact choice.
fn choice(velocity: ContactVelocity, normal: NormalChoice, friction: bool) -> ContactChoice {
    ContactChoice {
        velocity,
        normal,
        tangential: if friction {
            TangentialChoice::History
        } else {
            TangentialChoice::None
        },
        ..Default::default()
    }
}

/// A stability case: its set-up at step `dt`, the force on the particle that its mode moves
/// [N] (zero at rest) and the amplitude m ω v₀ of the elastic force of the initial velocity
/// perturbation v₀ [N], the mode's ω [rad/s] and damping ratio ζ.
struct Case {
    name: &'static str,
    build: Box<dyn Fn(f64, ContactVelocity) -> Simulation>,
    watch: Box<dyn Fn(&Simulation) -> f64>,
    scale: f64,
    omega: f64,
    zeta: f64,
}

/// Largest force of the perturbation over a run at `dt`, over its scale m ω v₀ (infinite: it
/// blew up). A decaying perturbation stays below 1 + 2ζ (elastic plus damping force of the
/// start), whatever the round-off floor it decays to; a growing mode (the forces see it most:
/// the period-two mode moves the force far more than the velocity) passes [`GROWN`] within
/// the run unless its growth per step is below ~1e-3.
fn growth(case: &Case, velocity: ContactVelocity, dt: f64) -> f64 {
    let mut sim = (case.build)(dt, velocity);
    let mut peak = 0.0f64;
    for _ in 0..STEPS {
        if sim.step().is_err() {
            // the growth has blown the particle away
            return f64::INFINITY;
        }
        peak = peak.max((case.watch)(&sim).abs() / case.scale);
        if peak > GROWN {
            break;
        }
    }
    peak
}

/// Growth that counts as unstable, in units of the perturbation's force (above the 1 + 2ζ < 2.7
/// of a decaying one, and small enough for the contacts to stay linear: closed and sticking).
const GROWN: f64 = 4.0;

/// A sphere resting on a rigid floor under gravity, with a vertical velocity perturbation
/// `v0` [m/s] and a horizontal velocity `vx` [m/s].
fn on_floor(
    mat: &MaterialTable,
    choice: ContactChoice,
    overlap: f64,
    vx: f64,
    v0: f64,
    dt: f64,
) -> Simulation {
    let (mut p, walls) = sphere_on_floor(mat, R, overlap, vx, true);
    p.velocity[0].z = v0;
    let cfg = SimulationConfig {
        time_step: dt,
        gravity: Vector3::new(0.0, 0.0, -G),
        // a skin that a sliding sphere does not cross within a run
        skin: Some(4.0 * R),
        max_radius: None,
    };
    Simulation::build(cfg, choice, mat.clone(), p, walls).unwrap()
}

/// One Hooke contact of restitution `e`, frictionless: its normal mode.
fn hooke_normal(e: f64) -> Case {
    let k = hooke_k();
    let omega = (k / mass()).sqrt();
    let overlap = mass() * G / k;
    let v0 = 0.05 * overlap * omega;
    let normal = NormalChoice::Hooke {
        characteristic_velocity: V_C,
    };
    Case {
        name: "Hooke normal",
        build: Box::new(move |dt, v| {
            let mat = single_material(E_MOD, NU, RHO, e, 0.0);
            on_floor(&mat, choice(v, normal, false), overlap, 0.0, v0, dt)
        }),
        watch: Box::new(|s| s.particles().force[0].z),
        scale: mass() * omega * v0,
        omega,
        zeta: zeta(e),
    }
}

/// One Hertz contact of restitution `e` at its static overlap, frictionless (`mu` = 0) or
/// sliding at 3 m/s with friction `mu` (it still slides after the run: 3000 steps near the
/// bound last 0.8 s, the slip falls by 3.5 μ g per second): its normal mode.
fn hertz_normal(e: f64, mu: f64) -> Case {
    let overlap = hertz_overlap();
    let k = 2.0 * y_eff() * (R * overlap).sqrt();
    let omega = (k / mass()).sqrt();
    let v0 = 0.01 * overlap * omega;
    Case {
        name: if mu > 0.0 {
            "Hertz normal, sliding"
        } else {
            "Hertz normal"
        },
        build: Box::new(move |dt, v| {
            let mat = single_material(E_MOD, NU, RHO, e, mu);
            let c = choice(v, NormalChoice::Hertz, mu > 0.0);
            let vx = if mu > 0.0 { 3.0 } else { 0.0 };
            on_floor(&mat, c, overlap, vx, v0, dt)
        }),
        watch: Box::new(|s| s.particles().force[0].z),
        scale: mass() * omega * v0,
        omega,
        zeta: (5.0f64 / 6.0).sqrt() * zeta(e),
    }
}

/// The sticking tangential spring of a Hertz–Mindlin contact of restitution `e` (μ = 1),
/// coupled to the rotation: ω_t² = k_t (1/m + l²/I), l = R − δ/2, and ζ_t = γ_t / (2 √(k_t m_t))
/// with γ_t = 2 √(5/6) ζ √(k_t m) (physics.md §2, §6b).
fn tangential(e: f64) -> Case {
    let overlap = hertz_overlap();
    let (m, l) = (mass(), R - 0.5 * overlap);
    let inertia = 0.4 * m * R * R;
    let k_t = 8.0 * g_eff() * (R * overlap).sqrt();
    let m_t = 1.0 / (1.0 / m + l * l / inertia);
    let omega = (k_t / m_t).sqrt();
    let gamma_t = 2.0 * (5.0f64 / 6.0).sqrt() * zeta(e) * (k_t * m).sqrt();
    // a slip speed whose spring force stays far below μ m g
    let v0 = 0.1 * G / omega;
    Case {
        name: "tangential, sticking",
        build: Box::new(move |dt, v| {
            let mat = single_material(E_MOD, NU, RHO, e, 1.0);
            on_floor(
                &mat,
                choice(v, NormalChoice::Hertz, true),
                overlap,
                v0,
                0.0,
                dt,
            )
        }),
        watch: Box::new(|s| s.particles().force[0].x),
        scale: m_t * omega * v0,
        omega,
        zeta: gamma_t / (2.0 * (k_t * m_t).sqrt()),
    }
}

/// A frictionless sphere pressed, without gravity, by `n` rigid planes below and `n` above,
/// their normals ±(sin θ cos φ_k, sin θ sin φ_k, cos θ), φ_k = 2πk/n, θ = 10° (0 for one pair),
/// each `overlap` deep (Hooke of restitution `e`): its vertical mode has the stiffness a k,
/// a = 2 n cos² θ.
fn pressed(e: f64, n: usize) -> Case {
    let k = hooke_k();
    let tilt = if n == 1 { 0.0 } else { 10f64.to_radians() };
    let a = 2.0 * n as f64 * tilt.cos().powi(2);
    let omega = (a * k / mass()).sqrt();
    let overlap = 1e-3 * R;
    let v0 = 0.05 * overlap * omega;
    let normal = NormalChoice::Hooke {
        characteristic_velocity: V_C,
    };
    Case {
        name: "pressed by several contacts",
        build: Box::new(move |dt, v| {
            let mat = single_material(E_MOD, NU, RHO, e, 0.0);
            let mut p = Particles::default();
            p.push(
                Vector3::zeros(),
                Vector3::new(0.0, 0.0, v0),
                R,
                MaterialId(0),
                &mat,
            );
            let mut walls = WallSet::default();
            for side in [1.0, -1.0] {
                for j in 0..n {
                    let phi = 2.0 * PI * j as f64 / n as f64;
                    let normal = [
                        side * tilt.sin() * phi.cos(),
                        side * tilt.sin() * phi.sin(),
                        side * tilt.cos(),
                    ];
                    let point = [
                        -normal[0] * (R - overlap),
                        -normal[1] * (R - overlap),
                        -normal[2] * (R - overlap),
                    ];
                    walls.push(plane(&format!("p{side}{j}"), point, normal, 0, true));
                }
            }
            let cfg = SimulationConfig {
                time_step: dt,
                gravity: Vector3::zeros(),
                skin: Some(0.1 * R),
                max_radius: None,
            };
            Simulation::build(cfg, choice(v, normal, false), mat, p, walls).unwrap()
        }),
        watch: Box::new(|s| s.particles().force[0].z),
        scale: mass() * omega * v0,
        omega,
        zeta: a.sqrt() * zeta(e),
    }
}

/// The bound ω Δt of velocity Verlet with the lagged damping velocity, 2 (√(1 + ζ²) − ζ)
/// (physics.md §6b; LIGGGHTS, and tephra's `ContactVelocity::Lagged`), for the normal and the
/// tangential (rectangle-rule) spring alike.
fn lagged_bound(zeta: f64) -> f64 {
    2.0 * ((1.0 + zeta * zeta).sqrt() - zeta)
}

/// Checks that `case` decays at 0.97 × `bound` / ω and grows at 1.03 ×.
fn both_sides(case: &Case, velocity: ContactVelocity, bound: f64) {
    let dt = bound / case.omega;
    let below = growth(case, velocity, 0.97 * dt);
    let above = growth(case, velocity, 1.03 * dt);
    assert!(
        below < GROWN && above > GROWN,
        "{} ({velocity:?}, ζ = {:.4}): bound ω Δt = {bound:.4}: growth {below:.3e} below, {above:.3e} above",
        case.name,
        case.zeta
    );
}

#[test]
fn lagged_hooke_contact_is_stable_to_the_velocity_verlet_bound() {
    for e in [0.1, 0.5, 0.9] {
        let case = hooke_normal(e);
        // the library's bound (for the blow-up diagnosis) is the formula of physics.md §6b
        let (k, m) = (hooke_k(), mass());
        let c = 2.0 * case.zeta * (k * m).sqrt();
        let step = tephra_dem::diagnostics::lagged_critical_step(k, m, c);
        assert!((step * case.omega / lagged_bound(case.zeta) - 1.0).abs() < 1e-12);
        both_sides(&case, ContactVelocity::Lagged, lagged_bound(case.zeta));
    }
}

#[test]
fn lagged_hertz_contact_is_stable_to_the_velocity_verlet_bound() {
    for (e, mu) in [(0.1, 0.0), (0.9, 0.0), (0.1, 0.1)] {
        let case = hertz_normal(e, mu);
        both_sides(&case, ContactVelocity::Lagged, lagged_bound(case.zeta));
    }
}

#[test]
fn lagged_tangential_spring_is_stable_to_the_velocity_verlet_bound() {
    for e in [0.1, 0.9] {
        let case = tangential(e);
        both_sides(&case, ContactVelocity::Lagged, lagged_bound(case.zeta));
    }
}

#[test]
fn lagged_pressed_sphere_is_stable_to_the_bound_of_its_stiffest_mode() {
    for n in [1, 3] {
        let case = pressed(0.1, n);
        both_sides(&case, ContactVelocity::Lagged, lagged_bound(case.zeta));
    }
}

/// The predicted scheme's bounds from `docs/stability/amplification.txt` (a) and (b):
/// Hooke normal at e = 0.1 (ζ = 0.5912) 0.7324; tangential sticking at e = 0.1 (its ζ_t here,
/// with l = R − δ/2, differs from the table's 1.0096 by 1e-5) 0.4953, at e = 0.9 0.8228.
#[test]
fn predicted_bounds_are_the_smaller_ones_of_the_matrices() {
    both_sides(&hooke_normal(0.1), ContactVelocity::Predicted, 0.7324);
    both_sides(&tangential(0.1), ContactVelocity::Predicted, 0.4953);
    both_sides(&tangential(0.9), ContactVelocity::Predicted, 0.8228);
}

/// Bisects the step between decay and growth for every case and prints ω Δt against the
/// matrix bound (the table of docs/stability.md; run with `--ignored --nocapture`).
#[test]
#[ignore]
fn measured_bounds_match_the_matrices() {
    let cases = [
        hooke_normal(0.1),
        hooke_normal(0.5),
        hooke_normal(0.9),
        hertz_normal(0.1, 0.0),
        hertz_normal(0.9, 0.0),
        hertz_normal(0.1, 0.1),
        tangential(0.1),
        tangential(0.5),
        tangential(0.9),
        pressed(0.1, 1),
        pressed(0.1, 3),
        pressed(0.9, 3),
    ];
    for case in &cases {
        for velocity in [ContactVelocity::Lagged, ContactVelocity::Predicted] {
            let (mut lo, mut hi) = (0.05 / case.omega, 2.5 / case.omega);
            if growth(case, velocity, lo) > GROWN {
                println!("{} {velocity:?}: grows at ω Δt = 0.05", case.name);
                continue;
            }
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if growth(case, velocity, mid) > GROWN {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            println!(
                "{:30} ζ = {:.4} {velocity:?}: measured ω Δt = {:.4} (lagged formula {:.4})",
                case.name,
                case.zeta,
                lo * case.omega,
                lagged_bound(case.zeta)
            );
        }
    }
}

/// A CI-sized version of the thesis scene (physics.md §12): sand spheres (r = 20 mm, Y =
/// 66.3 GPa, ν = 0.15, ρ = 2700) in an aluminium box (Y = 69 GPa, ν = 0.334) 0.2 m wide,
/// `layers` layers of 4 × 4 spheres 50 mm apart falling at 8 m/s onto the floor, restitution
/// 0.1 sand–sand and sand–wall, friction 0.7 and 0.6, Δt = 1e-5 s (0.47 T_R). Returns the
/// simulation and the weight of the bed [N].
fn thesis_bed(velocity: ContactVelocity, layers: usize) -> (Simulation, f64) {
    let mut mat = MaterialTable::new(vec![
        Material::new(66.3e9, 0.15, 2700.0).unwrap(),
        Material::new(69e9, 0.334, 2700.0).unwrap(),
    ]);
    let (sand, aluminium) = (MaterialId(0), MaterialId(1));
    for (a, b, e, mu) in [
        (sand, sand, 0.1, 0.7),
        (sand, aluminium, 0.1, 0.6),
        (aluminium, aluminium, 0.3, 0.6),
    ] {
        mat.set_pair(a, b, PairProperties::new(e, mu)).unwrap();
    }
    let (r, side) = (0.02, 0.2);
    let mut rng = Rng(3);
    let mut p = Particles::default();
    for k in 0..layers {
        for a in 0..4 {
            for b in 0..4 {
                let jitter = Vector3::new(rng.next() - 0.5, rng.next() - 0.5, 0.0) * 0.008;
                let x = Vector3::new(
                    0.025 + 0.05 * a as f64,
                    0.025 + 0.05 * b as f64,
                    0.06 + 0.05 * k as f64,
                ) + jitter;
                p.push(x, Vector3::new(0.0, 0.0, -8.0), r, sand, &mat);
            }
        }
    }
    let weight = 9.81 * (0..p.len()).map(|k| p.mass(k)).sum::<f64>();
    let mut walls = WallSet::default();
    walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 1, false));
    walls.push(plane("x_min", [0.0; 3], [1.0, 0.0, 0.0], 1, false));
    walls.push(plane("x_max", [side, 0.0, 0.0], [-1.0, 0.0, 0.0], 1, false));
    walls.push(plane("y_min", [0.0; 3], [0.0, 1.0, 0.0], 1, false));
    walls.push(plane("y_max", [0.0, side, 0.0], [0.0, -1.0, 0.0], 1, false));
    let cfg = SimulationConfig {
        time_step: 1e-5,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        skin: None,
        max_radius: None,
    };
    let choice = ContactChoice {
        velocity,
        ..Default::default()
    };
    (
        Simulation::build(cfg, choice, mat, p, walls).unwrap(),
        weight,
    )
}

/// What the end of a thesis-bed run shows: the largest speed [m/s], the largest step-to-step
/// change of any wall's force over the last `watch` steps, over the weight, and the balance
/// error of the last `watch` steps: (−Σ wall impulse_z − weight × time − ΔP_z) / (weight × time).
fn settle(sim: &mut Simulation, weight: f64, steps: u64, watch: u64) -> (f64, f64, f64) {
    sim.run_steps(steps - watch).unwrap();
    let momentum_z = |s: &Simulation| {
        let p = s.particles();
        (0..p.len())
            .map(|k| p.mass(k) * p.velocity[k].z)
            .sum::<f64>()
    };
    let impulse_z = |s: &Simulation| s.walls().walls.iter().map(|w| w.impulse.z).sum::<f64>();
    let (p0, i0, t0) = (momentum_z(sim), impulse_z(sim), sim.time());
    let forces =
        |s: &Simulation| -> Vec<Vector3<f64>> { s.walls().walls.iter().map(|w| w.force).collect() };
    let mut last = forces(sim);
    let mut ringing = 0.0f64;
    for _ in 0..watch {
        sim.step().unwrap();
        let now = forces(sim);
        for (a, b) in now.iter().zip(&last) {
            ringing = ringing.max((a - b).norm() / weight);
        }
        last = now;
    }
    let span = sim.time() - t0;
    let supported = -(impulse_z(sim) - i0);
    let balance = (supported - weight * span - (momentum_z(sim) - p0)) / (weight * span);
    let p = sim.particles();
    let speed = p.velocity.iter().map(|v| v.norm()).fold(0.0, f64::max);
    (speed, ringing, balance)
}

/// The CI-sized thesis bed (8 layers, 128 spheres) at Δt = 1e-5 s runs to rest with the default
/// lagged velocities: after 0.9 s the largest speed is 0.0193 m/s (one sphere rolling on the
/// floor, which no rolling resistance stops; the same value from 0.8 s to 1.2 s), every wall's
/// force changes from step to step by 2.6e-8 of the weight (item 4 asks below 1e-3), and the
/// walls' vertical impulses over the last 1000 steps equal weight × time + momentum change to
/// 5e-12 (the impulse ledger's round-off; the issue asks 0.1 %). Limits: speed 0.03 m/s (1.5 ×
/// the rolling sphere's), ringing 1e-3 W, balance 1e-9 (as `settled_bed.rs`).
#[test]
fn thesis_bed_settles_without_ringing_at_the_thesis_step() {
    let (mut sim, weight) = thesis_bed(ContactVelocity::Lagged, 8);
    let (speed, ringing, balance) = settle(&mut sim, weight, 90_000, 1000);
    println!("speed {speed:.3e} m/s, ringing {ringing:.3e} W, balance {balance:.3e}");
    assert!(speed < 0.03, "largest speed {speed} m/s");
    assert!(ringing < 1e-3, "wall force changes by {ringing} W per step");
    assert!(balance.abs() < 1e-9, "balance {balance}");
}

/// The same bed with the predicted velocities blows up at the first impacts (before 0.05 s;
/// 15 layers: step 1752), as the thesis scene did at its first floor impacts: the tangential
/// mode of a 9.6 m/s impact on the floor reaches ω_t Δt = 0.77, above the predicted bound
/// 0.495 and below the lagged 0.823 (docs/stability.md §4).
#[test]
fn thesis_bed_blows_up_with_predicted_velocities() {
    let (mut sim, _) = thesis_bed(ContactVelocity::Predicted, 8);
    assert!(sim.run_steps(5000).is_err(), "no blow-up by 0.05 s");
}

/// The thesis bed of 15 layers (240 spheres) to 1.2 s, every 0.2 s, with both contact
/// velocities (docs/stability.md §6; `--ignored --nocapture`).
#[test]
#[ignore]
fn thesis_bed_study() {
    for layers in [8, 15] {
        for velocity in [ContactVelocity::Lagged, ContactVelocity::Predicted] {
            let (mut sim, weight) = thesis_bed(velocity, layers);
            for _ in 0..6 {
                match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    settle(&mut sim, weight, 20_000, 1000)
                })) {
                    Ok((speed, ringing, balance)) => println!(
                        "{layers} layers {velocity:?} t = {:.2}: speed {speed:.3e} m/s, ringing {ringing:.3e} W, balance {balance:.3e}",
                        sim.time()
                    ),
                    Err(_) => {
                        println!("{layers} layers {velocity:?}: blew up before t = {:.2}", sim.time() + 0.2);
                        break;
                    }
                }
            }
        }
    }
}
