# A bed of 8 × 8 × 4 = 256 glass spheres (r = 10 mm) settling on the clamped aluminium plate
# of physics.md §11 (0.4 × 0.4 × 0.01 m, TET10, clamped on its four side faces) between
# frictionless side walls, so that the plate carries the whole weight: at rest the support
# reaction (plate_support.csv, summary.json plate.support_reaction_final) equals the bed's
# weight, particle_mass × 9.81. Newmark every 10 DEM steps with light Rayleigh damping.
# Run: tephra run examples/bed_on_plate.yaml --out out/bed_on_plate
time: {step: 2.0e-6, duration: 0.3}
gravity: [0, 0, -9.81]
contact: {normal: hertz, tangential: history}
materials:
  glass: {youngs_modulus: 6.0e9, poisson_ratio: 0.2, density: 2500}
  aluminium: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  smooth: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
pairs:
  - {materials: [glass, glass], restitution: 0.3, friction: 0.5}
  - {materials: [glass, aluminium], restitution: 0.3, friction: 0.5}
  - {materials: [glass, smooth], restitution: 0.3, friction: 0.0}
walls:
  - {name: x_min, plane: {point: [0.1, 0, 0], normal: [1, 0, 0]}, material: smooth}
  - {name: x_max, plane: {point: [0.3, 0, 0], normal: [-1, 0, 0]}, material: smooth}
  - {name: y_min, plane: {point: [0, 0.1, 0], normal: [0, 1, 0]}, material: smooth}
  - {name: y_max, plane: {point: [0, 0.3, 0], normal: [0, -1, 0]}, material: smooth}
particles:
  - lattice: {material: glass, radius: 0.01, origin: [0.1115, 0.1115, 0.022], spacing: 0.0253,
              counts: [8, 8, 4], jitter: 0.0005, seed: 3}
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [16, 16, 2], element: tet10}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  loaded: z_max
  wall_material: aluminium
  damping: {alpha: 200.0}
  probes: {centre: [0.2, 0.2, 0.005]}
coupling: {implicit: {every: 10}}
output: {every: 0.01, vtk: false}
