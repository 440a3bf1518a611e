//! Shared set-up of the clamped square plate of physics.md §11.
#![allow(dead_code)]

use tephra_fem::prelude::*;

/// Side a \[m\].
pub const A: f64 = 0.4;
/// Thickness h \[m\].
pub const H: f64 = 0.01;
/// Pressure q \[Pa\].
pub const Q: f64 = 1e4;
/// Converged 3-D solid centre deflection \[m\] (physics.md §11).
pub const W_REF: f64 = 5.046e-5;
/// Fundamental frequency \[Hz\] (physics.md §11).
pub const F1_REF: f64 = 551.0;

/// Plate model clamped on its four side faces, and the top-face pressure load.
pub fn clamped_plate(kind: ElementKind, n: usize, nz: usize) -> (FemModel, Vec<f64>) {
    let mesh = box_mesh(kind, [A, A, H], [n, n, nz]).unwrap();
    let mut bc = Constraints::new();
    for side in ["x_min", "x_max", "y_min", "y_max"] {
        bc.fix(mesh.node_set(side).unwrap(), [true; 3]);
    }
    let top = mesh.node_set("z_max").unwrap().to_vec();
    let model = FemModel::try_new(
        mesh,
        ElasticMaterial::try_new(69e9, 0.334, 2700.0).unwrap(),
        &bc,
    )
    .unwrap();
    let f = model.pressure_load(&top, Q);
    (model, f)
}

/// Downward deflection \[m\] at the plate centre (mid-plane) of a full displacement vector.
pub fn centre_deflection(model: &FemModel, u: &[f64]) -> f64 {
    -model.probe(u, [A / 2.0, A / 2.0, H / 2.0]).unwrap()[2]
}
