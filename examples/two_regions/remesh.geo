// Two regions that share a wall, remeshed surface by surface and filled
// region by region, with conforming meshes on the wall's rim:
//
//   harmesh examples/two_regions/remesh.geo -3 -o two_regions.msh
//
// phantom.stl (made by `cargo run --example make_two_regions`) holds three
// STL solids: surface 1 the upper shell, 2 the wall, 3 the lower shell.
// Each is remeshed as its own compound; the rim they share is meshed once,
// so the three meshes meet node to node there. Gmsh 4's
// `ClassifySurfaces{Pi, 1, 1, Pi}; CreateGeometry;` in place of the three
// compounds does the same.

Mesh.MeshSizeFactor = 0.1; // 0.01 x the diagonal, about 1.6

Merge "phantom.stl";
Compound Surface{1};
Compound Surface{2};
Compound Surface{3};

Surface Loop(1) = {1, 2};  // the upper region: its shell and the wall
Surface Loop(2) = {-2, 3}; // the lower region: the wall, turned, and its shell
Volume(1) = {1};
Volume(2) = {2};

Physical Surface("outer") = {1, 3};
Physical Surface("wall") = {2};
Physical Volume("upper") = {1};
Physical Volume("lower") = {2};
