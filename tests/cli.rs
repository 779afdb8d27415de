//! The command line end to end: exit codes, messages, outputs, bad inputs.

mod common;

use common::*;
use harmesh::io::msh_read::parse_msh;

const SEED: &str = "Merge \"sphere.stl\";\nCompound Surface(100) = {1};\nSurface Loop(2) = {100};\nVolume(3) = {2};\n";

#[test]
fn seed_script_meshes_in_2d_and_writes_msh41() {
    let dir = fixture_dir();
    std::fs::write(dir.path().join("seed.geo"), SEED).unwrap();
    let o = run_cli(&["seed.geo", "-2"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    // Gmsh's default output name: the script's with .msh
    let text = std::fs::read_to_string(dir.path().join("seed.msh")).unwrap();
    assert!(text.starts_with("$MeshFormat\n4.1 0 8\n"));
    let m = parse_msh(&text).unwrap();
    // remeshed at Gmsh's default size, 0.1 x diagonal (about 0.35 here):
    // about 4π / (√3/4 δ²) ≈ 240 well-shaped triangles instead of the input's 360
    assert!(
        (150..350).contains(&m.triangles.len()),
        "{}",
        m.triangles.len()
    );
    let kmin = harmesh::mesh::quality::triangle_kappas(&m.nodes, &m.triangles)
        .into_iter()
        .fold(1.0, f64::min);
    assert!(kmin >= 0.65, "kappa min {kmin}");
    // the message counts the nodes written, not the merged input's too
    let used: std::collections::BTreeSet<u32> = m.triangles.iter().flatten().copied().collect();
    let said = format!("{} nodes, {} triangles", used.len(), m.triangles.len());
    assert!(stderr(&o).contains(&said), "{said} not in {}", stderr(&o));
}

#[test]
fn seed_script_in_3d_writes_tetrahedra_with_the_volume_tag() {
    let dir = fixture_dir();
    std::fs::write(dir.path().join("seed.geo"), SEED).unwrap();
    let o = run_cli(&["seed.geo", "-3", "-o", "out.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("out.msh")).unwrap();
    let m = parse_msh(&text).unwrap();
    assert!(m.tetrahedra.len() > 100);
    // a tetrahedron block of entity 3 (element type 4)
    assert!(
        text.lines().any(|l| l.starts_with("3 3 4 ")),
        "no tet block for Volume 3"
    );
}

#[test]
fn syntax_error_prints_location_and_caret_and_writes_nothing() {
    let dir = fixture_dir();
    std::fs::write(
        dir.path().join("bad.geo"),
        "Merge \"sphere.stl\";\nCompound Surface(100) = {1;\n",
    )
    .unwrap();
    let o = run_cli(&["bad.geo", "-2", "-o", "out.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("bad.geo:2:27"), "{err}");
    assert!(err.contains("Compound Surface(100) = {1;"), "{err}");
    assert!(err.contains('^'), "{err}");
    assert!(!dir.path().join("out.msh").exists());
    // no temporary file left behind either
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("harmesh"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn a_bare_stl_with_0_is_converted_and_formats_follow_extension() {
    let dir = fixture_dir();
    for (out, magic) in [("t.vtk", "# vtk DataFile"), ("t.msh", "$MeshFormat")] {
        let o = run_cli(&["torus.stl", "-0", "-o", out], dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(std::fs::read_to_string(dir.path().join(out))
            .unwrap()
            .starts_with(magic));
    }
    let o = run_cli(
        &["torus.stl", "-0", "-o", "t2.msh", "-format", "msh22"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(dir.path().join("t2.msh"))
        .unwrap()
        .starts_with("$MeshFormat\n2.2 0 8"));
    let o = run_cli(&["torus.stl", "-0", "-o", "t3.stl"], dir.path());
    assert!(o.status.success());
    // the input's triangles, unchanged
    assert_eq!(
        std::fs::metadata(dir.path().join("t3.stl")).unwrap().len(),
        84 + 50 * 2 * 24 * 10
    );
}

#[test]
fn a_bare_stl_with_2_is_remeshed_at_a_size_from_the_input_that_the_flags_change() {
    let dir = tempfile::tempdir().unwrap();
    // 81,920 triangles with edges about 0.02: the default aims at 50,000
    write_shape(
        &dir.path().join("ball.stl"),
        &harmesh::mesh::shapes::icosphere(1.0, 6),
    );
    let count = |args: &[&str]| {
        let mut all = vec!["ball.stl", "-2", "-o", "b.msh"];
        all.extend_from_slice(args);
        let o = run_cli(&all, dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("remeshed as one compound per surface at size"),
            "{}",
            stderr(&o)
        );
        let m = parse_msh(&std::fs::read_to_string(dir.path().join("b.msh")).unwrap()).unwrap();
        let ks = harmesh::mesh::quality::triangle_kappas(&m.nodes, &m.triangles);
        assert!(ks.iter().cloned().fold(1.0, f64::min) >= 0.65);
        m.triangles.len()
    };
    let default = count(&[]);
    assert!((40_000..60_000).contains(&default), "{default}");
    // -clmax gives the size (Gmsh's default 0.1 x diagonal, capped): area 4π
    // over the area of an equilateral triangle of 0.2
    let capped = count(&["-clmax", "0.2"]);
    assert!((550..950).contains(&capped), "{capped}");
    let scaled = count(&["-clscale", "2"]);
    assert!(
        scaled * 3 < default && scaled * 5 > default,
        "{scaled} against {default}"
    );
}

#[test]
fn output_never_overwrites_the_input() {
    let dir = fixture_dir();
    let before = std::fs::read(dir.path().join("torus.stl")).unwrap();
    let o = run_cli(&["torus.stl", "-2", "-o", "torus.stl"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("which this run reads"));
    assert_eq!(std::fs::read(dir.path().join("torus.stl")).unwrap(), before);
}

#[test]
fn setnumber_overrides_define_constant() {
    let dir = fixture_dir();
    std::fs::write(
        dir.path().join("p.geo"),
        "DefineConstant[ n = {1, Name \"P/n\"} ];\nPrintf(\"n=%g\", n);\n",
    )
    .unwrap();
    let o = run_cli(&["p.geo", "-setnumber", "n", "-3"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "n=-3");
    let o = run_cli(&["p.geo"], dir.path());
    assert_eq!(stdout(&o).trim(), "n=1");
    let o = run_cli(&["p.geo", "-setnumber", "n", "abc"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("'abc' is not a number"));
}

#[test]
fn command_line_sizes_override_the_script() {
    let dir = fixture_dir();
    std::fs::write(
        dir.path().join("s.geo"),
        "Mesh.CharacteristicLengthFactor = 0.1;\nPrintf(\"f=%g max=%g\", Mesh.MeshSizeFactor, Mesh.MeshSizeMax);\n",
    )
    .unwrap();
    let o = run_cli(&["s.geo", "-clscale", "0.5", "-clmax", "2"], dir.path());
    assert_eq!(stdout(&o).trim(), "f=0.5 max=2");
    let o = run_cli(&["s.geo", "-clmax", "-1"], dir.path());
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn parametric_example_loops_over_sizes() {
    let out = tempfile::tempdir().unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let outdir = format!("{}/", out.path().display());
    let o = run_cli(
        &[
            "examples/parametric/sizes.geo",
            "-setnumber",
            "nsizes",
            "2",
            "-setstring",
            "outdir",
            &outdir,
        ],
        root,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("run 0: factor 0.2 (coarse)"));
    assert!(stdout(&o).contains("run 1: factor 0.1 (medium)"));
    let csv = std::fs::read_to_string(out.path().join("study.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    for f in ["phantom_f0.2.msh", "phantom_f0.1.msh"] {
        let m = parse_msh(&std::fs::read_to_string(out.path().join(f)).unwrap()).unwrap();
        assert!(!m.triangles.is_empty());
    }
    // the If/Exit guard
    let o = run_cli(
        &["examples/parametric/sizes.geo", "-setnumber", "nsizes", "9"],
        root,
    );
    assert!(stdout(&o).contains("nsizes = 9 is more than the 5 factors defined"));
}

#[test]
fn bad_stl_inputs_give_clear_errors_and_exit_1() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases = [
        ("truncated_binary.stl", "header says 10 triangles"),
        ("count_mismatch.stl", "header says 3 triangles"),
        ("nan.stl", "triangle 2 vertex 2 has a non-finite coordinate"),
        ("empty.stl", "empty file"),
        ("random_bytes.stl", "header says"),
        (
            "missing_endloop.stl",
            "line 7: expected 'endloop', found 'endfacet'",
        ),
        ("huge_count.stl", "header says 40000000 triangles"),
        ("inf_ascii.stl", "line 5: non-finite vertex coordinate"),
    ];
    let out = tempfile::tempdir().unwrap();
    for (file, msg) in cases {
        let path = root.join("tests/data/bad").join(file);
        let before = std::fs::read(&path).unwrap();
        let target = out.path().join("x.msh");
        let o = harmesh()
            .arg(&path)
            .arg("-2")
            .arg("-o")
            .arg(&target)
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{file}: {err}");
        assert!(err.contains(msg) && err.contains(file), "{file}: {err}");
        assert!(!err.contains("panicked"), "{file}: {err}");
        assert!(!target.exists(), "{file}");
        assert_eq!(std::fs::read(&path).unwrap(), before, "input modified");
        // stats reports the same error
        let o = harmesh().arg("stats").arg(&path).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{file}");
        assert!(stderr(&o).contains(msg), "{file}: {}", stderr(&o));
    }
}

#[test]
fn bad_arguments() {
    let dir = fixture_dir();
    let o = run_cli(&[], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no input file"));
    let o = run_cli(&["missing.geo", "-2"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing.geo") && stderr(&o).contains("cannot read"));
    let o = run_cli(&["torus.stl", "-2", "-format", "obj"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("unknown format 'obj'"));
    let o = run_cli(&["--nonsense"], dir.path());
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn help_documents_flags_with_examples() {
    let o = harmesh().arg("--help").output().unwrap();
    let out = stdout(&o);
    for flag in [
        "-setnumber",
        "-clmax",
        "-clscale",
        "-format",
        "Examples:",
        "harmesh skull.geo -2 -o skull.msh",
    ] {
        assert!(out.contains(flag), "{flag} missing from --help");
    }
}

#[test]
fn stats_json_on_a_torus() {
    let dir = fixture_dir();
    let o = run_cli(&["stats", "torus.stl", "--json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["genus"], 1.0);
    assert_eq!(v["components"], 1);
    assert_eq!(v["boundary_loops"], 0);
    assert_eq!(v["triangles"], 480);
    assert_eq!(v["vertices"], 240);
}

#[test]
fn non_manifold_edge_is_repaired_on_merge_unless_refused() {
    let dir = tempfile::tempdir().unwrap();
    // a closed tetrahedron surface plus a fin on one of its edges
    let text = "solid fin
facet normal 0 0 0
outer loop
vertex 0 0 0
vertex 0 1 0
vertex 1 0 0
endloop
endfacet
facet normal 0 0 0
outer loop
vertex 0 0 0
vertex 1 0 0
vertex 0 0 1
endloop
endfacet
facet normal 0 0 0
outer loop
vertex 0 0 0
vertex 0 0 1
vertex 0 1 0
endloop
endfacet
facet normal 0 0 0
outer loop
vertex 1 0 0
vertex 0 1 0
vertex 0 0 1
endloop
endfacet
facet normal 0 0 0
outer loop
vertex 0 0 0
vertex 1 0 0
vertex 0.5 -1 -1
endloop
endfacet
endsolid fin
";
    std::fs::write(dir.path().join("fin.stl"), text).unwrap();
    std::fs::write(
        dir.path().join("a.geo"),
        "Mesh.RepairNonManifold = 0;\nMerge \"fin.stl\";\nCompound Surface(10) = {1};\n",
    )
    .unwrap();
    let o = run_cli(&["a.geo", "-2", "-o", "a.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("1 non-manifold edge(s)") && err.contains("(0.500000, 0.000000, 0.000000)"),
        "{err}"
    );
    assert!(err.contains("Mesh.RepairNonManifold = 0"), "{err}");
    assert!(!dir.path().join("a.msh").exists());
    // by default: repaired on Merge, said in one line with the place
    std::fs::write(
        dir.path().join("b.geo"),
        "Merge \"fin.stl\";\nCompound Surface(10) = {1};\n",
    )
    .unwrap();
    let o = run_cli(&["b.geo", "-2", "-o", "b.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("1 triangles dropped at non-manifold edges"),
        "{err}"
    );
    assert!(
        err.contains("1 non-manifold edges repaired (the first at (0.500000, 0.000000, 0.000000)"),
        "{err}"
    );
    assert_eq!(err.matches("Warning").count(), 1, "{err}");
    // the repaired surface (three faces of the tetrahedron and the fin, which
    // continues the dropped face's neighbour best: one boundary loop) is
    // remeshed with the same topology
    let m = parse_msh(&std::fs::read_to_string(dir.path().join("b.msh")).unwrap()).unwrap();
    let topo = harmesh::mesh::topology::EdgeTopology::build(&m.triangles);
    let comps = harmesh::mesh::topology::component_topology(&m.triangles, &topo);
    assert_eq!(comps.len(), 1);
    assert_eq!((comps[0].genus, comps[0].boundary_loops), (0.0, 1));
}

/// Two boxes touching along an edge (one STL, four triangles on each edge
/// of the shared line): refused with `Mesh.RepairNonManifold = 0`; by
/// default they are parted, nothing dropped, and remeshed as two closed boxes. As
/// one Surface Loop they still touch, which TetGen cannot fill: the error
/// says where and what to do, and no file is written.
#[test]
fn boxes_touching_along_an_edge_are_parted_and_remeshed_closed() {
    use harmesh::mesh::shapes;
    let dir = tempfile::tempdir().unwrap();
    let (a, _) = shapes::box_surface([0.0; 3], [1.0; 3], 4);
    let (b, _) = shapes::box_surface([1.0, 1.0, 0.0], [2.0, 2.0, 1.0], 4);
    let mut both = a.clone();
    let offset = both.nodes.len() as u32;
    both.nodes.extend(&b.nodes);
    both.triangles
        .extend(b.triangles.iter().map(|t| t.map(|v| v + offset)));
    write_shape(&dir.path().join("boxes.stl"), &both);
    let script = "Merge \"boxes.stl\";\nCompound Surface(10) = {1};\n";
    std::fs::write(
        dir.path().join("a.geo"),
        format!("Mesh.RepairNonManifold = 0;\n{script}"),
    )
    .unwrap();
    let o = run_cli(
        &["a.geo", "-3", "-clscale", "0.2", "-o", "a.msh"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("non-manifold edge(s)"),
        "{}",
        stderr(&o)
    );
    std::fs::write(dir.path().join("b.geo"), script).unwrap();
    let o = run_cli(
        &["b.geo", "-3", "-clscale", "0.2", "-o", "b.msh"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("non-manifold edges where two surfaces touched split")
            && !err.contains("dropped"),
        "{err}"
    );
    let m = parse_msh(&std::fs::read_to_string(dir.path().join("b.msh")).unwrap()).unwrap();
    let topo = harmesh::mesh::topology::EdgeTopology::build(&m.triangles);
    let comps = harmesh::mesh::topology::component_topology(&m.triangles, &topo);
    assert_eq!(comps.len(), 2);
    for c in comps {
        assert_eq!((c.genus, c.boundary_loops), (0.0, 0), "{c:?}");
    }
    std::fs::write(
        dir.path().join("c.geo"),
        format!(
            "Mesh.RepairNonManifold = 1;\n{script}Surface Loop(1) = {{10}};\nVolume(1) = {{1}};\n"
        ),
    )
    .unwrap();
    let o = run_cli(
        &["c.geo", "-3", "-clscale", "0.2", "-o", "c.msh"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("TetGen changed the surface nodes") && err.contains("its own Surface Loop"),
        "{err}"
    );
    assert!(!dir.path().join("c.msh").exists());
}

fn png_size(path: &std::path::Path) -> (u32, u32) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let r = dec.read_info().unwrap();
    (r.info().width, r.info().height)
}

#[test]
fn stats_png_compare_and_view_write_pictures() {
    let dir = fixture_dir();
    let o = run_cli(&["torus.stl", "-3", "-o", "torus.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run_cli(
        &[
            "stats",
            "sphere.stl",
            "--compare",
            "torus.msh",
            "--png",
            "h.png",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    assert!(
        table.contains("sphere.stl") && table.contains("torus.msh") && table.contains("gamma mean"),
        "{table}"
    );
    // two panels (kappa and gamma) of 430 pixels
    assert_eq!(png_size(&dir.path().join("h.png")), (960, 860));
    let o = run_cli(
        &[
            "view",
            "torus.msh",
            "-o",
            "v.png",
            "--view",
            "all",
            "--size",
            "400x300",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(png_size(&dir.path().join("v.png")), (400, 300));
    let o = run_cli(
        &["view", "torus.msh", "-o", "v2.png", "--view", "sideways"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("unknown view 'sideways'"));
    let o = run_cli(&["stats", "missing.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn atlas_writes_charts_maps_json_and_a_picture() {
    let dir = fixture_dir();
    let o = run_cli(
        &[
            "atlas",
            "torus.stl",
            "--json",
            "-o",
            "charts.msh",
            "--param-dir",
            "uv",
            "--png",
            "charts.png",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let charts = v["charts"].as_array().unwrap();
    assert!(charts.len() >= 2, "a torus needs at least two charts");
    let mut total = 0;
    for c in charts {
        assert_eq!(c["genus"], 0.0);
        assert!(c["boundary_loops"].as_u64().unwrap() >= 1);
        assert!(c["aspect_ratio"].as_f64().unwrap() < 4.0);
        assert_eq!(c["flipped"], 0);
        assert_eq!(c["crowded"], 0);
        total += c["triangles"].as_u64().unwrap();
        // the (u, v) image: every triangle positively oriented, inside the unit disk
        let uv = parse_msh(
            &std::fs::read_to_string(dir.path().join(format!("uv/chart_{}.msh", c["chart"])))
                .unwrap(),
        )
        .unwrap();
        assert_eq!(uv.triangles.len() as u64, c["triangles"].as_u64().unwrap());
        for t in &uv.triangles {
            let [a, b, q] = t.map(|i| uv.nodes[i as usize]);
            assert!((b[0] - a[0]) * (q[1] - a[1]) - (q[0] - a[0]) * (b[1] - a[1]) > 0.0);
        }
        assert!(uv
            .nodes
            .iter()
            .all(|p| p[0].hypot(p[1]) <= 1.0 + 1e-12 && p[2] == 0.0));
    }
    assert_eq!(total, 480);
    let m = parse_msh(&std::fs::read_to_string(dir.path().join("charts.msh")).unwrap()).unwrap();
    assert_eq!(m.triangles.len(), 480);
    assert_eq!(png_size(&dir.path().join("charts.png")), (1600, 900));
    // a closed sphere needs two charts at least (a chart must have a boundary)
    let o = run_cli(&["atlas", "sphere.stl"], dir.path());
    assert!(o.status.success());
    assert!(!stdout(&o).contains(": 1 charts"), "{}", stdout(&o));
}

#[test]
fn stats_reports_area_boxes_and_sizes_against_a_target() {
    let dir = tempfile::tempdir().unwrap();
    let (s, _) = harmesh::mesh::shapes::box_surface([0.0; 3], [1.0, 2.0, 3.0], 4);
    write_shape(&dir.path().join("box.stl"), &s);
    let o = run_cli(&["stats", "box.stl", "--json", "--size", "0.5"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!((v["area"].as_f64().unwrap() - 22.0).abs() < 1e-9);
    let e: Vec<f64> = v["obb_extents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (e[0] - 3.0).abs() < 1e-6 && (e[1] - 2.0).abs() < 1e-6 && (e[2] - 1.0).abs() < 1e-6,
        "{e:?}"
    );
    assert_eq!(v["bbox"]["max"][2], 3.0);
    // 4 x 4 squares per face: edges 0.25..0.75 long, most outside [0.35, 0.7] for δ = 0.5
    let within = v["size"]["edges_within_0.7_1.4"].as_f64().unwrap();
    assert!(within > 0.0 && within < 1.0, "{within}");
    assert_eq!(v["orientation"], serde_json::Value::Null);
    assert_eq!(v["consistently_oriented"], true);
    let o = run_cli(&["stats", "box.stl", "--size", "-1"], dir.path());
    assert_eq!(o.status.code(), Some(1));
}

/// The same closed sphere given twice is meshed once, with a warning that
/// names the pair; two closed boxes that overlap in a face cannot be
/// remeshed in parts (each would be meshed across the face) and are refused
/// with a hint.
#[test]
fn a_surface_given_twice_is_meshed_once_and_solids_overlapping_in_a_face_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let s = harmesh::mesh::shapes::icosphere(1.0, 2);
    let text = harmesh::mesh::shapes::to_multi_solid_ascii(
        &s.nodes,
        &[s.triangles.clone(), s.triangles.clone()],
    );
    std::fs::write(dir.path().join("two.stl"), text).unwrap();
    std::fs::write(
        dir.path().join("two.geo"),
        "Merge \"two.stl\";\nCompound Surface(10) = {1, 2};\n",
    )
    .unwrap();
    let o = run_cli(&["two.geo", "-2", "-o", "two.stl.out.stl"], dir.path());
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(
            "Surface 2 is the same 320 triangles as Surface 1 (one wall given twice): meshed once"
        ),
        "{err}"
    );
    let o = run_cli(&["stats", "two.stl.out.stl", "--json"], dir.path());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["components"], 1, "{v}");
    assert_eq!(v["non_manifold_edges"], 0, "{v}");
    // two unit boxes side by side, each closed: their common face is in both
    let (a, _) = harmesh::mesh::shapes::box_surface([0.0; 3], [1.0; 3], 2);
    let (b, _) = harmesh::mesh::shapes::box_surface([1.0, 0.0, 0.0], [2.0, 1.0, 1.0], 2);
    let mut nodes = a.nodes.clone();
    let base = nodes.len() as u32;
    nodes.extend(b.nodes.iter().copied());
    let b_tris: Vec<[u32; 3]> = b.triangles.iter().map(|t| t.map(|v| v + base)).collect();
    let text = harmesh::mesh::shapes::to_multi_solid_ascii(&nodes, &[a.triangles.clone(), b_tris]);
    std::fs::write(dir.path().join("two.stl"), text).unwrap();
    let o = run_cli(&["two.geo", "-2", "-o", "two.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("together they are not a manifold"), "{err}");
    assert!(err.contains("one compound per closed shell"), "{err}");
    assert!(!dir.path().join("two.msh").exists());
}

/// A slab 0.6 thick at the default size (0.1 × diagonal ≈ 1.415, so
/// 0.42 δ): meshed without the thickness bound, its rims are bridged
/// (sharp edges everywhere at this size keep no feature lines) and the mesh
/// misses them by 5 × the Hausdorff target, so the next mesh bounds the
/// size by the thickness and its big faces are meshed at it; with the
/// option off, at δ. The report says which; the slab stays a closed
/// genus-0 surface either way.
#[test]
fn a_thin_wall_is_meshed_at_its_thickness_when_the_mesh_needs_it() {
    let dir = tempfile::tempdir().unwrap();
    let (slab, _) = harmesh::mesh::shapes::box_surface([0.0; 3], [10.0, 10.0, 0.6], 20);
    write_shape(&dir.path().join("slab.stl"), &slab);
    let count = |extra: &str| {
        let geo = format!("{extra}Merge \"slab.stl\";\nCompound Surface(100) = {{1}};\n");
        std::fs::write(dir.path().join("slab.geo"), geo).unwrap();
        let o = run_cli(
            &["slab.geo", "-2", "-o", "out.stl", "--report", "r.json"],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap())
                .unwrap();
        let o = run_cli(&["stats", "out.stl", "--json"], dir.path());
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v["genus"], 0.0);
        assert_eq!(v["boundary_loops"], 0);
        let c = &r["compounds"][0];
        (
            v["triangles"].as_f64().unwrap(),
            c["thickness_cap"].as_str().unwrap().to_string(),
            c["remeshes"].as_u64().unwrap(),
        )
    };
    // one correction: the bound (and smaller sizes at the rims it missed)
    let (bounded, cap, meshes) = count("Mesh.RemeshFidelityPasses = 1;\n");
    assert_eq!((cap.as_str(), meshes), ("applied", 2));
    // no correction: the mesh at δ, judged and kept as it is
    let (unbounded, cap, meshes) = count("Mesh.RemeshFidelityPasses = 0;\n");
    assert_eq!((cap.as_str(), meshes), ("not needed", 1));
    let (_, cap, _) = count("Mesh.RemeshFidelityPasses = 1;\nMesh.RemeshThicknessFactor = 0;\n");
    assert_eq!(cap.as_str(), "no thin wall");
    // area 224: 224 / (√3/4 h²) ≈ 1,440 triangles at h = 0.6, 260 at 1.415
    assert!(bounded > 3.0 * unbounded, "{bounded} against {unbounded}");
}

/// The shared tooth at δ = 1 % of its diagonal has plates 0.5–1 δ thick.
/// Meshed without the thickness bound it keeps its genus (1) and stays
/// within the Hausdorff target, so the bound is not applied, and the edges
/// keep to δ: 81 % of them within [0.7 δ, 1.4 δ] with the bound, 100 %
/// without it (meshq, scripts/check-remesh).
#[test]
fn the_tooth_needs_no_thickness_bound_and_keeps_its_edges_at_delta() {
    let dir = tempfile::tempdir().unwrap();
    let stl = common::shared_dir().join("data/tooth_part1_femap_ascii.stl");
    let geo = format!(
        "Merge \"{}\";\nCompound Surface(100) = {{1}};\n",
        stl.display()
    );
    std::fs::write(dir.path().join("tooth.geo"), geo).unwrap();
    let o = run_cli(
        &[
            "tooth.geo",
            "-2",
            "-clscale",
            "0.1",
            "-o",
            "out.stl",
            "--report",
            "r.json",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap()).unwrap();
    let c = &r["compounds"][0];
    assert_eq!(c["thickness_cap"], "not needed");
    let delta = c["size"].as_f64().unwrap();
    let o = run_cli(
        &["stats", "out.stl", "--json", "--size", &delta.to_string()],
        dir.path(),
    );
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["genus"], 1.0);
    let within = v["size"]["edges_within_0.7_1.4"].as_f64().unwrap();
    assert!(within >= 0.9, "{within}");
}

/// `--report` lists every mesh made and its verdict: the large intestine
/// at δ = 1 % of its diagonal still misses its folds after the
/// insertions, and its thin flap is missed by the mesh made without the
/// thickness bound, so it is meshed again with the bound and smaller sizes
/// there, unless `Mesh.RemeshFidelityPasses = 0`; the compound's figures
/// agree with the mesh written. The corrections do not follow the flap to
/// a knife edge: its tetrahedra keep γ ≥ 0.25 (0.33; without the bound,
/// refined, a 15° wedge and γ 0.147 there).
#[test]
fn the_report_lists_every_mesh_and_agrees_with_the_mesh_kept() {
    let dir = tempfile::tempdir().unwrap();
    let stl = common::shared_dir().join("data/large_intestine_gca.stl");
    let report = |extra: &str| {
        let geo = format!(
            "{extra}Merge \"{}\";\nCompound Surface(100) = {{1}};\nSurface Loop(1) = {{100}};\nVolume(1) = {{1}};\n",
            stl.display()
        );
        std::fs::write(dir.path().join("intestine.geo"), geo).unwrap();
        let o = run_cli(
            &[
                "intestine.geo",
                "-3",
                "-clscale",
                "0.1",
                "-o",
                "out.msh",
                "--report",
                "r.json",
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(dir.path().join("out.msh")).unwrap();
        let m = parse_msh(&text).unwrap();
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap())
                .unwrap();
        let c = r["compounds"][0].clone();
        assert_eq!(c["triangles"].as_u64().unwrap() as usize, m.triangles.len());
        let kmin = harmesh::mesh::quality::triangle_kappas(&m.nodes, &m.triangles)
            .into_iter()
            .fold(1.0, f64::min);
        assert!((c["kappa"]["min"].as_f64().unwrap() - kmin).abs() < 1e-9);
        assert!(c["optimiser"]["inserted"].is_u64());
        let o = run_cli(&["stats", "out.msh", "--json"], dir.path());
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let meshes = c["meshes"].as_array().unwrap().clone();
        assert_eq!(meshes.len() as u64, c["remeshes"].as_u64().unwrap());
        for mesh in &meshes {
            assert!(mesh["seconds"].as_f64().unwrap() > 0.0, "{mesh}");
            assert!(mesh["topology_kept"].is_boolean(), "{mesh}");
        }
        (c, meshes, v["gamma"]["min"].as_f64().unwrap())
    };
    let (c, meshes, gamma_min) = report("");
    assert!((2..=4).contains(&meshes.len()), "{} meshes", meshes.len());
    // the first, without the bound, misses the input; the one kept does not
    let first_miss = meshes[0]["worst_miss"].as_f64().unwrap();
    assert!(first_miss > 1.0, "{first_miss}");
    assert_eq!(meshes[0]["thickness_bound"], "not needed");
    let kept = &meshes[c["kept_mesh"].as_u64().unwrap() as usize - 1];
    assert!(kept["worst_miss"].as_f64().unwrap() <= 1.0, "{kept}");
    assert_eq!(c["thickness_cap"], "applied");
    assert_eq!(kept["thickness_bound"], "applied");
    assert!(gamma_min >= 0.25, "{gamma_min}");
    let (c, meshes, _) = report("Mesh.RemeshFidelityPasses = 0;\n");
    assert_eq!((meshes.len(), c["kept_mesh"].as_u64()), (1, Some(1)));
}

/// Surfaces remeshed apart meet node to node where they share a boundary
/// line. A box given as six solids (one per face), one compound per face:
/// the six meshes make one closed genus-0 surface (without shared lines they
/// would be six open squares), and it bounds a volume. A tube given as two
/// halves: the half remeshed and the half kept as it is still make one
/// tube with its two end loops; with both halves remeshed (several charts
/// meet the shared circle, so interfaces end on it) the same.
#[test]
fn compounds_remeshed_apart_share_their_common_lines() {
    use harmesh::mesh::shapes;
    let dir = tempfile::tempdir().unwrap();
    let stats = |file: &str| {
        let o = run_cli(&["stats", file, "--json"], dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str::<serde_json::Value>(&stdout(&o)).unwrap()
    };
    let (b, faces) = shapes::box_surface([0.0; 3], [1.0, 1.0, 1.0], 4);
    let solids: Vec<Vec<[u32; 3]>> = faces
        .iter()
        .map(|r| b.triangles[r.clone()].to_vec())
        .collect();
    std::fs::write(
        dir.path().join("faces.stl"),
        shapes::to_multi_solid_ascii(&b.nodes, &solids),
    )
    .unwrap();
    let compounds: String = (1..=6)
        .map(|i| format!("Compound Surface{{{i}}};\n"))
        .collect();
    std::fs::write(
        dir.path().join("faces.geo"),
        format!(
            "Merge \"faces.stl\";\n{compounds}Surface Loop(1) = {{1:6}};\nVolume(1) = {{1}};\n"
        ),
    )
    .unwrap();
    let o = run_cli(
        &["faces.geo", "-3", "-clscale", "0.15", "-o", "faces.msh"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("not be conforming"), "{}", stderr(&o));
    let v = stats("faces.msh");
    assert_eq!(v["components"], 1, "{v}");
    assert_eq!(v["boundary_loops"], 0, "{v}");
    assert_eq!(v["genus"], 0.0, "{v}");
    assert_eq!(v["edge_manifold"], true, "{v}");
    assert!(v["tetrahedra"].as_u64().unwrap() > 0, "{v}");
    assert!(v["kappa"]["min"].as_f64().unwrap() > 0.6, "{v}");

    let tube = shapes::open_cylinder(1.0, 16.0, 24, 64);
    let half = tube.triangles.len() / 2;
    std::fs::write(
        dir.path().join("tube.stl"),
        shapes::to_multi_solid_ascii(
            &tube.nodes,
            &[
                tube.triangles[..half].to_vec(),
                tube.triangles[half..].to_vec(),
            ],
        ),
    )
    .unwrap();
    // charts of aspect ratio below 1.5: several along each half
    for compounds in [
        "Compound Surface{1};\n",
        "Mesh.RemeshMaxAspectRatio = 1.5;\nCompound Surface{1};\nCompound Surface{2};\n",
    ] {
        std::fs::write(
            dir.path().join("tube.geo"),
            format!("Merge \"tube.stl\";\n{compounds}"),
        )
        .unwrap();
        let o = run_cli(
            &[
                "tube.geo", "-2", "-clscale", "0.05", "-o", "tube.msh", "--report", "r.json",
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let v = stats("tube.msh");
        assert_eq!(v["components"], 1, "{compounds}{v}");
        assert_eq!(v["boundary_loops"], 2, "{compounds}{v}");
        assert_eq!(v["edge_manifold"], true, "{compounds}{v}");
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap())
                .unwrap();
        let charts = r["compounds"][0]["charts"].as_u64().unwrap();
        assert!(charts >= 4 || !compounds.contains("Ratio"), "{r}");
    }
}

/// `harmesh examples/two_regions/remesh.geo -3 -clscale SCALE -o OUT`, run
/// from the repository.
fn mesh_two_regions(scale: &str, out: &std::path::Path) -> std::process::Output {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = out.to_str().unwrap();
    let args = [
        "examples/two_regions/remesh.geo",
        "-3",
        "-clscale",
        scale,
        "-o",
        out,
    ];
    run_cli(&args, root)
}

/// The bundled two-region example: three surfaces remeshed as three
/// compounds meet node to node on the wall's rim (one component, no
/// boundary), both volumes are filled, and the physical groups name the
/// outer shell, the wall and the two regions.
#[test]
fn the_two_region_example_meshes_both_regions_with_their_names() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("two.msh");
    let o = mesh_two_regions("0.2", &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.matches("tetrahedra, gamma").count(), 2, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    for name in [
        "2 1 \"outer\"",
        "2 2 \"wall\"",
        "3 3 \"upper\"",
        "3 4 \"lower\"",
    ] {
        assert!(text.contains(name), "{name}");
    }
    let o = run_cli(&["stats", out.to_str().unwrap(), "--json"], dir.path());
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(
        (&v["components"], &v["boundary_loops"]),
        (&1.into(), &0.into()),
        "{v}"
    );
    assert!(v["kappa"]["min"].as_f64().unwrap() > 0.65, "{v}");
    assert!(v["gamma"]["min"].as_f64().unwrap() > 0.25, "{v}");
}

/// Two halves of a tube in two STL files: merged, their common circle is two
/// sets of nodes at the same places. A warning names the pair, a place and
/// `Coherence Mesh;`; with it, the halves share the circle and the two
/// compounds meet node to node (one component, two end loops).
#[test]
fn surfaces_from_two_files_that_meet_without_sharing_nodes_are_named() {
    use harmesh::mesh::shapes::{open_cylinder, Shape};
    let dir = tempfile::tempdir().unwrap();
    let tube = open_cylinder(1.0, 4.0, 16, 8);
    let half = tube.triangles.len() / 2;
    for (name, tris) in [
        ("a.stl", &tube.triangles[..half]),
        ("b.stl", &tube.triangles[half..]),
    ] {
        let part = Shape {
            nodes: tube.nodes.clone(),
            triangles: tris.to_vec(),
        };
        write_shape(&dir.path().join(name), &part);
    }
    let run = |coherence: &str| {
        std::fs::write(
            dir.path().join("t.geo"),
            format!("Merge \"a.stl\";\nMerge \"b.stl\";\n{coherence}Compound Surface{{1}};\nCompound Surface{{2}};\n"),
        )
        .unwrap();
        let o = run_cli(&["t.geo", "-2", "-o", "t.msh"], dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        let o2 = run_cli(&["stats", "t.msh", "--json"], dir.path());
        let v: serde_json::Value = serde_json::from_str(&stdout(&o2)).unwrap();
        (stderr(&o), v)
    };
    let (err, v) = run("");
    assert!(
        err.contains("Surfaces 1 and 2 have 16 boundary node(s) at the same place")
            && err.contains("Coherence Mesh;"),
        "{err}"
    );
    assert_eq!(v["components"], 2, "{v}");
    let (err, v) = run("Coherence Mesh;\n");
    assert!(!err.contains("at the same place"), "{err}");
    assert_eq!(
        (&v["components"], &v["boundary_loops"]),
        (&1.into(), &2.into()),
        "{v}"
    );
}

/// The blocks of an MSH 4.1 file's $Elements: (dim, entity tag, element
/// type, node tags of each element).
fn msh41_blocks(text: &str) -> Vec<(i32, i32, i32, Vec<Vec<u64>>)> {
    let body = text
        .split("$Elements\n")
        .nth(1)
        .unwrap()
        .split("$EndElements")
        .next()
        .unwrap();
    let mut lines = body.lines().skip(1);
    let mut out = Vec::new();
    while let Some(header) = lines.next() {
        let h: Vec<i64> = header
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        let elements = (0..h[3])
            .map(|_| {
                let l = lines.next().unwrap();
                l.split_whitespace()
                    .skip(1)
                    .map(|x| x.parse().unwrap())
                    .collect()
            })
            .collect();
        out.push((h[0] as i32, h[1] as i32, h[2] as i32, elements));
    }
    out
}

/// `CreateTopology` makes the tube's two end rings into curves 1 and 2.
/// After the remesh, their line elements run along the remeshed boundary:
/// every node is a node of the triangles, each ring is one closed chain
/// (every node in two elements) of about 2π/δ segments, and a `Compound
/// Line` over a ring carries the same elements.
#[test]
fn curves_of_a_remeshed_compound_follow_its_new_boundary() {
    let dir = fixture_dir();
    std::fs::write(
        dir.path().join("rings.geo"),
        "Merge \"tube.stl\";\nCreateTopology;\nCompound Surface(100) = {1};\nCompound Line(11) = {1};\n\
         Physical Surface(1) = {100};\nPhysical Line(2) = {1, 2};\nPhysical Line(3) = {11};\n",
    )
    .unwrap();
    let o = run_cli(
        &["rings.geo", "-2", "-clscale", "0.3", "-o", "rings.msh"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("rings.msh")).unwrap();
    let blocks = msh41_blocks(&text);
    let tri_nodes: std::collections::HashSet<u64> = blocks
        .iter()
        .filter(|b| b.2 == 2)
        .flat_map(|b| b.3.iter().flatten().copied())
        .collect();
    let line = |tag: i32| {
        blocks
            .iter()
            .find(|b| b.0 == 1 && b.1 == tag)
            .unwrap_or_else(|| panic!("no curve {tag}"))
            .3
            .clone()
    };
    // the tube: radius 1, length 4, δ = 0.3 × the default 0.1 × diagonal (≈ 4.9)
    let delta = 0.3 * 0.1 * (2.0f64 * 2.0 + 2.0 * 2.0 + 4.0 * 4.0).sqrt();
    for tag in [1, 2] {
        let elements = line(tag);
        let expected = 2.0 * std::f64::consts::PI / delta;
        assert!(
            (elements.len() as f64 - expected).abs() <= 0.25 * expected,
            "curve {tag}: {} elements, about {expected:.1} expected",
            elements.len()
        );
        let mut uses: std::collections::HashMap<u64, usize> = Default::default();
        for e in &elements {
            for v in e {
                assert!(
                    tri_nodes.contains(v),
                    "curve {tag}: node {v} is not a triangle's"
                );
                *uses.entry(*v).or_default() += 1;
            }
        }
        assert!(
            uses.values().all(|&n| n == 2),
            "curve {tag} is not one closed chain"
        );
        // oriented and in order: each element starts where the one before ended
        for w in elements.windows(2) {
            assert_eq!(w[0][1], w[1][0], "curve {tag}: {elements:?}");
        }
    }
    assert_eq!(line(11), line(1));
}

/// `Merge` of an ASCII MSH surface mesh (here harmesh's own output of the
/// two-region example): one surface per entity with the file's tags and
/// its shared nodes, so it can be remeshed surface by surface and filled
/// again; tetrahedra in it are left out with a warning. A bare `.msh`
/// argument with -0 is converted as it is. No output may
/// replace a merged input, by `-o` or by `Save`; a file without triangles
/// is refused.
#[test]
fn msh_files_merge_as_surfaces_and_are_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let two = dir.path().join("two.msh");
    let o = mesh_two_regions("0.3", &two);
    assert!(o.status.success(), "{}", stderr(&o));
    let stats = |file: &str| {
        let o = run_cli(&["stats", file, "--json"], dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str::<serde_json::Value>(&stdout(&o)).unwrap()
    };
    let triangles = stats("two.msh")["triangles"].clone();
    // a bare .msh with -0: written as it is (a conversion; an STL holds
    // its triangles)
    let o = run_cli(&["two.msh", "-0", "-o", "two.stl"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("converted as they are"),
        "{}",
        stderr(&o)
    );
    assert_eq!(stats("two.stl")["triangles"], triangles);
    // remeshed coarser, surface by surface, and filled again
    std::fs::write(
        dir.path().join("again.geo"),
        "Merge \"two.msh\";\nCompound Surface{1};\nCompound Surface{2};\nCompound Surface{3};\n\
         Surface Loop(1) = {1, 2};\nSurface Loop(2) = {-2, 3};\nVolume(1) = {1};\nVolume(2) = {2};\n",
    )
    .unwrap();
    let o = run_cli(
        &["again.geo", "-3", "-clscale", "0.6", "-o", "again.msh"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o).matches("tetrahedra, gamma").count(),
        2,
        "{}",
        stderr(&o)
    );
    let v = stats("again.msh");
    assert!(
        v["triangles"].as_u64().unwrap() < triangles.as_u64().unwrap() / 2,
        "{v}"
    );
    assert_eq!(
        (&v["components"], &v["boundary_loops"]),
        (&1.into(), &0.into()),
        "{v}"
    );
    // never over an input
    let before = std::fs::read(&two).unwrap();
    let o = run_cli(&["again.geo", "-2", "-o", "two.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("which this run reads"),
        "{}",
        stderr(&o)
    );
    std::fs::write(
        dir.path().join("save.geo"),
        "Merge \"two.msh\";\nSave \"two.msh\";\n",
    )
    .unwrap();
    let o = run_cli(&["save.geo", "-2", "-o", "other.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("which this run reads"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(&two).unwrap(), before);
    // a mesh without triangles
    std::fs::write(
        dir.path().join("empty.msh"),
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n0 0 0 0\n$EndNodes\n$Elements\n0 0 0 0\n$EndElements\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("empty.geo"), "Merge \"empty.msh\";\n").unwrap();
    let o = run_cli(&["empty.geo", "-2", "-o", "e.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no triangles"), "{}", stderr(&o));
}

#[test]
fn plane_surfaces_over_the_boundary_curves_cap_an_open_tube_into_a_volume() {
    let dir = fixture_dir();
    std::fs::write(
        dir.path().join("cap.geo"),
        "Merge \"tube.stl\";\nCreateTopology;\nCompound Surface{1};\n\
         Curve Loop(10) = {1};\nPlane Surface(20) = {10};\n\
         Curve Loop(11) = {2};\nPlane Surface(21) = {11};\n\
         Surface Loop(1) = {1, 20, 21};\nVolume(1) = {1};\n\
         Physical Surface(\"ends\") = {20, 21};\nPhysical Surface(\"wall\") = {1};\nPhysical Volume(\"inside\") = {1};\n",
    )
    .unwrap();
    let o = run_cli(
        &["cap.geo", "-3", "-o", "cap.msh", "-clmax", "0.5"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let m = parse_msh(&std::fs::read_to_string(dir.path().join("cap.msh")).unwrap()).unwrap();
    let topo = harmesh::mesh::topology::EdgeTopology::build(&m.triangles);
    assert_eq!(
        topo.boundary_edges().count(),
        0,
        "wall and caps close the tube"
    );
    assert!(!m.tetrahedra.is_empty());
    // the caps are flat: the tube's ends lie in z = 0 and z = 4
    for (t, &e) in m.triangles.iter().zip(&m.triangle_entity) {
        if e == 20 || e == 21 {
            let z: Vec<f64> = t.iter().map(|&v| m.nodes[v as usize][2]).collect();
            assert!(z.iter().all(|&w| (w - z[0]).abs() < 1e-9), "{z:?}");
        }
    }
    let ks = harmesh::mesh::quality::triangle_kappas(&m.nodes, &m.triangles);
    assert!(ks.iter().cloned().fold(1.0, f64::min) >= 0.65);
}

#[test]
fn create_topology_and_stats_name_each_opening_by_place_and_size() {
    let dir = tempfile::tempdir().unwrap();
    // a tube of radius 1 along z, and a narrower one beside it (radius 0.5)
    let mut s = harmesh::mesh::shapes::open_cylinder(1.0, 6.0, 48, 12);
    let thin = harmesh::mesh::shapes::open_cylinder(0.5, 4.0, 48, 12);
    let base = s.nodes.len() as u32;
    s.nodes
        .extend(thin.nodes.iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    s.triangles
        .extend(thin.triangles.iter().map(|t| t.map(|v| v + base)));
    write_shape(&dir.path().join("tubes.stl"), &s);
    std::fs::write(
        dir.path().join("t.geo"),
        "Merge \"tubes.stl\";\nCreateTopology;\n",
    )
    .unwrap();
    let out = run_cli(&["t.geo", "-0", "-o", "t.msh"], dir.path());
    let log = stderr(&out);
    assert!(out.status.success(), "{log}");
    let lines: Vec<&str> = log.lines().filter(|l| l.contains(": centre (")).collect();
    assert_eq!(lines.len(), 4, "{log}");
    // the wide tube's ends: the largest openings, normals along -z and +z
    assert!(
        log.contains(
            "centre (0, 0, 0), opening area 3.133 (radius 0.9986), normal (0.000, 0.000, -1.000)"
        ),
        "{log}"
    );
    assert!(log.contains("centre (0, 0, 6.000), opening area 3.133 (radius 0.9986), normal (0.000, 0.000, 1.000)"), "{log}");
    assert!(
        log.contains("centre (5.000, 0, 4.000), opening area 0.7832 (radius 0.4993)"),
        "{log}"
    );
    assert_eq!(log.matches("the largest opening").count(), 1);
    let out = run_cli(&["stats", "tubes.stl", "--json"], dir.path());
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let openings = json["openings"].as_array().expect("openings listed");
    assert_eq!(openings.len(), 4);
    let radii: Vec<f64> = openings
        .iter()
        .map(|o| o["radius"].as_f64().unwrap())
        .collect();
    assert_eq!(
        radii.iter().filter(|r| (**r - 0.9986).abs() < 1e-3).count(),
        2
    );
    assert!(stdout(&run_cli(&["stats", "tubes.stl"], dir.path()))
        .contains("opening 1         centre (0, 0"));
}

#[test]
fn conversions_keep_tetrahedra_entities_and_physical_names() {
    let dir = fixture_dir();
    std::fs::write(
        dir.path().join("v.geo"),
        "Merge \"sphere.stl\";\nCompound Surface(100) = {1};\nSurface Loop(2) = {100};\nVolume(3) = {2};\nPhysical Surface(\"outer wall\") = {100};\nPhysical Volume(\"core\", 7) = {3};\n",
    )
    .unwrap();
    let out = run_cli(&["v.geo", "-3", "-o", "v.msh"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let read = |name: &str| harmesh::io::read_mesh(&dir.path().join(name)).unwrap();
    let original = read("v.msh");
    assert!(original.tetrahedra.len() > 100);
    // MSH 4.1 -> VTK -> MSH 2.2, each converted as it is
    for (from, to, format) in [("v.msh", "v.vtk", "vtk"), ("v.vtk", "v22.msh", "msh22")] {
        let out = run_cli(&[from, "-0", "-o", to, "-format", format], dir.path());
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(stderr(&out).contains("2 physical group(s), converted as they are"));
    }
    for name in ["v.vtk", "v22.msh"] {
        let m = read(name);
        assert_eq!(m.tetrahedra.len(), original.tetrahedra.len(), "{name}");
        assert_eq!(m.triangles.len(), original.triangles.len(), "{name}");
        let mut groups: Vec<(u8, i32, Option<String>, Vec<i32>)> = m
            .physicals
            .iter()
            .map(|g| (g.dim, g.tag, g.name.clone(), g.entities.clone()))
            .collect();
        groups.sort();
        assert_eq!(
            groups,
            vec![
                (2, 1, Some("outer wall".to_string()), vec![100]),
                (3, 7, Some("core".to_string()), vec![3])
            ],
            "{name}"
        );
        assert!(m.other_entity.tetrahedra.iter().all(|&e| e == 3));
    }
    let stats = stdout(&run_cli(&["stats", "v.vtk", "--json"], dir.path()));
    let json: serde_json::Value = serde_json::from_str(&stats).unwrap();
    assert_eq!(
        json["tetrahedra"].as_u64().unwrap() as usize,
        original.tetrahedra.len()
    );
}

#[test]
fn view_cut_draws_the_tetrahedra_on_one_side_of_a_plane() {
    let dir = fixture_dir();
    std::fs::write(
        dir.path().join("v.geo"),
        "Merge \"sphere.stl\";\nCompound Surface(100) = {1};\nSurface Loop(2) = {100};\nVolume(3) = {2};\n",
    )
    .unwrap();
    assert!(run_cli(&["v.geo", "-3", "-o", "v.msh"], dir.path())
        .status
        .success());
    for plane in ["z", "x=0.2", "1,1,0", "0,0,1,-0.3"] {
        let out = run_cli(
            &["view", "v.msh", "--cut", plane, "-o", "cut.png"],
            dir.path(),
        );
        assert!(out.status.success(), "{plane}: {}", stderr(&out));
        let png = std::fs::read(dir.path().join("cut.png")).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{plane}");
    }
    for (plane, why) in [
        ("w", "expected x, y, z"),
        ("0,0,0", "expected x, y, z"),
        ("z=-5", "no tetrahedron lies on the kept side"),
    ] {
        let out = run_cli(
            &["view", "v.msh", "--cut", plane, "-o", "bad.png"],
            dir.path(),
        );
        assert_eq!(out.status.code(), Some(1), "{plane}");
        assert!(stderr(&out).contains(why), "{plane}: {}", stderr(&out));
    }
    let out = run_cli(
        &["view", "sphere.stl", "--cut", "z", "-o", "bad.png"],
        dir.path(),
    );
    assert!(
        stderr(&out).contains("the file has none"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn view_colours_physical_groups_with_a_legend() {
    let dir = fixture_dir();
    std::fs::write(
        dir.path().join("g.geo"),
        "Merge \"sphere.stl\";\nCompound Surface(100) = {1};\nPhysical Surface(\"skin\") = {100};\n",
    )
    .unwrap();
    assert!(run_cli(&["g.geo", "-2", "-o", "g.msh"], dir.path())
        .status
        .success());
    let out = run_cli(
        &[
            "view", "g.msh", "--color", "group", "-o", "g.png", "--size", "400x300",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let png = std::fs::read(dir.path().join("g.png")).unwrap();
    let decoder = png::Decoder::new(std::io::Cursor::new(png));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    reader.next_frame(&mut pixels).unwrap();
    // the legend's swatch, in the first group's colour, at the bottom left
    let blue = harmesh::render::canvas::palette(0);
    let at = |x: usize, y: usize| {
        let i = 3 * (y * 400 + x);
        [pixels[i], pixels[i + 1], pixels[i + 2]]
    };
    assert_eq!(at(18, 300 - 20), blue);
    let out = run_cli(
        &["view", "sphere.stl", "--color", "group", "-o", "n.png"],
        dir.path(),
    );
    assert!(
        stderr(&out).contains("no physical surface groups"),
        "{}",
        stderr(&out)
    );
}

/// The README's first command, as written there, and what the README says
/// it makes: about 19,900 triangles, κ min 0.82 / mean 0.98, genus 2.
#[test]
fn the_readme_first_command_makes_what_the_readme_says() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let line = readme
        .lines()
        .find(|l| l.contains("cargo run --release -- "))
        .expect("a `cargo run --release --` line in the README");
    let args: Vec<&str> = line
        .split("cargo run --release -- ")
        .nth(1)
        .unwrap()
        .split('#')
        .next()
        .unwrap()
        .split_whitespace()
        .collect();
    assert_eq!(args.first(), Some(&"examples/phantom/remesh.geo"), "{line}");
    let out = tempfile::tempdir().unwrap();
    let o_at = args
        .iter()
        .position(|&a| a == "-o")
        .expect("-o in the line");
    let named = std::path::Path::new(args[o_at + 1]);
    let target = out.path().join(named.file_name().unwrap());
    let mut args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    args[o_at + 1] = target.display().to_string();
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run_cli(&refs, root);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(named.file_name().unwrap(), "phantom.msh");
    let m = parse_msh(&std::fs::read_to_string(&target).unwrap()).unwrap();
    assert!(
        (18_900..20_900).contains(&m.triangles.len()),
        "{} triangles",
        m.triangles.len()
    );
    let s = harmesh::mesh::stats::MeshStats::compute(&m.nodes, &m.triangles, &[]);
    let k = s.kappa.as_ref().expect("kappa");
    assert!(k.min >= 0.80 && k.mean >= 0.975, "kappa {k:?}");
    assert_eq!(s.genus(), 2.0);
    for said in ["19,900 triangles", "κ min 0.82", "mean 0.98", "genus 2"] {
        assert!(
            readme.replace('\n', " ").contains(said),
            "the README no longer says {said}"
        );
    }
}

/// Boundary loops and genus of a mesh read back.
fn loops_and_genus(m: &harmesh::io::msh_read::ReadMesh) -> (usize, f64) {
    let s = harmesh::mesh::stats::MeshStats::compute(&m.nodes, &m.triangles, &[]);
    (s.boundary_loops, s.genus())
}

/// A closed sphere with one-triangle holes (a segmentation export's
/// defect) is closed again by default, said in one warning; with
/// `Mesh.RemeshFillHoles = 0` the holes stay. A tube's ends are openings,
/// so by default its small hole stays too; `= 1` fills it, not the ends.
#[test]
fn small_holes_are_filled_by_default_on_a_closed_surface_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    // edges about 0.04: a one-triangle hole's cap lies within 0.012 of its
    // loop, under the Hausdorff target (0.5 % of the diagonal, 0.017)
    let mut sphere = harmesh::mesh::shapes::icosphere(1.0, 5);
    let n = sphere.triangles.len();
    let mut k = 0;
    sphere.triangles.retain(|_| {
        k += 1;
        (k - 1) % (n / 6) != 0 || (k - 1) / (n / 6) >= 6
    });
    write_shape(&dir.path().join("holey.stl"), &sphere);
    let script = |fill: &str| {
        format!("{fill}Merge \"holey.stl\";\nMesh.MeshSizeMax = 0.25;\nCompound Surface{{1}};\n")
    };
    std::fs::write(dir.path().join("a.geo"), script("")).unwrap();
    let o = run_cli(&["a.geo", "-2", "-o", "a.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("6 small hole(s) of the input filled"),
        "{}",
        stderr(&o)
    );
    let m = parse_msh(&std::fs::read_to_string(dir.path().join("a.msh")).unwrap()).unwrap();
    assert_eq!(loops_and_genus(&m), (0, 0.0));
    let kmin = harmesh::mesh::quality::triangle_kappas(&m.nodes, &m.triangles)
        .into_iter()
        .fold(1.0, f64::min);
    assert!(kmin >= 0.7, "kappa min {kmin}");

    std::fs::write(
        dir.path().join("b.geo"),
        script("Mesh.RemeshFillHoles = 0;\n"),
    )
    .unwrap();
    let o = run_cli(&["b.geo", "-2", "-o", "b.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("hole(s) of the input filled"));
    let m = parse_msh(&std::fs::read_to_string(dir.path().join("b.msh")).unwrap()).unwrap();
    assert_eq!(loops_and_genus(&m).0, 6);

    let mut tube = harmesh::mesh::shapes::open_cylinder(1.0, 4.0, 128, 64);
    let half = tube.triangles.len() / 2;
    tube.triangles.remove(half);
    write_shape(&dir.path().join("tube.stl"), &tube);
    for (fill, loops) in [("", 3), ("Mesh.RemeshFillHoles = 1;\n", 2)] {
        let text =
            format!("{fill}Merge \"tube.stl\";\nMesh.MeshSizeMax = 0.5;\nCompound Surface{{1}};\n");
        std::fs::write(dir.path().join("t.geo"), text).unwrap();
        let o = run_cli(&["t.geo", "-2", "-o", "t.msh"], dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        let m = parse_msh(&std::fs::read_to_string(dir.path().join("t.msh")).unwrap()).unwrap();
        assert_eq!(loops_and_genus(&m).0, loops, "{fill}");
    }
}

/// Two spheres that overlap, as one STL: the input crosses itself along
/// the circle where they meet, the remeshed surface follows it, and the
/// warning says that the input is the cause and where, instead of asking
/// for a smaller size.
#[test]
fn a_mesh_that_crosses_where_its_input_does_says_so() {
    let dir = tempfile::tempdir().unwrap();
    // two tessellations, so that no edge of one runs exactly through an
    // edge of the other
    let shifted = |mut s: harmesh::mesh::shapes::Shape, x: f64| {
        for p in &mut s.nodes {
            p[0] += x;
        }
        s
    };
    let a = shifted(harmesh::mesh::shapes::icosphere(1.0, 4), 0.9);
    let b = shifted(harmesh::mesh::shapes::uv_sphere(1.0, 40, 80), -0.85);
    write_shape(
        &dir.path().join("overlap.stl"),
        &harmesh::mesh::shapes::union(&a, &b),
    );
    let o = run_cli(
        &["overlap.stl", "-2", "-o", "out.stl", "--clmax", "0.1"],
        dir.path(),
    );
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("the remeshed surface crosses itself"), "{err}");
    assert!(err.contains("the input itself crosses there"), "{err}");
    assert!(!err.contains("thinner than the mesh size"), "{err}");
}
