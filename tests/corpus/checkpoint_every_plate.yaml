plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.2, 0.2, 0.01], divisions: [2, 2, 1], element: tet4}}
  fixed: [{set: x_min}]
  analysis: {modal: {count: 2}}
output: {every: 1.0, checkpoint_every: 0.5}
