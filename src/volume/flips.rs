//! Topological improvement of a tetrahedral mesh, applied after TetGen.
//!
//! Two local operations, each accepted only when it raises the worst γ of the
//! tetrahedra it replaces (so no element gets worse than the worst one removed):
//! - **edge removal**: an interior edge `ab` with `n` tetrahedra around it is
//!   replaced by the `2(n−2)` tetrahedra that join `a` and `b` to the best
//!   triangulation of its ring of `n` vertices, found by dynamic programming over
//!   the ring's sub-polygons (Shewchuk, "Two discrete optimization algorithms for
//!   the topological improvement of tetrahedral meshes", 2002). `n = 3` is the
//!   3-2 flip.
//! - **2-3 flip**: an interior face `abc` between apexes `d` and `e` is replaced
//!   by the three tetrahedra around the new edge `de`, when `de` crosses `abc`.
//!
//! Nodes never move and boundary faces never change: a boundary edge has an open
//! ring and a boundary face has a single tetrahedron, so neither is touched.
//!
//! Input: nodes and positively oriented tetrahedra. Output: a new list of
//! positively oriented tetrahedra filling the same region, and counts.

use crate::mesh::quality::{gamma, tet_volume};
use crate::mesh::vec3::Point;

/// Rings larger than this are left alone (the DP is O(n³) and such edges are rare).
const MAX_RING: usize = 10;
/// A replacement must raise the local worst γ by at least this much.
const MIN_GAIN: f64 = 1e-6;

/// What the pass did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FlipStats {
    pub edge_removals: usize,
    pub face_flips: usize,
}

struct TetMesh<'a> {
    nodes: &'a [Point],
    tets: Vec<[u32; 4]>,
    alive: Vec<bool>,
    /// The live tetrahedra around each node.
    ball: Vec<Vec<u32>>,
    /// Nodes whose ball changed since the flag was last cleared.
    touched: Vec<bool>,
}

/// The six edges of a tetrahedron, as pairs of corner positions.
pub(super) const TET_EDGES: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// The tetrahedra around each of `n` nodes.
pub(super) fn node_balls(tets: &[[u32; 4]], n: usize) -> Vec<Vec<u32>> {
    let mut ball: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (ti, t) in tets.iter().enumerate() {
        for &v in t {
            ball[v as usize].push(ti as u32);
        }
    }
    ball
}

pub(super) fn quality(nodes: &[Point], t: [u32; 4]) -> f64 {
    let p = t.map(|i| nodes[i as usize]);
    gamma(p[0], p[1], p[2], p[3])
}

pub(super) fn volume(nodes: &[Point], t: [u32; 4]) -> f64 {
    let p = t.map(|i| nodes[i as usize]);
    tet_volume(p[0], p[1], p[2], p[3])
}

/// The ring of edge `ab` in order, with `(a, b, r[i], r[i+1])` positively
/// oriented, given the tetrahedra `around` it; `None` when the edge is on the
/// boundary (open ring) or its neighbourhood is not a manifold.
pub(super) fn edge_ring(
    nodes: &[Point],
    tets: &[[u32; 4]],
    a: u32,
    b: u32,
    around: &[u32],
) -> Option<Vec<u32>> {
    let mut next: Vec<(u32, u32)> = Vec::with_capacity(around.len());
    for &t in around {
        let tet = tets[t as usize];
        let mut o = tet.iter().copied().filter(|&v| v != a && v != b);
        let (mut c, mut d) = (o.next()?, o.next()?);
        if volume(nodes, [a, b, c, d]) < 0.0 {
            std::mem::swap(&mut c, &mut d);
        }
        if next.iter().any(|&(x, _)| x == c) {
            return None;
        }
        next.push((c, d));
    }
    let mut ring = vec![next.first()?.0];
    while ring.len() < next.len() {
        let last = *ring.last()?;
        let &(_, d) = next.iter().find(|&&(c, _)| c == last)?;
        ring.push(d);
    }
    let last = *ring.last()?;
    let closes = next.iter().any(|&(c, d)| c == last && d == ring[0]);
    let distinct = {
        let mut s = ring.clone();
        s.sort_unstable();
        s.dedup();
        s.len() == ring.len()
    };
    (closes && distinct).then_some(ring)
}

impl<'a> TetMesh<'a> {
    fn new(nodes: &'a [Point], tets: &[[u32; 4]]) -> Self {
        TetMesh {
            nodes,
            tets: tets.to_vec(),
            alive: vec![true; tets.len()],
            ball: node_balls(tets, nodes.len()),
            touched: vec![false; nodes.len()],
        }
    }

    fn q(&self, t: [u32; 4]) -> f64 {
        quality(self.nodes, t)
    }

    /// The live tetrahedra that contain all of `verts`.
    fn around(&self, verts: &[u32]) -> Vec<u32> {
        self.ball[verts[0] as usize]
            .iter()
            .copied()
            .filter(|&t| {
                let tet = self.tets[t as usize];
                verts[1..].iter().all(|v| tet.contains(v))
            })
            .collect()
    }

    fn replace(&mut self, old: &[u32], new: &[[u32; 4]]) {
        for &t in old {
            self.alive[t as usize] = false;
            for v in self.tets[t as usize] {
                self.ball[v as usize].retain(|&x| x != t);
                self.touched[v as usize] = true;
            }
        }
        for &t in new {
            let id = self.tets.len() as u32;
            self.tets.push(t);
            self.alive.push(true);
            for v in t {
                self.ball[v as usize].push(id);
            }
        }
    }

    /// Remove edge `ab` if a better triangulation of its ring exists.
    fn remove_edge(&mut self, a: u32, b: u32) -> bool {
        let old = self.around(&[a, b]);
        let n = old.len();
        if !(3..=MAX_RING).contains(&n) {
            return false;
        }
        let Some(r) = edge_ring(self.nodes, &self.tets, a, b, &old) else {
            return false;
        };
        let worst_old = old
            .iter()
            .map(|&t| self.q(self.tets[t as usize]))
            .fold(f64::INFINITY, f64::min);
        // the two tetrahedra that triangle (i, k, j) of the ring makes with a and b
        let pair = |i: usize, k: usize, j: usize| [[r[i], r[k], r[j], b], [r[k], r[i], r[j], a]];
        let tri_q = |i: usize, k: usize, j: usize| {
            let [t1, t2] = pair(i, k, j);
            self.q(t1).min(self.q(t2))
        };
        // best[i][j]: the best worst γ over triangulations of r[i..=j]
        let mut best = vec![vec![f64::INFINITY; n]; n];
        let mut pick = vec![vec![0usize; n]; n];
        for len in 2..n {
            for i in 0..n - len {
                let j = i + len;
                best[i][j] = f64::NEG_INFINITY;
                for k in i + 1..j {
                    // only triangulations better than the current worst can be
                    // accepted: skip the evaluation when a side cannot be
                    let sides = best[i][k].min(best[k][j]);
                    if sides <= worst_old + MIN_GAIN || sides <= best[i][j] {
                        continue;
                    }
                    let v = tri_q(i, k, j).min(sides);
                    if v > best[i][j] {
                        best[i][j] = v;
                        pick[i][j] = k;
                    }
                }
            }
        }
        let worst_new = best[0][n - 1];
        if worst_new <= 0.0 || worst_new <= worst_old + MIN_GAIN {
            return false;
        }
        let mut new = Vec::with_capacity(2 * (n - 2));
        let mut stack = vec![(0, n - 1)];
        while let Some((i, j)) = stack.pop() {
            if j - i < 2 {
                continue;
            }
            let k = pick[i][j];
            new.extend(pair(i, k, j));
            stack.push((i, k));
            stack.push((k, j));
        }
        self.replace(&old, &new);
        true
    }

    /// Flip face `face` of tetrahedron `t` into three tetrahedra around the edge
    /// joining the two apexes, if that is better.
    fn flip_23(&mut self, t: u32, face: [u32; 3]) -> bool {
        let others: Vec<u32> = self.around(&face).into_iter().filter(|&x| x != t).collect();
        let [u] = others[..] else {
            return false;
        };
        let apex = |t: u32| {
            self.tets[t as usize]
                .into_iter()
                .find(|v| !face.contains(v))
                .expect("a tetrahedron has a vertex off its face")
        };
        let (d, e) = (apex(t), apex(u));
        let [a, b, c] = face;
        let mut new = [[a, b, d, e], [b, c, d, e], [c, a, d, e]];
        let signs: Vec<f64> = new.iter().map(|&x| volume(self.nodes, x)).collect();
        let positive = signs.iter().all(|&s| s > 0.0);
        let negative = signs.iter().all(|&s| s < 0.0);
        if !positive && !negative {
            return false; // de does not cross abc
        }
        if negative {
            for x in &mut new {
                x.swap(0, 1);
            }
        }
        let worst_old = self
            .q(self.tets[t as usize])
            .min(self.q(self.tets[u as usize]));
        let worst_new = new.iter().map(|&x| self.q(x)).fold(f64::INFINITY, f64::min);
        if worst_new <= worst_old + MIN_GAIN {
            return false;
        }
        self.replace(&[t, u], &new);
        true
    }
}

/// Improve every tetrahedron whose γ is below `threshold` by edge removals and
/// 2-3 flips, up to `passes` sweeps. `tets` must be positively oriented.
#[cfg(test)]
pub fn improve_topology(
    nodes: &[Point],
    tets: &[[u32; 4]],
    threshold: f64,
    passes: usize,
) -> (Vec<[u32; 4]>, FlipStats) {
    let everything = vec![true; nodes.len()];
    improve_topology_near(nodes, tets, threshold, passes, &everything)
}

/// [`improve_topology`] restricted to the tetrahedra with a vertex in `active`
/// (the nodes that moved since the last call). After the first sweep only the
/// neighbourhoods that changed are revisited, since a failed attempt can only
/// succeed once something around it changes.
pub fn improve_topology_near(
    nodes: &[Point],
    tets: &[[u32; 4]],
    threshold: f64,
    passes: usize,
    active: &[bool],
) -> (Vec<[u32; 4]>, FlipStats) {
    let mut mesh = TetMesh::new(nodes, tets);
    let mut stats = FlipStats::default();
    let mut active = active.to_vec();
    for _ in 0..passes {
        let mut bad: Vec<(f64, u32)> = (0..mesh.tets.len())
            .filter(|&t| mesh.alive[t] && mesh.tets[t].iter().any(|&v| active[v as usize]))
            .map(|t| (mesh.q(mesh.tets[t]), t as u32))
            .filter(|&(q, _)| q < threshold)
            .collect();
        bad.sort_by(|x, y| x.0.total_cmp(&y.0));
        let before = stats;
        for (_, t) in bad {
            if !mesh.alive[t as usize] {
                continue;
            }
            let tet = mesh.tets[t as usize];
            let removed = TET_EDGES
                .iter()
                .any(|&(i, j)| mesh.remove_edge(tet[i], tet[j]));
            if removed {
                stats.edge_removals += 1;
                continue;
            }
            let flipped = (0..4).any(|skip| {
                let face: Vec<u32> = (0..4).filter(|&k| k != skip).map(|k| tet[k]).collect();
                mesh.flip_23(t, [face[0], face[1], face[2]])
            });
            if flipped {
                stats.face_flips += 1;
            }
        }
        active = std::mem::replace(&mut mesh.touched, vec![false; nodes.len()]);
        if stats == before {
            break;
        }
    }
    let tets = mesh
        .tets
        .iter()
        .zip(&mesh.alive)
        .filter(|(_, &alive)| alive)
        .map(|(&t, _)| t)
        .collect();
    (tets, stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn worst(nodes: &[Point], tets: &[[u32; 4]]) -> f64 {
        tets.iter()
            .map(|&t| quality(nodes, t))
            .fold(f64::INFINITY, f64::min)
    }

    fn total_volume(nodes: &[Point], tets: &[[u32; 4]]) -> f64 {
        tets.iter().map(|&t| volume(nodes, t)).sum()
    }

    /// Faces that belong to one tetrahedron only, as sorted triples.
    fn boundary_faces(tets: &[[u32; 4]]) -> Vec<[u32; 3]> {
        let mut count: HashMap<[u32; 3], usize> = HashMap::new();
        for t in tets {
            for skip in 0..4 {
                let mut f = [0; 3];
                let mut k = 0;
                for (i, &v) in t.iter().enumerate() {
                    if i != skip {
                        f[k] = v;
                        k += 1;
                    }
                }
                f.sort_unstable();
                *count.entry(f).or_default() += 1;
            }
        }
        let mut b: Vec<[u32; 3]> = count
            .into_iter()
            .filter(|&(_, c)| c == 1)
            .map(|(f, _)| f)
            .collect();
        b.sort_unstable();
        b
    }

    /// An equilateral triangle ring (circumradius 1) with apexes at ±h on z,
    /// as the three tetrahedra around the axis edge (nodes 3, 4).
    fn bipyramid(h: f64) -> (Vec<Point>, Vec<[u32; 4]>) {
        let mut nodes: Vec<Point> = (0..3)
            .map(|i| {
                let a = i as f64 * 2.0 * std::f64::consts::PI / 3.0;
                [a.cos(), a.sin(), 0.0]
            })
            .collect();
        nodes.push([0.0, 0.0, h]);
        nodes.push([0.0, 0.0, -h]);
        let mut tets = Vec::new();
        for i in 0..3u32 {
            let mut t = [3, 4, i, (i + 1) % 3];
            if volume(&nodes, t) < 0.0 {
                t.swap(2, 3);
            }
            tets.push(t);
        }
        (nodes, tets)
    }

    #[test]
    fn the_long_axis_of_a_bipyramid_is_removed_by_a_3_2_flip() {
        // h = √2 · edge/√3 makes both halves regular tetrahedra (edge √3)
        let (nodes, tets) = bipyramid(2f64.sqrt());
        assert!(worst(&nodes, &tets) < 0.5);
        let (out, stats) = improve_topology(&nodes, &tets, 0.9, 3);
        assert_eq!(stats.edge_removals, 1);
        assert_eq!(out.len(), 2);
        assert!(worst(&nodes, &out) > 0.99, "{}", worst(&nodes, &out));
        assert!(out.iter().all(|&t| volume(&nodes, t) > 0.0));
        let (v0, v1) = (total_volume(&nodes, &tets), total_volume(&nodes, &out));
        assert!((v0 - v1).abs() < 1e-12 * v0.abs());
        assert_eq!(boundary_faces(&tets), boundary_faces(&out));
    }

    #[test]
    fn a_flat_bipyramid_pair_becomes_three_tetrahedra() {
        // with low apexes the two halves are flat and the three around the axis are better
        let (nodes, three) = bipyramid(0.25);
        let two = vec![[0u32, 1, 2, 3], [1, 0, 2, 4]];
        assert!(two.iter().all(|&t| volume(&nodes, t) > 0.0));
        let before = worst(&nodes, &two);
        assert!(
            worst(&nodes, &three) > before,
            "the 2-3 flip must help here"
        );
        let (out, stats) = improve_topology(&nodes, &two, 0.9, 3);
        assert_eq!(stats.face_flips, 1);
        assert_eq!(out.len(), 3);
        assert!(worst(&nodes, &out) > before);
        assert!(out.iter().all(|&t| volume(&nodes, t) > 0.0));
        assert_eq!(boundary_faces(&two), boundary_faces(&out));
    }

    #[test]
    fn a_face_whose_apex_edge_misses_it_is_not_flipped() {
        // the second apex far to the side: de does not cross abc
        let nodes = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.2, 0.2, 0.05],
            [3.0, 3.0, -0.05],
        ];
        let tets = vec![[0u32, 1, 2, 3], [1, 0, 2, 4]];
        assert!(tets.iter().all(|&t| volume(&nodes, t) > 0.0));
        let (out, stats) = improve_topology(&nodes, &tets, 0.9, 3);
        assert_eq!(stats, FlipStats::default());
        assert_eq!(out, tets);
    }

    /// A perturbed grid of cubes, each split into six tetrahedra around its diagonal.
    fn perturbed_grid(n: usize, seed: u64) -> (Vec<Point>, Vec<[u32; 4]>) {
        let mut s = seed;
        let mut rand = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) as f64 / (1u64 << 31) as f64) - 0.5
        };
        let id = |i: usize, j: usize, k: usize| (i + (n + 1) * (j + (n + 1) * k)) as u32;
        let mut nodes = Vec::new();
        for k in 0..=n {
            for j in 0..=n {
                for i in 0..=n {
                    let interior = [i, j, k].iter().all(|&x| x > 0 && x < n);
                    let jitter = if interior { 0.6 } else { 0.0 };
                    nodes.push([
                        i as f64 + jitter * rand(),
                        j as f64 + jitter * rand(),
                        k as f64 + jitter * rand(),
                    ]);
                }
            }
        }
        let mut tets = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let c = |d: usize| id(i + (d & 1), j + ((d >> 1) & 1), k + (d >> 2));
                    // Kuhn subdivision: paths from corner 0 to corner 7
                    for path in [[1, 3], [1, 5], [2, 3], [2, 6], [4, 5], [4, 6]] {
                        let mut t = [c(0), c(path[0]), c(path[1]), c(7)];
                        if volume(&nodes, t) < 0.0 {
                            t.swap(2, 3);
                        }
                        tets.push(t);
                    }
                }
            }
        }
        (nodes, tets)
    }

    #[test]
    fn a_perturbed_grid_gets_better_and_stays_a_valid_mesh_of_the_same_box() {
        for seed in 1..6 {
            let (nodes, tets) = perturbed_grid(4, seed);
            assert!(tets.iter().all(|&t| volume(&nodes, t) > 0.0), "seed {seed}");
            let before = worst(&nodes, &tets);
            let (out, stats) = improve_topology(&nodes, &tets, 0.5, 5);
            assert!(stats.edge_removals + stats.face_flips > 0, "seed {seed}");
            assert!(worst(&nodes, &out) > before, "seed {seed}");
            assert!(out.iter().all(|&t| volume(&nodes, t) > 0.0), "seed {seed}");
            let (v0, v1) = (total_volume(&nodes, &tets), total_volume(&nodes, &out));
            assert!(
                (v0 - 64.0).abs() < 1e-9 && (v1 - 64.0).abs() < 1e-9,
                "{v0} {v1}"
            );
            assert_eq!(boundary_faces(&tets), boundary_faces(&out), "seed {seed}");
        }
    }
}
