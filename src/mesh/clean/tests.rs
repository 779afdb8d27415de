use super::*;
use crate::mesh::shapes;
use crate::mesh::topology::{component_topology, EdgeTopology};

const OPTS: CleanOptions = CleanOptions {
    repair_non_manifold: false,
    min_component_triangles: 0,
};

fn volume(nodes: &[Point], tris: &[[u32; 3]]) -> f64 {
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| nodes[i as usize]);
            dot(a, cross(b, c)) / 6.0
        })
        .sum()
}

#[test]
fn one_flipped_triangle_is_reoriented() {
    let s = shapes::icosphere(1.0, 1);
    let mut tris = s.triangles.clone();
    tris[7].swap(0, 1);
    let mut nodes = s.nodes.clone();
    let (out, r) = clean(&mut nodes, tris, OPTS);
    assert_eq!(r.reoriented, 1);
    assert_eq!(r.components_turned_outward, 0);
    // every triangle has its original orientation (up to rotation of its corners)
    let rotations = |t: [u32; 3]| [t, [t[1], t[2], t[0]], [t[2], t[0], t[1]]];
    for (o, t) in out.iter().zip(&s.triangles) {
        assert!(rotations(*t).contains(o), "{o:?} vs {t:?}");
    }
}

#[test]
fn inside_out_sphere_is_turned_outward() {
    let s = shapes::icosphere(1.0, 1);
    let tris: Vec<[u32; 3]> = s.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect();
    let mut nodes = s.nodes.clone();
    let (out, r) = clean(&mut nodes, tris, OPTS);
    assert_eq!(r.components_turned_outward, 1);
    assert!(volume(&nodes, &out) > 0.0);
}

#[test]
fn duplicates_and_degenerates_are_removed() {
    let s = shapes::icosphere(1.0, 1);
    let mut tris = s.triangles.clone();
    tris.push([s.triangles[3][1], s.triangles[3][2], s.triangles[3][0]]);
    tris.push([5, 5, 6]);
    let mut nodes = s.nodes.clone();
    let (out, r) = clean(&mut nodes, tris, OPTS);
    assert_eq!((r.duplicates_removed, r.degenerate_removed), (1, 1));
    assert_eq!(out.len(), s.triangles.len());
}

#[test]
fn zero_area_needle_is_collapsed_without_a_hole() {
    // split an edge of a sphere with a vertex almost on top of an endpoint
    let s = shapes::icosphere(1.0, 1);
    let mut nodes = s.nodes.clone();
    let t0 = s.triangles[0];
    let (a, b) = (t0[0], t0[1]);
    let pa = nodes[a as usize];
    let pb = nodes[b as usize];
    nodes.push([0, 1, 2].map(|k| pa[k] + 1e-13 * (pb[k] - pa[k])));
    let m = (nodes.len() - 1) as u32;
    let topo = EdgeTopology::build(&s.triangles);
    let mut tris = Vec::new();
    for (i, t) in s.triangles.iter().enumerate() {
        let k = (0..3).find(|&k| {
            let e = topo.tri_edges[i][k] as usize;
            topo.edges[e] == [a.min(b), a.max(b)]
        });
        match k {
            Some(k) => {
                let (p, q, r) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                tris.push([p, m, r]);
                tris.push([m, q, r]);
            }
            None => tris.push(*t),
        }
    }
    let n_before = s.triangles.len();
    let (out, r) = clean(&mut nodes, tris, OPTS);
    // one collapse of the short edge (a, m) removes both needles
    assert_eq!(r.zero_area_collapsed, 1, "{r:?}");
    assert_eq!(out.len(), n_before);
    assert!(!out.iter().any(|t| t.contains(&m)));
    let topo = component_topology(&out, &EdgeTopology::build(&out));
    assert_eq!((topo[0].genus, topo[0].boundary_loops), (0.0, 0));
    assert!(!out.iter().any(|t| is_zero_area(&nodes, *t)));
}

#[test]
fn zero_area_cap_is_flipped_away() {
    // vertex 2 lies on the edge (0, 1): the triangle (0, 2, 1) is a zero-area cap
    let mut nodes = vec![
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, -1.0, 0.0],
    ];
    let tris = vec![[0, 2, 1], [1, 3, 0], [0, 4, 2], [2, 4, 1]];
    let (out, r) = clean(&mut nodes, tris, OPTS);
    assert_eq!(r.zero_area_flipped, 1, "{r:?}");
    assert_eq!(out.len(), 4);
    assert!(!out.iter().any(|t| is_zero_area(&nodes, *t)));
    // area is preserved and the surface is still one disk
    let area: f64 = out
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| nodes[i as usize]);
            norm(cross(sub(b, a), sub(c, a))) / 2.0
        })
        .sum();
    assert!((area - 2.0).abs() < 1e-12, "{area}");
    let topo = component_topology(&out, &EdgeTopology::build(&out));
    assert_eq!((topo.len(), topo[0].boundary_loops), (1, 1));
}

#[test]
fn non_manifold_edge_is_reported_with_its_position_and_repaired_on_request() {
    // three triangles on edge (0,1): two form a flat sheet, the third sticks up
    let mut nodes = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.5, 1.0, 0.0],
        [0.5, -1.0, 0.0],
        [0.5, 0.0, 1.0],
    ];
    let tris = vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]];
    let (_, r) = clean(&mut nodes.clone(), tris.clone(), OPTS);
    assert_eq!(r.non_manifold_edges, vec![[0.5, 0.0, 0.0]]);
    assert!(r
        .summary()
        .contains("1 non-manifold edges left (first at (0.500000, 0.000000, 0.000000))"));
    let (out, r) = clean(
        &mut nodes,
        tris,
        CleanOptions {
            repair_non_manifold: true,
            min_component_triangles: 0,
        },
    );
    assert_eq!(r.non_manifold_triangles_dropped, 1);
    assert_eq!(out.len(), 2);
    assert!(
        !out.iter().any(|t| t.contains(&4)),
        "the flat sheet is kept"
    );
}

/// A flap folded back into the surface (squirrel.stl): its two
/// triangles on the non-manifold edge a–b are dropped, and their other
/// edges are shared with kept triangles. The hole they leave is closed
/// with two triangles, oriented as the rest, and without the edge a–b,
/// which the two kept triangles still have.
#[test]
fn the_hole_a_dropped_flap_leaves_is_closed_without_its_edge() {
    let nodes: Vec<Point> = vec![
        [0.0, 0.0, 0.0],  // a
        [1.0, 0.0, 0.0],  // b
        [0.3, 0.5, 0.1],  // p, the flap's
        [0.7, 0.5, -0.1], // q, the flap's
        [-0.3, 0.8, 0.0], // beyond p–a
        [1.0, 1.0, 0.2],  // beyond b–p
        [0.2, 1.2, -0.2], // beyond a–q
        [1.3, 0.6, -0.1], // beyond q–b
        [0.5, -1.0, 0.0], // the surface through a–b
        [0.5, -0.8, 0.6],
    ];
    let tris: Vec<[u32; 3]> = vec![
        [2, 0, 1], // the flap, dropped
        [0, 3, 1], // the flap, dropped
        [0, 1, 8],
        [1, 0, 9],
        [0, 2, 4],
        [2, 1, 5],
        [3, 0, 6],
        [1, 3, 7],
    ];
    let topo = EdgeTopology::build(&tris);
    let mut is_bad = vec![false; topo.edges.len()];
    for e in topo.non_manifold_edges() {
        is_bad[e] = true;
    }
    assert_eq!(is_bad.iter().filter(|&&b| b).count(), 1);
    let mut drop = vec![false; tris.len()];
    drop[0] = true;
    drop[1] = true;
    let (fill, holes) = fill_holes_left_by(&nodes, &tris, &topo, &is_bad, &drop);
    assert_eq!((fill.len(), holes), (2, 1), "{fill:?}");
    assert!(
        !fill.iter().any(|t| t.contains(&0) && t.contains(&1)),
        "the edge a–b is not made again: {fill:?}"
    );
    // every edge around the hole now has two triangles, one each way
    let mut out: Vec<[u32; 3]> = tris[2..].to_vec();
    out.extend(&fill);
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for t in &out {
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (x, y) in [(0, 2), (1, 2), (0, 3), (1, 3), (0, 1)] {
        assert_eq!(
            (directed.get(&(x, y)), directed.get(&(y, x))),
            (Some(&1), Some(&1)),
            "edge {x}-{y}: {out:?}"
        );
    }
    // where the dropped triangles had no kept neighbours (a loose fin),
    // there is no hole to close
    let loose = vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]];
    let topo = EdgeTopology::build(&loose);
    let is_bad: Vec<bool> = (0..topo.edges.len()).map(|e| topo.valence(e) > 2).collect();
    let (fill, holes) = fill_holes_left_by(&nodes, &loose, &topo, &is_bad, &[false, false, true]);
    assert_eq!((fill.len(), holes), (0, 0));
}

/// Boxes as one surface, equal corners made one node.
fn boxes_welded(boxes: &[(Point, Point, usize)]) -> (Vec<Point>, Vec<[u32; 3]>) {
    let mut nodes: Vec<Point> = Vec::new();
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut tris = Vec::new();
    for &(lo, hi, n) in boxes {
        let (s, _) = shapes::box_surface(lo, hi, n);
        for t in &s.triangles {
            tris.push(t.map(|v| {
                let p = s.nodes[v as usize];
                *index.entry(p.map(f64::to_bits)).or_insert_with(|| {
                    nodes.push(p);
                    nodes.len() as u32 - 1
                })
            }));
        }
    }
    (nodes, tris)
}

#[test]
fn the_wall_two_boxes_share_is_kept_once_with_its_rim() {
    let repair = CleanOptions {
        repair_non_manifold: true,
        min_component_triangles: 0,
    };
    // side by side, the face x = 1 in both (4 × 4 squares): one copy of it
    // stays, and its rim (16 edges) has three triangles each
    let (mut nodes, tris) = boxes_welded(&[
        ([0.0; 3], [1.0; 3], 4),
        ([1.0, 0.0, 0.0], [2.0, 1.0, 1.0], 4),
    ]);
    let (out, r) = clean(&mut nodes, tris, repair);
    assert_eq!(r.duplicates_removed, 32);
    assert_eq!(r.wall_rims.len(), 16);
    assert!(r.wall_rims.iter().all(|p| (p[0] - 1.0).abs() < 1e-12));
    assert_eq!(
        r.non_manifold_triangles_dropped + r.non_manifold_edges_split,
        0
    );
    assert!(r.non_manifold_edges.is_empty() && r.first_repaired_at.is_none());
    let topo = EdgeTopology::build(&out);
    assert_eq!(topo.non_manifold_edges().count(), 16);
    assert_eq!(crate::mesh::topology::sheets(out.len(), &topo).1, 3);
    assert_eq!(topo.boundary_edges().count(), 0);
    // a box on a face of a larger one, as a valve on a wall: the wall is
    // the smaller face, inside the larger
    let (mut nodes, tris) = boxes_welded(&[
        ([0.0; 3], [1.0; 3], 8),
        ([1.0, 0.25, 0.25], [1.5, 0.75, 0.75], 4),
    ]);
    let (_, r) = clean(&mut nodes, tris, repair);
    assert_eq!(r.wall_rims.len(), 16);
    assert_eq!(r.non_manifold_triangles_dropped, 0);
    // without the repair, nothing is kept apart: every edge is refused
    let (mut nodes, tris) = boxes_welded(&[
        ([0.0; 3], [1.0; 3], 4),
        ([1.0, 0.0, 0.0], [2.0, 1.0, 1.0], 4),
    ]);
    let (_, r) = clean(&mut nodes, tris, OPTS);
    assert_eq!((r.wall_rims.len(), r.non_manifold_edges.len()), (0, 16));
}

#[test]
fn a_fin_beside_a_wall_is_dropped_and_the_rim_kept() {
    let (mut nodes, mut tris) = boxes_welded(&[
        ([0.0; 3], [1.0; 3], 4),
        ([1.0, 0.0, 0.0], [2.0, 1.0, 1.0], 4),
    ]);
    // a fin inside the outer face x = 0: its sheet has free edges
    let [a, b] = [[0.0, 0.25, 0.25], [0.0, 0.5, 0.25]]
        .map(|p: Point| nodes.iter().position(|q| *q == p).expect("grid node") as u32);
    nodes.push([-0.2, 0.375, 0.3]);
    tris.push([a, b, (nodes.len() - 1) as u32]);
    let repair = CleanOptions {
        repair_non_manifold: true,
        min_component_triangles: 0,
    };
    let (out, r) = clean(&mut nodes, tris, repair);
    assert_eq!(r.wall_rims.len(), 16);
    assert_eq!(
        (
            r.non_manifold_edges_repaired,
            r.non_manifold_triangles_dropped
        ),
        (1, 1)
    );
    let topo = EdgeTopology::build(&out);
    assert_eq!(topo.non_manifold_edges().count(), 16);
    let open: Vec<_> = topo
        .boundary_edges()
        .map(|e| topo.edges[e].map(|v| nodes[v as usize]))
        .collect();
    assert_eq!(topo.boundary_edges().count(), 0, "{open:?} {r:?}");
}

#[test]
fn two_boxes_touching_along_an_edge_are_parted_without_dropping() {
    // unit cubes at the origin and at (1, 1, 0): they share the line
    // from (1, 1, 0) to (1, 1, 1), two edges of four triangles each
    let (a, _) = shapes::box_surface([0.0; 3], [1.0; 3], 2);
    let (b, _) = shapes::box_surface([1.0, 1.0, 0.0], [2.0, 2.0, 1.0], 2);
    let mut nodes: Vec<Point> = Vec::new();
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut tris = Vec::new();
    for s in [&a, &b] {
        for t in &s.triangles {
            tris.push(t.map(|v| {
                let p = s.nodes[v as usize];
                *index.entry(p.map(f64::to_bits)).or_insert_with(|| {
                    nodes.push(p);
                    nodes.len() as u32 - 1
                })
            }));
        }
    }
    let n = tris.len();
    let (_, r) = clean(&mut nodes.clone(), tris.clone(), OPTS);
    assert_eq!(r.non_manifold_edges.len(), 2);
    let opts = CleanOptions {
        repair_non_manifold: true,
        min_component_triangles: 0,
    };
    let (out, r) = clean(&mut nodes, tris, opts);
    assert_eq!(
        (r.non_manifold_edges_split, r.non_manifold_triangles_dropped),
        (2, 0)
    );
    assert_eq!(out.len(), n);
    // two closed boxes of genus 0, as the topology sees them
    let topo = EdgeTopology::build(&out);
    assert_eq!(topo.non_manifold_edges().count(), 0);
    let parts = crate::mesh::topology::component_topology(&out, &topo);
    assert_eq!(parts.len(), 2);
    for c in parts {
        assert_eq!((c.genus, c.boundary_loops), (0.0, 0), "{c:?}");
    }
    assert!((volume(&nodes, &out) - 2.0).abs() < 1e-12);
}

#[test]
fn bowtie_vertex_is_split() {
    // two triangles touching at vertex 0 only
    let mut nodes = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
        [-1.0, -1.0, 0.0],
    ];
    let (out, r) = clean(&mut nodes, vec![[0, 1, 2], [0, 3, 4]], OPTS);
    assert_eq!(r.non_manifold_vertices_split, 1);
    assert_eq!(nodes.len(), 6);
    assert_ne!(out[0][0], out[1][0]);
}

#[test]
fn small_components_are_dropped_on_request() {
    let big = shapes::icosphere(1.0, 1);
    let mut nodes = big.nodes.clone();
    let base = nodes.len() as u32;
    nodes.extend_from_slice(&[[5.0, 0.0, 0.0], [6.0, 0.0, 0.0], [5.0, 1.0, 0.0]]);
    let mut tris = big.triangles.clone();
    tris.push([base, base + 1, base + 2]);
    let (out, r) = clean(
        &mut nodes,
        tris,
        CleanOptions {
            repair_non_manifold: false,
            min_component_triangles: 10,
        },
    );
    assert_eq!(r.small_components_dropped, 1);
    assert_eq!(out.len(), big.triangles.len());
}
