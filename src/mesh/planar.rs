//! Connecting a chart's points in the (u,v) plane (step 5 of the paper).
//!
//! Input: the chart's points with their (u,v) coordinates (the discretised
//! lines, fixed, and the interior samples) and the line segments as
//! constraints. spade builds the constrained Delaunay triangulation without
//! adding points; faces are kept when an odd number of constraints separate
//! them from the outside, which handles charts with holes. Because the map is
//! one-to-one, a triangulation of the (u,v) polygon is a triangulation of the
//! chart, and the points already sit on the 3-D surface.

use spade::{ConstrainedDelaunayTriangulation, HasPosition, Point2, Triangulation};
use std::collections::VecDeque;

use crate::mesh::topology::{component_topology, EdgeTopology};

/// The points of one chart, in its (u,v) plane.
#[derive(Debug, Clone, Default)]
pub struct ChartPoints {
    /// Output node ids.
    pub ids: Vec<u32>,
    pub uv: Vec<[f64; 2]>,
    /// Constraint segments, as indices into `ids`.
    pub segments: Vec<[usize; 2]>,
}

struct Vertex {
    pos: Point2<f64>,
    id: u32,
}

impl HasPosition for Vertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.pos
    }
}

/// Why a chart could not be triangulated.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanarError {
    /// Line segments cross in (u,v): the chords of a model edge cut a corner
    /// of the mapped boundary. Discretising the lines more finely cures it.
    Crossing(usize),
    /// The triangles do not have the chart's topology: the image of a small
    /// hole lies outside the chords of the outer loop (an annulus a fraction
    /// of δ round, whose loops got three points each), so the hole is filled
    /// and the ring between the loops is lost. Finer lines cure it, as they
    /// cure crossings: at every input node the polygon is the chart's own.
    Topology {
        expected: String,
        got: String,
    },
    Other(String),
}

impl std::fmt::Display for PlanarError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanarError::Crossing(n) => write!(
                f,
                "{n} line segment(s) cross in (u,v): the chart's boundary is folded in the map"
            ),
            PlanarError::Topology { expected, got } => write!(
                f,
                "its (u,v) triangulation has {got}, the chart {expected}: a hole of the chart falls outside the chords of its outer loop"
            ),
            PlanarError::Other(s) => f.write_str(s),
        }
    }
}

/// Signed area of a triangle in the (u, v) plane (positive counter-clockwise).
pub fn uv_area(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
}

/// Triangulate the chart. `sign` is the orientation (±1) that the chart's
/// input triangles have in (u,v); output triangles get it too, so they keep the
/// input's 3-D orientation. Returns the triangles (output ids) and the ids of
/// points that fell outside the chart's polygon (they are simply not used).
pub fn triangulate(
    points: &ChartPoints,
    sign: f64,
) -> Result<(Vec<[u32; 3]>, Vec<u32>), PlanarError> {
    // An interior point that lands exactly on another in a crowded part of
    // the map is left out (it is not needed); line points must all be there.
    let mut on_line = vec![false; points.ids.len()];
    for s in &points.segments {
        on_line[s[0]] = true;
        on_line[s[1]] = true;
    }
    let mut seen: std::collections::HashSet<[u64; 2]> = Default::default();
    let mut keep = vec![true; points.ids.len()];
    for (i, uv) in points.uv.iter().enumerate() {
        if on_line[i] {
            seen.insert(uv.map(f64::to_bits));
        }
    }
    let mut dropped = Vec::new();
    for (i, uv) in points.uv.iter().enumerate() {
        if !on_line[i] && !seen.insert(uv.map(f64::to_bits)) {
            keep[i] = false;
            dropped.push(points.ids[i]);
        }
    }
    let mut new_index = vec![usize::MAX; points.ids.len()];
    let mut verts: Vec<Vertex> = Vec::with_capacity(points.ids.len());
    for (i, (&id, &[u, v])) in points.ids.iter().zip(&points.uv).enumerate() {
        if keep[i] {
            new_index[i] = verts.len();
            verts.push(Vertex {
                pos: Point2::new(u, v),
                id,
            });
        }
    }
    let segments: Vec<[usize; 2]> = points
        .segments
        .iter()
        .map(|s| [new_index[s[0]], new_index[s[1]]])
        .collect();
    let n = verts.len();
    let mut conflicts = 0usize;
    let cdt =
        ConstrainedDelaunayTriangulation::<Vertex>::try_bulk_load_cdt(verts, segments, |_| {
            conflicts += 1
        })
        .map_err(|e| PlanarError::Other(format!("the (u,v) triangulation failed: {e:?}")))?;
    if cdt.num_vertices() != n {
        return Err(PlanarError::Other(format!(
            "{} point(s) coincide in (u,v): the map is too crowded there",
            n - cdt.num_vertices()
        )));
    }
    if conflicts > 0 {
        return Err(PlanarError::Crossing(conflicts));
    }
    // 0-1 BFS: depth = number of constraints crossed from the outside
    let nf = cdt.num_inner_faces() + 1;
    let mut depth = vec![usize::MAX; nf];
    let mut queue = VecDeque::new();
    for face in cdt.inner_faces() {
        for e in face.adjacent_edges() {
            if e.rev().face().is_outer() {
                let d = usize::from(e.is_constraint_edge());
                let i = face.fix().index();
                if d < depth[i] {
                    depth[i] = d;
                    if d == 0 {
                        queue.push_front(i);
                    } else {
                        queue.push_back(i);
                    }
                }
            }
        }
    }
    let handles: Vec<_> = cdt.inner_faces().map(|f| f.fix()).collect();
    let mut by_index = vec![None; nf];
    for h in &handles {
        by_index[h.index()] = Some(*h);
    }
    while let Some(i) = queue.pop_front() {
        let face = cdt.face(by_index[i].expect("inner face"));
        for e in face.adjacent_edges() {
            let Some(other) = e.rev().face().as_inner() else {
                continue;
            };
            let j = other.fix().index();
            let d = depth[i] + usize::from(e.is_constraint_edge());
            if d < depth[j] {
                depth[j] = d;
                if d == depth[i] {
                    queue.push_front(j);
                } else {
                    queue.push_back(j);
                }
            }
        }
    }
    let mut tris = Vec::new();
    let mut used = vec![false; n];
    for face in cdt.inner_faces() {
        if depth[face.fix().index()] % 2 == 1 {
            let [a, b, c] = face.vertices();
            let (pa, pb, pc) = (a.position(), b.position(), c.position());
            let area = uv_area([pa.x, pa.y], [pb.x, pb.y], [pc.x, pc.y]);
            let (ia, ib, ic) = (a.data().id, b.data().id, c.data().id);
            for v in [a, b, c] {
                used[v.fix().index()] = true;
            }
            tris.push(if area * sign >= 0.0 {
                [ia, ib, ic]
            } else {
                [ia, ic, ib]
            });
        }
    }
    let mut unused: Vec<u32> = cdt
        .vertices()
        .filter(|v| !used[v.fix().index()])
        .map(|v| v.data().id)
        .collect();
    unused.extend(dropped);
    Ok((tris, unused))
}

/// A chart's (u,v) triangles must make what the chart is: one piece, of
/// its genus, with as many boundary loops (checked by the caller after
/// `triangulate`). Where a hole's image falls
/// outside the outer loop's chords, spade's triangulation is valid but fills
/// the hole and drops the ring around it: a tunnel a few voxels wide is
/// closed over, and the stitched mesh loses the input's genus.
pub fn has_topology(tris: &[[u32; 3]], genus: f64, loops: usize) -> Result<(), PlanarError> {
    let describe = |parts: &[(f64, usize)]| {
        parts
            .iter()
            .map(|(g, b)| format!("genus {g} with {b} boundary loop(s)"))
            .collect::<Vec<_>>()
            .join(" and ")
    };
    let got: Vec<(f64, usize)> = component_topology(tris, &EdgeTopology::build(tris))
        .iter()
        .map(|c| (c.genus, c.boundary_loops))
        .collect();
    let expected = [(genus, loops)];
    if got == expected {
        return Ok(());
    }
    Err(PlanarError::Topology {
        expected: describe(&expected),
        got: describe(&got),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_with_hole() -> ChartPoints {
        // outer square 0..4, inner square 1..3, one interior point between them
        let uv = vec![
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 4.0],
            [0.0, 4.0],
            [1.0, 1.0],
            [3.0, 1.0],
            [3.0, 3.0],
            [1.0, 3.0],
            [0.5, 2.0],
            [2.0, 2.0], // inside the hole: must be dropped
        ];
        let segments = vec![
            [0, 1],
            [1, 2],
            [2, 3],
            [3, 0],
            [4, 5],
            [5, 6],
            [6, 7],
            [7, 4],
        ];
        ChartPoints {
            ids: (100..110).collect(),
            uv,
            segments,
        }
    }

    #[test]
    fn holes_are_left_empty_and_area_is_exact() {
        let pts = square_with_hole();
        let (tris, unused) = triangulate(&pts, 1.0).unwrap();
        assert_eq!(unused, vec![109]);
        let area: f64 = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| pts.uv[(i - 100) as usize]);
                uv_area(a, b, c)
            })
            .sum();
        assert!((area - 12.0).abs() < 1e-12, "{area}");
        // orientation: every triangle positive
        assert!(tris.iter().all(|t| {
            let [a, b, c] = t.map(|i| pts.uv[(i - 100) as usize]);
            uv_area(a, b, c) > 0.0
        }));
        let (neg, _) = triangulate(&pts, -1.0).unwrap();
        assert!(neg.iter().all(|t| {
            let [a, b, c] = t.map(|i| pts.uv[(i - 100) as usize]);
            uv_area(a, b, c) < 0.0
        }));
    }

    #[test]
    fn a_coincident_interior_point_is_left_out() {
        let mut pts = square_with_hole();
        pts.uv[9] = pts.uv[8];
        let (tris, unused) = triangulate(&pts, 1.0).unwrap();
        assert_eq!(unused, vec![109]);
        assert!(tris.iter().flatten().all(|&v| v != 109));
    }

    #[test]
    fn coincident_line_points_are_an_error() {
        let mut pts = square_with_hole();
        pts.uv[4] = pts.uv[0];
        let e = triangulate(&pts, 1.0).unwrap_err();
        assert!(e.to_string().contains("coincide"), "{e}");
    }

    #[test]
    fn crossing_segments_are_reported_as_such() {
        let mut pts = square_with_hole();
        pts.segments.push([8, 1]); // from (0.5, 2) to (4, 0): cuts the hole
        assert!(matches!(
            triangulate(&pts, 1.0),
            Err(PlanarError::Crossing(_))
        ));
    }

    /// An annulus whose loops got three points each: the outer loop's
    /// points on the unit circle, the hole's image near the circle, below
    /// the chord from 210° to 330° (y = −0.5). spade triangulates it without
    /// complaint but fills the hole and drops the ring: two triangles, two
    /// disks. With six outer points (the lowest chord at y = −0.87) the hole
    /// is inside and the annulus is whole.
    #[test]
    fn a_hole_outside_the_outer_chords_is_a_topology_error() {
        let annulus = |outer: usize| {
            let mut uv: Vec<[f64; 2]> = (0..outer)
                .map(|k| {
                    let a = (90.0 + 360.0 * k as f64 / outer as f64).to_radians();
                    [a.cos(), a.sin()]
                })
                .collect();
            uv.extend([[-0.05, -0.75], [0.05, -0.75], [0.0, -0.7]]);
            let mut segments: Vec<[usize; 2]> = (0..outer).map(|k| [k, (k + 1) % outer]).collect();
            // the hole runs the other way round
            segments.extend([
                [outer, outer + 2],
                [outer + 2, outer + 1],
                [outer + 1, outer],
            ]);
            ChartPoints {
                ids: (0..uv.len() as u32).collect(),
                uv,
                segments,
            }
        };
        let (tris, _) = triangulate(&annulus(3), 1.0).unwrap();
        assert_eq!(tris.len(), 2);
        let e = has_topology(&tris, 0.0, 2).unwrap_err();
        assert!(matches!(e, PlanarError::Topology { .. }), "{e}");
        assert!(
            e.to_string()
                .contains("genus 0 with 1 boundary loop(s) and genus 0 with 1 boundary loop(s)"),
            "{e}"
        );
        let (tris, _) = triangulate(&annulus(6), 1.0).unwrap();
        has_topology(&tris, 0.0, 2).unwrap();
        // a disk is not an annulus
        assert!(has_topology(&tris, 0.0, 1).is_err());
    }
}
