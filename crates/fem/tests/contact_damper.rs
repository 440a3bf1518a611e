//! A damper along a few DOFs, acting alone (`CentralDifference::damp_along`,
//! `Newmark::damp_along`): the plate side of a contact's normal dashpot in a coupled run.
//! On one free DOF of lumped mass m at velocity v₀ a damper γ acting alone for τ is the
//! damped mass m v̇ = −γ v: v = v₀ e^{−γτ/m}, impulse m (v − v₀), and the kinetic energy
//! falls by ½ m (v₀² − v²), exactly. On a contact spread over the nodes of a face (weights
//! b summing to one, along a normal n) the same holds for w = Σ b n·v with 1/m replaced by
//! s = Σ b²/m_a, and the impulse on the plate is the impulse per unit weight times n.

mod common;

use common::*;
use tephra_fem::prelude::*;

/// Central difference and the lumped-mass Newmark on `model`, at rest but for a velocity of
/// 1 m/s at `dofs`.
fn moving(model: &FemModel, dofs: &[usize]) -> (CentralDifference, Newmark) {
    let n = model.dofs().n_dofs();
    let mut v = vec![0.0; n];
    dofs.iter().for_each(|&d| v[d] = 1.0);
    let zero = vec![0.0; n];
    let dt = 1e-7;
    let mut cd = CentralDifference::new(model, dt, RayleighDamping::default());
    cd.set_initial_state(model, &zero, &v, &zero);
    let mut nm = Newmark::try_new_lumped(model, dt, RayleighDamping::default()).unwrap();
    nm.set_initial_state(model, &zero, &v, &zero).unwrap();
    (cd, nm)
}

/// The z DOF of the top node nearest the plate's centre (free: the plate is clamped on its
/// sides only).
fn centre_dof(model: &FemModel) -> usize {
    let p = model.mesh().points();
    let distance = |n: usize| (p[n][0] - A / 2.0).hypot(p[n][1] - A / 2.0);
    let node = (0..p.len())
        .filter(|&n| (p[n][2] - H).abs() < 1e-12)
        .min_by(|&a, &b| distance(a).total_cmp(&distance(b)))
        .unwrap();
    assert!(!model.dofs().is_constrained(3 * node + 2));
    3 * node + 2
}

#[test]
fn one_dof_decays_as_a_damped_mass() {
    let (model, _) = clamped_plate(ElementKind::Tet10, 4, 1);
    let dof = centre_dof(&model);
    let m = model.lumped_mass()[model.dofs().equation(dof)];
    let (gamma, tau) = (50.0, 3e-6);
    let decay = (-gamma * tau / m).exp();
    let (mut cd, mut nm) = moving(&model, &[dof]);
    for (name, kick, v) in [
        (
            "central difference",
            cd.damp_along(&model, &[(dof, 1.0)], gamma, tau),
            { cd.velocity()[dof] },
        ),
        (
            "Newmark",
            nm.damp_along(&model, &[(dof, 1.0)], gamma, tau),
            { nm.velocity()[dof] },
        ),
    ] {
        // rounding of exp and of a few products
        assert!(
            (v - decay).abs() < 1e-14,
            "{name}: v = {v}, e^(-γτ/m) = {decay}"
        );
        let impulse = m * (decay - 1.0);
        assert!(
            (kick.impulse / impulse - 1.0).abs() < 1e-12,
            "{name}: {kick:?}"
        );
        let dissipated = 0.5 * m * (1.0 - decay * decay);
        assert!(
            (kick.dissipated / dissipated - 1.0).abs() < 1e-12,
            "{name}: {kick:?}"
        );
    }
}

#[test]
fn a_contact_over_a_face_keeps_its_momentum_and_loses_energy() {
    let (model, _) = clamped_plate(ElementKind::Tet4, 4, 1);
    let dof = centre_dof(&model);
    let node = dof / 3;
    // the node and two free top neighbours, along an oblique normal
    let top: Vec<usize> = (0..model.mesh().points().len())
        .filter(|&n| {
            n != node
                && (model.mesh().points()[n][2] - H).abs() < 1e-12
                && !model.dofs().is_constrained(3 * n)
        })
        .take(2)
        .collect();
    let nodes = [node, top[0], top[1]];
    let b = [0.5, 0.3, 0.2];
    let normal = [0.28, -0.48, 0.83];
    let g: Vec<(usize, f64)> = nodes
        .iter()
        .zip(b)
        .flat_map(|(&n, b)| (0..3).map(move |d| (3 * n + d, b * normal[d])))
        .collect();
    let dofs: Vec<usize> = nodes
        .iter()
        .flat_map(|&n| (0..3).map(move |d| 3 * n + d))
        .collect();
    let (mut cd, _) = moving(&model, &dofs);
    let m = model.lumped_mass();
    let e = |d: usize| model.dofs().equation(d);
    let kinetic = |v: &[f64]| -> f64 { dofs.iter().map(|&d| 0.5 * m[e(d)] * v[d] * v[d]).sum() };
    let momentum = |v: &[f64]| -> [f64; 3] {
        [0, 1, 2].map(|x| nodes.iter().map(|&n| m[e(3 * n + x)] * v[3 * n + x]).sum())
    };
    let (k0, p0) = (kinetic(cd.velocity()), momentum(cd.velocity()));
    let w0: f64 = g.iter().map(|&(d, w)| w * cd.velocity()[d]).sum();
    let s: f64 = g.iter().map(|&(d, w)| w * w / m[e(d)]).sum();
    let (gamma, tau) = (400.0, 2e-6);
    let kick = cd.damp_along(&model, &g, gamma, tau);
    let v = cd.velocity();
    let w1: f64 = g.iter().map(|&(d, w)| w * v[d]).sum();
    assert!((w1 / (w0 * (-gamma * s * tau).exp()) - 1.0).abs() < 1e-12);
    // the plate's momentum changed by the impulse per unit weight along n (Σ b = 1)
    let p1 = momentum(v);
    for x in 0..3 {
        let expected = kick.impulse * normal[x];
        assert!(((p1[x] - p0[x]) - expected).abs() < 1e-12 * expected.abs().max(1e-9));
    }
    // and lost exactly the energy the damper reports, which is positive
    let lost = k0 - kinetic(v);
    assert!(kick.dissipated > 0.0);
    assert!(
        (lost / kick.dissipated - 1.0).abs() < 1e-10,
        "{lost} vs {kick:?}"
    );
}
