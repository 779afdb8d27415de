//! Optimisation of the stitched mesh in 3-D, on the input surface (step 4 of
//! the issue).
//!
//! Two stages. Sizing (a few rounds): split edges longer than 4/3 δ, collapse
//! edges shorter than 4/5 δ, flip edges towards valence 6, relax nodes
//! tangentially. Quality (until nothing improves): flips that raise the
//! smaller κ of the two faces, node moves that raise the worst κ of the star,
//! and collapses of the short edge of a bad face. Every moved or new node is
//! projected onto the input surface; nodes on the input's boundary never move;
//! chart interfaces are not special here, so the cuts leave no seam.

use crate::mesh::intersect::crossing_pairs;
use crate::mesh::quality::gamma;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dist, dot, norm, sub};
use crate::remesh::kernel::edit_mesh::{min_kappa, normal_cos, EditMesh};
use crate::remesh::kernel::project::SurfaceProjector;
use crate::remesh::size::SizeField;
use rayon::prelude::*;

mod face_grid;
mod far_insert;
mod flips;
mod snap;
mod untangle;
mod worst_repair;

pub(crate) use crate::remesh::params::REPAIR_BELOW;
use crate::remesh::params::*;

/// What the optimiser did, for the report.
#[derive(Debug, Clone, Default)]
pub struct OptStats {
    pub splits: usize,
    pub collapses: usize,
    pub flips: usize,
    pub moves: usize,
    /// Input points made nodes by `insert_far_input` (not in `splits`).
    pub inserted: usize,
    /// Of those, the ones whose faces reached κ ≥ 0.7 only after their
    /// ring was relaxed and flipped.
    pub inserted_repaired: usize,
    /// Faces below κ 0.7 mended by `repair_worst_faces` at the end.
    pub worst_repaired: usize,
}

pub struct Optimiser<'a> {
    pub mesh: EditMesh,
    pub projector: &'a SurfaceProjector<'a>,
    pub size: &'a dyn SizeField,
    pub stats: OptStats,
    /// For every node, the unit normal of the input triangle under it: the
    /// reference a new face is checked against, so that many small
    /// rotations (each allowed against the face it replaces) cannot add up
    /// to a face turned over against the input.
    input_normals: Vec<Point>,
    /// Nodes pulled onto a far input point by `snap_to_far_input`: that
    /// point and how far the node may move from it. Tethered instead of
    /// locked, so they still take part in the quality moves: on a voxel
    /// staircase they are a sixth of the nodes, and locked they would hold
    /// the κ mean down.
    anchors: Vec<Option<(Point, f64)>>,
    /// Where δ exceeds this, `split_deviating_faces` keeps the mesh to the
    /// input as it would be kept at this size (infinite: never). The
    /// Hausdorff target is min(δ/2, 0.5 % of the diagonal): where a script
    /// asks for δ above 1 % of the diagonal, δ/2 alone would let the mesh cut
    /// the input's creases by more than the target.
    pub fidelity_size: f64,
    /// δ as asked, before the size field's refinements (the size field
    /// itself where None): the chordal error the field allows is a fraction
    /// of it, and so is the standoff a flip may make (`flip_keeps_to_input`).
    pub requested: Option<&'a dyn SizeField>,
}

fn mid(a: Point, b: Point) -> Point {
    [0, 1, 2].map(|k| (a[k] + b[k]) / 2.0)
}

impl<'a> Optimiser<'a> {
    pub fn new(
        mesh: EditMesh,
        projector: &'a SurfaceProjector<'a>,
        size: &'a dyn SizeField,
    ) -> Self {
        // the input triangle under each node, on the side the mesh faces
        // (where two sheets of the input are close, the nearest triangle
        // alone may belong to the other one)
        let input_normals = (0..mesh.points.len() as u32)
            .map(|v| {
                let hint = mesh.vertex_normal(v);
                let hint = (hint != [0.0; 3]).then_some(hint);
                projector.normal(projector.project(mesh.pos(v), hint).triangle)
            })
            .collect();
        let anchors = vec![None; mesh.points.len()];
        Optimiser {
            mesh,
            projector,
            size,
            anchors,
            stats: OptStats::default(),
            input_normals,
            fidelity_size: f64::INFINITY,
            requested: None,
        }
    }

    /// Move node v to p, which lies on the input triangle `triangle`.
    fn place(&mut self, v: u32, p: Point, triangle: u32) {
        self.mesh.points[v as usize] = p;
        self.input_normals[v as usize] = self.projector.normal(triangle);
    }

    /// Whether v must stay (a locked node) or may only move near its anchor:
    /// either way it is not collapsed away or merged into another.
    fn pinned(&self, v: u32) -> bool {
        self.mesh.locked[v as usize] || self.anchors[v as usize].is_some()
    }

    /// Whether v may move to p: free, or tethered within reach of its anchor.
    fn may_move_to(&self, v: u32, p: Point) -> bool {
        match self.anchors[v as usize] {
            Some((anchor, reach)) => dist(anchor, p) <= reach,
            None => !self.mesh.locked[v as usize],
        }
    }

    /// `p`, or for a tethered node the point nearest to it within
    /// `TETHER_ROOM` × its reach.
    fn within_tether(&self, v: u32, p: Point) -> Point {
        let Some((anchor, reach)) = self.anchors[v as usize] else {
            return p;
        };
        let d = dist(anchor, p);
        if d <= TETHER_ROOM * reach {
            return p;
        }
        let s = TETHER_ROOM * reach / d;
        [0, 1, 2].map(|k| anchor[k] + s * (p[k] - anchor[k]))
    }

    /// The cosine between triangle t's normal and the input's normal under
    /// its free corners (1 when all are locked); `at` overrides one corner's
    /// position and normal.
    fn input_cos(&self, t: [u32; 3], at: Option<(u32, Point, Point)>) -> f64 {
        let pos = |v: u32| match at {
            Some((w, p, _)) if w == v => p,
            _ => self.mesh.pos(v),
        };
        let nrm = |v: u32| match at {
            Some((w, _, n)) if w == v => n,
            _ => self.input_normals[v as usize],
        };
        // a locked node sits on a feature line or the boundary, where the
        // input's normal jumps: the triangle found under it may belong to
        // the other side of a sharp crease, so it is no reference
        let reference = t
            .into_iter()
            // (a node being created is not in `locked` yet, and is free)
            .filter(|&v| !self.mesh.locked.get(v as usize).is_some_and(|&l| l))
            .map(nrm)
            .fold([0.0; 3], |s, m| [s[0] + m[0], s[1] + m[1], s[2] + m[2]]);
        if reference == [0.0; 3] {
            return 1.0;
        }
        let [x, y, z] = t.map(pos);
        normal_cos(cross(sub(y, x), sub(z, x)), reference)
    }

    /// How far against the input the faces replacing `old` may turn:
    /// MIN_INPUT_NORMAL_COS, or the worst of `old` where that is already
    /// turned over (so a fold that came out of the (u,v) meshing can still
    /// be undone step by step, and nothing gets worse).
    fn input_floor(&self, old: impl IntoIterator<Item = [u32; 3]>) -> f64 {
        old.into_iter()
            .map(|t| self.input_cos(t, None))
            .fold(MIN_INPUT_NORMAL_COS, f64::min)
    }

    fn delta(&self, a: u32, b: u32) -> f64 {
        self.size.size(mid(self.mesh.pos(a), self.mesh.pos(b)))
    }

    fn project(&self, p: Point, normal: Point) -> crate::remesh::kernel::project::Foot {
        self.projector.project(p, Some(normal))
    }

    /// The three edges of triangle t, shortest first.
    fn edges_by_length(&self, t: [u32; 3]) -> [[u32; 2]; 3] {
        let mut edges = [0, 1, 2].map(|k| [t[k], t[(k + 1) % 3]]);
        edges.sort_by(|x, y| {
            let len = |e: &[u32; 2]| dist(self.mesh.pos(e[0]), self.mesh.pos(e[1]));
            len(x).total_cmp(&len(y))
        });
        edges
    }

    /// The whole schedule: `rounds` of sizing, then quality passes.
    pub fn run(&mut self, rounds: usize) {
        for _ in 0..rounds {
            self.split_long();
            self.collapse_short(0.0);
            self.flip_valence();
            self.smooth(false);
            self.smooth(false);
        }
        self.improve_quality();
    }

    /// Flips, node moves and collapses until nothing improves (at most 8 rounds).
    pub fn improve_quality(&mut self) {
        for _ in 0..8 {
            let changed = self.remove_valence_three()
                + self.split_flat_cliques()
                + self.flip_quality()
                + self.smooth(true)
                + self.collapse_bad(0.5);
            if changed == 0 {
                break;
            }
        }
    }

    pub fn split_long(&mut self) -> usize {
        let mut n = 0;
        for [a, b] in self.mesh.edges() {
            let (pa, pb) = (self.mesh.pos(a), self.mesh.pos(b));
            if dist(pa, pb) > SPLIT_LONGER_THAN * self.delta(a, b) && self.try_split(a, b) {
                n += 1;
            }
        }
        self.stats.splits += n;
        n
    }

    /// Split edge ab at its midpoint projected onto the input, unless it is
    /// on a boundary or feature line or the new faces would fold.
    fn try_split(&mut self, a: u32, b: u32) -> bool {
        self.try_split_keeping(a, b, 0.0)
    }

    /// `try_split`, also refused when a new face's κ would fall below
    /// `min_kappa` or a new face would meet a neighbour at a sharp wedge
    /// (`folds_sharply`); `min_kappa` 0 checks neither.
    fn try_split_keeping(&mut self, a: u32, b: u32, min_kappa: f64) -> bool {
        let (pa, pb) = (self.mesh.pos(a), self.mesh.pos(b));
        let fs = self.mesh.edge_faces(a, b);
        if fs.len() != 2 || self.mesh.is_fixed(a, b) {
            return false; // boundary and feature lines keep their discretisation
        }
        let normal = {
            let (n1, n2) = (self.mesh.face_normal(fs[0]), self.mesh.face_normal(fs[1]));
            [n1[0] + n2[0], n1[1] + n2[1], n1[2] + n2[2]]
        };
        let foot = self.project(mid(pa, pb), normal);
        let (p, n_in) = (foot.point, self.projector.normal(foot.triangle));
        // the four new faces must keep the orientation of the two old
        // ones: a midpoint that lands on a nearby other part of the
        // surface (two vessels side by side) would build a membrane
        let m = self.mesh.points.len() as u32;
        let pos = |v: u32| if v == m { p } else { self.mesh.pos(v) };
        let floor = self.input_floor(fs.iter().map(|&f| self.mesh.tris[f as usize]));
        let Some(halves) = self.mesh.split_result(a, b, m) else {
            return false;
        };
        let folds = halves.iter().any(|(f, pair)| {
            let old = self.mesh.face_normal(*f);
            pair.iter().any(|t| {
                let [x, y, z] = t.map(pos);
                normal_cos(cross(sub(y, x), sub(z, x)), old) < MIN_NORMAL_COS
                    || self.input_cos(*t, Some((m, p, n_in))) < floor
            })
        });
        if folds {
            return false;
        }
        if min_kappa > 0.0 {
            let new: Vec<[u32; 3]> = halves.iter().flat_map(|(_, pair)| *pair).collect();
            if crate::remesh::kernel::edit_mesh::min_kappa(&new, pos) < min_kappa
                || self.folds_sharply(&new, &fs, pos)
            {
                return false;
            }
        }
        if self.mesh.split(a, b, p).is_some() {
            self.input_normals.push(n_in);
            self.anchors.push(None);
            return true;
        }
        false
    }

    /// Whether faces `new` (replacing `old`) meet one another, or the faces
    /// around them, at a wedge sharper than `SHARP_WEDGE_COS`: a node put
    /// on a thin fin of the input makes one, and the volume mesh must then
    /// hold a flat tetrahedron on its two faces.
    fn folds_sharply(&self, new: &[[u32; 3]], old: &[u32], pos: impl Fn(u32) -> Point) -> bool {
        self.folds_sharper_than(SHARP_WEDGE_COS, new, old, pos)
    }

    /// `folds_sharply` at a wedge whose normals' cosine is below `limit`.
    fn folds_sharper_than(
        &self,
        limit: f64,
        new: &[[u32; 3]],
        old: &[u32],
        pos: impl Fn(u32) -> Point,
    ) -> bool {
        let normal = |t: [u32; 3]| {
            let [x, y, z] = t.map(&pos);
            cross(sub(y, x), sub(z, x))
        };
        new.iter().enumerate().any(|(i, &t)| {
            (0..3).any(|k| {
                let (u, w) = (t[k], t[(k + 1) % 3]);
                let beside = new
                    .iter()
                    .enumerate()
                    .find(|&(j, s)| j != i && s.contains(&u) && s.contains(&w))
                    .map(|(_, &s)| normal(s))
                    .or_else(|| {
                        self.mesh
                            .edge_faces(u, w)
                            .into_iter()
                            .find(|f| !old.contains(f))
                            .map(|f| normal(self.mesh.tris[f as usize]))
                    });
                beside.is_some_and(|n| normal_cos(normal(t), n) < limit)
            })
        })
    }

    /// Try merging a into b at p; accepted when the new faces keep their
    /// orientation, no new edge exceeds 4/3 δ, and the worst κ of the new
    /// faces is at least `min_quality` (or not below the old worst).
    fn try_collapse(
        &mut self,
        a: u32,
        b: u32,
        (p, n_in): (Point, Point),
        min_quality: f64,
        check_length: bool,
    ) -> bool {
        if self.pinned(a) || !self.mesh.link_condition(a, b) {
            return false;
        }
        let result = self.mesh.collapse_result(a, b);
        let mut old_faces: Vec<[u32; 3]> = self.mesh.vfaces[a as usize]
            .iter()
            .map(|&f| self.mesh.tris[f as usize])
            .collect();
        old_faces.extend(
            self.mesh.vfaces[b as usize]
                .iter()
                .map(|&f| self.mesh.tris[f as usize]),
        );
        let pos = |v: u32| if v == b { p } else { self.mesh.pos(v) };
        let floor = self.input_floor(old_faces.iter().copied());
        for (f, t) in &result {
            let [x, y, z] = t.map(pos);
            let n_new = cross(sub(y, x), sub(z, x));
            if normal_cos(n_new, self.mesh.face_normal(*f)) < MIN_NORMAL_COS
                || self.input_cos(*t, Some((b, p, n_in))) < floor
            {
                return false;
            }
            if check_length {
                for &w in t {
                    if w != b
                        && dist(pos(w), p) > SPLIT_LONGER_THAN * self.size.size(mid(pos(w), p))
                    {
                        return false;
                    }
                }
            }
        }
        // b's other faces move with b too
        for &f in &self.mesh.vfaces[b as usize] {
            let t = self.mesh.tris[f as usize];
            if t.contains(&a) {
                continue;
            }
            let [x, y, z] = t.map(pos);
            if normal_cos(cross(sub(y, x), sub(z, x)), self.mesh.face_normal(f)) < MIN_NORMAL_COS
                || self.input_cos(t, Some((b, p, n_in))) < floor
            {
                return false;
            }
        }
        let mut new_faces: Vec<[u32; 3]> = result.iter().map(|(_, t)| *t).collect();
        new_faces.extend(
            self.mesh.vfaces[b as usize]
                .iter()
                .map(|&f| self.mesh.tris[f as usize])
                .filter(|t| !t.contains(&a)),
        );
        let q_new = min_kappa(&new_faces, pos);
        let q_old = min_kappa(&old_faces, |v| self.mesh.pos(v));
        if q_new < min_quality.min(q_old) {
            return false;
        }
        self.mesh.collapse(a, b, p);
        self.input_normals[b as usize] = n_in;
        true
    }

    /// Where the merged node goes (with the input normal there): on a
    /// locked end, else the projected midpoint.
    fn collapse_target(&self, a: u32, b: u32) -> Option<(u32, u32, (Point, Point))> {
        let (la, lb) = (self.pinned(a), self.pinned(b));
        let at = |v: u32| (self.mesh.pos(v), self.input_normals[v as usize]);
        match (la, lb) {
            (true, true) => None,
            (true, false) => Some((b, a, at(a))),
            (false, true) => Some((a, b, at(b))),
            (false, false) => {
                let p = mid(self.mesh.pos(a), self.mesh.pos(b));
                let foot = self.project(p, self.mesh.vertex_normal(a));
                Some((a, b, (foot.point, self.projector.normal(foot.triangle))))
            }
        }
    }

    pub fn collapse_short(&mut self, min_quality: f64) -> usize {
        let mut n = 0;
        for [a, b] in self.mesh.edges() {
            if self.mesh.edge_faces(a, b).is_empty() {
                continue; // gone already
            }
            if dist(self.mesh.pos(a), self.mesh.pos(b)) >= COLLAPSE_SHORTER_THAN * self.delta(a, b)
            {
                continue;
            }
            if let Some((from, to, p)) = self.collapse_target(a, b) {
                if self.try_collapse(from, to, p, min_quality, true) {
                    n += 1;
                }
            }
        }
        self.stats.collapses += n;
        n
    }

    /// Star quality of v if it sat at p (where the input's normal is
    /// `n_in`), or None when a face would fold.
    fn star_quality(&self, v: u32, p: Point, n_in: Point) -> Option<f64> {
        let mut q = 1.0f64;
        let floor = self.input_floor(
            self.mesh.vfaces[v as usize]
                .iter()
                .map(|&f| self.mesh.tris[f as usize]),
        );
        for &f in &self.mesh.vfaces[v as usize] {
            let t = self.mesh.tris[f as usize];
            let [x, y, z] = t.map(|w| if w == v { p } else { self.mesh.pos(w) });
            let n_new = cross(sub(y, x), sub(z, x));
            if normal_cos(n_new, self.mesh.face_normal(f)) < MIN_NORMAL_COS
                || self.input_cos(t, Some((v, p, n_in))) < floor
            {
                return None;
            }
            q = q.min(crate::mesh::quality::kappa(x, y, z));
        }
        Some(q)
    }

    /// Tangential relaxation of every free node. With `quality_only`, a node
    /// moves only when its star's worst κ is below 0.9 and the move raises it.
    pub fn smooth(&mut self, quality_only: bool) -> usize {
        let mut n = 0;
        for v in 0..self.mesh.points.len() as u32 {
            if self.relax(v, quality_only) {
                n += 1;
            }
        }
        self.stats.moves += n;
        n
    }

    /// Move free node v towards the centroid of its ring, along the surface
    /// (with `quality_only`: to the best of a few candidates, and only when
    /// that raises its star's worst κ). Whether it moved.
    fn relax(&mut self, v: u32, quality_only: bool) -> bool {
        if self.mesh.locked[v as usize] || self.mesh.vfaces[v as usize].is_empty() {
            return false;
        }
        // sizing moves would drag a tethered node away from its anchor
        if !quality_only && self.anchors[v as usize].is_some() {
            return false;
        }
        let p = self.mesh.pos(v);
        // (a sizing move is made whatever the star's quality was)
        let q_old = if quality_only {
            self.star_quality(v, p, self.input_normals[v as usize])
                .unwrap_or(0.0)
        } else {
            0.0
        };
        if quality_only && q_old >= SMOOTH_GOOD_ENOUGH {
            return false;
        }
        let normal = self.mesh.vertex_normal(v);
        let mut candidates = vec![self.centroid(v)];
        if quality_only {
            candidates.push(self.ideal_position(v));
            // the worst face alone: where a bad star is limited by one
            // face (two of its corners on a locked line), part of the
            // way towards its equilateral apex may be best
            let worst = self.mesh.vfaces[v as usize]
                .iter()
                .copied()
                .min_by(|&f, &g| self.mesh.face_kappa(f).total_cmp(&self.mesh.face_kappa(g)));
            if q_old < WORST_FACE_KAPPA {
                if let Some(apex) = worst.and_then(|f| self.equilateral_apex(f, v)) {
                    candidates.push(apex);
                }
            }
        }
        let mut best: Option<(Point, u32, f64)> = None;
        for c in candidates {
            let step = sub(c, p);
            let tangential = {
                let s = dot(step, normal);
                [0, 1, 2].map(|k| step[k] - s * normal[k])
            };
            for lambda in [1.0, 0.5, 0.25] {
                let target =
                    self.within_tether(v, [0, 1, 2].map(|k| p[k] + lambda * tangential[k]));
                let foot = self.project(target, normal);
                if !self.may_move_to(v, foot.point) {
                    continue;
                }
                let n_in = self.projector.normal(foot.triangle);
                let Some(quality) = self.star_quality(v, foot.point, n_in) else {
                    continue;
                };
                if best.is_none_or(|(_, _, b)| quality > b) {
                    best = Some((foot.point, foot.triangle, quality));
                }
                if !quality_only {
                    break;
                }
            }
        }
        if let Some((q, triangle, quality)) = best {
            if !quality_only || quality > q_old + SMOOTH_GAIN {
                self.place(v, q, triangle);
                return true;
            }
        }
        false
    }

    /// Area-weighted centroid of the one-ring's face centroids.
    fn centroid(&self, v: u32) -> Point {
        let mut c = [0.0; 3];
        let mut w = 0.0;
        for &f in &self.mesh.vfaces[v as usize] {
            let [x, y, z] = self.mesh.face_points(f);
            let a = norm(self.mesh.face_normal(f)).max(1e-300);
            for k in 0..3 {
                c[k] += a * (x[k] + y[k] + z[k]) / 3.0;
            }
            w += a;
        }
        c.map(|x| x / w)
    }

    /// The mean, over v's faces, of the apex that would make each face
    /// equilateral on its opposite edge (in the face's plane).
    fn ideal_position(&self, v: u32) -> Point {
        let mut c = [0.0; 3];
        let mut count = 0.0;
        for &f in &self.mesh.vfaces[v as usize] {
            if let Some(apex) = self.equilateral_apex(f, v) {
                for k in 0..3 {
                    c[k] += apex[k];
                }
                count += 1.0;
            }
        }
        if count == 0.0 {
            return self.mesh.pos(v);
        }
        c.map(|x| x / count)
    }

    /// Where v would make face f equilateral on its opposite edge, in the
    /// face's plane (None for a degenerate face).
    fn equilateral_apex(&self, f: u32, v: u32) -> Option<Point> {
        let t = self.mesh.tris[f as usize];
        let k = t.iter().position(|&w| w == v).expect("v in face");
        let (x, y) = (self.mesh.pos(t[(k + 1) % 3]), self.mesh.pos(t[(k + 2) % 3]));
        let n = self.mesh.face_normal(f);
        let ln = norm(n);
        if ln == 0.0 {
            return None;
        }
        // in-plane direction from edge xy towards v (faces are (v, x, y) counter-clockwise)
        let perp = cross(n.map(|a| a / ln), sub(y, x));
        let m = mid(x, y);
        let h = 3f64.sqrt() / 2.0;
        Some([0, 1, 2].map(|k| m[k] + h * perp[k]))
    }

    /// Remove interior nodes with three faces whose cone is sharp, replacing
    /// them by the one face on their neighbours. No flip can raise a valence
    /// of 3, and such a node is a corner of the surface: the volume mesh must
    /// hold the tetrahedron of the node and its ring, with three faces on the
    /// boundary, which is flat where the cone is sharp (a one-voxel fin). Only nodes whose tetrahedron has γ < `SHARP_CORNER_GAMMA` go,
    /// and only when the node stands within δ/2 of its neighbours' plane (the
    /// Hausdorff budget), the new face does not turn against the input and
    /// its κ is at least min(0.5, the old worst).
    pub fn remove_valence_three(&mut self) -> usize {
        let mut n = 0;
        for v in 0..self.mesh.points.len() as u32 {
            let faces = &self.mesh.vfaces[v as usize];
            if faces.len() != 3 || self.pinned(v) || self.mesh.is_boundary_vertex(v) {
                continue;
            }
            let old: Vec<[u32; 3]> = faces.iter().map(|&f| self.mesh.tris[f as usize]).collect();
            let ring = self.mesh.neighbours(v);
            let Some(&w) = ring.iter().find(|&&w| self.mesh.link_condition(v, w)) else {
                continue;
            };
            let [(_, t)] = self.mesh.collapse_result(v, w)[..] else {
                continue;
            };
            let [x, y, z] = t.map(|u| self.mesh.pos(u));
            let m = cross(sub(y, x), sub(z, x));
            let area2 = norm(m);
            if area2 == 0.0 {
                continue;
            }
            let p = self.mesh.pos(v);
            let height = dot(sub(p, x), m).abs() / area2;
            if gamma(p, x, y, z).abs() >= SHARP_CORNER_GAMMA || height > 0.5 * self.size.size(p) {
                continue;
            }
            let floor = self.input_floor(old.iter().copied());
            let q_old = min_kappa(&old, |u| self.mesh.pos(u));
            if self.input_cos(t, None) < floor
                || min_kappa(&[t], |u| self.mesh.pos(u)) < q_old.min(0.5)
            {
                continue;
            }
            self.mesh.collapse(v, w, self.mesh.pos(w));
            n += 1;
        }
        self.stats.collapses += n;
        n
    }

    /// Split edges ab whose two apexes c, d are joined by an edge of their
    /// own, when the tetrahedron abcd is flat (γ < `SHARP_CORNER_GAMMA`): all
    /// six of its edges are on the surface, so no flip can remove it and the
    /// volume mesh must keep it as an element (a fold of a voxel staircase
    /// makes one). A node on ab breaks the four-clique.
    pub fn split_flat_cliques(&mut self) -> usize {
        let mut n = 0;
        for [a, b] in self.mesh.edges() {
            let Some((_, c, _, d)) = self.mesh.apexes(a, b) else {
                continue;
            };
            if !self.mesh.neighbours(c).contains(&d) {
                continue;
            }
            let [pa, pb, pc, pd] = [a, b, c, d].map(|v| self.mesh.pos(v));
            if gamma(pa, pb, pc, pd).abs() < SHARP_CORNER_GAMMA && self.try_split(a, b) {
                n += 1;
            }
        }
        self.stats.splits += n;
        n
    }

    /// Collapse the shortest edge of faces with κ below `threshold` when that
    /// raises the local worst κ.
    pub fn collapse_bad(&mut self, threshold: f64) -> usize {
        let mut n = 0;
        for f in 0..self.mesh.tris.len() as u32 {
            if !self.mesh.alive[f as usize] || self.mesh.face_kappa(f) >= threshold {
                continue;
            }
            let [a, b] = self.edges_by_length(self.mesh.tris[f as usize])[0];
            let q = self.mesh.face_kappa(f);
            if let Some((from, to, p)) = self.collapse_target(a, b) {
                if self.try_collapse(from, to, p, q + FLIP_GAIN, false) {
                    n += 1;
                }
            }
        }
        self.stats.collapses += n;
        n
    }
}

#[cfg(test)]
mod tests;
