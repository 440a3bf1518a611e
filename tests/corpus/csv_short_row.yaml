time: {step: auto, duration: 0.01}
materials:
  glass: {youngs_modulus: 5.0e7, poisson_ratio: 0.2, density: 2500}
pairs:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.5}
particles:
  - csv: {file: short_row.csv, material: glass}
output: {every: 0.005}
