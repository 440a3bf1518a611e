# The sand-impact scene of physics.md §12 (2000 sand spheres, r = 20 mm, streamed at 8 m/s
# downward) with its bottom replaced by the aluminium plate: 0.4 × 0.4 × 0.01 m, clamped on its
# four side faces, TET10, two-way coupled (central difference sub-stepped inside each DEM step). The scene is shifted
# by (0.2, 0.2) m against sand_impact.yaml, as the plate's box mesh spans [0, 0.4]².
# Run: tephra run examples/sand_on_plate.yaml --out out/sand_on_plate
# The contacts' dashpot is integrated in the plate's own steps (docs/coupling.md, "The dashpot
# in the plate's step"): with `explicit` the run holds at this step (coupled balance 9.0e-3 at
# 0.5 s; 0.3 s took 504 s on 2 threads). `--set 'coupling={implicit: {every: 1}}'` holds too (the
# contact springs' plate side in the Newmark step; balance 2.4e-3 at 0.3 s, as slow), and
# `--set 'coupling={modal: {modes: 10, every: 10}}'` runs the 0.5 s in about 20 s (its static
# deflection 12 % low). `--set coupling=rigid` gives the rigid-wall reference (13 s).
time: {step: 1.0e-5, duration: 0.5}
gravity: [0, 0, -9.81]
contact: {normal: hertz, tangential: history}
materials:
  sand: {youngs_modulus: 66.3e9, poisson_ratio: 0.15, density: 2700}
  aluminium: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
pairs:
  - {materials: [sand, sand], restitution: 0.2, friction: 0.7}
  - {materials: [sand, aluminium], restitution: 0.1, friction: 0.6}
  - {materials: [aluminium, aluminium], restitution: 0.3, friction: 0.6}
walls:
  - {name: x_min, plane: {point: [0, 0, 0], normal: [1, 0, 0]}, material: aluminium}
  - {name: x_max, plane: {point: [0.4, 0, 0], normal: [-1, 0, 0]}, material: aluminium}
  - {name: y_min, plane: {point: [0, 0, 0], normal: [0, 1, 0]}, material: aluminium}
  - {name: y_max, plane: {point: [0, 0.4, 0], normal: [0, -1, 0]}, material: aluminium}
particles:
  - stream:
      face: {rectangle: {center: [0.2, 0.2, 1.41], u: [0.2, 0, 0], v: [0, 0.2, 0], normal: [0, 0, 1]}}
      extrusion: 0.08
      rate: {particles_per_second: 8000}
      velocity: [0, 0, -8]
      distribution: {radius: 0.02, material: sand}
      seed: 1
      end: 0.25
      max_attempts: 200
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [16, 16, 2], element: tet10}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  loaded: z_max
  wall_material: aluminium
  probes: {centre: [0.2, 0.2, 0.005]}
coupling: explicit
output: {every: 0.01, vtk: false}
