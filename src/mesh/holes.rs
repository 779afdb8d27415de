//! Small holes of a surface filled: the defect of segmentation exports
//! (a triangle or a few missing, where a marching-cubes cell or an
//! export's repair dropped them) that turns a closed organ into an open
//! one with dozens of tiny boundary loops.
//!
//! Rule: a boundary loop is a hole to fill when the cap over it
//! (`mesh::cap`, its interior points at the rim's own edge length) lies
//! within `reach` of the loop everywhere: every cap node, edge midpoint
//! and triangle centroid (and the loop has at most `MAX_HOLE_POINTS`
//! points). With `reach` the Hausdorff target, the filled
//! surface stays within the target of the input by construction, and an
//! opening of a vessel (far larger than the target) is never closed.
//!
//! Input: points and triangles (consistently oriented), `reach`. Output:
//! the caps' new points appended, their triangles appended with the
//! surface's orientation, and one record per hole filled.

use super::cap::mesh_cap;
use super::nearest::closest_on_triangle;
use super::topology::{boundary_loops, EdgeTopology};
use super::vec3::{dist, Point};

/// Loops of more points than this are never filled.
pub const MAX_HOLE_POINTS: usize = 256;

/// One hole filled.
#[derive(Debug, Clone, PartialEq)]
pub struct FilledHole {
    /// The centroid of the loop's points.
    pub centre: Point,
    /// The loop's length.
    pub perimeter: f64,
    /// The largest distance of the cap from the loop.
    pub depth: f64,
    /// Triangles of the cap.
    pub triangles: usize,
}

/// The boundary loops of `tris` whose caps stay within `reach` of them
/// (see the module's doc); `all_or_none` fills them only when every loop
/// qualifies (a closed surface with defects, not an open one).
pub fn holes_to_fill(
    points: &[Point],
    tris: &[[u32; 3]],
    reach: f64,
    all_or_none: bool,
) -> Vec<(Vec<u32>, super::cap::Cap, f64)> {
    let topo = EdgeTopology::build(tris);
    let loops = boundary_loops(tris, &topo);
    let mut caps = Vec::new();
    for ring in loops {
        let rim: Vec<Point> = ring.iter().map(|&v| points[v as usize]).collect();
        // (a loop of more points is an opening, not a defect, and its cap
        // would cost more than the check is worth)
        let small = (3..=MAX_HOLE_POINTS).contains(&rim.len());
        let cap = small
            .then(|| {
                let spacing = perimeter(&rim) / rim.len() as f64;
                mesh_cap(&rim, &|_| spacing).ok()
            })
            .flatten();
        let depth = cap.as_ref().map(|c| cap_depth(&rim, c));
        match (cap, depth) {
            (Some(cap), Some(depth)) if depth <= reach => caps.push((ring, cap, depth)),
            _ if all_or_none => return Vec::new(),
            _ => {}
        }
    }
    caps
}

/// Fill the holes `holes_to_fill` finds: new points appended to `points`,
/// cap triangles to `tris`. One record per hole, in loop order.
pub fn fill_small_holes(
    points: &mut Vec<Point>,
    tris: &mut Vec<[u32; 3]>,
    reach: f64,
    all_or_none: bool,
) -> Vec<FilledHole> {
    let caps = holes_to_fill(points, tris, reach, all_or_none);
    let mut filled = Vec::with_capacity(caps.len());
    for (ring, cap, depth) in caps {
        let first = points.len() as u32;
        points.extend_from_slice(&cap.interior);
        let n = ring.len() as u32;
        let node = |i: u32| {
            if i < n {
                ring[i as usize]
            } else {
                first + i - n
            }
        };
        tris.extend(cap.triangles.iter().map(|t| t.map(node)));
        let centre = ring.iter().fold([0.0; 3], |c, &v| {
            let p = points[v as usize];
            [c[0] + p[0], c[1] + p[1], c[2] + p[2]]
        });
        let rim: Vec<Point> = ring.iter().map(|&v| points[v as usize]).collect();
        filled.push(FilledHole {
            centre: centre.map(|x| x / n as f64),
            perimeter: perimeter(&rim),
            depth,
            triangles: cap.triangles.len(),
        });
    }
    filled
}

/// The length of the closed loop `rim`.
fn perimeter(rim: &[Point]) -> f64 {
    (0..rim.len())
        .map(|i| dist(rim[i], rim[(i + 1) % rim.len()]))
        .sum()
}

/// The largest distance from the loop `rim` of the cap's nodes, edge
/// midpoints and triangle centroids (the rim as it is, not flattened).
fn cap_depth(rim: &[Point], cap: &super::cap::Cap) -> f64 {
    let n = rim.len();
    let at = |i: u32| {
        let i = i as usize;
        if i < n {
            rim[i]
        } else {
            cap.interior[i - n]
        }
    };
    let to_rim = |p: Point| {
        (0..n)
            .map(|i| {
                let (a, b) = (rim[i], rim[(i + 1) % n]);
                // a segment is a triangle with a repeated corner
                dist(p, closest_on_triangle(p, a, b, b))
            })
            .fold(f64::INFINITY, f64::min)
    };
    let mut depth = 0.0f64;
    for t in &cap.triangles {
        let [a, b, c] = t.map(at);
        let points = [
            [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0),
            [0, 1, 2].map(|k| (a[k] + b[k]) / 2.0),
            [0, 1, 2].map(|k| (b[k] + c[k]) / 2.0),
            [0, 1, 2].map(|k| (c[k] + a[k]) / 2.0),
        ];
        for p in points {
            depth = depth.max(to_rim(p));
        }
    }
    for &p in &cap.interior {
        depth = depth.max(to_rim(p));
    }
    depth
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::mesh::topology::component_topology;

    /// An icosphere with `holes` triangles taken out, far apart.
    fn holey_sphere(holes: usize) -> shapes::Shape {
        let mut s = shapes::icosphere(1.0, 4);
        let step = s.triangles.len() / holes;
        let mut k = 0;
        s.triangles.retain(|_| {
            k += 1;
            (k - 1) % step != 0 || (k - 1) / step >= holes
        });
        s
    }

    fn loops_and_genus(points: &[Point], tris: &[[u32; 3]]) -> (usize, f64) {
        let topo = EdgeTopology::build(tris);
        let c = component_topology(tris, &topo);
        assert!(
            points.len()
                >= tris
                    .iter()
                    .flatten()
                    .map(|&v| v as usize + 1)
                    .max()
                    .unwrap()
        );
        (
            c.iter().map(|c| c.boundary_loops).sum(),
            c.iter().map(|c| c.genus).sum(),
        )
    }

    #[test]
    fn one_triangle_holes_are_closed_and_the_sphere_is_a_sphere_again() {
        let s = holey_sphere(12);
        let (mut points, mut tris) = (s.nodes.clone(), s.triangles.clone());
        assert_eq!(loops_and_genus(&points, &tris), (12, 0.0));
        // icosphere level 4: edges about 0.08; a one-triangle hole's cap
        // is that triangle, at most about 0.023 from its rim
        let filled = fill_small_holes(&mut points, &mut tris, 0.05, true);
        assert_eq!(filled.len(), 12);
        assert_eq!(loops_and_genus(&points, &tris), (0, 0.0));
        assert!(filled.iter().all(|h| h.triangles == 1 && h.depth < 0.03));
        // the caps run with the surface: every edge has two faces, in
        // opposite directions
        let topo = EdgeTopology::build(&tris);
        assert_eq!(topo.non_manifold_edges().count(), 0);
        assert_eq!(
            crate::mesh::topology::inconsistent_edges(&tris, &topo),
            0,
            "caps oriented against the surface"
        );
    }

    #[test]
    fn a_hole_wider_than_the_reach_stays_open() {
        let s = holey_sphere(12);
        let (mut points, mut tris) = (s.nodes.clone(), s.triangles.clone());
        assert!(fill_small_holes(&mut points, &mut tris, 0.005, false).is_empty());
        assert_eq!(tris.len(), s.triangles.len());
    }

    #[test]
    fn an_open_tube_keeps_its_ends_and_with_all_or_none_its_small_hole_too() {
        let mut s = shapes::open_cylinder(1.0, 4.0, 32, 16);
        let n = s.triangles.len();
        s.triangles.remove(n / 2);
        let count = |tris: &[[u32; 3]]| loops_and_genus(&s.nodes, tris).0;
        assert_eq!(count(&s.triangles), 3);
        let (mut points, mut tris) = (s.nodes.clone(), s.triangles.clone());
        assert!(fill_small_holes(&mut points, &mut tris, 0.3, true).is_empty());
        let filled = fill_small_holes(&mut points, &mut tris, 0.3, false);
        assert_eq!(filled.len(), 1, "the one-triangle hole, not the ends");
        assert_eq!(loops_and_genus(&points, &tris).0, 2);
    }
}
