//! Tetrahedral meshes: connectivity, named node sets, the mesh check, and the mesh sources
//! (structured box mesher, Gmsh reader).

use std::collections::BTreeMap;

use crate::element::{physical_gradients, ElementKind, MAX_NODES};
use crate::error::{FemError, Result};

mod box_mesh;
mod gmsh;

pub use box_mesh::box_mesh;
pub use gmsh::{read_msh, read_msh_file};

/// A face of the axis-aligned bounding box; its node set is named `x_min` … `z_max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxFace {
    /// x = x_min.
    XMin,
    /// x = x_max.
    XMax,
    /// y = y_min.
    YMin,
    /// y = y_max.
    YMax,
    /// z = z_min.
    ZMin,
    /// z = z_max.
    ZMax,
}

impl BoxFace {
    /// All six faces.
    pub const ALL: [BoxFace; 6] = [
        Self::XMin,
        Self::XMax,
        Self::YMin,
        Self::YMax,
        Self::ZMin,
        Self::ZMax,
    ];

    /// Node-set name (`x_min`, `x_max`, …).
    pub const fn name(self) -> &'static str {
        match self {
            Self::XMin => "x_min",
            Self::XMax => "x_max",
            Self::YMin => "y_min",
            Self::YMax => "y_max",
            Self::ZMin => "z_min",
            Self::ZMax => "z_max",
        }
    }

    const fn axis_and_side(self) -> (usize, bool) {
        match self {
            Self::XMin => (0, false),
            Self::XMax => (0, true),
            Self::YMin => (1, false),
            Self::YMax => (1, true),
            Self::ZMin => (2, false),
            Self::ZMax => (2, true),
        }
    }
}

/// A tetrahedral mesh (TET4 or TET10, VTK node order) with named node sets.
#[derive(Debug, Clone)]
pub struct TetMesh {
    kind: ElementKind,
    points: Vec<[f64; 3]>,
    connectivity: Vec<usize>,
    node_sets: BTreeMap<String, Vec<usize>>,
}

impl TetMesh {
    /// Builds a mesh from node coordinates \[m\] and flat connectivity (`kind.nodes()` per
    /// element), checking indices and rejecting inverted or degenerate elements.
    pub fn try_new(
        kind: ElementKind,
        points: Vec<[f64; 3]>,
        connectivity: Vec<usize>,
    ) -> Result<Self> {
        if connectivity.len() % kind.nodes() != 0 || connectivity.is_empty() {
            return Err(FemError::InvalidInput(format!(
                "connectivity length {} is not a positive multiple of {}",
                connectivity.len(),
                kind.nodes()
            )));
        }
        if let Some(&bad) = connectivity.iter().find(|&&n| n >= points.len()) {
            return Err(FemError::InvalidInput(format!(
                "node index {bad} out of range ({} nodes)",
                points.len()
            )));
        }
        let mesh = Self {
            kind,
            points,
            connectivity,
            node_sets: BTreeMap::new(),
        };
        mesh.check()?;
        Ok(mesh)
    }

    /// Element type.
    pub fn kind(&self) -> ElementKind {
        self.kind
    }

    /// Node coordinates \[m\].
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// Flat connectivity, `kind().nodes()` node indices per element (VTK order).
    pub fn connectivity(&self) -> &[usize] {
        &self.connectivity
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.points.len()
    }

    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.connectivity.len() / self.kind.nodes()
    }

    /// Node indices of element `e`.
    pub fn element(&self, e: usize) -> &[usize] {
        let n = self.kind.nodes();
        &self.connectivity[e * n..(e + 1) * n]
    }

    /// Node coordinates \[m\] of element `e` (first `kind().nodes()` entries valid).
    pub fn element_coords(&self, e: usize) -> [[f64; 3]; MAX_NODES] {
        let mut x = [[0.0; 3]; MAX_NODES];
        for (a, &n) in self.element(e).iter().enumerate() {
            x[a] = self.points[n];
        }
        x
    }

    /// Checks every element: the Jacobian determinant at the corners and the quadrature
    /// points must exceed 1e-12 × (longest corner edge)^3; the first failure is reported.
    pub fn check(&self) -> Result<()> {
        let kind = self.kind;
        let mut grad = [[0.0; 3]; MAX_NODES];
        for e in 0..self.n_elements() {
            let x = self.element_coords(e);
            let mut lmax: f64 = 0.0;
            for [i, j] in crate::element::EDGES {
                let d2: f64 = (0..3).map(|d| (x[i][d] - x[j][d]).powi(2)).sum();
                lmax = lmax.max(d2.sqrt());
            }
            let corners = (0..4).map(|a| kind.reference_node(a));
            let mut min_det = f64::INFINITY;
            for xi in corners.chain(kind.mass_rule().points.iter().copied()) {
                min_det = min_det.min(physical_gradients(kind, &x, xi, &mut grad));
            }
            if min_det.is_nan() || min_det <= 1e-12 * lmax.powi(3) {
                return Err(FemError::InvertedElement {
                    element: e,
                    jacobian: min_det,
                });
            }
        }
        Ok(())
    }

    /// Total volume \[m^3\].
    pub fn volume(&self) -> f64 {
        let rule = self.kind.stiffness_rule();
        let mut grad = [[0.0; 3]; MAX_NODES];
        (0..self.n_elements())
            .map(|e| {
                let x = self.element_coords(e);
                rule.points
                    .iter()
                    .zip(rule.weights)
                    .map(|(&xi, w)| w * physical_gradients(self.kind, &x, xi, &mut grad))
                    .sum::<f64>()
            })
            .sum()
    }

    /// Axis-aligned bounding box `(min, max)` \[m\].
    pub fn bounding_box(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.points {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        (lo, hi)
    }

    /// Nodes within `tol` \[m\] of a bounding-box face.
    pub fn nodes_on_box_face(&self, face: BoxFace, tol: f64) -> Vec<usize> {
        let (lo, hi) = self.bounding_box();
        let (axis, max_side) = face.axis_and_side();
        let target = if max_side { hi[axis] } else { lo[axis] };
        (0..self.n_nodes())
            .filter(|&n| (self.points[n][axis] - target).abs() <= tol)
            .collect()
    }

    /// Nodes inside the closed box `[min, max]` \[m\].
    pub fn nodes_in_box(&self, min: [f64; 3], max: [f64; 3]) -> Vec<usize> {
        (0..self.n_nodes())
            .filter(|&n| (0..3).all(|d| self.points[n][d] >= min[d] && self.points[n][d] <= max[d]))
            .collect()
    }

    /// Adds the six node sets `x_min` … `z_max` (nodes within `tol` \[m\] of each face).
    pub fn add_box_face_sets(&mut self, tol: f64) {
        for face in BoxFace::ALL {
            let nodes = self.nodes_on_box_face(face, tol);
            self.node_sets.insert(face.name().to_owned(), nodes);
        }
    }

    /// Inserts (or replaces) a named node set; indices are sorted and deduplicated.
    pub fn insert_node_set(
        &mut self,
        name: impl Into<String>,
        mut nodes: Vec<usize>,
    ) -> Result<()> {
        nodes.sort_unstable();
        nodes.dedup();
        if nodes.last().is_some_and(|&n| n >= self.n_nodes()) {
            return Err(FemError::InvalidInput("node set index out of range".into()));
        }
        self.node_sets.insert(name.into(), nodes);
        Ok(())
    }

    /// A named node set (sorted node indices).
    pub fn node_set(&self, name: &str) -> Result<&[usize]> {
        self.node_sets
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| FemError::UnknownNodeSet(name.to_owned()))
    }

    /// All named node sets.
    pub fn node_sets(&self) -> &BTreeMap<String, Vec<usize>> {
        &self.node_sets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverted_element_is_named() {
        let pts = vec![
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let err = TetMesh::try_new(ElementKind::Tet4, pts.clone(), vec![0, 1, 2, 3, 0, 1, 2, 4])
            .unwrap_err();
        match err {
            FemError::InvertedElement { element, jacobian } => {
                assert_eq!(element, 1);
                assert!((jacobian + 1.0).abs() < 1e-14);
            }
            e => panic!("unexpected {e}"),
        }
        let flat = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
        assert!(matches!(
            TetMesh::try_new(ElementKind::Tet4, flat, vec![0, 1, 2, 3]),
            Err(FemError::InvertedElement { element: 0, .. })
        ));
    }
}
