plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {file: repeated_node.msh}
  fixed: [{set: x_min}]
  analysis: {static: {}}
