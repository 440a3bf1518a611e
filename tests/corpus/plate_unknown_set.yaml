plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [2, 2, 1], element: tet4}}
  fixed: [{set: x_mni}]
  analysis: {static: {}}
