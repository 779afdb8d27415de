//! Walls that closed solids share: an edge of three or more triangles
//! where each triangle belongs to a different sheet (the triangles joined
//! across ordinary two-triangle edges) and no such sheet has a free
//! boundary edge. Two solids exported as one surface with the face between
//! them given once (organs that touch, a valve on a wall) meet so: each
//! solid's outer sheet and the wall end at the rim, and every sheet is
//! bounded by rims alone. A fin, a flap or a repeated face is a sheet with
//! a free edge or meets the edge twice, and is repaired, not kept.
//!
//! Input: triangles and their edge topology. Output: for each edge,
//! whether it is such a rim (an edge of two triangles never is).

use crate::mesh::topology::{sheets, EdgeTopology};

/// Whether each edge of `topo` is a rim where closed solids share a wall
/// (module doc).
pub(super) fn wall_rims(tris: &[[u32; 3]], topo: &EdgeTopology) -> Vec<bool> {
    let (sheet, count) = sheets(tris.len(), topo);
    let mut open = vec![false; count];
    for e in topo.boundary_edges() {
        open[sheet[topo.tris_of(e)[0] as usize] as usize] = true;
    }
    (0..topo.edges.len())
        .map(|e| {
            let ts = topo.tris_of(e);
            if ts.len() < 3 {
                return false;
            }
            let mut seen: Vec<u32> = ts.iter().map(|&t| sheet[t as usize]).collect();
            seen.sort_unstable();
            seen.dedup();
            seen.len() == ts.len() && seen.iter().all(|&s| !open[s as usize])
        })
        .collect()
}
