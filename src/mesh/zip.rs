//! Cracks zipped: where the two sides of a seam were written with
//! coordinates that differ by rounding (one f32 step, a CAD exporter's
//! tolerance), the weld tolerance (Gmsh's `Geometry.Tolerance`, 1e-8 of
//! the diagonal) leaves them apart and the surface opens along the seam.
//!
//! Rule: boundary vertices (ends of edges of one triangle) closer than
//! `CRACK_WIDTH` × the median edge length become one, the first in
//! vertex order keeping its place. A gap a thousand times narrower than
//! the triangles is rounding, never shape: no opening of a vessel, no gap
//! between two parts, comes near it, and only boundary vertices move.
//!
//! Input: points, triangles and their edge topology. Output: the
//! triangles renumbered onto the kept vertices (the caller drops those
//! left degenerate) and where each zipped vertex was.

use super::topology::EdgeTopology;
use super::vec3::{dist, Point};
use super::weld::weld_within;

/// Boundary vertices closer than this × the median edge are one vertex.
pub const CRACK_WIDTH: f64 = 1e-3;

/// Zip the cracks of `tris` (module doc); returns the positions of the
/// vertices merged into others, in vertex order (empty: nothing zipped).
pub fn zip_cracks(nodes: &[Point], tris: &mut [[u32; 3]], topo: &EdgeTopology) -> Vec<Point> {
    let mut boundary: Vec<u32> = topo.boundary_edges().flat_map(|e| topo.edges[e]).collect();
    if boundary.is_empty() {
        return Vec::new();
    }
    boundary.sort_unstable();
    boundary.dedup();
    let width = CRACK_WIDTH * median_edge(nodes, tris);
    if width <= 0.0 || !width.is_finite() {
        return Vec::new();
    }
    let points: Vec<Point> = boundary.iter().map(|&v| nodes[v as usize]).collect();
    let welded = weld_within(&points, width);
    if welded.nodes.len() == points.len() {
        return Vec::new();
    }
    // each boundary vertex's representative: the first of its group
    let mut first_of_node = vec![u32::MAX; welded.nodes.len()];
    let mut to = vec![u32::MAX; nodes.len()];
    let mut zipped = Vec::new();
    for (i, &node) in welded.corner_to_node.iter().enumerate() {
        let v = boundary[i];
        let f = &mut first_of_node[node as usize];
        if *f == u32::MAX {
            *f = v;
        } else {
            to[v as usize] = *f;
            zipped.push(nodes[v as usize]);
        }
    }
    for t in tris.iter_mut() {
        for c in t.iter_mut() {
            if to[*c as usize] != u32::MAX {
                *c = to[*c as usize];
            }
        }
    }
    zipped
}

/// The median edge length of a strided sample of at most ~100k triangles.
fn median_edge(nodes: &[Point], tris: &[[u32; 3]]) -> f64 {
    let stride = (tris.len() / 100_000).max(1);
    let mut lengths: Vec<f64> = tris
        .iter()
        .step_by(stride)
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .map(|(a, b)| dist(nodes[a as usize], nodes[b as usize]))
        .filter(|l| *l > 0.0)
        .collect();
    if lengths.is_empty() {
        return 0.0;
    }
    let mid = lengths.len() / 2;
    *lengths.select_nth_unstable_by(mid, f64::total_cmp).1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    /// A sphere whose triangles around one vertex use a copy of it one
    /// f32 step away: the copy is zipped back, and a boundary vertex of an
    /// open grid, far from every other, is left alone.
    #[test]
    fn a_crack_one_f32_step_wide_is_zipped_and_an_opening_is_not() {
        let s = shapes::icosphere(1.0, 3);
        let mut nodes = s.nodes.clone();
        let mut tris = s.triangles.clone();
        let v = tris[0][0];
        nodes.push(nodes[v as usize].map(|x| f32::from_bits((x as f32).to_bits() + 1) as f64));
        let copy = (nodes.len() - 1) as u32;
        let mut moved = 0;
        for t in tris.iter_mut().filter(|t| t.contains(&v)).step_by(2) {
            t.iter_mut().filter(|c| **c == v).for_each(|c| *c = copy);
            moved += 1;
        }
        assert!(moved >= 2);
        let topo = EdgeTopology::build(&tris);
        assert!(topo.boundary_edges().count() > 0);
        let zipped = zip_cracks(&nodes, &mut tris, &topo);
        assert_eq!(zipped, vec![nodes[copy as usize]]);
        assert!(tris.iter().all(|t| !t.contains(&copy)));
        assert_eq!(EdgeTopology::build(&tris).boundary_edges().count(), 0);

        let grid = shapes::square_grid(1.0, 8);
        let mut tris = grid.triangles.clone();
        let topo = EdgeTopology::build(&tris);
        assert!(zip_cracks(&grid.nodes, &mut tris, &topo).is_empty());
        assert_eq!(tris, grid.triangles);
    }
}
