# A rotating drum (meshes/drum.stl: radius 0.1 m, axis along y, 50 mm deep, capped, 288
# triangles) turning at 2 rad/s about the y axis, partly filled with 600 soft spheres
# (r = 4 mm, Y = 5e6, ν = 0.45, ρ = 1200, e = 0.3, μ = 0.7) packed into its lower part, with
# EPSD rolling friction μ_r = 0.1. Three revolutions (3π s); the drum's per-triangle pressure
# is in pressure_drum.csv and wall_drum_NNNNNN.vtu. Compare with drum_cohesive.yaml.
# Run: tephra run examples/drum.yaml --out out/drum
# step: auto: the contact time at the 1.98 m/s impact estimate / 50 controls (1.33e-5 s,
# 0.038 T_R, 709 000 steps; docs/stability.md §7). The mean wall impulse rate equals the bed's
# weight, (0, 0, −1.893) N.
time: {step: auto, duration: 9.42}
gravity: [0, 0, -9.81]
contact: {normal: hertz, tangential: history, rolling: epsd, rolling_damping: 0.3}
materials:
  powder: {youngs_modulus: 5.0e6, poisson_ratio: 0.45, density: 1200}
  drum_wall: {youngs_modulus: 5.0e6, poisson_ratio: 0.45, density: 1200}
pairs:
  - {materials: [powder, powder], restitution: 0.3, friction: 0.7, rolling_friction: 0.1}
  - {materials: [powder, drum_wall], restitution: 0.3, friction: 0.7, rolling_friction: 0.1}
walls:
  - name: drum
    mesh: {file: ../meshes/drum.stl}
    material: drum_wall
    motion: {rotation: {point: [0, 0, 0], axis: [0, 1, 0], angular_velocity: 2.0}}
particles:
  - pack:
      region: {box: {min: [-0.065, -0.025, -0.07], max: [0.065, 0.025, 0.03]}}
      count: 600
      distribution: {radius: 0.004, material: powder}
      seed: 11
output: {every: 0.05, vtk: true}
