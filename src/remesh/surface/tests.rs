use super::*;
use crate::mesh::shapes::{self, Shape};
use crate::mesh::topology::{boundary_loops, component_topology, inconsistent_edges, EdgeTopology};
use crate::mesh::weld::bbox_diagonal;
use crate::remesh::size::Uniform;

struct Summary {
    genus: f64,
    loops: usize,
    boundary_edges: usize,
    inconsistent: usize,
    kmin: f64,
    kmean: f64,
}

fn summary(points: &[Point], tris: &[[u32; 3]]) -> Summary {
    let topo = EdgeTopology::build(tris);
    let comps = component_topology(tris, &topo);
    let ks = crate::mesh::quality::triangle_kappas(points, tris);
    Summary {
        genus: comps.iter().map(|c| c.genus).sum(),
        loops: boundary_loops(tris, &topo).len(),
        boundary_edges: topo.boundary_edges().count(),
        inconsistent: inconsistent_edges(tris, &topo),
        kmin: ks.iter().copied().fold(1.0, f64::min),
        kmean: ks.iter().sum::<f64>() / ks.len() as f64,
    }
}

/// Largest distance of an output node to the input surface, over the diagonal.
fn off_surface(input: &Shape, points: &[Point]) -> f64 {
    let diag = bbox_diagonal(input.nodes.iter());
    let proj = SurfaceProjector::new(&input.nodes, &input.triangles, diag / 20.0);
    points
        .iter()
        .map(|&p| proj.project(p, None).distance)
        .fold(0.0, f64::max)
        / diag
}

fn expected_nodes(area: f64, delta: f64, genus: f64) -> f64 {
    // closed surface: V = F/2 + 2 - 2G, F = area / (√3/4 δ²)
    area / (3f64.sqrt() / 4.0 * delta * delta) / 2.0 + 2.0 - 2.0 * genus
}

fn remesh(s: &Shape, delta: f64) -> Remeshed {
    remesh_surface(
        &s.nodes,
        &s.triangles,
        &Uniform(delta),
        &RemeshOptions::default(),
        &|_| {},
    )
    .unwrap()
}

/// Remesh a closed shape of known area and genus at δ and check the
/// topology, the node count (±10 %), κ and that nodes are on the input.
fn check_closed(s: &Shape, delta: f64, area: f64, genus: f64) {
    let r = remesh(s, delta);
    let m = summary(&r.points, &r.tris);
    assert_eq!(
        (m.genus, m.loops, m.boundary_edges, m.inconsistent),
        (genus, 0, 0, 0)
    );
    let expected = expected_nodes(area, delta, genus);
    let ratio = r.points.len() as f64 / expected;
    assert!(
        (0.9..=1.1).contains(&ratio),
        "{} nodes, expected {expected:.0}",
        r.points.len()
    );
    assert!(
        m.kmin >= 0.65 && m.kmean >= 0.95,
        "kappa {} / {}",
        m.kmin,
        m.kmean
    );
    assert!(off_surface(s, &r.points) < 1e-9);
}

#[test]
fn sphere_remeshed_to_a_known_size() {
    check_closed(
        &shapes::icosphere(1.0, 5),
        0.1,
        4.0 * std::f64::consts::PI,
        0.0,
    );
}

#[test]
fn torus_remeshed_to_a_known_size() {
    let area = 4.0 * std::f64::consts::PI.powi(2) * 0.35;
    check_closed(&shapes::torus(1.0, 0.35, 120, 48), 0.08, area, 1.0);
}

#[test]
fn open_cylinder_keeps_its_two_loops_and_their_nodes_on_the_rims() {
    let s = shapes::open_cylinder(0.5, 2.0, 64, 64);
    let r = remesh(&s, 0.1);
    let m = summary(&r.points, &r.tris);
    assert_eq!((m.genus, m.loops, m.inconsistent), (0.0, 2, 0));
    let topo = EdgeTopology::build(&r.tris);
    for l in boundary_loops(&r.tris, &topo) {
        let z = r.points[l[0] as usize][2];
        assert!(l
            .iter()
            .all(|&v| (r.points[v as usize][2] - z).abs() < 1e-12));
    }
    assert!(
        m.kmin >= 0.65 && m.kmean >= 0.95,
        "kappa {} / {}",
        m.kmin,
        m.kmean
    );
}

#[test]
fn a_fine_staircase_is_charted_on_a_coarse_copy_and_meshed_on_itself() {
    // as Merge leaves it: marching tetrahedra's zero-area faces removed
    let s = shapes::as_merged(&shapes::double_torus(24));
    assert!(s.triangles.len() > 30_000, "{}", s.triangles.len());
    let r = remesh(&s, 0.15);
    let copy = r.report.coarse_triangles;
    assert!(copy > 0 && copy * 2 < s.triangles.len(), "copy of {copy}");
    let m = summary(&r.points, &r.tris);
    assert_eq!((m.genus, m.loops, m.inconsistent), (2.0, 0, 0));
    assert!(
        m.kmin >= 0.65 && m.kmean >= 0.95,
        "kappa {} / {}",
        m.kmin,
        m.kmean
    );
    assert_eq!(r.report.crossing_faces(), 0);
    assert!(
        off_surface(&s, &r.points) < 1e-9,
        "{}",
        off_surface(&s, &r.points)
    );
}

#[test]
fn two_tubes_side_by_side_stay_apart() {
    // a gap of a tenth of δ: projections and splits must not jump across
    let a = shapes::open_cylinder(0.5, 3.0, 48, 48);
    let mut nodes = a.nodes.clone();
    let mut tris = a.triangles.clone();
    let n = nodes.len() as u32;
    nodes.extend(a.nodes.iter().map(|p| [p[0] + 1.02, p[1], p[2]]));
    tris.extend(a.triangles.iter().map(|t| t.map(|v| v + n)));
    let r = remesh_surface(
        &nodes,
        &tris,
        &Uniform(0.2),
        &RemeshOptions::default(),
        &|_| {},
    )
    .unwrap();
    let topo = EdgeTopology::build(&r.tris);
    let comps = component_topology(&r.tris, &topo);
    assert_eq!(comps.len(), 2);
    assert!(comps
        .iter()
        .all(|c| c.genus == 0.0 && c.boundary_loops == 2));
    // every triangle lies on one tube: its nodes are on the same side of x = 0.51
    assert!(r.tris.iter().all(|t| {
        let side = t.map(|v| r.points[v as usize][0] > 0.51);
        side[0] == side[1] && side[1] == side[2]
    }));
}

/// Node 0's only face is gone: the kept nodes are renumbered, and their
/// locked flags and feature segments go with them (the one through the
/// dropped node goes).
#[test]
fn locks_and_feature_segments_follow_the_compacted_nodes() {
    let points = vec![
        [0.0; 3],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [2.0, 0.0, 0.0],
    ];
    let mut mesh = EditMesh::new(
        points,
        vec![[0, 1, 2], [1, 3, 2], [1, 4, 3]],
        vec![true, false, true, false, true],
    );
    mesh.fixed_edges = [[0, 1], [3, 4], [2, 3]].into_iter().collect();
    mesh.alive[0] = false;
    let (points, tris, old) = mesh.compact();
    assert_eq!(old, vec![1, 3, 2, 4]);
    assert_eq!(tris, vec![[0, 1, 2], [0, 3, 1]]);
    let (locked, fixed) = constraints_after_compact(&mesh, &old);
    assert_eq!(locked, vec![false, false, true, true]);
    assert_eq!(fixed, vec![[1, 2], [1, 3]]);
    assert_eq!(points[3], [2.0, 0.0, 0.0]);
}

#[test]
fn charts_share_their_interface_nodes() {
    // before any optimisation, the stitched charts of a closed sphere form
    // a closed surface: every interface edge has a face on both sides
    let s = shapes::icosphere(1.0, 4);
    let size = Uniform(0.15);
    let proj = SurfaceProjector::new(&s.nodes, &s.triangles, 0.15);
    let mut report = RemeshReport::default();
    let init = initial_mesh(
        &s.nodes,
        &s.triangles,
        &size,
        &RemeshOptions::default(),
        &proj,
        &mut report,
    )
    .unwrap();
    assert!(report.charts >= 2, "{} charts", report.charts);
    let m = summary(&init.points, &init.tris);
    assert_eq!((m.genus, m.boundary_edges, m.inconsistent), (0.0, 0, 0));
    // and no node appears twice at the same place
    let mut keys: Vec<[i64; 3]> = init
        .tris
        .iter()
        .flatten()
        .map(|&v| init.points[v as usize].map(|x| (x * 1e9).round() as i64))
        .collect();
    let used: std::collections::BTreeSet<u32> = init.tris.iter().flatten().copied().collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), used.len());
}
