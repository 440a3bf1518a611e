//! The clamped plate of physics.md §11 against CalculiX 2.20 on the identical mesh (TET10
//! 6 × 6 × 2 and TET4 10 × 10 × 2): tephra reads back the deck ccx solved
//! (`tests/data/calculix/`, made by its `make.sh`: mesh, fixed nodes, material, `*DLOAD`
//! faces) and compares
//! - the static displacement of every node, component by component, with ccx's printed value
//!   to half a unit of its last printed digit (ccx prints 7 significant digits) plus 1e-12 of
//!   the largest displacement for the solvers' round-off. Measured: at most 1.00 half-unit
//!   (1.6e-7 of max |u|), i.e. the agreement is exactly what the printed digits allow.
//! - the 6 lowest eigenfrequencies to half a unit of ccx's 7th digit. ccx integrates the mass
//!   with the stiffness rule (1 point for C3D4: one C3D4 with one free DOF has the effective
//!   mass ρV/16, against the exact ρV/10; 4 points for C3D10, where the mass needs degree 4),
//!   so its frequencies lie 0.04–2 % above tephra's exactly integrated consistent mass. The
//!   test assembles ccx's mass through tephra's public kernels and iterates tephra's modes
//!   against it (6 subspace iterations): measured within 0.76 half-units, every mode.

use nalgebra::{DMatrix, SymmetricEigen};
use tephra_fem::assembly::Assembler;
use tephra_fem::element::{physical_gradients, MAX_NODES};
use tephra_fem::prelude::*;

/// Subspace iterations with ccx's mass.
const ITERATIONS: usize = 6;

/// Keyword line and data lines of each `*KEYWORD` block of an Abaqus deck.
fn blocks(deck: &str) -> Vec<(String, Vec<&str>)> {
    let mut out: Vec<(String, Vec<&str>)> = Vec::new();
    for line in deck.lines() {
        if let Some(keyword) = line.strip_prefix('*') {
            out.push((keyword.to_uppercase(), Vec::new()));
        } else if let Some(block) = out.last_mut() {
            block.1.push(line);
        }
    }
    out
}

/// The comma-separated fields of a data line.
fn fields(line: &str) -> Vec<&str> {
    line.split(',').map(str::trim).collect()
}

/// The consistent mass \[kg\] integrated as CalculiX integrates it, with the element's
/// stiffness rule (1 point for C3D4, 4 points for C3D10; one C3D4 with one free DOF shows
/// ccx's mass ρV/16 in its "total effective mass"), where tephra integrates exactly.
fn mass_with_stiffness_rule(model: &FemModel) -> Vec<f64> {
    let kind = model.mesh().kind();
    let (n, rho) = (kind.nodes(), model.material().density);
    let rule = kind.stiffness_rule();
    Assembler::new(model.mesh(), model.dofs()).assemble(model.mesh(), |x, out| {
        let nd = 3 * n;
        out[..nd * nd].fill(0.0);
        let (mut s, mut g) = ([0.0; MAX_NODES], [[0.0; 3]; MAX_NODES]);
        for (&xi, &w) in rule.points.iter().zip(rule.weights) {
            let c = rho * w * physical_gradients(kind, x, xi, &mut g);
            kind.shape(xi, &mut s);
            for a in 0..n {
                for b in 0..n {
                    for i in 0..3 {
                        out[(3 * a + i) * nd + 3 * b + i] += c * s[a] * s[b];
                    }
                }
            }
        }
    })
}

/// The lowest frequencies \[Hz\] of (K, `mass`), ascending: subspace iteration
/// (X ← K⁻¹ mass X, then Rayleigh–Ritz) for `iterations` rounds from `shapes` (full DOF
/// vectors), with `factor` the factorised reduced K.
fn subspace_frequencies(
    model: &FemModel,
    factor: &Factorization,
    shapes: &[Vec<f64>],
    mass: &[f64],
    iterations: usize,
) -> Vec<f64> {
    let (pattern, k) = (model.pattern(), model.stiffness_values());
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut x: Vec<Vec<f64>> = shapes.iter().map(|s| model.dofs().restrict(s)).collect();
    let p = x.len();
    let mut lambda = Vec::new();
    for _ in 0..iterations {
        for v in x.iter_mut() {
            *v = pattern.sym_mul(mass, v);
            factor.solve_in_place(v);
        }
        let (kx, mx): (Vec<_>, Vec<_>) = x
            .iter()
            .map(|v| (pattern.sym_mul(k, v), pattern.sym_mul(mass, v)))
            .unzip();
        let kr = DMatrix::from_fn(p, p, |i, j| dot(&x[i], &kx[j]));
        let mr = DMatrix::from_fn(p, p, |i, j| dot(&x[i], &mx[j]));
        let linv = mr.cholesky().unwrap().l().try_inverse().unwrap();
        let a = &linv * kr * linv.transpose();
        let eig = SymmetricEigen::new(0.5 * (&a + a.transpose()));
        let mut order: Vec<usize> = (0..p).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        lambda = order.iter().map(|&i| eig.eigenvalues[i]).collect();
        let coef = linv.transpose() * &eig.eigenvectors;
        x = order
            .iter()
            .map(|&c| {
                let mut v = vec![0.0; x[0].len()];
                for (r, xr) in x.iter().enumerate() {
                    v.iter_mut()
                        .zip(xr)
                        .for_each(|(d, s)| *d += coef[(r, c)] * s);
                }
                v
            })
            .collect();
    }
    lambda
        .iter()
        .map(|l| l.sqrt() / (2.0 * std::f64::consts::PI))
        .collect()
}

/// A deck read back: the model, the full load vector \[N\] and the `*DLOAD` faces as
/// (element, face) pairs, 0-based.
struct Deck {
    model: FemModel,
    load: Vec<f64>,
    dload_faces: Vec<(usize, usize)>,
}

fn read_deck(name: &str) -> Deck {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/calculix");
    let text = std::fs::read_to_string(format!("{dir}/{name}.inp")).unwrap();
    let (mut points, mut conn, mut fixed, mut dload) = (vec![], vec![], vec![], vec![]);
    let (mut kind, mut pressure, mut material) = (None, None, (0.0, 0.0, 0.0));
    for (keyword, lines) in blocks(&text) {
        let rows = lines.iter().map(|l| fields(l));
        if keyword.starts_with("NODE,") {
            for (i, f) in rows.enumerate() {
                assert_eq!(f[0].parse::<usize>().unwrap(), i + 1);
                points.push(std::array::from_fn(|d| f[d + 1].parse().unwrap()));
            }
        } else if keyword.starts_with("ELEMENT") {
            kind = Some(if keyword.contains("C3D10") {
                ElementKind::Tet10
            } else {
                ElementKind::Tet4
            });
            for f in rows {
                conn.extend(f[1..].iter().map(|n| n.parse::<usize>().unwrap() - 1));
            }
        } else if keyword == "NSET, NSET=FIX" {
            for f in rows {
                fixed.extend(f.iter().map(|n| n.parse::<usize>().unwrap() - 1));
            }
        } else if keyword == "ELASTIC" || keyword == "DENSITY" {
            let f = fields(lines[0]);
            if keyword == "ELASTIC" {
                (material.0, material.1) = (f[0].parse().unwrap(), f[1].parse().unwrap());
            } else {
                material.2 = f[0].parse().unwrap();
            }
        } else if keyword == "DLOAD" {
            for f in rows {
                let element = f[0].parse::<usize>().unwrap() - 1;
                let face = f[1].strip_prefix('P').unwrap().parse::<usize>().unwrap() - 1;
                let p: f64 = f[2].parse().unwrap();
                assert!(pressure.is_none_or(|q| q == p));
                pressure = Some(p);
                dload.push((element, face));
            }
        }
    }
    let mesh = TetMesh::try_new(kind.unwrap(), points, conn).unwrap();
    let top = mesh.nodes_on_box_face(BoxFace::ZMax, 1e-12);
    let mut bc = Constraints::new();
    bc.fix(&fixed, [true; 3]);
    let (e, nu, rho) = material;
    let model =
        FemModel::try_new(mesh, ElasticMaterial::try_new(e, nu, rho).unwrap(), &bc).unwrap();
    let load = model.pressure_load(&top, pressure.unwrap());
    Deck {
        model,
        load,
        dload_faces: dload,
    }
}

/// The numeric rows of a ccx `.dat` block that starts after the line containing `header`
/// and has `width` fields per row (blank lines skipped, ends at the first other line).
fn dat_rows(name: &str, header: &str, width: usize) -> Vec<Vec<String>> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/calculix");
    let text = std::fs::read_to_string(format!("{dir}/{name}.dat")).unwrap();
    text.lines()
        .skip_while(|l| !l.contains(header))
        .skip(1)
        .map(|l| l.split_whitespace().map(String::from).collect::<Vec<_>>())
        .filter(|f| !f.is_empty())
        .skip_while(|f| f.len() != width || f[0].parse::<usize>().is_err())
        .take_while(|f| f.len() == width && f[0].parse::<usize>().is_ok())
        .collect()
}

/// Half a unit of the last printed digit of a ccx number in E format (e.g. `-1.777694E-07`,
/// `0.6711486E+03`).
fn half_unit(printed: &str) -> f64 {
    let (mantissa, exponent) = printed.split_once('E').unwrap();
    let decimals = mantissa.split_once('.').unwrap().1.len() as i32;
    0.5 * 10f64.powi(exponent.parse::<i32>().unwrap() - decimals)
}

fn compare(name: &str, kind: ElementKind) {
    let deck = read_deck(name);
    let model = &deck.model;
    assert_eq!(model.mesh().kind(), kind);
    // tephra loads the same faces as ccx's *DLOAD list
    let top = model.mesh().nodes_on_box_face(BoxFace::ZMax, 1e-12);
    let mut ours: Vec<(usize, usize)> = model
        .surface()
        .triangles_in_set(&top)
        .into_iter()
        .map(|t| model.surface().faces[t])
        .collect();
    let mut theirs = deck.dload_faces.clone();
    ours.sort_unstable();
    theirs.sort_unstable();
    assert_eq!(ours, theirs);

    let solver = StaticSolver::try_new(model).unwrap();
    let u = solver.solve(model, &deck.load);
    let u_max = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rows = dat_rows(name, "displacements", 4);
    assert_eq!(rows.len(), model.mesh().n_nodes());
    let (mut worst, mut worst_abs): (f64, f64) = (0.0, 0.0);
    for (n, row) in rows.iter().enumerate() {
        assert_eq!(row[0].parse::<usize>().unwrap(), n + 1);
        for d in 0..3 {
            let ccx: f64 = row[d + 1].parse().unwrap();
            let diff = (u[3 * n + d] - ccx).abs();
            worst = worst.max(diff / half_unit(&row[d + 1]));
            worst_abs = worst_abs.max(diff / u_max);
            assert!(
                diff <= half_unit(&row[d + 1]) + 1e-12 * u_max,
                "{name} node {} component {d}: tephra {:e}, ccx {ccx:e}",
                n + 1,
                u[3 * n + d]
            );
        }
    }

    // ccx's frequencies with ccx's mass: subspace iteration from tephra's 12 lowest modes
    let freq = dat_rows(
        &format!("{name}_freq"),
        "E I G E N V A L U E   O U T P U T",
        5,
    );
    let modes = natural_frequencies_with(model, solver.factorization(), 12, 1e-14).unwrap();
    let ritz = subspace_frequencies(
        model,
        solver.factorization(),
        &modes.shapes,
        &mass_with_stiffness_rule(model),
        ITERATIONS,
    );
    let mut worst_f: f64 = 0.0;
    for ((row, f), f_ritz) in freq.iter().zip(&modes.frequencies).zip(&ritz) {
        let ccx: f64 = row[3].parse().unwrap();
        worst_f = worst_f.max((f_ritz - ccx).abs() / half_unit(&row[3]));
        println!(
            "{name}: f = {f:.4} Hz (exact consistent mass), {f_ritz:.4} Hz (ccx's mass rule), ccx {ccx} Hz"
        );
    }
    println!(
        "{name}: {} nodes, max |u − u_ccx| = {worst:.2} half-units of ccx's last digit ({worst_abs:.1e} of max |u|); frequencies with ccx's mass within {worst_f:.2} half-units",
        rows.len()
    );
    assert!(worst_f <= 1.0, "{name}: frequencies {worst_f}");
}

#[test]
fn tet10_plate_matches_calculix_node_by_node() {
    compare("plate_tet10_6x6x2", ElementKind::Tet10);
}

#[test]
fn tet4_plate_matches_calculix_node_by_node() {
    compare("plate_tet4_10x10x2", ElementKind::Tet4);
}
