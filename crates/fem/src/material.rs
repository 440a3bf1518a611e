//! Isotropic linear-elastic material.

use crate::error::{FemError, Result};

/// Young's modulus and Poisson's ratio of an isotropic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YoungPoisson {
    /// Young's modulus E \[Pa\].
    pub young: f64,
    /// Poisson's ratio ν \[-\], in (-1, 0.5).
    pub poisson: f64,
}

/// Lamé parameters of an isotropic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LameParameters {
    /// First Lamé parameter λ \[Pa\].
    pub lambda: f64,
    /// Shear modulus μ \[Pa\].
    pub mu: f64,
}

impl From<YoungPoisson> for LameParameters {
    fn from(p: YoungPoisson) -> Self {
        let (e, nu) = (p.young, p.poisson);
        Self {
            lambda: e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            mu: e / (2.0 * (1.0 + nu)),
        }
    }
}

impl LameParameters {
    /// Cauchy stress \[Pa\] from the Voigt strain `[εxx, εyy, εzz, γyz, γxz, γxy]` (engineering shear).
    pub fn stress(&self, strain: &[f64; 6]) -> [f64; 6] {
        let tr = strain[0] + strain[1] + strain[2];
        let (l, m) = (self.lambda, self.mu);
        [
            l * tr + 2.0 * m * strain[0],
            l * tr + 2.0 * m * strain[1],
            l * tr + 2.0 * m * strain[2],
            m * strain[3],
            m * strain[4],
            m * strain[5],
        ]
    }
}

/// An isotropic linear-elastic solid with density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticMaterial {
    /// Lamé parameters \[Pa\].
    pub lame: LameParameters,
    /// Mass density ρ \[kg/m^3\].
    pub density: f64,
}

impl ElasticMaterial {
    /// Builds a material from E \[Pa\], ν \[-\] and ρ \[kg/m^3\], checking their ranges.
    pub fn try_new(young: f64, poisson: f64, density: f64) -> Result<Self> {
        if !(young > 0.0 && poisson > -1.0 && poisson < 0.5 && density > 0.0) {
            return Err(FemError::InvalidInput(format!(
                "material needs E > 0, -1 < nu < 0.5, rho > 0 (got E = {young}, nu = {poisson}, rho = {density})"
            )));
        }
        Ok(Self {
            lame: YoungPoisson { young, poisson }.into(),
            density,
        })
    }
}

/// Von Mises equivalent stress \[Pa\] of a Voigt stress `[σxx, σyy, σzz, τyz, τxz, τxy]`.
pub fn von_mises(s: &[f64; 6]) -> f64 {
    let d = (s[0] - s[1]).powi(2) + (s[1] - s[2]).powi(2) + (s[2] - s[0]).powi(2);
    (0.5 * d + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5])).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lame_roundtrip_and_von_mises() {
        let l: LameParameters = YoungPoisson {
            young: 200e9,
            poisson: 0.3,
        }
        .into();
        let e = l.mu * (3.0 * l.lambda + 2.0 * l.mu) / (l.lambda + l.mu);
        assert!((e / 200e9 - 1.0).abs() < 1e-14);
        assert!((von_mises(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]) - 1.0).abs() < 1e-15);
        assert!((von_mises(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]) - 3f64.sqrt()).abs() < 1e-15);
    }
}
