//! Size fields against Gmsh 4.15: every field of each script in
//! tests/data/fields/ evaluated at the sample points of <case>.json, whose
//! values Gmsh computed for the same script (`scripts/check-fields`).
//! Then what Gmsh's probe cannot show: Restrict per entity, cycles, errors.

mod common;

use std::path::Path;

use common::*;
use harmesh::fields::{self, Context};
use harmesh::geo::EvalSettings;
use harmesh::mesh::shapes;
use harmesh::model::Model;

fn data() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fields"))
}

/// The model of a case script, run beside the tube it merges.
fn case_model(case: &str) -> Model {
    let dir = tempfile::tempdir().unwrap();
    // the tube scripts/check-fields writes (write_shape cylinder, level 4)
    write_shape(
        &dir.path().join("tube.stl"),
        &shapes::open_cylinder(1.0, 40.0, 32, 128),
    );
    let source = std::fs::read_to_string(data().join(format!("{case}.geo"))).unwrap();
    run_in(dir.path(), &source, &EvalSettings::default())
        .unwrap_or_else(|e| panic!("{case}: {e}"))
        .model
}

/// Compare every field of `case` with Gmsh's values; `tolerance(field,
/// gmsh value)` is the difference allowed. Returns the largest difference.
fn compare(case: &str, tolerance: &dyn Fn(&str, f64) -> f64) -> f64 {
    let model = case_model(case);
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(data().join(format!("{case}.json"))).unwrap(),
    )
    .unwrap();
    let points: Vec<[f64; 3]> = reference["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| [0, 1, 2].map(|k| p[k].as_f64().unwrap()))
        .collect();
    let values = reference["values"].as_object().unwrap();
    assert_eq!(
        values.len(),
        model.fields.len(),
        "{case}: every field probed"
    );
    let mut worst: f64 = 0.0;
    for (tag, expected) in values {
        let mut field_worst: f64 = 0.0;
        let field = fields::build(&model, tag.parse().unwrap(), &Context::Anywhere)
            .unwrap_or_else(|e| panic!("{case}: Field[{tag}]: {e}"));
        for (p, g) in points.iter().zip(expected.as_array().unwrap()) {
            let g = g.as_f64().unwrap();
            let h = field.value(*p);
            let d = (h - g).abs();
            assert!(
                d <= tolerance(tag, g),
                "{case}: Field[{tag}] at {p:?}: harmesh {h}, Gmsh {g}"
            );
            worst = worst.max(d / g.abs().max(1e-300));
            field_worst = field_worst.max(d);
        }
        eprintln!("{case}: Field[{tag}]: largest difference {field_worst:.3e}");
    }
    worst
}

#[test]
fn box_ball_cylinder_min_and_max_are_gmsh_s() {
    compare("regions", &|_, g| 1e-12 * g.abs().max(1.0));
}

#[test]
fn distance_threshold_and_math_eval_over_fields_are_gmsh_s() {
    compare("threshold", &|_, g| 1e-12 * g.abs().max(1.0));
}

/// The distance from `p` to the round tube of radius 1 along z from 0 to 40
/// (`wall`), or to its two rim circles.
fn round_tube_distance(p: [f64; 3], wall: bool) -> f64 {
    let rho = p[0].hypot(p[1]);
    let to_rim = |z0: f64| (rho - 1.0).hypot(p[2] - z0);
    let rims = to_rim(0.0).min(to_rim(40.0));
    if wall && (0.0..=40.0).contains(&p[2]) {
        (rho - 1.0).abs()
    } else {
        rims
    }
}

#[test]
fn distance_to_discrete_curves_and_surfaces_is_exact_and_below_gmsh_s_samples() {
    // Gmsh measures to sample points on the entities, so its distance is
    // never below the exact one and above it by at most the samples'
    // spacing (here the tube's edges, 2 pi / 32 around and 40 / 128 along)
    let spacing = (2.0 * std::f64::consts::PI / 32.0).hypot(40.0 / 128.0);
    compare("tube", &|_, g| 1e-12 * g.abs().max(1.0) + spacing);
    let model = case_model("tube");
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data().join("tube.json")).unwrap()).unwrap();
    // the 32-gon tube is within its sagitta of the round one
    let sagitta = 1.0 - (std::f64::consts::PI / 32.0).cos();
    for (tag, wall) in [(1, false), (2, true)] {
        let field = fields::build(&model, tag, &Context::Anywhere).unwrap();
        let gmsh = reference["values"][tag.to_string()].as_array().unwrap();
        for (p, g) in reference["points"].as_array().unwrap().iter().zip(gmsh) {
            let p = [0, 1, 2].map(|k| p[k].as_f64().unwrap());
            let (h, g) = (field.value(p), g.as_f64().unwrap());
            // Gmsh 4.15 samples a discrete curve through a parametrization
            // it does not have, which puts samples at the origin: its
            // distance there is to (0, 0, 0)
            let to_origin = p.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!(
                h <= g + 1e-9 || (!wall && (g - to_origin).abs() < 1e-9),
                "Field[{tag}] at {p:?}: {h} above Gmsh's {g}"
            );
            let exact = round_tube_distance(p, wall);
            assert!(
                (h - exact).abs() <= sagitta + 1e-9,
                "Field[{tag}] at {p:?}: {h}, the round tube {exact}"
            );
        }
    }
}

/// The mean edge length of the triangles of surface `tag` of a mesh.
fn mean_edge(fe: &harmesh::femesh::FeMesh, tag: i32) -> f64 {
    let (mut sum, mut n) = (0.0, 0);
    for b in fe.blocks.iter().filter(|b| b.dim == 2 && b.tag == tag) {
        for t in b.conn.chunks(3) {
            for k in 0..3 {
                let (p, q) = (fe.nodes[t[k] as usize], fe.nodes[t[(k + 1) % 3] as usize]);
                sum += (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt();
                n += 1;
            }
        }
    }
    assert!(n > 0, "surface {tag} has triangles");
    sum / n as f64
}

/// Two unit spheres, 3 apart, each its own compound (10 and 20).
fn two_spheres(fields: &str) -> (tempfile::TempDir, Model) {
    let dir = tempfile::tempdir().unwrap();
    let sphere = shapes::icosphere(1.0, 4);
    let mut moved = sphere.clone();
    moved.nodes.iter_mut().for_each(|p| p[0] += 3.0);
    write_shape(&dir.path().join("a.stl"), &sphere);
    write_shape(&dir.path().join("b.stl"), &moved);
    let source = format!(
        "Merge \"a.stl\"; Merge \"b.stl\";\nCompound Surface(10) = {{1}}; Compound Surface(20) = {{2}};\n{fields}"
    );
    let model = run_in(dir.path(), &source, &EvalSettings::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .model;
    (dir, model)
}

#[test]
fn restrict_is_its_field_on_the_surfaces_listed_only() {
    let (_dir, model) = two_spheres(
        "Field[1] = MathEval; Field[1].F = \"0.1\";
         Field[2] = Restrict; Field[2].InField = 1; Field[2].SurfacesList = {10};
         Field[3] = Restrict; Field[3].IField = 1; Field[3].FacesList = {1};
         Field[3].IncludeBoundary = 0;
",
    );
    let at = |tag, context: Context| {
        fields::build(&model, tag, &context)
            .unwrap()
            .value([0.0; 3])
    };
    for restrict in [2, 3] {
        // the compound or its member, and no entity at all (Gmsh's probe)
        assert_eq!(at(restrict, Context::Surfaces(vec![10, 1])), 0.1);
        assert_eq!(at(restrict, Context::Anywhere), 0.1);
        assert_eq!(at(restrict, Context::Surfaces(vec![20, 2])), fields::MAX_LC);
    }
    // on a line bounding the surface: IncludeBoundary decides
    assert_eq!(at(2, Context::BoundaryOf(vec![10, 20])), 0.1);
    assert_eq!(at(3, Context::BoundaryOf(vec![10, 1])), fields::MAX_LC);
}

#[test]
fn a_restricted_refinement_refines_its_own_compound_only() {
    let (_dir, model) = two_spheres(
        "Field[1] = MathEval; Field[1].F = \"0.08\";
         Field[2] = Restrict; Field[2].InField = 1; Field[2].SurfacesList = {10};
         Field[3] = MathEval; Field[3].F = \"0.3\";
         Field[4] = Min; Field[4].FieldsList = {2, 3};
         Background Field = 4;",
    );
    let fe = harmesh::pipeline::mesh_model(&model, 2).unwrap();
    let (fine, coarse) = (mean_edge(&fe, 10), mean_edge(&fe, 20));
    assert!(
        (0.06..0.11).contains(&fine),
        "the restricted sphere: mean edge {fine}"
    );
    assert!(
        (0.22..0.4).contains(&coarse),
        "the other: mean edge {coarse}"
    );
}

#[test]
fn a_threshold_on_a_distance_refines_near_the_point_only() {
    let (_dir, model) = two_spheres(
        "Point(1) = {1, 0, 0};
         Field[1] = Distance; Field[1].PointsList = {1};
         Field[2] = Threshold; Field[2].InField = 1;
         Field[2].SizeMin = 0.03; Field[2].SizeMax = 0.3;
         Field[2].DistMin = 0.2; Field[2].DistMax = 1;
         Background Field = 2;",
    );
    let fe = harmesh::pipeline::mesh_model(&model, 2).unwrap();
    // edges near the point against the field there
    let mut near = Vec::new();
    let mut far = Vec::new();
    for b in fe.blocks.iter().filter(|b| b.dim == 2) {
        for t in b.conn.chunks(3) {
            let [p, q] = [t[0], t[1]].map(|v| fe.nodes[v as usize]);
            let mid = [0, 1, 2].map(|k| 0.5 * (p[k] + q[k]));
            let d = ((mid[0] - 1.0).powi(2) + mid[1].powi(2) + mid[2].powi(2)).sqrt();
            let len = (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt();
            if d < 0.15 {
                near.push(len);
            } else if d > 1.5 {
                far.push(len);
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(near.len() > 20 && far.len() > 20);
    assert!(
        (0.02..0.05).contains(&mean(&near)),
        "near the point: {}",
        mean(&near)
    );
    assert!(
        (0.22..0.4).contains(&mean(&far)),
        "far from it: {}",
        mean(&far)
    );
}

#[test]
fn fields_in_a_cycle_or_missing_are_errors() {
    let (_dir, model) = two_spheres(
        "Field[1] = MathEval; Field[1].F = \"F2 + 1\";
         Field[2] = Min; Field[2].FieldsList = {3, 1};
         Field[3] = MathEval; Field[3].F = \"0.1\";
         Field[4] = Max; Field[4].FieldsList = {9};
         Field[5] = Threshold;
         Field[6] = Distance; Field[6].PointsList = {4};",
    );
    let err = |tag| {
        fields::build(&model, tag, &Context::Anywhere)
            .err()
            .unwrap_or_else(|| panic!("Field[{tag}] builds"))
            .to_string()
    };
    assert!(
        err(1).contains("cycle: Field[1] -> Field[2] -> Field[1]"),
        "{}",
        err(1)
    );
    assert!(err(4).contains("Field[4] refers to Field[9], which is not defined"));
    assert!(err(5).contains("has no InField"));
    assert!(err(6).contains("Point 4 does not exist"));
}
