# The cohesive variant of drum.yaml (physics.md §12): SJKR cohesion with energy density
# k_c = 1e5 J/m³ between the spheres and with the drum (the cohesive pull at the equilibrium
# overlap, ≈ 0.06 N, is about 20 times a sphere's weight, so the bed lifts higher and
# avalanches in clumps). Otherwise identical: a rotating drum (meshes/drum.stl: radius
# 0.1 m, axis along y, 50 mm deep, capped, 288 triangles) turning at 2 rad/s about the y axis,
# partly filled with 600 soft spheres (r = 4 mm, Y = 5e6, ν = 0.45, ρ = 1200, e = 0.3, μ = 0.7) packed into its lower part, with
# EPSD rolling friction μ_r = 0.1. Three revolutions (3π s); the drum's per-triangle pressure
# is in pressure_drum.csv and wall_drum_NNNNNN.vtu.
# Run: tephra run examples/drum_cohesive.yaml --out out/drum_cohesive
# step: auto: the contact time at the 1.98 m/s impact estimate / 50 controls (1.33e-5 s), the
# SJKR neck traverse time / 50 (1.6e-5 s) is next (docs/stability.md §7). The mean wall
# impulse rate equals the bed's weight; the summed normal force is smaller than without
# cohesion because the cohesive pull on the wall counts negative.
time: {step: auto, duration: 9.42}
gravity: [0, 0, -9.81]
contact: {normal: hertz, tangential: history, cohesion: sjkr, rolling: epsd, rolling_damping: 0.3}
materials:
  powder: {youngs_modulus: 5.0e6, poisson_ratio: 0.45, density: 1200}
  drum_wall: {youngs_modulus: 5.0e6, poisson_ratio: 0.45, density: 1200}
pairs:
  - {materials: [powder, powder], restitution: 0.3, friction: 0.7, rolling_friction: 0.1,
     cohesion_energy_density: 1.0e5}
  - {materials: [powder, drum_wall], restitution: 0.3, friction: 0.7, rolling_friction: 0.1,
     cohesion_energy_density: 1.0e5}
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
