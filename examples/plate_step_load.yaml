# The clamped plate of physics.md §11 under q = 10 kPa applied suddenly at t = 0, undamped
# Newmark (average acceleration), Δt ≈ T_1/180, about two periods of f_1 ≈ 551 Hz:
# the deflection oscillates about the static one and peaks at about twice it.
#   tephra run examples/plate_step_load.yaml --out out/plate_step_load
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [16, 16, 2], element: tet10}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  loads: [{pressure: {set: z_max, value: 1.0e4}}]
  analysis: {newmark: {step: 1.0e-5, duration: 3.6e-3}}
  probes: {centre: [0.2, 0.2, 0.005]}
output: {every: 1.0e-4, vtk: true}
