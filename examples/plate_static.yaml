# The clamped square plate of physics.md §11: a = 0.4 m, h = 0.01 m, aluminium
# (E = 69 GPa, ν = 0.334, ρ = 2700 kg/m³), all nodes of the four side faces fixed,
# q = 10 kPa on the top face. Converged 3-D solid centre deflection 5.046e-5 m
# (Kirchhoff 4.984e-5 m); TET10 16 × 16 × 2 gives −3.37 % (crates/fem/benches/RESULTS.md).
#   tephra run examples/plate_static.yaml --out out/plate_static
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [16, 16, 2], element: tet10}}
  fixed: [{set: x_min}, {set: x_max}, {set: y_min}, {set: y_max}]
  loads: [{pressure: {set: z_max, value: 1.0e4}}]
  analysis: {static: {}}
  probes: {centre: [0.2, 0.2, 0.005], centre_top: [0.2, 0.2, 0.01]}
