//! The optimiser's last fidelity step: input points that the finished mesh
//! still misses by more than the Hausdorff target become nodes of it.
//!
//! Why: `snap_to_far_input` moves a nearby node onto a far input node, which
//! its star allows only while the miss is small (κ ≥ 0.7 after the move);
//! the remesh loop (`control/`) meshes again from scratch with a smaller
//! size, which moves every node and can miss elsewhere. What is left
//! are spikes and pits of the input narrower than δ: a voxel column of a
//! marching-cubes surface standing most of δ above its neighbours, the
//! bottom of a crevice between two folds. An insertion changes only
//! the faces over the miss: the mesh face nearest to the far point (or one
//! of its edges) is split at the point itself, which lies on the input. From
//! a face of size δ, three faces to a point 0.3–0.7 δ above or below it keep
//! κ ≈ 0.7–0.98: the spike is followed by a pyramid instead of cut off.
//!
//! The split is the best (by worst κ) of: each face around the nearest one
//! split in three at the point, each of their interior edges split in two
//! there (where the point stands off beside a corner or an edge of the
//! nearest face, a neighbour lies under it). It is kept only when its faces
//! keep κ ≥ `INSERT_MIN_KAPPA`, have input facing their way under their
//! centroids, stay within the target of the input at the midpoints of
//! their new edges, cross no face around them, and meet their neighbours at
//! no wedge sharper than 20°;
//! and only when the point lies on input that faces the way the nearest
//! face does (not on the other face of a wall thinner than the miss) and
//! no node lies within `MIN_GAP` × the local size of it.
//!
//! Where the point lies close to a node or an edge of the mesh, every split
//! leaves a sliver (κ 0.3–0.7), however good the rest. The best of those
//! (κ ≥ `REPAIR_MIN_KAPPA`, passing the other checks) is then made and its
//! ring relaxed along the surface and flipped (`REPAIR_ROUNDS` times): it
//! is kept when every face around the ring has κ ≥ `INSERT_MIN_KAPPA` and
//! the new node's faces pass the checks above, and undone otherwise. On the
//! 2.16 implant script (δ = 2 % of the diagonal, a coarse faceted input),
//! the last misses were all of this kind.
//!
//! Each round measures again on the mesh as it is and inserts farthest
//! first, at most once around a node. Rounds only add nodes, so they stop.
//!
//! Input: the input's nodes and triangles, the target distance at a point.
//! Output: the mesh with the new nodes (tethered to their points); the count.

use rayon::prelude::*;

use super::Optimiser;
use crate::remesh::params::*;
use rustc_hash::FxHashMap;

use crate::mesh::grid::{cell_key, cell_size};
use crate::mesh::intersect::faces_cross;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dist, sub};
use crate::remesh::kernel::edit_mesh::min_kappa;
use crate::remesh::kernel::project::SurfaceProjector;
use crate::remesh::size::fidelity::{lattice, surely_close};

/// Where a new node goes in: a face split in three, or an edge in two.
#[derive(Clone, Copy)]
enum Split {
    Face(u32),
    Edge(u32, u32),
}

/// What an insertion changed: the nodes whose faces changed (the new one
/// among them), and whether its ring was repaired (nodes moved).
struct Inserted {
    touched: Vec<u32>,
    repaired: bool,
}

/// The optimiser's state before a tried insertion, to undo it.
struct Snapshot {
    mesh: crate::remesh::kernel::edit_mesh::EditMesh,
    input_normals: Vec<Point>,
    anchors: Vec<Option<(Point, f64)>>,
}

/// Mesh nodes binned on a grid, to find those near a point.
struct NodeGrid {
    cell: f64,
    cells: FxHashMap<[i32; 3], Vec<u32>>,
}

impl NodeGrid {
    fn add(&mut self, points: &[Point], v: u32) {
        let key = cell_key(points[v as usize], self.cell);
        self.cells.entry(key).or_default().push(v);
    }

    /// Whether a node lies within r (≤ the cell size) of p.
    fn any_within(&self, points: &[Point], p: Point, r: f64) -> bool {
        let [x, y, z] = cell_key(p, self.cell);
        (-1..=1).any(|i| {
            (-1..=1).any(|j| {
                (-1..=1).any(|k| {
                    self.cells
                        .get(&[x + i, y + j, z + k])
                        .is_some_and(|list| list.iter().any(|&v| dist(points[v as usize], p) < r))
                })
            })
        })
    }
}

/// An input point the mesh misses: how many targets away, where, and the
/// live mesh face nearest to it.
struct Miss {
    ratio: f64,
    point: Point,
    face: u32,
}

impl Optimiser<'_> {
    /// Insert the input points (nodes of `input`, and a lattice over
    /// `input_tris`) that stand off the mesh by more than `FIDELITY_TOLERANCE` ×
    /// `target(p)` as nodes, round after round until none is left or none
    /// can be inserted. Returns the nodes added.
    pub fn insert_far_input(
        &mut self,
        input: &[Point],
        input_tris: &[[u32; 3]],
        target: &(dyn Fn(Point) -> f64 + Sync),
    ) -> usize {
        let mut total = 0;
        // first the splits that are good as they are; then, for what is
        // left, those that need their ring repaired (moving nodes changes
        // more of the mesh, so it comes last)
        for floor in [INSERT_MIN_KAPPA, REPAIR_MIN_KAPPA] {
            for _ in 0..INSERT_ROUNDS {
                let n = self.insert_round(input, input_tris, target, floor);
                total += n;
                if n == 0 {
                    break;
                }
            }
        }
        self.stats.inserted += total;
        total
    }

    /// One round of `insert_far_input`, with splits down to κ `floor`
    /// (below `INSERT_MIN_KAPPA`: repaired). Returns the nodes added.
    fn insert_round(
        &mut self,
        input: &[Point],
        input_tris: &[[u32; 3]],
        target: &(dyn Fn(Point) -> f64 + Sync),
        floor: f64,
    ) -> usize {
        let misses = self.misses(input, input_tris, target);
        let (count, worst) = (misses.len(), misses.first().map_or(0.0, |m| m.ratio));
        let mut n = 0;
        // nodes whose faces changed this round: a miss near them is
        // measured again in the next (two input triangles that share
        // an edge both find the same far point on it)
        let mut touched = vec![false; self.mesh.points.len()];
        let mut nodes = self.node_grid();
        for miss in misses {
            let corners = self.mesh.tris[miss.face as usize];
            if corners.iter().any(|&v| touched[v as usize]) {
                continue;
            }
            if nodes.any_within(
                &self.mesh.points,
                miss.point,
                MIN_GAP * self.size.size(miss.point),
            ) {
                continue;
            }
            if let Some(done) = self.insert_at(&miss, target, floor) {
                if done.repaired {
                    // nodes moved: bin them again
                    nodes = self.node_grid();
                    self.stats.inserted_repaired += 1;
                } else {
                    nodes.add(&self.mesh.points, (self.mesh.points.len() - 1) as u32);
                }
                touched.resize(self.mesh.points.len(), false);
                for v in done.touched {
                    touched[v as usize] = true;
                }
                n += 1;
            }
        }
        crate::log::debug(&format!(
                "fidelity insertion (kappa down to {floor}): {} missed point(s), the worst {:.2} x the target; {n} inserted",
                count, worst
            ));
        n
    }

    /// The live nodes binned in cells of `MIN_GAP` × the largest size at
    /// any of them, so that every node within `MIN_GAP` × the size of a
    /// point lies in one of the 27 cells around it.
    fn node_grid(&self) -> NodeGrid {
        let used: Vec<u32> = (0..self.mesh.points.len() as u32)
            .filter(|&v| !self.mesh.vfaces[v as usize].is_empty())
            .collect();
        let largest = used
            .par_iter()
            .map(|&v| self.size.size(self.mesh.pos(v)))
            .reduce(|| 0.0, f64::max);
        let mut grid = NodeGrid {
            cell: (MIN_GAP * largest).max(f64::MIN_POSITIVE),
            cells: FxHashMap::default(),
        };
        for v in used {
            grid.add(&self.mesh.points, v);
        }
        grid
    }

    /// The input points farther than `FIDELITY_TOLERANCE` × the target from the
    /// mesh, farthest first (on each input triangle only its farthest).
    fn misses(
        &self,
        input: &[Point],
        input_tris: &[[u32; 3]],
        target: &(dyn Fn(Point) -> f64 + Sync),
    ) -> Vec<Miss> {
        let faces: Vec<u32> = (0..self.mesh.tris.len() as u32)
            .filter(|&f| self.mesh.alive[f as usize])
            .collect();
        let tris: Vec<[u32; 3]> = faces.iter().map(|&f| self.mesh.tris[f as usize]).collect();
        if tris.is_empty() {
            return Vec::new();
        }
        let points = &self.mesh.points;
        let proj = SurfaceProjector::new(points, &tris, cell_size(points, &tris, 0.0));
        let miss = |p: Point| {
            let t = target(p);
            if proj.within(p, FIDELITY_TOLERANCE * t) {
                return None;
            }
            let foot = proj.project(p, None);
            (foot.distance > FIDELITY_TOLERANCE * t).then(|| Miss {
                ratio: foot.distance / t,
                point: p,
                face: faces[foot.triangle as usize],
            })
        };
        let tolerance = |p: Point| FIDELITY_TOLERANCE * target(p);
        let close = surely_close(input, input_tris, &proj, &tolerance);
        let at_nodes =
            input
                .par_iter()
                .enumerate()
                .filter_map(|(v, &p)| if close[v] { None } else { miss(p) });
        let between = input_tris.par_iter().filter_map(|t| {
            if t.iter().all(|&v| close[v as usize]) {
                return None;
            }
            let [a, b, c] = t.map(|v| input[v as usize]);
            let mut worst: Option<Miss> = None;
            lattice(a, b, c, target(a), |p| {
                if let Some(m) = miss(p) {
                    if worst.as_ref().is_none_or(|w| m.ratio > w.ratio) {
                        worst = Some(m);
                    }
                }
            });
            worst
        });
        let mut all: Vec<Miss> = at_nodes.chain(between).collect();
        all.sort_by(|a, b| b.ratio.total_cmp(&a.ratio));
        all
    }

    /// Put a node at the missed point: the best (by worst κ) of splitting
    /// there a face around the nearest one, or one of their interior edges
    /// (below `INSERT_MIN_KAPPA`, with its ring repaired). None when nothing
    /// was good.
    fn insert_at(
        &mut self,
        miss: &Miss,
        target: &(dyn Fn(Point) -> f64 + Sync),
        floor: f64,
    ) -> Option<Inserted> {
        let (f, p) = (miss.face, miss.point);
        // the point must lie on input that faces the way the mesh face does
        // (not on the far face of a wall thinner than the miss)
        let foot = self.projector.project(p, Some(self.mesh.face_normal(f)));
        if foot.distance > FAR_ON_INPUT * target(p) {
            return None;
        }
        let n_in = self.projector.normal(foot.triangle);
        let reach = FIDELITY_TOLERANCE * target(p);
        let m = self.mesh.points.len() as u32;
        let mut best: Option<(f64, Split)> = None;
        let mut consider = |q: Option<f64>, how: Split| {
            if let Some(q) = q {
                if best.is_none_or(|(b, _)| q > b) {
                    best = Some((q, how));
                }
            }
        };
        // the faces around the nearest one: where the point stands off
        // beside a corner or an edge of it, a neighbour lies under it
        let faces = self.faces_at(self.mesh.tris[f as usize]);
        // the faces a new one could cross: one ring further
        let near = &self.faces_at(faces.iter().flat_map(|&g| self.mesh.tris[g as usize]));
        let mut edges: Vec<[u32; 2]> = Vec::new();
        for &g in &faces {
            let new = self.mesh.split_face_result(g, m);
            consider(
                self.insertion_kappa(&new, &[g], (m, p), reach, near, floor),
                Split::Face(g),
            );
            let t = self.mesh.tris[g as usize];
            edges.extend((0..3).map(|k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                [a.min(b), a.max(b)]
            }));
        }
        edges.sort_unstable();
        edges.dedup();
        for [a, b] in edges {
            let faces = self.mesh.edge_faces(a, b);
            if faces.len() != 2 || self.mesh.is_fixed(a, b) {
                continue; // boundary and feature lines keep their points
            }
            let Some(halves) = self.mesh.split_result(a, b, m) else {
                continue;
            };
            let new: Vec<[u32; 3]> = halves.iter().flat_map(|(_, pair)| *pair).collect();
            consider(
                self.insertion_kappa(&new, &faces, (m, p), reach, near, floor),
                Split::Edge(a, b),
            );
        }
        let (kappa, how) = best?;
        let saved = (kappa < INSERT_MIN_KAPPA).then(|| Snapshot {
            mesh: self.mesh.clone(),
            input_normals: self.input_normals.clone(),
            anchors: self.anchors.clone(),
        });
        let added = match how {
            Split::Face(g) => self.mesh.split_face(g, p),
            Split::Edge(a, b) => self.mesh.split(a, b, p),
        };
        let v = added?;
        self.input_normals.push(n_in);
        self.anchors.push(Some((p, TETHER * self.size.size(p))));
        let Some(saved) = saved else {
            let mut touched = self.mesh.neighbours(v);
            touched.push(v);
            return Some(Inserted {
                touched,
                repaired: false,
            });
        };
        if !self.repair_around(v, reach) {
            self.mesh = saved.mesh;
            self.input_normals = saved.input_normals;
            self.anchors = saved.anchors;
            return None;
        }
        let mut touched: Vec<u32> = self
            .faces_around_ring(v)
            .into_iter()
            .flat_map(|f| self.mesh.tris[f as usize])
            .collect();
        touched.sort_unstable();
        touched.dedup();
        Some(Inserted {
            touched,
            repaired: true,
        })
    }

    /// After a split at v that left a face below `INSERT_MIN_KAPPA`: relax
    /// v's ring along the surface and flip the edges around it, then
    /// whether every face around the ring reaches `INSERT_MIN_KAPPA`, v's
    /// faces pass `insertion_kappa`'s checks, and none of the faces
    /// around the ring crosses one next to them. The moves and flips are
    /// the optimiser's own, with their checks (not counted in its stats:
    /// they are part of the insertion).
    fn repair_around(&mut self, v: u32, reach: f64) -> bool {
        for _ in 0..REPAIR_ROUNDS {
            for w in self.mesh.neighbours(v) {
                self.relax(w, true);
            }
            let mut edges: Vec<[u32; 2]> = self
                .faces_around_ring(v)
                .into_iter()
                .flat_map(|f| {
                    let t = self.mesh.tris[f as usize];
                    (0..3).map(move |k| {
                        let (a, b) = (t[k], t[(k + 1) % 3]);
                        [a.min(b), a.max(b)]
                    })
                })
                .collect();
            edges.sort_unstable();
            edges.dedup();
            for [a, b] in edges {
                self.try_flip_quality(a, b);
            }
        }
        let region = self.faces_around_ring(v);
        let tris: Vec<[u32; 3]> = region.iter().map(|&f| self.mesh.tris[f as usize]).collect();
        if min_kappa(&tris, |w| self.mesh.pos(w)) < INSERT_MIN_KAPPA {
            return false;
        }
        let near = self.faces_at(tris.iter().flatten().copied());
        let p = self.mesh.pos(v);
        let star = self.mesh.vfaces[v as usize].clone();
        let star_tris: Vec<[u32; 3]> = star.iter().map(|&f| self.mesh.tris[f as usize]).collect();
        self.insertion_kappa(&star_tris, &star, (v, p), reach, &near, INSERT_MIN_KAPPA)
            .is_some()
            && !self.crosses_near(&tris, &region, v, p, &near)
    }

    /// The live faces around v and its neighbours.
    fn faces_around_ring(&self, v: u32) -> Vec<u32> {
        let mut ring = self.mesh.neighbours(v);
        ring.push(v);
        self.faces_at(ring)
    }

    /// The live faces around any of `nodes`, sorted, each once.
    pub(super) fn faces_at(&self, nodes: impl IntoIterator<Item = u32>) -> Vec<u32> {
        let mut faces: Vec<u32> = nodes
            .into_iter()
            .flat_map(|w| self.mesh.vfaces[w as usize].iter().copied())
            .collect();
        faces.sort_unstable();
        faces.dedup();
        faces
    }

    /// The worst κ of faces `new` (replacing `old`, with the new node m at
    /// p), or None when it is below `floor`, or one of them
    /// meets a neighbour at a wedge sharper than 20°, has no input facing
    /// its way within `reach` of its centroid (turned over), or stands off
    /// the input by more than `reach` at the midpoint of an edge to the new
    /// node (a face from a point beside a crease across to its other side).
    /// Also None when one of them crosses a face of `near` (the walls of a
    /// groove narrower than the faces: the untangling that would follow
    /// costs more κ than the insertion gains).
    fn insertion_kappa(
        &self,
        new: &[[u32; 3]],
        old: &[u32],
        (m, p): (u32, Point),
        reach: f64,
        near: &[u32],
        floor: f64,
    ) -> Option<f64> {
        let pos = |v: u32| if v == m { p } else { self.mesh.pos(v) };
        if self.folds_sharper_than(INSERT_WEDGE_COS, new, old, pos) {
            return None;
        }
        let kappa = min_kappa(new, pos);
        if kappa < floor {
            return None; // (the distances cost more than the rest)
        }
        let off_input = new.iter().any(|&t| {
            let [x, y, z] = t.map(pos);
            let centroid = [0, 1, 2].map(|k| (x[k] + y[k] + z[k]) / 3.0);
            // input facing the face's way lies under it (a face turned
            // over finds only the input facing the other way nearby; the
            // input's normals at the corners are no reference down a
            // crevice, whose walls stand across them)
            let normal = cross(sub(y, x), sub(z, x));
            if self.projector.project(centroid, Some(normal)).distance > reach {
                return true;
            }
            let mids = t
                .into_iter()
                .filter(|&v| v != m)
                .map(|v| [0, 1, 2].map(|k| (p[k] + pos(v)[k]) / 2.0));
            std::iter::once(centroid)
                .chain(mids)
                .any(|q| !self.projector.within(q, reach))
        });
        if off_input || self.crosses_near(new, old, m, p, near) {
            return None;
        }
        Some(kappa)
    }

    /// Whether a face of `new` (with the new node `m` at p) crosses a live
    /// face of `near` that `new` does not replace.
    fn crosses_near(&self, new: &[[u32; 3]], old: &[u32], m: u32, p: Point, near: &[u32]) -> bool {
        let others: Vec<[u32; 3]> = near
            .iter()
            .filter(|&&g| self.mesh.alive[g as usize] && !old.contains(&g))
            .map(|&g| self.mesh.tris[g as usize])
            .collect();
        // a local copy of the points involved, with m at p
        let mut local: Vec<Point> = Vec::new();
        let mut index = rustc_hash::FxHashMap::default();
        let mut at = |v: u32| {
            *index.entry(v).or_insert_with(|| {
                local.push(if v == m { p } else { self.mesh.pos(v) });
                (local.len() - 1) as u32
            })
        };
        let new: Vec<[u32; 3]> = new.iter().map(|t| t.map(&mut at)).collect();
        let others: Vec<[u32; 3]> = others.iter().map(|t| t.map(&mut at)).collect();
        new.iter()
            .any(|&s| others.iter().any(|&t| faces_cross(&local, s, t)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remesh::kernel::edit_mesh::EditMesh;
    use crate::remesh::optimise::OptStats;
    use crate::remesh::size::Uniform;

    /// An n × n grid of unit squares in z = 0, each in two triangles, with
    /// `k` × `k` steps per square: (nodes, triangles).
    fn grid(n: usize, k: usize) -> (Vec<Point>, Vec<[u32; 3]>) {
        let s = crate::mesh::shapes::square_grid(n as f64, n * k);
        (s.nodes, s.triangles)
    }

    /// The input: a fine grid (4 steps per unit) with the node at
    /// (2.75, 2.25) raised to `height` (a spike a quarter of δ wide); the
    /// mesh: the coarse grid at δ = 1, flat under it. Returns the
    /// optimiser's mesh after the insertion, how many nodes it added, and
    /// the worst distance from the input's nodes to it.
    fn insert_under_spike(height: f64) -> (EditMesh, usize, f64) {
        let (mesh, stats, worst) = insert_under([2.75, 2.25], 4, height, false);
        (mesh, stats.inserted, worst)
    }

    /// `insert_under_spike` with the spike at `at` on a fine grid of `k`
    /// steps per unit (with `lock_all`, every node of the mesh locked); the
    /// optimiser's stats instead of the count.
    fn insert_under(
        at: [f64; 2],
        k: usize,
        height: f64,
        lock_all: bool,
    ) -> (EditMesh, OptStats, f64) {
        let (mut input, input_tris) = grid(4, k);
        let spike = input
            .iter()
            .position(|p| (p[0] - at[0]).abs() < 1e-9 && (p[1] - at[1]).abs() < 1e-9)
            .unwrap();
        input[spike][2] = height;
        let projector = SurfaceProjector::new(&input, &input_tris, 1.0);
        let size = Uniform(1.0);
        let (nodes, tris) = grid(4, 1);
        // the grid's rim is its boundary
        let locked = nodes
            .iter()
            .map(|p| lock_all || p[0] == 0.0 || p[1] == 0.0 || p[0] == 4.0 || p[1] == 4.0)
            .collect();
        let mut opt = Optimiser::new(EditMesh::new(nodes, tris, locked), &projector, &size);
        // the target δ/2
        opt.insert_far_input(&input, &input_tris, &|_| 0.5);
        let (pts, tris, _) = opt.mesh.compact();
        let proj = SurfaceProjector::new(&pts, &tris, 1.0);
        let worst = input
            .iter()
            .map(|&p| proj.project(p, None).distance)
            .fold(0.0, f64::max);
        (opt.mesh, opt.stats, worst)
    }

    /// The worst κ of the live faces.
    fn kappa_min(mesh: &EditMesh) -> f64 {
        (0..mesh.tris.len() as u32)
            .filter(|&f| mesh.alive[f as usize])
            .map(|f| mesh.face_kappa(f))
            .fold(1.0, f64::min)
    }

    /// A slab 1 thick (two sheets of the 4 × 4 grid, z = 0 facing down and
    /// z = 1 facing up), meshed at δ = 1, with a pit 0.45 deep pressed into
    /// it from each side at (2.75, 2.25): the pits' bottoms are 0.1 apart.
    /// Returns how many nodes the insertion adds, with the target 0.5.
    fn pits_from_both_sides() -> usize {
        let (fine, fine_tris) = grid(4, 4);
        let (coarse, coarse_tris) = grid(4, 1);
        let sheets = |nodes: &[Point], tris: &[[u32; 3]], pit: Option<usize>| {
            let n = nodes.len() as u32;
            let mut points: Vec<Point> = nodes.to_vec();
            points.extend(nodes.iter().map(|p| [p[0], p[1], 1.0]));
            if let Some(v) = pit {
                points[v][2] = 0.45;
                points[v + nodes.len()][2] = 0.55;
            }
            // the bottom sheet reversed, so that both face out of the slab
            let mut all: Vec<[u32; 3]> = tris.iter().map(|t| [t[0], t[2], t[1]]).collect();
            all.extend(tris.iter().map(|t| t.map(|v| v + n)));
            (points, all)
        };
        let pit = fine
            .iter()
            .position(|p| (p[0] - 2.75).abs() < 1e-9 && (p[1] - 2.25).abs() < 1e-9);
        let (input, input_tris) = sheets(&fine, &fine_tris, pit);
        let (nodes, tris) = sheets(&coarse, &coarse_tris, None);
        let projector = SurfaceProjector::new(&input, &input_tris, 1.0);
        let size = Uniform(1.0);
        let locked = vec![false; nodes.len()];
        let mut opt = Optimiser::new(EditMesh::new(nodes, tris, locked), &projector, &size);
        opt.insert_far_input(&input, &input_tris, &|_| 0.5)
    }

    #[test]
    fn no_node_goes_next_to_another() {
        // one pit gets its node; the other's bottom is then 0.1 from it
        // (within MIN_GAP × δ), and a wall 0.1 thick would be left
        assert_eq!(pits_from_both_sides(), 1);
    }

    #[test]
    fn a_spike_narrower_than_delta_becomes_a_node() {
        let (mesh, added, worst) = insert_under_spike(0.6);
        assert!(added >= 1, "nothing inserted");
        // the tip is a node now, and the input within the tolerance
        assert!(
            mesh.points
                .iter()
                .any(|p| dist(*p, [2.75, 2.25, 0.6]) < 1e-12),
            "no node on the tip"
        );
        assert!(
            worst <= FIDELITY_TOLERANCE * 0.5,
            "the input stands {worst} off"
        );
        let kappa = kappa_min(&mesh);
        assert!(kappa >= INSERT_MIN_KAPPA, "kappa min {kappa}");
    }

    #[test]
    fn a_spike_beside_a_node_becomes_one_after_its_ring_is_repaired() {
        // on an edge, δ/8 from the node at (3, 3) (0.47 δ away with the
        // spike's height): every split there leaves a sliver
        let at = [2.875, 3.0];
        let (mesh, stats, worst) = insert_under(at, 8, 0.45, false);
        assert_eq!((stats.inserted, stats.inserted_repaired), (1, 1));
        assert!(
            mesh.points
                .iter()
                .any(|p| dist(*p, [at[0], at[1], 0.45]) < 1e-12),
            "no node on the tip"
        );
        assert!(
            worst <= FIDELITY_TOLERANCE * 0.5,
            "the input stands {worst} off"
        );
        let kappa = kappa_min(&mesh);
        assert!(kappa >= INSERT_MIN_KAPPA, "kappa min {kappa}");
    }

    #[test]
    fn a_pit_narrower_than_delta_becomes_a_node() {
        let (_, added, worst) = insert_under_spike(-0.6);
        assert!(added >= 1, "nothing inserted");
        assert!(
            worst <= FIDELITY_TOLERANCE * 0.5,
            "the input stands {worst} off"
        );
    }

    #[test]
    fn nothing_is_inserted_where_the_mesh_is_within_the_target() {
        // 0.35 < 0.8 × 0.5
        let (mesh, added, worst) = insert_under_spike(0.35);
        assert_eq!(added, 0);
        assert_eq!(mesh.points.len(), 25);
        assert!((worst - 0.35).abs() < 1e-12, "{worst}");
    }

    #[test]
    fn a_spike_too_tall_for_good_faces_is_left() {
        // three faces up to 3 δ would be needles: κ below the floor
        let (mesh, added, _) = insert_under_spike(3.0);
        assert_eq!((added, mesh.points.len()), (0, 25));
    }

    #[test]
    fn a_repair_that_cannot_reach_the_floor_is_undone() {
        // the same spike with the ring locked: the sliver stays, so the
        // split is undone and the mesh is the grid as it was
        let (mesh, stats, _) = insert_under([2.875, 3.0], 8, 0.45, true);
        assert_eq!((stats.inserted, stats.inserted_repaired), (0, 0));
        let (nodes, tris) = grid(4, 1);
        assert_eq!(mesh.points, nodes);
        let live: Vec<[u32; 3]> = (0..mesh.tris.len())
            .filter(|&f| mesh.alive[f])
            .map(|f| mesh.tris[f])
            .collect();
        assert_eq!(live, tris);
    }
}
