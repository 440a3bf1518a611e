//! Suddenly applied pressure on the clamped plate of physics.md §11 ("a suddenly applied
//! constant pressure gives a peak deflection of about 2× the static one (undamped)"), TET10
//! 8 × 8 × 1 mesh, implicit Newmark with Δt = T₁/200:
//! - the load-weighted deflection fᵀu (all modal contributions positive) peaks at 1.955× its
//!   static value, not 2×: mode 1 carries 0.974 of fᵀu_static, and the higher modes do not
//!   peak in phase with it. The Newmark peak is checked against modal superposition (mode
//!   acceleration: fᵀu(t) = fᵀu_s − Σ_i (φ_iᵀf)²/ω_i² cos ω_i t, 6 modes) within 1e-3
//!   (measured 1.7e-4, the error sources below);
//! - the centre deflection peaks at 2.086× static, 4.3 % above 2: mode 1 alone carries
//!   1.045 of the static centre deflection and the (1,3)/(3,1)/(3,3) modes are negative
//!   there, so "about 2×" is the one-mode value. The Newmark peak is checked against the same
//!   modal superposition within 1e-3 (measured 1.4e-4: Newmark's period error on modes 2–6,
//!   (ωΔt)²/12 up to 2e-3, the peak's sampling at Δt = T₁/200, and the truncated modes'
//!   dynamic part).
//! - explicit central difference (HRZ lumped mass, Δt = 0.9 Δt_crit) and Newmark
//!   (consistent mass) centre histories agree over the first period within 0.4 % of the peak
//!   (measured 0.20 %): the residual comes from the different mass matrices (slightly
//!   different f₁, hence a phase drift) and Newmark's period elongation (ωΔt)²/12 ≈ 1e-4.
//!
//! Consistency checks, named as such: the modal reference is built from tephra's own modes
//! (checked against CalculiX in `calculix_plate.rs`), and the explicit–implicit comparison
//! sets tephra's two integrators against each other. Each integrator's law is checked
//! independently against its closed form in `newmark_amplification.rs` and
//! `central_difference_damping.rs`.

mod common;

use common::*;
use tephra_fem::prelude::*;

#[test]
fn newmark_peak_is_twice_static_and_explicit_agrees() {
    let (model, f) = clamped_plate(ElementKind::Tet10, 8, 1);
    let probe = model.locate([A / 2.0, A / 2.0, H / 2.0]).unwrap();
    let w = |u: &[f64]| -probe.value(u)[2];
    let w_static = w(&solve_static(&model, &f).unwrap());
    let modes = natural_frequencies(&model, 6, 1e-8).unwrap();
    let f1 = modes.frequencies[0];
    let period = 1.0 / f1;
    // modal superposition: w(t) = w_s − Σ_i c_i cos(ω_i t), c_i the static centre share of
    // mode i, and fᵀu(t) = fᵀu_s − Σ_i g_i cos(ω_i t), g_i = (φ_iᵀf)²/ω_i²
    let share: Vec<(f64, f64, f64)> = modes
        .frequencies
        .iter()
        .zip(&modes.shapes)
        .map(|(fi, phi)| {
            let omega = 2.0 * std::f64::consts::PI * fi;
            let load: f64 = phi.iter().zip(&f).map(|(a, b)| a * b).sum();
            let p = load / (omega * omega);
            let c = w(&phi.iter().map(|v| v * p).collect::<Vec<_>>());
            (omega, c, load * p)
        })
        .collect();
    let zero = vec![0.0; model.dofs().n_dofs()];
    let fu = |u: &[f64]| u.iter().zip(&f).map(|(a, b)| a * b).sum::<f64>(); // work-conjugate deflection fᵀu [J]
    let fu_static = fu(&solve_static(&model, &f).unwrap());
    let modal_peaks = (0..=2000)
        .map(|k| {
            let t = period * k as f64 / 2000.0;
            let (cw, cf) = share.iter().fold((0.0, 0.0), |(a, b), (om, c, g)| {
                (a + c * (om * t).cos(), b + g * (om * t).cos())
            });
            (w_static - cw, fu_static - cf)
        })
        .fold((0.0f64, 0.0f64), |(a, b), (x, y)| (a.max(x), b.max(y)));
    let (modal_peak, modal_fu_peak) = modal_peaks;

    let steps = 200;
    let mut nm =
        Newmark::try_new(&model, period / steps as f64, RayleighDamping::default()).unwrap();
    nm.set_initial_state(&model, &zero, &zero, &f).unwrap();
    let mut implicit = vec![(0.0, 0.0)];
    let (mut peak, mut fu_peak): (f64, f64) = (0.0, 0.0);
    for _ in 0..steps {
        nm.step(&model, &f).unwrap();
        let wi = w(nm.displacement());
        peak = peak.max(wi);
        fu_peak = fu_peak.max(fu(nm.displacement()));
        implicit.push((nm.time(), wi));
    }
    let ratio = peak / w_static;
    let fu_ratio = fu_peak / fu_static;
    println!(
        "f1 = {f1:.1} Hz, mode-1 share of static centre deflection {:.4}; centre peak / static = {ratio:.4} \
         (modal superposition, 6 modes: {:.4}); load-weighted deflection peak / static = {fu_ratio:.4} \
         (mode-1 share {:.4}; modal superposition {:.4}, deviation {:.1e}; centre deviation {:.1e})",
        share[0].1 / w_static,
        modal_peak / w_static,
        share[0].2 / fu_static,
        modal_fu_peak / fu_static,
        fu_peak / modal_fu_peak - 1.0,
        peak / modal_peak - 1.0
    );
    assert!(
        (fu_peak / modal_fu_peak - 1.0).abs() < 1e-3,
        "load-weighted peak {fu_peak} vs modal {modal_fu_peak}"
    );
    assert!(
        (peak / modal_peak - 1.0).abs() < 1e-3,
        "centre peak {peak} vs modal {modal_peak}"
    );

    let dt_crit = critical_time_step(&model);
    let dt = 0.9 * dt_crit;
    let mut cd = CentralDifference::new(&model, dt, RayleighDamping::default());
    cd.set_initial_state(&model, &zero, &zero, &f);
    let mut prev = (0.0, 0.0);
    let mut max_diff: f64 = 0.0;
    let mut k = 1;
    while k < implicit.len() {
        cd.step(&model, &f).unwrap();
        let now = (cd.time(), w(cd.displacement()));
        while k < implicit.len() && implicit[k].0 <= now.0 {
            // linear interpolation of the explicit history at the Newmark sample time
            let s = (implicit[k].0 - prev.0) / (now.0 - prev.0);
            let we = prev.1 + s * (now.1 - prev.1);
            max_diff = max_diff.max((we - implicit[k].1).abs());
            k += 1;
        }
        prev = now;
    }
    println!(
        "explicit: dt_crit = {dt_crit:.3e} s, {} steps; max |w_exp - w_imp| over T1 = {:.2} % of peak",
        (period / dt).ceil(),
        100.0 * max_diff / peak
    );
    assert!(max_diff < 0.004 * peak);
}
