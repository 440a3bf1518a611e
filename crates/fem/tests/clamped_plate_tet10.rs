//! Clamped square plate, physics.md §11: a = 0.4 m, h = 0.01 m, E = 69 GPa, ν = 0.334,
//! ρ = 2700 kg/m³, all nodes of the four side faces fixed, q = 10 kPa on the top face.
//! TET10 centre deflection within 2 % of 5.046e-5 m; reaction sum equals q a² to a
//! relative 1e-9; f_1 within 2 % of 551 Hz on the same mesh. TET4 errors are reported only.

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
    assert!(err.abs() < 0.02, "centre deflection error {err}");

    let r = model.reactions(&u, &f);
    let rz: f64 = r.iter().skip(2).step_by(3).sum();
    let rx: f64 = r.iter().step_by(3).sum();
    let total = Q * A * A;
    println!("reaction sum z = {rz:.10} N (q a^2 = {total} N), x = {rx:.3e} N");
    assert!((rz / total - 1.0).abs() < 1e-9);
    assert!(rx.abs() < 1e-9 * total);

    let modes = natural_frequencies_with(&model, solver.factorization(), 1, 1e-10).unwrap();
    let f1 = modes.frequencies[0];
    println!(
        "f1 = {f1:.2} Hz ({} iterations), error {:+.2} % ({:.2?})",
        modes.iterations,
        100.0 * (f1 / F1_REF - 1.0),
        t.elapsed()
    );
    assert!((f1 / F1_REF - 1.0).abs() < 0.02);
}

#[test]
fn tet4_locks_in_bending_report() {
    for (n, nz) in [(20, 2), (40, 4)] {
        let (model, f) = clamped_plate(ElementKind::Tet4, n, nz);
        let u = solve_static(&model, &f).unwrap();
        let w = centre_deflection(&model, &u);
        println!(
            "TET4 {n}x{n}x{nz}: {} DOFs, w = {w:.4e} m, error {:+.1} %",
            model.dofs().n_dofs(),
            100.0 * (w / W_REF - 1.0)
        );
        // locking: far too stiff, but the right sign and order of magnitude
        assert!(w > 0.1 * W_REF && w < W_REF);
    }
}
