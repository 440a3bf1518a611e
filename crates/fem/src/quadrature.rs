//! Quadrature rules as data, on the reference tetrahedron {ξ, η, ζ ≥ 0, ξ + η + ζ ≤ 1}
//! (volume 1/6) and the reference triangle {ξ, η ≥ 0, ξ + η ≤ 1} (area 1/2).

/// A quadrature rule: points in reference coordinates and weights (summing to the reference measure).
#[derive(Debug, Clone, Copy)]
pub struct QuadratureRule<const D: usize> {
    /// Polynomial degree integrated exactly.
    pub degree: usize,
    /// Points in reference coordinates.
    pub points: &'static [[f64; D]],
    /// Weights (sum = 1/6 for tetrahedra, 1/2 for triangles).
    pub weights: &'static [f64],
}

/// Tetrahedron rule type.
pub type TetRule = QuadratureRule<3>;
/// Triangle rule type.
pub type TriRule = QuadratureRule<2>;

/// 1-point centroid rule, degree 1.
pub const TET_1: TetRule = TetRule {
    degree: 1,
    points: &[[0.25, 0.25, 0.25]],
    weights: &[1.0 / 6.0],
};

const A4: f64 = 0.138_196_601_125_010_5;
const B4: f64 = 0.585_410_196_624_968_5;
/// 4-point rule, degree 2 (stiffness of TET10, mass of TET4).
pub const TET_4: TetRule = TetRule {
    degree: 2,
    points: &[[A4, A4, A4], [B4, A4, A4], [A4, B4, A4], [A4, A4, B4]],
    weights: &[1.0 / 24.0; 4],
};

const A1: f64 = 0.092_735_250_310_891_2;
const C1: f64 = 0.721_794_249_067_326_4;
const A2: f64 = 0.310_885_919_263_300_6;
const C2: f64 = 0.067_342_242_210_098_2;
const B3: f64 = 0.045_503_704_125_649_6;
const C3: f64 = 0.454_496_295_874_350_4;
const W1: f64 = 0.012_248_840_519_393_66;
const W2: f64 = 0.018_781_320_953_002_64;
const W3: f64 = 0.007_091_003_462_846_911;
/// 14-point rule with positive weights (Walkington), degree 5 (mass of TET10).
pub const TET_14: TetRule = TetRule {
    degree: 5,
    points: &[
        [A1, A1, A1],
        [C1, A1, A1],
        [A1, C1, A1],
        [A1, A1, C1],
        [A2, A2, A2],
        [C2, A2, A2],
        [A2, C2, A2],
        [A2, A2, C2],
        [B3, B3, C3],
        [B3, C3, B3],
        [C3, B3, B3],
        [B3, C3, C3],
        [C3, B3, C3],
        [C3, C3, B3],
    ],
    weights: &[W1, W1, W1, W1, W2, W2, W2, W2, W3, W3, W3, W3, W3, W3],
};

/// 3-point interior rule on the triangle, degree 2 (face loads).
pub const TRI_3: TriRule = TriRule {
    degree: 2,
    points: &[
        [1.0 / 6.0, 1.0 / 6.0],
        [2.0 / 3.0, 1.0 / 6.0],
        [1.0 / 6.0, 2.0 / 3.0],
    ],
    weights: &[1.0 / 6.0; 3],
};

#[cfg(test)]
mod tests {
    use super::*;

    fn factorial(n: u32) -> f64 {
        (1..=n).map(f64::from).product()
    }

    #[test]
    fn tet_rules_exact_to_their_degree() {
        for rule in [TET_1, TET_4, TET_14] {
            assert_eq!(rule.points.len(), rule.weights.len());
            assert!(rule.weights.iter().all(|&w| w > 0.0));
            let d = rule.degree as u32;
            for a in 0..=d {
                for b in 0..=d - a {
                    for c in 0..=d - a - b {
                        let exact =
                            factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 3);
                        let q: f64 = rule
                            .points
                            .iter()
                            .zip(rule.weights)
                            .map(|(p, w)| {
                                w * p[0].powi(a as i32) * p[1].powi(b as i32) * p[2].powi(c as i32)
                            })
                            .sum();
                        assert!(
                            (q - exact).abs() < 1e-14,
                            "deg {d}: x^{a} y^{b} z^{c}: {q} vs {exact}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn tri_rule_exact_to_its_degree() {
        let d = TRI_3.degree as u32;
        for a in 0..=d {
            for b in 0..=d - a {
                let exact = factorial(a) * factorial(b) / factorial(a + b + 2);
                let q: f64 = TRI_3
                    .points
                    .iter()
                    .zip(TRI_3.weights)
                    .map(|(p, w)| w * p[0].powi(a as i32) * p[1].powi(b as i32))
                    .sum();
                assert!((q - exact).abs() < 1e-15);
            }
        }
    }
}
