//! Lowest natural frequencies by shift-invert (shift 0) subspace iteration on the
//! factorised stiffness, with Rayleigh–Ritz projection (M-orthogonal Ritz vectors).

use nalgebra::{DMatrix, SymmetricEigen};

use crate::error::{FemError, Result};
use crate::model::FemModel;
use crate::solver::Factorization;

/// Natural modes of the constrained structure.
#[derive(Debug, Clone)]
pub struct Modes {
    /// Natural frequencies f_i \[Hz\], ascending.
    pub frequencies: Vec<f64>,
    /// Mode shapes as full DOF vectors, mass-normalised (φᵀ M φ = 1).
    pub shapes: Vec<Vec<f64>>,
    /// Subspace iterations used.
    pub iterations: usize,
}

/// The `count` lowest natural frequencies, converged to relative `tol` in the eigenvalue.
pub fn natural_frequencies(model: &FemModel, count: usize, tol: f64) -> Result<Modes> {
    natural_frequencies_with(
        model,
        &model.factorize(model.stiffness_values())?,
        count,
        tol,
    )
}

/// As [`natural_frequencies`], reusing a factorisation of the reduced stiffness (e.g.
/// [`crate::solver::StaticSolver::factorization`]).
pub fn natural_frequencies_with(
    model: &FemModel,
    factor: &Factorization,
    count: usize,
    tol: f64,
) -> Result<Modes> {
    natural_frequencies_of(model, factor, model.mass_values(), count, tol)
}

/// As [`natural_frequencies_with`] for the mass matrix with `mass` values on the model's
/// pattern \[kg\] (the lumped diagonal, say, of an integrator that carries it): the modes
/// are normalised to that mass.
pub fn natural_frequencies_of(
    model: &FemModel,
    factor: &Factorization,
    mass: &[f64],
    count: usize,
    tol: f64,
) -> Result<Modes> {
    let n = model.dofs().n_free();
    if count == 0 || count > n {
        return Err(FemError::InvalidInput(format!(
            "cannot compute {count} modes of {n} DOFs"
        )));
    }
    let p = (2 * count).max(count + 8).min(n);
    let pat = model.pattern();
    let mv = mass;
    // deterministic start block: a constant column plus pseudo-random columns
    let mut x: Vec<f64> = (0..n * p)
        .map(|i| {
            let (row, col) = (i % n, i / n);
            if col == 0 {
                1.0
            } else {
                ((row * (col + 1) * 7919 + col * 104_729) % 1000) as f64 / 1000.0 - 0.5
            }
        })
        .collect();
    let mut prev = vec![0.0; count];
    let mut lambda = Vec::new();
    let mut iterations = 0;
    for it in 1..=200 {
        iterations = it;
        // Y = M X; Z = K⁻¹ Y
        let mut y = vec![0.0; n * p];
        for c in 0..p {
            pat.sym_mul_add(mv, &x[c * n..(c + 1) * n], &mut y[c * n..(c + 1) * n]);
        }
        let mut z = y.clone();
        factor.solve_columns_in_place(&mut z, p);
        let mut mz = vec![0.0; n * p];
        for c in 0..p {
            pat.sym_mul_add(mv, &z[c * n..(c + 1) * n], &mut mz[c * n..(c + 1) * n]);
        }
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(u, v)| u * v).sum::<f64>();
        let kr = DMatrix::from_fn(p, p, |i, j| {
            dot(&z[i * n..(i + 1) * n], &y[j * n..(j + 1) * n])
        });
        let mr = DMatrix::from_fn(p, p, |i, j| {
            dot(&z[i * n..(i + 1) * n], &mz[j * n..(j + 1) * n])
        });
        let kr = 0.5 * (&kr + kr.transpose());
        let mr = 0.5 * (&mr + mr.transpose());
        let chol = mr
            .cholesky()
            .ok_or(FemError::NotPositiveDefinite { pivot: 0 })?;
        let linv = chol
            .l()
            .try_inverse()
            .ok_or(FemError::NotPositiveDefinite { pivot: 0 })?;
        let a = &linv * kr * linv.transpose();
        let eig = SymmetricEigen::new(0.5 * (&a + a.transpose()));
        let mut order: Vec<usize> = (0..p).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let phi = linv.transpose() * &eig.eigenvectors;
        lambda = order.iter().map(|&i| eig.eigenvalues[i]).collect();
        // X = Z Φ (sorted, M-orthonormal)
        let mut new_x = vec![0.0; n * p];
        for (c, &k) in order.iter().enumerate() {
            for r in 0..p {
                let w = phi[(r, k)];
                let (src, dst) = (&z[r * n..(r + 1) * n], &mut new_x[c * n..(c + 1) * n]);
                dst.iter_mut().zip(src).for_each(|(d, s)| *d += w * s);
            }
        }
        x = new_x;
        let converged = (0..count).all(|i| (lambda[i] - prev[i]).abs() <= tol * lambda[i].abs());
        prev.copy_from_slice(&lambda[..count]);
        if converged {
            break;
        }
    }
    let frequencies = lambda[..count]
        .iter()
        .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    let shapes = (0..count)
        .map(|c| model.dofs().expand_with(&x[c * n..(c + 1) * n], |_| 0.0))
        .collect();
    Ok(Modes {
        frequencies,
        shapes,
        iterations,
    })
}
