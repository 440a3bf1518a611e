//! A plane wall stays in place, so its `velocity` is a surface velocity (a conveyor): a
//! velocity with a normal part (above 1e-12 of its magnitude) would enter the contact's
//! damping (physics.md §2, the wall's velocity at x_c) while the plane does not move, and is
//! rejected at build with an error naming the wall.
mod common;
use common::*;
use tephra_dem::contact::ContactChoice;
use tephra_dem::prelude::*;
use tephra_dem::walls::WallShape;

/// Builds a sphere resting on the plane `floor` (z = 0) whose velocity is `velocity` [m/s].
fn build_on_plane_moving_at(velocity: Vector3<f64>) -> Result<Simulation, DemError> {
    let mat = single_material(1e7, 0.3, 2500.0, 0.5, 0.5);
    let (p, mut walls) = sphere_on_floor(&mat, 0.005, 0.0, 0.0, true);
    walls.walls[0].shape = WallShape::Plane(PlaneWall {
        point: Vector3::zeros(),
        normal: Vector3::z(),
        velocity,
    });
    let cfg = SimulationConfig {
        time_step: 1e-5,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        skin: Some(1e-3),
        max_radius: None,
    };
    Simulation::build(cfg, ContactChoice::default(), mat, p, walls)
}

#[test]
fn plane_wall_velocity_must_lie_in_the_plane() {
    assert!(build_on_plane_moving_at(Vector3::new(0.1, 0.2, 0.0)).is_ok());
    // a normal part of 1e-11 of the speed is above the 1e-12 allowed for round-off
    let err = match build_on_plane_moving_at(Vector3::new(0.1, 0.0, 1e-12)) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a plane velocity with a normal part was accepted"),
    };
    assert!(err.contains("plane wall `floor`"), "{err}");
    assert!(err.contains("normal part 1e-12 m/s"), "{err}");
    // round-off of an in-plane velocity stays accepted
    assert!(build_on_plane_moving_at(Vector3::new(0.1, 0.0, 1e-14)).is_ok());
}
