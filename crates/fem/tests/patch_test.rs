//! Patch test (physics.md §11 verification list): a linear displacement field
//! u = u₀ + G x imposed on the boundary of an irregular mesh (interior corner nodes moved by
//! up to ±0.15 of the cell size, straight-edged TET10) is reproduced at every interior node
//! by TET4 and TET10, and the recovered element and nodal stresses equal Hooke's law
//! σ = λ tr(ε) I + 2μ ε, ε = (G + Gᵀ)/2, written out here with λ and μ from E and ν (not
//! through the code's constitutive law).
//! Tolerances: displacement 1e-13 of max |u| (measured 7e-16 with TET4, 1.1e-15 with TET10:
//! the solve's round-off), stress 1e-13 of |σ|max (measured 3e-15 and 8e-15).

use tephra_fem::element::{ElementKind, EDGES};
use tephra_fem::prelude::*;

/// Young's modulus E \[Pa\], Poisson's ratio ν, density ρ \[kg/m³\] of the patch.
const E: f64 = 70e9;
const NU: f64 = 0.3;
const RHO: f64 = 2700.0;
/// Constant part u₀ \[m\] and gradient G\[i\]\[j\] = ∂u_i/∂x_j of the imposed field.
const U0: [f64; 3] = [1e-3, -0.4e-3, 0.25e-3];
const G: [[f64; 3]; 3] = [
    [2e-3, -0.5e-3, 0.3e-3],
    [0.7e-3, 1.1e-3, -0.2e-3],
    [-0.6e-3, 0.9e-3, 1.3e-3],
];

fn exact(p: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| U0[i] + (0..3).map(|j| G[i][j] * p[j]).sum::<f64>())
}

/// Hooke's law for the field's strain, Voigt order [σxx, σyy, σzz, τyz, τxz, τxy] \[Pa\].
fn hand_stress() -> [f64; 6] {
    let lambda = E * NU / ((1.0 + NU) * (1.0 - 2.0 * NU));
    let mu = E / (2.0 * (1.0 + NU));
    let eps = |i: usize, j: usize| 0.5 * (G[i][j] + G[j][i]);
    let trace = eps(0, 0) + eps(1, 1) + eps(2, 2);
    let sigma = |i: usize, j: usize| {
        let delta = if i == j { 1.0 } else { 0.0 };
        lambda * trace * delta + 2.0 * mu * eps(i, j)
    };
    [
        sigma(0, 0),
        sigma(1, 1),
        sigma(2, 2),
        sigma(1, 2),
        sigma(0, 2),
        sigma(0, 1),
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
fn linear_field_and_hookes_law_stress_reproduced_on_distorted_tets() {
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
        let material = ElasticMaterial::try_new(E, NU, RHO).unwrap();
        let model = FemModel::try_new(mesh, material, &bc).unwrap();
        let f = vec![0.0; model.dofs().n_dofs()];
        let u = solve_static(&model, &f).unwrap();
        let u_max = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut err: f64 = 0.0;
        for (n, p) in points.iter().enumerate() {
            let e = exact(*p);
            for d in 0..3 {
                err = err.max((u[3 * n + d] - e[d]).abs());
            }
        }
        let rel = err / u_max;
        let sigma = hand_stress();
        let scale = sigma.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let s = recover_stress(&model, &u);
        let stress_err = s
            .element_stress
            .iter()
            .chain(&s.nodal_stress)
            .flat_map(|st| st.iter().zip(&sigma).map(|(a, b)| (a - b).abs()))
            .fold(0.0f64, f64::max)
            / scale;
        println!(
            "{kind:?}: {} interior DOFs, max displacement error {rel:.1e} of max |u|, stress error {stress_err:.1e} of |σ|max",
            model.dofs().n_free()
        );
        assert!(rel < 1e-13, "{kind:?}: {rel}");
        assert!(stress_err < 1e-13, "{kind:?}: {stress_err}");
    }
}
