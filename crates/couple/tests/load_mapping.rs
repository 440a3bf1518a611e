//! Contact force to nodal forces on 3- and 6-node faces (issue 24, item 2).
//!
//! - Partition of unity and first moments: the nodal forces of one contact sum to its force
//!   and have its moment about any point, for every sub-triangle of every boundary face of
//!   a TET4 and a TET10 box (flat faces, mid-side nodes at mid-side: exact, so the tolerance
//!   is rounding, 1e-14 relative to |x| |F|).
//! - Consistent load: a uniform traction t on a face, integrated as point contacts with a rule
//!   exact for the face's shape functions (the 3-point edge-midpoint rule on each of a 6-node
//!   face's four sub-triangles, on which the quadratic functions are quadratic; the centroid
//!   for a 3-node face), gives the consistent nodal load: tA/3 at each corner of a 3-node face;
//!   zero at the corners and tA/3 at each mid-side of a 6-node face (Zienkiewicz & Taylor,
//!   *The Finite Element Method*, vol. 1, the 6-node triangle). Tolerance 1e-14 relative to |t| A.
use nalgebra::Vector3;
use tephra_couple::prelude::*;
use tephra_dem::walls::ContactLoad;
use tephra_fem::prelude::*;

type V3 = Vector3<f64>;

/// The whole boundary of a 0.3 × 0.2 × 0.1 m box (2 × 2 × 1 cells) as a loaded surface.
fn box_surface(kind: ElementKind) -> LoadedSurface {
    let mesh = box_mesh(kind, [0.3, 0.2, 0.1], [2, 2, 1]).unwrap();
    let all: Vec<usize> = (0..mesh.n_nodes()).collect();
    let material = ElasticMaterial::try_new(69e9, 0.334, 2700.0).unwrap();
    let model = FemModel::try_new(mesh, material, &Constraints::new()).unwrap();
    LoadedSurface::try_new(&model, &all).unwrap()
}

/// The point of wall triangle `t` at `b` [m].
fn point(s: &LoadedSurface, t: usize, b: [f64; 3]) -> V3 {
    let x = s.reference_positions();
    (0..3).map(|k| x[s.triangles()[t][k] as usize] * b[k]).sum()
}

/// The nodal forces of `loads`, one per wall vertex [N].
fn nodal(s: &LoadedSurface, loads: &[ContactLoad]) -> Vec<V3> {
    let mut out = vec![V3::zeros(); s.nodes().len()];
    s.add_nodal_forces(loads, &mut out);
    out
}

#[test]
fn one_contact_keeps_its_force_and_moment() {
    let force = V3::new(1.3, -0.7, 2.1);
    let about = V3::new(0.7, -1.1, 0.4);
    let spots = [
        [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
        [0.1, 0.2, 0.7],
        [0.6, 0.3, 0.1],
        [1.0, 0.0, 0.0],
        [0.0, 0.25, 0.75],
    ];
    for kind in [ElementKind::Tet4, ElementKind::Tet10] {
        let s = box_surface(kind);
        let x = s.reference_positions();
        let mut worst = 0.0f64;
        for t in 0..s.triangles().len() {
            for b in spots {
                let load = ContactLoad {
                    triangle: t as u32,
                    barycentric: b,
                    force,
                    ..Default::default()
                };
                let f = nodal(&s, &[load]);
                let sum: V3 = f.iter().sum();
                let moment: V3 = f.iter().zip(x).map(|(f, x)| (x - about).cross(f)).sum();
                let expected = (point(&s, t, b) - about).cross(&force);
                let scale = force.norm() * (1.0 + about.norm());
                let err =
                    ((sum - force).norm() / force.norm()).max((moment - expected).norm() / scale);
                assert!(err < 1e-14, "{kind:?} triangle {t} at {b:?}: {err:e}");
                worst = worst.max(err);
                let (_, w) = s.weights(t as u32, &b);
                let unity: f64 = w[..s.nodes_per_face()].iter().sum();
                assert!((unity - 1.0).abs() < 1e-15, "{kind:?} {t} {b:?}: {unity}");
            }
        }
        println!(
            "{kind:?}: {} triangles, worst relative error {worst:e}",
            s.triangles().len()
        );
    }
}

#[test]
fn uniform_traction_gives_the_consistent_nodal_load() {
    let traction = V3::new(0.2, -0.5, 1.0);
    for kind in [ElementKind::Tet4, ElementKind::Tet10] {
        let s = box_surface(kind);
        let x = s.reference_positions();
        let area = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|v| x[v as usize]);
            0.5 * (b - a).cross(&(c - a)).norm()
        };
        let rule: &[([f64; 3], f64)] = match kind {
            ElementKind::Tet4 => &[([1.0 / 3.0; 3], 1.0)],
            ElementKind::Tet10 => &[
                ([0.5, 0.5, 0.0], 1.0 / 3.0),
                ([0.0, 0.5, 0.5], 1.0 / 3.0),
                ([0.5, 0.0, 0.5], 1.0 / 3.0),
            ],
        };
        for f in 0..s.face_count() {
            let tris: Vec<usize> = (0..s.triangles().len())
                .filter(|&t| s.parent_face(t as u32) == f)
                .collect();
            let face_area: f64 = tris.iter().map(|&t| area(&s.triangles()[t])).sum();
            let loads: Vec<ContactLoad> = tris
                .iter()
                .flat_map(|&t| {
                    let a = area(&s.triangles()[t]);
                    rule.iter().map(move |&(b, w)| ContactLoad {
                        triangle: t as u32,
                        barycentric: b,
                        force: traction * (w * a),
                        ..Default::default()
                    })
                })
                .collect();
            let got = nodal(&s, &loads);
            let scale = traction.norm() * face_area;
            for (a, &v) in s.face_vertices(f).iter().enumerate() {
                let share = match (kind, a) {
                    (ElementKind::Tet10, 0..=2) => 0.0,
                    _ => 1.0 / 3.0,
                };
                let err = (got[v as usize] - traction * (share * face_area)).norm() / scale;
                assert!(err < 1e-14, "{kind:?} face {f} node {a}: {err:e}");
            }
            let elsewhere: f64 = got
                .iter()
                .enumerate()
                .filter(|(v, _)| !s.face_vertices(f).contains(&(*v as u32)))
                .map(|(_, g)| g.norm())
                .sum();
            assert_eq!(elsewhere, 0.0, "{kind:?} face {f}");
        }
    }
}
