//! A sphere resting on a rigid plane under gravity, pushed sideways below the sticking limit,
//! oscillates on its Mindlin spring (physics.md §2, k_t = 8 G* √(R δ)). With the sphere free to
//! roll, the contact point moves with the effective mass m I / (I + m R²) = (2/7) m, so the
//! period is T = 2π √(2 m / (7 k_t)) at the static overlap δ = (3 m g / (4 Y* √R))^{2/3}
//! (Hertz, §2). Without tangential damping (`no_tangential_damping`, LIGGGHTS
//! `tangential_damping off`) the oscillation keeps its amplitude; with it (γ_t = 2 √(5/6) ζ
//! √(k_t m), ζ = −ln e / √(π² + ln² e), §2) each period shrinks it by exp(−2π ζ_t / √(1 − ζ_t²)),
//! ζ_t = γ_t / (2 √(k_t · 2m/7)) the damping ratio of the rolling oscillator.
//! Tolerances, from the agreement measured at Δt = T/400: period 2e-4 (measured 4.1e-5;
//! leapfrog's own (ωΔt)²/24 is 1e-5), amplitude kept within 5e-4 over ten periods (measured
//! 1.2e-4, undamped), decay per period within 5e-3 (measured 2.2e-3, the time integration of
//! the damping force, damped). The spring integrates the end-of-step velocities with the
//! trapezoidal rule; the rectangle rule (ξ += v Δt) damps it numerically by ζ = ω Δt / 4,
//! which lost 21 % of the amplitude in this test at Δt = T/400.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

/// Runs until `half_periods` zero crossings of the contact point's tangential velocity;
/// returns the analytic period [s], the measured one, the peak speeds between crossings and
/// the analytic damping ratio of the oscillator.
fn oscillate(no_tangential_damping: bool, half_periods: usize) -> (f64, f64, Vec<f64>, f64) {
    let (r, rho, e_mod, nu, g): (f64, f64, f64, f64, f64) = (0.005, 2500.0, 1e8, 0.3, 9.81);
    let e: f64 = 0.5;
    let mat = single_material(e_mod, nu, rho, e, 0.5);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    // rigid plane: Y* and G* of the sphere alone
    let y_eff = e_mod / (1.0 - nu * nu);
    let g_eff = e_mod / (2.0 * (1.0 + nu)) / (2.0 - nu);
    let overlap = (3.0 * m * g / (4.0 * y_eff * r.sqrt())).powf(2.0 / 3.0);
    let k_t = 8.0 * g_eff * (r * overlap).sqrt();
    let period = 2.0 * std::f64::consts::PI * (2.0 * m / (7.0 * k_t)).sqrt();
    let zeta = -e.ln() / (std::f64::consts::PI.powi(2) + e.ln().powi(2)).sqrt();
    let gamma_t = 2.0 * (5.0f64 / 6.0).sqrt() * zeta * (k_t * m).sqrt();
    let zeta_t = if no_tangential_damping {
        0.0
    } else {
        gamma_t / (2.0 * (k_t * 2.0 * m / 7.0).sqrt())
    };
    // a contact-point speed whose spring force stays far below μ m g
    let v0 = 0.05 * 0.5 * g * period / (2.0 * std::f64::consts::PI);
    let (p, walls) = sphere_on_floor(&mat, r, overlap, v0, true);
    let cfg = SimulationConfig {
        time_step: period / 400.0,
        gravity: Vector3::new(0.0, 0.0, -g),
        skin: Some(0.1 * r),
        max_radius: None,
    };
    // the accurate (predicted) contact velocities, whose damping is centred in time; the
    // tolerances are their agreement (docs/stability.md)
    let choice = ContactChoice {
        no_tangential_damping,
        velocity: ContactVelocity::Predicted,
        ..Default::default()
    };
    let mut sim = Simulation::build(cfg, choice, mat, p, walls).unwrap();
    // contact-point velocity along x: v_x + (ω × c)_x with c = −R ẑ, i.e. v_x − R ω_y
    let slip = |s: &Simulation| {
        let p = s.particles();
        p.velocity[0].x - r * p.angular_velocity[0].y
    };
    let (mut crossings, mut peaks) = (Vec::new(), Vec::new());
    let (mut last, mut peak) = (slip(&sim), 0.0f64);
    while crossings.len() < half_periods + 1 {
        sim.step().unwrap();
        let now = slip(&sim);
        peak = peak.max(now.abs());
        if last.signum() != now.signum() && last != 0.0 {
            // linear interpolation of the crossing time
            crossings.push(sim.time() - cfg.time_step * now / (now - last));
            peaks.push(peak);
            peak = 0.0;
        }
        last = now;
        assert!(sim.time() < 50.0 * period, "no oscillation");
    }
    let measured = (crossings[half_periods] - crossings[0]) * 2.0 / half_periods as f64;
    (period, measured, peaks, zeta_t)
}

#[test]
fn undamped_tangential_spring_oscillates_at_the_rolling_frequency() {
    let (period, measured, peaks, _) = oscillate(true, 20);
    let kept = peaks[20] / peaks[1];
    let err = (measured - period).abs() / period;
    println!(
        "period {measured:.9e} s (analytic {period:.9e} s, {err:.1e}), amplitude ratio {kept:.8}"
    );
    assert!(err < 2e-4);
    assert!((kept - 1.0).abs() < 5e-4);
}

#[test]
fn damped_tangential_spring_decays_at_its_damping_ratio() {
    let (_, _, peaks, zeta_t) = oscillate(false, 4);
    let decay = peaks[3] / peaks[1];
    let expected = (-2.0 * std::f64::consts::PI * zeta_t / (1.0 - zeta_t * zeta_t).sqrt()).exp();
    let err = (decay - expected).abs() / expected;
    println!("decay per period {decay:.8} (analytic {expected:.8}, {err:.1e}, ζ_t = {zeta_t:.4})");
    assert!(err < 5e-3);
}
