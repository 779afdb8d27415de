//! The .geo language: one test (or more) per construct, valid and invalid.

mod common;

use common::*;
use harmesh::geo::{EvalSettings, Value};
use harmesh::model::CompoundStyle;

fn num(src: &str, var: &str) -> f64 {
    match run(src).unwrap_or_else(|e| panic!("{e}")).var(var) {
        Some(Value::Num(x)) => *x,
        other => panic!("{var} = {other:?}"),
    }
}

fn list(src: &str, var: &str) -> Vec<f64> {
    match run(src).unwrap_or_else(|e| panic!("{e}")).var(var) {
        Some(Value::List(l)) => l.clone(),
        other => panic!("{var} = {other:?}"),
    }
}

fn err(src: &str) -> String {
    match run(src) {
        Ok(_) => panic!("expected an error for:\n{src}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn comments_are_ignored() {
    assert_eq!(
        num("// x = 2;\n/* x = 3;\n x = 4; */ x = 1; // x = 5;", "x"),
        1.0
    );
}

#[test]
fn arithmetic_follows_gmsh_precedence() {
    assert_eq!(num("x = 2 + 3 * 4;", "x"), 14.0);
    assert_eq!(num("x = (2 + 3) * 4;", "x"), 20.0);
    assert_eq!(num("x = -2^2;", "x"), -4.0); // '^' binds tighter than unary minus
    assert_eq!(num("x = 2^3^2;", "x"), 512.0); // right associative
    assert_eq!(num("x = 10 - 4 - 3;", "x"), 3.0); // left associative
    assert_eq!(num("x = 7 % 3;", "x"), 1.0);
    assert_eq!(num("x = 1 + 2 < 4 && 3 == 3;", "x"), 1.0);
    assert_eq!(num("x = !0 || 0;", "x"), 1.0);
    assert_eq!(num("x = 3 > 2 ? 10 : 20;", "x"), 10.0);
    assert_eq!(num("x = 1.5e-1 + .5 + 2.;", "x"), 2.65);
    assert_eq!(num("x = 1E2;", "x"), 100.0);
}

#[test]
fn builtin_functions() {
    assert_eq!(
        num("x = Sqrt(16) + Fabs(-1) + Floor(2.7) + Ceil(2.1);", "x"),
        4.0 + 1.0 + 2.0 + 3.0
    );
    assert_eq!(num("x = Sqrt[9];", "x"), 3.0); // Gmsh's bracket form
    assert!((num("x = Sin(Pi/2) + Cos(0) + Exp(0) + Log(1);", "x") - 3.0).abs() < 1e-15);
    assert_eq!(num("x = Min(3, 1, 2) + Max(1, 5);", "x"), 6.0);
    assert_eq!(num("x = Atan2(1, 1) * 4;", "x"), std::f64::consts::PI);
    assert_eq!(
        num("x = Fmod(7, 4) + Hypot(3, 4) + Round(2.5);", "x"),
        3.0 + 5.0 + 3.0
    );
    assert!(err("x = Sqrt(1, 2);").contains("takes 1 argument"));
    assert!(err("x = Nope(1);").contains("unknown function or list 'Nope'"));
}

#[test]
fn lists_ranges_length_and_indexing() {
    assert_eq!(list("l[] = {1:5};", "l"), vec![1.0, 2.0, 3.0, 4.0, 5.0]);
    assert_eq!(
        list("l[] = {1:10:3, 20};", "l"),
        vec![1.0, 4.0, 7.0, 10.0, 20.0]
    );
    assert_eq!(list("l[] = {5:1:-2};", "l"), vec![5.0, 3.0, 1.0]);
    assert_eq!(
        list("l[] = {0:1:0.25};", "l"),
        vec![0.0, 0.25, 0.5, 0.75, 1.0]
    );
    assert_eq!(num("l[] = {4, 5, 6}; n = #l[];", "n"), 3.0);
    assert_eq!(num("l[] = {4, 5, 6}; x = l[2];", "x"), 6.0);
    assert_eq!(num("l() = {4, 5, 6}; x = l(1);", "x"), 5.0); // old parenthesis syntax
    assert_eq!(
        list("l[] = {4, 5, 6}; m[] = l[{0, 2}];", "m"),
        vec![4.0, 6.0]
    );
    assert_eq!(list("l[] = {1}; l[] += {2, 3};", "l"), vec![1.0, 2.0, 3.0]);
    assert_eq!(list("l[] = {1, 2, 3}; l[] -= {2};", "l"), vec![1.0, 3.0]);
    assert_eq!(
        list("l[] = {1, 2}; l[1] = 7; l[2] = 8;", "l"),
        vec![1.0, 7.0, 8.0]
    );
    assert!(err("l[] = {1, 2}; x = l[2];").contains("index 2 out of range"));
    assert!(err("l[] = {1:3:0};").contains("step must be non-zero"));
}

#[test]
fn variables_and_compound_assignment() {
    assert_eq!(num("x = 1; x += 2; x *= 3; x -= 1; x /= 4;", "x"), 2.0);
    assert_eq!(num("i = 0; i++; i++; i--;", "i"), 1.0);
    let e = err("y = x + 1;");
    assert!(e.contains("unknown variable 'x'"), "{e}");
    assert!(e.contains("test.geo:1:5"), "{e}");
}

#[test]
fn define_constant_and_setnumber() {
    let src = "DefineConstant[ lc = {0.1, Min 0.01, Max 1, Step 0.01, Name \"Parameters/lc\"}, n = 3, s = {\"a\", Name \"P/s\"} ];";
    assert_eq!(num(src, "lc"), 0.1);
    assert_eq!(num(src, "n"), 3.0);
    let dir = tempfile::tempdir().unwrap();
    let settings = EvalSettings {
        numbers: vec![("lc".into(), 0.5)],
        ..Default::default()
    };
    // the command line overrides DefineConstant ...
    let ev = run_in(dir.path(), src, &settings).unwrap();
    assert_eq!(ev.var("lc"), Some(&Value::Num(0.5)));
    // ... and a later plain assignment overrides the command line
    let ev = run_in(dir.path(), &format!("{src} lc = 0.2;"), &settings).unwrap();
    assert_eq!(ev.var("lc"), Some(&Value::Num(0.2)));
    // DefineNumber keeps a -setnumber value too
    let settings = EvalSettings {
        numbers: vec![("funny".into(), 1.0)],
        ..Default::default()
    };
    let ev = run_in(
        dir.path(),
        "funny = DefineNumber[0, Choices{0,1}, Name \"P/f\"];",
        &settings,
    )
    .unwrap();
    assert_eq!(ev.var("funny"), Some(&Value::Num(1.0)));
    assert_eq!(
        num(
            "funny = DefineNumber[0, Choices{0,1}, Name \"P/f\"];",
            "funny"
        ),
        0.0
    );
    // DefineConstant does not redefine an existing variable
    assert_eq!(num("a = 7; DefineConstant[a = 1];", "a"), 7.0);
}

#[test]
fn for_loops() {
    assert_eq!(num("s = 0; For i In {1:4} s += i; EndFor", "s"), 10.0);
    assert_eq!(num("s = 0; For i In {1, 5, 9} s += i; EndFor", "s"), 15.0);
    assert_eq!(num("s = 0; For (1:3) s += 2; EndFor", "s"), 6.0);
    assert_eq!(num("s = 0; For (0:10:5) s++; EndFor", "s"), 3.0);
    assert_eq!(
        num(
            "s = 0; For i In {1:3} For j In {1:2} s += i*j; EndFor EndFor",
            "s"
        ),
        18.0
    );
    assert!(err("For i In {1:3} x = 1;").contains("expected"));
}

#[test]
fn if_elseif_else() {
    let src =
        |x: f64| format!("x = {x}; If (x < 0) r = -1; ElseIf (x == 0) r = 0; Else r = 1; EndIf");
    assert_eq!(num(&src(-3.0), "r"), -1.0);
    assert_eq!(num(&src(0.0), "r"), 0.0);
    assert_eq!(num(&src(2.0), "r"), 1.0);
    assert_eq!(num("r = 5; If (0) r = 1; EndIf", "r"), 5.0);
    assert!(err("If (1) r = 1;").contains("EndIf"));
}

#[test]
fn printf_sprintf_strcat_and_redirection() {
    let dir = tempfile::tempdir().unwrap();
    let src = "a = 0.5; Printf(\"a=%g n=%03d\", a, 7) > \"out.txt\"; Printf(\"%s!\", StrCat(\"x\", Sprintf(\"%.2f\", 1.0))) >> \"out.txt\";";
    run_in(dir.path(), src, &EvalSettings::default()).unwrap();
    let text = std::fs::read_to_string(dir.path().join("out.txt")).unwrap();
    assert_eq!(text, "a=0.5 n=007\nx1.00!\n");
    assert!(err("Printf(\"%g %g\", 1);").contains("more conversions"));
}

#[test]
fn exit_stops_evaluation() {
    assert_eq!(num("x = 1; Exit; x = 2;", "x"), 1.0);
}

#[test]
fn options_aliases_and_errors() {
    let ev = run("Mesh.CharacteristicLengthFactor = 0.1; Mesh.MeshSizeMax = 2; Mesh.MeshSizeMax *= 3; x = Mesh.MeshSizeFactor;").unwrap();
    assert_eq!(ev.model.options.num("Mesh.MeshSizeFactor"), 0.1);
    assert_eq!(ev.model.options.num("Mesh.MeshSizeMax"), 6.0);
    assert_eq!(ev.var("x"), Some(&Value::Num(0.1)));
    // Gmsh 2.x options that harmesh ignores are accepted
    run("Mesh.RemeshAlgorithm = 1; Mesh.RemeshParametrization = 1; Geometry.HideCompounds = 0; Mesh.Algorithm = 6; Mesh.Algorithm3D = 4; Mesh.LcIntegrationPrecision = 1e-5; Mesh.MinimumCirclePoints = 30;").unwrap();
    let e = err("Mesh.MeshSizeFactr = 1;");
    assert!(
        e.contains("unknown option 'Mesh.MeshSizeFactr'")
            && e.contains("did you mean Mesh.MeshSizeFactor"),
        "{e}"
    );
    assert!(err("Mesh.MeshSizeFactor = \"x\";").contains("takes a number"));
}

#[test]
fn merge_tags_continue_and_multi_solid() {
    let dir = fixture_dir();
    let two = "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid a\nsolid b\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid b\n";
    std::fs::write(dir.path().join("two.stl"), two).unwrap();
    let ev = run_in(
        dir.path(),
        "Merge \"sphere.stl\"; Merge \"two.stl\";",
        &EvalSettings::default(),
    )
    .unwrap();
    let tags: Vec<i32> = ev.model.surfaces.keys().copied().collect();
    assert_eq!(tags, vec![1, 2, 3]);
    assert_eq!(ev.model.surfaces[&2].solid_name, "a");
    // the two solids of one file share their common nodes (welded per file)
    let (a, b) = (
        &ev.model.surfaces[&2].triangles[0],
        &ev.model.surfaces[&3].triangles[0],
    );
    assert_eq!(a[0], b[0]);
    let e = err("Merge \"missing.stl\";");
    assert!(
        e.contains("missing.stl") && e.contains("cannot read"),
        "{e}"
    );
    assert!(err("Merge \"model.step\";").contains("not supported: Merge of"));
}

#[test]
fn merge_with_computed_path() {
    let dir = fixture_dir();
    let ev = run_in(
        dir.path(),
        "name = \"sphere\"; Merge StrCat(name, \".stl\"); Merge Sprintf(\"%s.stl\", \"torus\");",
        &EvalSettings::default(),
    )
    .unwrap();
    assert_eq!(ev.model.surfaces.len(), 2);
}

#[test]
fn compounds_in_both_dialects() {
    let dir = fixture_dir();
    let ev = run_in(
        dir.path(),
        "Merge \"sphere.stl\"; Compound Surface(100) = {1};",
        &EvalSettings::default(),
    )
    .unwrap();
    assert_eq!(ev.model.compounds[&100].style, CompoundStyle::NewEntity);
    assert_eq!(ev.model.visible_surfaces(), vec![100]);
    let ev = run_in(
        dir.path(),
        "Merge \"sphere.stl\"; Compound Surface{1};",
        &EvalSettings::default(),
    )
    .unwrap();
    assert_eq!(ev.model.compounds[&1].style, CompoundStyle::InPlace);
    assert_eq!(ev.model.visible_surfaces(), vec![1]);
    let e = run_in(
        dir.path(),
        "Merge \"sphere.stl\"; Compound Surface(100) = {7};",
        &EvalSettings::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("Surface 7 does not exist") && e.contains("existing tags: 1"),
        "{e}"
    );
}

#[test]
fn create_topology_and_compound_line() {
    let dir = fixture_dir();
    let ev = run_in(dir.path(), "Merge \"tube.stl\"; CreateTopology; Compound Surface(10) = {1}; Compound Line(20) = {1}; Compound Curve{2};", &EvalSettings::default()).unwrap();
    assert_eq!(ev.model.curves.len(), 2);
    assert_eq!(ev.model.curves[&1].nodes.len(), 16);
    assert_eq!(ev.model.compound_curves[&20], vec![1]);
    let e = run_in(
        dir.path(),
        "Merge \"tube.stl\"; Compound Line(20) = {1};",
        &EvalSettings::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("Curve 1 does not exist") && e.contains("CreateTopology"),
        "{e}"
    );
}

#[test]
fn surface_loop_volume_and_signed_lists() {
    let dir = fixture_dir();
    let ev = run_in(
        dir.path(),
        "Merge \"sphere.stl\"; Merge \"torus.stl\"; Surface Loop(2) = {1, -2}; Volume(3) = {2};",
        &EvalSettings::default(),
    )
    .unwrap();
    assert_eq!(ev.model.surface_loops[&2], vec![1, -2]);
    assert_eq!(ev.model.volumes[&3], vec![2]);
    let e = run_in(
        dir.path(),
        "Merge \"sphere.stl\"; Volume(3) = {9};",
        &EvalSettings::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("Surface Loop 9 does not exist"), "{e}");
}

#[test]
fn selectors() {
    let dir = fixture_dir();
    let ev = run_in(dir.path(), "Merge \"sphere.stl\"; Merge \"torus.stl\"; s[] = Surface{:}; Surface Loop(1) = Surface{:};", &EvalSettings::default()).unwrap();
    assert_eq!(ev.var("s"), Some(&Value::List(vec![1.0, 2.0])));
    assert_eq!(ev.model.surface_loops[&1], vec![1, 2]);
}

#[test]
fn physical_groups() {
    let dir = fixture_dir();
    let src = "Merge \"sphere.stl\"; Merge \"torus.stl\";
        Physical Surface(501) = {1};
        Physical Surface(\"Wall\") = {2};
        Physical Surface(\"Both\", 7) = {1};
        Physical Surface(7) += {2};
        Physical Surface (501) -= {1};";
    let ev = run_in(dir.path(), src, &EvalSettings::default()).unwrap();
    let p = &ev.model.physicals;
    assert_eq!(p.len(), 3);
    assert_eq!((p[0].tag, p[0].entities.clone()), (501, vec![]));
    assert_eq!((p[1].tag, p[1].name.as_deref()), (502, Some("Wall")));
    assert_eq!(
        (p[2].tag, p[2].name.as_deref(), p[2].entities.clone()),
        (7, Some("Both"), vec![1, 2])
    );
}

#[test]
fn classify_and_create_geometry_remesh_every_surface() {
    let dir = fixture_dir();
    let ev = run_in(
        dir.path(),
        "Merge \"tube.stl\"; ClassifySurfaces{40 * Pi/180, 1, 0, Pi}; CreateGeometry;",
        &EvalSettings::default(),
    )
    .unwrap();
    assert_eq!(ev.model.classify.as_ref().unwrap().len(), 4);
    assert_eq!(ev.model.compounds[&1].style, CompoundStyle::InPlace);
    assert_eq!(ev.model.curves.len(), 2);
}

#[test]
fn size_fields() {
    let ev = run("Field[1] = MathEval; Field[1].F = \"2*Sin((x+y)/5) + 3\"; Background Field = 1;")
        .unwrap();
    assert_eq!(ev.model.background_field, Some(1));
    let e = err("Field[1] = MathEval;\nField[1].F = \"2*Sin((x+y)/5) + \";");
    assert!(
        e.contains("in MathEval expression") && e.contains("test.geo:2:"),
        "{e}"
    );
    let e = err("Field[1] = MathEval; Field[1].F = \"w + 1\";");
    assert!(
        e.contains("unknown variable 'w'") && e.contains("test.geo:1:36"),
        "{e}"
    );
    assert!(err("Field[1] = Octree;").contains("not supported: Field type 'Octree'"));
    assert!(err("Background Field = 3;").contains("Field[3] is not defined"));
}

#[test]
fn coherence_mesh_merges_shared_nodes() {
    let dir = fixture_dir();
    let ev = run_in(
        dir.path(),
        "Merge \"sphere.stl\"; Merge \"sphere.stl\"; Coherence Mesh;",
        &EvalSettings::default(),
    )
    .unwrap();
    // a 10-ring, 20-sector UV sphere has 9 rings of 20 nodes and 2 poles
    assert_eq!(ev.model.nodes.len(), 9 * 20 + 2);
    assert_eq!(
        ev.model.surfaces[&1].triangles,
        ev.model.surfaces[&2].triangles
    );
}

#[test]
fn mesh_and_save_in_the_script() {
    let dir = fixture_dir();
    let ev = run_in(
        dir.path(),
        "Merge \"sphere.stl\"; Mesh 2; Save \"a.msh\"; Save \"a.vtk\"; Save \"a.stl\";",
        &EvalSettings::default(),
    )
    .unwrap();
    assert_eq!(ev.saved.len(), 3);
    for f in ["a.msh", "a.vtk", "a.stl"] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    let e = run_in(
        dir.path(),
        "Merge \"sphere.stl\"; Save \"a.xyz\";",
        &EvalSettings::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("cannot tell the format"), "{e}");
    assert!(err("Mesh 4;").contains("dimension must be 1, 2 or 3"));
}

#[test]
fn include_runs_another_file_with_shared_variables() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("params.geo"), "lc = 0.25;").unwrap();
    let ev = run_in(
        dir.path(),
        "Include \"params.geo\"; x = lc * 4;",
        &EvalSettings::default(),
    )
    .unwrap();
    assert_eq!(ev.var("x"), Some(&Value::Num(1.0)));
}

#[test]
fn syntax_errors_point_at_line_and_column() {
    let e = err("x = 1;\ny = (2 + ;\n");
    assert!(e.contains("test.geo:2:10"), "{e}");
    assert!(e.contains("y = (2 + ;"), "{e}");
    assert!(e.contains('^'), "{e}");
    // a missing ';' is shown right after the last token of the statement
    let e = err("x = 1\ny = 2;");
    assert!(
        e.contains("test.geo:1:6") && e.contains("expected ';', found 'y'"),
        "{e}"
    );
    let e = err("Merge \"a.stl\"");
    assert!(e.contains("';'"), "{e}");
}

#[test]
fn cad_constructs_are_not_supported_with_location() {
    for (src, what) in [
        ("x = 1;\nLine(1) = {1, 2};", "Line"),
        ("Ruled Surface(1) = {1};", "Ruled Surface"),
        ("Extrude {0, 0, 1} { Surface{1}; }", "Extrude"),
        ("SetFactory(\"OpenCASCADE\");", "SetFactory"),
        ("Box(1) = {0,0,0,1,1,1};", "Box"),
    ] {
        let e = err(src);
        assert!(e.contains(&format!("not supported: {what}")), "{src}: {e}");
        assert!(e.contains("test.geo:"), "{e}");
    }
    assert!(err("x = 1;\nLine(1) = {1, 2};").contains("test.geo:2:1"));
    // a Plane Surface is read, over curve loops of discrete curves
    assert!(err("Plane Surface(1) = {1};").contains("Curve Loop 1 does not exist"));
    assert!(err("Curve Loop(1) = {7};").contains("Curve 7 does not exist"));
}

#[test]
fn points_are_places_for_size_fields() {
    let ev = run("Point(3) = {1, 2.5, -4};\nPoint(4) = {0, 0, 0, 0.1};").unwrap();
    assert_eq!(ev.model.points[&3], [1.0, 2.5, -4.0]);
    assert!(ev.model.has_entity(0, 4) && !ev.model.has_entity(0, 5));
    assert!(err("Point(1) = {0, 0};").contains("a Point needs {x, y, z}"));
    assert!(err("Point(1) = \"a\";").contains("got a string"));
    // options under Gmsh's older names are the new ones
    let ev = run("Field[1] = Threshold; Field[1].IField = 2; Field[1].LcMin = 0.5;").unwrap();
    let options = &ev.model.fields[&1].options;
    assert!(options.contains_key("InField") && options.contains_key("SizeMin"));
    assert!(err("Field[1] = Distance; Field[1].Foo = 1;")
        .contains("the options of Distance: PointsList"));
}

#[test]
fn arrays_merge_as_an_stl_of_them_does() {
    let mut s = harmesh::mesh::shapes::icosphere(1.0, 2);
    // an STL holds float32 coordinates
    s.nodes
        .iter_mut()
        .for_each(|p| *p = p.map(|x| x as f32 as f64));
    let dir = tempfile::tempdir().unwrap();
    write_shape(&dir.path().join("a.stl"), &s);
    let from_file = run_in(dir.path(), "Merge \"a.stl\";", &EvalSettings::default())
        .unwrap()
        .model;
    let mut ev = harmesh::geo::Evaluator::new(&EvalSettings::default());
    assert_eq!(
        ev.merge_arrays("<arrays>", &s.nodes, &s.triangles).unwrap(),
        vec![1]
    );
    assert_eq!(ev.model.nodes, from_file.nodes);
    assert_eq!(
        ev.model.surfaces[&1].triangles,
        from_file.surfaces[&1].triangles
    );
    let e = ev
        .merge_arrays("<arrays>", &s.nodes[..3], &[[0, 1, 7]])
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("triangle 0 refers to point 7 of 3 points"),
        "{e}"
    );
}

/// `Mesh N;` and `Save` run the caller's mesher (the language does not
/// import the pipeline): without one they are refused at the statement,
/// and with one it is called with the dimension asked.
#[test]
fn mesh_and_save_run_the_mesher_the_caller_gives() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("m.geo");
    let mut ev = harmesh::geo::Evaluator::new(&EvalSettings::default());
    let e = ev
        .run_source(&script, "x = 1;\nMesh 2;".to_string())
        .unwrap_err()
        .to_string();
    assert!(e.contains("m.geo:2:") && e.contains("does not mesh"), "{e}");

    fn empty_of_dimension(
        _: &harmesh::model::Model,
        dim: u8,
    ) -> harmesh::diag::Result<harmesh::femesh::FeMesh> {
        Ok(harmesh::femesh::FeMesh {
            nodes: vec![[f64::from(dim), 0.0, 0.0]],
            entities: Vec::new(),
            blocks: Vec::new(),
            physicals: Vec::new(),
            save_all: false,
        })
    }
    let settings = EvalSettings {
        mesher: Some(empty_of_dimension),
        ..Default::default()
    };
    let mut ev = harmesh::geo::Evaluator::new(&settings);
    ev.run_source(&script, "Mesh 3;".to_string()).unwrap();
    let (dim, fe) = ev.mesh.as_ref().unwrap();
    assert_eq!((*dim, fe.nodes[0][0]), (3, 3.0));
}
