//! A model curve (a polyline of input nodes: a boundary loop made by
//! `CreateTopology`) over the remeshed surface it bounds. The remesh puts
//! new points on the input's boundary and drops the input's own nodes, so
//! the curve's line elements must be the remeshed boundary edges that lie on
//! it, or they would not share a node with the triangles (an inlet ring
//! given to a solver as `Physical Line` would float beside the mesh).
//!
//! Input: the curve's points, the mesh nodes and the boundary edges of the
//! triangles it bounds. Output: the boundary edges with both ends on the
//! curve, oriented and ordered along it.

use crate::mesh::vec3::Point;
use crate::mesh::vec3::{dist, dot, sub};

/// Where `p` lies on the polyline, as its arc length from the start, if it
/// is within `tol` of it.
fn arc_position(p: Point, poly: &[Point], closed: bool, tol: f64) -> Option<f64> {
    let n = poly.len();
    let segments = if closed { n } else { n.saturating_sub(1) };
    let mut best: Option<(f64, f64)> = None; // (distance, arc length)
    let mut start = 0.0;
    for i in 0..segments {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let ab = sub(b, a);
        let len2 = dot(ab, ab);
        let t = if len2 > 0.0 {
            (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let foot = [0, 1, 2].map(|k| a[k] + t * ab[k]);
        let d = dist(p, foot);
        let len = len2.sqrt();
        if d <= tol && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, start + t * len));
        }
        start += len;
    }
    best.map(|(_, s)| s)
}

/// The edges of `boundary` (node pairs into `nodes`) whose two ends lie on
/// the polyline `poly` (within `tol`), each oriented along it and in order
/// of arc length (for a closed curve, from its first point).
pub fn curve_on_mesh(
    poly: &[Point],
    closed: bool,
    nodes: &[Point],
    boundary: &[[u32; 2]],
    tol: f64,
) -> Vec<[u32; 2]> {
    if poly.len() < 2 {
        return Vec::new();
    }
    let lo = [0, 1, 2].map(|k| poly.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min) - tol);
    let hi = [0, 1, 2].map(|k| poly.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max) + tol);
    let inside = |p: Point| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]);
    let total: f64 = poly.windows(2).map(|w| dist(w[0], w[1])).sum::<f64>()
        + if closed {
            dist(poly[poly.len() - 1], poly[0])
        } else {
            0.0
        };
    let mut position: std::collections::HashMap<u32, Option<f64>> = Default::default();
    let mut on = |v: u32| {
        *position.entry(v).or_insert_with(|| {
            let p = nodes[v as usize];
            if inside(p) {
                arc_position(p, poly, closed, tol)
            } else {
                None
            }
        })
    };
    let mut out: Vec<(f64, [u32; 2])> = Vec::new();
    for &[a, b] in boundary {
        let (Some(sa), Some(sb)) = (on(a), on(b)) else {
            continue;
        };
        // along the curve; on a closed one, the edge across its start
        // runs from the end back to 0
        let forward = if closed && (sb - sa).abs() > 0.5 * total {
            sb < sa
        } else {
            sb >= sa
        };
        let (edge, key) = if forward { ([a, b], sa) } else { ([b, a], sb) };
        let key = if closed && (sa - sb).abs() > 0.5 * total {
            key.max(sa.max(sb))
        } else {
            key
        };
        out.push((key, edge));
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    out.into_iter().map(|(_, e)| e).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square as a closed curve; a mesh boundary of 8 points on it
    /// (given in scrambled order, some edges reversed) and one edge off it:
    /// the 8 edges come back in order along the curve, the other does not.
    #[test]
    fn boundary_edges_on_a_closed_curve_come_back_in_order() {
        let poly = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let nodes: Vec<Point> = vec![
            [0.0, 0.0, 0.0],
            [0.5, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 0.5, 0.0],
            [1.0, 1.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.5, 0.0],
            [0.5, 0.5, 0.0], // inside, not on the curve
        ];
        let boundary = [
            [3, 4],
            [1, 0],
            [7, 0],
            [4, 5],
            [2, 1],
            [8, 3],
            [6, 5],
            [2, 3],
            [6, 7],
        ];
        let edges = curve_on_mesh(&poly, true, &nodes, &boundary, 1e-12);
        assert_eq!(
            edges,
            vec![
                [0, 1],
                [1, 2],
                [2, 3],
                [3, 4],
                [4, 5],
                [5, 6],
                [6, 7],
                [7, 0]
            ]
        );
        // open: the last edge (back to the start) is not on it
        let edges = curve_on_mesh(&poly, false, &nodes, &boundary, 1e-12);
        assert_eq!(edges.len(), 6, "{edges:?}");
        assert_eq!(edges[0], [0, 1]);
    }
}
