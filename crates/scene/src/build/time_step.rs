//! The time step: Δt chosen and checked against the Rayleigh and Hertz times (physics.md §6).
use super::sources::smallest_radii;
use super::Builder;
use crate::error::SceneError;
use crate::scene::{Scene, TimeStep};
use crate::schema::{self, StepDto};
use tephra_dem::insertion::StreamSpec;
use tephra_dem::particles::{mass_coefficient, sphere_mass};
use tephra_dem::prelude::*;
use tephra_dem::walls::WallShape;

/// Default fraction of the Rayleigh time for `step: auto`.
pub const DEFAULT_STEP_FACTOR: f64 = 0.15;

impl Builder<'_> {
    /// Chooses Δt and checks it against T_R and T_H (physics.md §6).
    pub(super) fn time_step(
        &self,
        scene: &Scene,
        time: &schema::TimeDto,
        warnings: &mut Vec<String>,
    ) -> Result<TimeStep, SceneError> {
        let bounds = bounds(scene);
        let (step, auto) = match (time.step, time.step_factor) {
            (StepDto::Auto, f) => (
                f.map_or(DEFAULT_STEP_FACTOR, |f| f.0) * bounds.rayleigh_time,
                true,
            ),
            (StepDto::Given(dt), None) => (dt.0, false),
            (StepDto::Given(_), Some(_)) => {
                return Err(self.error(
                    "time",
                    0,
                    "step_factor",
                    "time.step_factor".into(),
                    "applies to `step: auto` only".into(),
                ))
            }
        };
        let ts = TimeStep {
            step,
            auto,
            ..bounds
        };
        let times = format!(
            "Rayleigh time T_R = {:.4e} s, Hertz time T_H = {} at v_max = {:.4} m/s",
            ts.rayleigh_time,
            ts.hertz_time
                .map_or("n/a (no relative speed)".to_string(), |t| format!(
                    "{t:.4e} s"
                )),
            ts.max_speed
        );
        let th = ts.hertz_time.unwrap_or(f64::INFINITY);
        if step > ts.rayleigh_time || step > 0.3 * th {
            return Err(self.error(
                "time",
                0,
                "step",
                "time.step".into(),
                format!("Δt = {step:.4e} s is beyond stability (limits: Δt ≤ T_R and Δt ≤ 0.3 T_H): {times}"),
            ));
        }
        if step > 0.2 * ts.rayleigh_time || step > 0.1 * th {
            warnings.push(format!(
                "time step Δt = {step:.4e} s exceeds the customary Δt ≤ 0.2 T_R = {:.4e} s or Δt ≤ 0.1 T_H ({times})",
                0.2 * ts.rayleigh_time
            ));
        }
        // measured: a cohesive bed at 0.15 T_R books 100x its true friction loss (the
        // tangential springs of the stiffer cohesive contacts go unstable); at 0.075 T_R the
        // energy ledger closes
        if scene.contact.cohesion == CohesionChoice::Sjkr && step > 0.075 * ts.rayleigh_time {
            warnings.push(format!(
                "cohesion holds contacts at larger overlaps, stiffer than the Rayleigh bound assumes: use Δt ≤ 0.075 T_R = {:.4e} s (at 0.15 T_R a cohesive bed's tangential springs go unstable)",
                0.075 * ts.rayleigh_time
            ));
        }
        Ok(ts)
    }
}

/// The Rayleigh and Hertz times of a scene (step left 0).
fn bounds(scene: &Scene) -> TimeStep {
    let p = &scene.particles;
    let table = &scene.materials;
    // Smallest particle radius of each material in use.
    let mut smallest: Vec<Option<f64>> = vec![None; table.len()];
    let streamed = scene
        .streams
        .iter()
        .flat_map(|s| smallest_radii(&s.spec.distribution));
    for (m, r) in p
        .material
        .iter()
        .copied()
        .zip(p.radius.iter().copied())
        .chain(streamed)
    {
        let s = &mut smallest[m.0 as usize];
        *s = Some(s.map_or(r, |x: f64| x.min(r)));
    }
    let rayleigh_time = smallest
        .iter()
        .enumerate()
        .filter_map(|(m, r)| r.map(|r| rayleigh_time(r, table.material(MaterialId(m as u16)))))
        .fold(f64::INFINITY, f64::min);
    let g = scene.config.gravity;
    let height = if g.norm() > 0.0 {
        let down = g / g.norm();
        let heights = p
            .position
            .iter()
            .zip(&p.radius)
            .flat_map(|(x, r)| [x.dot(&down) - r, x.dot(&down) + r])
            .chain(scene.walls.walls.iter().map(|w| match w.shape {
                WallShape::Plane(pl) => pl.point.dot(&down),
                WallShape::Cylinder(c) => c.axis_point.dot(&down),
            }))
            .chain(
                scene
                    .walls
                    .meshes
                    .iter()
                    .flat_map(|m| m.mesh.vertices().iter().map(|x| x.dot(&down))),
            )
            .chain(
                scene
                    .streams
                    .iter()
                    .flat_map(|s| stream_points(&s.spec))
                    .map(|x| x.dot(&down)),
            );
        let (lo, hi) = heights.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
            (lo.min(h), hi.max(h))
        });
        hi - lo
    } else {
        0.0
    };
    // Initial, inserted and wall-surface speeds.
    let v0 = p
        .velocity
        .iter()
        .map(|v| v.norm())
        .chain(scene.streams.iter().map(|s| s.spec.velocity.norm()))
        .chain(scene.walls.meshes.iter().map(|m| m.max_surface_speed()))
        .fold(0.0, f64::max);
    let max_speed = 2.0 * v0 + (2.0 * g.norm() * height).sqrt();
    let mass = |r: f64, m: usize| {
        sphere_mass(
            mass_coefficient(table.material(MaterialId(m as u16)).density),
            r,
        )
    };
    let hertz_time = (max_speed > 0.0).then(|| {
        let mut t = f64::INFINITY;
        for (a, ra) in smallest
            .iter()
            .enumerate()
            .filter_map(|(a, r)| r.map(|r| (a, r)))
        {
            let ca = table.material(MaterialId(a as u16)).normal_compliance();
            for (b, rb) in smallest
                .iter()
                .enumerate()
                .filter_map(|(b, r)| r.map(|r| (b, r)))
            {
                let cb = table.material(MaterialId(b as u16)).normal_compliance();
                let (ma, mb) = (mass(ra, a), mass(rb, b));
                t = t.min(hertz_time(
                    ma * mb / (ma + mb),
                    ra * rb / (ra + rb),
                    1.0 / (ca + cb),
                    max_speed,
                ));
            }
            let wall_materials = scene.walls.walls.iter().map(|w| w.material);
            for w in wall_materials.chain(scene.walls.meshes.iter().map(|m| m.material)) {
                let cw = if w.rigid {
                    0.0
                } else {
                    table.material(w.material).normal_compliance()
                };
                t = t.min(hertz_time(mass(ra, a), ra, 1.0 / (ca + cw), max_speed));
            }
        }
        t
    });
    TimeStep {
        step: 0.0,
        auto: true,
        rayleigh_time,
        hertz_time,
        max_speed,
    }
}

/// Points bounding the extruded insertion region of a stream \[m\].
fn stream_points(spec: &StreamSpec) -> Vec<Vector3<f64>> {
    let face = spec.face.bounding_points();
    let depth = spec.face.unit_normal() * spec.extrusion;
    face.iter().flat_map(|x| [*x, x + depth]).collect()
}
