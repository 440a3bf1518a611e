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

/// Edge L \[m\] of the corner tetrahedron of [`single_dof_tet4`].
pub const L_TET: f64 = 0.1;

/// A single-DOF oscillator made of one TET4 and its stiffness and masses computed by hand.
pub struct SingleDof {
    /// The model: corners (0,0,0), (L,0,0), (0,L,0), (0,0,L), every DOF fixed except the x
    /// displacement of node 1.
    pub model: FemModel,
    /// k = (λ + 2μ) V / L² = (λ + 2μ) L / 6 \[N/m\]: node 1's shape function is x/L, so a unit
    /// x displacement gives the uniform strain εxx = 1/L.
    pub k: f64,
    /// Consistent mass ρV/10 \[kg\]: the TET4 mass matrix is ρV (1 + δ_ab) / 20.
    pub m_consistent: f64,
    /// Lumped (row-sum) mass ρV/4 \[kg\].
    pub m_lumped: f64,
}

/// The plate's aluminium (E = 69 GPa, ν = 0.334, ρ = 2700 kg/m³) as a one-TET4, one-DOF
/// oscillator; its k and masses are asserted against the hand values to 1e-14.
pub fn single_dof_tet4() -> SingleDof {
    let (e, nu, rho) = (69e9, 0.334, 2700.0);
    let points = vec![
        [0.0, 0.0, 0.0],
        [L_TET, 0.0, 0.0],
        [0.0, L_TET, 0.0],
        [0.0, 0.0, L_TET],
    ];
    let mesh = TetMesh::try_new(ElementKind::Tet4, points, vec![0, 1, 2, 3]).unwrap();
    let mut bc = Constraints::new();
    bc.fix(&[0, 2, 3], [true; 3]).fix(&[1], [false, true, true]);
    let model =
        FemModel::try_new(mesh, ElasticMaterial::try_new(e, nu, rho).unwrap(), &bc).unwrap();
    assert_eq!(model.dofs().n_free(), 1);
    let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let mu = e / (2.0 * (1.0 + nu));
    let volume = L_TET.powi(3) / 6.0;
    let sdof = SingleDof {
        k: (lambda + 2.0 * mu) * L_TET / 6.0,
        m_consistent: rho * volume / 10.0,
        m_lumped: rho * volume / 4.0,
        model,
    };
    let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-14;
    assert!(close(sdof.model.stiffness_values()[0], sdof.k));
    assert!(close(sdof.model.mass_values()[0], sdof.m_consistent));
    assert!(close(sdof.model.lumped_mass()[0], sdof.m_lumped));
    sdof
}

/// Full displacement vector of [`single_dof_tet4`] with `u` \[m\] on its free DOF (node 1, x).
pub fn single_dof_state(model: &FemModel, u: f64) -> Vec<f64> {
    let mut full = vec![0.0; model.dofs().n_dofs()];
    full[3] = u;
    full
}

/// Displacements u_n \[m\], n = 0..=steps, that Newmark `[β, γ]` gives for
/// m ü + c u̇ + k u = 0 (`[m, c, k]` in \[kg\], \[N s/m\], \[N/m\]) from `u0` \[m\] at rest,
/// with step h \[s\] (see [`newmark_closed_form_from`]).
pub fn newmark_closed_form(
    beta_gamma: [f64; 2],
    mck: [f64; 3],
    h: f64,
    u0: f64,
    steps: usize,
) -> Vec<f64> {
    newmark_closed_form_from(beta_gamma, mck, h, [u0, 0.0], steps)
}

/// Displacements u_n \[m\], n = 0..=steps, that Newmark `[β, γ]` gives for
/// m ü + c u̇ + k u = 0 (`[m, c, k]` in \[kg\], \[N s/m\], \[N/m\]) from the state
/// `[u0, v0]` (\[m\], \[m/s\]) with step h \[s\]. Eliminating v and a from
/// u_{n+1} = u_n + h v_n + h²((½ − β) a_n + β a_{n+1}),
/// v_{n+1} = v_n + h((1 − γ) a_n + γ a_{n+1}) and m a + c v + k u = 0 gives the recurrence
/// (m + γhc + βh²k) u_{n+1} + (−2m + (1 − 2γ)hc + (½ − 2β + γ)h²k) u_n
/// = −(m − (1 − γ)hc + (½ + β − γ)h²k) u_{n−1}, whose roots ρ e^{±iθ} give
/// u_n = ρⁿ (u₀ cos nθ + q sin nθ), with q from the first step.
pub fn newmark_closed_form_from(
    [beta, gamma]: [f64; 2],
    [m, c, k]: [f64; 3],
    h: f64,
    [u0, v0]: [f64; 2],
    steps: usize,
) -> Vec<f64> {
    let lead = m + gamma * h * c + beta * h * h * k;
    let mid = -2.0 * m + (1.0 - 2.0 * gamma) * h * c + (0.5 - 2.0 * beta + gamma) * h * h * k;
    let last = m - (1.0 - gamma) * h * c + (0.5 + beta - gamma) * h * h * k;
    let (trace, det) = (-mid / lead, last / lead);
    assert!(trace * trace < 4.0 * det, "the roots must be complex");
    let rho = det.sqrt();
    let theta = (trace / (2.0 * rho)).acos();
    // first step: a₀ from equilibrium, predictors, then equilibrium at t₁
    let a0 = -(c * v0 + k * u0) / m;
    let u_pred = u0 + h * v0 + (0.5 - beta) * h * h * a0;
    let v_pred = v0 + (1.0 - gamma) * h * a0;
    let u1 = u_pred - beta * h * h * (c * v_pred + k * u_pred) / lead;
    let q = (u1 / rho - u0 * theta.cos()) / theta.sin();
    (0..=steps)
        .map(|n| {
            let phase = n as f64 * theta;
            rho.powi(n as i32) * (u0 * phase.cos() + q * phase.sin())
        })
        .collect()
}
