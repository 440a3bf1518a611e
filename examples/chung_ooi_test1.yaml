# Chung & Ooi (2011) test 1 (physics.md §7, §7b): two glass spheres, R = 0.01 m, head-on at
# ±10 m/s, elastic (e = 1, μ = 0), no gravity. Expected: F_max 10.70 kN, δ_max 274.1 µm,
# t_c 40.3 µs, rebound at 10 m/s each.
time: {step: 1.0e-7, duration: 1.0e-4}
gravity: [0, 0, 0]
contact: {normal: hertz, tangential: history}
materials:
  glass: {youngs_modulus: 48.0e9, poisson_ratio: 0.2, density: 2800}
pairs:
  - {materials: [glass, glass], restitution: 1.0, friction: 0.0}
particles:
  - list:
      - {position: [-0.0101, 0, 0], velocity: [10, 0, 0], radius: 0.01, material: glass}
      - {position: [0.0101, 0, 0], velocity: [-10, 0, 0], radius: 0.01, material: glass}
output: {every: 1.0e-5, vtk: true}
