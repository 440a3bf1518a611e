//! Accuracy-for-speed benchmark on the clamped plate of physics.md §11 (a = 0.4 m,
//! h = 0.01 m, E = 69 GPa, ν = 0.334, q = 10 kPa): assembly, factorisation and solve times,
//! peak memory and centre-deflection error vs 5.046e-5 m for TET4 and TET10 at three
//! refinements each. Every configuration runs in a child process so that its peak RSS is
//! its own.
//!
//! ```text
//! cargo bench -p tephra-fem --bench plate                    # the table
//! cargo bench -p tephra-fem --bench plate -- run tet10 28 2  # one configuration
//! cargo bench -p tephra-fem --bench plate -- inp tet10 28 2 plate.inp  # CalculiX input
//! ```

use std::fmt::Write as _;
use std::time::Instant;

use tephra_fem::assembly::{stiffness_into, Assembler};
use tephra_fem::prelude::*;

#[path = "../tests/common/mod.rs"]
mod common;
use common::{clamped_plate as plate, A, H, Q, W_REF};

fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn parse_kind(s: &str) -> ElementKind {
    match s {
        "tet4" => ElementKind::Tet4,
        "tet10" => ElementKind::Tet10,
        _ => panic!("element must be tet4 or tet10"),
    }
}

/// Times one configuration and prints one table row.
fn run(kind: ElementKind, n: usize, nz: usize) {
    let mesh = box_mesh(kind, [A, A, H], [n, n, nz]).unwrap();
    let mut bc = Constraints::new();
    for side in ["x_min", "x_max", "y_min", "y_max"] {
        bc.fix(mesh.node_set(side).unwrap(), [true; 3]);
    }
    // assembly of K alone: pattern + scatter map, then the value fill
    let dofs = DofMap::try_new(mesh.n_nodes(), &bc).unwrap();
    let t = Instant::now();
    let assembler = Assembler::new(&mesh, &dofs);
    let t_pattern = t.elapsed().as_secs_f64();
    let lame = ElasticMaterial::try_new(69e9, 0.334, 2700.0).unwrap().lame;
    let t = Instant::now();
    let k = assembler.assemble(&mesh, |x, ke| stiffness_into(kind, x, &lame, ke));
    let t_fill = t.elapsed().as_secs_f64();
    drop((assembler, k));
    let (model, f) = plate(kind, n, nz);
    let t = Instant::now();
    let first = model.factorize(model.stiffness_values()).unwrap();
    let t_factor_first = t.elapsed().as_secs_f64();
    drop(first);
    let t = Instant::now();
    let factor = model.factorize(model.stiffness_values()).unwrap();
    let t_numeric = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut r = model.effective_load(&f);
    factor.solve_in_place(&mut r);
    let t_solve = t.elapsed().as_secs_f64();
    let u = model.expand_displacement(&r);
    let w = -model.probe(&u, [A / 2.0, A / 2.0, H / 2.0]).unwrap()[2];
    println!(
        "| {:5} | {n}x{n}x{nz} | {} | {:.5e} | {:+.2} % | {:.3} + {:.3} | {:.3} ({:.3}) | {:.4} | {:.0} |",
        format!("{kind:?}").to_uppercase(),
        model.dofs().n_dofs(),
        w,
        100.0 * (w / W_REF - 1.0),
        t_pattern,
        t_fill,
        t_factor_first,
        t_numeric,
        t_solve,
        peak_rss_mib()
    );
}

/// Writes the same mesh and load as an Abaqus/CalculiX input deck and prints our answer.
fn write_inp(kind: ElementKind, n: usize, nz: usize, path: &str) {
    let (model, f) = plate(kind, n, nz);
    let mesh = model.mesh();
    let mut s = String::from("*HEADING\ntephra clamped plate, physics.md 11\n*NODE, NSET=NALL\n");
    for (i, p) in mesh.points().iter().enumerate() {
        // CalculiX reads 20-character fields
        writeln!(s, "{}, {:.13e}, {:.13e}, {:.13e}", i + 1, p[0], p[1], p[2]).unwrap();
    }
    let ty = if kind == ElementKind::Tet10 {
        "C3D10"
    } else {
        "C3D4"
    };
    writeln!(s, "*ELEMENT, TYPE={ty}, ELSET=EALL").unwrap();
    for e in 0..mesh.n_elements() {
        let ids: Vec<String> = mesh
            .element(e)
            .iter()
            .map(|n| (n + 1).to_string())
            .collect();
        writeln!(s, "{}, {}", e + 1, ids.join(", ")).unwrap();
    }
    s.push_str("*NSET, NSET=FIX\n");
    let mut fixed: Vec<usize> = (0..mesh.n_nodes())
        .filter(|&n| model.dofs().is_constrained(3 * n))
        .collect();
    fixed.sort_unstable();
    for chunk in fixed.chunks(12) {
        let ids: Vec<String> = chunk.iter().map(|n| (n + 1).to_string()).collect();
        writeln!(s, "{}", ids.join(", ")).unwrap();
    }
    let centre = mesh
        .points()
        .iter()
        .position(|p| {
            (p[0] - A / 2.0).abs() < 1e-12
                && (p[1] - A / 2.0).abs() < 1e-12
                && (p[2] - H / 2.0).abs() < 1e-12
        })
        .expect("a mesh node at the mid-plane centre (use an even nz for TET4)");
    writeln!(s, "*NSET, NSET=CENTER\n{}", centre + 1).unwrap();
    s.push_str("*MATERIAL, NAME=AL\n*ELASTIC\n69e9, 0.334\n*DENSITY\n2700.\n");
    s.push_str(
        "*SOLID SECTION, ELSET=EALL, MATERIAL=AL\n*BOUNDARY\nFIX, 1, 3\n*STEP\n*STATIC\n*DLOAD\n",
    );
    let surface = model.surface();
    for t in surface.triangles_in_set(mesh.node_set("z_max").unwrap()) {
        // Abaqus tet faces 1..4 = (1,2,3), (1,4,2), (2,4,3), (3,4,1) = FACES[0..4]
        let (e, k) = surface.faces[t];
        writeln!(s, "{}, P{}, {Q:e}", e + 1, k + 1).unwrap();
    }
    s.push_str("*NODE PRINT, NSET=CENTER\nU\n*END STEP\n");
    std::fs::write(path, s).unwrap();
    let t = Instant::now();
    let u = solve_static(&model, &f).unwrap();
    let elapsed = t.elapsed().as_secs_f64();
    println!(
        "tephra: {} DOFs, centre node {} uz = {:.10e} m, factorisation + solve {elapsed:.3} s",
        model.dofs().n_dofs(),
        centre + 1,
        u[3 * centre + 2]
    );
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    match args.first().map(String::as_str) {
        Some("run") => run(
            parse_kind(&args[1]),
            args[2].parse().unwrap(),
            args[3].parse().unwrap(),
        ),
        Some("inp") => write_inp(
            parse_kind(&args[1]),
            args[2].parse().unwrap(),
            args[3].parse().unwrap(),
            &args[4],
        ),
        _ => {
            println!("threads: {}", rayon::current_num_threads());
            println!("| element | mesh | DOFs | centre w [m] | error vs 5.046e-5 | assembly K: pattern + fill [s] | factorisation: first (numeric only) [s] | solve [s] | peak RSS [MiB] |");
            println!("|---|---|---|---|---|---|---|---|---|");
            let exe = std::env::current_exe().unwrap();
            for (kind, n, nz) in [
                ("tet4", 20, 2),
                ("tet4", 40, 4),
                ("tet4", 80, 8),
                ("tet10", 16, 2),
                ("tet10", 28, 2),
                ("tet10", 40, 4),
            ] {
                let out = std::process::Command::new(&exe)
                    .args(["run", kind, &n.to_string(), &nz.to_string()])
                    .output()
                    .unwrap();
                print!("{}", String::from_utf8_lossy(&out.stdout));
            }
        }
    }
}
