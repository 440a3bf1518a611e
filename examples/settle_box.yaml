# A block of 12 × 12 × 14 = 2016 soft glass-like spheres (r = 2 mm) falls into an open box of
# five plane walls and settles. Hertz with tangential history, e = 0.5, μ = 0.5.
# Run: tephra run examples/settle_box.yaml --out out/settle_box
# step: auto: the contact time at the 1.18 m/s fall / 50 controls (4.24e-6 s, 0.056 T_R;
# `tephra check` prints every bound, docs/stability.md §7).
time: {step: auto, duration: 0.3}
gravity: [0, 0, -9.81]
contact: {normal: hertz, tangential: history}
materials:
  glass: {youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}
  wall: {youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}
pairs:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.5}
  - {materials: [glass, wall], restitution: 0.5, friction: 0.5}
walls:
  - {name: floor, plane: {point: [0, 0, 0], normal: [0, 0, 1]}, material: wall}
  - {name: x_min, plane: {point: [0, 0, 0], normal: [1, 0, 0]}, material: wall}
  - {name: x_max, plane: {point: [0.06, 0, 0], normal: [-1, 0, 0]}, material: wall}
  - {name: y_min, plane: {point: [0, 0, 0], normal: [0, 1, 0]}, material: wall}
  - {name: y_max, plane: {point: [0, 0.06, 0], normal: [0, -1, 0]}, material: wall}
particles:
  - lattice: {material: glass, radius: 0.002, origin: [0.00525, 0.00525, 0.01], spacing: 0.0045,
              counts: [12, 12, 14], jitter: 0.0002, seed: 7}
output: {every: 0.01, vtk: true}
