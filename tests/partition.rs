//! The multilevel split on a real input: METIS's parts must be contiguous
//! with short borders, or the charts cut from them crowd their maps.

mod common;

use harmesh::io::stl::read_stl;
use harmesh::mesh::topology::{components, EdgeTopology};
use harmesh::mesh::weld::weld;
use harmesh::remesh::charts::partition::split;

/// The cerebral tree in 4 parts: borders about 50 long (thin vessels of
/// circumference 4–8). METIS's own contiguity option made them 1,509 long,
/// fractal parts interleaved over whole vessels.
#[test]
fn the_cerebral_tree_splits_into_four_contiguous_parts_with_short_borders() {
    let path = common::shared_dir().join("peer/gmsh/2.16/centerlines/cerebral.stl");
    let (solids, _) = read_stl(&path).unwrap();
    let corners: Vec<_> = solids[0].triangles.iter().flatten().copied().collect();
    let welded = weld(&corners, 0.0);
    let tris: Vec<[u32; 3]> = welded
        .corner_to_node
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let nodes = welded.nodes;
    let labels = split(&nodes, &tris, 4).unwrap();
    let topo = EdgeTopology::build(&tris);
    let mut border = 0.0;
    for e in 0..topo.edges.len() {
        let ts = topo.tris_of(e);
        if ts.len() == 2 && labels[ts[0] as usize] != labels[ts[1] as usize] {
            let [a, b] = topo.edges[e].map(|i| nodes[i as usize]);
            border +=
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        }
    }
    assert!(border < 150.0, "border length {border}");
    for part in 0..4 {
        let local: Vec<[u32; 3]> = (0..tris.len())
            .filter(|&t| labels[t] == part)
            .map(|t| tris[t])
            .collect();
        assert!(
            local.len() > tris.len() / 8,
            "part {part}: {} triangles",
            local.len()
        );
        let (_, n) = components(local.len(), &EdgeTopology::build(&local));
        assert_eq!(n, 1, "part {part} in {n} pieces");
    }
}
