// Box, Ball and Cylinder fields with and without a ramp, and Min / Max of them.
// probe box: -1 -1 -1 2 2 2
Field[1] = Box;
Field[1].VIn = 0.05; Field[1].VOut = 0.5;
Field[1].XMin = 0.2; Field[1].XMax = 0.7; Field[1].YMin = -0.3; Field[1].YMax = 0.4;
Field[1].ZMin = 0; Field[1].ZMax = 1.1;
Field[1].Thickness = 0.6;
Field[2] = Ball;
Field[2].Radius = 0.4; Field[2].XCenter = 1; Field[2].YCenter = 1; Field[2].ZCenter = 0.5;
Field[2].VIn = 0.02; Field[2].VOut = 0.8; Field[2].Thickness = 0.9;
Field[3] = Cylinder;
Field[3].Radius = 0.35; Field[3].XAxis = 0.8; Field[3].YAxis = 0.6; Field[3].ZAxis = 0.3;
Field[3].XCenter = 0.4; Field[3].YCenter = 0.5; Field[3].ZCenter = 0.6;
Field[3].VIn = 0.07; Field[3].VOut = 0.3;
Field[4] = Box;
Field[4].VIn = 0.1; Field[4].VOut = 0.9;
Field[4].XMax = 1; Field[4].YMax = 1; Field[4].ZMax = 1;
Field[5] = Min;
Field[5].FieldsList = {1, 2, 3};
Field[6] = Max;
Field[6].FieldsList = {1, 4};
Field[7] = Ball;
Field[7].Radius = 0.5; Field[7].VIn = 0.3;
Background Field = 5;
