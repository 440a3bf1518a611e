time: {step: auto, duration: 0.01}
materials:
  glass: {youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}
pairs:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.5}
particles:
  - stream:
      face: {disk: {center: [0, 0, 0.1], normal: [0, 0, -1], radius: 0.02}}
      extrusion: 0.01
      rate: {particles_per_second: 100, kilograms_per_second: 0.1}
      distribution: {radius: 0.002, material: glass}
output: {every: 0.005}
