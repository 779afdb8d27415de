//! Self-intersections of a triangle mesh: pairs of faces that cross each
//! other away from the vertices they share.
//!
//! Input: points and triangles (and which triangles to skip, for a mesh
//! being edited). Output: the crossing pairs (i, j), i < j. Two faces that
//! share no vertex cross when an edge of one passes through the inside of
//! the other; two that share one vertex cross when the edge opposite it in
//! one passes through the other; faces sharing an edge are left to the
//! orientation checks of whoever edits the mesh (they fold rather than
//! cross). Coplanar overlaps are not reported: segmentation surfaces have
//! none, and the remesher's faces lie on a curved input.

use rayon::prelude::*;

use crate::mesh::grid::{bin_triangles, cell_key, cell_size, triangle_bounds};
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dot, norm, sub};

/// Whether segment pq passes through the inside of triangle abc (ends and
/// the triangle's border excluded, with a relative tolerance).
fn segment_crosses(p: Point, q: Point, a: Point, b: Point, c: Point) -> bool {
    const EPS: f64 = 1e-9;
    let dir = sub(q, p);
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let h = cross(dir, e2);
    let det = dot(e1, h);
    if det.abs() <= 1e-12 * norm(e1) * norm(e2) * norm(dir) {
        return false; // parallel (or coplanar): not a crossing here
    }
    let inv = 1.0 / det;
    let s = sub(p, a);
    let u = dot(s, h) * inv;
    if u <= EPS || u >= 1.0 - EPS {
        return false;
    }
    let qv = cross(s, e1);
    let v = dot(dir, qv) * inv;
    if v <= EPS || u + v >= 1.0 - EPS {
        return false;
    }
    let t = dot(e2, qv) * inv;
    t > EPS && t < 1.0 - EPS
}

/// Whether faces s and t (vertex indices into `points`) cross.
pub fn faces_cross(points: &[Point], s: [u32; 3], t: [u32; 3]) -> bool {
    let shared: Vec<u32> = s.iter().copied().filter(|v| t.contains(v)).collect();
    let at = |v: u32| points[v as usize];
    let edges = |f: [u32; 3]| [0, 1, 2].map(|k| [f[k], f[(k + 1) % 3]]);
    let crosses = |edge: [u32; 2], f: [u32; 3]| {
        let [a, b, c] = f.map(at);
        segment_crosses(at(edge[0]), at(edge[1]), a, b, c)
    };
    match shared.len() {
        0 => {
            edges(s).into_iter().any(|e| crosses(e, t))
                || edges(t).into_iter().any(|e| crosses(e, s))
        }
        1 => {
            let opposite = |f: [u32; 3]| {
                edges(f)
                    .into_iter()
                    .find(|e| !e.contains(&shared[0]))
                    .expect("a face has an edge without a given corner")
            };
            crosses(opposite(s), t) || crosses(opposite(t), s)
        }
        _ => false,
    }
}

/// Every pair of crossing faces (i < j), skipping faces where `skip(i)`.
pub fn crossing_pairs(
    points: &[Point],
    tris: &[[u32; 3]],
    skip: impl Fn(usize) -> bool + Sync,
) -> Vec<(u32, u32)> {
    let live: Vec<u32> = (0..tris.len() as u32)
        .filter(|&i| !skip(i as usize))
        .collect();
    if live.len() < 2 {
        return Vec::new();
    }
    let live_tris: Vec<[u32; 3]> = live.iter().map(|&i| tris[i as usize]).collect();
    // cells of about twice the mean edge: a face meets a few dozen others
    let cell = cell_size(points, &live_tris, f64::MIN_POSITIVE);
    let grid = bin_triangles(points, &live_tris, cell);

    let (live, live_tris) = (&live, &live_tris);
    let bounds = |i: usize| triangle_bounds(points, live_tris[i]);
    let mut pairs: Vec<(u32, u32)> = (0..live_tris.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            let (lo, hi) = bounds(i);
            let (klo, khi) = (cell_key(lo, cell), cell_key(hi, cell));
            let mut seen: Vec<u32> = Vec::new();
            for x in klo[0]..=khi[0] {
                for y in klo[1]..=khi[1] {
                    for z in klo[2]..=khi[2] {
                        if let Some(list) = grid.get(&[x, y, z]) {
                            seen.extend(list.iter().copied().filter(|&j| j as usize > i));
                        }
                    }
                }
            }
            seen.sort_unstable();
            seen.dedup();
            seen.into_iter()
                .filter(move |&j| {
                    let (l2, h2) = bounds(j as usize);
                    (0..3).all(|k| l2[k] <= hi[k] && lo[k] <= h2[k])
                        && faces_cross(points, live_tris[i], live_tris[j as usize])
                })
                .map(move |j| (live[i], live[j as usize]))
                .collect::<Vec<_>>()
        })
        .collect();
    pairs.sort_unstable();
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn a_closed_sphere_does_not_cross_itself() {
        let s = shapes::icosphere(1.0, 3);
        assert!(crossing_pairs(&s.nodes, &s.triangles, |_| false).is_empty());
    }

    #[test]
    fn two_faces_through_each_other_cross_and_apart_do_not() {
        let points = vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            // a vertical face piercing the first one
            [0.5, 0.5, -1.0],
            [0.5, 0.5, 1.0],
            [1.5, -1.0, 0.0],
            // the same face lifted clear of it
            [0.5, 0.5, 0.5],
            [0.5, 0.5, 2.0],
            [1.5, -1.0, 0.5],
        ];
        let tris = vec![[0, 1, 2], [3, 4, 5], [6, 7, 8]];
        assert_eq!(crossing_pairs(&points, &tris, |_| false), vec![(0, 1)]);
        assert!(crossing_pairs(&points, &tris, |i| i == 1).is_empty());
    }

    #[test]
    fn faces_sharing_a_corner_cross_only_through_the_opposite_edge() {
        let points = vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            // from the shared corner 0, folded down through face 0
            [0.5, 0.5, -1.0],
            [0.5, 0.5, 1.0],
            // from corner 0, leaning away from face 0
            [-1.0, 0.0, 1.0],
            [-1.0, 1.0, 1.0],
        ];
        let tris = vec![[0, 1, 2], [0, 3, 4], [0, 5, 6]];
        assert_eq!(crossing_pairs(&points, &tris, |_| false), vec![(0, 1)]);
    }
}
