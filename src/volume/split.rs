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

use super::flips::{edge_ring, node_balls, quality, TET_EDGES};
use super::tet::ideal_apex;
use crate::mesh::vec3::Point;

const MIN_GAIN: f64 = 1e-6;
/// Node moves tried for the new node.
const MOVES: usize = 20;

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
    let mut tets = tets;
    let mut alive = vec![true; tets.len()];
    let mut ball = node_balls(&tets, nodes.len());
    let mut bad: Vec<(f64, u32)> = (0..tets.len())
        .map(|t| (quality(nodes, tets[t]), t as u32))
        .filter(|&(q, _)| q < threshold)
        .collect();
    bad.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut splits = 0;
    for (_, t) in bad {
        if !alive[t as usize] {
            continue;
        }
        let tet = tets[t as usize];
        let mut best: Option<Split> = None;
        for (i, j) in TET_EDGES {
            let (a, b) = (tet[i], tet[j]);
            let around: Vec<u32> = ball[a as usize]
                .iter()
                .copied()
                .filter(|&u| tets[u as usize].contains(&b))
                .collect();
            if edge_ring(nodes, &tets, a, b, &around).is_none() {
                continue; // a boundary edge: the surface must not change
            }
            let worst_old = around
                .iter()
                .map(|&u| quality(nodes, tets[u as usize]))
                .fold(f64::INFINITY, f64::min);
            let m = nodes.len() as u32;
            let new: Vec<[u32; 4]> = around
                .iter()
                .flat_map(|&u| {
                    let old = tets[u as usize];
                    [
                        old.map(|v| if v == b { m } else { v }),
                        old.map(|v| if v == a { m } else { v }),
                    ]
                })
                .collect();
            let (pa, pb) = (nodes[a as usize], nodes[b as usize]);
            nodes.push([0, 1, 2].map(|k| (pa[k] + pb[k]) / 2.0));
            let worst = |nodes: &[Point]| {
                new.iter()
                    .map(|&x| quality(nodes, x))
                    .fold(f64::INFINITY, f64::min)
            };
            let mut w = worst(nodes);
            for _ in 0..MOVES {
                let mut c = [0.0; 3];
                let mut k = 0.0;
                for &x in &new {
                    if let Some(p) = ideal_apex(nodes, x, m) {
                        c = [c[0] + p[0], c[1] + p[1], c[2] + p[2]];
                        k += 1.0;
                    }
                }
                if k == 0.0 {
                    break;
                }
                let old = nodes[m as usize];
                let target = c.map(|x| x / k);
                let mut improved = false;
                for step in [1.0, 0.5, 0.25] {
                    nodes[m as usize] = [0, 1, 2].map(|i| old[i] + step * (target[i] - old[i]));
                    let w_new = worst(nodes);
                    if w_new > w + 1e-9 {
                        w = w_new;
                        improved = true;
                        break;
                    }
                    nodes[m as usize] = old;
                }
                if !improved {
                    break;
                }
            }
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
        nodes.push(position);
        ball.push(Vec::new());
        for u in old {
            alive[u as usize] = false;
            for v in tets[u as usize] {
                ball[v as usize].retain(|&x| x != u);
            }
        }
        for x in new {
            let id = tets.len() as u32;
            tets.push(x);
            alive.push(true);
            for v in x {
                ball[v as usize].push(id);
            }
        }
        splits += 1;
    }
    let tets = tets
        .into_iter()
        .zip(alive)
        .filter(|(_, a)| *a)
        .map(|(t, _)| t)
        .collect();
    (tets, splits)
}

#[cfg(test)]
mod tests {
    use super::super::flips::volume;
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
