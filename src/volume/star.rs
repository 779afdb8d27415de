//! What the two sliver repairs that add a node share (`split.rs`, an edge
//! split; `insert.rs`, a node in a cavity): a tetrahedral mesh with the
//! tetrahedra around each node, in which a set of tetrahedra is replaced by
//! a star around a new node, and the placing of that node.
//!
//! Input: nodes and positively oriented tetrahedra. Output: the tetrahedra
//! left alive, with the new nodes appended to the caller's `nodes`.

use super::flips::{node_balls, quality};
use super::tet::ideal_apex;
use crate::mesh::vec3::Point;

/// Moves tried for a new node.
const MOVES: usize = 20;

/// Tetrahedra under edit: the dead ones stay in place until the end.
pub(super) struct StarMesh {
    pub(super) tets: Vec<[u32; 4]>,
    pub(super) alive: Vec<bool>,
    /// The live tetrahedra around each node.
    pub(super) ball: Vec<Vec<u32>>,
}

impl StarMesh {
    /// `tets` over `node_count` nodes, all alive.
    pub(super) fn new(tets: Vec<[u32; 4]>, node_count: usize) -> StarMesh {
        let ball = node_balls(&tets, node_count);
        StarMesh {
            alive: vec![true; tets.len()],
            tets,
            ball,
        }
    }

    /// Append a node at `position` and replace the tetrahedra `old` by
    /// `new` (which use it).
    pub(super) fn replace(
        &mut self,
        nodes: &mut Vec<Point>,
        position: Point,
        old: Vec<u32>,
        new: Vec<[u32; 4]>,
    ) {
        nodes.push(position);
        self.ball.push(Vec::new());
        for u in old {
            self.alive[u as usize] = false;
            for v in self.tets[u as usize] {
                self.ball[v as usize].retain(|&x| x != u);
            }
        }
        for x in new {
            let id = self.tets.len() as u32;
            self.tets.push(x);
            self.alive.push(true);
            for v in x {
                self.ball[v as usize].push(id);
            }
        }
    }

    /// The tetrahedra of γ below `threshold`, worst first: the order both
    /// repairs take them in.
    pub(super) fn worst_first(&self, nodes: &[Point], threshold: f64) -> Vec<u32> {
        let mut bad: Vec<(f64, u32)> = (0..self.tets.len())
            .map(|t| (quality(nodes, self.tets[t]), t as u32))
            .filter(|&(q, _)| q < threshold)
            .collect();
        bad.sort_by(|x, y| x.0.total_cmp(&y.0));
        bad.into_iter().map(|(_, t)| t).collect()
    }

    /// The worst γ of the tetrahedra numbered `which`.
    pub(super) fn worst_of(&self, nodes: &[Point], which: &[u32]) -> f64 {
        which
            .iter()
            .map(|&u| quality(nodes, self.tets[u as usize]))
            .fold(f64::INFINITY, f64::min)
    }

    /// The live tetrahedra.
    pub(super) fn into_tets(self) -> Vec<[u32; 4]> {
        self.tets
            .into_iter()
            .zip(self.alive)
            .filter(|(_, a)| *a)
            .map(|(t, _)| t)
            .collect()
    }
}

/// The worst γ of some tetrahedra.
pub(super) fn worst_quality(nodes: &[Point], tets: &[[u32; 4]]) -> f64 {
    tets.iter()
        .map(|&x| quality(nodes, x))
        .fold(f64::INFINITY, f64::min)
}

/// Move the last node of `nodes` towards the average of the positions that
/// make each of the `new` tetrahedra regular, while their worst γ (`worst`
/// where it stands) rises. Returns the worst γ where it ends.
pub(super) fn place_new_node(nodes: &mut [Point], new: &[[u32; 4]], mut worst: f64) -> f64 {
    let m = (nodes.len() - 1) as u32;
    for _ in 0..MOVES {
        let mut c = [0.0; 3];
        let mut k = 0.0;
        for &x in new {
            if let Some(p) = ideal_apex(nodes, x, m) {
                c = [c[0] + p[0], c[1] + p[1], c[2] + p[2]];
                k += 1.0;
            }
        }
        if k == 0.0 {
            break;
        }
        let old = nodes[m as usize];
        let target = c.map(|x| x / k);
        let mut improved = false;
        for step in [1.0, 0.5, 0.25] {
            nodes[m as usize] = [0, 1, 2].map(|i| old[i] + step * (target[i] - old[i]));
            let w = worst_quality(nodes, new);
            if w > worst + 1e-9 {
                worst = w;
                improved = true;
                break;
            }
            nodes[m as usize] = old;
        }
        if !improved {
            break;
        }
    }
    worst
}
