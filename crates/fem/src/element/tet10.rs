//! Quadratic 10-node tetrahedron (straight edges, VTK node order: corners 0..3, then the
//! mid-edge nodes of edges 01, 12, 20, 03, 13, 23): reference shape functions and gradients.

use super::EDGES;

fn barycentric(xi: [f64; 3]) -> [f64; 4] {
    [1.0 - xi[0] - xi[1] - xi[2], xi[0], xi[1], xi[2]]
}

const DL: [[f64; 3]; 4] = [
    [-1.0, -1.0, -1.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
];

/// Shape functions at reference point `xi`.
pub fn shape(xi: [f64; 3], n: &mut [f64]) {
    let l = barycentric(xi);
    for i in 0..4 {
        n[i] = l[i] * (2.0 * l[i] - 1.0);
    }
    for (k, [a, b]) in EDGES.iter().enumerate() {
        n[4 + k] = 4.0 * l[*a] * l[*b];
    }
}

/// Reference gradients ∂N_a/∂ξ at `xi`.
pub fn gradients(xi: [f64; 3], g: &mut [[f64; 3]]) {
    let l = barycentric(xi);
    for i in 0..4 {
        for d in 0..3 {
            g[i][d] = (4.0 * l[i] - 1.0) * DL[i][d];
        }
    }
    for (k, [a, b]) in EDGES.iter().enumerate() {
        for d in 0..3 {
            g[4 + k][d] = 4.0 * (l[*a] * DL[*b][d] + l[*b] * DL[*a][d]);
        }
    }
}
