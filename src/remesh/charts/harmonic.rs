//! The map of a disk-like chart onto the unit disk (step 4 of the paper).
//!
//! Input: a chart's local nodes and triangles (genus 0, at least one boundary
//! loop). The loop with the largest bounding box is mapped to the unit circle
//! by arc length, u = cos 2πl/L, v = sin 2πl/L; the other loops are closed by
//! temporary fans (a centre node each), so the map is defined everywhere. The
//! interior solves either the P1 finite-element Laplace problem (cotangent
//! weights; symmetric positive definite, one Cholesky factorisation for u and
//! v) or, as a fallback, mean-value weights (positive, so the map is one-to-one
//! onto the convex disk by Floater's theorem, non-symmetric, LU).
//!
//! Output: (u, v) per node and the counts that say whether the map is
//! one-to-one: triangles whose mapped orientation is reversed, and triangles
//! crowded to an area below 1e-12 of the disk.

use crate::mesh::topology::{boundary_loops, EdgeTopology};
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dist, dot, norm, sub};
use crate::remesh::charts::linsolve::{self, Kind};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weights {
    /// Cotangent (the discrete harmonic map of the paper).
    Harmonic,
    /// Floater's mean-value weights.
    MeanValue,
}

#[derive(Debug, Clone)]
pub struct DiskMap {
    /// (u, v) of every chart node (fan centres excluded).
    pub uv: Vec<[f64; 2]>,
    pub weights: Weights,
    /// Triangles mapped with reversed orientation (or zero area).
    pub flipped: usize,
    /// Triangles mapped to an area below 1e-12 · π.
    pub crowded: usize,
    /// Smallest mapped triangle area.
    pub min_area: f64,
    /// Index of the loop on the unit circle, among `boundary_loops`.
    pub outer_loop: usize,
}

impl DiskMap {
    pub fn is_one_to_one(&self) -> bool {
        self.flipped == 0 && self.crowded == 0
    }
}

pub use crate::mesh::planar::uv_area;

fn bbox_diagonal(nodes: &[Point], ids: &[u32]) -> f64 {
    crate::mesh::weld::bbox_diagonal(ids.iter().map(|&i| &nodes[i as usize]))
}

/// Map a chart onto the unit disk. Errors when the chart is not a topological
/// disk with holes (no boundary) or the linear system cannot be solved.
pub fn map_to_disk(
    nodes: &[Point],
    tris: &[[u32; 3]],
    weights: Weights,
) -> Result<DiskMap, String> {
    check_every_node_used(nodes.len(), tris)?;
    let topo = EdgeTopology::build(tris);
    let loops = boundary_loops(tris, &topo);
    if loops.is_empty() {
        return Err("the chart has no boundary".into());
    }
    let outer = (0..loops.len())
        .max_by(|&a, &b| {
            bbox_diagonal(nodes, &loops[a]).total_cmp(&bbox_diagonal(nodes, &loops[b]))
        })
        .unwrap();

    let (all_nodes, all_tris) = close_inner_loops(nodes, tris, &loops, outer);
    let nn = all_nodes.len();
    let fixed = on_the_circle(nodes, &loops[outer], nn)?;

    // unknowns: the free nodes
    let mut index = vec![usize::MAX; nn];
    let mut free = 0usize;
    for v in 0..nn {
        if fixed[v].is_none() {
            index[v] = free;
            free += 1;
        }
    }
    // edge weights w(i, j) for the row of i
    let mut entries: Vec<(usize, usize, f64)> = Vec::new();
    let mut rhs = vec![vec![0.0; free], vec![0.0; free]];
    let mut diag = vec![0.0; free];
    let add = |i: u32,
               j: u32,
               w: f64,
               entries: &mut Vec<(usize, usize, f64)>,
               rhs: &mut Vec<Vec<f64>>,
               diag: &mut Vec<f64>| {
        let ii = index[i as usize];
        if ii == usize::MAX {
            return;
        }
        diag[ii] += w;
        match fixed[j as usize] {
            Some(uv) => {
                rhs[0][ii] += w * uv[0];
                rhs[1][ii] += w * uv[1];
            }
            None => entries.push((ii, index[j as usize], -w)),
        }
    };
    for t in &all_tris {
        let p = t.map(|i| all_nodes[i as usize]);
        for k in 0..3 {
            let (a, b, c) = (k, (k + 1) % 3, (k + 2) % 3);
            match weights {
                Weights::Harmonic => {
                    // cot of the angle at c weights the edge (a, b)
                    let (u, v) = (sub(p[a], p[c]), sub(p[b], p[c]));
                    let cr = norm(cross(u, v));
                    let cot = if cr > 0.0 {
                        (dot(u, v) / cr).clamp(-1e8, 1e8)
                    } else {
                        0.0
                    };
                    let w = 0.5 * cot;
                    add(t[a], t[b], w, &mut entries, &mut rhs, &mut diag);
                    add(t[b], t[a], w, &mut entries, &mut rhs, &mut diag);
                }
                Weights::MeanValue => {
                    // at node a: tan(half angle at a) / |a - b| for the edge (a, b), and likewise (a, c)
                    let (u, v) = (sub(p[b], p[a]), sub(p[c], p[a]));
                    let (lu, lv) = (norm(u), norm(v));
                    if lu == 0.0 || lv == 0.0 {
                        continue;
                    }
                    let ang = (dot(u, v) / (lu * lv)).clamp(-1.0, 1.0).acos();
                    let tan_half = (ang / 2.0).tan();
                    add(t[a], t[b], tan_half / lu, &mut entries, &mut rhs, &mut diag);
                    add(t[a], t[c], tan_half / lv, &mut entries, &mut rhs, &mut diag);
                }
            }
        }
    }
    for (i, d) in diag.iter().enumerate() {
        entries.push((i, i, *d));
    }
    let kind = if weights == Weights::Harmonic {
        Kind::Spd
    } else {
        Kind::General
    };
    let sol = linsolve::solve(free, &entries, &rhs, kind)?;

    let mut uv = vec![[0.0; 2]; nodes.len()];
    for (v, slot) in uv.iter_mut().enumerate() {
        *slot = match fixed[v] {
            Some(x) => x,
            None => [sol[0][index[v]], sol[1][index[v]]],
        };
    }
    if weights == Weights::Harmonic {
        let free_node: Vec<bool> = (0..nodes.len()).map(|v| fixed[v].is_none()).collect();
        untangle(&mut uv, tris, &free_node);
    }
    let disk = std::f64::consts::PI;
    let (mut flipped, mut crowded, mut min_area) = (0, 0, f64::INFINITY);
    // Fans count too: with holes, every chart triangle can be positive while
    // the image wraps over itself; the fans then come out inverted.
    let uv_of = |v: u32| -> [f64; 2] {
        let v = v as usize;
        if v < nodes.len() {
            uv[v]
        } else {
            match fixed[v] {
                Some(x) => x,
                None => [sol[0][index[v]], sol[1][index[v]]],
            }
        }
    };
    for t in &all_tris[tris.len()..] {
        if uv_area(uv_of(t[0]), uv_of(t[1]), uv_of(t[2])) <= 0.0 {
            flipped += 1;
        }
    }
    for t in tris {
        let a = uv_area(uv[t[0] as usize], uv[t[1] as usize], uv[t[2] as usize]);
        min_area = min_area.min(a);
        if a <= 0.0 {
            flipped += 1;
        } else if a < 1e-12 * disk {
            crowded += 1;
        }
    }
    Ok(DiskMap {
        uv,
        weights,
        flipped,
        crowded,
        min_area,
        outer_loop: outer,
    })
}

/// Every node of the chart in a triangle, and every triangle's node in the
/// chart: a node no triangle uses would be a zero row of the Laplacian, so
/// it is named here rather than as a failed Cholesky factorisation.
fn check_every_node_used(n: usize, tris: &[[u32; 3]]) -> Result<(), String> {
    let mut used = vec![false; n];
    for t in tris {
        for &v in t {
            if v as usize >= n {
                return Err(format!(
                    "a triangle refers to node {v}, but the chart has {n} nodes"
                ));
            }
            used[v as usize] = true;
        }
    }
    match used.iter().position(|&u| !u) {
        Some(v) => Err(format!(
            "node {v} of the chart is in no triangle (the map needs every node in one); {} unused",
            used.iter().filter(|&&u| !u).count()
        )),
        None => Ok(()),
    }
}

/// The chart with every boundary loop but the outer one closed by a fan
/// around a new centre node (appended after the chart's nodes and
/// triangles), so that the map is one disk.
fn close_inner_loops(
    nodes: &[Point],
    tris: &[[u32; 3]],
    loops: &[Vec<u32>],
    outer: usize,
) -> (Vec<Point>, Vec<[u32; 3]>) {
    let mut all_nodes = nodes.to_vec();
    let mut all_tris = tris.to_vec();
    for (li, lp) in loops.iter().enumerate() {
        if li == outer {
            continue;
        }
        let c = lp.iter().fold([0.0; 3], |acc, &i| {
            let p = nodes[i as usize];
            [acc[0] + p[0], acc[1] + p[1], acc[2] + p[2]]
        });
        let n = lp.len() as f64;
        all_nodes.push(c.map(|x| x / n));
        let centre = (all_nodes.len() - 1) as u32;
        for k in 0..lp.len() {
            let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
            all_tris.push([b, a, centre]);
        }
    }
    (all_nodes, all_tris)
}

/// The outer loop's nodes on the unit circle by arc length (the map's
/// boundary values), None for the `nn` − |loop| others.
fn on_the_circle(nodes: &[Point], lp: &[u32], nn: usize) -> Result<Vec<Option<[f64; 2]>>, String> {
    let mut cum = vec![0.0; lp.len()];
    for k in 1..lp.len() {
        cum[k] = cum[k - 1] + dist(nodes[lp[k - 1] as usize], nodes[lp[k] as usize]);
    }
    let total = cum[lp.len() - 1] + dist(nodes[lp[lp.len() - 1] as usize], nodes[lp[0] as usize]);
    if total <= 0.0 {
        return Err("the boundary loop has zero length".into());
    }
    let mut fixed: Vec<Option<[f64; 2]>> = vec![None; nn];
    for (k, &v) in lp.iter().enumerate() {
        let t = 2.0 * std::f64::consts::PI * cum[k] / total;
        fixed[v as usize] = Some([t.cos(), t.sin()]);
    }
    Ok(fixed)
}

/// Local fold repair: a free node of an inverted triangle moves to the centroid
/// of its neighbours when that leaves fewer inverted triangles around it
/// (a cheap stand-in for moving it into the kernel of its star polygon).
fn untangle(uv: &mut [[f64; 2]], tris: &[[u32; 3]], free: &[bool]) {
    let mut star: Vec<Vec<u32>> = vec![Vec::new(); uv.len()];
    for (t, tri) in tris.iter().enumerate() {
        for &v in tri {
            star[v as usize].push(t as u32);
        }
    }
    let inverted = |uv: &[[f64; 2]], ts: &[u32]| {
        ts.iter()
            .filter(|&&t| {
                let t = tris[t as usize];
                uv_area(uv[t[0] as usize], uv[t[1] as usize], uv[t[2] as usize]) <= 0.0
            })
            .count()
    };
    for _pass in 0..20 {
        let bad: Vec<u32> = (0..tris.len() as u32)
            .filter(|&t| inverted(uv, &[t]) > 0)
            .collect();
        if bad.is_empty() {
            return;
        }
        let mut moved = false;
        for t in bad {
            for &v in &tris[t as usize] {
                let v = v as usize;
                if !free[v] {
                    continue;
                }
                let before = inverted(uv, &star[v]);
                if before == 0 {
                    continue;
                }
                let (mut c, mut k) = ([0.0, 0.0], 0.0);
                for &s in &star[v] {
                    for &w in &tris[s as usize] {
                        if w as usize != v {
                            c = [c[0] + uv[w as usize][0], c[1] + uv[w as usize][1]];
                            k += 1.0;
                        }
                    }
                }
                let old = uv[v];
                uv[v] = [c[0] / k, c[1] / k];
                if inverted(uv, &star[v]) < before {
                    moved = true;
                } else {
                    uv[v] = old;
                }
            }
        }
        if !moved {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A triangulated n×n grid of the square [0,1]², counter-clockwise.
    fn square(n: usize) -> (Vec<Point>, Vec<[u32; 3]>) {
        let s = crate::mesh::shapes::square_grid(1.0, n);
        (s.nodes, s.triangles)
    }

    #[test]
    fn a_flat_disk_maps_onto_the_unit_disk_with_its_boundary_on_the_circle() {
        // a polar-grid disk of radius 2
        let (nr, na) = (6, 24);
        let mut nodes = vec![[0.0, 0.0, 0.0]];
        for r in 1..=nr {
            for a in 0..na {
                let t = 2.0 * std::f64::consts::PI * a as f64 / na as f64;
                let rr = 2.0 * r as f64 / nr as f64;
                nodes.push([rr * t.cos(), rr * t.sin(), 0.0]);
            }
        }
        let ring = |r: usize, a: usize| (1 + (r - 1) * na + a % na) as u32;
        let mut tris = Vec::new();
        for a in 0..na {
            tris.push([0, ring(1, a), ring(1, a + 1)]);
        }
        for r in 1..nr {
            for a in 0..na {
                tris.push([ring(r, a), ring(r + 1, a), ring(r + 1, a + 1)]);
                tris.push([ring(r, a), ring(r + 1, a + 1), ring(r, a + 1)]);
            }
        }
        for w in [Weights::Harmonic, Weights::MeanValue] {
            let m = map_to_disk(&nodes, &tris, w).unwrap();
            assert!(m.is_one_to_one());
            for a in 0..na {
                let p = m.uv[ring(nr, a) as usize];
                assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-12);
            }
            // a disk maps onto the disk by a scaling: every node at half its radius
            for (i, p) in nodes.iter().enumerate() {
                let r3 = p[0].hypot(p[1]) / 2.0;
                let r2 = m.uv[i][0].hypot(m.uv[i][1]);
                assert!((r3 - r2).abs() < 1e-9, "{w:?} node {i}: {r3} vs {r2}");
            }
        }
    }

    #[test]
    fn a_node_in_no_triangle_is_named_instead_of_a_failed_factorisation() {
        let (mut nodes, tris) = square(4);
        nodes.push([9.0, 9.0, 0.0]);
        let e = map_to_disk(&nodes, &tris, Weights::Harmonic).unwrap_err();
        assert!(e.contains("node 25") && e.contains("in no triangle"), "{e}");
        let bad = vec![[0, 1, 99]];
        let e = map_to_disk(&nodes, &bad, Weights::Harmonic).unwrap_err();
        assert!(e.contains("node 99"), "{e}");
    }

    #[test]
    fn a_square_maps_affinely_in_the_interior_up_to_discretisation() {
        // the harmonic map of a square onto the disk is smooth: near the centre it is
        // close to a similarity, so distances from the centre are nearly proportional
        let (nodes, tris) = square(24);
        let m = map_to_disk(&nodes, &tris, Weights::Harmonic).unwrap();
        assert!(m.is_one_to_one());
        let centre = m.uv[(12 * 25 + 12) as usize];
        assert!(
            centre[0].abs() < 1e-2 && centre[1].abs() < 1e-2,
            "{centre:?}"
        );
        let at = |i: usize, j: usize| m.uv[j * 25 + i];
        let (e1, e2) = (at(13, 12), at(12, 13));
        let d1 = [e1[0] - centre[0], e1[1] - centre[1]];
        let d2 = [e2[0] - centre[0], e2[1] - centre[1]];
        // the two unit steps map to nearly orthogonal vectors of nearly equal length
        let (l1, l2) = (d1[0].hypot(d1[1]), d2[0].hypot(d2[1]));
        assert!((l1 / l2 - 1.0).abs() < 0.02, "{l1} {l2}");
        assert!((d1[0] * d2[0] + d1[1] * d2[1]).abs() / (l1 * l2) < 0.02);
    }

    #[test]
    fn a_second_loop_is_filled_and_the_map_stays_one_to_one() {
        // an annulus: outer radius 2, inner radius 1
        let (nr, na) = (4, 32);
        let mut nodes = Vec::new();
        for r in 0..=nr {
            for a in 0..na {
                let t = 2.0 * std::f64::consts::PI * a as f64 / na as f64;
                let rr = 1.0 + r as f64 / nr as f64;
                nodes.push([rr * t.cos(), rr * t.sin(), 0.0]);
            }
        }
        let id = |r: usize, a: usize| (r * na + a % na) as u32;
        let mut tris = Vec::new();
        for r in 0..nr {
            for a in 0..na {
                tris.push([id(r, a), id(r + 1, a), id(r + 1, a + 1)]);
                tris.push([id(r, a), id(r + 1, a + 1), id(r, a + 1)]);
            }
        }
        let m = map_to_disk(&nodes, &tris, Weights::Harmonic).unwrap();
        assert!(m.is_one_to_one(), "{} flipped", m.flipped);
        // the outer circle of radius 2 is the one on the unit circle
        let p = m.uv[id(nr, 5) as usize];
        assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-12);
        let q = m.uv[id(0, 5) as usize];
        assert!(q[0].hypot(q[1]) < 0.9);
    }

    #[test]
    fn a_fold_is_untangled_by_relocating_its_free_node() {
        // a fan around node 0 whose centre was pushed outside its star
        let mut uv = vec![[1.5, 0.0]];
        let mut tris = Vec::new();
        for k in 0..8 {
            let t = 2.0 * std::f64::consts::PI * k as f64 / 8.0;
            uv.push([t.cos(), t.sin()]);
            tris.push([0, 1 + k as u32, 1 + ((k + 1) % 8) as u32]);
        }
        let free: Vec<bool> = (0..uv.len()).map(|v| v == 0).collect();
        let count = |uv: &[[f64; 2]]| {
            tris.iter()
                .filter(|t| uv_area(uv[t[0] as usize], uv[t[1] as usize], uv[t[2] as usize]) <= 0.0)
                .count()
        };
        assert!(count(&uv) > 0);
        untangle(&mut uv, &tris, &free);
        assert_eq!(count(&uv), 0);
        assert!(uv[0][0].abs() < 1e-12 && uv[0][1].abs() < 1e-12);
    }

    #[test]
    fn a_closed_surface_is_refused() {
        let s = crate::mesh::shapes::icosphere(1.0, 1);
        assert!(map_to_disk(&s.nodes, &s.triangles, Weights::Harmonic)
            .unwrap_err()
            .contains("no boundary"));
    }
}
