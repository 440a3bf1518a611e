//! Scene text shared by the coupled tests: sand (physics.md §12) on the clamped 0.2 m
//! aluminium plate.
// each test target uses a part of this module
#![allow(dead_code)]

/// The `materials` and `pairs` sections: sand and aluminium, with restitution and friction
/// `(e, μ)` for sand–sand and for sand–aluminium.
pub fn sand_and_aluminium(sand_sand: (f64, f64), sand_aluminium: (f64, f64)) -> String {
    let ((e_ss, mu_ss), (e_sa, mu_sa)) = (sand_sand, sand_aluminium);
    format!(
        "materials:
  sand: {{youngs_modulus: 66.3e9, poisson_ratio: 0.15, density: 2700}}
  aluminium: {{youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}}
pairs:
  - {{materials: [sand, sand], restitution: {e_ss}, friction: {mu_ss}}}
  - {{materials: [sand, aluminium], restitution: {e_sa}, friction: {mu_sa}}}"
    )
}

/// The `plate` section: 0.2 × 0.2 × 0.01 m of aluminium on [0, 0.2]², clamped on its four
/// side faces and loaded on its top, meshed with `divisions` boxes of `element`.
pub fn clamped_plate(divisions: [u32; 3], element: &str) -> String {
    let [nx, ny, nz] = divisions;
    format!(
        "plate:
  material: {{youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}}
  mesh: {{box: {{size: [0.2, 0.2, 0.01], divisions: [{nx}, {ny}, {nz}], element: {element}}}}}
  fixed: [{{set: x_min}}, {{set: x_max}}, {{set: y_min}}, {{set: y_max}}]
  loaded: z_max
  wall_material: aluminium"
    )
}

/// Four frictional aluminium side walls around the square [0, `side`]² (a `walls:` section).
pub fn side_walls(side: f64) -> String {
    format!(
        "walls:
  - {{name: x_min, plane: {{point: [0, 0, 0], normal: [1, 0, 0]}}, material: aluminium}}
  - {{name: x_max, plane: {{point: [{side}, 0, 0], normal: [-1, 0, 0]}}, material: aluminium}}
  - {{name: y_min, plane: {{point: [0, 0, 0], normal: [0, 1, 0]}}, material: aluminium}}
  - {{name: y_max, plane: {{point: [0, {side}, 0], normal: [0, -1, 0]}}, material: aluminium}}"
    )
}
