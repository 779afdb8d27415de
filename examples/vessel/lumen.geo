// A vessel bifurcation for blood-flow simulation, in one command:
//
//   harmesh examples/vessel/lumen.geo -3 -o bifurcation.msh
//
// bifurcation.stl is a generated trunk (radius 0.5) splitting into two
// branches (radius 0.35), open at its three ends, made by
// `cargo run --example write_shape -- bifurcation examples/vessel/bifurcation.stl 3`.
// With no FileName, harmesh computes the centerlines from the surface.
// The result: the wall remeshed at 2πr/nbPoints, a planar cap on each end
// (physical surfaces "wall", "inlet" at the widest end, "outlets"), and the
// lumen ("lumenVolume") as three layers of prisms along the wall and
// tetrahedra in the core.

Merge "bifurcation.stl";

Field[1] = Centerline;
Field[1].nbPoints = 24;            // edges around a circumference
Field[1].reMesh = 1;               // remesh the wall with this size
Field[1].closeVolume = 1;          // caps, groups and the lumen volume
Field[1].LumenLayers = 3;          // prism layers along the wall (harmesh)
Field[1].LumenLayerThickness = 0.15; // their total thickness, x the radius
Field[1].LumenLayerRatio = 1.2;    // each layer 1.2 x the one before
Field[1].run;

Background Field = 1;
