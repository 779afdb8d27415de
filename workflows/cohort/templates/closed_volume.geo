// A cohort template: the input (-setstring input PATH) remeshed at the
// case's size (-setnumber size S) and filled with tetrahedra.
Merge input;
Compound Surface{1};
Mesh.MeshSizeMax = size;
Surface Loop(1) = {1};
Volume(1) = {1};
Physical Surface("wall") = {1};
Physical Volume("inside") = {1};
