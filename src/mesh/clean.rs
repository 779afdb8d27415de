//! Repair of the defects of real segmentation output, applied on `Merge`:
//! degenerate and duplicated triangles, zero-area slivers (collapsed or flipped
//! away, never leaving a hole), inconsistent orientation (made consistent per
//! component, outward for closed ones), non-manifold vertices (split), and
//! non-manifold edges (reported; repaired only when asked: surfaces touching
//! along them parted, the rims of walls that closed solids share kept,
//! other extra triangles dropped), small components.
//!
//! Input: a node pool and the triangles of one surface (indices into the pool).
//! Output: the cleaned triangles (new nodes appended to the pool for split
//! vertices) and a `CleanReport` with a count for every fix.

use crate::mesh::vec3::{cross, dot, norm, sub};
use rayon::prelude::*;
use std::collections::HashMap;

use super::around::{around_edge, leaving};
use super::topology::{components, EdgeTopology};
use crate::mesh::vec3::Point;
use fans::split_non_manifold_vertices;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct CleanReport {
    /// Triangles with a repeated vertex (after welding) removed.
    pub degenerate_removed: usize,
    /// Exact duplicates (same three vertices, any order) removed.
    pub duplicates_removed: usize,
    /// Zero-area triangles with distinct vertices removed by collapsing their shortest edge.
    pub zero_area_collapsed: usize,
    /// Zero-area "caps" removed by flipping their longest edge.
    pub zero_area_flipped: usize,
    /// Zero-area caps on the boundary removed (the boundary runs along their other edges).
    pub zero_area_boundary_removed: usize,
    /// Triangles whose orientation was reversed to agree with their neighbours.
    pub reoriented: usize,
    /// Closed components turned inside out so that their normals point outward.
    pub components_turned_outward: usize,
    /// Vertices where several fans met, split into one vertex per fan.
    pub non_manifold_vertices_split: usize,
    /// Edges shared by more than two triangles that are left (midpoint of each).
    pub non_manifold_edges: Vec<Point>,
    /// Rims where closed solids share a wall (`walls.rs`), kept as they are
    /// (midpoint of each): the solids are remeshed in parts that meet there.
    pub wall_rims: Vec<Point>,
    /// Non-manifold edges repaired (`Mesh.RepairNonManifold`).
    pub non_manifold_edges_repaired: usize,
    /// The midpoint of the first of them.
    pub first_repaired_at: Option<Point>,
    /// Of those, edges where two surfaces touched, parted by giving one of
    /// them its own copy of an end node (nothing dropped).
    pub non_manifold_edges_split: usize,
    /// Triangles dropped to repair non-manifold edges (`Mesh.RepairNonManifold`).
    pub non_manifold_triangles_dropped: usize,
    /// Holes that dropping them opened (where they had kept neighbours), closed again.
    pub non_manifold_holes_filled: usize,
    /// Components removed for having fewer triangles than `min_component_triangles`.
    pub small_components_dropped: usize,
    /// Boundary vertices zipped onto their twin across a crack (`mesh::zip`).
    pub cracks_zipped: usize,
    /// Where the first of them was.
    pub first_crack_at: Option<Point>,
}

impl CleanReport {
    /// The fixes made, in words, for a warning line; empty when nothing was done.
    pub fn summary(&self) -> String {
        let mut parts = Vec::new();
        let mut add = |n: usize, what: &str| {
            if n > 0 {
                parts.push(format!("{n} {what}"));
            }
        };
        add(self.degenerate_removed, "degenerate triangles removed");
        add(self.duplicates_removed, "duplicate triangles removed");
        add(self.zero_area_collapsed, "zero-area triangles collapsed");
        add(self.zero_area_flipped, "zero-area triangles flipped away");
        add(
            self.zero_area_boundary_removed,
            "zero-area triangles on the boundary removed",
        );
        add(self.reoriented, "triangles re-oriented");
        add(
            self.components_turned_outward,
            "closed components turned outward",
        );
        add(
            self.non_manifold_vertices_split,
            "non-manifold vertices split",
        );
        add(
            self.non_manifold_triangles_dropped,
            "triangles dropped at non-manifold edges",
        );
        add(self.non_manifold_holes_filled, "holes left by them filled");
        add(
            self.non_manifold_edges_split,
            "non-manifold edges where two surfaces touched split",
        );
        add(self.small_components_dropped, "small components dropped");
        if let Some(p) = self.first_crack_at {
            parts.push(format!(
                "{} vertices of cracks zipped (boundary vertices closer than {} of the median edge; the first at ({:.6}, {:.6}, {:.6}))",
                self.cracks_zipped,
                super::zip::CRACK_WIDTH,
                p[0],
                p[1],
                p[2]
            ));
        }
        if let Some(p) = self.wall_rims.first() {
            parts.push(format!(
                "{} edges where solids share a wall kept (the first at ({:.6}, {:.6}, {:.6}))",
                self.wall_rims.len(),
                p[0],
                p[1],
                p[2]
            ));
        }
        if let Some(p) = self.first_repaired_at {
            parts.push(format!(
                "{} non-manifold edges repaired (the first at ({:.6}, {:.6}, {:.6}); Mesh.RepairNonManifold = 0 refuses them)",
                self.non_manifold_edges_repaired, p[0], p[1], p[2]
            ));
        }
        if !self.non_manifold_edges.is_empty() {
            let p = self.non_manifold_edges[0];
            parts.push(format!(
                "{} non-manifold edges left (first at ({:.6}, {:.6}, {:.6}))",
                self.non_manifold_edges.len(),
                p[0],
                p[1],
                p[2]
            ));
        }
        parts.join(", ")
    }
}

#[derive(Debug, Clone, Copy)]
pub struct CleanOptions {
    /// Repair non-manifold edges (`Mesh.RepairNonManifold`, on by default):
    /// part surfaces that touch along them, else keep the two triangles
    /// that best continue the surface.
    pub repair_non_manifold: bool,
    /// Drop components with fewer triangles (0 keeps all).
    pub min_component_triangles: usize,
}

/// Clean one surface. `nodes` may grow (split vertices).
pub fn clean(
    nodes: &mut Vec<Point>,
    tris: Vec<[u32; 3]>,
    opts: CleanOptions,
) -> (Vec<[u32; 3]>, CleanReport) {
    let mut report = CleanReport::default();
    let mut tris = drop_degenerate_and_duplicates(tris, &mut report);
    remove_zero_area(nodes, &mut tris, &mut report);
    // one edge topology, built again only after a step that changed edges
    // (orienting flips triangles, which changes no edge's triangles)
    let mut topo = EdgeTopology::build(&tris);
    let zipped = super::zip::zip_cracks(nodes, &mut tris, &topo);
    if let Some(&first) = zipped.first() {
        report.cracks_zipped = zipped.len();
        report.first_crack_at = Some(first);
        tris = drop_degenerate_and_duplicates(tris, &mut report);
        remove_zero_area(nodes, &mut tris, &mut report);
        topo = EdgeTopology::build(&tris);
    }
    if handle_non_manifold_edges(nodes, &mut tris, &topo, opts, &mut report) {
        topo = EdgeTopology::build(&tris);
    }
    orient(nodes, &mut tris, &topo, &mut report);
    if split_non_manifold_vertices(nodes, &mut tris, &topo, &mut report) {
        topo = EdgeTopology::build(&tris);
    }
    if opts.min_component_triangles > 0 {
        let (comp, n) = components(tris.len(), &topo);
        let mut size = vec![0usize; n];
        for &c in &comp {
            size[c as usize] += 1;
        }
        let mut i = 0;
        tris.retain(|_| {
            let keep = size[comp[i] as usize] >= opts.min_component_triangles;
            i += 1;
            keep
        });
        report.small_components_dropped = size
            .iter()
            .filter(|&&s| s < opts.min_component_triangles)
            .count();
    }
    (tris, report)
}

/// Triangles with a repeated vertex, and every repeat of a triangle (the
/// same three vertices, in any order) after its first, removed. The repeats
/// are found by a parallel sort of the vertex triples.
fn drop_degenerate_and_duplicates(tris: Vec<[u32; 3]>, report: &mut CleanReport) -> Vec<[u32; 3]> {
    let mut keyed: Vec<([u32; 3], u32)> = tris
        .par_iter()
        .enumerate()
        .map(|(t, tri)| {
            let mut key = *tri;
            key.sort_unstable();
            (key, t as u32)
        })
        .collect();
    keyed.par_sort_unstable();
    let mut keep = vec![true; tris.len()];
    for group in keyed.chunk_by(|a, b| a.0 == b.0) {
        for &(_, t) in &group[1..] {
            keep[t as usize] = false;
        }
    }
    let mut out = Vec::with_capacity(tris.len());
    for (t, tri) in tris.into_iter().enumerate() {
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            report.degenerate_removed += 1;
        } else if !keep[t] {
            report.duplicates_removed += 1;
        } else {
            out.push(tri);
        }
    }
    out
}

/// Zero area relative to the squared length of the longest edge.
fn is_zero_area(nodes: &[Point], t: [u32; 3]) -> bool {
    let [a, b, c] = t.map(|i| nodes[i as usize]);
    let l2 = [sub(b, a), sub(c, b), sub(a, c)]
        .iter()
        .map(|e| dot(*e, *e))
        .fold(0.0, f64::max);
    norm(cross(sub(b, a), sub(c, a))) <= 1e-12 * l2
}

/// Remove zero-area triangles: a needle (one edge much shorter than the others)
/// loses its short edge by collapse; a cap (a vertex on the opposite edge) is
/// removed by flipping that longest edge with the triangle across it.
fn remove_zero_area(nodes: &[Point], tris: &mut Vec<[u32; 3]>, report: &mut CleanReport) {
    for _round in 0..10 {
        let bad: Vec<usize> = (0..tris.len())
            .into_par_iter()
            .filter(|&i| is_zero_area(nodes, tris[i]))
            .collect();
        if bad.is_empty() {
            return;
        }
        let mut merge: HashMap<u32, u32> = HashMap::new();
        let mut removed = vec![false; tris.len()];
        let mut changed = 0usize;
        let topo = EdgeTopology::build(tris);
        for &ti in &bad {
            if removed[ti] {
                continue;
            }
            let t = tris[ti];
            if t.iter().any(|v| merge.contains_key(v)) {
                continue; // handled next round
            }
            let p = t.map(|i| nodes[i as usize]);
            let len = [
                norm(sub(p[1], p[0])),
                norm(sub(p[2], p[1])),
                norm(sub(p[0], p[2])),
            ];
            let (kmin, kmax) = (
                (0..3).min_by(|&a, &b| len[a].total_cmp(&len[b])).unwrap(),
                (0..3).max_by(|&a, &b| len[a].total_cmp(&len[b])).unwrap(),
            );
            if len[kmin] <= 1e-3 * len[kmax] {
                // needle: collapse the short edge onto its first vertex
                let (a, b) = (t[kmin], t[(kmin + 1) % 3]);
                merge.insert(b, a);
                report.zero_area_collapsed += 1;
                removed[ti] = true;
            } else {
                // cap: flip the longest edge (a, b) with the triangle (b, a, d) across it
                let e = topo.tri_edges[ti][kmax] as usize;
                let across: Vec<u32> = topo
                    .tris_of(e)
                    .iter()
                    .copied()
                    .filter(|&o| o as usize != ti)
                    .collect();
                if across.is_empty() {
                    // a cap on the boundary: without it the boundary runs
                    // along its two other edges, on the same line
                    removed[ti] = true;
                    report.zero_area_boundary_removed += 1;
                    changed += 1;
                    continue;
                }
                if across.len() != 1 || removed[across[0] as usize] {
                    continue;
                }
                let oi = across[0] as usize;
                let (a, b, c) = (t[kmax], t[(kmax + 1) % 3], t[(kmax + 2) % 3]);
                let o = tris[oi];
                let Some(d) = o.iter().copied().find(|v| *v != a && *v != b) else {
                    continue;
                };
                if o.contains(&c) {
                    continue;
                }
                // new triangles (c, a, d) and (c, d, b) keep the orientation of (a, b, c)
                tris[ti] = [c, a, d];
                tris[oi] = [c, d, b];
                changed += 1;
                report.zero_area_flipped += 1;
            }
        }
        if merge.is_empty() && changed == 0 {
            return; // nothing more can be done
        }
        let find = |mut v: u32| {
            while let Some(&w) = merge.get(&v) {
                v = w;
            }
            v
        };
        let mut out = Vec::with_capacity(tris.len());
        for (i, t) in tris.iter().enumerate() {
            if removed[i] {
                continue;
            }
            let t = t.map(find);
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                continue; // the needle's neighbour across the collapsed edge
            }
            out.push(t);
        }
        *tris = out;
    }
}

/// Edges of three or more triangles: reported, and with
/// `opts.repair_non_manifold` parted (two surfaces touching) or reduced to
/// the two triangles that best continue the surface, the holes this leaves
/// closed; the rims of walls that closed solids share (`walls.rs`) are
/// kept. A repair can open or join the sheets at a rim, so the rims are
/// found again on the repaired surface, and a rim that is no longer one is
/// repaired in turn. `topo` is the topology of `tris`; returns whether
/// `tris` changed.
fn handle_non_manifold_edges(
    nodes: &mut Vec<Point>,
    tris: &mut Vec<[u32; 3]>,
    topo: &EdgeTopology,
    opts: CleanOptions,
    report: &mut CleanReport,
) -> bool {
    let midpoint = |nodes: &[Point], topo: &EdgeTopology, e: usize| -> Point {
        let [a, b] = topo.edges[e].map(|i| nodes[i as usize]);
        [0, 1, 2].map(|k| (a[k] + b[k]) / 2.0)
    };
    let bad: Vec<usize> = topo.non_manifold_edges().collect();
    report.non_manifold_edges = bad.iter().map(|&e| midpoint(nodes, topo, e)).collect();
    if bad.is_empty() || !opts.repair_non_manifold {
        return false;
    }
    report.first_repaired_at = None;
    let mut changed = false;
    let mut rebuilt: Option<EdgeTopology> = None;
    for round in 0..3 {
        let topo = rebuilt.as_ref().unwrap_or(topo);
        // the last round keeps no rim: what is left is repaired
        let rims = if round < 2 {
            walls::wall_rims(tris, topo)
        } else {
            vec![false; topo.edges.len()]
        };
        let bad: Vec<usize> = topo.non_manifold_edges().filter(|&e| !rims[e]).collect();
        report.wall_rims = topo
            .non_manifold_edges()
            .filter(|&e| rims[e])
            .map(|e| midpoint(nodes, topo, e))
            .collect();
        if bad.is_empty() {
            break;
        }
        if report.first_repaired_at.is_none() {
            report.first_repaired_at = Some(midpoint(nodes, topo, bad[0]));
        }
        report.non_manifold_edges_repaired += bad.len();
        repair_edges(nodes, tris, topo, &bad, rims, report);
        changed = true;
        if report.wall_rims.is_empty() {
            break;
        }
        rebuilt = Some(EdgeTopology::build(tris));
    }
    report.non_manifold_edges.clear();
    changed
}

/// The repair of the non-manifold edges `bad` of `tris` (whose topology is
/// `topo`): each is parted where two surfaces touch along it, or reduced to
/// the two triangles that best continue the surface, and the holes the
/// dropped triangles leave are closed. `keep` marks the edges left as they
/// are (the rims of walls), which bound the fans and holes walked here as
/// any non-manifold edge does.
fn repair_edges(
    nodes: &mut Vec<Point>,
    tris: &mut Vec<[u32; 3]>,
    topo: &EdgeTopology,
    bad: &[usize],
    keep: Vec<bool>,
    report: &mut CleanReport,
) {
    let mut drop = vec![false; tris.len()];
    let mut split = 0;
    let mut is_bad = keep;
    for &e in bad {
        is_bad[e] = true;
    }
    for &e in bad {
        let [a, b] = topo.edges[e];
        // two surfaces touching along the edge: part them, dropping nothing
        if split_pinch(nodes, tris, topo, &is_bad, e) {
            split += 1;
            continue;
        }
        // the direction each triangle leaves the edge in, perpendicular to it
        let ts: Vec<u32> = topo
            .tris_of(e)
            .iter()
            .copied()
            .filter(|&t| !drop[t as usize])
            .collect();
        let dirs: Vec<Point> = ts
            .iter()
            .map(|&t| {
                let w = leaving(nodes, tris[t as usize], a, b);
                let l = norm(w).max(f64::MIN_POSITIVE);
                w.map(|x| x / l)
            })
            .collect();
        // keep the pair that continues the surface best: the most opposite directions
        let mut best = (0, 1, f64::INFINITY);
        for i in 0..ts.len() {
            for j in i + 1..ts.len() {
                let d = dot(dirs[i], dirs[j]);
                if d < best.2 {
                    best = (i, j, d);
                }
            }
        }
        for (k, &t) in ts.iter().enumerate() {
            if k != best.0 && k != best.1 {
                drop[t as usize] = true;
                report.non_manifold_triangles_dropped += 1;
            }
        }
    }
    report.non_manifold_edges_split += split;
    let fill = fill_holes_left_by(nodes, tris, topo, &is_bad, &drop);
    report.non_manifold_holes_filled += fill.1;
    let mut i = 0;
    tris.retain(|_| {
        let keep = !drop[i];
        i += 1;
        keep
    });
    tris.extend(fill.0);
}

/// Triangles that close the holes left where dropped triangles had kept
/// neighbours (a flap folded back into the surface is a sheet, not a
/// loose fin: dropping its triangles at the
/// non-manifold edge opens the surface). A hole is bounded by the dropped
/// triangles' edges that a kept triangle still has, away from the
/// non-manifold edges; it is closed by ear clipping, sharpest corner first,
/// never with an edge the mesh already has. Returns the new triangles and
/// the number of holes closed; a hole whose boundary is not one simple
/// cycle is left open.
fn fill_holes_left_by(
    nodes: &[Point],
    tris: &[[u32; 3]],
    topo: &EdgeTopology,
    is_bad: &[bool],
    drop: &[bool],
) -> (Vec<[u32; 3]>, usize) {
    let mut next: HashMap<u32, u32> = HashMap::new();
    let mut simple = true;
    for (t, tri) in tris.iter().enumerate().filter(|&(t, _)| drop[t]) {
        for k in 0..3 {
            let e = topo.tri_edges[t][k] as usize;
            let kept = topo.tris_of(e).iter().any(|&o| !drop[o as usize]);
            if is_bad[e] || !kept {
                continue;
            }
            simple &= next.insert(tri[k], tri[(k + 1) % 3]).is_none();
        }
    }
    if !simple {
        return (Vec::new(), 0);
    }
    let mut existing: rustc_hash::FxHashSet<[u32; 2]> = topo
        .edges
        .iter()
        .enumerate()
        .filter(|&(e, _)| topo.tris_of(e).iter().any(|&o| !drop[o as usize]))
        .map(|(_, &edge)| edge)
        .collect();
    let key = |a: u32, b: u32| [a.min(b), a.max(b)];
    let mut out = Vec::new();
    let mut holes = 0;
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    for start in starts {
        if !next.contains_key(&start) {
            continue; // walked already, as part of another cycle
        }
        let mut cycle = vec![start];
        let mut at = start;
        let closed = loop {
            match next.remove(&at) {
                Some(n) if n == start => break true,
                Some(n) => {
                    cycle.push(n);
                    at = n;
                }
                None => break false,
            }
        };
        if !closed || cycle.len() < 3 {
            continue;
        }
        let mut made = Vec::new();
        while cycle.len() > 3 {
            let n = cycle.len();
            let ear = (0..n)
                .filter(|&i| !existing.contains(&key(cycle[(i + n - 1) % n], cycle[(i + 1) % n])))
                .min_by(|&i, &j| {
                    let angle = |i: usize| {
                        let [p, c, q] = [cycle[(i + n - 1) % n], cycle[i], cycle[(i + 1) % n]]
                            .map(|v| nodes[v as usize]);
                        let (u, w) = (sub(p, c), sub(q, c));
                        norm(cross(u, w)).atan2(dot(u, w))
                    };
                    angle(i).total_cmp(&angle(j))
                });
            let Some(i) = ear else { break };
            let (p, q) = (cycle[(i + n - 1) % n], cycle[(i + 1) % n]);
            made.push([p, cycle[i], q]);
            existing.insert(key(p, q));
            cycle.remove(i);
        }
        if cycle.len() == 3 {
            made.push([cycle[0], cycle[1], cycle[2]]);
            out.extend(made);
            holes += 1;
        }
    }
    (out, holes)
}

/// An edge with 2k triangles whose orientations alternate around it is k
/// sheets touching along it (a scanned squirrel's paw against its body).
/// Around the edge, the wedge between a triangle running b→a and the next
/// one running a→b is inside the solid: those two are one sheet. Each
/// sheet but the first gets its own copy of node a (or, if its triangles
/// around a reach another sheet's without crossing a non-manifold edge, of
/// node b), given to its fan there; the pinch left at the other node is
/// split as a non-manifold vertex later. Along a line of such edges the
/// copies follow one sheet from edge to edge. Returns false (nothing changed) when the
/// triangles do not pair up so, or no node parts them.
fn split_pinch(
    nodes: &mut Vec<Point>,
    tris: &mut [[u32; 3]],
    topo: &EdgeTopology,
    is_bad: &[bool],
    e: usize,
) -> bool {
    let [a, b] = topo.edges[e];
    let ts: Vec<usize> = topo.tris_of(e).iter().map(|&t| t as usize).collect();
    if ts.len() < 4 || ts.len() % 2 == 1 {
        return false;
    }
    let Some(around) = around_edge(nodes, tris, topo.tris_of(e), a, b) else {
        return false;
    };
    let around: Vec<(f64, usize, bool)> = around
        .into_iter()
        .map(|(angle, t, runs_ab)| (angle, t as usize, runs_ab))
        .collect();
    // pair each triangle running b→a with the next one around, running a→b
    let n = around.len();
    let start = match (0..n).find(|&i| !around[i].2 && around[(i + 1) % n].2) {
        Some(i) => i,
        None => return false,
    };
    let mut sheets: Vec<[usize; 2]> = Vec::with_capacity(n / 2);
    for k in 0..n / 2 {
        let (x, y) = (around[(start + 2 * k) % n], around[(start + 2 * k + 1) % n]);
        if x.2 || !y.2 {
            return false; // orientations do not alternate
        }
        sheets.push([x.1, y.1]);
    }
    // the triangles around `v` reached from `seed` without crossing a
    // non-manifold edge (a line of them is two sheets touching all along)
    let fan = |v: u32, seed: [usize; 2]| -> Vec<usize> {
        let mut seen: Vec<usize> = seed.to_vec();
        let mut i = 0;
        while i < seen.len() {
            let t = seen[i];
            i += 1;
            for k in 0..3 {
                let edge = topo.tri_edges[t][k] as usize;
                if is_bad[edge] || !topo.edges[edge].contains(&v) {
                    continue;
                }
                for &o in topo.tris_of(edge) {
                    if !seen.contains(&(o as usize)) {
                        seen.push(o as usize);
                    }
                }
            }
        }
        seen
    };
    let others = |sheet: usize| -> Vec<usize> {
        sheets
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != sheet)
            .flat_map(|(_, s)| s.iter().copied())
            .collect()
    };
    // first decide every sheet's node, then change anything
    let mut plan: Vec<(u32, Vec<usize>)> = Vec::new();
    for (k, &sheet) in sheets.iter().enumerate().skip(1) {
        let rest = others(k);
        let part = [a, b].into_iter().find_map(|v| {
            let f = fan(v, sheet);
            (!f.iter().any(|t| rest.contains(t))).then_some((v, f))
        });
        match part {
            Some(p) => plan.push(p),
            None => return false,
        }
    }
    for (v, fan) in plan {
        let copy = nodes.len() as u32;
        nodes.push(nodes[v as usize]);
        for t in fan {
            for x in tris[t].iter_mut() {
                if *x == v {
                    *x = copy;
                }
            }
        }
    }
    true
}

/// Make orientation consistent across manifold edges (flipping the minority of
/// each component), then turn closed components outward. `topo` is the
/// topology of `tris` as given (its corners' edges in their order).
fn orient(nodes: &[Point], tris: &mut [[u32; 3]], topo: &EdgeTopology, report: &mut CleanReport) {
    let n = tris.len();
    let mut flip = vec![false; n];
    let mut seen = vec![false; n];
    let (comp, ncomp) = components(n, topo);
    let has_edge = |t: [u32; 3], a: u32, b: u32| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b);
    // most inputs are consistent already: every edge of two triangles runs
    // both ways (checked in parallel), and then nothing is to be flipped
    let consistent = (0..topo.edges.len()).into_par_iter().all(|e| {
        let ts = topo.tris_of(e);
        let [a, b] = topo.edges[e];
        ts.len() != 2
            || has_edge(tris[ts[0] as usize], a, b) != has_edge(tris[ts[1] as usize], a, b)
    });
    for start in 0..if consistent { 0 } else { n } {
        if seen[start] {
            continue;
        }
        let mut members = vec![start];
        seen[start] = true;
        let mut stack = vec![start];
        while let Some(t) = stack.pop() {
            for k in 0..3 {
                let e = topo.tri_edges[t][k] as usize;
                if topo.valence(e) != 2 {
                    continue;
                }
                let o = topo
                    .tris_of(e)
                    .iter()
                    .copied()
                    .find(|&o| o as usize != t)
                    .unwrap() as usize;
                if seen[o] {
                    continue;
                }
                // t (as currently flipped) has edge a->b; a consistent o has b->a
                let (mut a, mut b) = (tris[t][k], tris[t][(k + 1) % 3]);
                if flip[t] {
                    std::mem::swap(&mut a, &mut b);
                }
                flip[o] = has_edge(tris[o], a, b);
                seen[o] = true;
                members.push(o);
                stack.push(o);
            }
        }
        let flipped = members.iter().filter(|&&m| flip[m]).count();
        if 2 * flipped > members.len() {
            for &m in &members {
                flip[m] = !flip[m];
            }
        }
    }
    for (t, f) in tris.iter_mut().zip(&flip) {
        if *f {
            t.swap(1, 2);
            report.reoriented += 1;
        }
    }
    // outward: closed components with negative enclosed volume are reversed
    // (flips change no edge's triangles, so `topo` still holds)
    let mut closed = vec![true; ncomp];
    for e in 0..topo.edges.len() {
        if topo.valence(e) != 2 {
            closed[comp[topo.tris_of(e)[0] as usize] as usize] = false;
        }
    }
    let mut volume = vec![0.0; ncomp];
    let origin = nodes.first().copied().unwrap_or([0.0; 3]);
    for (t, &c) in tris.iter().zip(&comp) {
        let [a, b, cc] = t.map(|i| sub(nodes[i as usize], origin));
        volume[c as usize] += dot(a, cross(b, cc)) / 6.0;
    }
    for c in 0..ncomp {
        if closed[c] && volume[c] < 0.0 {
            report.components_turned_outward += 1;
            for (t, &tc) in tris.iter_mut().zip(&comp) {
                if tc as usize == c {
                    t.swap(1, 2);
                }
            }
        }
    }
}

mod fans;
mod walls;

#[cfg(test)]
mod tests;
