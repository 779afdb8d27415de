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

use super::edit_mesh::{min_kappa, normal_cos, EditMesh};
use super::project::SurfaceProjector;
use super::size::SizeField;
use crate::mesh::intersect::crossing_pairs;
use crate::mesh::quality::gamma;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dist, dot, norm, sub};
use rayon::prelude::*;

mod face_grid;
mod far_insert;
mod worst_repair;

pub use worst_repair::REPAIR_BELOW;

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
    /// locked, so they still take part in the quality moves: locking them
    /// (16 % of the nodes of the liver at uniform δ) held its κ mean at
    /// 0.951; tethered within 0.2 δ it is 0.962.
    anchors: Vec<Option<(Point, f64)>>,
    /// Where δ exceeds this, `split_deviating_faces` keeps the mesh to the
    /// input as it would be kept at this size (infinite: never). The
    /// Hausdorff target is min(δ/2, 0.5 % of the diagonal): where a script
    /// asks for δ above 1 % of the diagonal (Gmsh's 2.16 skull and implant
    /// scripts, at 2 %), δ/2 alone would let the mesh cut the input's
    /// creases by up to 1 %.
    pub fidelity_size: f64,
    /// δ as asked, before the size field's refinements (the size field
    /// itself where None): the chordal error the field allows is a fraction
    /// of it, and so is the standoff a flip may make (`flip_keeps_to_input`).
    pub requested: Option<&'a dyn SizeField>,
}

fn mid(a: Point, b: Point) -> Point {
    [0, 1, 2].map(|k| (a[k] + b[k]) / 2.0)
}

/// An input point this far (× δ) from the mesh that no node can be snapped
/// to gets a node nearer by: the face above it is split (the Hausdorff
/// budget is δ/2)...
const SPLIT_FOR_FAR_INPUT: f64 = 0.45;
/// ... for at most this many such points per mesh face and round ...
const FAR_SPLITS_PER_FACE: f64 = 0.0005;
/// ... when the split's new faces keep at least this κ: with no floor, one
/// on the liver at δ = 1 % left a face of κ 0.07, which the moves after it
/// mended only to 0.51.
const FAR_SPLIT_MIN_KAPPA: f64 = 0.3;

/// ... and so do faces whose centroid or edge midpoints stand this far
/// (× the fidelity size, where δ exceeds it) off the input
/// (`split_deviating_faces`), at most this many per face and round.
const SPLIT_FOR_DEVIATION: f64 = 0.45;
const DEVIATION_SPLITS_PER_FACE: f64 = 0.01;
/// ... only where δ exceeds the fidelity size by this factor ...
const FIDELITY_MARGIN: f64 = 1.1;
/// ... when the split's new faces keep at least this κ.
const DEVIATION_SPLIT_MIN_KAPPA: f64 = 0.3;
/// ... and meet their neighbours at no wedge sharper than 60° (the cosine
/// of the angle between the normals of two faces that share an edge).
const SHARP_WEDGE_COS: f64 = -0.5;

/// `dissolve_crossings`: how many forced collapses it may try, and the κ
/// the merged node's faces must keep.
const DISSOLVE_ATTEMPTS: usize = 40;
const DISSOLVE_MIN_KAPPA: f64 = 0.2;
/// How far (× δ) the nodes around a dissolved crossing may move afterwards.
const DISSOLVE_TETHER: f64 = 0.05;

/// A snap to a far input node must leave its star at least this good.
const SNAP_MIN_KAPPA: f64 = 0.7;
/// How far (× δ) a snapped node may move from the input point it was pulled
/// onto: that point then stays within this distance of the mesh.
const TETHER: f64 = 0.2;

/// Faces of a new configuration keep (roughly) the orientation of the old.
const MIN_NORMAL_COS: f64 = 0.5;

/// A flip may not make an edge whose midpoint stands off the input by more
/// than this × δ as asked (the chordal error the size field allows,
/// `Mesh.RemeshChordalError`'s default), unless the edge it replaces stood
/// off by more (`flip_keeps_to_input`).
const FLIP_STANDOFF: f64 = 0.1;

/// A new face must also face the way the input does under it: the cosine
/// between its normal and the summed input normals of its free corners
/// ([`Optimiser::input_cos`]) may not fall below this (0: not turned over).
const MIN_INPUT_NORMAL_COS: f64 = 0.0;

/// A node of valence 3 whose tetrahedron with its ring has γ below this is
/// removed (`remove_valence_three`): above it, TetGen meets the volume
/// issue's γ ≥ 0.25 with room to spare.
const SHARP_CORNER_GAMMA: f64 = 0.3;

/// Below this star κ, quality smoothing also tries moving a node towards
/// the apex that makes its worst face equilateral. (Above it, those moves
/// trade the other faces for the worst: on the liver at 1 %, κ mean fell
/// from 0.952 to 0.948 with the limit at 0.9.)
const WORST_FACE_KAPPA: f64 = 0.7;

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

    /// `p`, or for a tethered node the point nearest to it within 0.9 × its
    /// reach (room for the projection onto the input that follows).
    fn within_tether(&self, v: u32, p: Point) -> Point {
        let Some((anchor, reach)) = self.anchors[v as usize] else {
            return p;
        };
        let d = dist(anchor, p);
        if d <= 0.9 * reach {
            return p;
        }
        let s = 0.9 * reach / d;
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

    fn project(&self, p: Point, normal: Point) -> super::project::Foot {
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
            if dist(pa, pb) > 4.0 / 3.0 * self.delta(a, b) && self.try_split(a, b) {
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
            if super::edit_mesh::min_kappa(&new, pos) < min_kappa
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
    /// hold a flat tetrahedron on its two faces (the liver's γ 0.086, at a
    /// wedge of 6.5°).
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
                    if w != b && dist(pos(w), p) > 4.0 / 3.0 * self.size.size(mid(pos(w), p)) {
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
            if dist(self.mesh.pos(a), self.mesh.pos(b)) >= 0.8 * self.delta(a, b) {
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

    /// Flip when it brings the four valences closer to their targets and the
    /// new faces neither fold nor lose much quality.
    pub fn flip_valence(&mut self) -> usize {
        let mut n = 0;
        // flips never change which vertices are on the boundary
        let target: Vec<i64> = (0..self.mesh.points.len() as u32)
            .map(|v| {
                if self.mesh.is_boundary_vertex(v) {
                    4
                } else {
                    6
                }
            })
            .collect();
        for [a, b] in self.mesh.edges() {
            let Some((t1, t2, f1, f2)) = self.mesh.flip_result(a, b) else {
                continue;
            };
            let (c, d) = (t1[2], t1[1]);
            let val = |v: u32| self.mesh.vfaces[v as usize].len() as i64;
            let dev = |x: i64, v: u32| (x - target[v as usize]).pow(2);
            let before = dev(val(a), a) + dev(val(b), b) + dev(val(c), c) + dev(val(d), d);
            let after =
                dev(val(a) - 1, a) + dev(val(b) - 1, b) + dev(val(c) + 1, c) + dev(val(d) + 1, d);
            if after >= before || !self.flip_is_geometric(t1, t2, f1, f2) {
                continue;
            }
            let q_old = self.mesh.face_kappa(f1).min(self.mesh.face_kappa(f2));
            let q_new = min_kappa(&[t1, t2], |v| self.mesh.pos(v));
            if q_new < 0.5 * q_old {
                continue;
            }
            if self.mesh.flip(a, b) {
                n += 1;
            }
        }
        self.stats.flips += n;
        n
    }

    /// The flipped pair does not fold: each new face agrees with the old
    /// normals, and the dihedral between the new faces is no sharper than
    /// between the old ones (or is mild).
    fn flip_is_geometric(&self, t1: [u32; 3], t2: [u32; 3], f1: u32, f2: u32) -> bool {
        let normal = |t: [u32; 3]| {
            let [x, y, z] = t.map(|v| self.mesh.pos(v));
            cross(sub(y, x), sub(z, x))
        };
        let (n1, n2) = (self.mesh.face_normal(f1), self.mesh.face_normal(f2));
        let (m1, m2) = (normal(t1), normal(t2));
        let avg = [n1[0] + n2[0], n1[1] + n2[1], n1[2] + n2[2]];
        let floor = self.input_floor([f1, f2].map(|f| self.mesh.tris[f as usize]));
        if normal_cos(m1, avg) < MIN_NORMAL_COS
            || normal_cos(m2, avg) < MIN_NORMAL_COS
            || self.input_cos(t1, None) < floor
            || self.input_cos(t2, None) < floor
        {
            return false;
        }
        normal_cos(m1, m2) >= normal_cos(n1, n2).min(0.9) && self.flip_keeps_to_input(t1, t2)
    }

    /// The flip of `flip_result`'s pair (t1 = [a, d, c], t2 = [b, c, d])
    /// does not make an edge cd that stands off the input, at its midpoint,
    /// by more than `FLIP_STANDOFF` × δ as asked, or by more than ab did.
    ///
    /// Why: around a bar of the input thinner than δ (the zygomatic arch of
    /// the paper's skull) the chord between nodes on opposite sides is
    /// shorter than the way around, so flips for κ chose it, and the edge
    /// cut through the bone half a δ off the surface (meshq's worst points
    /// on skull.stl, skullU and the 2.16 skull script, and on the ileum and
    /// the large intestine at folds). Relative to δ as asked, not to the
    /// refined size: in the liver's regions refined to δ/4, 0.1 × the local
    /// size refused the flips that kept its κ mean at 0.95 (check-remesh).
    fn flip_keeps_to_input(&self, t1: [u32; 3], t2: [u32; 3]) -> bool {
        let standoff = |x: u32, y: u32| {
            let m = mid(self.mesh.pos(x), self.mesh.pos(y));
            (self.projector.project(m, None).distance, m)
        };
        let (new, m) = standoff(t1[2], t1[1]);
        let asked = self.requested.unwrap_or(self.size).size(m);
        new <= FLIP_STANDOFF * asked || new <= standoff(t1[0], t2[0]).0
    }

    /// Flip when the smaller κ of the pair increases.
    pub fn flip_quality(&mut self) -> usize {
        let mut n = 0;
        for [a, b] in self.mesh.edges() {
            if self.try_flip_quality(a, b) {
                n += 1;
            }
        }
        self.stats.flips += n;
        n
    }

    /// Flip edge ab when that raises the smaller κ of its two faces (and
    /// neither end is a corner of valence 3, which `remove_valence_three`
    /// takes away). Whether it flipped.
    fn try_flip_quality(&mut self, a: u32, b: u32) -> bool {
        let Some((t1, t2, f1, f2)) = self.mesh.flip_result(a, b) else {
            return false;
        };
        let corner =
            |v: u32| self.mesh.vfaces[v as usize].len() <= 4 && !self.mesh.is_boundary_vertex(v);
        if corner(a) || corner(b) {
            return false;
        }
        let q_old = self.mesh.face_kappa(f1).min(self.mesh.face_kappa(f2));
        let q_new = min_kappa(&[t1, t2], |v| self.mesh.pos(v));
        q_new > q_old + 1e-3 && self.flip_is_geometric(t1, t2, f1, f2) && self.mesh.flip(a, b)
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
        let q_old = self
            .star_quality(v, p, self.input_normals[v as usize])
            .unwrap_or(0.0);
        if quality_only && q_old >= 0.9 {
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
            if !quality_only || quality > q_old + 1e-4 {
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

    /// Fidelity: input nodes farther than `fraction` × δ from the mesh (a
    /// bump or crest that the chords cut off) pull the nearest free node of
    /// the face above them onto themselves, when its star stays unfolded
    /// with κ ≥ SNAP_MIN_KAPPA; that node is then tethered to the point
    /// (it may move up to TETHER × δ from it). Returns the nodes moved.
    pub fn snap_to_far_input(&mut self, input: &[Point], fraction: f64) -> usize {
        let (pts, tris, old) = self.mesh.compact();
        if tris.is_empty() {
            return 0;
        }
        let cell = crate::mesh::grid::cell_size(&pts, &tris, 0.0);
        let proj = SurfaceProjector::new(&pts, &tris, cell);
        // most input nodes are close: a cheap yes/no first, in parallel
        let mut far: Vec<(f64, Point, u32)> = input
            .par_iter()
            .filter_map(|&p| {
                let h = self.size.size(p);
                if proj.within(p, fraction * h) {
                    return None;
                }
                let f = proj.project(p, None);
                let excess = f.distance / h;
                (excess > fraction).then_some((excess, p, f.triangle))
            })
            .collect();
        far.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut n = 0;
        // a budget, farthest first: splits everywhere the chords cut a corner
        // off (1,257 on the marching-cubes liver) cost κ more than they gain
        let max_splits = (FAR_SPLITS_PER_FACE * tris.len() as f64).ceil() as usize;
        let mut far_splits = 0;
        for (excess, p, t) in far {
            let corners = tris[t as usize].map(|v| old[v as usize]);
            let mut candidates: Vec<u32> = corners.to_vec();
            candidates
                .sort_by(|&a, &b| dist(self.mesh.pos(a), p).total_cmp(&dist(self.mesh.pos(b), p)));
            let mut snapped = false;
            for v in candidates {
                if self.pinned(v) || self.mesh.vfaces[v as usize].is_empty() {
                    continue;
                }
                let input_foot = self
                    .projector
                    .project(p, Some(self.input_normals[v as usize]));
                let n_in = self.projector.normal(input_foot.triangle);
                if self
                    .star_quality(v, p, n_in)
                    .is_some_and(|q| q >= SNAP_MIN_KAPPA)
                {
                    self.place(v, p, input_foot.triangle);
                    self.anchors[v as usize] = Some((p, TETHER * self.size.size(p)));
                    n += 1;
                    snapped = true;
                    break;
                }
            }
            // beyond the Hausdorff budget and no node could come: split the
            // face's longest edge, so the next round has a node closer by
            if !snapped
                && excess > SPLIT_FOR_FAR_INPUT
                && far_splits < max_splits
                && self.split_longest_interior_edge(corners, FAR_SPLIT_MIN_KAPPA)
            {
                self.stats.splits += 1;
                far_splits += 1;
                n += 1;
            }
        }
        self.stats.moves += n;
        n
    }

    /// Where δ exceeds `fidelity_size`, split the longest interior edge of
    /// faces that stand off the input by more than `SPLIT_FOR_DEVIATION` ×
    /// `fidelity_size` at their centroid or an edge midpoint: the other half
    /// of the Hausdorff distance (`snap_to_far_input` brings the mesh to the
    /// input's nodes; this brings it to the input's creases and bulges
    /// between them, where a coarse faceted input has no node to snap to).
    /// Farthest first, within a budget per round; the new node lies on the
    /// input. Not where δ ≤ `fidelity_size`: there the splits at 0.45 δ
    /// chase voxel-scale folds (the large intestine's tetrahedra fell from
    /// γ min 0.347 to 0.208 at the wedges they made).
    pub fn split_deviating_faces(&mut self) -> usize {
        let mesh = &self.mesh;
        let mut far: Vec<(f64, u32)> = (0..mesh.tris.len() as u32)
            .into_par_iter()
            .filter(|&f| mesh.alive[f as usize])
            .filter_map(|f| {
                let [a, b, c] = mesh.face_points(f);
                let g = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
                // at δ ≤ the fidelity size the δ-relative passes suffice
                // (with a margin: `-clscale 0.1` gives δ = 1 % of the
                // model's diagonal, equal to the fidelity size but for rounding)
                if self.size.size(g) <= FIDELITY_MARGIN * self.fidelity_size {
                    return None;
                }
                let h = self.fidelity_size;
                let off = [g, mid(a, b), mid(b, c), mid(c, a)]
                    .into_iter()
                    .map(|p| self.projector.project(p, None).distance)
                    .fold(0.0, f64::max);
                (off > SPLIT_FOR_DEVIATION * h).then_some((off / h, f))
            })
            .collect();
        far.sort_by(|a, b| b.0.total_cmp(&a.0));
        let alive = self.mesh.alive.iter().filter(|&&x| x).count();
        let budget = (DEVIATION_SPLITS_PER_FACE * alive as f64).ceil() as usize;
        let mut n = 0;
        for (_, f) in far {
            if n >= budget {
                break;
            }
            if !self.mesh.alive[f as usize] {
                continue;
            }
            if self
                .split_longest_interior_edge(self.mesh.tris[f as usize], DEVIATION_SPLIT_MIN_KAPPA)
            {
                n += 1;
            }
        }
        self.stats.splits += n;
        n
    }

    /// Split the longest edge of triangle t that has a face on both sides
    /// (`try_split_keeping` with `min_kappa`), for the passes that bring a
    /// node nearer to the input under a face.
    fn split_longest_interior_edge(&mut self, t: [u32; 3], min_kappa: f64) -> bool {
        let longest = self
            .edges_by_length(t)
            .into_iter()
            .rfind(|&[a, b]| self.mesh.edge_faces(a, b).len() == 2);
        longest.is_some_and(|[a, b]| self.try_split_keeping(a, b, min_kappa))
    }

    /// Remove interior nodes with three faces whose cone is sharp, replacing
    /// them by the one face on their neighbours. No flip can raise a valence
    /// of 3, and such a node is a corner of the surface: the volume mesh must
    /// hold the tetrahedron of the node and its ring, with three faces on the
    /// boundary (the liver's worst, γ 0.21, sat under one on a one-voxel
    /// fin). Only nodes whose tetrahedron has γ < `SHARP_CORNER_GAMMA` go,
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

    /// Faces that cross another face of the mesh (a thin fin or spike of the
    /// input, narrower than the chords across it).
    pub fn crossing_faces(&self) -> Vec<u32> {
        let pairs = crossing_pairs(&self.mesh.points, &self.mesh.tris, |f| !self.mesh.alive[f]);
        let mut faces: Vec<u32> = pairs.into_iter().flat_map(|(f, g)| [f, g]).collect();
        faces.sort_unstable();
        faces.dedup();
        faces
    }

    /// Take crossing faces apart (they come from a pit or fin of the input
    /// narrower than the mesh size, where a snapped node reached into it):
    /// release the snaps of their nodes and relax them along the surface;
    /// where faces still cross, collapse their shortest edge. At most
    /// `rounds` times, then the last resort, `dissolve_crossings`; returns
    /// the faces still crossing.
    pub fn untangle(&mut self, rounds: usize) -> Vec<u32> {
        let mut crossing = self.crossing_faces();
        for _ in 0..rounds {
            if crossing.is_empty() {
                break;
            }
            let mut nodes: Vec<u32> = crossing
                .iter()
                .flat_map(|&f| self.mesh.tris[f as usize])
                .collect();
            nodes.sort_unstable();
            nodes.dedup();
            for &v in &nodes {
                self.anchors[v as usize] = None;
            }
            for &v in &nodes {
                if self.relax(v, false) {
                    self.stats.moves += 1;
                }
            }
            crossing = self.crossing_faces();
            // a node of valence 3 in a tangle is a pocket's tip: its ring's
            // one face replaces it
            for &f in &crossing {
                for v in self.mesh.tris[f as usize] {
                    // (f dies with the first of its corners removed)
                    if !self.mesh.alive[f as usize]
                        || self.mesh.vfaces[v as usize].len() != 3
                        || self.mesh.locked[v as usize]
                        || self.mesh.is_boundary_vertex(v)
                    {
                        continue;
                    }
                    let ring = self.mesh.neighbours(v);
                    if let Some(&w) = ring.iter().find(|&&w| self.mesh.link_condition(v, w)) {
                        self.mesh.collapse(v, w, self.mesh.pos(w));
                        self.stats.collapses += 1;
                    }
                }
            }
            crossing = self.crossing_faces();
            for &f in &crossing {
                if !self.mesh.alive[f as usize] {
                    continue;
                }
                let [a, b] = self.edges_by_length(self.mesh.tris[f as usize])[0];
                if let Some((from, to, p)) = self.collapse_target(a, b) {
                    if self.try_collapse(from, to, p, 0.0, false) {
                        self.stats.collapses += 1;
                    }
                }
            }
            crossing = self.crossing_faces();
        }
        if !crossing.is_empty() {
            crossing = self.remove_pocket_tips(crossing);
        }
        if !crossing.is_empty() {
            let before = self.stats.collapses;
            crossing = self.dissolve_crossings(crossing);
            if self.stats.collapses > before {
                // the merged nodes' stars are only ≥ DISSOLVE_MIN_KAPPA
                self.improve_quality();
                crossing = self.crossing_faces();
            }
        }
        crossing
    }

    /// After the rounds of `untangle`: remove the nodes of valence 3 at and
    /// next to the crossing faces, again as long as their removal leaves
    /// new ones (each node's three faces give way to its ring's one). A
    /// thin plate of the input bridged by the mesh (a scanned squirrel's
    /// claw) left a pocket of two nodes: one of valence 3 on a feature line,
    /// next to the crossing faces but on none of them, and one of valence 4
    /// on them, of valence 3 once the first is gone. Kept only when the
    /// surface then crosses at fewer faces.
    fn remove_pocket_tips(&mut self, crossing: Vec<u32>) -> Vec<u32> {
        let saved = (
            self.mesh.clone(),
            self.anchors.clone(),
            self.input_normals.clone(),
        );
        let mut removed = 0;
        let mut now_crossing = crossing.clone();
        for _ in 0..4 {
            let mut near: Vec<u32> = now_crossing
                .iter()
                .flat_map(|&f| self.mesh.tris[f as usize])
                .flat_map(|v| std::iter::once(v).chain(self.mesh.neighbours(v)))
                .collect();
            near.sort_unstable();
            near.dedup();
            let mut now = 0;
            for v in near {
                if self.mesh.vfaces[v as usize].len() != 3 || self.mesh.is_boundary_vertex(v) {
                    continue;
                }
                let ring = self.mesh.neighbours(v);
                if let Some(&w) = ring.iter().find(|&&w| self.mesh.link_condition(v, w)) {
                    // a feature line through v runs on along the ring's face
                    let fixed: Vec<u32> = ring
                        .iter()
                        .copied()
                        .filter(|&u| self.mesh.is_fixed(v, u))
                        .collect();
                    if let [a, b] = fixed[..] {
                        self.mesh.fixed_edges.insert([a.min(b), a.max(b)]);
                    }
                    self.mesh.collapse(v, w, self.mesh.pos(w));
                    now += 1;
                }
            }
            removed += now;
            if now == 0 {
                break;
            }
            now_crossing = self.crossing_faces();
        }
        if removed > 0 && now_crossing.len() < crossing.len() {
            self.stats.collapses += removed;
            return now_crossing;
        }
        (self.mesh, self.anchors, self.input_normals) = saved;
        crossing
    }

    /// The last resort of `untangle`: collapse an edge of a face that still
    /// crosses, whatever the orientation checks say (in a fold they judge
    /// against the folded faces themselves), and keep the collapse only
    /// when the surface then crosses at fewer faces and the merged node's
    /// faces keep κ ≥ `DISSOLVE_MIN_KAPPA`; otherwise the mesh is restored.
    /// At most `DISSOLVE_ATTEMPTS` collapses are tried (each tries the
    /// whole mesh for crossings).
    fn dissolve_crossings(&mut self, mut crossing: Vec<u32>) -> Vec<u32> {
        let mut attempts = 0;
        let mut given_up: Vec<u32> = Vec::new();
        'faces: while attempts < DISSOLVE_ATTEMPTS {
            let Some(&f) = crossing
                .iter()
                .find(|&&f| self.mesh.alive[f as usize] && !given_up.contains(&f))
            else {
                break;
            };
            for [a, b] in self.edges_by_length(self.mesh.tris[f as usize]) {
                for (from, to) in [(a, b), (b, a)] {
                    if self.mesh.locked[from as usize]
                        || self.mesh.is_boundary_vertex(from)
                        || !self.mesh.link_condition(from, to)
                        || attempts >= DISSOLVE_ATTEMPTS
                    {
                        continue;
                    }
                    attempts += 1;
                    let saved = (
                        self.mesh.clone(),
                        self.anchors.clone(),
                        self.input_normals.clone(),
                    );
                    self.mesh.collapse(from, to, self.mesh.pos(to));
                    for w in self.mesh.neighbours(to) {
                        self.anchors[w as usize] = None;
                        self.relax(w, false);
                    }
                    let now = self.crossing_faces();
                    let star: Vec<[u32; 3]> = self.mesh.vfaces[to as usize]
                        .iter()
                        .map(|&g| self.mesh.tris[g as usize])
                        .collect();
                    if now.len() < crossing.len()
                        && min_kappa(&star, |v| self.mesh.pos(v)) >= DISSOLVE_MIN_KAPPA
                    {
                        self.stats.collapses += 1;
                        crossing = now;
                        // held near where they are now: the quality moves
                        // after this would slide them back into the fold
                        for v in std::iter::once(to).chain(self.mesh.neighbours(to)) {
                            let p = self.mesh.pos(v);
                            self.anchors[v as usize] =
                                Some((p, DISSOLVE_TETHER * self.size.size(p)));
                        }
                        continue 'faces;
                    }
                    (self.mesh, self.anchors, self.input_normals) = saved;
                }
            }
            given_up.push(f);
        }
        crossing
    }

    /// Split edges ab whose two apexes c, d are joined by an edge of their
    /// own, when the tetrahedron abcd is flat (γ < `SHARP_CORNER_GAMMA`): all
    /// six of its edges are on the surface, so no flip can remove it and the
    /// volume mesh must keep it as an element (the liver's worst, γ 0.234,
    /// was one, at a fold). A node on ab breaks the four-clique.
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
                if self.try_collapse(from, to, p, q + 1e-3, false) {
                    n += 1;
                }
            }
        }
        self.stats.collapses += n;
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remesh::size::Uniform;

    /// The input: a square in z = 0 (normal +z).
    const PLANE: [Point; 4] = [
        [-5.0, -5.0, 0.0],
        [5.0, -5.0, 0.0],
        [5.0, 5.0, 0.0],
        [-5.0, 5.0, 0.0],
    ];
    const UP: Point = [0.0, 0.0, 1.0];

    /// The free corner of a face on the x axis whose normal is `deg` degrees
    /// from +z.
    fn tilt(deg: f64) -> Point {
        let a = deg.to_radians();
        [0.0, a.cos(), a.sin()]
    }

    /// Runs `check` on an optimiser over the plane whose mesh is one face,
    /// (0,0,0) (1,0,0) locked and `tilt(deg)` free.
    fn with_face_tilted(deg: f64, check: impl FnOnce(&mut Optimiser)) {
        let plane_tris = vec![[0, 1, 2], [0, 2, 3]];
        let projector = SurfaceProjector::new(&PLANE, &plane_tris, 1.0);
        let size = Uniform(1.0);
        let mesh = EditMesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], tilt(deg)],
            vec![[0, 1, 2]],
            vec![true, true, false],
        );
        let mut opt = Optimiser::new(mesh, &projector, &size);
        check(&mut opt);
    }

    /// A bar of radius 0.3 (a cylinder along z): a and b on one generator,
    /// c and d on opposite sides. The chord cd through the axis makes two
    /// almost equilateral faces out of abc and abd (κ 0.999 against 0.862), but
    /// stands off the input by the radius, so the flip for κ is refused; the
    /// reverse flip, back onto the surface, is allowed.
    #[test]
    fn a_flip_may_not_cut_through_a_thin_bar() {
        let bar = crate::mesh::shapes::open_cylinder(0.3, 4.0, 64, 40);
        let shifted: Vec<Point> = bar.nodes.iter().map(|p| [p[0], p[1], p[2] - 2.0]).collect();
        let projector = SurfaceProjector::new(&shifted, &bar.triangles, 0.2);
        let size = Uniform(1.0);
        let (a, b, c, d) = (
            [0.3, 0.0, -0.4],
            [0.3, 0.0, 0.4],
            [0.0, 0.3, 0.0],
            [0.0, -0.3, 0.0],
        );
        let quad = |tris: Vec<[u32; 3]>| {
            let mesh = EditMesh::new(vec![a, b, c, d], tris, vec![false; 4]);
            Optimiser::new(mesh, &projector, &size)
        };
        // along the surface: ab shared by abc and bad
        let mut opt = quad(vec![[0, 1, 2], [1, 0, 3]]);
        let (t1, t2, _, _) = opt.mesh.flip_result(0, 1).unwrap();
        let q_new = min_kappa(&[t1, t2], |v| opt.mesh.pos(v));
        let q_old = opt.mesh.face_kappa(0).min(opt.mesh.face_kappa(1));
        assert!(q_new > q_old + 0.05, "{q_new} {q_old}");
        assert!(!opt.flip_keeps_to_input(t1, t2));
        assert!(!opt.try_flip_quality(0, 1));
        assert_eq!(opt.mesh.edge_faces(0, 1).len(), 2);
        // through the bar: cd shared by cda and dcb; back onto the surface
        let opt = quad(vec![[2, 3, 0], [3, 2, 1]]);
        let (t1, t2, _, _) = opt.mesh.flip_result(2, 3).unwrap();
        assert!(opt.flip_keeps_to_input(t1, t2));
    }

    /// A face already tilted 70° away from the input may not be turned a
    /// further 50° to 120°: each step alone passes the face-to-face check
    /// (cos 50° > 0.5), but the result is turned over.
    #[test]
    fn a_node_move_that_turns_a_face_over_against_the_input_is_refused() {
        with_face_tilted(70.0, |opt| {
            assert_eq!(opt.input_normals, vec![UP; 3]);
            // the same face turned 20° more is still fine
            assert!(opt.star_quality(2, tilt(90.0), UP).is_some());
            let over = tilt(120.0);
            let f = opt.mesh.face_normal(0);
            let [x, y, _] = opt.mesh.face_points(0);
            let turned = cross(sub(y, x), sub(over, x));
            assert!(
                normal_cos(turned, f) > MIN_NORMAL_COS,
                "the old check alone passes"
            );
            assert!(opt.star_quality(2, over, UP).is_none());
        });
    }

    /// A face that is already turned over (130° from the input) may be
    /// turned back towards it, though it stays over the line at first.
    #[test]
    fn a_face_already_turned_over_may_be_turned_back() {
        with_face_tilted(130.0, |opt| {
            opt.input_normals = vec![UP; 3];
            assert!(opt.input_cos([0, 1, 2], None) < 0.0);
            assert!(
                opt.star_quality(2, tilt(100.0), UP).is_some(),
                "back towards the input"
            );
            assert!(
                opt.star_quality(2, tilt(160.0), UP).is_none(),
                "further over"
            );
        });
    }

    /// A closed triangular bipyramid: equator of radius 1 in z = 0, apex
    /// `top` above it (node 3) and a tall one at z = −5 below (node 4).
    fn bipyramid(top: f64) -> (Vec<Point>, Vec<[u32; 3]>) {
        let ring: Vec<Point> = (0..3)
            .map(|k| {
                let a = k as f64 * 2.0 * std::f64::consts::PI / 3.0;
                [a.cos(), a.sin(), 0.0]
            })
            .collect();
        let mut nodes = ring;
        nodes.push([0.0, 0.0, top]);
        nodes.push([0.0, 0.0, -5.0]);
        let tris = vec![
            [0, 1, 3],
            [1, 2, 3],
            [2, 0, 3],
            [1, 0, 4],
            [2, 1, 4],
            [0, 2, 4],
        ];
        (nodes, tris)
    }

    fn valence_three_removed(top: f64, delta: f64) -> bool {
        let (nodes, tris) = bipyramid(top);
        // the input: the plane of the ring (the corner sits over it)
        let plane_tris = vec![[0, 1, 2], [0, 2, 3]];
        let projector = SurfaceProjector::new(&PLANE, &plane_tris, 1.0);
        let size = Uniform(delta);
        let mesh = EditMesh::new(nodes.clone(), tris.clone(), vec![false; 5]);
        let mut opt = Optimiser::new(mesh, &projector, &size);
        let removed = opt.remove_valence_three();
        let (_, left, _) = opt.mesh.compact();
        assert_eq!(left.len(), if removed == 1 { 4 } else { 6 });
        removed == 1 && opt.mesh.vfaces[3].is_empty()
    }

    /// Only a flat corner goes: a sharp cone within δ/2 of its ring's plane
    /// (its tetrahedron would be a sliver); not a well-shaped corner (γ ≥
    /// 0.3), not a real tip that stands out more than δ/2.
    #[test]
    fn a_flat_corner_of_valence_three_is_removed_and_real_corners_stay() {
        assert!(valence_three_removed(0.15, 4.0), "flat: γ 0.21");
        assert!(!valence_three_removed(0.3, 4.0), "γ 0.39");
        assert!(
            !valence_three_removed(1.4, 4.0),
            "a regular tetrahedron's corner"
        );
        assert!(
            !valence_three_removed(0.15, 0.25),
            "0.15 above the ring, δ/2 = 0.125"
        );
        let (nodes, _) = bipyramid(0.15);
        let g = crate::mesh::quality::gamma(nodes[3], nodes[0], nodes[1], nodes[2]).abs();
        assert!(g < SHARP_CORNER_GAMMA, "{g}");
    }

    /// A node snapped onto a far input point may still improve its star, but
    /// only within TETHER × δ of that point; a free node goes all the way.
    #[test]
    fn a_snapped_node_moves_only_within_its_tether() {
        let plane_tris = vec![[0, 1, 2], [0, 2, 3]];
        let projector = SurfaceProjector::new(&PLANE, &plane_tris, 1.0);
        let size = Uniform(1.0);
        let mut points: Vec<Point> = (0..6)
            .map(|k| {
                let a = k as f64 * std::f64::consts::PI / 3.0;
                [a.cos(), a.sin(), 0.0]
            })
            .collect();
        let start = [0.6, 0.0, 0.0];
        points.push(start);
        let tris: Vec<[u32; 3]> = (0..6).map(|k| [6, k, (k + 1) % 6]).collect();
        let mut locked = vec![true; 6];
        locked.push(false);
        let moved = |anchor: Option<(Point, f64)>| {
            let mesh = EditMesh::new(points.clone(), tris.clone(), locked.clone());
            let mut opt = Optimiser::new(mesh, &projector, &size);
            opt.anchors[6] = anchor;
            for _ in 0..20 {
                opt.smooth(true);
            }
            dist(opt.mesh.pos(6), start)
        };
        let free = moved(None);
        assert!(free > 0.4, "{free}");
        let tethered = moved(Some((start, TETHER)));
        assert!(tethered > 0.0 && tethered <= TETHER + 1e-12, "{tethered}");
    }

    /// A star whose worst face stands on a short locked edge: the centroid
    /// and the mean equilateral apex leave that face thin, part of the way
    /// to its own equilateral apex is better.
    #[test]
    fn a_bad_star_moves_towards_its_worst_faces_apex() {
        let plane_tris = vec![[0, 1, 2], [0, 2, 3]];
        let projector = SurfaceProjector::new(&PLANE, &plane_tris, 1.0);
        let size = Uniform(1.0);
        let mut points: Vec<Point> = vec![
            [0.0, 0.0, 0.0],
            [0.5, 0.0, 0.0],
            [2.0, 1.5, 0.0],
            [0.25, 3.0, 0.0],
            [-1.5, 1.5, 0.0],
        ];
        points.push([0.25, 1.5, 0.0]);
        let tris: Vec<[u32; 3]> = (0..5).map(|k| [5, k, (k + 1) % 5]).collect();
        let mut locked = vec![true; 5];
        locked.push(false);
        let mesh = EditMesh::new(points, tris.clone(), locked);
        let mut opt = Optimiser::new(mesh, &projector, &size);
        let before = min_kappa(&tris, |v| opt.mesh.pos(v));
        for _ in 0..20 {
            opt.smooth(true);
        }
        let after = min_kappa(&tris, |v| opt.mesh.pos(v));
        // 0.549 at the start; the centroid and mean apex alone stop at 0.649
        assert!(before < 0.55 && after > 0.7, "{before} -> {after}");
    }

    /// A cone (apex and ring locked; the input) and a mesh of it whose face
    /// (apex, 0, 1) has a node of valence 3 pulled out through the far
    /// side of the cone: its faces cross the cone's.
    fn cone_with_pocket() -> (Vec<Point>, Vec<[u32; 3]>, EditMesh) {
        let mut points: Vec<Point> = (0..6)
            .map(|k| {
                let a = k as f64 * std::f64::consts::PI / 3.0;
                [a.cos(), a.sin(), 0.0]
            })
            .collect();
        points.push([0.0, 0.0, 1.0]);
        let cone: Vec<[u32; 3]> = (0..6).map(|k| [6, k, (k + 1) % 6]).collect();
        let mut tris: Vec<[u32; 3]> = cone[1..].to_vec();
        tris.extend([[7, 6, 0], [7, 0, 1], [7, 1, 6]]);
        let mut mesh_points = points.clone();
        mesh_points.push([-0.9, 0.52, 0.53]);
        let mut locked = vec![true; 7];
        locked.push(false);
        let mesh = EditMesh::new(mesh_points, tris, locked);
        (points, cone, mesh)
    }

    /// `untangle` takes the pocket away.
    #[test]
    fn a_pocket_through_the_surface_is_untangled() {
        let (points, cone, mesh) = cone_with_pocket();
        let projector = SurfaceProjector::new(&points, &cone, 1.0);
        let size = Uniform(1.0);
        let mut opt = Optimiser::new(mesh, &projector, &size);
        assert!(
            !opt.crossing_faces().is_empty(),
            "the test's pocket crosses the cone"
        );
        assert!(opt.untangle(4).is_empty());
        assert!(opt.crossing_faces().is_empty());
    }

    /// The same pocket with its tip on a feature line (locked: the rounds
    /// and the last resort leave it where it is, a scanned squirrel's claw
    /// had two such): the pocket tips' removal still takes it away, and the
    /// feature line runs on along the ring's face.
    #[test]
    fn a_locked_pocket_tip_is_removed_and_its_feature_line_kept() {
        let (points, cone, mut mesh) = cone_with_pocket();
        mesh.locked[7] = true;
        mesh.fixed_edges = [[0, 7], [1, 7]].into_iter().collect();
        let projector = SurfaceProjector::new(&points, &cone, 1.0);
        let size = Uniform(1.0);
        let mut opt = Optimiser::new(mesh, &projector, &size);
        let crossing = opt.crossing_faces();
        assert!(!crossing.is_empty());
        assert_eq!(
            opt.dissolve_crossings(crossing.clone()).len(),
            crossing.len(),
            "the last resort does not move a locked tip"
        );
        assert!(opt.remove_pocket_tips(crossing).is_empty());
        assert!(opt.crossing_faces().is_empty());
        assert!(opt.mesh.vfaces[7].is_empty(), "the tip is gone");
        assert!(opt.mesh.is_fixed(0, 1), "the feature line runs 0-1 now");
        assert!(opt.untangle(4).is_empty());
    }

    /// The same pocket given straight to the last resort: the forced
    /// collapse of its tip into a ring node restores the cone's face (a
    /// collapse that left the surface crossing would have been undone).
    #[test]
    fn the_last_resort_dissolves_a_pocket() {
        let (points, cone, mesh) = cone_with_pocket();
        let projector = SurfaceProjector::new(&points, &cone, 1.0);
        let size = Uniform(1.0);
        let mut opt = Optimiser::new(mesh, &projector, &size);
        let crossing = opt.crossing_faces();
        assert!(!crossing.is_empty());
        assert!(opt.dissolve_crossings(crossing).is_empty());
        assert!(opt.crossing_faces().is_empty());
        assert!(opt.mesh.vfaces[7].is_empty(), "the tip is gone");
        assert_eq!(opt.stats.collapses, 1);
    }

    /// The surface of a tetrahedron, every face turned outward.
    fn tetrahedron(points: [Point; 4]) -> Vec<[u32; 3]> {
        let centre = [0, 1, 2].map(|k| points.iter().map(|p| p[k]).sum::<f64>() / 4.0);
        [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
            .map(|[a, b, c]: [u32; 3]| {
                let [x, y, z] = [a, b, c].map(|v| points[v as usize]);
                let n = cross(sub(y, x), sub(z, x));
                if dot(n, sub(x, centre)) > 0.0 {
                    [a, b, c]
                } else {
                    [a, c, b]
                }
            })
            .to_vec()
    }

    /// Every edge of a tetrahedron's surface has its apexes joined: a flat
    /// one (γ ≈ 0.1) is split, a regular one is left alone.
    #[test]
    fn a_flat_four_clique_is_split_and_a_regular_one_kept() {
        let splits = |points: [Point; 4]| {
            let tris = tetrahedron(points);
            let projector = SurfaceProjector::new(&points, &tris, 1.0);
            let size = Uniform(1.0);
            let mesh = EditMesh::new(points.to_vec(), tris.clone(), vec![false; 4]);
            let mut opt = Optimiser::new(mesh, &projector, &size);
            opt.split_flat_cliques()
        };
        let flat = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, 1.5, 0.15],
            [1.0, -1.5, 0.15],
        ];
        assert!(gamma(flat[0], flat[1], flat[2], flat[3]).abs() < 0.2);
        assert!(splits(flat) >= 1);
        let h = (2.0f64 / 3.0).sqrt();
        let regular = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 3f64.sqrt() / 2.0, 0.0],
            [0.5, 3f64.sqrt() / 6.0, h],
        ];
        assert_eq!(splits(regular), 0);
    }

    /// A pyramid's apex 0.8 δ above a mesh whose nodes are all pinned: no
    /// node can be snapped to it, so the face under it is split, the new
    /// node lands on the input near the apex (and would be snapped onto it
    /// if the apex were still more than 0.3 δ away).
    #[test]
    fn a_far_input_point_no_node_can_reach_gets_a_new_node() {
        let input: Vec<Point> = vec![
            [-2.0, -2.0, 0.0],
            [2.0, -2.0, 0.0],
            [2.0, 2.0, 0.0],
            [-2.0, 2.0, 0.0],
            [0.0, 0.0, 0.8],
        ];
        let sides: Vec<[u32; 3]> = (0..4).map(|k| [k, (k + 1) % 4, 4]).collect();
        let projector = SurfaceProjector::new(&input, &sides, 1.0);
        let size = Uniform(1.0);
        let mesh = EditMesh::new(
            input[..4].to_vec(),
            vec![[0, 1, 2], [0, 2, 3]],
            vec![true; 4],
        );
        let mut opt = Optimiser::new(mesh, &projector, &size);
        for _ in 0..2 {
            opt.snap_to_far_input(&input, 0.3);
        }
        let nearest = opt
            .mesh
            .points
            .iter()
            .map(|&p| dist(p, input[4]))
            .fold(f64::INFINITY, f64::min);
        // the corners, the only nodes before, are 2.94 away
        assert!(
            nearest < SPLIT_FOR_FAR_INPUT,
            "the apex is {nearest} from the nearest node"
        );
    }

    /// A roof whose ridge runs between the mesh's nodes: the two faces pass
    /// 0.74 under it. At δ = 10 with a fidelity size of 1 (the limit is
    /// 0.45) their shared edge is split, the new node lies on the input and
    /// the ridge comes within 0.3 of the mesh. Without the fidelity size,
    /// or at δ = 1 (not above it), nothing is split.
    #[test]
    fn faces_cutting_under_a_ridge_are_split_onto_it() {
        let input: Vec<Point> = vec![
            [-2.0, -2.0, 0.0],
            [0.0, -2.0, 0.8],
            [2.0, -2.0, 0.0],
            [-2.0, 2.0, 0.0],
            [0.0, 2.0, 0.8],
            [2.0, 2.0, 0.0],
        ];
        let roof = vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]];
        let projector = SurfaceProjector::new(&input, &roof, 1.0);
        let corners = vec![input[0], input[2], input[5], input[3]];
        let coarse = || EditMesh::new(corners.clone(), vec![[0, 1, 2], [0, 2, 3]], vec![true; 4]);
        // how far the middle of the ridge is from the mesh
        let ridge_gap = |opt: &Optimiser| {
            let (pts, tris, _) = opt.mesh.compact();
            SurfaceProjector::new(&pts, &tris, 1.0)
                .project([0.0, 0.0, 0.8], None)
                .distance
        };
        let size = Uniform(10.0);
        let mut opt = Optimiser::new(coarse(), &projector, &size);
        opt.fidelity_size = 1.0;
        let before = ridge_gap(&opt);
        assert!(before > 0.7, "{before}");
        assert_eq!(opt.split_deviating_faces(), 1);
        let new_node = opt.mesh.points[4];
        assert!(projector.project(new_node, None).distance < 1e-9);
        let after = ridge_gap(&opt);
        assert!(after < 0.3, "the ridge is {after} from the mesh");

        let mut opt = Optimiser::new(coarse(), &projector, &size);
        assert_eq!(opt.split_deviating_faces(), 0);
        let small = Uniform(1.0);
        let mut opt = Optimiser::new(coarse(), &projector, &small);
        opt.fidelity_size = 1.0;
        assert_eq!(opt.split_deviating_faces(), 0);
    }

    /// Two faces on an edge, folded to a 6.5° wedge (the liver's flat
    /// tetrahedron) or opened to 90°: only the wedge is sharp.
    #[test]
    fn a_razor_wedge_is_a_sharp_fold() {
        let wedge = |degrees: f64| {
            let t = degrees.to_radians();
            let points = vec![
                [0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 0.5, 0.0],
                [t.cos(), 0.5, t.sin()],
                [-1.0, 0.5, 0.0],
            ];
            // faces 0 (0,1,2) and 1 (1,0,3) share the edge 0-1; face 2 is a
            // stand-in for the faces a split replaces
            let mesh = EditMesh::new(points, vec![[0, 1, 2], [1, 0, 4]], vec![true; 5]);
            let input = mesh.points.clone();
            (mesh, input)
        };
        for (degrees, sharp) in [(6.5, true), (90.0, false)] {
            let (mesh, input) = wedge(degrees);
            let projector = SurfaceProjector::new(&input, &[[0, 1, 2]], 1.0);
            let size = Uniform(1.0);
            let opt = Optimiser::new(mesh, &projector, &size);
            // a new face (1, 0, 3) next to the kept face (0, 1, 2); face 1 is replaced
            let new = [[1, 0, 3]];
            let pos = |v: u32| opt.mesh.pos(v);
            assert_eq!(opt.folds_sharply(&new, &[1], pos), sharp, "{degrees}°");
        }
    }
}
