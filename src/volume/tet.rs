//! Kernels on one tetrahedron that the volume optimiser's schedules share.
//!
//! Input: node coordinates and a tetrahedron of node indices. Output: a
//! position, or None where the tetrahedron is degenerate.

use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dot, norm, sub};

/// The position of `v` that makes tetrahedron `tet` regular on the face
/// opposite `v`, on v's side of it (None for a degenerate face).
pub(crate) fn ideal_apex(nodes: &[Point], tet: [u32; 4], v: u32) -> Option<Point> {
    let mut face = [[0.0; 3]; 3];
    let mut n = 0;
    for w in tet {
        if w != v && n < 3 {
            face[n] = nodes[w as usize];
            n += 1;
        }
    }
    let centre = [0, 1, 2].map(|i| (face[0][i] + face[1][i] + face[2][i]) / 3.0);
    let (e1, e2) = (sub(face[1], face[0]), sub(face[2], face[0]));
    let mut nrm = cross(e1, e2);
    let len = norm(nrm);
    if len == 0.0 {
        return None;
    }
    // orient the normal towards the current position of v
    if dot(nrm, sub(nodes[v as usize], centre)) < 0.0 {
        nrm = nrm.map(|x| -x);
    }
    let edge = (norm(e1) + norm(e2) + norm(sub(face[2], face[1]))) / 3.0;
    let h = (2.0f64 / 3.0).sqrt() * edge;
    Some([0, 1, 2].map(|i| centre[i] + h * nrm[i] / len))
}
