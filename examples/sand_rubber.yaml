# The sand-impact scene of physics.md §12 with two materials: 2000 spheres (r = 20 mm), half
# sand and half rubber by number (Y = 0.01e9, ν = 0.49, ρ = 1200; rubber pairs take the sand
# values e = 0.2 / 0.1 and μ = 0.7 / 0.6, so that only the material differs), streamed at 8 m/s
# downward from a face near the top of a 0.4 m × 0.4 m box onto an aluminium floor given as a
# two-triangle STL mesh; the floor's per-triangle pressure (impulse-based, windowed over each
# output interval) is the result: pressure_bottom.csv and the `pressure` cell field of
# wall_bottom_NNNNNN.vtu. Side walls are planes. Hertz–Mindlin with history.
# Inserted as in sand_impact.yaml (the LIGGGHTS deck's batches: 3316 particles/s, i.e. 165.8
# every 0.05 s, in the 0.3 m face at z = 1.05 m extruded 0.4 m; 2000 particles); sand roof;
# Δt = 1e-5 s as in the study, 1.5 s.
# Run: tephra run examples/sand_rubber.yaml --out out/sand_rubber
time: {step: 1.0e-5, duration: 1.5}
gravity: [0, 0, -9.81]
contact: {normal: hertz, tangential: history}
materials:
  sand: {youngs_modulus: 66.3e9, poisson_ratio: 0.15, density: 2700}
  rubber: {youngs_modulus: 0.01e9, poisson_ratio: 0.49, density: 1200}
  aluminium: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
pairs:
  - {materials: [sand, sand], restitution: 0.2, friction: 0.7}
  - {materials: [sand, aluminium], restitution: 0.1, friction: 0.6}
  - {materials: [sand, rubber], restitution: 0.2, friction: 0.7}
  - {materials: [rubber, rubber], restitution: 0.2, friction: 0.7}
  - {materials: [rubber, aluminium], restitution: 0.1, friction: 0.6}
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
      rate: {particles_per_second: 3316}
      every: 0.05
      velocity: [0, 0, -8]
      distribution:
        discrete: {classes: [{radius: 0.02, material: sand, fraction: 0.5},
                             {radius: 0.02, material: rubber, fraction: 0.5}], by: number}
      seed: 1
      end: 0.6032
      max_attempts: 200
output: {every: 0.01, vtk: true}
