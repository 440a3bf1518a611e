//! Chung & Ooi test 4 (physics.md §7b): oblique impact of a sphere (R = 2.5 mm, 3.9 m/s,
//! μ = 0.092, e = 0.98) on a plane at angles θ from the normal. In gross sliding (θ > 32.5°)
//! the tangential restitution is 1 − μ(1 + e)/tan θ and the rebound spin 2.5 μ(1 + e) v_n / R;
//! both within 2 %. Materials: aluminium oxide sphere (380 GPa, 0.23, 4000) on an aluminium
//! alloy plane (70 GPa, 0.33, 2700), as in Chung & Ooi.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;

#[test]
fn gross_sliding_rebound() {
    let (r, v, mu, e) = (0.0025, 3.9, 0.092, 0.98);
    for theta_deg in [40.0f64, 45.0, 60.0, 75.0, 85.0] {
        let theta = theta_deg.to_radians();
        let mut mat = MaterialTable::new(vec![
            Material::new(380e9, 0.23, 4000.0).unwrap(),
            Material::new(70e9, 0.33, 2700.0).unwrap(),
        ]);
        for (a, b) in [(0, 0), (0, 1), (1, 1)] {
            mat.set_pair(MaterialId(a), MaterialId(b), PairProperties::new(e, mu))
                .unwrap();
        }
        let (vn, vt) = (v * theta.cos(), v * theta.sin());
        let mut p = Particles::default();
        p.push(
            Vector3::new(0.0, 0.0, r + 1e-6),
            Vector3::new(vt, 0.0, -vn),
            r,
            MaterialId(0),
            &mat,
        );
        let mut walls = WallSet::default();
        walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 1, false));
        // contact time ≈ 10 µs at these values; Δt = 1e-8 s resolves it by ~1000 steps
        let cfg = SimulationConfig {
            time_step: 1e-8,
            gravity: Vector3::zeros(),
            skin: Some(1e-4),
            max_radius: None,
        };
        let mut sim = Simulation::build(cfg, ContactChoice::default(), mat, p, walls).unwrap();
        let mut touched = false;
        for _ in 0..100_000 {
            sim.step().unwrap();
            let f = sim.particles().force[0].norm();
            touched |= f > 0.0;
            if touched && f == 0.0 {
                break;
            }
        }
        let p = sim.particles();
        let vn_out = p.velocity[0].z;
        let vt_ratio = p.velocity[0].x / vt;
        let spin = p.angular_velocity[0].y; // friction along −x below the centre spins it about +y
        let e_real = vn_out / vn;
        let vt_expected = 1.0 - mu * (1.0 + e) / theta.tan();
        let spin_expected = 2.5 * mu * (1.0 + e) * vn / r;
        println!(
            "θ = {theta_deg}°: e {e_real:.5}, v_t'/v_t {vt_ratio:.5} (expected {vt_expected:.5}), ω {spin:.2} (expected {spin_expected:.2}) rad/s"
        );
        assert!(
            (vt_ratio - vt_expected).abs() / vt_expected < 0.02,
            "θ = {theta_deg}: {vt_ratio} vs {vt_expected}"
        );
        assert!(
            (spin - spin_expected).abs() / spin_expected < 0.02,
            "θ = {theta_deg}: {spin} vs {spin_expected}"
        );
    }
}
