//! Flow extensions: at each open end of a vessel, a straight tube of `k`
//! radii (the radius of a circle of the opening's area) is added along the
//! end's axis, so that a simulation's inflow and outflow conditions act away
//! from the anatomy (what VMTK's `vmtkflowextensions` does, here as straight
//! prolongations of the end's own shape).
//!
//! The end's axis is the normal of the plane its loop best fits, turned away
//! from the triangles next to it; rings of the loop are stacked along it,
//! one loop-edge length apart, and joined by triangles that continue the
//! surface's orientation. Input: the surface's triangles over the model's
//! nodes (appended to). Output: the surface with its ends extended.

use crate::mesh::topology::{boundary_loops, EdgeTopology};
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{add, cross, dot, norm, scale, sub, unit};

/// Extend every open end of `tris` by `radii` × its radius. Returns the new
/// triangles (the old ones first) and how many ends were extended.
pub fn flow_extensions(
    nodes: &mut Vec<Point>,
    tris: &[[u32; 3]],
    radii: f64,
) -> (Vec<[u32; 3]>, usize) {
    let topo = EdgeTopology::build(tris);
    let loops = boundary_loops(tris, &topo);
    let mut out = tris.to_vec();
    // the interior neighbour of each boundary node, to tell the axis' side
    let mut inner: std::collections::HashMap<u32, Point> = Default::default();
    for t in tris {
        let g = scale(
            add(
                add(nodes[t[0] as usize], nodes[t[1] as usize]),
                nodes[t[2] as usize],
            ),
            1.0 / 3.0,
        );
        for &v in t {
            inner.entry(v).or_insert(g);
        }
    }
    for lp in &loops {
        let m = lp.len();
        let pts: Vec<Point> = lp.iter().map(|&v| nodes[v as usize]).collect();
        let centre = scale(pts.iter().fold([0.0; 3], |a, &p| add(a, p)), 1.0 / m as f64);
        let mut area = [0.0; 3];
        for i in 0..m {
            area = add(area, scale(cross(pts[i], pts[(i + 1) % m]), 0.5));
        }
        let radius = (norm(area) / std::f64::consts::PI).sqrt();
        let mut axis = unit(area);
        let inside = scale(
            lp.iter().fold([0.0; 3], |a, v| add(a, inner[v])),
            1.0 / m as f64,
        );
        if dot(axis, sub(centre, inside)) < 0.0 {
            axis = scale(axis, -1.0);
        }
        let edge = (0..m)
            .map(|i| norm(sub(pts[(i + 1) % m], pts[i])))
            .sum::<f64>()
            / m as f64;
        let length = radii * radius;
        let rings = (length / edge).ceil().max(1.0) as usize;
        let step = length / rings as f64;
        // the direction of the loop as the surface's triangles run it:
        // boundary_loops follows the triangles' own half-edges
        let mut previous: Vec<u32> = lp.clone();
        for r in 1..=rings {
            let ring: Vec<u32> = pts
                .iter()
                .map(|&p| {
                    nodes.push(add(p, scale(axis, step * r as f64)));
                    (nodes.len() - 1) as u32
                })
                .collect();
            for i in 0..m {
                let j = (i + 1) % m;
                // edge previous[i] -> previous[j] is run by the surface; the
                // new strip runs it backwards
                out.push([previous[j], previous[i], ring[i]]);
                out.push([previous[j], ring[i], ring[j]]);
            }
            previous = ring;
        }
    }
    (out, loops.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tube_extended_by_two_radii_at_each_end_is_longer_by_four_radii_and_still_oriented() {
        let tube = crate::mesh::shapes::open_cylinder(1.0, 4.0, 32, 10);
        let mut nodes = tube.nodes.clone();
        let (tris, ends) = flow_extensions(&mut nodes, &tube.triangles, 2.0);
        assert_eq!(ends, 2);
        let used: Vec<f64> = tris
            .iter()
            .flatten()
            .map(|&v| nodes[v as usize][2])
            .collect();
        let (lo, hi) = used
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &z| {
                (a.min(z), b.max(z))
            });
        // the radius of a 32-gon's area is a little under 1
        let r = ((32.0 / 2.0) * (2.0 * std::f64::consts::PI / 32.0).sin() / std::f64::consts::PI)
            .sqrt();
        assert!(
            (lo + 2.0 * r).abs() < 1e-9 && (hi - 4.0 - 2.0 * r).abs() < 1e-9,
            "{lo} {hi}"
        );
        let topo = EdgeTopology::build(&tris);
        assert_eq!(topo.non_manifold_edges().count(), 0);
        assert_eq!(boundary_loops(&tris, &topo).len(), 2);
        // consistently oriented: every interior edge is run once each way
        let mut directed = std::collections::HashSet::new();
        for t in &tris {
            for k in 0..3 {
                assert!(
                    directed.insert((t[k], t[(k + 1) % 3])),
                    "edge run twice the same way"
                );
            }
        }
    }
}
