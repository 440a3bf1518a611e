time: {step: auto, duration: 0.01}
materials:
  glass: {youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}
pairs:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.5}
particles:
  - list: [{position: [0, 0, 0.01], radius: 0.002, material: glass}]
output: {every: 0.005, checkpoint_every: 0}
