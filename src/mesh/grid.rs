//! A uniform hash grid over triangles, the spatial index every search here
//! uses (closest points, thickness rays, self-crossings): cells of size
//! `cell` keyed by floor(x / cell), each listing the triangles whose bounding
//! box overlaps it.

use rustc_hash::FxHashMap;

use crate::mesh::vec3::Point;
use crate::mesh::vec3::{norm, sub};

/// The cell of point p.
pub fn cell_key(p: Point, cell: f64) -> [i32; 3] {
    p.map(|x| (x / cell).floor() as i32)
}

/// Lowest and highest corner of triangle t's bounding box.
pub fn triangle_bounds(nodes: &[Point], t: [u32; 3]) -> (Point, Point) {
    let [a, b, c] = t.map(|i| nodes[i as usize]);
    (
        [0, 1, 2].map(|k| a[k].min(b[k]).min(c[k])),
        [0, 1, 2].map(|k| a[k].max(b[k]).max(c[k])),
    )
}

/// Every triangle listed in the grid cells that its bounding box overlaps.
pub fn bin_triangles(
    nodes: &[Point],
    tris: &[[u32; 3]],
    cell: f64,
) -> FxHashMap<[i32; 3], Vec<u32>> {
    let mut grid: FxHashMap<[i32; 3], Vec<u32>> = FxHashMap::default();
    for (t, &tri) in tris.iter().enumerate() {
        let (lo, hi) = triangle_bounds(nodes, tri);
        let (lo, hi) = (cell_key(lo, cell), cell_key(hi, cell));
        for i in lo[0]..=hi[0] {
            for j in lo[1]..=hi[1] {
                for k in lo[2]..=hi[2] {
                    grid.entry([i, j, k]).or_default().push(t as u32);
                }
            }
        }
    }
    grid
}

/// Points binned in cells of a fixed size, for "is any of them within r
/// of p" queries.
pub struct PointBins {
    cell: f64,
    bins: FxHashMap<[i32; 3], Vec<Point>>,
}

impl PointBins {
    /// `points` in cells of size `cell` (> 0).
    pub fn new(points: &[Point], cell: f64) -> Self {
        let mut bins: FxHashMap<[i32; 3], Vec<Point>> = FxHashMap::default();
        for &p in points {
            bins.entry(cell_key(p, cell)).or_default().push(p);
        }
        PointBins { cell, bins }
    }

    /// Whether some point lies within `r` of `p`.
    pub fn any_within(&self, p: Point, r: f64) -> bool {
        let k = cell_key(p, self.cell);
        let span = (r / self.cell).ceil() as i32;
        (-span..=span).any(|i| {
            (-span..=span).any(|j| {
                (-span..=span).any(|l| {
                    self.bins
                        .get(&[k[0] + i, k[1] + j, k[2] + l])
                        .is_some_and(|ps| ps.iter().any(|&q| norm(sub(p, q)) <= r))
                })
            })
        })
    }
}

/// A grid cell size over `tris`: twice the mean edge length (a few
/// triangles per cell), but not below `floor`.
pub fn cell_size(nodes: &[Point], tris: &[[u32; 3]], floor: f64) -> f64 {
    (2.0 * super::stats::mean_edge(nodes, tris)).max(floor)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binned_points_are_found_within_the_radius_and_not_beyond() {
        let pts = [[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [-0.5, 2.5, 0.0]];
        // cells of 0.5: a radius spans several cells
        let bins = PointBins::new(&pts, 0.5);
        assert!(bins.any_within([1.9, 0.0, 0.0], 1.1));
        assert!(!bins.any_within([1.5, 0.0, 0.0], 1.4));
        // exactly at the radius counts, across a cell boundary
        assert!(bins.any_within([-0.5, 1.5, 0.0], 1.0));
        assert!(!bins.any_within([10.0, 10.0, 10.0], 5.0));
        // cells larger than the radius
        let coarse = PointBins::new(&pts, 10.0);
        assert!(coarse.any_within([3.0, 0.1, 0.0], 0.2));
        assert!(!coarse.any_within([2.0, 0.0, 0.0], 0.5));
    }
}
