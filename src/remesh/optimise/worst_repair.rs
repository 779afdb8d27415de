//! The last quality step: a guarded repair of the faces that are still
//! below `REPAIR_BELOW` in the mesh a compound keeps (after the remesh
//! loop: `surface::repair_worst`).
//!
//! Why: the moves before this one never touch feature-line nodes, and keep
//! tethered nodes (`snap_to_far_input`, `insert_far_input`) near their
//! input points, because that is how they keep the mesh on the input's
//! creases and within the Hausdorff target. Where a scan is crumpled
//! (input edges folding by more than 120°, walls a tenth of δ thick),
//! feature lines and tethers crowd together, and faces of
//! κ 0.3–0.6 are left between nodes that no move may touch. Here those
//! rules give way to what they stand for, measured on the spot.
//!
//! For each bad face, worst first, the candidates are: a flip of each of
//! its edges (not a feature segment); a collapse of each edge, either end
//! into the other or both onto the input under the midpoint; a move of
//! each corner, pinned ones included, towards its ring's centroid, the
//! mean apex that makes its faces equilateral, or the apex that makes the
//! bad face equilateral (the full step, half or a quarter, projected onto
//! the input). After each, the nodes around are relaxed and flipped by the
//! optimiser's own rules. The best candidate, by how far the faces around
//! the bad one fall short of `REPAIR_BELOW` ([`Measure::deficit`]), is kept
//! when, over those faces:
//! - that shortfall falls, and their worst κ does not;
//! - no face crosses another at more pairs than before;
//! - no two faces meet at a wedge sharper than before, or than 60°;
//! - no more faces than before lack input facing their way within the
//!   target of their centroid (none is turned over);
//! - sample points of the faces stay within `WORST_REPAIR_MARGIN` × the Hausdorff
//!   target of the input, or no farther than before;
//! - the input's own points around stay within `WORST_REPAIR_MARGIN` × the target of
//!   them, or no farther than before.
//!
//! The input's boundary nodes never move; collapses keep the link
//! condition, so the topology stays; a feature line through a collapsed
//! node runs on through the node it merged into.
//!
//! Input: the Hausdorff target at a point. Output: the mesh with the
//! repairs; how many were made.
//!
//! The faces near an edit come from a [`FaceGrid`] of the mesh, updated
//! after each edit, so a repair costs what its neighbourhood holds.

use super::face_grid::FaceGrid;
use super::Optimiser;
use crate::remesh::params::*;

use crate::mesh::intersect::faces_cross;
use crate::mesh::nearest::closest_on_triangle;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{bounds, cross, dist, dot, sub};
use crate::remesh::kernel::edit_mesh::{min_kappa, normal_cos};
use crate::remesh::kernel::project::SurfaceProjector;
use crate::remesh::size::fidelity::lattice;

/// The optimiser's state at the nodes an edit may touch, to try a
/// candidate and go back: an edit changes only those nodes, the faces
/// around them, and faces it appends.
struct Snapshot {
    nodes: Vec<u32>,
    points: Vec<Point>,
    vfaces: Vec<Vec<u32>>,
    locked: Vec<bool>,
    input_normals: Vec<Point>,
    anchors: Vec<Option<(Point, f64)>>,
    /// The faces around the nodes (all alive).
    faces: Vec<u32>,
    /// How many faces the mesh had: the edit's new ones come after.
    face_count: usize,
    /// The feature segments at the nodes.
    fixed: Vec<[u32; 2]>,
}

/// A point of the input near a bad face, and its distances to the mesh.
struct Sample {
    point: Point,
    /// The Hausdorff target there.
    target: f64,
    /// To the faces away from the bad one (those no edit changes).
    outside: f64,
    /// To the whole mesh, before an edit: after one, the point must stay
    /// within `WORST_REPAIR_MARGIN` × the target of the mesh, or no farther than this.
    before: f64,
}

/// One candidate edit around a bad face.
#[derive(Clone, Copy, Debug)]
enum Edit {
    Flip(u32, u32),
    /// Merge the first node into the second, which goes to the point.
    Collapse(u32, u32, Point),
    Move(u32, Point),
}

/// How a try at one bad face ended.
enum Attempt {
    /// Repaired; the box of the faces it changed, before and after.
    Made((Point, Point)),
    /// No candidate passed the guards; the box of what the try depended on.
    InVain((Point, Point)),
}

/// What the guards measure on the faces around a bad face.
#[derive(Debug, Clone, Copy)]
struct Measure {
    kappa: f64,
    /// How far the faces fall short of `REPAIR_BELOW`: the sum of the
    /// squared shortfalls (a cluster of bad faces improves one at a time,
    /// while its worst may stay where it is).
    deficit: f64,
    /// The smallest cosine between the normals of two faces across an edge.
    sharpest: f64,
    /// Pairs of crossing faces, one of them around the bad face.
    crossings: usize,
    /// Faces with no input facing their way within the target.
    turned: usize,
    /// The largest distance to the input over the target, of the sample
    /// points beyond `WORST_REPAIR_MARGIN` (0 when none is).
    off_input: f64,
}

impl Measure {
    /// Whether `self` (after a candidate) passes the guards against `before`.
    fn keeps(&self, before: &Measure) -> bool {
        self.kappa >= before.kappa
            && self.deficit < before.deficit - WORST_REPAIR_GAIN
            && self.crossings <= before.crossings
            && self.sharpest >= before.sharpest.min(SHARP_WEDGE_COS)
            && self.turned <= before.turned
            && (self.off_input == 0.0 || self.off_input <= before.off_input)
    }
}

impl Optimiser<'_> {
    /// Repair the faces below `REPAIR_BELOW` (see the module's doc);
    /// `target` is the Hausdorff target at a point. Returns the repairs made.
    pub fn repair_worst_faces(&mut self, target: &dyn Fn(Point) -> f64) -> usize {
        let mut repaired = 0;
        let mut grid = self.face_grid();
        // the boxes of the repairs made, in order, and for each face tried
        // in vain, how many repairs there were then and the box its try
        // depended on: it is tried again only once a repair has met that box
        let mut repairs: Vec<(Point, Point)> = Vec::new();
        let mut in_vain: rustc_hash::FxHashMap<u32, (usize, (Point, Point))> = Default::default();
        for _ in 0..WORST_REPAIR_ROUNDS {
            let mut bad: Vec<(f64, u32)> = (0..self.mesh.tris.len() as u32)
                .filter(|&f| self.mesh.alive[f as usize])
                .map(|f| (self.mesh.face_kappa(f), f))
                .filter(|&(k, _)| k < REPAIR_BELOW)
                .collect();
            if bad.is_empty() {
                break;
            }
            bad.sort_by(|x, y| x.0.total_cmp(&y.0));
            let mut any = false;
            for (_, f) in bad {
                if !self.mesh.alive[f as usize] || self.mesh.face_kappa(f) >= REPAIR_BELOW {
                    continue;
                }
                if let Some(&(seen, (lo, hi))) = in_vain.get(&f) {
                    if !repairs[seen..].iter().any(|b| boxes_meet(*b, (lo, hi))) {
                        // (the same try from the same state fails the same way)
                        continue;
                    }
                }
                match self.repair_face(f, target, &mut grid) {
                    Attempt::Made(changed) => {
                        repairs.push(changed);
                        repaired += 1;
                        any = true;
                    }
                    Attempt::InVain(depends_on) => {
                        in_vain.insert(f, (repairs.len(), depends_on));
                    }
                }
            }
            if !any {
                break;
            }
        }
        self.stats.worst_repaired += repaired;
        repaired
    }

    /// A grid of the live faces, cells twice the median edge long.
    fn face_grid(&self) -> FaceGrid {
        let live: Vec<u32> = (0..self.mesh.tris.len() as u32)
            .filter(|&f| self.mesh.alive[f as usize])
            .collect();
        let tris: Vec<[u32; 3]> = live.iter().map(|&f| self.mesh.tris[f as usize]).collect();
        let median = match crate::mesh::stats::median_edge(&self.mesh.points, &tris) {
            m if m > 0.0 => m,
            _ => 1.0,
        };
        let mut grid = FaceGrid::new(2.0 * median);
        for f in live {
            self.insert_face(&mut grid, f);
        }
        grid
    }

    fn insert_face(&self, grid: &mut FaceGrid, f: u32) {
        let (lo, hi) = bounds(self.mesh.face_points(f));
        grid.insert(f, lo, hi);
    }

    /// The live faces whose box meets (lo, hi), sorted.
    fn faces_in_box(&self, grid: &FaceGrid, lo: Point, hi: Point) -> Vec<u32> {
        grid.query(lo, hi)
            .into_iter()
            .filter(|&h| (h as usize) < self.mesh.tris.len() && self.mesh.alive[h as usize])
            .filter(|&h| {
                let (a, b) = bounds(self.mesh.face_points(h));
                (0..3).all(|k| a[k] <= hi[k] && b[k] >= lo[k])
            })
            .collect()
    }

    /// The state at `nodes` (which must hold every node an edit changes
    /// and the corners of every face it kills or makes).
    fn snapshot(&self, nodes: &[u32]) -> Snapshot {
        let at = |v: &u32| *v as usize;
        Snapshot {
            nodes: nodes.to_vec(),
            points: nodes.iter().map(|v| self.mesh.points[at(v)]).collect(),
            vfaces: nodes
                .iter()
                .map(|v| self.mesh.vfaces[at(v)].clone())
                .collect(),
            locked: nodes.iter().map(|v| self.mesh.locked[at(v)]).collect(),
            input_normals: nodes.iter().map(|v| self.input_normals[at(v)]).collect(),
            anchors: nodes.iter().map(|v| self.anchors[at(v)]).collect(),
            faces: self.faces_at(nodes.iter().copied()),
            face_count: self.mesh.tris.len(),
            fixed: self
                .mesh
                .fixed_edges
                .iter()
                .filter(|e| {
                    nodes.binary_search(&e[0]).is_ok() || nodes.binary_search(&e[1]).is_ok()
                })
                .copied()
                .collect(),
        }
    }

    fn restore(&mut self, s: &Snapshot) {
        self.mesh.tris.truncate(s.face_count);
        self.mesh.alive.truncate(s.face_count);
        for &f in &s.faces {
            self.mesh.alive[f as usize] = true;
        }
        for (i, &v) in s.nodes.iter().enumerate() {
            let v = v as usize;
            self.mesh.points[v] = s.points[i];
            self.mesh.vfaces[v].clone_from(&s.vfaces[i]);
            self.mesh.locked[v] = s.locked[i];
            self.input_normals[v] = s.input_normals[i];
            self.anchors[v] = s.anchors[i];
        }
        let nodes = &s.nodes;
        self.mesh
            .fixed_edges
            .retain(|e| nodes.binary_search(&e[0]).is_err() && nodes.binary_search(&e[1]).is_err());
        self.mesh.fixed_edges.extend(s.fixed.iter().copied());
    }

    /// Try every candidate around bad face f; keep the best that passes the
    /// guards.
    fn repair_face(
        &mut self,
        f: u32,
        target: &dyn Fn(Point) -> f64,
        grid: &mut FaceGrid,
    ) -> Attempt {
        let corners = self.mesh.tris[f as usize];
        // the nodes an edit may change (`inner`), and those whose faces
        // it may change (`nodes`): every other face stays as it is
        let inner = self.ring_of(corners);
        let nodes = self.ring_of(inner.iter().copied());
        let old_faces = self.faces_at(nodes.iter().copied());
        let before = self
            .measure(&old_faces, target, grid, None)
            .expect("a measure with no bar to pass");
        let old_tris: Vec<[Point; 3]> = old_faces
            .iter()
            .map(|&g| self.mesh.face_points(g))
            .collect();
        // each input sample's distance to the rest of the mesh, which no
        // edit here changes (up to WORST_REPAIR_FAR × the target: beyond, it is a miss
        // whatever the faces here do), and to the whole mesh; a sample the
        // rest keeps close stays close. Gathered only once a candidate
        // passes the other guards: most bad faces have none that does.
        let mut samples: Option<Vec<Sample>> = None;
        let candidates = self.candidates(f);
        let saved = self.snapshot(&nodes);
        let mut best: Option<(f64, Edit)> = None;
        for &edit in &candidates {
            if !self.apply(edit) {
                self.restore(&saved);
                continue;
            }
            self.polish(&inner);
            let mut faces = self.faces_at(nodes.iter().copied());
            let bar = best.map_or(f64::INFINITY, |(d, _)| d);
            let after = self.measure(&faces, target, grid, Some((&before, bar)));
            if let Some(after) = after.filter(|a| a.keeps(&before)) {
                if samples.is_none() {
                    // measured on the mesh before any edit, then the same
                    // edit and polish again from the same state
                    self.restore(&saved);
                    samples = Some(self.input_samples_around(&old_tris, &old_faces, target, grid));
                    let again = self.apply(edit);
                    debug_assert!(again);
                    self.polish(&inner);
                    faces = self.faces_at(nodes.iter().copied());
                }
                let samples = samples.as_deref().unwrap_or_default();
                let tris: Vec<[Point; 3]> =
                    faces.iter().map(|&g| self.mesh.face_points(g)).collect();
                let spheres: Vec<(Point, f64)> = tris.iter().map(|t| bounding_sphere(*t)).collect();
                let close = samples.iter().all(|s| {
                    let allowed = (WORST_REPAIR_MARGIN * s.target).max(s.before);
                    s.outside <= allowed || any_within(s.point, &tris, &spheres, allowed)
                });
                if close {
                    best = Some((after.deficit, edit));
                }
            }
            self.restore(&saved);
        }
        let (lo, hi) = bounds(old_tris.iter().flatten().copied());
        // the edit and its polish again (the same steps from the same state)
        let Some((_, edit)) = best else {
            // what the try read: the faces and input within WORST_REPAIR_FAR × the
            // target of the region (twice that, for a target that varies)
            let reach = 2.0 * WORST_REPAIR_FAR * target(old_tris[0][0]);
            return Attempt::InVain((lo.map(|x| x - reach), hi.map(|x| x + reach)));
        };
        let made = self.apply(edit);
        debug_assert!(made);
        self.polish(&inner);
        let faces = self.faces_at(nodes.iter().copied());
        for &g in &faces {
            self.insert_face(grid, g);
        }
        let (a, b) = bounds(faces.iter().flat_map(|&g| self.mesh.face_points(g)));
        Attempt::Made((
            [0, 1, 2].map(|k| lo[k].min(a[k])),
            [0, 1, 2].map(|k| hi[k].max(b[k])),
        ))
    }

    /// The input's points near the faces `region` (with corners `old_tris`)
    /// that the rest of the mesh
    /// does not keep within `WORST_REPAIR_MARGIN` × the target, each with its distance
    /// to the rest (up to WORST_REPAIR_FAR × the target) and to the whole mesh.
    fn input_samples_around(
        &self,
        old_tris: &[[Point; 3]],
        region: &[u32],
        target: &dyn Fn(Point) -> f64,
        grid: &FaceGrid,
    ) -> Vec<Sample> {
        let reach = target(old_tris[0][0]);
        let (rest_points, rest_tris) =
            self.faces_near(old_tris, region, WORST_REPAIR_FAR * reach, grid);
        // (cells of about the faces' size: the faces are far larger than
        // the target where the mesh is coarse)
        let cell = crate::mesh::grid::cell_size(&rest_points, &rest_tris, reach);
        let rest = SurfaceProjector::new(&rest_points, &rest_tris, cell);
        self.input_samples_near(old_tris, target)
            .into_iter()
            .filter(|&(point, target)| !rest.within(point, WORST_REPAIR_MARGIN * target))
            .map(|(point, target)| {
                let outside =
                    if rest_tris.is_empty() || !rest.within(point, WORST_REPAIR_FAR * target) {
                        WORST_REPAIR_FAR * target
                    } else {
                        rest.project(point, None).distance
                    };
                let before = nearest(point, old_tris).min(outside);
                Sample {
                    point,
                    target,
                    outside,
                    before,
                }
            })
            .collect()
    }

    /// `nodes` and their neighbours, sorted, each once.
    fn ring_of(&self, nodes: impl IntoIterator<Item = u32>) -> Vec<u32> {
        let mut ring: Vec<u32> = nodes
            .into_iter()
            .flat_map(|v| std::iter::once(v).chain(self.mesh.neighbours(v)))
            .collect();
        ring.sort_unstable();
        ring.dedup();
        ring
    }

    /// The edits to try around bad face f.
    fn candidates(&self, f: u32) -> Vec<Edit> {
        let t = self.mesh.tris[f as usize];
        let mut edits = Vec::new();
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edits.push(Edit::Flip(a, b));
            for (from, to) in [(a, b), (b, a)] {
                if !self.mesh.is_boundary_vertex(from) {
                    edits.push(Edit::Collapse(from, to, self.mesh.pos(to)));
                }
            }
            if !self.mesh.is_boundary_vertex(a) && !self.mesh.is_boundary_vertex(b) {
                let m = super::mid(self.mesh.pos(a), self.mesh.pos(b));
                let foot = self.project(m, self.mesh.vertex_normal(a));
                edits.push(Edit::Collapse(a, b, foot.point));
            }
        }
        for v in t {
            if self.mesh.is_boundary_vertex(v) {
                continue;
            }
            let p = self.mesh.pos(v);
            let normal = self.mesh.vertex_normal(v);
            let aims = [
                Some(self.centroid(v)),
                Some(self.ideal_position(v)),
                self.equilateral_apex(f, v),
            ];
            for aim in aims.into_iter().flatten() {
                let step = sub(aim, p);
                let s = dot(step, normal);
                let tangential = [0, 1, 2].map(|k| step[k] - s * normal[k]);
                for lambda in [1.0, 0.5, 0.25] {
                    let q = [0, 1, 2].map(|k| p[k] + lambda * tangential[k]);
                    edits.push(Edit::Move(v, self.project(q, normal).point));
                }
            }
        }
        edits
    }

    /// Make the edit; false when the mesh refuses it.
    fn apply(&mut self, edit: Edit) -> bool {
        match edit {
            Edit::Flip(a, b) => self.mesh.flip(a, b),
            Edit::Collapse(from, to, p) => {
                if !self.mesh.link_condition(from, to) {
                    return false;
                }
                self.mesh.collapse(from, to, p);
                let foot = self.project(p, self.mesh.vertex_normal(to));
                self.input_normals[to as usize] = self.projector.normal(foot.triangle);
                // a feature line through `from` runs on through `to`
                if self.mesh.locked[from as usize] {
                    self.mesh.locked[to as usize] = true;
                }
                let carried: Vec<[u32; 2]> = self
                    .mesh
                    .fixed_edges
                    .iter()
                    .filter(|e| e.contains(&from))
                    .copied()
                    .collect();
                for e in carried {
                    self.mesh.fixed_edges.remove(&e);
                    let other = if e[0] == from { e[1] } else { e[0] };
                    if other != to {
                        self.mesh.fixed_edges.insert([other.min(to), other.max(to)]);
                    }
                }
                if let Some((_, reach)) = self.anchors[to as usize] {
                    self.anchors[to as usize] = Some((p, reach));
                }
                true
            }
            Edit::Move(v, p) => {
                let foot = self.project(p, self.mesh.vertex_normal(v));
                self.place(v, foot.point, foot.triangle);
                // a tethered node stays tethered, where it is now
                if let Some((_, reach)) = self.anchors[v as usize] {
                    self.anchors[v as usize] = Some((foot.point, reach));
                }
                true
            }
        }
    }

    /// The optimiser's own relaxation and flips, around the edited nodes.
    fn polish(&mut self, inner: &[u32]) {
        for _ in 0..2 {
            for &v in inner {
                self.relax(v, true);
            }
            // (edges at an inner node: their flips make faces on `nodes`)
            let mut edges: Vec<[u32; 2]> = self
                .faces_at(inner.iter().copied())
                .into_iter()
                .flat_map(|g| {
                    let t = self.mesh.tris[g as usize];
                    (0..3).map(move |k| [t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3])])
                })
                .filter(|e| {
                    inner.binary_search(&e[0]).is_ok() || inner.binary_search(&e[1]).is_ok()
                })
                .collect();
            edges.sort_unstable();
            edges.dedup();
            for [a, b] in edges {
                self.try_flip_quality(a, b);
            }
        }
    }

    /// The guards' figures over `faces` (live faces, as the mesh is now,
    /// which go into `grid` as they are).
    /// With `bar` (the measure before the edit, and the smallest deficit
    /// of a candidate kept so far), None as soon as a guard of
    /// [`Measure::keeps`] fails or the deficit is not below that smallest
    /// one: the costlier figures (crossings, then the faces against the
    /// input) are measured only for a candidate the cheaper ones let pass.
    fn measure(
        &self,
        faces: &[u32],
        target: &dyn Fn(Point) -> f64,
        grid: &mut FaceGrid,
        bar: Option<(&Measure, f64)>,
    ) -> Option<Measure> {
        for &g in faces {
            self.insert_face(grid, g);
        }
        let tris: Vec<[u32; 3]> = faces.iter().map(|&g| self.mesh.tris[g as usize]).collect();
        let kappa = min_kappa(&tris, |v| self.mesh.pos(v));
        let deficit: f64 = faces
            .iter()
            .map(|&g| (REPAIR_BELOW - self.mesh.face_kappa(g)).max(0.0).powi(2))
            .sum();
        if let Some((before, best)) = bar {
            if kappa < before.kappa
                || deficit >= before.deficit - WORST_REPAIR_GAIN
                || deficit >= best
            {
                return None;
            }
        }
        let mut sharpest = 1.0f64;
        for &g in faces {
            let t = self.mesh.tris[g as usize];
            for k in 0..3 {
                for h in self.mesh.edge_faces(t[k], t[(k + 1) % 3]) {
                    if h != g {
                        let c = normal_cos(self.mesh.face_normal(g), self.mesh.face_normal(h));
                        sharpest = sharpest.min(c);
                    }
                }
            }
        }
        // crossings with any face that reaches into the faces' box
        let (lo, hi) = bounds(tris.iter().flatten().map(|&v| self.mesh.pos(v)));
        let others = self.faces_in_box(grid, lo, hi);
        let boxes: Vec<(Point, Point)> = others
            .iter()
            .map(|&h| bounds(self.mesh.face_points(h)))
            .collect();
        let mut crossings = 0;
        for &g in faces {
            let (lo, hi) = bounds(self.mesh.face_points(g));
            for (&h, (a, b)) in others.iter().zip(&boxes) {
                // each pair once: the faces around count with a smaller one
                if h == g || (faces.binary_search(&h).is_ok() && h < g) {
                    continue;
                }
                if (0..3).any(|k| a[k] > hi[k] || b[k] < lo[k]) {
                    continue;
                }
                if faces_cross(
                    &self.mesh.points,
                    self.mesh.tris[g as usize],
                    self.mesh.tris[h as usize],
                ) {
                    crossings += 1;
                }
            }
        }
        if let Some((before, _)) = bar {
            if crossings > before.crossings || sharpest < before.sharpest.min(SHARP_WEDGE_COS) {
                return None;
            }
        }
        let mut turned = 0;
        let mut off_input = 0.0f64;
        for &g in faces {
            let corners = self.mesh.face_points(g);
            let (away, off) = self.face_against_input(corners, target, grid);
            turned += usize::from(away);
            off_input = off_input.max(off);
        }
        Some(Measure {
            kappa,
            deficit,
            sharpest,
            crossings,
            turned,
            off_input,
        })
    }

    /// Whether a face (its corners) lacks input facing its way within the
    /// target of its centroid, and how far its sample points beyond
    /// `WORST_REPAIR_MARGIN` × the target lie from the input (over the target; 0 when
    /// none does). A face depends on its corners only, and most faces
    /// around an edit are the same before and after it, so the answers are
    /// kept in `grid` by corner positions.
    fn face_against_input(
        &self,
        corners: [Point; 3],
        target: &dyn Fn(Point) -> f64,
        grid: &mut FaceGrid,
    ) -> (bool, f64) {
        let key = corners.map(|p| p.map(f64::to_bits));
        if let Some(&known) = grid.memo.get(&key) {
            return known;
        }
        let [a, b, c] = corners;
        let centroid = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
        let normal = cross(sub(b, a), sub(c, a));
        let away = self.projector.project(centroid, Some(normal)).distance > target(centroid);
        let mut off_input = 0.0f64;
        let mut check = |q: Point| {
            let t = target(q);
            if !self.projector.within(q, WORST_REPAIR_MARGIN * t) {
                off_input = off_input.max(self.projector.project(q, None).distance / t);
            }
        };
        check(centroid);
        lattice(a, b, c, 0.25 * target(centroid), &mut check);
        grid.memo.insert(key, (away, off_input));
        (away, off_input)
    }

    /// The live faces, other than `region`, that reach within `reach` of
    /// the box around `tris`: their corners, three per face, and the faces.
    fn faces_near(
        &self,
        tris: &[[Point; 3]],
        region: &[u32],
        reach: f64,
        grid: &FaceGrid,
    ) -> (Vec<Point>, Vec<[u32; 3]>) {
        let (lo, hi) = bounds(tris.iter().flatten().copied());
        let (lo, hi) = (lo.map(|x| x - reach), hi.map(|x| x + reach));
        let points: Vec<Point> = self
            .faces_in_box(grid, lo, hi)
            .into_iter()
            .filter(|h| region.binary_search(h).is_err())
            .flat_map(|h| self.mesh.face_points(h))
            .collect();
        let faces = (0..points.len() as u32 / 3)
            .map(|f| [3 * f, 3 * f + 1, 3 * f + 2])
            .collect();
        (points, faces)
    }

    /// Points of the input near triangles `tris` (its nodes, and a lattice
    /// a quarter of the target apart on its triangles larger than that),
    /// each with the target there.
    fn input_samples_near(
        &self,
        tris: &[[Point; 3]],
        target: &dyn Fn(Point) -> f64,
    ) -> Vec<(Point, f64)> {
        let (lo, hi) = bounds(tris.iter().flatten().copied());
        let reach = target(super::mid(lo, hi));
        // (a point the faces miss by up to WORST_REPAIR_FAR × the target lies this near)
        let (lo, hi) = (
            lo.map(|x| x - WORST_REPAIR_FAR * reach),
            hi.map(|x| x + WORST_REPAIR_FAR * reach),
        );
        let inside = |p: Point| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]);
        let mut samples = Vec::new();
        let mut corners = rustc_hash::FxHashSet::default();
        for t in self.projector.triangles_in_box(lo, hi) {
            let [a, b, c] = self.projector.triangle_points(t);
            let mut add = |p: Point| {
                if inside(p) {
                    samples.push((p, target(p)));
                }
            };
            // (each node once, not once per triangle around it)
            for (v, p) in self.projector.triangle_nodes(t).into_iter().zip([a, b, c]) {
                if corners.insert(v) {
                    add(p);
                }
            }
            // (a small triangle's corners are samples enough)
            let spacing = 0.25 * reach;
            if dist(a, b).max(dist(b, c)).max(dist(c, a)) > spacing {
                lattice(a, b, c, spacing, add);
            }
        }
        samples
    }
}

/// The distance from p to the nearest of `tris` (infinite when none).
fn nearest(p: Point, tris: &[[Point; 3]]) -> f64 {
    tris.iter()
        .map(|&[a, b, c]| dist(p, closest_on_triangle(p, a, b, c)))
        .fold(f64::INFINITY, f64::min)
}

/// A sphere around a triangle: its centroid and the farthest corner.
fn bounding_sphere([a, b, c]: [Point; 3]) -> (Point, f64) {
    let g = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
    (g, dist(g, a).max(dist(g, b)).max(dist(g, c)))
}

/// Whether some triangle of `tris` (with their `spheres`) lies within `r`
/// of p: the first one found ends the search, and a triangle whose sphere
/// is farther needs no exact test.
fn any_within(p: Point, tris: &[[Point; 3]], spheres: &[(Point, f64)], r: f64) -> bool {
    tris.iter().zip(spheres).any(|(&[a, b, c], &(g, radius))| {
        dist(p, g) - radius <= r && dist(p, closest_on_triangle(p, a, b, c)) <= r
    })
}

/// Whether two boxes overlap.
fn boxes_meet((a, b): (Point, Point), (lo, hi): (Point, Point)) -> bool {
    (0..3).all(|k| a[k] <= hi[k] && b[k] >= lo[k])
}

#[cfg(test)]
mod tests;
