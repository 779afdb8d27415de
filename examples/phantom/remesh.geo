// The seed script of harmesh: remesh a segmentation-like STL as one compound
// surface and fill it with tetrahedra.
//
//   harmesh examples/phantom/remesh.geo -2 -o phantom.msh  (surface)
//   harmesh examples/phantom/remesh.geo -3 -o phantom.msh  (surface + volume)
//
// phantom.stl is a genus-2 closed surface the size of the paper's skull
// (diagonal ~1.1), made by `cargo run --example make_phantom`.

// the paper's setting: mesh size 0.1 x the default (0.1 x diagonal), about 0.011
Mesh.MeshSizeFactor = 0.1;

Merge "phantom.stl";
Compound Surface(100) = {1};
Surface Loop(2) = {100};
Volume(3) = {2};
