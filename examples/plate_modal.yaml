# The clamped plate of physics.md §11, its 4 lowest modes: f_1 ≈ 551 Hz (Kirchhoff 554.3 Hz);
# modes 2 and 3 are the (nearly) degenerate pair of the square. TET10 16 × 16 × 2 gives
# f_1 = 561.4 Hz (+1.9 %). One frame per mode (mass-normalised shape).
#   tephra run examples/plate_modal.yaml --out out/plate_modal
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [16, 16, 2], element: tet10}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  analysis: {modal: {count: 4}}
