//! Warnings about insertion that will likely go wrong, found at load time: a `pack` or
//! `stream` region crossing a wall, and a stream whose rate its region cannot hold.
use crate::scene::Scene;
use rand::SeedableRng;
use std::f64::consts::PI;
use tephra_dem::insertion::{InsertionFace, InsertionRegion, SizeDistribution, StreamRate};
use tephra_dem::prelude::*;
use tephra_dem::walls::WallShape;

/// Sample points per axis of a region in the crossing test (12³ points).
const SAMPLES_PER_AXIS: usize = 12;

/// Solid fraction above which random sequential insertion stalls: its jamming limit for equal
/// spheres is 0.38 (Torquato, Uche & Stillinger 2006), and with a limited number of trials per
/// particle it stops short of that.
pub(crate) const INSERTION_FILL_LIMIT: f64 = 0.3;

/// Sizes sampled to estimate a distribution's mean particle volume.
const VOLUME_SAMPLES: usize = 2000;

/// Points of a regular grid over `face` (cell centres, `n` per direction).
fn face_points(face: &InsertionFace, n: usize) -> Vec<Vector3<f64>> {
    let s = |i: usize| (2 * i + 1) as f64 / n as f64 - 1.0;
    let grid = (0..n).flat_map(|i| (0..n).map(move |j| (s(i), s(j))));
    match face {
        InsertionFace::Rectangle { center, u, v, .. } => {
            grid.map(|(a, b)| center + u * a + v * b).collect()
        }
        InsertionFace::Disk {
            center,
            normal,
            radius,
        } => {
            let n = normal.normalize();
            let helper = if n.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let e1 = n.cross(&helper).normalize();
            let e2 = n.cross(&e1);
            grid.filter(|(a, b)| a * a + b * b <= 1.0)
                .map(|(a, b)| center + (e1 * a + e2 * b) * *radius)
                .collect()
        }
        InsertionFace::Triangle { a, b, c } => grid
            .map(|(x, y)| ((x + 1.0) / 2.0, (y + 1.0) / 2.0))
            .filter(|(x, y)| x + y <= 1.0)
            .map(|(x, y)| a + (b - a) * x + (c - a) * y)
            .collect(),
    }
}

/// Sample points filling `region` and the spacing of their grid \[m\].
fn region_points(region: &InsertionRegion) -> (Vec<Vector3<f64>>, f64) {
    let (face, depth) = region.extruded();
    let n = SAMPLES_PER_AXIS;
    let normal = face.unit_normal();
    let mut points = Vec::new();
    for base in face_points(&face, n) {
        for k in 0..n {
            points.push(base + normal * (depth * (k as f64 + 0.5) / n as f64));
        }
    }
    let extent = face.area().sqrt().max(depth);
    (points, extent / n as f64)
}

/// Warns if `region` of source `label` crosses a wall of `walls`: the share of its volume
/// behind a plane or outside a cylinder, or a mesh wall passing through it.
pub(crate) fn crossing_warnings(
    label: &str,
    region: &InsertionRegion,
    walls: &WallSet,
    warnings: &mut Vec<String>,
) {
    let (points, spacing) = region_points(region);
    let share = |outside: &dyn Fn(&Vector3<f64>) -> bool| {
        points.iter().filter(|x| outside(x)).count() as f64 / points.len() as f64
    };
    for w in &walls.walls {
        let behind = match w.shape {
            WallShape::Plane(p) => share(&|x| (x - p.point).dot(&p.normal) < 0.0),
            WallShape::Cylinder(c) => share(&|x| {
                let d = x - c.axis_point;
                (d - c.axis * d.dot(&c.axis)).norm() > c.radius
            }),
        };
        if behind > 0.0 {
            warnings.push(format!(
                "{label}: the insertion region crosses wall `{}`: {:.0} % of it lies on the wall's far side, where no particle is placed",
                w.name,
                100.0 * behind
            ));
        }
    }
    let (face, depth) = region.extruded();
    for m in &walls.meshes {
        let (vertices, triangles) = (m.mesh.vertices(), m.mesh.triangles());
        let enters = triangles.iter().any(|t| {
            let [a, b, c] = t.map(|v| vertices[v as usize]);
            let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
            let n = ((longest / spacing).ceil() as usize).clamp(1, 64);
            // a grid of points on the triangle, its vertices included
            (0..=n).any(|i| {
                (0..=n - i).any(|j| {
                    let x = a + (b - a) * (i as f64 / n as f64) + (c - a) * (j as f64 / n as f64);
                    inside(&face, depth, &x, 1e-9 * spacing)
                })
            })
        });
        if enters {
            warnings.push(format!(
                "{label}: mesh wall `{}` passes through the insertion region: particles are placed on both of its sides",
                m.name
            ));
        }
    }
}

/// Whether `x` lies inside `face` extruded by `depth` along its unit normal, at least `tol`
/// \[m\] from its boundary.
fn inside(face: &InsertionFace, depth: f64, x: &Vector3<f64>, tol: f64) -> bool {
    let n = face.unit_normal();
    let origin = match face {
        InsertionFace::Rectangle { center, .. } | InsertionFace::Disk { center, .. } => *center,
        InsertionFace::Triangle { a, .. } => *a,
    };
    let h = (x - origin).dot(&n);
    if h <= tol || h >= depth - tol {
        return false;
    }
    let p = x - n * h - origin;
    match face {
        InsertionFace::Rectangle { u, v, .. } => {
            p.dot(u).abs() / u.norm() < u.norm() - tol && p.dot(v).abs() / v.norm() < v.norm() - tol
        }
        InsertionFace::Disk { radius, .. } => p.norm() < radius - tol,
        InsertionFace::Triangle { a, b, c } => {
            // barycentric coordinates of the projected point, each inside by tol
            let (e1, e2) = (b - a, c - a);
            let area = e1.cross(&e2).norm();
            let (wb, wc) = (p.cross(&e2).dot(&n) / area, e1.cross(&p).dot(&n) / area);
            let scale = tol / area.sqrt();
            wb > scale && wc > scale && 1.0 - wb - wc > scale
        }
    }
}

/// Mean particle volume of `distribution` \[m³\], from sampled sizes.
fn mean_volume(distribution: &SizeDistribution, materials: &MaterialTable) -> f64 {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
    (0..VOLUME_SAMPLES)
        .map(|_| {
            let r = distribution.sample(&mut rng, materials).0;
            4.0 / 3.0 * PI * r.powi(3)
        })
        .sum::<f64>()
        / VOLUME_SAMPLES as f64
}

/// Time \[s\] a particle placed at height `h` in a region of `depth` \[m\] (both along the
/// region's normal) takes to leave it at speed `v` \[m/s\] and acceleration `a` \[m/s²\]
/// along the normal; infinite if it never does.
fn exit_time(h: f64, depth: f64, v: f64, a: f64) -> f64 {
    // smallest t > 0 with h + v t + a t²/2 = target
    let reach = |target: f64| {
        let d = target - h;
        if a == 0.0 {
            return if v != 0.0 && d / v > 0.0 {
                d / v
            } else {
                f64::INFINITY
            };
        }
        let disc = v * v + 2.0 * a * d;
        if disc < 0.0 {
            return f64::INFINITY;
        }
        let roots = [(-v - disc.sqrt()) / a, (-v + disc.sqrt()) / a];
        roots
            .into_iter()
            .filter(|&t| t > 0.0)
            .fold(f64::INFINITY, f64::min)
    };
    reach(0.0).min(reach(depth))
}

/// The solid fraction stream `k` of `scene` asks its region to hold, and the particles in
/// it: those of one batch, or those inserted while the first ones are still inside (placed
/// uniformly in the depth, moving with the stream's velocity under gravity).
pub(crate) fn stream_fill(scene: &Scene, k: usize, expected: usize) -> (f64, f64) {
    let spec = &scene.streams[k].spec;
    let active = (spec.end - spec.start).max(0.0);
    if expected == 0 || active <= 0.0 {
        return (0.0, 0.0);
    }
    let rate = expected as f64 / active;
    let n = spec.face.unit_normal();
    let (v, a) = (spec.velocity.dot(&n), scene.config.gravity.dot(&n));
    let samples = 64;
    let residence = (0..samples)
        .map(|i| {
            let h = spec.extrusion * (i as f64 + 0.5) / samples as f64;
            exit_time(h, spec.extrusion, v, a).min(active)
        })
        .sum::<f64>()
        / samples as f64;
    let batch = spec.batch_interval.map_or(0.0, |i| rate * i.min(active));
    let held = (rate * residence).max(batch).min(expected as f64);
    let volume = spec.face.area() * spec.extrusion;
    let fill = held * mean_volume(&spec.distribution, &scene.materials) / volume;
    (fill, held)
}

/// Warns for each stream whose region must hold more than [`INSERTION_FILL_LIMIT`] of its
/// volume in particles: an expected shortfall. `expected` is each stream's particle count.
pub(crate) fn shortfall_warnings(scene: &Scene, expected: &[usize], warnings: &mut Vec<String>) {
    for (k, s) in scene.streams.iter().enumerate() {
        let (fill, held) = stream_fill(scene, k, expected[k]);
        if fill > INSERTION_FILL_LIMIT {
            let rate = match s.spec.rate {
                StreamRate::ParticlesPerSecond(r) => format!("{r} particles/s"),
                StreamRate::KilogramsPerSecond(r) => format!("{r} kg/s"),
            };
            warnings.push(format!(
                "{}: expected shortfall: at {rate} the insertion region must hold {held:.0} particles at once, a solid fraction of {fill:.2}, above the {INSERTION_FILL_LIMIT} random insertion reaches; enlarge the region (extrusion), raise the speed or lower the rate",
                s.label
            ));
        }
    }
}
