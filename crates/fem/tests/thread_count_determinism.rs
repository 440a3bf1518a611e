//! Thread-count determinism (style.md item 10; physics.md §11 plate set-up): assembled
//! stiffness, consistent and lumped mass, and element-wise internal forces are bitwise
//! identical with 1 and 2 rayon threads; the static solution agrees to 1e-12 relative.

mod common;

use common::*;
use tephra_fem::prelude::*;

struct Run {
    matrices: Vec<Vec<f64>>,
    u: Vec<f64>,
}

fn run(threads: usize) -> Run {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| {
            let (model, f) = clamped_plate(ElementKind::Tet10, 6, 1);
            let probe: Vec<f64> = (0..model.dofs().n_dofs())
                .map(|d| ((d * 37) % 11) as f64 * 1e-6)
                .collect();
            let u = solve_static(&model, &f).unwrap();
            Run {
                matrices: vec![
                    model.stiffness_values().to_vec(),
                    model.mass_values().to_vec(),
                    model.lumped_mass().to_vec(),
                    model.internal_forces(&probe),
                ],
                u,
            }
        })
}

#[test]
fn bitwise_identical_assembly_for_one_and_two_threads() {
    let (a, b) = (run(1), run(2));
    for (x, y) in a.matrices.iter().zip(&b.matrices) {
        assert!(x == y, "not bitwise identical");
    }
    let scale = a.u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff =
        a.u.iter()
            .zip(&b.u)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(diff <= 1e-12 * scale, "{diff} vs {scale}");
}
