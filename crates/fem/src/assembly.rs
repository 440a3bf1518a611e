//! Element kernels and global assembly into a symmetric sparse matrix (lower triangle,
//! compressed sparse columns) over the free DOFs. The pattern and the element → value
//! scatter map are built once; values are refilled in element order, so results are
//! bitwise independent of the rayon thread count.

use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use rayon::prelude::*;

use crate::boundary::{DofMap, CONSTRAINED};
use crate::element::{physical_gradients, ElementKind, MAX_NODES};
use crate::material::LameParameters;
use crate::mesh::TetMesh;

/// Max element DOFs.
const MAX_DOFS: usize = 3 * MAX_NODES;
/// Elements per parallel work chunk.
const CHUNK: usize = 256;

/// Element stiffness \[N/m\] into `out` (row-major `3n × 3n`, DOF `3a + i`), node coordinates `x` \[m\].
pub fn stiffness_into(kind: ElementKind, x: &[[f64; 3]], lame: &LameParameters, out: &mut [f64]) {
    let n = kind.nodes();
    let nd = 3 * n;
    out[..nd * nd].fill(0.0);
    let rule = kind.stiffness_rule();
    let mut g = [[0.0; 3]; MAX_NODES];
    for (&xi, &w) in rule.points.iter().zip(rule.weights) {
        let det = physical_gradients(kind, x, xi, &mut g);
        let (l, m) = (lame.lambda * w * det, lame.mu * w * det);
        for a in 0..n {
            for b in 0..n {
                let dot = g[a][0] * g[b][0] + g[a][1] * g[b][1] + g[a][2] * g[b][2];
                for i in 0..3 {
                    let row = (3 * a + i) * nd + 3 * b;
                    for j in 0..3 {
                        out[row + j] += l * g[a][i] * g[b][j] + m * g[a][j] * g[b][i];
                    }
                    out[row + i] += m * dot;
                }
            }
        }
    }
}

/// Scalar consistent mass ∫ρ N_a N_b \[kg\] into `out` (row-major `n × n`).
fn scalar_mass_into(kind: ElementKind, x: &[[f64; 3]], density: f64, out: &mut [f64]) {
    let n = kind.nodes();
    out[..n * n].fill(0.0);
    let rule = kind.mass_rule();
    let (mut s, mut g) = ([0.0; MAX_NODES], [[0.0; 3]; MAX_NODES]);
    for (&xi, &w) in rule.points.iter().zip(rule.weights) {
        let c = density * w * physical_gradients(kind, x, xi, &mut g);
        kind.shape(xi, &mut s);
        for a in 0..n {
            for b in 0..n {
                out[a * n + b] += c * s[a] * s[b];
            }
        }
    }
}

/// Element consistent mass \[kg\] into `out` (row-major `3n × 3n`).
pub fn mass_into(kind: ElementKind, x: &[[f64; 3]], density: f64, out: &mut [f64]) {
    let n = kind.nodes();
    let nd = 3 * n;
    let mut m = [0.0; MAX_NODES * MAX_NODES];
    scalar_mass_into(kind, x, density, &mut m);
    out[..nd * nd].fill(0.0);
    for a in 0..n {
        for b in 0..n {
            for i in 0..3 {
                out[(3 * a + i) * nd + 3 * b + i] = m[a * n + b];
            }
        }
    }
}

/// Lumped nodal masses \[kg\] into `out[..n]`: row sum for TET4, HRZ (diagonal scaled to
/// the element mass, all positive) for TET10.
pub fn lumped_mass_into(kind: ElementKind, x: &[[f64; 3]], density: f64, out: &mut [f64]) {
    let n = kind.nodes();
    let mut m = [0.0; MAX_NODES * MAX_NODES];
    scalar_mass_into(kind, x, density, &mut m);
    match kind {
        ElementKind::Tet4 => (0..n).for_each(|a| out[a] = m[a * n..(a + 1) * n].iter().sum()),
        ElementKind::Tet10 => {
            let total: f64 = m[..n * n].iter().sum();
            let diag: f64 = (0..n).map(|a| m[a * n + a]).sum();
            (0..n).for_each(|a| out[a] = m[a * n + a] * total / diag);
        }
    }
}

/// Symmetric sparsity pattern (lower triangle, CSC, sorted rows) over the free DOFs.
#[derive(Debug, Clone)]
pub struct SparsityPattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
}

impl SparsityPattern {
    /// Matrix dimension (free DOFs).
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The diagonal of the matrix with `values` on this pattern.
    pub fn diagonal(&self, values: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|j| {
                (self.col_ptr[j]..self.col_ptr[j + 1])
                    .find(|&p| self.row_idx[p] == j)
                    .map_or(0.0, |p| values[p])
            })
            .collect()
    }

    /// Values on this pattern of the diagonal matrix with diagonal `diag` (one per free
    /// DOF).
    pub fn diagonal_values(&self, diag: &[f64]) -> Vec<f64> {
        let mut values = vec![0.0; self.nnz()];
        for (j, d) in diag.iter().enumerate() {
            if let Some(p) = (self.col_ptr[j]..self.col_ptr[j + 1]).find(|&p| self.row_idx[p] == j)
            {
                values[p] = *d;
            }
        }
        values
    }

    /// Stored entries (lower triangle).
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// faer view of the pattern.
    pub fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx)
    }

    /// faer view of a matrix with this pattern and `values`.
    pub fn matrix<'a>(&'a self, values: &'a [f64]) -> SparseColMatRef<'a, usize, f64> {
        SparseColMatRef::new(self.symbolic(), values)
    }

    /// `y += A x` for the symmetric matrix stored as lower triangle `values`.
    pub fn sym_mul_add(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        for j in 0..self.n {
            let xj = x[j];
            let mut acc = 0.0;
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[p];
                let v = values[p];
                y[i] += v * xj;
                if i != j {
                    acc += v * x[i];
                }
            }
            y[j] += acc;
        }
    }

    /// `A x` for the symmetric matrix stored as lower triangle `values`.
    pub fn sym_mul(&self, values: &[f64], x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        self.sym_mul_add(values, x, &mut y);
        y
    }
}

/// A symmetric matrix on a [`SparsityPattern`] stored by full rows (both triangles), for the
/// products an explicit integrator takes at every step: rows are independent, so the product
/// runs on the worker threads and each row's sum keeps one order, whatever the thread count.
#[derive(Debug, Clone)]
pub struct SymmetricRows {
    row_ptr: Vec<usize>,
    col: Vec<u32>,
    values: Vec<f64>,
}

/// Rows per parallel task of [`SymmetricRows::mul`].
const ROWS_PER_TASK: usize = 512;

impl SymmetricRows {
    /// The full rows of the symmetric matrix stored as the lower triangle `values` of
    /// `pattern`, each row's columns ascending.
    pub fn new(pattern: &SparsityPattern, values: &[f64]) -> Self {
        let n = pattern.n;
        let mut row_ptr = vec![0usize; n + 1];
        for j in 0..n {
            for &i in &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
                row_ptr[i + 1] += 1;
                if i != j {
                    row_ptr[j + 1] += 1;
                }
            }
        }
        for i in 0..n {
            row_ptr[i + 1] += row_ptr[i];
        }
        let mut next = row_ptr[..n].to_vec();
        let mut col = vec![0u32; row_ptr[n]];
        let mut vals = vec![0.0; row_ptr[n]];
        // column j holds rows i ≥ j ascending, the diagonal first: a_ij goes to row i at
        // column j and, off the diagonal, to row j at column i. Visiting the columns in
        // order fills every row's columns ascending: those left of the diagonal from the
        // earlier columns, then the diagonal and those right of it from its own column.
        let mut put = |row: usize, c: usize, v: f64| {
            col[next[row]] = c as u32;
            vals[next[row]] = v;
            next[row] += 1;
        };
        for j in 0..n {
            for p in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                let i = pattern.row_idx[p];
                put(i, j, values[p]);
                if i != j {
                    put(j, i, values[p]);
                }
            }
        }
        Self {
            row_ptr,
            col,
            values: vals,
        }
    }

    /// `A x`, row by row on the worker threads.
    pub fn mul(&self, x: &[f64]) -> Vec<f64> {
        use rayon::prelude::*;
        let mut y = vec![0.0; self.row_ptr.len() - 1];
        y.par_chunks_mut(ROWS_PER_TASK)
            .enumerate()
            .for_each(|(chunk, out)| {
                let first = chunk * ROWS_PER_TASK;
                for (k, yi) in out.iter_mut().enumerate() {
                    let i = first + k;
                    let span = self.row_ptr[i]..self.row_ptr[i + 1];
                    *yi = self.col[span.clone()]
                        .iter()
                        .zip(&self.values[span])
                        .map(|(&c, v)| v * x[c as usize])
                        .sum();
                }
            });
        y
    }
}

/// Global assembler: pattern plus, per element, the value slot of each local
/// lower-triangle pair (`u32::MAX` if a DOF is constrained).
#[derive(Debug, Clone)]
pub struct Assembler {
    pattern: SparsityPattern,
    scatter: Vec<u32>,
    pairs: usize,
}

/// Element DOF → equation numbers.
fn element_equations(
    mesh: &TetMesh,
    dofs: &DofMap,
    e: usize,
    out: &mut [usize; MAX_DOFS],
) -> usize {
    let conn = mesh.element(e);
    for (a, &node) in conn.iter().enumerate() {
        for i in 0..3 {
            out[3 * a + i] = dofs.equation(3 * node + i);
        }
    }
    3 * conn.len()
}

impl Assembler {
    /// Builds the pattern (node adjacency expanded to 3×3 blocks) and the scatter map.
    pub fn new(mesh: &TetMesh, dofs: &DofMap) -> Self {
        let nn = mesh.n_nodes();
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); nn];
        for e in 0..mesh.n_elements() {
            let conn = mesh.element(e);
            for &a in conn {
                adj[a].extend(conn.iter().copied().filter(|&b| b >= a));
            }
        }
        let n = dofs.n_free();
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        let mut row_idx = Vec::new();
        for (a, list) in adj.iter_mut().enumerate() {
            list.sort_unstable();
            list.dedup();
            for i in 0..3 {
                if dofs.is_constrained(3 * a + i) {
                    continue;
                }
                for &b in list.iter() {
                    for j in 0..3 {
                        let eq = dofs.equation(3 * b + j);
                        if eq != CONSTRAINED && (b, j) >= (a, i) {
                            row_idx.push(eq);
                        }
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        let pattern = SparsityPattern {
            n,
            col_ptr,
            row_idx,
        };
        let nd = 3 * mesh.kind().nodes();
        let pairs = nd * (nd + 1) / 2;
        let mut scatter = vec![u32::MAX; pairs * mesh.n_elements()];
        scatter
            .par_chunks_mut(pairs)
            .enumerate()
            .for_each(|(e, map)| {
                let mut eqs = [0; MAX_DOFS];
                element_equations(mesh, dofs, e, &mut eqs);
                for a in 0..nd {
                    for b in 0..=a {
                        let (r, c) = (eqs[a].max(eqs[b]), eqs[a].min(eqs[b]));
                        if eqs[a] == CONSTRAINED || eqs[b] == CONSTRAINED {
                            continue;
                        }
                        let col = &pattern.row_idx[pattern.col_ptr[c]..pattern.col_ptr[c + 1]];
                        let p =
                            pattern.col_ptr[c] + col.binary_search(&r).expect("entry in pattern");
                        map[a * (a + 1) / 2 + b] = u32::try_from(p).expect("nnz fits u32");
                    }
                }
            });
        Self {
            pattern,
            scatter,
            pairs,
        }
    }

    /// The sparsity pattern.
    pub fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }

    /// Assembles the values of `Σ_e kernel(e)` (element matrices row-major `3n × 3n`) on the pattern.
    pub fn assemble(
        &self,
        mesh: &TetMesh,
        kernel: impl Fn(&[[f64; 3]], &mut [f64]) + Sync,
    ) -> Vec<f64> {
        let nd = 3 * mesh.kind().nodes();
        let mut values = vec![0.0; self.pattern.nnz()];
        let mut buf = vec![0.0; CHUNK * nd * nd];
        for start in (0..mesh.n_elements()).step_by(CHUNK) {
            let count = CHUNK.min(mesh.n_elements() - start);
            buf[..count * nd * nd]
                .par_chunks_mut(nd * nd)
                .enumerate()
                .for_each(|(k, ke)| {
                    kernel(&mesh.element_coords(start + k), ke);
                });
            for k in 0..count {
                let ke = &buf[k * nd * nd..(k + 1) * nd * nd];
                let map = &self.scatter[(start + k) * self.pairs..(start + k + 1) * self.pairs];
                for a in 0..nd {
                    for b in 0..=a {
                        let p = map[a * (a + 1) / 2 + b];
                        if p != u32::MAX {
                            values[p as usize] += ke[a * nd + b];
                        }
                    }
                }
            }
        }
        values
    }
}

/// Full DOF vector `Σ_e kernel(e) u_e` (element matrices row-major) for a full DOF vector `u`.
pub fn element_products(
    mesh: &TetMesh,
    u: &[f64],
    kernel: impl Fn(&[[f64; 3]], &mut [f64]) + Sync,
) -> Vec<f64> {
    let nen = mesh.kind().nodes();
    let nd = 3 * nen;
    let mut out = vec![0.0; u.len()];
    let mut buf = vec![0.0; CHUNK * nd];
    for start in (0..mesh.n_elements()).step_by(CHUNK) {
        let count = CHUNK.min(mesh.n_elements() - start);
        buf[..count * nd]
            .par_chunks_mut(nd)
            .enumerate()
            .for_each(|(k, fe)| {
                let e = start + k;
                let mut ke = [0.0; MAX_DOFS * MAX_DOFS];
                kernel(&mesh.element_coords(e), &mut ke);
                let conn = mesh.element(e);
                for a in 0..nd {
                    fe[a] = (0..nd)
                        .map(|b| ke[a * nd + b] * u[3 * conn[b / 3] + b % 3])
                        .sum();
                }
            });
        for k in 0..count {
            for (a, &node) in mesh.element(start + k).iter().enumerate() {
                for i in 0..3 {
                    out[3 * node + i] += buf[k * nd + 3 * a + i];
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::YoungPoisson;

    #[test]
    fn full_rows_give_the_symmetric_product_on_any_thread_count() {
        let (model, _, _) = crate::solver::tests::tip_loaded_cantilever();
        let (p, k) = (model.pattern(), model.stiffness_values());
        let rows = SymmetricRows::new(p, k);
        let x: Vec<f64> = (0..p.dim())
            .map(|i| ((i * 7919) % 101) as f64 - 50.0)
            .collect();
        let (y, z) = (p.sym_mul(k, &x), rows.mul(&x));
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in y.iter().zip(&z) {
            assert!((a - b).abs() <= 1e-13 * scale, "{a} against {b}");
        }
        // each row's columns ascending, and the same bits on one thread and two
        assert!(
            (0..p.dim()).all(|i| rows.col[rows.row_ptr[i]..rows.row_ptr[i + 1]]
                .windows(2)
                .all(|w| w[0] < w[1]))
        );
        let on = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| rows.mul(&x))
        };
        assert_eq!(on(1), on(2));
    }

    #[test]
    fn rigid_modes_and_mass_totals() {
        let lame: LameParameters = YoungPoisson {
            young: 1.0,
            poisson: 0.3,
        }
        .into();
        let x = [
            [0.1, 0.0, 0.0],
            [1.0, 0.2, 0.0],
            [0.0, 1.1, 0.1],
            [0.2, 0.1, 0.9],
        ];
        for kind in [ElementKind::Tet4, ElementKind::Tet10] {
            let mut xs = [[0.0; 3]; MAX_NODES];
            xs[..4].copy_from_slice(&x);
            for (k, [a, b]) in crate::element::EDGES.iter().enumerate() {
                xs[4 + k] = std::array::from_fn(|d| 0.5 * (x[*a][d] + x[*b][d]));
            }
            let n = kind.nodes();
            let nd = 3 * n;
            let mut k = vec![0.0; nd * nd];
            stiffness_into(kind, &xs, &lame, &mut k);
            // translations and a rotation about z produce no force
            for mode in 0..4 {
                let u: Vec<f64> = (0..nd)
                    .map(|d| match mode {
                        0..=2 => f64::from(u8::from(d % 3 == mode)),
                        _ => match d % 3 {
                            0 => -xs[d / 3][1],
                            1 => xs[d / 3][0],
                            _ => 0.0,
                        },
                    })
                    .collect();
                for r in 0..nd {
                    let f: f64 = (0..nd).map(|c| k[r * nd + c] * u[c]).sum();
                    assert!(f.abs() < 1e-13, "{kind:?} mode {mode}: {f}");
                }
            }
            let mut m = vec![0.0; nd * nd];
            mass_into(kind, &xs, 2.0, &mut m);
            let vol = {
                let mut g = [[0.0; 3]; MAX_NODES];
                physical_gradients(kind, &xs, [0.25; 3], &mut g) / 6.0
            };
            let total: f64 = m.iter().sum::<f64>() / 3.0;
            assert!((total - 2.0 * vol).abs() < 1e-14);
            let mut l = [0.0; MAX_NODES];
            lumped_mass_into(kind, &xs, 2.0, &mut l);
            assert!(l[..n].iter().all(|&v| v > 0.0));
            assert!((l[..n].iter().sum::<f64>() - 2.0 * vol).abs() < 1e-14);
        }
    }
}
