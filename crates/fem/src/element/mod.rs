//! Tetrahedral elements: node ordering, reference shape functions, and the isoparametric
//! mapping to the physical element.

use crate::quadrature::{TetRule, TET_14, TET_4};

pub mod tet10;
pub mod tet4;

/// Corner pairs of the six tetrahedron edges in VTK order (mid-edge nodes 4..9 of TET10).
pub const EDGES: [[usize; 2]; 6] = [[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]];

/// Corner triples of the four faces, ordered so that the right-hand normal points outward
/// for a positively oriented tetrahedron. Face `k` is opposite corner `[3, 2, 0, 1][k]`.
pub const FACES: [[usize; 3]; 4] = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];

/// Maximum number of nodes per element.
pub const MAX_NODES: usize = 10;

/// Element type of a tetrahedral mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ElementKind {
    /// Linear 4-node tetrahedron.
    Tet4,
    /// Quadratic 10-node tetrahedron with straight edges.
    Tet10,
}

impl ElementKind {
    /// Number of nodes per element.
    pub const fn nodes(self) -> usize {
        match self {
            Self::Tet4 => 4,
            Self::Tet10 => 10,
        }
    }

    /// Number of nodes per boundary triangle (3 or 6).
    pub const fn face_nodes(self) -> usize {
        match self {
            Self::Tet4 => 3,
            Self::Tet10 => 6,
        }
    }

    /// VTK cell type id (10 = VTK_TETRA, 24 = VTK_QUADRATIC_TETRA).
    pub const fn vtk_cell_type(self) -> u8 {
        match self {
            Self::Tet4 => 10,
            Self::Tet10 => 24,
        }
    }

    /// Shape functions at reference point `xi` into `n[..self.nodes()]`.
    pub fn shape(self, xi: [f64; 3], n: &mut [f64]) {
        match self {
            Self::Tet4 => tet4::shape(xi, n),
            Self::Tet10 => tet10::shape(xi, n),
        }
    }

    /// Reference gradients ∂N_a/∂ξ at `xi` into `g[..self.nodes()]`.
    pub fn gradients(self, xi: [f64; 3], g: &mut [[f64; 3]]) {
        match self {
            Self::Tet4 => tet4::gradients(xi, g),
            Self::Tet10 => tet10::gradients(xi, g),
        }
    }

    /// Quadrature rule that integrates the stiffness exactly on straight-edged elements.
    pub const fn stiffness_rule(self) -> TetRule {
        match self {
            Self::Tet4 => crate::quadrature::TET_1,
            Self::Tet10 => TET_4,
        }
    }

    /// Quadrature rule that integrates the consistent mass exactly.
    pub const fn mass_rule(self) -> TetRule {
        match self {
            Self::Tet4 => TET_4,
            Self::Tet10 => TET_14,
        }
    }

    /// Reference coordinates of node `a`.
    pub fn reference_node(self, a: usize) -> [f64; 3] {
        const CORNERS: [[f64; 3]; 4] =
            [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        if a < 4 {
            CORNERS[a]
        } else {
            let [i, j] = EDGES[a - 4];
            std::array::from_fn(|d| 0.5 * (CORNERS[i][d] + CORNERS[j][d]))
        }
    }

    /// Local node indices of face `k` (3 corners, then for TET10 the mid-edge nodes of its
    /// edges 01, 12, 20 in the face's own order).
    pub fn face(self, k: usize) -> ([usize; 6], usize) {
        let c = FACES[k];
        let mut out = [c[0], c[1], c[2], 0, 0, 0];
        if self == Self::Tet10 {
            for e in 0..3 {
                out[3 + e] = edge_node(c[e], c[(e + 1) % 3]);
            }
        }
        (out, self.face_nodes())
    }
}

/// Local index of the TET10 mid-edge node between corners `i` and `j`.
pub fn edge_node(i: usize, j: usize) -> usize {
    let key = [i.min(j), i.max(j)];
    4 + EDGES
        .iter()
        .position(|e| [e[0].min(e[1]), e[0].max(e[1])] == key)
        .expect("corners of an edge")
}

/// Physical gradients ∂N_a/∂x at reference point `xi` of an element with node
/// coordinates `x` \[m\]; returns det J \[m^3\] (1/6 of it is the volume of a TET4).
pub fn physical_gradients(
    kind: ElementKind,
    x: &[[f64; 3]],
    xi: [f64; 3],
    grad: &mut [[f64; 3]],
) -> f64 {
    let n = kind.nodes();
    let mut g = [[0.0; 3]; MAX_NODES];
    kind.gradients(xi, &mut g);
    // J[i][j] = ∂x_i/∂ξ_j
    let mut j = [[0.0; 3]; 3];
    for a in 0..n {
        for r in 0..3 {
            for c in 0..3 {
                j[r][c] += x[a][r] * g[a][c];
            }
        }
    }
    let det = j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1])
        - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
        + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
    // inverse transpose: ∂N/∂x = J^{-T} ∂N/∂ξ
    let inv = [
        [
            (j[1][1] * j[2][2] - j[1][2] * j[2][1]) / det,
            (j[0][2] * j[2][1] - j[0][1] * j[2][2]) / det,
            (j[0][1] * j[1][2] - j[0][2] * j[1][1]) / det,
        ],
        [
            (j[1][2] * j[2][0] - j[1][0] * j[2][2]) / det,
            (j[0][0] * j[2][2] - j[0][2] * j[2][0]) / det,
            (j[0][2] * j[1][0] - j[0][0] * j[1][2]) / det,
        ],
        [
            (j[1][0] * j[2][1] - j[1][1] * j[2][0]) / det,
            (j[0][1] * j[2][0] - j[0][0] * j[2][1]) / det,
            (j[0][0] * j[1][1] - j[0][1] * j[1][0]) / det,
        ],
    ];
    for a in 0..n {
        for d in 0..3 {
            grad[a][d] = g[a][0] * inv[0][d] + g[a][1] * inv[1][d] + g[a][2] * inv[2][d];
        }
    }
    det
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kronecker_partition_of_unity_and_gradients() {
        for kind in [ElementKind::Tet4, ElementKind::Tet10] {
            let n = kind.nodes();
            let mut s = [0.0; MAX_NODES];
            for a in 0..n {
                kind.shape(kind.reference_node(a), &mut s);
                for b in 0..n {
                    let expect = if a == b { 1.0 } else { 0.0 };
                    assert!((s[b] - expect).abs() < 1e-14);
                }
            }
            // gradients against central differences, and sum to zero
            let xi = [0.21, 0.17, 0.33];
            let mut g = [[0.0; 3]; MAX_NODES];
            kind.gradients(xi, &mut g);
            let h = 1e-6;
            for d in 0..3 {
                let (mut p, mut m) = (xi, xi);
                p[d] += h;
                m[d] -= h;
                let (mut sp, mut sm) = ([0.0; MAX_NODES], [0.0; MAX_NODES]);
                kind.shape(p, &mut sp);
                kind.shape(m, &mut sm);
                for a in 0..n {
                    assert!(((sp[a] - sm[a]) / (2.0 * h) - g[a][d]).abs() < 1e-8);
                }
                assert!(g[..n].iter().map(|v| v[d]).sum::<f64>().abs() < 1e-13);
            }
        }
    }

    #[test]
    fn face_orientation_outward() {
        let x = [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let opposite = [3, 2, 0, 1];
        for (k, f) in FACES.iter().enumerate() {
            let e1: [f64; 3] = std::array::from_fn(|d| x[f[1]][d] - x[f[0]][d]);
            let e2: [f64; 3] = std::array::from_fn(|d| x[f[2]][d] - x[f[0]][d]);
            let nrm = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let to_opp: f64 = (0..3)
                .map(|d| nrm[d] * (x[opposite[k]][d] - x[f[0]][d]))
                .sum();
            assert!(to_opp < 0.0);
        }
    }
}
