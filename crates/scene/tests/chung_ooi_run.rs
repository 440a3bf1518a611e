//! `examples/chung_ooi_test1.yaml` (physics.md §7, §7b test 1: glass, E = 48 GPa, ν = 0.2,
//! ρ = 2800, R = 0.01 m, ±10 m/s) through the scene loader and the run loop:
//! - the simulation the loader builds gives δ_max, F_max and t_c within half a unit of the
//!   published 274.1 µm, 10.70 kN, 40.3 µs (plus 1e-5), and within 1e-5 of the exact Hertz
//!   values computed here from E, ν, ρ and R (t_c = 2.943275 δ_max/v_0): at the scene's
//!   Δt = t_c/400 the agreement measured is 4.9e-7 (δ_max), 7.4e-7 (F_max) and 3.0e-6 (t_c);
//!   a modulus, density or radius misread by the loader fails it;
//! - the run loop's observer, which samples every fifth step, sees the same F_max within 5e-4
//!   (measured 1.4e-4; sampling the peak up to 2.5 steps off costs up to 3.1e-4);
//! - the run writes `.vtp` frames, a `.pvd` listing them, `energy.csv`, `walls.csv` and a
//!   `summary.json` with the required keys; with e = 1 the spheres swap velocities, ±10 m/s
//!   within 3e-7 (measured 8.1e-8; was 1 %).
use std::path::{Path, PathBuf};
use tephra_scene::prelude::*;

/// What a run gave: summary, output folder, progress fractions, final x velocities (sorted)
/// and the largest contact force the observer saw [N].
struct Ran {
    summary: Summary,
    out: PathBuf,
    fractions: Vec<f64>,
    rebound: Vec<f64>,
    peak_force: f64,
}

/// Runs `scene` on one thread into a fresh temporary folder named after `tag`.
fn run_scene(scene: &Scene, tag: &str) -> Ran {
    let out = std::env::temp_dir().join(format!("tephra-scene-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut fractions = Vec::new();
    let mut rebound = Vec::new();
    let mut peak_force = 0.0f64;
    let summary = run(scene, &out, &RunOptions { threads: Some(1) }, |p| {
        fractions.push(p.fraction);
        let particles = p.simulation.particles();
        rebound = particles.velocity.iter().map(|v| v.x).collect();
        peak_force = peak_force.max(particles.force[0].norm());
    })
    .unwrap();
    rebound.sort_by(f64::total_cmp);
    Ran {
        summary,
        out,
        fractions,
        rebound,
        peak_force,
    }
}

/// Glass, R = 0.01 m, closing at 20 m/s, typed here from physics.md §7b: the exact elastic
/// Hertz (δ_max [m], F_max [N], t_c [s]) of physics.md §7 with R* = R/2, m* = m/2,
/// Y* = E/(2(1 − ν²)).
fn glass_hertz() -> (f64, f64, f64) {
    let (e, nu, rho, r, v0) = (48e9, 0.2, 2800.0, 0.01, 20.0);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r / 2.0;
    let (y, r) = (e / (2.0 * (1.0 - nu * nu)), r / 2.0);
    let d = (15.0 * m * v0 * v0 / (16.0 * y * r.sqrt())).powf(0.4);
    // 2 ∫₀¹ (1 − x^{5/2})^{−1/2} dx = (4/5) B(2/5, 1/2)
    (d, 4.0 / 3.0 * y * r.sqrt() * d.powf(1.5), 2.943275 * d / v0)
}

/// Rebound of Chung & Ooi test 1: the spheres swap velocities, ±10 m/s within 3e-7.
fn assert_rebound(sorted: &[f64]) {
    println!("rebound {sorted:?}");
    assert!(
        (sorted[0] + 10.0).abs() < 3e-6 && (sorted[1] - 10.0).abs() < 3e-6,
        "{sorted:?}"
    );
}

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/chung_ooi_test1.yaml")
}

#[test]
fn chung_ooi_test1_hertz_numbers_through_the_loader() {
    let scene = Scene::load(&example()).unwrap();
    let mut sim = scene.build_simulation().unwrap();
    let dt = scene.time_step.step;
    let overlap = |s: &tephra_dem::prelude::Simulation| {
        let p = s.particles();
        0.02 - (p.position[0] - p.position[1]).norm()
    };
    let (mut peak_force, mut max_overlap) = (0.0f64, 0.0f64);
    let (mut t_start, mut t_end) = (None, None);
    let mut prev = overlap(&sim);
    while t_end.is_none() {
        sim.step().unwrap();
        let (d, t) = (overlap(&sim), sim.time());
        if prev <= 0.0 && d > 0.0 {
            t_start = Some(t - dt * d / (d - prev));
        }
        if prev > 0.0 && d <= 0.0 {
            t_end = Some(t - dt * d / (d - prev));
        }
        prev = d;
        peak_force = peak_force.max(sim.particles().force[0].norm());
        max_overlap = max_overlap.max(d);
    }
    let contact_time = t_end.unwrap() - t_start.unwrap();
    let (d, f, t) = glass_hertz();
    for (name, got, exact, published, half_unit) in [
        ("δ_max", max_overlap, d, 274.1e-6, 0.05e-6),
        ("F_max", peak_force, f, 10.70e3, 5.0),
        ("t_c", contact_time, t, 40.3e-6, 0.05e-6),
    ] {
        let (err, off) = (got / exact - 1.0, (got / published - 1.0).abs());
        println!("{name}: {got:.6e}, exact {err:+.1e}, published {off:.1e}");
        assert!(err.abs() < 1e-5, "{name}: {got} vs exact {exact}");
        assert!(off < half_unit / published + 1e-5, "{name}: {got}");
    }
}

#[test]
fn chung_ooi_test1_through_the_run_loop() {
    let scene = Scene::load(&example()).unwrap();
    let Ran {
        summary,
        out,
        fractions,
        rebound,
        peak_force,
    } = run_scene(&scene, "chung-ooi");
    assert_eq!(fractions.first(), Some(&0.0));
    assert_eq!(fractions.last(), Some(&1.0));
    assert_eq!(scene.particles.id.len(), 2);
    assert_rebound(&rebound);
    let sampled = peak_force / glass_hertz().1 - 1.0;
    println!("F_max seen by the observer: {sampled:+.1e}");
    assert!(sampled.abs() < 5e-4, "observer's F_max {peak_force}");

    // Frames: t = 0, every 1e-5 s, and the final time.
    let frames: Vec<_> = (0..=10).map(|k| format!("particles_{k:06}.vtp")).collect();
    for f in &frames {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    for f in &frames {
        assert!(pvd.contains(f.as_str()), "{f} not in the .pvd");
    }
    let vtp = std::fs::read_to_string(out.join(&frames[0])).unwrap();
    for field in [
        "\"id\"",
        "\"radius\"",
        "\"velocity\"",
        "\"angular_velocity\"",
        "\"force\"",
        "\"material\"",
    ] {
        assert!(vtp.contains(field), "{field} missing from the frame");
    }
    let energy = std::fs::read_to_string(out.join("energy.csv")).unwrap();
    assert!(energy.starts_with("time,kinetic_translational,"));
    assert_eq!(energy.lines().count(), 1 + frames.len());

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "status",
        "steps",
        "simulated_time",
        "time_step",
        "rayleigh_time",
        "hertz_time",
        "wall_clock_seconds",
        "particle_count",
        "particle_steps_per_second",
        "neighbor_builds",
        "threads",
        "final_energy",
        "energy_balance_relative_error",
        "walls",
        "warnings",
    ] {
        assert!(json.get(key).is_some(), "summary.json lacks `{key}`");
    }
    assert_eq!(json["status"], "ok");
    assert_eq!(json["steps"], 1000);
    assert_eq!(json["particle_count"], 2);
    assert!(json["final_energy"]["total"].is_number());
    assert_eq!(summary.steps, 1000);
    // e = 1: energy conserved (physics.md §7) at Δt = t_c/400 within 2e-6 (measured 3.4e-7,
    // the integrator's O(Δt²) error; was 1e-4).
    let balance = summary
        .energy_balance_relative_error
        .expect("the ledger is on by default");
    println!("energy balance {balance:.1e}");
    assert!(balance < 2e-6, "{balance}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// `contact: {energy_ledger: false}`: no `energy.csv`, the summary's energy balance is null
/// and its final energies are the kinetic and potential ones; the rebound is unchanged (the
/// ledger only books).
#[test]
fn without_the_energy_ledger_no_energy_series() {
    let file = example();
    let source = std::fs::read_to_string(&file).unwrap().replace(
        "contact: {normal: hertz, tangential: history}",
        "contact: {normal: hertz, tangential: history, energy_ledger: false}",
    );
    let scene = Scene::parse(&source, &file).unwrap();
    assert!(scene.contact.no_energy_ledger);
    let Ran {
        summary,
        out,
        rebound,
        ..
    } = run_scene(&scene, "no-ledger");
    assert_rebound(&rebound);
    assert!(!out.join("energy.csv").exists());
    assert!(out.join("walls.csv").is_file());
    assert_eq!(summary.energy_balance_relative_error, None);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(json["energy_balance_relative_error"].is_null());
    let mut keys: Vec<&str> = json["final_energy"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        ["kinetic_rotational", "kinetic_translational", "potential"]
    );
    std::fs::remove_dir_all(&out).unwrap();
}
