//! Shared set-ups for the physics tests.
#![allow(dead_code)]
use tephra_dem::prelude::*;
use tephra_dem::walls::{Wall, WallShape};

/// One material with one pair entry to itself.
pub fn single_material(
    e_mod: f64,
    nu: f64,
    rho: f64,
    restitution: f64,
    friction: f64,
) -> MaterialTable {
    let mut t = MaterialTable::new(vec![Material::new(e_mod, nu, rho).unwrap()]);
    t.set_pair(
        MaterialId(0),
        MaterialId(0),
        PairProperties::new(restitution, friction),
    )
    .unwrap();
    t
}

/// One sphere of material 0 (radius `r` [m]) resting `overlap` [m] deep on the floor z = 0
/// (material 0, `rigid` or not), moving along x at `v0` [m/s].
pub fn sphere_on_floor(
    mat: &MaterialTable,
    r: f64,
    overlap: f64,
    v0: f64,
    rigid: bool,
) -> (Particles, WallSet) {
    let mut p = Particles::default();
    p.push(
        Vector3::new(0.0, 0.0, r - overlap),
        Vector3::new(v0, 0.0, 0.0),
        r,
        MaterialId(0),
        mat,
    );
    let mut walls = WallSet::default();
    walls.push(plane("floor", [0.0; 3], [0.0, 0.0, 1.0], 0, rigid));
    (p, walls)
}

/// A plane wall through `point` with inward `normal`.
pub fn plane(name: &str, point: [f64; 3], normal: [f64; 3], material: u16, rigid: bool) -> Wall {
    Wall::new(
        name,
        WallShape::Plane(PlaneWall {
            point: Vector3::from(point),
            normal: Vector3::from(normal).normalize(),
            velocity: Vector3::zeros(),
        }),
        WallMaterial {
            material: MaterialId(material),
            rigid,
        },
    )
}

/// Elastic Hertz values of physics.md §7 for effective Y* [Pa], R* [m], m* [kg] and speed v0
/// [m/s]: (δ_max [m], F_max [N], t_c [s]).
pub fn hertz_elastic(y: f64, r: f64, m: f64, v0: f64) -> (f64, f64, f64) {
    let d = (15.0 * m * v0 * v0 / (16.0 * y * r.sqrt())).powf(0.4);
    let f = 4.0 / 3.0 * y * r.sqrt() * d.powf(1.5);
    let t = 2.87 * (m * m / (r * y * y * v0)).powf(0.2);
    (d, f, t)
}

/// Contact duration of the elastic Hertz impact over δ_max / v_0 [-]: 2 ∫₀¹ (1 − x^{5/2})^{−1/2} dx
/// = (4/5) B(2/5, 1/2) = 2.943275 (the 2.94 of physics.md §7; its 2.87 is this times
/// (15/16)^{2/5} = 2.8683, rounded).
pub const HERTZ_DURATION_FACTOR: f64 = 2.943275;

/// What one impact gave: peak contact force on particle 0 [N], maximum overlap [m], contact
/// duration [s] and the final speed of particle 0 [m/s].
pub struct Impact {
    pub peak_force: f64,
    pub max_overlap: f64,
    pub contact_time: f64,
    pub rebound: f64,
}

/// Steps `sim` until the contact has opened again; the overlap from `overlap(sim)` [m], the
/// force of particle 0 (no gravity: the contact force), the touch and release times
/// interpolated linearly between steps of `dt` [s].
pub fn impact(mut sim: Simulation, overlap: impl Fn(&Simulation) -> f64, dt: f64) -> Impact {
    let (mut peak_force, mut max_overlap) = (0.0f64, 0.0f64);
    let (mut t_start, mut t_end) = (None, None);
    let mut prev = overlap(&sim);
    while t_end.is_none() {
        sim.step().unwrap();
        let d = overlap(&sim);
        let t = sim.time();
        if prev <= 0.0 && d > 0.0 {
            t_start = Some(t - dt * d / (d - prev));
        }
        if prev > 0.0 && d <= 0.0 {
            t_end = Some(t - dt * d / (d - prev));
        }
        prev = d;
        let id0 = sim.particles().index_of_id()[0] as usize;
        peak_force = peak_force.max(sim.particles().force[id0].norm());
        max_overlap = max_overlap.max(d);
    }
    let id0 = sim.particles().index_of_id()[0] as usize;
    Impact {
        peak_force,
        max_overlap,
        contact_time: t_end.unwrap() - t_start.unwrap(),
        rebound: sim.particles().velocity[id0].norm(),
    }
}

/// Relative errors of an impact's (δ_max, F_max, t_c) against the exact elastic Hertz values
/// of physics.md §7 for Y* [Pa], R* [m], m* [kg] and approach speed `v0` [m/s] (t_c with
/// [`HERTZ_DURATION_FACTOR`]).
pub fn hertz_errors(got: &Impact, y: f64, r: f64, m: f64, v0: f64) -> [f64; 3] {
    let (d, f, _) = hertz_elastic(y, r, m, v0);
    let t = HERTZ_DURATION_FACTOR * d / v0;
    [
        got.max_overlap / d - 1.0,
        got.peak_force / f - 1.0,
        got.contact_time / t - 1.0,
    ]
}

/// The elastic, frictionless contact law (Hertz, no tangential force) of the impact tests.
pub fn elastic() -> tephra_dem::contact::ContactChoice {
    tephra_dem::contact::ContactChoice {
        tangential: TangentialChoice::None,
        ..Default::default()
    }
}

/// Simple deterministic pseudo-random numbers in [0, 1) (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A cubic lattice of `n³` spheres of radius `r` at spacing `s`, random velocities of
/// magnitude up to `v` and random spins up to `w`.
pub fn cloud(
    materials: &MaterialTable,
    n: usize,
    r: f64,
    s: f64,
    v: f64,
    w: f64,
    seed: u64,
) -> Particles {
    let mut rng = Rng(seed);
    let mut p = Particles::default();
    for a in 0..n {
        for b in 0..n {
            for c in 0..n {
                let x = Vector3::new(a as f64, b as f64, c as f64) * s;
                let vel =
                    Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 2.0 * v;
                let id = p.push(x, vel, r, MaterialId(0), materials) as usize;
                p.angular_velocity[id] =
                    Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 2.0 * w;
            }
        }
    }
    p
}

/// A square floor z = 0 over [−half, half]², `n`×`n` squares of two triangles each.
pub fn floor_mesh(half: f64, n: usize) -> TriangleMesh {
    let mut vertices = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let s = 2.0 * half / n as f64;
            vertices.push(Vector3::new(
                -half + i as f64 * s,
                -half + j as f64 * s,
                0.0,
            ));
        }
    }
    let mut triangles = Vec::new();
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriangleMesh::try_new(vertices, triangles).unwrap()
}
