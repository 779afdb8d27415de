// The seed script of harmesh: remesh a segmentation-like STL as one compound
// surface and fill it with tetrahedra.
//
//   harmesh examples/skull/remesh.geo -2 -o skull.msh    (surface)
//   harmesh examples/skull/remesh.geo -3 -o skull.msh    (surface + volume)
//
// phantom.stl is a genus-2 closed surface the size of the paper's skull
// (diagonal ~1.1), made by `cargo run --example make_phantom`.

Merge "phantom.stl";
Compound Surface(100) = {1};
Surface Loop(2) = {100};
Volume(3) = {2};
