# One steel sphere (r = 10 mm) at 1 m/s onto the centre of the clamped aluminium plate of
# physics.md §11 (0.4 × 0.4 × 0.01 m, TET10, clamped on its four side faces), two-way
# coupled with explicit central difference sub-stepped in each DEM step; no gravity.
# Run: tephra run examples/sphere_on_plate.yaml --out out/sphere_on_plate
# Compare `coupling: rigid` (--set coupling=rigid): the plate's compliance lengthens the
# contact and lowers the rebound.
time: {step: auto, duration: 4.0e-4}
gravity: [0, 0, 0]
contact: {normal: hertz, tangential: history}
materials:
  steel: {youngs_modulus: 208.0e9, poisson_ratio: 0.3, density: 7850}
  aluminium: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
pairs:
  - {materials: [steel, steel], restitution: 0.9, friction: 0.3}
  - {materials: [steel, aluminium], restitution: 0.9, friction: 0.3}
particles:
  - list: [{position: [0.2, 0.2, 0.0202], velocity: [0, 0, -1], radius: 0.01, material: steel}]
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [16, 16, 2], element: tet10}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  loaded: z_max
  wall_material: aluminium
  probes: {centre: [0.2, 0.2, 0.005]}
coupling: explicit
output: {every: 2.0e-5, vtk: true}
