//! `tephra check`: what a scene holds, in the user's words (no Rust names), what its run will
//! cost (particles, memory, run time from a timed probe) and what will likely go wrong (the
//! scene's warnings); the time-step report lists every sub-model's bound (docs/stability.md §7).
use tephra_dem::insertion::StreamRate;
use tephra_dem::prelude::{
    CohesionChoice, ContactVelocity, MaterialId, NormalChoice, RollingChoice, TangentialChoice,
};
use tephra_dem::walls::{MeshMotion, WallShape};
use tephra_scene::coupled::schedule_name;
use tephra_scene::forecast::{ExpectedParticles, Probe};
use tephra_scene::prelude::*;

/// Steps of the timed probe at most.
const PROBE_STEPS: u64 = 200;

/// How much longer than the probe's rate implies a run may take: the probe times the first
/// steps, cheaper than a bed in contact later. Measured side by side on 2026-12-24 (release,
/// 2 threads, a loaded machine), run / estimate: sand_impact to 0.3 s 0.94, drum_cohesive to
/// 0.2 s 2.2, drum to 0.3 s 2.4, settle_box 3.0; sphere_on_plate 6.4, its 21 TET10 plate
/// frames (outputs, not probed) dominating.
const PROBE_FACTOR: f64 = 3.0;

/// A vector as `(x, y, z)`.
fn vector(v: impl Into<[f64; 3]>) -> String {
    let [x, y, z] = v.into();
    format!("({x}, {y}, {z})")
}

/// A byte count in B, kB, MB or GB.
fn bytes(n: usize) -> String {
    let n = n as f64;
    match n {
        n if n < 1e3 => format!("{n} B"),
        n if n < 1e6 => format!("{:.1} kB", n / 1e3),
        n if n < 1e9 => format!("{:.1} MB", n / 1e6),
        n => format!("{:.2} GB", n / 1e9),
    }
}

/// A duration in s, min or h.
fn duration(s: f64) -> String {
    match s {
        s if s < 120.0 => format!("{s:.3} s"),
        s if s < 7200.0 => format!("{:.1} min", s / 60.0),
        s => format!("{:.1} h", s / 3600.0),
    }
}

/// Prints the particle scene `scene` (on `plate`, coupled, if given), its expected particles,
/// memory and run time (from a probe of at most `probe_seconds` on `threads`, none if 0) and
/// its warnings.
pub fn particles(
    scene: &Scene,
    plate: Option<CoupledPlate>,
    threads: Option<usize>,
    probe_seconds: f64,
) {
    println!("scene: {}", scene.file.display());
    print_contact(scene);
    print_walls(scene);
    if let Some(p) = &plate {
        let mesh = p.model.mesh();
        println!(
            "plate: {} elements, {} nodes, {} DOFs ({} free), loaded surface `{}` ({} nodes), coupling {}",
            mesh.n_elements(),
            mesh.n_nodes(),
            p.model.dofs().n_dofs(),
            p.model.dofs().n_free(),
            p.loaded,
            p.loaded_nodes.len(),
            schedule_name(p.schedule)
        );
    }
    let expected = ExpectedParticles::of(scene);
    print_particles(scene, &expected);
    print_time_step(&scene.time_step);
    println!(
        "duration: {} s, {} steps, output every {} s",
        scene.duration,
        scene.step_count(),
        scene.output.every
    );
    println!(
        "memory estimate: {} ({} B per particle{} × {} particles at the end{})",
        bytes(expected.memory_bytes(scene)),
        expected.bytes_per_particle(scene),
        if scene.output.vtk {
            " with VTK frames"
        } else {
            ""
        },
        expected.total(),
        if plate.is_some() {
            "; the plate not counted"
        } else {
            ""
        }
    );
    print_run_time(scene, plate, threads, probe_seconds, &expected);
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
}

/// The contact model, materials and pairs.
fn print_contact(scene: &Scene) {
    let c = &scene.contact;
    let normal = match c.normal {
        NormalChoice::Hertz => "hertz".to_string(),
        NormalChoice::Hooke {
            characteristic_velocity,
        } => format!("hooke (characteristic velocity {characteristic_velocity} m/s)"),
    };
    let tangential = match c.tangential {
        TangentialChoice::History => "history (Mindlin, Coulomb limit)",
        TangentialChoice::None => "none",
    };
    let cohesion = match c.cohesion {
        CohesionChoice::None => "none",
        CohesionChoice::Sjkr => "sjkr",
    };
    let rolling = match c.rolling {
        RollingChoice::None => "none".to_string(),
        RollingChoice::ConstantTorque => "cdt".to_string(),
        RollingChoice::ElasticPlastic { damping_ratio } => {
            format!("epsd (damping ratio {damping_ratio})")
        }
    };
    let velocity = match c.velocity {
        ContactVelocity::Lagged => {
            "lagged (half-step velocities as LIGGGHTS: velocity Verlet's stable step; restitution short of the input at coarse steps)"
        }
        ContactVelocity::Predicted => {
            "predicted (end-of-step velocities: the input restitution; a smaller stable step, docs/stability.md)"
        }
    };
    let ledger = if c.no_energy_ledger { "off" } else { "on" };
    println!(
        "contact: normal {normal}, tangential {tangential}, cohesion {cohesion}, rolling {rolling}, no_attraction {}, energy ledger {ledger}",
        c.no_attraction
    );
    println!("contact velocity: {velocity}");
    println!("materials:");
    for (i, name) in scene.material_names.iter().enumerate() {
        let m = scene.materials.material(MaterialId(i as u16));
        println!(
            "  {name}: E = {:.4e} Pa, ν = {}, ρ = {} kg/m³",
            m.youngs_modulus, m.poisson_ratio, m.density
        );
    }
    println!("pairs:");
    for p in &scene.pairs {
        println!(
            "  {} and {}: e = {}, μ = {}, μ_r = {}, k_c = {} J/m³",
            p.materials[0],
            p.materials[1],
            p.properties.restitution,
            p.properties.friction,
            p.properties.rolling_friction,
            p.properties.cohesion_energy_density
        );
    }
}

/// The plane, cylinder and mesh walls.
fn print_walls(scene: &Scene) {
    println!("walls:");
    let material = |id: MaterialId, rigid: bool| {
        let name = &scene.material_names[id.0 as usize];
        format!("material {name}{}", if rigid { ", rigid" } else { "" })
    };
    for w in &scene.walls.walls {
        let m = material(w.material.material, w.material.rigid);
        match w.shape {
            WallShape::Plane(p) => println!(
                "  {}: plane through {} m, normal {}, {m}",
                w.name,
                vector(p.point),
                vector(p.normal)
            ),
            WallShape::Cylinder(cy) => println!(
                "  {}: cylinder of radius {} m about the axis {} through {} m, turning at {} rad/s, {m}",
                w.name,
                cy.radius,
                vector(cy.axis),
                vector(cy.axis_point),
                cy.angular_velocity
            ),
        }
    }
    for w in &scene.walls.meshes {
        let area: f64 = w.mesh.areas().iter().sum();
        let motion = match w.motion {
            MeshMotion::Static => "fixed".to_string(),
            MeshMotion::Translation { velocity } => {
                format!("moving at {} m/s", vector(velocity))
            }
            MeshMotion::Rotation {
                point,
                axis,
                angular_velocity,
            } => format!(
                "turning at {angular_velocity} rad/s about the axis {} through {} m",
                vector(axis),
                vector(point)
            ),
        };
        println!(
            "  {}: mesh of {} triangles, area {area:.4e} m², {motion}, surface velocity {} m/s, {}",
            w.name,
            w.mesh.triangle_count(),
            vector(w.mesh.surface_velocity()),
            material(w.material.material, w.material.rigid)
        );
    }
}

/// The particles at the start and the end, and each source.
fn print_particles(scene: &Scene, expected: &ExpectedParticles) {
    println!(
        "particles: {} at the start, {} expected at the end",
        expected.initial,
        expected.total()
    );
    for p in &scene.packs {
        println!("  {}: {} of {} placed", p.label, p.inserted, p.requested);
    }
    for (s, n) in scene.streams.iter().zip(&expected.streams) {
        let rate = match s.spec.rate {
            StreamRate::ParticlesPerSecond(r) => format!("{r} particles/s"),
            StreamRate::KilogramsPerSecond(r) => format!("{r} kg/s"),
        };
        let batches = s
            .spec
            .batch_interval
            .map_or(String::new(), |i| format!(" in batches every {i} s"));
        println!(
            "  {}: {n} particles, {rate}{batches} from t = {} s to {} s at {} m/s",
            s.label,
            s.spec.start,
            s.spec.end,
            vector(s.spec.velocity)
        );
    }
}

/// The run-time estimate from a probe of the scene's first steps.
fn print_run_time(
    scene: &Scene,
    plate: Option<CoupledPlate>,
    threads: Option<usize>,
    probe_seconds: f64,
    expected: &ExpectedParticles,
) {
    let particle_steps = expected.particle_steps(scene);
    if probe_seconds <= 0.0 {
        println!("run time estimate: not probed (--probe 0); {particle_steps:.4e} particle-steps");
        return;
    }
    match Probe::run(scene, plate, threads, PROBE_STEPS, probe_seconds) {
        Err(e) => println!("run time estimate: none, the probe failed: {e}"),
        Ok(p) => match p.run_seconds(particle_steps) {
            None => println!(
                "run time estimate: none, no particle in the first {} steps; {particle_steps:.4e} particle-steps",
                p.steps
            ),
            Some(t) => println!(
                "run time estimate: {} to {} on {} thread(s), outputs not counted (a probe of {} steps took {:.3} s: {:.3e} particle-steps/s, for {particle_steps:.4e} particle-steps; a bed in contact is up to {PROBE_FACTOR} × slower than the first steps)",
                duration(t),
                duration(PROBE_FACTOR * t),
                p.threads,
                p.steps,
                p.seconds,
                p.rate().unwrap_or(0.0)
            ),
        },
    }
}

/// Prints the step, how it was chosen, and every bound with its value and reason; `<-` marks
/// the smallest (the one `step: auto` takes), `!` each bound a given step exceeds.
pub fn print_time_step(ts: &TimeStep) {
    println!(
        "time step: {:.4e} s ({}), T_R = {:.4e} s ({:.1} steps), T_H = {} at v_max = {:.4} m/s",
        ts.step,
        if ts.auto { "auto" } else { "given" },
        ts.rayleigh_time,
        ts.rayleigh_time / ts.step,
        ts.hertz_time.map_or("n/a".to_string(), |t| format!(
            "{t:.4e} s ({:.1} steps)",
            t / ts.step
        )),
        ts.max_speed
    );
    let controlling = ts.bounds.controlling().map(|b| b.name);
    println!("step bounds:");
    for b in &ts.bounds.bounds {
        let mark = if Some(b.name) == controlling {
            "<-"
        } else if ts.step > b.value_s {
            "! "
        } else {
            "  "
        };
        println!(
            "  {mark} {:<18} {:.4e} s ({:.2} × Δt): {}",
            b.name,
            b.value_s,
            b.value_s / ts.step,
            b.reason
        );
    }
    println!(
        "  neighbour skin       {:.4e} m ({}): a step carries a particle at the expected {:.4} m/s by {:.4e} m, {:.3} of the skin (the run stops at 0.5)",
        ts.skin,
        if ts.skin_given { "given" } else { "auto" },
        ts.travel_speed,
        ts.travel_speed * ts.step,
        ts.travel_speed * ts.step / ts.skin
    );
    if let Some(s) = &ts.bounds.stability {
        println!(
            "  stability limit      {:.4e} s ({:.2} × Δt): {}",
            s.value_s,
            s.value_s / ts.step,
            s.reason
        );
    }
}

/// Prints a plate scene: mesh, node sets, supports, load, probes, analysis and steps.
pub fn plate(scene: &PlateScene) {
    let model = &scene.model;
    let mesh = model.mesh();
    println!("scene: {}", scene.file.display());
    println!(
        "plate: {} elements {}, {} nodes, {} DOFs ({} free)",
        mesh.n_elements(),
        scene.element(),
        mesh.n_nodes(),
        model.dofs().n_dofs(),
        model.dofs().n_free()
    );
    println!("node sets:");
    for (name, nodes) in mesh.node_sets() {
        println!("  {name}: {} nodes", nodes.len());
    }
    for f in &scene.fixed {
        let c: String = ["x", "y", "z"]
            .iter()
            .zip(f.components)
            .filter_map(|(n, on)| on.then_some(*n))
            .collect();
        println!("fixed: {} ({c})", f.set);
    }
    println!("applied load: {} N", vector(scene.applied_load()));
    for p in &scene.probes {
        println!("probe {}: {} m", p.name, vector(p.point));
    }
    println!("analysis: {}", scene.analysis.name());
    if let Some((dt, duration)) = scene.analysis.stepping() {
        println!(
            "time step: {dt:.4e} s, duration {duration} s, {} steps",
            scene.step_count()
        );
    }
    println!("critical explicit step: {:.4e} s", scene.critical_step());
}
