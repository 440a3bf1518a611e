# The sand-impact scene of physics.md §12 as the LIGGGHTS deck bench/liggghts/sand_impact/
# in.sand_impact runs it: 2000 sand spheres (r = 20 mm) at 8 m/s downward, 300 kg/s in batches
# every 0.05 s (LIGGGHTS' insert_every 5000) placed in the 0.3 m × 0.3 m face at z = 1.05 m
# extruded 0.4 m upward, in a 0.4 m × 0.4 m box with a sand roof at z = 1.5 m, onto an aluminium
# floor given as a two-triangle STL mesh; the floor's per-triangle pressure (impulse-based,
# windowed over each output interval) is the result: pressure_bottom.csv and the `pressure` cell
# field of wall_bottom_NNNNNN.vtu. Side walls are planes. Hertz–Mindlin with history, 1.5 s.
# Δt = 1e-5 s as in the study (0.47 T_R: above the customary 0.2 T_R, a warning).
# Run: tephra run examples/sand_impact.yaml --out out/sand_impact
# The 16-case sweep of restitution and friction against LIGGGHTS: scripts/thesis_sweep.sh and
# docs/stability.md §7.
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
