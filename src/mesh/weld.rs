//! Vertex welding of a triangle soup: corners closer than an absolute tolerance
//! become one node. Deterministic (the first corner seen is the representative).
//!
//! An STL repeats every vertex once per triangle around it, bit for bit, so
//! the corners are first made unique by a parallel sort of their bits
//! (O(n log n)); only the distinct points (a sixth of the corners on a
//! closed surface) are then welded within the tolerance, over the same
//! points sorted by grid cell.

use rayon::prelude::*;

use crate::mesh::vec3::Point;

/// Result of welding: the unique nodes and, for every input corner, its node index.
pub struct Welded {
    pub nodes: Vec<Point>,
    pub corner_to_node: Vec<u32>,
}

/// Bounding-box diagonal of a point set (0 for fewer than two distinct points).
pub fn bbox_diagonal<'a>(points: impl Iterator<Item = &'a Point>) -> f64 {
    let mut points = points.peekable();
    if points.peek().is_none() {
        return 0.0;
    }
    let (lo, hi) = super::vec3::bounds(points.copied());
    ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt()
}

/// The weld tolerance of a triangle soup (corners in threes): `relative` ×
/// the bounding-box diagonal (Gmsh's `Geometry.Tolerance`), but never more
/// than 1/1000 of the median edge length, so that one stray vertex far away
/// (which inflates the diagonal) cannot weld the corners of ordinary triangles.
pub fn soup_tolerance(corners: &[Point], relative: f64) -> f64 {
    let by_diagonal = relative * bbox_diagonal(corners.iter());
    // a strided sample of at most ~100k edges is enough for a median
    let tris = corners.len() / 3;
    let stride = (tris / 100_000).max(1);
    let mut lengths: Vec<f64> = (0..tris)
        .step_by(stride)
        .flat_map(|t| {
            let c = &corners[3 * t..3 * t + 3];
            (0..3)
                .map(move |k| crate::mesh::vec3::norm(crate::mesh::vec3::sub(c[k], c[(k + 1) % 3])))
        })
        .filter(|l| l.is_finite() && *l > 0.0)
        .collect();
    if lengths.is_empty() {
        return by_diagonal;
    }
    let mid = lengths.len() / 2;
    let (_, median, _) = lengths.select_nth_unstable_by(mid, f64::total_cmp);
    by_diagonal.min(1e-3 * *median)
}

/// Weld `corners` within distance `tol` (absolute). `tol == 0` merges only equal
/// coordinates (with -0.0 equal to 0.0).
pub fn weld(corners: &[Point], tol: f64) -> Welded {
    let (distinct, corner_to_distinct) = distinct_points(corners);
    if tol <= 0.0 || !tol.is_finite() {
        return Welded {
            nodes: distinct,
            corner_to_node: corner_to_distinct,
        };
    }
    let distinct_to_node = weld_within(&distinct, tol);
    Welded {
        nodes: distinct_to_node.nodes,
        corner_to_node: corner_to_distinct
            .iter()
            .map(|&d| distinct_to_node.corner_to_node[d as usize])
            .collect(),
    }
}

/// The distinct points of `corners` (bit for bit, -0.0 as 0.0), in the order
/// they first appear, and each corner's index among them.
fn distinct_points(corners: &[Point]) -> (Vec<Point>, Vec<u32>) {
    // + 0.0 turns -0.0 into 0.0
    let mut keyed: Vec<([u64; 3], u32)> = corners
        .par_iter()
        .enumerate()
        .map(|(c, p)| (p.map(|x| (x + 0.0).to_bits()), c as u32))
        .collect();
    keyed.par_sort_unstable();
    // each corner's first equal corner
    let mut first = vec![0u32; corners.len()];
    for group in keyed.chunk_by(|a, b| a.0 == b.0) {
        let head = group[0].1;
        for &(_, c) in group {
            first[c as usize] = head;
        }
    }
    let mut points = Vec::new();
    let mut index = vec![0u32; corners.len()];
    for c in 0..corners.len() {
        let f = first[c] as usize;
        index[c] = if f == c {
            points.push(corners[c].map(|x| x + 0.0));
            (points.len() - 1) as u32
        } else {
            index[f]
        };
    }
    (points, index)
}

/// Weld distinct points within `tol` (> 0): each point, in order, takes the
/// first earlier node within `tol`, or becomes a node. The points are sorted
/// once by cell (cells much larger than the tolerance, each cell's points in
/// order), so a point finds its own cell's points by its rank, and looks
/// into a neighbouring cell (by binary search over the cells) only along the
/// axes where it lies within `tol` of a cell face.
pub(crate) fn weld_within(points: &[Point], tol: f64) -> Welded {
    let cell = 64.0 * tol;
    let tol2 = tol * tol;
    let key_of = |p: &Point| p.map(|x| (x / cell).floor() as i64);
    let mut by_cell: Vec<([i64; 3], u32)> = points
        .par_iter()
        .enumerate()
        .map(|(i, p)| (key_of(p), i as u32))
        .collect();
    by_cell.par_sort_unstable();
    // cells[c] = (key, first rank); cell_of[i] = the cell of point i
    let mut cells: Vec<([i64; 3], u32)> = Vec::new();
    let mut cell_of = vec![0u32; points.len()];
    for (rank, &(key, i)) in by_cell.iter().enumerate() {
        if cells.last().is_none_or(|c| c.0 != key) {
            cells.push((key, rank as u32));
        }
        cell_of[i as usize] = (cells.len() - 1) as u32;
    }
    let members = |c: usize| {
        let end = cells.get(c + 1).map_or(by_cell.len(), |n| n.1 as usize);
        &by_cell[cells[c].1 as usize..end]
    };
    let mut nodes: Vec<Point> = Vec::new();
    let mut node_of = vec![u32::MAX; points.len()];
    let mut corner_to_node = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let f = p.map(|x| x / cell);
        let key = f.map(|x| x.floor() as i64);
        let mut lo = [0i64; 3];
        let mut hi = [0i64; 3];
        for k in 0..3 {
            let frac = (f[k] - f[k].floor()) * cell;
            if frac <= tol {
                lo[k] = -1;
            }
            if cell - frac <= tol {
                hi[k] = 1;
            }
        }
        let mut found = None;
        'search: for dx in lo[0]..=hi[0] {
            for dy in lo[1]..=hi[1] {
                for dz in lo[2]..=hi[2] {
                    let c = if (dx, dy, dz) == (0, 0, 0) {
                        cell_of[i] as usize
                    } else {
                        let k = [key[0] + dx, key[1] + dy, key[2] + dz];
                        match cells.binary_search_by(|c| c.0.cmp(&k)) {
                            Ok(c) => c,
                            Err(_) => continue,
                        }
                    };
                    // the cell's earlier points, in order; only nodes count
                    for &(_, q) in members(c) {
                        if q as usize >= i {
                            break;
                        }
                        let id = node_of[q as usize];
                        if id == u32::MAX {
                            continue;
                        }
                        let n = nodes[id as usize];
                        let d2 =
                            (p[0] - n[0]).powi(2) + (p[1] - n[1]).powi(2) + (p[2] - n[2]).powi(2);
                        if d2 <= tol2 {
                            found = Some(id);
                            break 'search;
                        }
                    }
                }
            }
        }
        let id = found.unwrap_or_else(|| {
            nodes.push(*p);
            node_of[i] = (nodes.len() - 1) as u32;
            node_of[i]
        });
        corner_to_node.push(id);
    }
    Welded {
        nodes,
        corner_to_node,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jitter_below_tolerance_welds_above_does_not() {
        let pts = vec![
            [0.0, 0.0, 0.0],
            [1e-9, -1e-9, 0.0],
            [1.0, 1.0, 1.0],
            [1.0 + 1e-6, 1.0, 1.0],
        ];
        let w = weld(&pts, 1e-8);
        assert_eq!(w.nodes.len(), 3);
        assert_eq!(w.corner_to_node, vec![0, 0, 1, 2]);
    }

    #[test]
    fn negative_zero_equals_zero() {
        let pts = vec![[0.0, -0.0, 0.0], [-0.0, 0.0, -0.0]];
        assert_eq!(weld(&pts, 0.0).nodes.len(), 1);
        assert_eq!(weld(&pts, 1e-8).nodes.len(), 1);
    }

    /// A point joins the first earlier node within the tolerance, not a
    /// point that joined one: in a chain 0.9 apart at tolerance 1 the
    /// third point is 1.8 from the first node and becomes a node; the
    /// fourth joins the first node it meets in order, though both are near.
    #[test]
    fn points_join_the_first_earlier_node_within_the_tolerance() {
        let pts = vec![
            [0.0, 0.0, 0.0],
            [0.9, 0.0, 0.0],
            [1.8, 0.0, 0.0],
            [0.95, 0.0, 0.0],
            [70.0, 0.0, 0.0],
        ];
        let w = weld(&pts, 1.0);
        assert_eq!(w.corner_to_node, vec![0, 0, 1, 0, 2]);
        assert_eq!(w.nodes, vec![pts[0], pts[2], pts[4]]);
    }

    #[test]
    fn welding_across_cell_faces() {
        // two points straddling a grid cell face (cell = 64 * tol)
        let tol = 1e-3;
        let x = 64.0 * tol;
        let pts = vec![[x - 1e-4, 0.5, 0.5], [x + 1e-4, 0.5, 0.5]];
        assert_eq!(weld(&pts, tol).nodes.len(), 1);
    }

    #[test]
    fn jittered_soup_of_a_grid() {
        // a 10x10 grid of quads as a soup, every corner jittered by < tol/2
        let n = 10;
        let mut corners = Vec::new();
        let mut k = 0u64;
        let mut jitter = || {
            k = k
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((k >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 1e-9
        };
        for i in 0..n {
            for j in 0..n {
                for (a, b) in [(0, 0), (1, 0), (1, 1), (0, 0), (1, 1), (0, 1)] {
                    corners.push([
                        (i + a) as f64 + jitter(),
                        (j + b) as f64 + jitter(),
                        jitter(),
                    ]);
                }
            }
        }
        let w = weld(&corners, 1e-8 * bbox_diagonal(corners.iter()));
        assert_eq!(w.nodes.len(), (n + 1) * (n + 1));
    }
}

#[cfg(test)]
mod tolerance_tests {
    use super::*;

    #[test]
    fn a_stray_vertex_far_away_does_not_inflate_the_tolerance() {
        let tri = |o: f64, h: f64| [[o, 0.0, 0.0], [o + h, 0.0, 0.0], [o, h, 0.0]];
        let mut corners: Vec<Point> = (0..10).flat_map(|i| tri(2.0 * i as f64, 1.0)).collect();
        let plain = soup_tolerance(&corners, 1e-8);
        assert!((plain - 1e-8 * bbox_diagonal(corners.iter())).abs() < 1e-18);
        corners.extend(tri(1e30, 1e16));
        let t = soup_tolerance(&corners, 1e-8);
        assert!(t <= 1e-3, "{t}");
        // every triangle keeps its three nodes
        assert_eq!(weld(&corners, t).nodes.len(), 33);
    }
}
