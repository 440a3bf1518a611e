// Small box for the Gmsh reader tests: 1 x 0.5 x 0.2 m, physical groups.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 0.5, 0.2};
Physical Volume("solid") = {1};
Physical Surface("clamped") = {1};   // x = 0
Physical Surface("top") = {6};       // z = 0.2
Mesh.CharacteristicLengthMax = 0.3;
