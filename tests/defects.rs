//! Defects injected into clean generated surfaces (`common::defects`),
//! alone and together, at random places and sizes, and inputs that are
//! defects by their arrangement (touching components, a thin wall): every
//! output must be closed, manifold, outward, of the input's genus, with κ min ≥ 0.65, no
//! face crossing another and every node within the Hausdorff target of
//! the clean surface. The quick property test draws kinds, places and
//! sizes at random on a sphere; the sweep (`scripts/sweep-defects`,
//! ignored here) runs every kind and pair on a sphere and a torus, and
//! every arrangement at three sizes, and prints a table.

mod common;

use common::defects::{
    box_distance, inject, judge, judge_faces, thin_plate, touching_spheres, write_stl, Defect,
    Distance, Expected, KINDS,
};
use common::run_in;
use harmesh::geo::EvalSettings;
use harmesh::mesh::shapes::{self, Shape};
use harmesh::model::Point;
use proptest::prelude::*;

/// The Hausdorff target at size δ for a surface of bounding-box diagonal
/// `diagonal`: min(δ/2, 0.5 % of the diagonal), not below δ/5.
fn target(delta: f64, diagonal: f64) -> f64 {
    (0.5 * delta).min(0.005 * diagonal).max(0.2 * delta)
}

/// Remesh `defects` injected into `clean` at size `delta`; the misses of
/// the output, or the error.
fn remesh_judged(clean: &Shape, defects: &[Defect], delta: f64, want: &Expected) -> Vec<String> {
    remesh_judged_by(clean, defects, delta, &|nodes, tris| {
        judge(nodes, tris, want)
    })
}

/// A judge of an output (nodes, triangles): the targets it misses, in words.
type Judge<'a> = dyn Fn(&[Point], &[[u32; 3]]) -> Vec<String> + 'a;

/// [`remesh_judged`] with the judge given: the misses it finds in the
/// output (nodes, triangles), or the error.
fn remesh_judged_by(clean: &Shape, defects: &[Defect], delta: f64, judge: &Judge) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    write_stl(&dir.path().join("in.stl"), &inject(clean, defects));
    let script = format!(
        "Merge \"in.stl\"; Mesh.MeshSizeMax = {delta}; Compound Surface(100) = {{1}}; Mesh 2;"
    );
    match run_in(dir.path(), &script, &EvalSettings::default()) {
        Err(e) => vec![format!("error: {e}")],
        Ok(ev) => {
            let (_, fe) = ev.mesh.as_ref().expect("Mesh 2 made a mesh");
            let tris: Vec<[u32; 3]> = fe.triangles().collect();
            judge(&fe.nodes, &tris)
        }
    }
}

/// The misses of an arrangement (`arrangements`) remeshed at `delta`.
fn arrangement_misses(
    shape: &Shape,
    distance: &Distance,
    components: usize,
    delta: f64,
) -> Vec<String> {
    let want = Expected {
        components,
        genus: 0.0,
        target: target(delta, diagonal_of(shape)),
        distance,
    };
    remesh_judged(shape, &[], delta, &want)
}

fn sphere_distance(p: Point) -> f64 {
    ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// One to three kinds at once, far apart, on a sphere of
    /// 20,480 triangles (a missing one is a hole whose cap lies within the
    /// Hausdorff target of its rim, `mesh::holes`), at three sizes.
    #[test]
    fn defects_alone_and_together_give_a_valid_surface(
        kinds in prop::collection::vec(0usize..KINDS, 1..=3),
        at in 0usize..20480,
        size in 0usize..3,
    ) {
        let clean = shapes::icosphere(1.0, 5);
        let defects: Vec<Defect> = kinds
            .iter()
            .enumerate()
            .map(|(i, &k)| Defect::all(at + 1709 * i)[k])
            .collect();
        let delta = [0.1, 0.15, 0.2][size];
        let want = Expected {
            components: 1,
            genus: 0.0,
            target: target(delta, 2.0 * 3f64.sqrt()),
            distance: &sphere_distance,
        };
        let misses = remesh_judged(&clean, &defects, delta, &want);
        prop_assert!(misses.is_empty(), "{defects:?} at δ {delta}: {misses:?}");
    }
}

/// Inputs that are defects by their arrangement (name, the input with
/// the distance to it, its closed components): two spheres touching at a
/// point, two a gap of 0.04 apart (below every size tried), a plate 0.06
/// thick.
fn arrangements() -> Vec<(&'static str, (Shape, Distance), usize)> {
    vec![
        ("spheres touching", touching_spheres(0.0), 2),
        ("spheres 0.04 apart", touching_spheres(0.04), 2),
        ("plate 0.06 thick", thin_plate(0.03), 1),
    ]
}

/// The diagonal of a shape's bounding box.
fn diagonal_of(s: &Shape) -> f64 {
    let (lo, hi) = harmesh::mesh::vec3::bounds(s.nodes.iter().copied());
    harmesh::mesh::vec3::dist(lo, hi)
}

/// Two components touching or closer than the mesh size, and a wall
/// thinner than it, at the smallest and largest size the sweep tries.
#[test]
fn touching_components_and_a_thin_wall_give_valid_surfaces() {
    for (name, (shape, distance), components) in arrangements() {
        for delta in [0.1, 0.2] {
            let misses = arrangement_misses(&shape, &distance, components, delta);
            assert!(misses.is_empty(), "{name} at δ {delta}: {misses:?}");
        }
    }
}

/// Two boxes as one STL with the face between them given once, as a
/// segmentation of two touching organs exports them: side by side (the
/// wall a whole face) and a small box on a face of a large one (a valve on
/// a wall). Each solid stays closed: the output is three oriented sheets
/// (the two outer ones and the wall) meeting node to node at the wall's
/// rim, and the wall with either outer sheet is a closed surface; κ min ≥ 0.65, no
/// face crossing another and every node within the Hausdorff target.
#[test]
fn two_solids_sharing_a_wall_stay_closed_and_meet_at_its_rim() {
    let side_by_side = [
        ([0.0; 3], [1.0; 3], 8),
        ([1.0, 0.0, 0.0], [2.0, 1.0, 1.0], 8),
    ];
    let valve = [
        ([0.0; 3], [1.0; 3], 8),
        ([1.0, 0.25, 0.25], [1.5, 0.75, 0.75], 4),
    ];
    for boxes in [side_by_side, valve] {
        let shape = boxes
            .iter()
            .map(|&(lo, hi, n)| shapes::box_surface(lo, hi, n).0)
            .reduce(|a, b| shapes::union(&a, &b))
            .expect("two boxes");
        let distance = |p: Point| {
            boxes
                .iter()
                .map(|&(lo, hi, _)| box_distance(lo, hi, p))
                .fold(f64::INFINITY, f64::min)
        };
        for delta in [0.1, 0.2] {
            let target = target(delta, diagonal_of(&shape));
            let misses = remesh_judged_by(&shape, &[], delta, &|nodes, tris| {
                judge_walled(nodes, tris, target, &distance)
            });
            assert!(misses.is_empty(), "{boxes:?} at δ {delta}: {misses:?}");
        }
    }
}

/// What [`two_solids_sharing_a_wall_stay_closed_and_meet_at_its_rim`] asks
/// of an output, the misses in words.
fn judge_walled(
    nodes: &[Point],
    tris: &[[u32; 3]],
    target: f64,
    distance: &dyn Fn(Point) -> f64,
) -> Vec<String> {
    use harmesh::mesh::topology::{inconsistent_edges, sheets, EdgeTopology};
    let mut misses = Vec::new();
    let topo = EdgeTopology::build(tris);
    let (sheet, count) = sheets(tris.len(), &topo);
    if count != 3 {
        misses.push(format!("{count} sheets, not 3"));
        return misses;
    }
    if (0..topo.edges.len()).any(|e| !(2..=3).contains(&topo.valence(e))) {
        misses.push("an edge of one or of four or more triangles".into());
    }
    // each sheet is oriented, and any two of them close (every edge of
    // their triangles has two): the two solids, each the wall with its
    // outer sheet, and the union's outside
    let of = |keep: &dyn Fn(u32) -> bool| -> Vec<[u32; 3]> {
        tris.iter()
            .zip(&sheet)
            .filter(|&(_, &s)| keep(s))
            .map(|(t, _)| *t)
            .collect()
    };
    for s in 0..3 {
        let one = of(&|k| k == s);
        if inconsistent_edges(&one, &EdgeTopology::build(&one)) > 0 {
            misses.push(format!("sheet {s} is not oriented"));
        }
    }
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let pair = of(&|k| k == a || k == b);
        let t = EdgeTopology::build(&pair);
        if (0..t.edges.len()).any(|e| t.valence(e) != 2) {
            misses.push(format!("sheets {a} and {b} do not close"));
        }
    }
    misses.extend(judge_faces(nodes, tris, target, distance));
    misses
}

/// The judge is not blind: the clean sphere passes, the same sphere with a
/// missing triangle and a fin, left as they are, fails on the boundary, the
/// fin and the node standing off, and with a folded flap on its crossing.
#[test]
fn the_judge_passes_the_clean_sphere_and_fails_the_defects_themselves() {
    let clean = shapes::icosphere(1.0, 3);
    let want = Expected {
        components: 1,
        genus: 0.0,
        target: 0.02,
        distance: &sphere_distance,
    };
    assert!(judge(&clean.nodes, &clean.triangles, &want).is_empty());
    let mut tris = clean.triangles.clone();
    tris.remove(7);
    let mut nodes = clean.nodes.clone();
    let [a, b, _] = tris[100];
    nodes.push([0, 1, 2].map(|k| 0.7 * (nodes[a as usize][k] + nodes[b as usize][k])));
    tris.push([a, b, (nodes.len() - 1) as u32]);
    let misses = judge(&nodes, &tris, &want).join("; ");
    assert!(
        misses.contains("boundary")
            && misses.contains("non-manifold")
            && misses.contains("off the surface"),
        "{misses}"
    );
    // the folded flap crosses its neighbours in the input itself, at each
    // place the sweep puts it
    for i in 0..6 {
        let inj = inject(&clean, &[Defect::Fold(131 + 853 * i)]);
        let (nodes, tris) = indexed(&inj.corners);
        let misses = judge(&nodes, &tris, &want).join("; ");
        assert!(misses.contains("crossing"), "{misses}");
    }
}

/// Corners to an indexed mesh, equal coordinates made one node.
fn indexed(corners: &[[Point; 3]]) -> (Vec<Point>, Vec<[u32; 3]>) {
    let mut index = std::collections::HashMap::new();
    let mut nodes = Vec::new();
    let tris = corners
        .iter()
        .map(|t| {
            t.map(|p| {
                *index.entry(p.map(f64::to_bits)).or_insert_with(|| {
                    nodes.push(p);
                    (nodes.len() - 1) as u32
                })
            })
        })
        .collect();
    (nodes, tris)
}

/// Every kind alone at 6 places and 3 sizes, on a sphere and a torus, and
/// every pair on the sphere: a table of how many pass, with the first
/// miss of each kind (`scripts/sweep-defects`).
#[test]
#[ignore]
fn sweep_every_kind_of_defect() {
    let sphere = shapes::icosphere(1.0, 5);
    let torus = shapes::torus(1.0, 0.4, 96, 40);
    let torus_distance = |p: Point| shapes::torus_fn(p, [0.0; 3], 1.0, 0.4).abs();
    // (name, surface, genus, distance to it, bounding-box diagonal)
    type Case<'a> = (&'a str, &'a Shape, f64, &'a dyn Fn(Point) -> f64, f64);
    let cases: [Case; 2] = [
        ("sphere", &sphere, 0.0, &sphere_distance, 2.0 * 3f64.sqrt()),
        (
            "torus",
            &torus,
            1.0,
            &torus_distance,
            (2.8f64 * 2.8 * 2.0 + 0.8 * 0.8).sqrt(),
        ),
    ];
    println!("| surface | defect | δ | passed | first miss |");
    println!("|---|---|---|---|---|");
    let mut failed = 0;
    for (name, clean, genus, distance, diagonal) in cases {
        for kind in 0..KINDS {
            for delta in [0.1, 0.15, 0.2] {
                let want = Expected {
                    components: 1,
                    genus,
                    target: target(delta, diagonal),
                    distance,
                };
                let mut passed = 0;
                let mut first = String::new();
                let places = 6;
                for i in 0..places {
                    let at = 131 + 853 * i;
                    let d = Defect::all(at)[kind];
                    let misses = remesh_judged(clean, &[d], delta, &want);
                    if misses.is_empty() {
                        passed += 1;
                    } else if first.is_empty() {
                        first = misses.join("; ");
                    }
                }
                failed += places - passed;
                println!(
                    "| {name} | {} | {delta} | {passed}/{places} | {first} |",
                    Defect::all(0)[kind].name()
                );
            }
        }
    }
    for (i, j) in (0..KINDS).flat_map(|i| (i + 1..KINDS).map(move |j| (i, j))) {
        let want = Expected {
            components: 1,
            genus: 0.0,
            target: target(0.15, 2.0 * 3f64.sqrt()),
            distance: &sphere_distance,
        };
        let pair = [Defect::all(400)[i], Defect::all(2900)[j]];
        let misses = remesh_judged(&sphere, &pair, 0.15, &want);
        failed += usize::from(!misses.is_empty());
        println!(
            "| sphere | {} + {} | 0.15 | {}/1 | {} |",
            pair[0].name(),
            pair[1].name(),
            usize::from(misses.is_empty()),
            misses.join("; ")
        );
    }
    for (name, (shape, distance), components) in arrangements() {
        for delta in [0.1, 0.15, 0.2] {
            let misses = arrangement_misses(&shape, &distance, components, delta);
            failed += usize::from(!misses.is_empty());
            println!(
                "| {name} | (the arrangement) | {delta} | {}/1 | {} |",
                usize::from(misses.is_empty()),
                misses.join("; ")
            );
        }
    }
    println!("\n{failed} case(s) missed a target");
    assert_eq!(failed, 0, "{failed} case(s) missed a target");
}
