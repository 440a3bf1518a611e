//! Linear 4-node tetrahedron: reference shape functions and gradients.

/// Shape functions at reference point `xi`.
pub fn shape(xi: [f64; 3], n: &mut [f64]) {
    n[0] = 1.0 - xi[0] - xi[1] - xi[2];
    n[1] = xi[0];
    n[2] = xi[1];
    n[3] = xi[2];
}

/// Reference gradients ∂N_a/∂ξ (constant).
pub fn gradients(_xi: [f64; 3], g: &mut [[f64; 3]]) {
    g[0] = [-1.0, -1.0, -1.0];
    g[1] = [1.0, 0.0, 0.0];
    g[2] = [0.0, 1.0, 0.0];
    g[3] = [0.0, 0.0, 1.0];
}
