// Distance from a discrete surface and from its boundary curves (an open
// tube of radius 1 and length 40 along z, 32 sides, from CreateTopology), and the
// Threshold a user puts on them.
// probe box: -3 -3 -2 3 3 42
Merge "tube.stl";
CreateTopology;
Field[1] = Distance;
Field[1].CurvesList = {1, 2};
Field[1].Sampling = 200;
Field[2] = Distance;
Field[2].SurfacesList = {1};
Field[3] = Threshold;
Field[3].InField = 1;
Field[3].SizeMin = 0.1; Field[3].SizeMax = 1;
Field[3].DistMin = 1; Field[3].DistMax = 8;
Background Field = 3;
