// A parametric study: remesh the same input at several mesh-size factors,
// saving one mesh per size and a CSV line per run.
//
//   harmesh examples/parametric/sizes.geo -setnumber nsizes 2 -setstring outdir /tmp/
//
// -setnumber overrides the DefineConstant defaults below; outdir defaults to
// this script's directory.

DefineConstant[
  nsizes = {3, Min 1, Max 5, Name "Study/Number of sizes"},
  outdir = {"", Name "Study/Output directory"}
];

factors[] = {0.2, 0.1, 0.05, 0.025, 0.0125};
If (nsizes > #factors[])
  Printf("nsizes = %g is more than the %g factors defined", nsizes, #factors[]);
  Exit;
EndIf

Merge "../phantom/phantom.stl";
Compound Surface(100) = {1};
Physical Surface("bone") = {100};

csv = StrCat(outdir, "study.csv");
Printf("run,factor,file") > csv;
For i In {0 : nsizes - 1}
  Mesh.MeshSizeFactor = factors[i];
  If (factors[i] < 0.03)
    Printf("run %g: factor %g (fine)", i, factors[i]);
  ElseIf (factors[i] < 0.15)
    Printf("run %g: factor %g (medium)", i, factors[i]);
  Else
    Printf("run %g: factor %g (coarse)", i, factors[i]);
  EndIf
  Mesh 2;
  out = StrCat(outdir, Sprintf("phantom_f%g.msh", factors[i]));
  Save out;
  Printf("%g,%g,%s", i, factors[i], out) >> csv;
EndFor
