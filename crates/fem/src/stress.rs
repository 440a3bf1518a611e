//! Strain and stress recovery: per element (at the centroid) and averaged at the nodes.
//! Voigt order `[xx, yy, zz, yz, xz, xy]`, engineering shear strains γ.

use crate::element::{physical_gradients, MAX_NODES};
use crate::material::von_mises;
use crate::model::FemModel;

/// Recovered strain \[-\], stress \[Pa\] and von Mises stress \[Pa\].
#[derive(Debug, Clone)]
pub struct StressField {
    /// Strain at each element centroid.
    pub element_strain: Vec<[f64; 6]>,
    /// Stress at each element centroid \[Pa\].
    pub element_stress: Vec<[f64; 6]>,
    /// Von Mises stress at each element centroid \[Pa\].
    pub element_von_mises: Vec<f64>,
    /// Strain at each node, averaged over the elements sharing it.
    pub nodal_strain: Vec<[f64; 6]>,
    /// Stress at each node, averaged \[Pa\].
    pub nodal_stress: Vec<[f64; 6]>,
    /// Von Mises stress of the averaged nodal stress \[Pa\].
    pub nodal_von_mises: Vec<f64>,
}

fn strain_at(model: &FemModel, e: usize, u: &[f64], xi: [f64; 3]) -> [f64; 6] {
    let mesh = model.mesh();
    let mut g = [[0.0; 3]; MAX_NODES];
    physical_gradients(mesh.kind(), &mesh.element_coords(e), xi, &mut g);
    let mut h = [[0.0; 3]; 3]; // ∂u_i/∂x_j
    for (a, &n) in mesh.element(e).iter().enumerate() {
        for i in 0..3 {
            for j in 0..3 {
                h[i][j] += u[3 * n + i] * g[a][j];
            }
        }
    }
    [
        h[0][0],
        h[1][1],
        h[2][2],
        h[1][2] + h[2][1],
        h[0][2] + h[2][0],
        h[0][1] + h[1][0],
    ]
}

/// Recovers strain and stress from a full displacement vector `u` \[m\].
pub fn recover_stress(model: &FemModel, u: &[f64]) -> StressField {
    let mesh = model.mesh();
    let kind = mesh.kind();
    let lame = model.material().lame;
    let ne = mesh.n_elements();
    let mut element_strain = Vec::with_capacity(ne);
    let mut nodal_strain = vec![[0.0; 6]; mesh.n_nodes()];
    let mut count = vec![0u32; mesh.n_nodes()];
    for e in 0..ne {
        element_strain.push(strain_at(model, e, u, [0.25; 3]));
        for (a, &n) in mesh.element(e).iter().enumerate() {
            let s = strain_at(model, e, u, kind.reference_node(a));
            nodal_strain[n].iter_mut().zip(s).for_each(|(t, v)| *t += v);
            count[n] += 1;
        }
    }
    for (s, &c) in nodal_strain.iter_mut().zip(&count) {
        s.iter_mut().for_each(|v| *v /= f64::from(c.max(1)));
    }
    let element_stress: Vec<[f64; 6]> = element_strain.iter().map(|e| lame.stress(e)).collect();
    let nodal_stress: Vec<[f64; 6]> = nodal_strain.iter().map(|e| lame.stress(e)).collect();
    StressField {
        element_von_mises: element_stress.iter().map(von_mises).collect(),
        nodal_von_mises: nodal_stress.iter().map(von_mises).collect(),
        element_strain,
        element_stress,
        nodal_strain,
        nodal_stress,
    }
}
