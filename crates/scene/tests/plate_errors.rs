//! Bad plate input is a located error (issue 4 item 7, on the clamped plate of physics.md §11,
//! TET10 4 × 4 × 1): an unknown node-set name is reported at its line and column with the sets
//! defined; an explicit step above the critical step of central difference is an error that
//! prints the critical step (which matches `critical_time_step` of the model to 1e-12
//! relative, as `step: auto` × 1/safety); a scene with neither particles nor a plate says so.
use std::path::Path;
use tephra_fem::prelude::critical_time_step;
use tephra_scene::prelude::*;

const PLATE: &str = "\
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [4, 4, 1], element: tet10}}
  sets: {corner: {box: {min: [0, 0, 0], max: [0.1, 0.1, 0.01]}}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  loads: [{pressure: {set: z_max, value: 1.0e4}}, {nodal: {set: corner, force: [0, 0, -1]}}]
  analysis: {explicit: {step: auto, duration: 1.0e-5}}
  probes: {centre: [0.2, 0.2, 0.005]}
";

fn parse(text: &str) -> Result<SceneFile, SceneError> {
    SceneFile::parse(text, Path::new("plate.yaml"))
}

#[test]
fn unknown_set_is_located() {
    let text = PLATE.replace("{nodal: {set: corner", "{nodal: {set: cornr");
    let e = parse(&text).unwrap_err();
    assert_eq!((e.line, e.column), (Some(6), Some(65)), "{e}");
    assert_eq!(e.field, "plate.loads[1].nodal.set");
    assert!(e.reason.contains("unknown node set `cornr`"), "{e}");
    assert!(e.reason.contains("corner, x_max"), "{e}");
    let text = PLATE.replace("{set: y_min}", "{set: y_mid, components: [z]}");
    let e = parse(&text).unwrap_err();
    assert_eq!((e.line, e.column), (Some(5), Some(45)), "{e}");
    assert!(
        e.to_string()
            .starts_with("plate.yaml:5:45: plate.fixed[2].set: unknown node set `y_mid`"),
        "{e}"
    );
}

#[test]
fn explicit_step_above_the_critical_step_prints_it() {
    let SceneFile::Plate(auto) = parse(PLATE).unwrap() else {
        panic!("a plate scene")
    };
    let critical = critical_time_step(&auto.model);
    let Analysis::Explicit {
        step,
        critical_step,
        auto: true,
        ..
    } = auto.analysis
    else {
        panic!("explicit auto")
    };
    assert!((critical_step / critical - 1.0).abs() < 1e-12);
    assert!((step / (0.9 * critical) - 1.0).abs() < 1e-12);
    let text = PLATE.replace("step: auto", &format!("step: {:e}", 1.5 * critical));
    let e = parse(&text).unwrap_err();
    assert_eq!((e.line, e.column), (Some(7), Some(25)), "{e}");
    assert_eq!(e.field, "plate.analysis.explicit.step");
    assert!(
        e.reason.contains(&format!("Δt_crit = {critical:.4e} s")),
        "{e}"
    );
}

#[test]
fn a_scene_needs_particles_or_a_plate() {
    let e = parse("output: {every: 1.0}\n").unwrap_err();
    assert!(e.reason.contains("neither `particles` nor `plate`"), "{e}");
    let e = parse(&format!("{PLATE}time: {{step: auto, duration: 1}}\n")).unwrap_err();
    assert_eq!((e.line, e.column), (Some(9), Some(1)), "{e}");
    assert!(e.reason.contains("applies to particle scenes"), "{e}");
}
