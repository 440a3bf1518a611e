//! Element mass matrices against the exact integrals of the shape functions, by hand:
//! with ∫ L₁^a L₂^b L₃^c L₄^d dV = a! b! c! d! 3! V / (a + b + c + d + 3)!,
//! - TET10 corner N = L(2L − 1): ∫ N² dV = 4/35 − 4/20 + 1/10 = V/70; mid-edge N = 4 L₁ L₂:
//!   ∫ N² dV = 16 · 2! 2! 3! / 7! V = 8V/105, so the diagonal sums to 18V/35 and HRZ lumping
//!   (diagonal scaled to the element mass M = ρV) gives M/36 at corners and 4M/27 at
//!   mid-edge nodes;
//! - TET4: ∫ L_a L_b dV = V (1 + δ_ab)/20, whose row sum is the lumped M/4.
//!
//! Their sums are the element mass for any quadrature (Σ N_a = 1 at every point), so these
//! entries are what checks that the mass rule integrates degree 4 (TET10) exactly.
//! Tolerance 1e-14 relative (round-off of a handful of products).
use tephra_fem::assembly::{lumped_mass_into, mass_into};
use tephra_fem::element::{EDGES, MAX_NODES};
use tephra_fem::prelude::*;

/// A general tetrahedron's corners \[m\] (no symmetry) and mid-edge nodes on straight edges.
fn nodes() -> [[f64; 3]; MAX_NODES] {
    let corners = [
        [0.1, 0.0, 0.0],
        [1.0, 0.2, 0.0],
        [0.0, 1.1, 0.1],
        [0.2, 0.1, 0.9],
    ];
    let mut x = [[0.0; 3]; MAX_NODES];
    x[..4].copy_from_slice(&corners);
    for (k, [a, b]) in EDGES.iter().enumerate() {
        x[4 + k] = std::array::from_fn(|d| 0.5 * (corners[*a][d] + corners[*b][d]));
    }
    x
}

/// Volume \[m³\] of the corners by the triple product.
fn volume(x: &[[f64; 3]]) -> f64 {
    let e = |i: usize| std::array::from_fn::<f64, 3, _>(|d| x[i][d] - x[0][d]);
    let (a, b, c) = (e(1), e(2), e(3));
    (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0]))
        / 6.0
}

fn close(got: f64, want: f64) -> bool {
    (got / want - 1.0).abs() < 1e-14
}

#[test]
fn tet10_consistent_diagonal_and_hrz_lumping_match_the_exact_integrals() {
    let (x, rho) = (nodes(), 2700.0);
    let m_el = rho * volume(&x);
    let nd = 30;
    let mut m = vec![0.0; nd * nd];
    mass_into(ElementKind::Tet10, &x, rho, &mut m);
    let mut lumped = [0.0; MAX_NODES];
    lumped_mass_into(ElementKind::Tet10, &x, rho, &mut lumped);
    for a in 0..10 {
        let (diag, hrz) = if a < 4 {
            (m_el / 70.0, m_el / 36.0)
        } else {
            (8.0 * m_el / 105.0, 4.0 * m_el / 27.0)
        };
        for i in 0..3 {
            let d = 3 * a + i;
            assert!(
                close(m[d * nd + d], diag),
                "node {a}: {} vs {diag}",
                m[d * nd + d]
            );
        }
        assert!(close(lumped[a], hrz), "node {a}: {} vs {hrz}", lumped[a]);
    }
    // directions do not couple in a mass matrix
    assert_eq!(m[1], 0.0);
}

#[test]
fn tet4_consistent_and_row_sum_masses_match_the_exact_integrals() {
    let (x, rho) = (nodes(), 2700.0);
    let m_el = rho * volume(&x);
    let nd = 12;
    let mut m = vec![0.0; nd * nd];
    mass_into(ElementKind::Tet4, &x, rho, &mut m);
    let mut lumped = [0.0; MAX_NODES];
    lumped_mass_into(ElementKind::Tet4, &x, rho, &mut lumped);
    for a in 0..4 {
        for b in 0..4 {
            let want = m_el * if a == b { 0.1 } else { 0.05 };
            assert!(close(m[(3 * a + 2) * nd + 3 * b + 2], want), "({a}, {b})");
        }
        assert!(close(lumped[a], 0.25 * m_el), "node {a}");
    }
}
