//! Throughput on the settled-bed benchmark of bench/liggghts/bed (its README gives
//! every parameter): spheres r = 2 mm, ρ = 2500, E = 1e7, ν = 0.3, e = 0.5, μ = 0.5, Hertz with
//! history, five plane walls, Δt = 3.5e-5 s, skin 0.8 mm, 200 warm-up and 5000 timed steps, no
//! output. Prints particle-steps per second and bytes per particle from peak RSS.
//!
//! `cargo bench -p tephra-dem --bench settled_bed -- [N10k|N50k] [threads] [steps] [options]`
//!
//! Options, in any order: `mesh` replaces the floor plane by a triangle-mesh floor of
//! 2 × 71² = 10 082 triangles covering the same square, to measure the cost of a mesh wall
//! against a plane wall; `ledger` books the energy ledger; `two_materials` gives every other
//! particle a second material of the same properties, so that the pair kernel looks up the
//! pair table and the masses per pair (the path of every scene with several particle
//! materials) on the same physics.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;
use tephra_dem::walls::{Wall, WallShape};

/// The system allocator, counting live and peak heap bytes (to tell the steady state of the
/// simulation's arrays from the transients of a neighbour rebuild).
struct CountingAllocator;

static HEAP_LIVE: AtomicUsize = AtomicUsize::new(0);
static HEAP_PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to `System`; the counters do not affect the allocations.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = HEAP_LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        HEAP_PEAK.fetch_max(live, Ordering::Relaxed);
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size >= layout.size() {
            let grow = new_size - layout.size();
            let live = HEAP_LIVE.fetch_add(grow, Ordering::Relaxed) + grow;
            HEAP_PEAK.fetch_max(live, Ordering::Relaxed);
        } else {
            HEAP_LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        // SAFETY: `ptr` was allocated by this allocator with `layout`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        HEAP_LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: `ptr` was allocated by `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// A field of /proc/self/status in KiB (0 if absent): `VmHWM:` is the peak resident memory,
/// `RssAnon:` and `RssFile:` the current anonymous and file-backed (code) parts.
fn status_kib(field: &str) -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with(field))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<u64>().ok())
        .unwrap_or(0)
}

fn main() {
    // the allocator policy of the `tephra` binary
    tephra_io::memory::map_large_blocks();
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let tag = args.first().map_or("N10k", String::as_str).to_string();
    let threads: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let steps: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5000);
    let option = |name: &str| args.iter().skip(3).any(|a| a == name);
    let (mesh_floor, ledger, two_materials) =
        (option("mesh"), option("ledger"), option("two_materials"));
    let l = match tag.as_str() {
        "N10k" => 0.1,
        "N50k" => 0.225,
        other => panic!("unknown bed {other} (N10k or N50k)"),
    };
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/liggghts/bed");
    let file = dir.join(format!("bed_{tag}.csv.gz"));
    let rss_before = status_kib("VmHWM:");
    let table = tephra_io::csv::read_particle_csv(&file).unwrap_or_else(|e| panic!("{e}"));
    let material_count = 1 + two_materials as u16;
    let mut mat = MaterialTable::new(vec![
        Material::new(1e7, 0.3, 2500.0).unwrap();
        material_count as usize
    ]);
    for a in 0..material_count {
        for b in a..material_count {
            mat.set_pair(MaterialId(a), MaterialId(b), PairProperties::new(0.5, 0.5))
                .unwrap();
        }
    }
    let mut particles = Particles::with_capacity(table.radius.len());
    for (k, (x, &r)) in table.position.iter().zip(&table.radius).enumerate() {
        let material = MaterialId(k as u16 % material_count);
        particles.push(Vector3::from(*x), Vector3::zeros(), r, material, &mat);
    }
    drop(table);
    let mut walls = WallSet::default();
    let material = WallMaterial {
        material: MaterialId(0),
        rigid: false,
    };
    for (name, point, normal) in [
        ("x0", [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ("x1", [l, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ("y0", [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ("y1", [0.0, l, 0.0], [0.0, -1.0, 0.0]),
    ] {
        let shape = WallShape::Plane(PlaneWall {
            point: point.into(),
            normal: normal.into(),
            velocity: Vector3::zeros(),
        });
        walls.push(Wall::new(name, shape, material));
    }
    if mesh_floor {
        let m = 71;
        let s = l / m as f64;
        let vertices: Vec<Vector3<f64>> = (0..=m)
            .flat_map(|j| (0..=m).map(move |i| Vector3::new(i as f64 * s, j as f64 * s, 0.0)))
            .collect();
        let id = |i: usize, j: usize| (j * (m + 1) + i) as u32;
        let triangles: Vec<[u32; 3]> = (0..m)
            .flat_map(|j| {
                (0..m).flat_map(move |i| {
                    [
                        [id(i, j), id(i + 1, j), id(i + 1, j + 1)],
                        [id(i, j), id(i + 1, j + 1), id(i, j + 1)],
                    ]
                })
            })
            .collect();
        let mesh = TriangleMesh::try_new(vertices, triangles).unwrap();
        walls
            .meshes
            .push(MeshWall::new("z0", mesh, material, MeshMotion::Static));
    } else {
        let shape = WallShape::Plane(PlaneWall {
            point: Vector3::zeros(),
            normal: Vector3::z(),
            velocity: Vector3::zeros(),
        });
        walls.push(Wall::new("z0", shape, material));
    }
    let n = particles.len();
    let cfg = SimulationConfig {
        time_step: 3.5e-5,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        skin: Some(0.0008),
        max_radius: None,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        // no output: no energy ledger (`ledger` as fifth argument books it, for comparison)
        let choice = ContactChoice {
            no_energy_ledger: !ledger,
            ..Default::default()
        };
        let mut sim = Simulation::build(cfg, choice, mat, particles, walls).unwrap();
        sim.run_steps(200).unwrap();
        HEAP_PEAK.store(HEAP_LIVE.load(Ordering::Relaxed), Ordering::Relaxed);
        let ke0 = sim.energy().kinetic_translational;
        let builds0 = sim.neighbor_builds();
        let start = Instant::now();
        sim.run_steps(steps).unwrap();
        let secs = start.elapsed().as_secs_f64();
        let peak = status_kib("VmHWM:");
        let heap_live = HEAP_LIVE.load(Ordering::Relaxed) as f64 / n as f64;
        let heap_peak = HEAP_PEAK.load(Ordering::Relaxed) as f64 / n as f64;
        let zmax = sim.particles().position.iter().map(|x| x.z).fold(f64::MIN, f64::max);
        println!(
            "bed {tag} floor {} ledger {ledger} materials {material_count} threads {threads} particles {n} steps {steps} loop_s {secs:.3} particle_steps_per_s {:.3e} \
             pairs/particle {:.2} rebuilds {} KE {:.3e} -> {:.3e} J zmax {zmax:.7} peak_rss_KiB {peak} (before load {rss_before}; at the end anonymous {} file {}) bytes/particle (peak - before load) {:.0} (peak/N) {:.0} heap bytes/particle: live {heap_live:.0}, peak over the timed steps {heap_peak:.0}",
            if mesh_floor { "mesh" } else { "plane" },
            n as f64 * steps as f64 / secs,
            sim.pair_count() as f64 / n as f64,
            sim.neighbor_builds() - builds0,
            ke0,
            sim.energy().kinetic_translational,
            status_kib("RssAnon:"),
            status_kib("RssFile:"),
            (peak - rss_before) as f64 * 1024.0 / n as f64,
            peak as f64 * 1024.0 / n as f64,
        );
    });
}
