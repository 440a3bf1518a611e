//! Mesh geometry, index and contact rules.
use super::*;
use std::time::{Duration, Instant};

fn v(x: f64, y: f64, z: f64) -> V3 {
    V3::new(x, y, z)
}

/// xorshift64*, uniform in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn contacts(mesh: &TriangleMesh, c: V3, r: f64, reach: f64) -> Vec<MeshContact> {
    let (mut scratch, mut out) = (Vec::new(), Vec::new());
    mesh.sphere_contacts(&c, r, reach, &mut scratch, &mut out);
    out
}

/// Unit square in z = 0, diagonal 0–2.
fn square() -> TriangleMesh {
    let verts = vec![v(0., 0., 0.), v(1., 0., 0.), v(1., 1., 0.), v(0., 1., 0.)];
    TriangleMesh::try_new(verts, vec![[0, 1, 2], [0, 2, 3]]).unwrap()
}

/// `n × n` squares of side `1/n` in z = 0, interior vertices jittered in the plane.
fn floor(n: usize, jitter: f64, rng: &mut Rng) -> TriangleMesh {
    let h = 1.0 / n as f64;
    let mut verts = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let interior = i > 0 && i < n && j > 0 && j < n;
            let (dx, dy) = if interior {
                (
                    jitter * h * (rng.next() - 0.5),
                    jitter * h * (rng.next() - 0.5),
                )
            } else {
                (0.0, 0.0)
            };
            verts.push(v(i as f64 * h + dx, j as f64 * h + dy, 0.0));
        }
    }
    let id = |i: usize, j: usize| (i + (n + 1) * j) as u32;
    let mut tris = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                tris.extend([[a, b, c], [a, c, d]]);
            } else {
                tris.extend([[a, b, d], [b, c, d]]);
            }
        }
    }
    TriangleMesh::try_new(verts, tris).unwrap()
}

fn unit_cube() -> TriangleMesh {
    let verts: Vec<V3> = (0..8)
        .map(|i| v((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let tris = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    TriangleMesh::try_new(verts, tris).unwrap()
}

#[test]
fn closest_point_regions() {
    let (a, b, c) = (v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.));
    let cases = [
        (
            v(-1., -1., 1.),
            v(0., 0., 0.),
            [1., 0., 0.],
            Feature::Vertex(0),
        ),
        (
            v(2., -1., 0.),
            v(1., 0., 0.),
            [0., 1., 0.],
            Feature::Vertex(1),
        ),
        (
            v(-1., 2., 5.),
            v(0., 1., 0.),
            [0., 0., 1.],
            Feature::Vertex(2),
        ),
        (
            v(0.5, -1., 3.),
            v(0.5, 0., 0.),
            [0.5, 0.5, 0.],
            Feature::Edge(0),
        ),
        (
            v(1., 1., 0.),
            v(0.5, 0.5, 0.),
            [0., 0.5, 0.5],
            Feature::Edge(1),
        ),
        (
            v(-1., 0.25, 2.),
            v(0., 0.25, 0.),
            [0.75, 0., 0.25],
            Feature::Edge(2),
        ),
        (
            v(0.25, 0.25, -2.),
            v(0.25, 0.25, 0.),
            [0.5, 0.25, 0.25],
            Feature::Face,
        ),
    ];
    for (p, q, bary, feature) in cases {
        let (got, got_bary, got_feature) = closest_point_on_triangle(&p, &a, &b, &c);
        assert!((got - q).norm() < 1e-15, "{p:?}: {got:?}");
        assert_eq!(got_feature, feature, "{p:?}");
        for k in 0..3 {
            assert!((got_bary[k] - bary[k]).abs() < 1e-15, "{p:?}: {got_bary:?}");
        }
    }
}

#[test]
fn rejects_bad_meshes() {
    let verts = vec![v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.), v(2., 0., 0.)];
    assert_eq!(
        TriangleMesh::try_new(verts.clone(), vec![[0, 1, 2], [0, 1, 7]]).unwrap_err(),
        MeshError::IndexOutOfRange {
            triangle: 1,
            index: 7,
            vertices: 4
        }
    );
    let err = TriangleMesh::try_new(verts.clone(), vec![[0, 1, 2], [0, 1, 3]]).unwrap_err();
    assert!(
        matches!(err, MeshError::Degenerate { triangle: 1, .. }),
        "{err}"
    );
    let err = TriangleMesh::try_new(verts.clone(), vec![[0, 2, 2]]).unwrap_err();
    assert!(
        matches!(err, MeshError::Degenerate { triangle: 0, .. }),
        "{err}"
    );
    assert_eq!(
        TriangleMesh::try_new(verts, vec![]).unwrap_err(),
        MeshError::Empty
    );
    let mut mesh = square();
    let moved = [v(0., 0., 0.), v(1., 0., 0.), v(2., 0., 0.), v(0., 1., 0.)];
    let err = mesh.set_vertex_positions(&moved).unwrap_err();
    assert!(
        matches!(err, MeshError::Degenerate { triangle: 0, .. }),
        "{err}"
    );
    assert_eq!(mesh.vertices()[2], v(1., 1., 0.));
    assert_eq!(mesh.normals()[0], v(0., 0., 1.));
    assert_eq!(
        mesh.set_vertex_velocities(&[V3::zeros()]).unwrap_err(),
        MeshError::LengthMismatch {
            expected: 4,
            got: 1
        }
    );
}

#[test]
fn square_floor_gives_one_contact_on_diagonal_corner_and_face() {
    let mesh = square();
    let (r, h) = (0.1, 0.093);
    let spots = [
        (v(0.5, 0.5, h), Feature::Edge(2), vec![0, 1]),
        (v(0.0, 0.0, h), Feature::Vertex(0), vec![0, 1]),
        (v(1.0, 1.0, h), Feature::Vertex(2), vec![0, 1]),
        (v(2. / 3., 1. / 3., h), Feature::Face, vec![0]),
        (v(0.3, 0.3, -h), Feature::Edge(2), vec![0, 1]),
    ];
    for (c, feature, owners) in spots {
        let found = contacts(&mesh, c, r, 0.0);
        assert_eq!(found.len(), 1, "{c:?}: {found:?}");
        let k = found[0];
        assert!((k.overlap - (r - h)).abs() < 1e-12, "{c:?}: {k:?}");
        assert!((k.normal - v(0., 0., c.z.signum())).norm() < 1e-12, "{c:?}");
        assert!((k.point - v(c.x, c.y, 0.0)).norm() < 1e-12, "{c:?}");
        assert_eq!(k.feature, feature, "{c:?}");
        assert_eq!(mesh.owners(&k), &owners[..], "{c:?}");
    }
    // Within reach but not touching; beyond reach.
    assert_eq!(contacts(&mesh, v(0.5, 0.5, 0.12), r, 0.03).len(), 1);
    assert!(contacts(&mesh, v(0.5, 0.5, 0.12), r, 0.01).is_empty());
}

#[test]
fn rolling_across_a_jittered_floor_has_one_plane_contact() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut mesh = floor(20, 0.6, &mut rng);
    assert_eq!(mesh.triangle_count(), 800);
    let (r, reach) = (0.03, 0.004);
    mesh.build_index(r + reach);
    let (mut scratch, mut out) = (Vec::new(), Vec::new());
    let steps = 20_000;
    let mut features = [0usize; 3];
    let (mut crossings, mut last) = (0usize, u32::MAX);
    for s in 0..=steps {
        let f = s as f64 / steps as f64;
        let h = 0.0285 + 0.001 * (7.0 * f).sin();
        let c = v(0.07 + 0.86 * f, 0.11 + 0.8 * f * f, h);
        mesh.sphere_contacts(&c, r, reach, &mut scratch, &mut out);
        assert_eq!(out.len(), 1, "step {s} {c:?}: {out:?}");
        let k = out[0];
        assert!((k.overlap - (r - h)).abs() < 1e-12, "step {s}: {k:?}");
        assert!((k.normal - v(0., 0., 1.)).norm() < 1e-12, "step {s}: {k:?}");
        assert!(
            (k.point - v(c.x, c.y, 0.)).norm() < 1e-12,
            "step {s}: {k:?}"
        );
        features[k.feature.dimension() as usize] += 1;
        crossings += (k.triangle != last) as usize;
        last = k.triangle;
    }
    assert!(crossings > 40, "{crossings}");
    // Exactly over a vertex and an edge, where every owner reports the same point.
    let vtx = mesh.vertices()[5 + 21 * 7];
    let edge = 0.5 * (mesh.vertices()[5 + 21 * 7] + mesh.vertices()[6 + 21 * 7]);
    for p in [vtx, edge] {
        let c = p + v(0., 0., 0.02);
        mesh.sphere_contacts(&c, r, reach, &mut scratch, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!((out[0].overlap - 0.01).abs() < 1e-12);
        assert!(out[0].feature != Feature::Face, "{out:?}");
        features[out[0].feature.dimension() as usize] += 1;
    }
    println!(
        "rolling: {steps} steps, {crossings} triangles visited, contacts by feature \
         [vertex, edge, face] = {features:?}"
    );
}

#[test]
fn concave_corner_gives_two_contacts() {
    // Floor z = 0 and wall x = 0 sharing the edge x = z = 0.
    let verts = vec![
        v(0., 0., 0.),
        v(1., 0., 0.),
        v(1., 1., 0.),
        v(0., 1., 0.),
        v(0., 0., 1.),
        v(0., 1., 1.),
    ];
    let tris = vec![[0, 1, 2], [0, 2, 3], [0, 3, 5], [0, 5, 4]];
    let mesh = TriangleMesh::try_new(verts, tris).unwrap();
    let (r, h) = (0.1, 0.08);
    let found = contacts(&mesh, v(h, 0.5, h), r, 0.0);
    assert_eq!(found.len(), 2, "{found:?}");
    let mut normals: Vec<V3> = found.iter().map(|k| k.normal).collect();
    normals.sort_by(|a, b| a.x.total_cmp(&b.x));
    assert!((normals[0] - v(0., 0., 1.)).norm() < 1e-12);
    assert!((normals[1] - v(1., 0., 0.)).norm() < 1e-12);
    for k in &found {
        assert!((k.overlap - (r - h)).abs() < 1e-12, "{k:?}");
        assert_eq!(k.feature, Feature::Face);
    }
    // Far from the wall, only the floor.
    assert_eq!(contacts(&mesh, v(0.5, 0.5, h), r, 0.0).len(), 1);
}

#[test]
fn shallow_concave_fold_gives_the_deeper_contact() {
    // Two facets folded up by ±5° about the y axis (a drum seen from inside).
    let t = 5f64.to_radians();
    let verts = vec![
        v(0., 0., 0.),
        v(0., 1., 0.),
        v(t.cos(), 0., t.sin()),
        v(t.cos(), 1., t.sin()),
        v(-t.cos(), 0., t.sin()),
        v(-t.cos(), 1., t.sin()),
    ];
    let tris = vec![[0, 2, 3], [0, 3, 1], [0, 1, 5], [0, 5, 4]];
    let mut mesh = TriangleMesh::try_new(verts, tris).unwrap();
    let r = 0.1;
    let plane = |c: V3, sign: f64| (c - v(0., 0., 0.)).dot(&v(-sign * t.sin(), 0., t.cos()));
    let mut previous: Option<f64> = None;
    for k in 0..=200 {
        let c = v(-0.05 + 0.1 * k as f64 / 200.0, 0.5, 0.09);
        let found = contacts(&mesh, c, r, 0.0);
        assert_eq!(found.len(), 1, "{c:?}: {found:?}");
        let expected = r - plane(c, 1.0).min(plane(c, -1.0));
        assert!(
            (found[0].overlap - expected).abs() < 1e-12,
            "{c:?}: {found:?}"
        );
        if let Some(p) = previous {
            assert!((found[0].overlap - p).abs() < 1e-4, "jump at {c:?}");
        }
        previous = Some(found[0].overlap);
    }
    mesh.set_coplanar_angle(0.0);
    assert_eq!(contacts(&mesh, v(0., 0.5, 0.09), r, 0.0).len(), 2);
}

#[test]
fn nearly_flat_saddle_gives_one_contact() {
    // Four triangles around a vertex, the outer vertices alternately raised and lowered by
    // 1 % of their distance: a saddle (convex ridges along x, concave valleys along y)
    // whose face normals differ by 1.6°, far below the coplanar angle. A sphere anywhere
    // over it presses on one surface patch, as on a plane; two contacts (an edge or vertex
    // on a ridge and a face beside it) would count its overlap twice.
    let e = 0.01;
    let verts = vec![
        v(0., 0., 0.),
        v(1., 0., e),
        v(0., 1., -e),
        v(-1., 0., e),
        v(0., -1., -e),
    ];
    let tris = vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]];
    let mesh = TriangleMesh::try_new(verts, tris).unwrap();
    let r = 0.1;
    let mut counts = [0usize; 3];
    for i in 0..=40 {
        for j in 0..=40 {
            let (x, y) = (-0.2 + 0.01 * i as f64, -0.2 + 0.01 * j as f64);
            let found = contacts(&mesh, v(x, y, 0.095), r, 0.0);
            counts[found.len().min(2)] += 1;
        }
    }
    assert_eq!(counts, [0, 41 * 41, 0], "spheres with [0, 1, ≥ 2] contacts");
}

#[test]
fn convex_box_edge_and_corner_give_one_contact() {
    let mesh = unit_cube();
    let (r, a) = (0.3, 0.1);
    let s = 2f64.sqrt();
    let spots = [
        (v(1. + a, 0.5, 1. + a), a * s, v(1., 0., 1.) / s),
        (v(1. + a, 0.37, 1. + a), a * s, v(1., 0., 1.) / s),
        (
            v(1. + a, 1. + a, 1. + a),
            a * 3f64.sqrt(),
            v(1., 1., 1.) / 3f64.sqrt(),
        ),
        (v(0.9, 0.6, 1. + a), a, v(0., 0., 1.)),
        (v(0.5, -a, 0.5), a, v(0., -1., 0.)),
    ];
    for (c, d, n) in spots {
        let found = contacts(&mesh, c, r, 0.0);
        assert_eq!(found.len(), 1, "{c:?}: {found:?}");
        assert!(
            (found[0].overlap - (r - d)).abs() < 1e-12,
            "{c:?}: {found:?}"
        );
        assert!((found[0].normal - n).norm() < 1e-12, "{c:?}: {found:?}");
    }
    let edge = contacts(&mesh, v(1. + a, 0.5, 1. + a), r, 0.0)[0];
    assert_eq!(mesh.owners(&edge).len(), 2);
    let corner = contacts(&mesh, v(1. + a, 1. + a, 1. + a), r, 0.0)[0];
    assert!(matches!(corner.feature, Feature::Vertex(_)));
    assert!(mesh.owners(&corner).len() >= 3);
}

/// A bumpy height field of `2 nx ny` triangles over [0, 2] × [0, 1].
fn bumpy(nx: usize, ny: usize) -> TriangleMesh {
    let mut verts = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let (x, y) = (2.0 * i as f64 / nx as f64, j as f64 / ny as f64);
            verts.push(v(x, y, 0.05 * (9.0 * x).sin() * (7.0 * y).cos()));
        }
    }
    let id = |i: usize, j: usize| (i + (nx + 1) * j) as u32;
    let tris = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .flat_map(|(i, j)| {
            [
                [id(i, j), id(i + 1, j), id(i + 1, j + 1)],
                [id(i, j), id(i + 1, j + 1), id(i, j + 1)],
            ]
        })
        .collect();
    TriangleMesh::try_new(verts, tris).unwrap()
}

#[test]
fn index_matches_brute_force() {
    let mut mesh = bumpy(100, 50);
    assert_eq!(mesh.triangle_count(), 10_000);
    let (r_max, reach) = (0.02, 0.002);
    let all: Vec<u32> = (0..mesh.triangle_count() as u32).collect();
    let mut rng = Rng(12345);
    let (mut scratch, mut indexed, mut brute) = (Vec::new(), Vec::new(), Vec::new());
    for radius in [r_max + reach, 0.0] {
        mesh.build_index(radius);
        let (mut tested, mut touching, queries) = (0usize, 0usize, 10_000);
        let (mut t_index, mut t_brute) = (Duration::ZERO, Duration::ZERO);
        for _ in 0..queries {
            let c = v(
                2.2 * rng.next() - 0.1,
                1.2 * rng.next() - 0.1,
                0.14 * rng.next() - 0.07,
            );
            let r = r_max * (0.25 + 0.75 * rng.next());
            let start = Instant::now();
            mesh.sphere_contacts(&c, r, reach, &mut scratch, &mut indexed);
            t_index += start.elapsed();
            tested += scratch.len();
            assert!(scratch.windows(2).all(|w| w[0] < w[1]));
            let start = Instant::now();
            mesh.contacts_among(&c, r, reach, &all, &mut brute);
            t_brute += start.elapsed();
            assert_eq!(indexed, brute, "{c:?} {r}");
            touching += !indexed.is_empty() as usize;
        }
        println!(
            "index radius {radius}: cell {:.4} m, dims {:?}, mean triangles tested {:.2} \
             of 10000, {touching} of {queries} queries touching; {:.3} µs per query \
             (brute force {:.1} µs)",
            mesh.index.cell,
            mesh.index.dims,
            tested as f64 / queries as f64,
            t_index.as_secs_f64() * 1e6 / queries as f64,
            t_brute.as_secs_f64() * 1e6 / queries as f64,
        );
        assert!(tested < 40 * queries);
    }
}

#[test]
fn a_driven_mesh_keeps_its_index_within_the_slack_and_finds_every_contact() {
    // a bending surface driven vertex by vertex: the index is kept while every vertex stays
    // within a quarter cell of where it was at the last build, and rebuilt beyond; either way
    // the contacts are those of the brute-force search over all triangles
    let mut mesh = bumpy(40, 20);
    let (r_max, reach) = (0.02, 0.002);
    mesh.build_index(r_max + reach);
    let rest = mesh.vertices().to_vec();
    let cell = mesh.index.cell;
    let all: Vec<u32> = (0..mesh.triangle_count() as u32).collect();
    let mut rng = Rng(777);
    let (mut scratch, mut indexed, mut brute) = (Vec::new(), Vec::new(), Vec::new());
    let mut kept = 0;
    // an amplitude that reaches 0.6 cell: rebuilds happen, and many steps keep the index
    for step in 1..=60 {
        let amplitude = 0.01 * cell * step as f64;
        let moved: Vec<V3> = rest
            .iter()
            .map(|p| p + v(0.0, 0.0, amplitude * (3.0 * p.x).sin() * (2.0 * p.y).cos()))
            .collect();
        let anchor = mesh.index.anchor.clone();
        mesh.set_vertex_positions(&moved).unwrap();
        kept += (mesh.index.anchor == anchor && step > 1) as usize;
        for _ in 0..200 {
            let p = moved[(rng.next() * moved.len() as f64) as usize % moved.len()];
            let c = p + v(
                0.01 * rng.next(),
                0.01 * rng.next(),
                0.03 * rng.next() - 0.01,
            );
            let r = r_max * (0.25 + 0.75 * rng.next());
            mesh.sphere_contacts(&c, r, reach, &mut scratch, &mut indexed);
            mesh.contacts_among(&c, r, reach, &all, &mut brute);
            assert_eq!(indexed, brute, "step {step}: {c:?} {r}");
        }
    }
    println!("index kept on {kept} of 59 moves (cell {cell:.4} m)");
    assert!(kept > 20 && kept < 59, "kept on {kept} of 59 moves");
}

#[test]
fn moving_the_mesh_moves_the_contacts() {
    let mut mesh = square();
    mesh.build_index(0.2);
    let (r, h) = (0.1, 0.06);
    let c = v(0.3, 0.6, h);
    let before = contacts(&mesh, c, r, 0.0)[0];
    let dx = v(0.3, -0.2, 0.5);
    mesh.translate(&dx);
    assert!(contacts(&mesh, c, r, 0.0).is_empty());
    let moved = contacts(&mesh, c + dx, r, 0.0);
    assert_eq!(moved.len(), 1);
    assert!((moved[0].point - (before.point + dx)).norm() < 1e-12);
    assert!((moved[0].overlap - before.overlap).abs() < 1e-12);
    // A quarter turn about the x axis through dx: the floor becomes the plane y = dx.y.
    mesh.rotate_about_axis(&dx, &v(2., 0., 0.), std::f64::consts::FRAC_PI_2);
    assert!((mesh.normals()[0] - v(0., -1., 0.)).norm() < 1e-12);
    let rot = contacts(&mesh, dx + v(0.3, -h, 0.6), r, 0.0);
    assert_eq!(rot.len(), 1, "{rot:?}");
    assert!((rot[0].overlap - (r - h)).abs() < 1e-12);
    assert!((rot[0].normal - v(0., -1., 0.)).norm() < 1e-12);
    assert!((rot[0].point - (dx + v(0.3, 0., 0.6))).norm() < 1e-12);
    assert!(contacts(&mesh, c, r, 0.0).is_empty());
    // Deforming: lift one corner.
    let mut lifted = mesh.vertices().to_vec();
    lifted[1] -= v(0., 0.5, 0.);
    mesh.set_vertex_positions(&lifted).unwrap();
    assert!((mesh.areas()[0] - 0.5 * 1.5f64.sqrt()).abs() < 1e-12);
}

#[test]
fn surface_velocity_is_interpolated_and_tangential() {
    let mut mesh = square();
    let vel = [v(1., 0., 0.), v(2., 0., 1.), v(3., 0., 0.), v(0., 0., 0.)];
    mesh.set_vertex_velocities(&vel).unwrap();
    let got = mesh.velocity_at(0, &[0.5, 0.25, 0.25]);
    assert!((got - v(1.75, 0., 0.25)).norm() < 1e-15);
    mesh.set_surface_velocity(v(0., 2., 5.));
    let got = mesh.velocity_at(0, &[0.5, 0.25, 0.25]);
    assert!((got - v(1.75, 2., 0.25)).norm() < 1e-15);
}
