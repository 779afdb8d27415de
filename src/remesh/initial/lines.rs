//! Chart boundaries as model edges, and their discretisation (step 3 of the
//! paper): every interface between two charts, and every piece of the surface
//! boundary, is a polyline of the input triangulation between corners (where
//! three or more charts meet, or an interface meets the boundary). Each model
//! edge is discretised once, into N = ∫ ds/δ segments (rounded; at least 3 for
//! a closed loop) at equal increments of that integral, and both neighbouring
//! charts use the same points: the final mesh is conforming by construction.

use crate::mesh::vec3::dist;
use std::collections::{BTreeMap, HashMap};

use crate::mesh::topology::EdgeTopology;
use crate::mesh::vec3::Point;
use crate::remesh::size::SizeField;

/// The charts on either side of a model edge (`None`: the surface boundary).
pub type ChartPair = (u32, Option<u32>);

#[derive(Debug, Clone, PartialEq)]
pub struct ModelEdge {
    pub charts: ChartPair,
    /// Node indices along the polyline; for a closed edge the first node is not repeated.
    pub vertices: Vec<u32>,
    pub closed: bool,
}

/// A model edge's discretisation: the points, in order, each located on the
/// input polyline by (segment index, fraction along the segment).
#[derive(Debug, Clone)]
pub struct Discretisation {
    pub points: Vec<Point>,
    pub location: Vec<(usize, f64)>,
    /// N: the number of segments.
    pub segments: usize,
}

/// The model edges of an atlas, in a deterministic order (the tests' form
/// of `model_edges_ending_at`).
#[cfg(test)]
pub(crate) fn model_edges(tris: &[[u32; 3]], chart_of: &[u32]) -> Vec<ModelEdge> {
    model_edges_ending_at(tris, chart_of, &|_| false)
}

/// `model_edges`, also ending every edge at the nodes where `end` holds
/// (where a line shared with a surface remeshed apart stops).
pub fn model_edges_ending_at(
    tris: &[[u32; 3]],
    chart_of: &[u32],
    end: &dyn Fn(u32) -> bool,
) -> Vec<ModelEdge> {
    let topo = EdgeTopology::build(tris);
    // feature edges grouped by chart pair
    let mut by_pair: BTreeMap<ChartPair, Vec<[u32; 2]>> = BTreeMap::new();
    let mut degree: HashMap<u32, Vec<ChartPair>> = HashMap::new();
    for e in 0..topo.edges.len() {
        let ts = topo.tris_of(e);
        let pair = match ts {
            [t] => (chart_of[*t as usize], None),
            [a, b] => {
                let (ca, cb) = (chart_of[*a as usize], chart_of[*b as usize]);
                if ca == cb {
                    continue;
                }
                (ca.min(cb), Some(ca.max(cb)))
            }
            _ => continue, // non-manifold: the atlas refuses those surfaces
        };
        by_pair.entry(pair).or_default().push(topo.edges[e]);
        for &v in &topo.edges[e] {
            degree.entry(v).or_default().push(pair);
        }
    }
    let is_corner = |v: u32| {
        let d = &degree[&v];
        d.len() != 2 || d[0] != d[1] || end(v)
    };
    let mut out = Vec::new();
    for (pair, edges) in by_pair {
        for (vertices, closed) in polylines(&edges, &is_corner) {
            out.push(ModelEdge {
                charts: pair,
                vertices,
                closed,
            });
        }
    }
    out
}

/// Walk `edges` (node pairs) into polylines that end at nodes where
/// `is_corner` holds, or close on themselves: (nodes in order, closed; a
/// closed one does not repeat its first node). Open ones come first, from
/// their corners in node order, then the closed loops; the order depends
/// only on the edges' order.
pub fn polylines(edges: &[[u32; 2]], is_corner: &dyn Fn(u32) -> bool) -> Vec<(Vec<u32>, bool)> {
    let mut adj: HashMap<u32, Vec<(u32, usize)>> = HashMap::new();
    for (i, e) in edges.iter().enumerate() {
        adj.entry(e[0]).or_default().push((e[1], i));
        adj.entry(e[1]).or_default().push((e[0], i));
    }
    let mut used = vec![false; edges.len()];
    let walk = |start: u32, first: usize, used: &mut Vec<bool>| {
        let mut vs = vec![start];
        let mut cur = start;
        let mut e = first;
        loop {
            used[e] = true;
            let next = if edges[e][0] == cur {
                edges[e][1]
            } else {
                edges[e][0]
            };
            if next == start {
                // back at a corner: an open edge from the corner to itself
                if is_corner(start) {
                    vs.push(next);
                    return (vs, false);
                }
                return (vs, true);
            }
            vs.push(next);
            if is_corner(next) {
                return (vs, false);
            }
            match adj[&next].iter().find(|(_, i)| !used[*i]) {
                Some(&(_, i)) => {
                    cur = next;
                    e = i;
                }
                None => return (vs, false),
            }
        }
    };
    let mut out = Vec::new();
    // open polylines start at corners, in node order
    let mut corners: Vec<u32> = adj.keys().copied().filter(|&v| is_corner(v)).collect();
    corners.sort_unstable();
    for c in corners {
        let mut starts: Vec<(u32, usize)> = adj[&c].clone();
        starts.sort_unstable();
        for (_, i) in starts {
            if !used[i] {
                out.push(walk(c, i, &mut used));
            }
        }
    }
    // what is left are closed loops without corners
    for i in 0..edges.len() {
        if !used[i] {
            let start = edges[i][0].min(edges[i][1]);
            out.push(walk(start, i, &mut used));
        }
    }
    out
}

/// The polyline itself as a discretisation: every input node of the edge.
/// Chords then are input edges, which never cross in a one-to-one map.
pub fn discretise_exact(edge: &ModelEdge, nodes: &[Point]) -> Discretisation {
    let n = edge.vertices.len();
    let last = if edge.closed { n } else { n - 1 };
    let mut points: Vec<Point> = edge.vertices.iter().map(|&v| nodes[v as usize]).collect();
    let mut location: Vec<(usize, f64)> = (0..n).map(|i| (i, 0.0)).collect();
    if !edge.closed {
        // the last point is the end of the last segment
        location[n - 1] = (n - 2, 1.0);
        points[n - 1] = nodes[edge.vertices[n - 1] as usize];
    }
    Discretisation {
        points,
        location,
        segments: last,
    }
}

/// Discretise a model edge with N = ∫ ds/δ segments (Simpson's rule per
/// input segment; the tests' form of `discretise_at_least`).
#[cfg(test)]
pub(crate) fn discretise(
    edge: &ModelEdge,
    nodes: &[Point],
    size: &dyn SizeField,
) -> Discretisation {
    discretise_at_least(edge, nodes, size, 1)
}

/// `discretise` with N ≥ `min_segments` (an open edge needs 2 when another
/// edge joins the same corners, or both would be the same chord; 3 when it
/// starts and ends at one corner).
pub fn discretise_at_least(
    edge: &ModelEdge,
    nodes: &[Point],
    size: &dyn SizeField,
    min_segments: usize,
) -> Discretisation {
    let mut poly: Vec<Point> = edge.vertices.iter().map(|&v| nodes[v as usize]).collect();
    if edge.closed {
        poly.push(poly[0]);
    }
    let mut cum = vec![0.0];
    for w in poly.windows(2) {
        let m = [0, 1, 2].map(|k| (w[0][k] + w[1][k]) / 2.0);
        let inv = (1.0 / size.size(w[0]) + 4.0 / size.size(m) + 1.0 / size.size(w[1])) / 6.0;
        cum.push(cum.last().unwrap() + dist(w[0], w[1]) * inv);
    }
    let total = *cum.last().unwrap();
    let min = if edge.closed { 3 } else { min_segments };
    let n = (total.round() as usize).max(min);
    let mut points = Vec::with_capacity(n + 1);
    let mut location = Vec::with_capacity(n + 1);
    let mut seg = 0usize;
    let last = if edge.closed { n } else { n + 1 };
    for k in 0..last {
        let target = total * k as f64 / n as f64;
        while seg + 1 < cum.len() - 1 && cum[seg + 1] < target {
            seg += 1;
        }
        let span = cum[seg + 1] - cum[seg];
        let t = if k == 0 {
            0.0
        } else if !edge.closed && k == n {
            1.0
        } else if span > 0.0 {
            ((target - cum[seg]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (poly[seg], poly[seg + 1]);
        points.push([0, 1, 2].map(|c| a[c] + t * (b[c] - a[c])));
        location.push((seg, t));
    }
    Discretisation {
        points,
        location,
        segments: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::remesh::charts::atlas::{build_atlas, AtlasOptions};
    use crate::remesh::size::Uniform;

    #[test]
    fn two_sphere_charts_share_one_closed_interface() {
        let s = shapes::icosphere(1.0, 3);
        let a = build_atlas(&s.nodes, &s.triangles, AtlasOptions::default()).unwrap();
        assert_eq!(a.charts.len(), 2);
        let edges = model_edges(&s.triangles, &a.chart_of);
        assert_eq!(edges.len(), 1, "{edges:?}");
        let e = &edges[0];
        assert!(e.closed);
        assert_eq!(e.charts, (0, Some(1)));
        // the interface is the boundary loop of both charts
        for c in &a.charts {
            let topo = EdgeTopology::build(&c.local.tris);
            assert_eq!(topo.boundary_edges().count(), e.vertices.len());
        }
        let length: f64 = (0..e.vertices.len())
            .map(|i| {
                dist(
                    s.nodes[e.vertices[i] as usize],
                    s.nodes[e.vertices[(i + 1) % e.vertices.len()] as usize],
                )
            })
            .sum();
        let d = discretise(e, &s.nodes, &Uniform(0.1));
        assert_eq!(d.segments, (length / 0.1).round() as usize);
        assert_eq!(d.points.len(), d.segments);
        // equal spacing along the polyline: consecutive points about δ apart (chords)
        for i in 0..d.points.len() {
            let c = dist(d.points[i], d.points[(i + 1) % d.points.len()]);
            assert!(
                c <= length / d.segments as f64 + 1e-12 && c > 0.5 * length / d.segments as f64,
                "{c}"
            );
        }
    }

    #[test]
    fn corners_split_interfaces_and_boundaries() {
        // an open cylinder cut into several charts: the boundary circles are cut where interfaces meet them
        let s = shapes::open_cylinder(1.0, 16.0, 24, 64);
        let a = build_atlas(&s.nodes, &s.triangles, AtlasOptions::default()).unwrap();
        let edges = model_edges(&s.triangles, &a.chart_of);
        // every chart-boundary mesh edge is in exactly one model edge
        let topo = EdgeTopology::build(&s.triangles);
        let feature = (0..topo.edges.len())
            .filter(|&e| match topo.tris_of(e) {
                [_] => true,
                [x, y] => a.chart_of[*x as usize] != a.chart_of[*y as usize],
                _ => false,
            })
            .count();
        let counted: usize = edges
            .iter()
            .map(|e| {
                if e.closed {
                    e.vertices.len()
                } else {
                    e.vertices.len() - 1
                }
            })
            .sum();
        assert_eq!(counted, feature);
        assert!(
            edges.iter().any(|e| e.charts.1.is_none()),
            "boundary pieces are model edges too"
        );
        // open edges end at corners shared with other model edges
        for e in edges.iter().filter(|e| !e.closed) {
            for end in [e.vertices[0], *e.vertices.last().unwrap()] {
                let others = edges.iter().filter(|o| o.vertices.contains(&end)).count();
                assert!(
                    others >= 2,
                    "corner {end} is the end of only one model edge"
                );
            }
        }
    }

    #[test]
    fn discretisation_follows_the_size_field() {
        // a straight polyline of length 10 where δ grows from 0.1 to 1.1: N = ∫ dx/δ = 10 ln(11) ≈ 23.98
        struct Linear;
        impl SizeField for Linear {
            fn size(&self, p: Point) -> f64 {
                0.1 + p[0] / 10.0
            }
        }
        let nodes: Vec<Point> = (0..=100).map(|i| [i as f64 / 10.0, 0.0, 0.0]).collect();
        let e = ModelEdge {
            charts: (0, None),
            vertices: (0..=100).collect(),
            closed: false,
        };
        let d = discretise(&e, &nodes, &Linear);
        assert_eq!(d.segments, 24);
        assert_eq!(d.points[0], [0.0, 0.0, 0.0]);
        assert_eq!(*d.points.last().unwrap(), [10.0, 0.0, 0.0]);
        // spacing grows with δ: each segment about δ at its middle
        for w in d.points.windows(2) {
            let mid = (w[0][0] + w[1][0]) / 2.0;
            let ratio = (w[1][0] - w[0][0]) / (0.1 + mid / 10.0);
            assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
        }
    }
}
