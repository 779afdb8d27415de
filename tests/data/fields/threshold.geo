// Distance from points, Threshold ramps (linear, sigmoid, stopped at DistMax),
// MathEval over other fields, and Gmsh's older option names.
// probe box: -1.5 -1.5 -1 2.5 2.5 2
Point(1) = {0, 0, 0};
Point(2) = {1, 0.5, 0.25, 0.1};
Point(7) = {0.3, 1.2, 1};
Field[1] = Distance;
Field[1].PointsList = {1, 2};
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = 0.02; Field[2].SizeMax = 0.4;
Field[2].DistMin = 0.3; Field[2].DistMax = 1.2;
Field[3] = Threshold;
Field[3].InField = 1; Field[3].Sigmoid = 1;
Field[3].SizeMin = 0.05; Field[3].SizeMax = 0.5;
Field[3].DistMin = 0.2; Field[3].DistMax = 1.5;
Field[4] = Distance;
Field[4].NodesList = {7};
Field[5] = Threshold;
Field[5].IField = 4; Field[5].LcMin = 0.01; Field[5].LcMax = 0.2;
Field[5].DistMin = 0.1; Field[5].DistMax = 0.8; Field[5].StopAtDistMax = 1;
Field[6] = Min;
Field[6].FieldsList = {2, 5};
Field[7] = MathEval;
Field[7].F = "0.5*F2 + F3*F3 + 0.01*(x + 2)";
Field[8] = Threshold;
Field[8].InField = 4;
Background Field = 6;
