//! Patch test (physics.md §11 verification list): a linear displacement field imposed on
//! the boundary of an irregular mesh (perturbed interior nodes) is reproduced inside by
//! TET4 and TET10 to 1e-10 (relative), and the recovered stress is the exact constant stress.

use tephra_fem::element::{ElementKind, EDGES};
use tephra_fem::prelude::*;

fn exact(p: [f64; 3]) -> [f64; 3] {
    [
        1e-3 * (1.0 + 2.0 * p[0] - 0.5 * p[1] + 0.3 * p[2]),
        1e-3 * (-0.4 + 0.7 * p[0] + 1.1 * p[1] - 0.2 * p[2]),
        1e-3 * (0.25 - 0.6 * p[0] + 0.9 * p[1] + 1.3 * p[2]),
    ]
}

/// Box mesh with interior corner nodes moved pseudo-randomly (mid-edge nodes re-centred).
fn irregular_mesh(kind: ElementKind) -> TetMesh {
    let base = box_mesh(kind, [1.0, 0.8, 0.6], [4, 3, 3]).unwrap();
    let surface = BoundarySurface::extract(&base);
    let mut points = base.points().to_vec();
    let h = 0.6 / 3.0;
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let nen = kind.nodes();
    let corners: std::collections::BTreeSet<usize> = base
        .connectivity()
        .chunks(nen)
        .flat_map(|c| c[..4].to_vec())
        .collect();
    for &n in &corners {
        if surface.nodes.binary_search(&n).is_err() {
            for d in 0..3 {
                points[n][d] += 0.3 * h * rnd();
            }
        }
    }
    if kind == ElementKind::Tet10 {
        for c in base.connectivity().chunks(nen) {
            for (k, [a, b]) in EDGES.iter().enumerate() {
                points[c[4 + k]] =
                    std::array::from_fn(|d| 0.5 * (points[c[*a]][d] + points[c[*b]][d]));
            }
        }
    }
    TetMesh::try_new(kind, points, base.connectivity().to_vec()).unwrap()
}

#[test]
fn linear_field_reproduced_exactly() {
    for kind in [ElementKind::Tet4, ElementKind::Tet10] {
        let mesh = irregular_mesh(kind);
        let surface = BoundarySurface::extract(&mesh);
        let mut bc = Constraints::new();
        for &n in &surface.nodes {
            let u = exact(mesh.points()[n]);
            for d in 0..3 {
                bc.prescribe(n, d, u[d]);
            }
        }
        let points = mesh.points().to_vec();
        let material = ElasticMaterial::try_new(70e9, 0.3, 2700.0).unwrap();
        let model = FemModel::try_new(mesh, material, &bc).unwrap();
        let f = vec![0.0; model.dofs().n_dofs()];
        let u = solve_static(&model, &f).unwrap();
        let mut err: f64 = 0.0;
        for (n, p) in points.iter().enumerate() {
            let e = exact(*p);
            for d in 0..3 {
                err = err.max((u[3 * n + d] - e[d]).abs());
            }
        }
        let rel = err / 3e-3;
        println!(
            "{kind:?}: {} interior DOFs, max relative error {rel:.2e}",
            model.dofs().n_free()
        );
        assert!(rel < 1e-10, "{kind:?}: {rel}");
        // constant strain: εxx = 2e-3, γxy = (-0.5 + 0.7)e-3, ...
        let s = recover_stress(&model, &u);
        let strain = [
            2e-3,
            1.1e-3,
            1.3e-3,
            (-0.2 + 0.9) * 1e-3,
            (0.3 - 0.6) * 1e-3,
            (-0.5 + 0.7) * 1e-3,
        ];
        let sigma = material.lame.stress(&strain);
        for st in s.element_stress.iter().chain(&s.nodal_stress) {
            for c in 0..6 {
                assert!((st[c] - sigma[c]).abs() < 1e-8 * sigma[0].abs());
            }
        }
    }
}
