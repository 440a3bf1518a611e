//! Damping calibration for the clamped (no-attraction) normal law.
//!
//! With F_n ≥ 0 the contact ends when the force vanishes, before the overlap returns to
//! zero, so the undamped-law relation between e and β no longer holds (LIGGGHTS'
//! `limitForce on` turns e = 0.06 into 0.217, physics.md §8; Schwager & Pöschel, Phys. Rev. E
//! 78, 051304 (2008), derive the same effect for the linear dashpot). Both laws are
//! scale-free once written in units of m*, the stiffness and the impact speed, so the realized
//! e depends on the damping ratio ζ = −β alone. We integrate the dimensionless contact ODE
//! with classical RK4 (step 1e-3 of the unit time, error below 1e-7 in e) and invert the
//! monotone map ζ → e by bisection: the recalibrated ζ then returns the input e.

/// Dimensionless normal laws: δ'' = −δ^p − c δ^q δ' with (p, q) = (3/2, 1/4) for Hertz and
/// (1, 0) for Hooke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OdeLaw {
    /// Hertz with δ^{1/4} damping.
    Hertz,
    /// Linear spring–dashpot.
    Hooke,
}

impl OdeLaw {
    /// Dimensionless damping coefficient c for damping ratio ζ, in units m* = 1, elastic
    /// force δ^p (Hertz: (4/3) Y* √R* = 1 ⇒ S_n m* = 1.5 √δ).
    fn coefficient(self, zeta: f64) -> f64 {
        match self {
            OdeLaw::Hertz => 2.0 * (5.0f64 / 6.0).sqrt() * zeta * 1.5f64.sqrt(),
            OdeLaw::Hooke => 2.0 * zeta,
        }
    }

    /// The contact force, continued smoothly to δ < 0 (Hooke) or with δ clipped at 0 (Hertz),
    /// so that RK4 stages that overshoot the separation see the closed-contact law.
    fn force(self, d: f64, u: f64, c: f64) -> f64 {
        match self {
            OdeLaw::Hertz => {
                let d = d.max(0.0);
                d * d.sqrt() + c * d.sqrt().sqrt() * u
            }
            OdeLaw::Hooke => d + c * u,
        }
    }
}

/// Realized restitution of the exact (RK4, step `h`) contact ODE with damping ratio ζ,
/// impact speed 1, with or without the F_n ≥ 0 clamp.
pub fn ode_restitution(law: OdeLaw, zeta: f64, clamped: bool, h_max: f64) -> f64 {
    let h = h_max;
    let c = law.coefficient(zeta);
    let acc = |d: f64, u: f64| {
        let f = law.force(d, u, c);
        -(if clamped { f.max(0.0) } else { f })
    };
    let rk4 = |d: f64, u: f64, h: f64| {
        let (k1d, k1v) = (u, acc(d, u));
        let (k2d, k2v) = (u + 0.5 * h * k1v, acc(d + 0.5 * h * k1d, u + 0.5 * h * k1v));
        let (k3d, k3v) = (u + 0.5 * h * k2v, acc(d + 0.5 * h * k2d, u + 0.5 * h * k2v));
        let (k4d, k4v) = (u + h * k3v, acc(d + h * k3d, u + h * k3v));
        (
            d + h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d),
            u + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
        )
    };
    let (mut d, mut u) = (0.0f64, 1.0f64);
    // geometrically graded steps from first touch, where δ^{1/4} is singular
    let mut step = 1e-6 * h;
    for _ in 0..50_000_000u64 {
        let h = step;
        step = (1.5 * step).min(h_max);
        let (dn, un) = rk4(d, u, h);
        if dn < 0.0 && d > 0.0 {
            // land the last step on δ = 0 (secant on the step length), so that the force
            // discontinuity at separation costs no accuracy
            let (mut a, mut da, mut b, mut db) = (0.0, d, h, dn);
            let mut v_end = un;
            for _ in 0..60 {
                let s = b - db * (b - a) / (db - da);
                let (ds, us) = rk4(d, u, s);
                v_end = us;
                if ds.abs() < 1e-15 {
                    break;
                }
                (a, da, b, db) = (b, db, s, ds);
            }
            return -v_end;
        }
        if clamped && un < 0.0 && d > 0.0 && acc(dn, un) == 0.0 {
            return -un; // force-free separation: the velocity is final
        }
        d = dn;
        u = un;
    }
    0.0
}

/// Damping ratio ζ that makes the clamped law of `law` return restitution `e` (0 < e ≤ 1).
pub fn clamped_damping_ratio(e: f64, law: OdeLaw) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while ode_restitution(law, hi, true, 1e-3) > e {
        hi *= 2.0;
        if hi > 1e4 {
            break;
        }
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ode_restitution(law, mid, true, 1e-3) > e {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::restitution_beta;

    /// physics.md §2: integrated exactly, the unclamped law returns the input e
    /// (high-order ODE check there: 1e-10; RK4 at h = 1e-4 here: 1e-6; the δ^{1/4} damping
    /// is singular at both ends of the contact, which limits RK4 to about first order there).
    #[test]
    fn unclamped_ode_returns_input() {
        for &e in &[0.01, 0.06, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99] {
            for law in [OdeLaw::Hertz, OdeLaw::Hooke] {
                let got = ode_restitution(law, -restitution_beta(e), false, 1e-4);
                assert!((got - e).abs() < 1e-6, "{law:?} e={e} got {got}");
            }
        }
    }

    /// physics.md §8: LIGGGHTS with `limitForce on` realizes 0.217 for input 0.06 and
    /// 0.548 for 0.5 at Δt = t_c/50, which carries its own time-step error. Run here at
    /// Δt = t_c/1000 (in.restitution, pair, E = 7e10, v_rel = 2, `-var lf on`), LIGGGHTS gives
    /// 0.221727 and 0.550189; the exact clamped law must agree to 1e-3 (LIGGGHTS' own error
    /// at t_c/1000 is 2e-4 for the unclamped e = 0.06, convergence.csv).
    #[test]
    fn clamped_ode_matches_liggghts_limit_force() {
        let e = ode_restitution(OdeLaw::Hertz, -restitution_beta(0.06), true, 1e-3);
        let fine = ode_restitution(OdeLaw::Hertz, -restitution_beta(0.06), true, 2.5e-4);
        assert!((e - fine).abs() < 1e-5, "{e} {fine}");
        assert!((e - 0.221727).abs() < 1e-3, "{e}");
        let e = ode_restitution(OdeLaw::Hertz, -restitution_beta(0.5), true, 1e-3);
        assert!((e - 0.550189).abs() < 1e-3, "{e}");
    }

    #[test]
    fn calibration_inverts() {
        for &e in &[0.01, 0.1, 0.5, 0.9] {
            for law in [OdeLaw::Hertz, OdeLaw::Hooke] {
                let z = clamped_damping_ratio(e, law);
                let got = ode_restitution(law, z, true, 1e-3);
                assert!((got - e).abs() < 1e-6, "{law:?} e={e} got {got}");
            }
        }
    }
}
