//! A uniform grid of the faces of a mesh under edit, so that the faces
//! near an edit are found in time that follows the edit's own
//! neighbourhood, not the size of the mesh.
//!
//! The grid holds, for each cell, every face that has reached into it
//! since it was built: a face is added again (`insert`) whenever an edit
//! may have changed it, and is never taken out. A query therefore returns
//! a superset, which the caller filters by the face's current box and
//! liveness; what matters is that no face is missed, which holds as long
//! as every face an edit makes or moves is inserted after the edit.
//!
//! Input: the face boxes of the mesh. Output: for a query box, the faces
//! whose box (as inserted) meets it.

use rustc_hash::FxHashMap;

use crate::mesh::vec3::Point;
use crate::remesh::params::FACE_GRID_MAX_CELLS;

pub(crate) struct FaceGrid {
    cell: f64,
    cells: FxHashMap<[i64; 3], Vec<u32>>,
    large: Vec<u32>,
    /// What the caller measured of a face, by the bits of its corners
    /// (a face with the same corners measures the same).
    pub(crate) memo: FxHashMap<[[u64; 3]; 3], (bool, f64)>,
}

impl FaceGrid {
    /// An empty grid of cubes of side `cell` (> 0).
    pub(crate) fn new(cell: f64) -> Self {
        FaceGrid {
            cell: if cell > 0.0 && cell.is_finite() {
                cell
            } else {
                1.0
            },
            cells: FxHashMap::default(),
            large: Vec::new(),
            memo: FxHashMap::default(),
        }
    }

    fn key(&self, p: Point) -> [i64; 3] {
        // (coordinates beyond ±2^53 cells fall into the last cell)
        p.map(|x| (x / self.cell).floor().clamp(-9.0e15, 9.0e15) as i64)
    }

    /// Add face `f` with box (lo, hi).
    pub(crate) fn insert(&mut self, f: u32, lo: Point, hi: Point) {
        let (a, b) = (self.key(lo), self.key(hi));
        let count = (0..3).try_fold(1i64, |n, k| n.checked_mul(b[k] - a[k] + 1));
        if count.is_none_or(|n| n > FACE_GRID_MAX_CELLS) {
            if !self.large.contains(&f) {
                self.large.push(f);
            }
            return;
        }
        for i in a[0]..=b[0] {
            for j in a[1]..=b[1] {
                for k in a[2]..=b[2] {
                    // (each face once per cell: an edit's faces are
                    // inserted again for every candidate tried)
                    let faces = self.cells.entry([i, j, k]).or_default();
                    if !faces.contains(&f) {
                        faces.push(f);
                    }
                }
            }
        }
    }

    /// The faces inserted with a box meeting (lo, hi), sorted, each once,
    /// and possibly more (the caller checks their boxes as they are now).
    pub(crate) fn query(&self, lo: Point, hi: Point) -> Vec<u32> {
        let (a, b) = (self.key(lo), self.key(hi));
        let span = (0..3).try_fold(1i64, |n, k| n.checked_mul(b[k] - a[k] + 1));
        let mut out = self.large.clone();
        if span.is_none_or(|n| n as usize > self.cells.len()) {
            // a box larger than the grid: every occupied cell it meets
            for (key, faces) in &self.cells {
                if (0..3).all(|k| key[k] >= a[k] && key[k] <= b[k]) {
                    out.extend_from_slice(faces);
                }
            }
        } else {
            for i in a[0]..=b[0] {
                for j in a[1]..=b[1] {
                    for k in a[2]..=b[2] {
                        if let Some(faces) = self.cells.get(&[i, j, k]) {
                            out.extend_from_slice(faces);
                        }
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxed(c: Point, r: f64) -> (Point, Point) {
        (c.map(|x| x - r), c.map(|x| x + r))
    }

    #[test]
    fn a_query_finds_every_face_whose_box_meets_it_and_few_others() {
        // 1,000 small faces on a 10 x 10 x 10 lattice of spacing 1
        let mut g = FaceGrid::new(1.0);
        let mut centres = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                for k in 0..10 {
                    let c = [i as f64, j as f64, k as f64];
                    let (lo, hi) = boxed(c, 0.1);
                    g.insert(centres.len() as u32, lo, hi);
                    centres.push(c);
                }
            }
        }
        let (lo, hi) = boxed([4.5, 4.5, 4.5], 1.0);
        let found = g.query(lo, hi);
        let meets = |c: Point| (0..3).all(|k| c[k] + 0.1 >= lo[k] && c[k] - 0.1 <= hi[k]);
        for (f, &c) in centres.iter().enumerate() {
            if meets(c) {
                assert!(found.binary_search(&(f as u32)).is_ok(), "face {f} missed");
            }
        }
        assert!(
            found.len() <= 64,
            "{} faces for a box of 8 centres",
            found.len()
        );
        assert!(found.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn a_face_inserted_again_after_a_move_is_found_at_its_new_place() {
        let mut g = FaceGrid::new(1.0);
        let (lo, hi) = boxed([0.5, 0.5, 0.5], 0.2);
        g.insert(7, lo, hi);
        let (lo2, hi2) = boxed([20.5, 0.5, 0.5], 0.2);
        assert!(g.query(lo2, hi2).is_empty());
        g.insert(7, lo2, hi2);
        assert_eq!(g.query(lo2, hi2), vec![7]);
        // still listed at the old place: the caller filters by the box now
        assert_eq!(g.query(lo, hi), vec![7]);
    }

    #[test]
    fn huge_faces_and_huge_queries_are_answered_without_a_cell_walk() {
        let mut g = FaceGrid::new(1e-3);
        g.insert(1, [0.0; 3], [1e20, 1.0, 1.0]);
        let (lo, hi) = boxed([0.5, 0.5, 0.5], 1e-4);
        g.insert(2, lo, hi);
        assert_eq!(g.query(lo, hi), vec![1, 2]);
        assert_eq!(g.query([-1e30; 3], [1e30; 3]), vec![1, 2]);
    }
}
