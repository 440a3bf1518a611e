# The clamped plate of physics.md §11 from a Gmsh file (meshes/plate.geo, unstructured TET10,
# element size a/20): physical groups become node sets (`sides`, `top`, `plate`), next to the
# bounding-box faces x_min … z_max.
#   tephra run examples/plate_gmsh.yaml --out out/plate_gmsh
plate:
  material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
  mesh: {file: ../meshes/plate_tet10.msh}
  fixed: [{set: sides}]
  loads: [{pressure: {set: top, value: 1.0e4}}]
  analysis: {static: {}}
  probes: {centre: [0.2, 0.2, 0.005]}
