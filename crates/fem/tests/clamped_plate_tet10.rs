//! Clamped square plate, physics.md §11: a = 0.4 m, h = 0.01 m, E = 69 GPa, ν = 0.334,
//! ρ = 2700 kg/m³, all nodes of the four side faces fixed, q = 10 kPa on the top face.
//! - TET10 28 × 28 × 2: the centre deflection equals CalculiX's on the identical mesh
//!   (crates/fem/benches/RESULTS.md: 4.986689e-5 m, measured difference 4e-11 relative) to
//!   half a unit of its 7th printed digit, and lies 1.18 % below the converged 5.046e-5 m
//!   (the mesh's discretisation error, RESULTS.md convergence study: -3.37 %, -1.18 %,
//!   -0.54 % on 16 × 16 × 2, 28 × 28 × 2, 40 × 40 × 4), asserted within [-1.3 %, -1.0 %];
//! - the reaction sum equals q a² to a relative 1e-11 (solve round-off: measured 2.4e-12 in z,
//!   7e-13 of q a² in x);
//! - f_1 on the same mesh in (550.5 Hz, 1.01 × 551 Hz): 551 Hz is physics.md's converged value
//!   to 3 digits, and a conforming mesh with consistent mass bounds f_1 from above
//!   (Rayleigh–Ritz). Measured +0.68 %, as expected from the mesh's 1.18 % excess stiffness
//!   (f ∝ √k: +0.59 %).
//! - TET4 locks (far too stiff), exactly as CalculiX's C3D4 does on the identical meshes
//!   (20 × 20 × 2: 9.115699e-6 m, 40 × 40 × 4: 2.296189e-5 m, RESULTS.md), to half a unit
//!   of ccx's 7th digit.

mod common;

use common::*;
use std::time::Instant;
use tephra_fem::prelude::*;

/// In-plane divisions (28 × 28 cells, a/28) and cells through the thickness.
const N: usize = 28;
const NZ: usize = 2;

#[test]
fn tet10_centre_deflection_reactions_and_frequency() {
    let t = Instant::now();
    let (model, f) = clamped_plate(ElementKind::Tet10, N, NZ);
    let solver = StaticSolver::try_new(&model).unwrap();
    let u = solver.solve(&model, &f);
    let w = centre_deflection(&model, &u);
    let err = w / W_REF - 1.0;
    println!(
        "TET10 {N}x{N}x{NZ}: {} DOFs, w = {w:.5e} m, error {:+.2} % ({:.2?})",
        model.dofs().n_dofs(),
        100.0 * err,
        t.elapsed()
    );
    // CalculiX 2.20, C3D10, identical mesh (RESULTS.md), 7 significant digits
    assert!((w - 4.986689e-5).abs() <= 0.5e-11, "{w} vs ccx 4.986689e-5");
    assert!(
        (-0.013..-0.010).contains(&err),
        "centre deflection error {err}"
    );

    let r = model.reactions(&u, &f);
    let rz: f64 = r.iter().skip(2).step_by(3).sum();
    let rx: f64 = r.iter().step_by(3).sum();
    let total = Q * A * A;
    println!(
        "reaction sum z = {rz:.10} N (q a^2 = {total} N, relative error {:.1e}), x = {rx:.3e} N",
        rz / total - 1.0
    );
    assert!((rz / total - 1.0).abs() < 1e-11);
    assert!(rx.abs() < 1e-11 * total);

    let modes = natural_frequencies_with(&model, solver.factorization(), 1, 1e-10).unwrap();
    let f1 = modes.frequencies[0];
    println!(
        "f1 = {f1:.2} Hz ({} iterations), error {:+.2} % ({:.2?})",
        modes.iterations,
        100.0 * (f1 / F1_REF - 1.0),
        t.elapsed()
    );
    assert!(f1 > F1_REF - 0.5 && f1 < 1.01 * F1_REF, "f1 = {f1}");
}

#[test]
fn tet4_locks_in_bending_as_calculix_does() {
    // CalculiX 2.20, C3D4, identical meshes (RESULTS.md), 7 significant digits
    for (n, nz, ccx) in [(20, 2, 9.115699e-6_f64), (40, 4, 2.296189e-5)] {
        let (model, f) = clamped_plate(ElementKind::Tet4, n, nz);
        let u = solve_static(&model, &f).unwrap();
        let w = centre_deflection(&model, &u);
        println!(
            "TET4 {n}x{n}x{nz}: {} DOFs, w = {w:.7e} m (ccx {ccx:e}), error {:+.1} %",
            model.dofs().n_dofs(),
            100.0 * (w / W_REF - 1.0)
        );
        let half_unit = 0.5e-6 * 10f64.powf(ccx.log10().floor());
        assert!((w - ccx).abs() <= half_unit, "{w} vs ccx {ccx}");
    }
}
