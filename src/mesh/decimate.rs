//! A coarse copy of a surface that keeps its topology and stays close to it:
//! for the stages that only need the surface's shape at the output's
//! resolution (the atlas's charts and disk maps only seed the first mesh,
//! which the optimiser then moves onto the full input).
//!
//! Method: quadric error metrics (Garland and Heckbert, *Surface
//! simplification using quadric error metrics*, 1997): every point carries
//! the area-weighted sum of the plane quadrics of the input faces it stands
//! for, and an edge collapses to the point that minimises the summed
//! quadric; the cheapest collapses are made first ([`decimate`]).
//!
//! An edge (a, b) collapses to x when
//! - at most one end is locked (a locked end stays: the edge collapses onto it);
//! - it has two faces and the link condition holds (the common neighbours of
//!   a and b are the apexes of those faces) and no face would repeat another:
//!   the genus, the boundary loops and the manifold are kept;
//! - the root-mean-square distance of x to the planes it stands for,
//!   √(Q(x)/W), is at most `max_error(x)` and at most
//!   `max_error_per_face_size` × the input's face size there;
//! - every edge at x is at most `max_edge(x)` long;
//! - no face around it turns by more than `DecimateParams::max_normal_turn`
//!   and the worst face made is not below `min_kappa` (or, where the faces
//!   replaced were worse, not below the worst of them).
//!
//! Input: points, consistently oriented triangles of a manifold surface, a
//! lock per point. Output: the kept points and their triangles, compacted,
//! and for each output point the input point it was.

use rayon::prelude::*;

use super::quality::kappa;
use super::vec3::{add, cross, dist, dot, norm, scale, sub, Point};

/// Tuning of [`decimate`].
#[derive(Debug, Clone, Copy)]
pub struct DecimateParams {
    /// The largest angle (radians) a face's normal may turn in one collapse:
    /// a staircase step of a segmentation (90°) may become its mean plane,
    /// a fold may not come from it.
    pub max_normal_turn: f64,
    /// The quality the faces made by a collapse must keep (κ), unless the
    /// worst face they replace was worse: the disk maps are solved on them.
    pub min_kappa: f64,
    /// The distance to the planes (as `max_error`) is also at most this ×
    /// √(mean area of the input faces the collapse stands for): the copy
    /// moves less than the input's own resolution (a scan's voxel) whatever
    /// the mesh size, so the two sides of a slot a few voxels wide stay apart.
    pub max_error_per_face_size: f64,
}

impl Default for DecimateParams {
    fn default() -> Self {
        DecimateParams {
            max_normal_turn: 60f64.to_radians(),
            min_kappa: 0.3,
            max_error_per_face_size: 0.5,
        }
    }
}

/// The coarse copy.
#[derive(Debug, Clone)]
pub struct Decimated {
    pub points: Vec<Point>,
    pub tris: Vec<[u32; 3]>,
    /// For each output point, the input point it was (its position may
    /// have moved, unless it was locked). The tests check the locked points by it.
    #[cfg_attr(not(test), allow(dead_code))]
    pub source: Vec<u32>,
}

/// A symmetric quadric Q(x) = xᵀAx + 2bᵀx + c with the weight W it sums.
#[derive(Debug, Clone, Copy, Default)]
struct Quadric {
    /// A's xx, xy, xz, yy, yz, zz.
    a: [f64; 6],
    b: [f64; 3],
    c: f64,
    /// The area of the faces summed.
    w: f64,
    /// How many faces are summed.
    faces: f64,
}

impl Quadric {
    /// The squared distance to the plane through `p` with unit normal `n`,
    /// weighted by `w`.
    fn plane(n: Point, p: Point, w: f64) -> Self {
        let d = -dot(n, p);
        Quadric {
            a: [
                w * n[0] * n[0],
                w * n[0] * n[1],
                w * n[0] * n[2],
                w * n[1] * n[1],
                w * n[1] * n[2],
                w * n[2] * n[2],
            ],
            b: [w * d * n[0], w * d * n[1], w * d * n[2]],
            c: w * d * d,
            w,
            faces: 1.0,
        }
    }

    fn plus(&self, o: &Quadric) -> Quadric {
        let mut q = *self;
        for k in 0..6 {
            q.a[k] += o.a[k];
        }
        for k in 0..3 {
            q.b[k] += o.b[k];
        }
        q.c += o.c;
        q.w += o.w;
        q.faces += o.faces;
        q
    }

    fn eval(&self, x: Point) -> f64 {
        let [xx, xy, xz, yy, yz, zz] = self.a;
        xx * x[0] * x[0]
            + yy * x[1] * x[1]
            + zz * x[2] * x[2]
            + 2.0 * (xy * x[0] * x[1] + xz * x[0] * x[2] + yz * x[1] * x[2])
            + 2.0 * dot(self.b, x)
            + self.c
    }

    /// √ of the mean area of the faces summed: the input's own resolution
    /// there.
    fn face_size(&self) -> f64 {
        if self.faces <= 0.0 {
            return 0.0;
        }
        (self.w / self.faces).sqrt()
    }

    /// The root-mean-square plane distance at `x`.
    fn rms(&self, x: Point) -> f64 {
        if self.w <= 0.0 {
            return 0.0;
        }
        (self.eval(x).max(0.0) / self.w).sqrt()
    }

    /// The point minimising Q, when A is well conditioned (not along a flat
    /// or a cylindrical stretch, where the minimum is a plane or a line).
    fn minimiser(&self) -> Option<Point> {
        let [xx, xy, xz, yy, yz, zz] = self.a;
        let det = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
        let trace = xx + yy + zz;
        if trace <= 0.0 || det <= 1e-3 * trace * trace * trace {
            return None;
        }
        let r = [-self.b[0], -self.b[1], -self.b[2]];
        // Cramer's rule on the symmetric 3 × 3 system
        let dx = r[0] * (yy * zz - yz * yz) - xy * (r[1] * zz - yz * r[2])
            + xz * (r[1] * yz - yy * r[2]);
        let dy = xx * (r[1] * zz - yz * r[2]) - r[0] * (xy * zz - yz * xz)
            + xz * (xy * r[2] - r[1] * xz);
        let dz = xx * (yy * r[2] - r[1] * yz) - xy * (xy * r[2] - r[1] * xz)
            + r[0] * (xy * yz - yy * xz);
        Some([dx / det, dy / det, dz / det])
    }
}

/// A collapse worth making: `gone` goes, `keep` moves to `x`; `cost` is the
/// plane distance over its bound (at most 1).
#[derive(Debug, Clone, Copy)]
struct Plan {
    keep: u32,
    gone: u32,
    x: Point,
    cost: f64,
}

/// The surface being decimated.
struct State<'a> {
    pos: Vec<Point>,
    faces: Vec<[u32; 3]>,
    face_alive: Vec<bool>,
    /// The live faces at each point.
    faces_at: Vec<Vec<u32>>,
    quadric: Vec<Quadric>,
    locked: &'a [bool],
}

impl State<'_> {
    /// The points sharing a live face with `v`, `v` excluded, each once.
    fn neighbours(&self, v: u32, out: &mut Vec<u32>) {
        out.clear();
        for &f in &self.faces_at[v as usize] {
            for &w in &self.faces[f as usize] {
                if w != v && !out.contains(&w) {
                    out.push(w);
                }
            }
        }
    }

    /// Where collapsing (a, b) would put the point and at what cost, or
    /// None when the plane distance there is over its bound. This depends
    /// on a and b alone (their quadrics and positions).
    fn plan(
        &self,
        a: u32,
        b: u32,
        max_error: &(dyn Fn(Point) -> f64 + Sync),
        max_error_per_face_size: f64,
    ) -> Option<Plan> {
        let (la, lb) = (self.locked[a as usize], self.locked[b as usize]);
        if la && lb {
            return None;
        }
        let q = self.quadric[a as usize].plus(&self.quadric[b as usize]);
        let (pa, pb) = (self.pos[a as usize], self.pos[b as usize]);
        let (keep, gone, x) = if la {
            (a, b, pa)
        } else if lb {
            (b, a, pb)
        } else {
            let mid = scale(add(pa, pb), 0.5);
            let x = q
                .minimiser()
                .filter(|&x| dist(x, mid) <= dist(pa, pb))
                .unwrap_or_else(|| {
                    // (the middle first: on a flat or a cylinder, where
                    // all three stand on the planes, it shapes the faces best)
                    [mid, pa, pb]
                        .into_iter()
                        .min_by(|p, r| q.eval(*p).total_cmp(&q.eval(*r)))
                        .unwrap_or(mid)
                });
            (a, b, x)
        };
        let error = q.rms(x);
        let bound = max_error(x).min(max_error_per_face_size * q.face_size());
        if error > bound {
            return None;
        }
        Some(Plan {
            keep,
            gone,
            x,
            cost: if bound > 0.0 { error / bound } else { 0.0 },
        })
    }

    /// Whether `p` keeps the surface manifold, its topology, its edges
    /// short enough and its faces unfolded and well shaped (module doc),
    /// on the surface as it is now.
    fn allows(
        &self,
        p: &Plan,
        max_edge: &(dyn Fn(Point) -> f64 + Sync),
        params: &DecimateParams,
        ring: &mut [Vec<u32>; 2],
    ) -> bool {
        let (keep, gone) = (p.keep, p.gone);
        let mut shared = [u32::MAX; 2];
        let mut n_shared = 0;
        for &f in &self.faces_at[gone as usize] {
            if self.faces[f as usize].contains(&keep) {
                if n_shared == 2 {
                    return false;
                }
                shared[n_shared] = f;
                n_shared += 1;
            }
        }
        if n_shared != 2 {
            return false;
        }
        let [rk, rg] = ring;
        self.neighbours(keep, rk);
        self.neighbours(gone, rg);
        // the link condition: the common neighbours are the two apexes
        if rk.iter().filter(|w| rg.contains(w)).count() != 2 {
            return false;
        }
        // an apex of three faces would be left with two (and on a
        // tetrahedron, the only closed surface where the link condition
        // holds and a face would repeat another, every apex has three)
        if shared.iter().any(|&f| {
            self.faces[f as usize]
                .iter()
                .any(|&w| w != keep && w != gone && self.faces_at[w as usize].len() <= 3)
        }) {
            return false;
        }
        let longest = max_edge(p.x);
        if rk
            .iter()
            .chain(rg.iter())
            .any(|&w| w != keep && w != gone && dist(p.x, self.pos[w as usize]) > longest)
        {
            return false;
        }
        let cos_turn = params.max_normal_turn.cos();
        let mut worst_before = shared
            .iter()
            .map(|&f| {
                let [a, b, c] = self.faces[f as usize].map(|w| self.pos[w as usize]);
                kappa(a, b, c)
            })
            .fold(1.0, f64::min);
        let mut worst_after: f64 = 1.0;
        for v in [keep, gone] {
            for &f in &self.faces_at[v as usize] {
                if shared.contains(&f) {
                    continue;
                }
                let old = self.faces[f as usize];
                let [a, b, c] = old.map(|w| self.pos[w as usize]);
                let [na, nb, nc] = old.map(|w| if w == v { p.x } else { self.pos[w as usize] });
                let n_old = cross(sub(b, a), sub(c, a));
                let n_new = cross(sub(nb, na), sub(nc, na));
                let (lo, ln) = (norm(n_old), norm(n_new));
                if ln <= 0.0 || dot(n_old, n_new) < cos_turn * lo * ln {
                    return false;
                }
                worst_after = worst_after.min(kappa(na, nb, nc));
                worst_before = worst_before.min(kappa(a, b, c));
            }
        }
        worst_after >= params.min_kappa.min(worst_before)
    }

    fn collapse(&mut self, p: &Plan) {
        let (keep, gone) = (p.keep as usize, p.gone as usize);
        let faces = std::mem::take(&mut self.faces_at[gone]);
        for f in faces {
            let tri = self.faces[f as usize];
            if tri.contains(&p.keep) {
                self.face_alive[f as usize] = false;
                for w in tri {
                    if w as usize != gone {
                        self.faces_at[w as usize].retain(|&g| g != f);
                    }
                }
            } else {
                for w in self.faces[f as usize].iter_mut() {
                    if *w as usize == gone {
                        *w = p.keep;
                    }
                }
                self.faces_at[keep].push(f);
            }
        }
        self.pos[keep] = p.x;
        self.quadric[keep] = self.quadric[keep].plus(&self.quadric[gone]);
    }
}

/// A queued collapse: an edge and its ends' versions when it was costed (an
/// entry whose ends have changed since is stale).
#[derive(Debug, Clone, Copy)]
struct Entry {
    a: u32,
    b: u32,
    version_a: u32,
    version_b: u32,
}

/// Buckets of the cost's square root in [0, 1].
const BUCKETS: usize = 1024;

/// A bucket queue over the cost (in [0, 1]): pushes and pops in constant
/// time, cheapest bucket first (found through a bit per bucket), the last
/// pushed first within a bucket (the collapses near the last one, whose
/// faces are in cache). A binary heap of millions of entries costs a cache
/// miss per level of every pop.
struct Buckets {
    buckets: Vec<Vec<Entry>>,
    /// Bit k % 64 of word k / 64: bucket k is not empty.
    filled: [u64; BUCKETS / 64],
}

impl Buckets {
    fn new() -> Self {
        Buckets {
            buckets: vec![Vec::new(); BUCKETS],
            filled: [0; BUCKETS / 64],
        }
    }

    fn push(&mut self, e: Entry, cost: f64) {
        let k = ((cost.max(0.0).sqrt() * BUCKETS as f64) as usize).min(BUCKETS - 1);
        self.buckets[k].push(e);
        self.filled[k / 64] |= 1 << (k % 64);
    }

    fn pop(&mut self) -> Option<Entry> {
        let word = self.filled.iter().position(|&w| w != 0)?;
        let k = word * 64 + self.filled[word].trailing_zeros() as usize;
        let e = self.buckets[k].pop();
        if self.buckets[k].is_empty() {
            self.filled[word] &= !(1 << (k % 64));
        }
        e
    }
}

/// Faces per block of [`decimate`]'s first round.
const BLOCK_FACES: usize = 1 << 16;

/// Decimate `tris` (see the module doc). `max_edge` and `max_error` are
/// evaluated at the point an edge would collapse to.
///
/// A surface of more than `BLOCK_FACES` faces is cut into blocks of about
/// that many (halving the longest side of the faces' centroids' box) which
/// are decimated in parallel with the points they share locked, then the
/// whole once more (mostly along the seams). The blocks depend on the
/// input alone, so the result does not depend on the number of threads.
pub fn decimate(
    points: &[Point],
    tris: &[[u32; 3]],
    locked: &[bool],
    max_edge: &(dyn Fn(Point) -> f64 + Sync),
    max_error: &(dyn Fn(Point) -> f64 + Sync),
    params: &DecimateParams,
) -> Decimated {
    let quadric = point_quadrics(points, tris);
    let mut blocks = Vec::new();
    split_into_blocks(points, tris, (0..tris.len() as u32).collect(), &mut blocks);
    if blocks.len() <= 1 {
        let whole = collapse_cheapest(
            points.to_vec(),
            tris.to_vec(),
            locked,
            quadric,
            max_edge,
            max_error,
            params,
        );
        return whole.into_decimated(|v| v);
    }
    // a point of faces of two blocks is locked in both
    let mut block_of = vec![u32::MAX; points.len()];
    let mut seam = locked.to_vec();
    for (b, faces) in blocks.iter().enumerate() {
        for &f in faces {
            for &v in &tris[f as usize] {
                match block_of[v as usize] {
                    u32::MAX => block_of[v as usize] = b as u32,
                    o if o != b as u32 => seam[v as usize] = true,
                    _ => {}
                }
            }
        }
    }
    let parts: Vec<(Coarse, Vec<u32>)> = blocks
        .par_iter()
        .map(|faces| {
            let mut global: Vec<u32> = faces.iter().flat_map(|&f| tris[f as usize]).collect();
            global.sort_unstable();
            global.dedup();
            let local = |v: u32| global.binary_search(&v).unwrap_or(0) as u32;
            let sub_tris: Vec<[u32; 3]> =
                faces.iter().map(|&f| tris[f as usize].map(local)).collect();
            let sub_points: Vec<Point> = global.iter().map(|&v| points[v as usize]).collect();
            let sub_locked: Vec<bool> = global.iter().map(|&v| seam[v as usize]).collect();
            let sub_quadric: Vec<Quadric> = global.iter().map(|&v| quadric[v as usize]).collect();
            let c = collapse_cheapest(
                sub_points,
                sub_tris,
                &sub_locked,
                sub_quadric,
                max_edge,
                max_error,
                params,
            );
            (c, global)
        })
        .collect();
    // the blocks together, in the input's point numbering
    let mut new_id = vec![u32::MAX; points.len()];
    let mut source = Vec::new();
    let mut all_points = Vec::new();
    let mut all_quadric = Vec::new();
    let mut all_tris = Vec::new();
    for (c, global) in &parts {
        let ids: Vec<u32> = c
            .source
            .iter()
            .enumerate()
            .map(|(i, &l)| {
                let g = global[l as usize] as usize;
                if new_id[g] == u32::MAX {
                    new_id[g] = all_points.len() as u32;
                    all_points.push(c.points[i]);
                    all_quadric.push(c.quadric[i]);
                    source.push(g as u32);
                }
                new_id[g]
            })
            .collect();
        all_tris.extend(c.tris.iter().map(|t| t.map(|v| ids[v as usize])));
    }
    let all_locked: Vec<bool> = source.iter().map(|&g| locked[g as usize]).collect();
    let d = collapse_cheapest(
        all_points,
        all_tris,
        &all_locked,
        all_quadric,
        max_edge,
        max_error,
        params,
    );
    d.into_decimated(|v| source[v as usize])
}

/// Each point's quadric: the area-weighted planes of its faces.
fn point_quadrics(points: &[Point], tris: &[[u32; 3]]) -> Vec<Quadric> {
    let face_quadrics: Vec<Quadric> = tris
        .par_iter()
        .map(|t| {
            let [p, r, s] = t.map(|v| points[v as usize]);
            let nrm = cross(sub(r, p), sub(s, p));
            let len = norm(nrm);
            if len <= 0.0 {
                return Quadric::default();
            }
            Quadric::plane(scale(nrm, 1.0 / len), p, 0.5 * len)
        })
        .collect();
    let mut quadric = vec![Quadric::default(); points.len()];
    for (t, q) in tris.iter().zip(&face_quadrics) {
        for &v in t {
            quadric[v as usize] = quadric[v as usize].plus(q);
        }
    }
    quadric
}

/// Halve `faces` along the longest side of their centroids' box until each
/// part has at most `BLOCK_FACES`.
fn split_into_blocks(
    points: &[Point],
    tris: &[[u32; 3]],
    mut faces: Vec<u32>,
    out: &mut Vec<Vec<u32>>,
) {
    if faces.len() <= BLOCK_FACES {
        out.push(faces);
        return;
    }
    let centroid = |f: u32| {
        let [a, b, c] = tris[f as usize].map(|v| points[v as usize]);
        [0, 1, 2].map(|k| a[k] + b[k] + c[k])
    };
    let (lo, hi) = super::vec3::bounds(faces.iter().map(|&f| centroid(f)));
    let axis = (0..3)
        .max_by(|&i, &j| (hi[i] - lo[i]).total_cmp(&(hi[j] - lo[j])))
        .unwrap_or(0);
    let half = faces.len() / 2;
    faces.select_nth_unstable_by(half, |&f, &g| {
        centroid(f)[axis]
            .total_cmp(&centroid(g)[axis])
            .then(f.cmp(&g))
    });
    let upper = faces.split_off(half);
    split_into_blocks(points, tris, faces, out);
    split_into_blocks(points, tris, upper, out);
}

/// A decimated surface with its points' quadrics (for a next round).
struct Coarse {
    points: Vec<Point>,
    tris: Vec<[u32; 3]>,
    /// For each point, the point of the surface given it was.
    source: Vec<u32>,
    quadric: Vec<Quadric>,
}

impl Coarse {
    /// The result, with `input_point` naming the input point that a
    /// point of the surface decimated here was.
    fn into_decimated(self, input_point: impl Fn(u32) -> u32) -> Decimated {
        Decimated {
            source: self.source.iter().map(|&v| input_point(v)).collect(),
            points: self.points,
            tris: self.tris,
        }
    }
}

/// The collapses of one surface, cheapest first, from a bucket queue: a
/// collapse changes the cost of the edges at the point it keeps only (the
/// cost depends on the two ends alone), which it costs again; whether a
/// collapse is allowed is checked when it comes off the queue (an edge
/// refused then comes back when a collapse keeps one of its ends).
fn collapse_cheapest(
    points: Vec<Point>,
    tris: Vec<[u32; 3]>,
    locked: &[bool],
    quadric: Vec<Quadric>,
    max_edge: &(dyn Fn(Point) -> f64 + Sync),
    max_error: &(dyn Fn(Point) -> f64 + Sync),
    params: &DecimateParams,
) -> Coarse {
    let n = points.len();
    let mut faces_at: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (f, t) in tris.iter().enumerate() {
        for &v in t {
            faces_at[v as usize].push(f as u32);
        }
    }
    let mut edges: Vec<(u32, u32)> = tris
        .iter()
        .flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)])
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let mut state = State {
        pos: points,
        face_alive: vec![true; tris.len()],
        faces: tris,
        faces_at,
        quadric,
        locked,
    };
    let mut version = vec![0u32; n];
    let entry = |p: &Plan, version: &[u32]| Entry {
        a: p.keep,
        b: p.gone,
        version_a: version[p.keep as usize],
        version_b: version[p.gone as usize],
    };
    let mut queue = Buckets::new();
    for &(a, b) in &edges {
        if let Some(p) = state.plan(a, b, max_error, params.max_error_per_face_size) {
            queue.push(entry(&p, &version), p.cost);
        }
    }
    let mut ring = [Vec::with_capacity(16), Vec::with_capacity(16)];
    let mut more = Vec::with_capacity(16);
    while let Some(e) = queue.pop() {
        if version[e.a as usize] != e.version_a || version[e.b as usize] != e.version_b {
            continue;
        }
        // the ends are as they were costed: the plan is the same
        let Some(p) = state.plan(e.a, e.b, max_error, params.max_error_per_face_size) else {
            continue;
        };
        if !state.allows(&p, max_edge, params, &mut ring) {
            continue;
        }
        state.collapse(&p);
        version[p.gone as usize] = u32::MAX;
        version[p.keep as usize] += 1;
        // the edges at the kept point change cost
        state.neighbours(p.keep, &mut more);
        for &w in &more {
            if let Some(q) = state.plan(p.keep, w, max_error, params.max_error_per_face_size) {
                queue.push(entry(&q, &version), q.cost);
            }
        }
    }
    compact(&state)
}

/// The live faces over the points they use, renumbered in order.
fn compact(state: &State) -> Coarse {
    let mut new_id = vec![u32::MAX; state.pos.len()];
    let mut tris = Vec::new();
    for (f, t) in state.faces.iter().enumerate() {
        if !state.face_alive[f] {
            continue;
        }
        tris.push(*t);
        for &v in t {
            new_id[v as usize] = 0;
        }
    }
    let (mut points, mut source, mut quadric) = (Vec::new(), Vec::new(), Vec::new());
    for (v, id) in new_id.iter_mut().enumerate() {
        if *id == 0 {
            *id = points.len() as u32;
            points.push(state.pos[v]);
            quadric.push(state.quadric[v]);
            source.push(v as u32);
        }
    }
    for t in &mut tris {
        *t = t.map(|v| new_id[v as usize]);
    }
    Coarse {
        points,
        tris,
        source,
        quadric,
    }
}

#[cfg(test)]
mod tests;
