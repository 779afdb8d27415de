//! Sliver removal by edge split, for the slivers that no flip or node move can
//! fix: tetrahedra whose four nodes are on the (fixed) surface, typically a
//! "cap" lying on two surface triangles that meet at a nearly flat angle.
//!
//! An interior edge `ab` of the sliver is split at a new node `m`: every
//! tetrahedron around `ab` becomes two (one with `a` → `m`, one with `b` → `m`).
//! `m` starts at the midpoint and moves towards the average of the positions
//! that make each new tetrahedron regular, inside the polyhedron around the
//! old edge. The split is kept only when the worst γ around the edge rises.
//!
//! Input: nodes, positively oriented tetrahedra. Output: the new tetrahedra
//! (still positive), with the new nodes appended to `nodes`.

use super::flips::{edge_ring, TET_EDGES};
use super::star::{place_new_node, worst_quality, StarMesh};
use crate::mesh::vec3::Point;

const MIN_GAIN: f64 = 1e-6;

/// A candidate split: the worst γ it leaves, where the new node goes, the
/// tetrahedra it replaces and those it makes.
struct Split {
    worst: f64,
    position: Point,
    old: Vec<u32>,
    new: Vec<[u32; 4]>,
}

/// Split an interior edge of every tetrahedron below `threshold` when that
/// raises the local worst γ. Returns the new tetrahedra and the number of splits.
pub fn split_slivers(
    nodes: &mut Vec<Point>,
    tets: Vec<[u32; 4]>,
    threshold: f64,
) -> (Vec<[u32; 4]>, usize) {
    let mut mesh = StarMesh::new(tets, nodes.len());
    let mut splits = 0;
    for t in mesh.worst_first(nodes, threshold) {
        if !mesh.alive[t as usize] {
            continue;
        }
        let tet = mesh.tets[t as usize];
        let mut best: Option<Split> = None;
        for (i, j) in TET_EDGES {
            let (a, b) = (tet[i], tet[j]);
            let around: Vec<u32> = mesh.ball[a as usize]
                .iter()
                .copied()
                .filter(|&u| mesh.tets[u as usize].contains(&b))
                .collect();
            if edge_ring(nodes, &mesh.tets, a, b, &around).is_none() {
                continue; // a boundary edge: the surface must not change
            }
            let worst_old = mesh.worst_of(nodes, &around);
            let m = nodes.len() as u32;
            let new: Vec<[u32; 4]> = around
                .iter()
                .flat_map(|&u| {
                    let old = mesh.tets[u as usize];
                    [
                        old.map(|v| if v == b { m } else { v }),
                        old.map(|v| if v == a { m } else { v }),
                    ]
                })
                .collect();
            let (pa, pb) = (nodes[a as usize], nodes[b as usize]);
            nodes.push([0, 1, 2].map(|k| (pa[k] + pb[k]) / 2.0));
            let at_midpoint = worst_quality(nodes, &new);
            let w = place_new_node(nodes, &new, at_midpoint);
            let position = nodes.pop().expect("the new node was pushed");
            if w > worst_old + MIN_GAIN && best.as_ref().is_none_or(|b| w > b.worst) {
                best = Some(Split {
                    worst: w,
                    position,
                    old: around,
                    new,
                });
            }
        }
        let Some(Split {
            position, old, new, ..
        }) = best
        else {
            continue;
        };
        mesh.replace(nodes, position, old, new);
        splits += 1;
    }
    (mesh.into_tets(), splits)
}

#[cfg(test)]
mod tests {
    use super::super::flips::{quality, volume};
    use super::*;

    /// A flat "cap" tetrahedron on two surface faces (nodes 0-3, all on the
    /// boundary) with the interior closed off by tetrahedra to a node above.
    #[test]
    fn a_cap_sliver_on_the_surface_is_split_and_becomes_good() {
        // square a-c-b-d almost flat (d slightly raised), apex e far above:
        // tets (a,b,c,d) is the sliver; the others close the shape
        let mut nodes: Vec<Point> = vec![
            [0.0, 0.0, 0.0],  // a
            [1.0, 1.0, 0.0],  // b
            [1.0, 0.0, 0.0],  // c
            [0.0, 1.0, 0.05], // d
            [0.5, 0.5, 0.8],  // e
        ];
        let mut tets = vec![[0u32, 1, 2, 3], [0, 2, 3, 4], [1, 3, 2, 4]];
        for t in &mut tets {
            if volume(&nodes, *t) < 0.0 {
                t.swap(0, 1);
            }
        }
        let before = tets.iter().map(|&t| quality(&nodes, t)).fold(1.0, f64::min);
        assert!(before < 0.1, "{before}");
        let total: f64 = tets.iter().map(|&t| volume(&nodes, t)).sum();
        let (out, splits) = split_slivers(&mut nodes, tets, 0.3);
        assert_eq!(splits, 1);
        assert_eq!(nodes.len(), 6);
        let after = out.iter().map(|&t| quality(&nodes, t)).fold(1.0, f64::min);
        assert!(after > before + 0.05, "{before} -> {after}");
        assert!(out.iter().all(|&t| volume(&nodes, t) > 0.0));
        let total_after: f64 = out.iter().map(|&t| volume(&nodes, t)).sum();
        assert!((total - total_after).abs() < 1e-12);
    }
}
