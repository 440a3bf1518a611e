// The clamped square plate of physics.md §11 (a = 0.4 m, h = 0.01 m) for examples/plate_gmsh.yaml:
//   gmsh -3 -order 2 -format msh41 plate.geo -o plate_tet10.msh
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 0.4, 0.4, 0.01};
Physical Volume("plate") = {1};
Physical Surface("sides") = {1, 2, 3, 4};   // x = 0, x = a, y = 0, y = a
Physical Surface("top") = {6};              // z = h
Mesh.CharacteristicLengthMax = 0.02;
