//! The triangles at one edge, in their order around it: for the repairs
//! and the cells that look at how the sheets meeting at an edge of three
//! or more triangles lie (`clean::split_pinch`, `cells`).
//!
//! Input: points, triangles, the triangles at edge a–b. Output: each with
//! the angle at which it leaves the edge, counter-clockwise seen from b
//! towards a (from the first triangle, in a frame normal to the edge), and
//! whether it runs a → b; sorted by angle.

use super::vec3::{cross, dot, norm, sub, Point};

/// Where triangle `tri` (on edge a–b) leaves the edge: the offset of its
/// third corner from a, less its part along the edge (not normalised).
pub(crate) fn leaving(nodes: &[Point], tri: [u32; 3], a: u32, b: u32) -> Point {
    let pa = nodes[a as usize];
    let axis = sub(nodes[b as usize], pa);
    let c = tri.into_iter().find(|v| *v != a && *v != b).unwrap_or(a);
    let v = sub(nodes[c as usize], pa);
    let along = dot(v, axis) / dot(axis, axis).max(f64::MIN_POSITIVE);
    sub(v, axis.map(|x| x * along))
}

/// The triangles `at` of edge a–b as (angle, triangle, runs a → b), sorted
/// by angle (module doc); None for an edge of zero length. A triangle
/// running a → b has its normal along axis × (where it leaves), towards
/// growing angle.
pub(crate) fn around_edge(
    nodes: &[Point],
    tris: &[[u32; 3]],
    at: &[u32],
    a: u32,
    b: u32,
) -> Option<Vec<(f64, u32, bool)>> {
    let axis = sub(nodes[b as usize], nodes[a as usize]);
    if dot(axis, axis) == 0.0 {
        return None;
    }
    let mut around: Vec<(f64, u32, bool)> = Vec::with_capacity(at.len());
    let mut frame: Option<(Point, Point)> = None;
    for &t in at {
        let tri = tris[t as usize];
        let w = leaving(nodes, tri, a, b);
        let (e1, e2) = *frame.get_or_insert_with(|| {
            let l = norm(w).max(f64::MIN_POSITIVE);
            let e1 = w.map(|x| x / l);
            (e1, cross(axis, e1))
        });
        let runs_ab = (0..3).any(|k| tri[k] == a && tri[(k + 1) % 3] == b);
        around.push((dot(w, e2).atan2(dot(w, e1)), t, runs_ab));
    }
    around.sort_by(|x, y| x.0.total_cmp(&y.0));
    Some(around)
}
