# The sand-impact scene of physics.md §12: 2000 sand spheres (r = 20 mm) streamed at 8 m/s
# downward from a face near the top of a 0.4 m × 0.4 m box onto an aluminium floor given as a
# two-triangle STL mesh; the floor's per-triangle pressure (impulse-based, windowed over each
# output interval) is the result: pressure_bottom.csv and the `pressure` cell field of
# wall_bottom_NNNNNN.vtu. Side walls are planes. Hertz–Mindlin with history.
# Δt = 1e-5 s as in the study (0.47 T_R: above the customary 0.2 T_R, a warning).
# Run: tephra run examples/sand_impact.yaml --out out/sand_impact
# Release wall clock: 14.7 s on 2 threads without VTK frames (2026-12-14; 100 000 steps, 2000
# particles, all inserted by t = 0.25 s). At rest (t ≥ 0.5 s) the floor carries 1607 N of the 1775 N weight (the side
# walls take the rest by friction): mean pressure 10.0 kPa against the weight per area 11.1 kPa.
time: {step: 1.0e-5, duration: 1.5}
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
  - {name: bottom, mesh: {file: ../meshes/box_bottom.stl, scale: 1.0, translate: [0, 0, 0]}, material: aluminium}
  - {name: x_min, plane: {point: [-0.2, 0, 0], normal: [1, 0, 0]}, material: aluminium}
  - {name: x_max, plane: {point: [0.2, 0, 0], normal: [-1, 0, 0]}, material: aluminium}
  - {name: y_min, plane: {point: [0, -0.2, 0], normal: [0, 1, 0]}, material: aluminium}
  - {name: y_max, plane: {point: [0, 0.2, 0], normal: [0, -1, 0]}, material: aluminium}
  - {name: roof, plane: {point: [0, 0, 1.5], normal: [0, 0, -1]}, material: sand}
particles:
  - stream:
      face: {rectangle: {center: [0, 0, 1.03], u: [0.17, 0, 0], v: [0, 0.17, 0], normal: [0, 0, 1]}}
      extrusion: 0.44
      rate: {kilograms_per_second: 300}
      every: 0.05
      velocity: [0, 0, -8]
      distribution: {radius: 0.02, material: sand}
      seed: 1
      end: 0.6032
      max_attempts: 200
output: {every: 0.01, vtk: true}
