//! Sharp edges of the input (feature lines) and the patches they bound.
//!
//! An edge is sharp when the normals of its two triangles differ by more
//! than the feature angle (`ClassifySurfaces{angle}` or
//! `Mesh.RemeshFeatureAngle`). Patches are the edge-connected groups of
//! triangles across non-sharp edges. The atlas charts each patch on its own,
//! so sharp lines become model edges: they are discretised, their nodes stay
//! on them, and the remeshed surface keeps the crease instead of rounding it.
//!
//! Segmentation noise produces isolated sharp edges and tiny patches
//! (slivers, single folded triangles); a patch smaller than `min_area` is
//! merged into the neighbour it shares most sharp-edge length with.

use crate::mesh::quality::triangle_area;
use crate::mesh::topology::{find_root, EdgeTopology};
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dist, dot, norm, sub};
use crate::remesh::params::{CREASE_MAX_GAP, MIN_CREASE};

/// Patch label of every triangle (0..n, in order of first triangle), or None
/// when the sharp edges are so many that they are noise (see
/// `max_cover`, normally `MAX_FEATURE_COVER`). `delta`: the mesh size;
/// patches smaller than δ² merge.
pub fn feature_patches(
    nodes: &[Point],
    tris: &[[u32; 3]],
    angle: f64,
    delta: f64,
    max_cover: f64,
) -> Option<Vec<u32>> {
    let min_area = delta * delta;
    let n = tris.len();
    let topo = EdgeTopology::build(tris);
    let normals: Vec<Point> = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| nodes[v as usize]);
            let m = cross(sub(b, a), sub(c, a));
            let l = norm(m);
            if l > 0.0 {
                m.map(|x| x / l)
            } else {
                m
            }
        })
        .collect();
    let cos_limit = angle.cos();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    // the cosine of the angle between the normals across each edge (1 on
    // the boundary)
    let cos_across: Vec<f64> = (0..topo.edges.len())
        .map(|e| match topo.tris_of(e) {
            [s, t] => dot(normals[*s as usize], normals[*t as usize]),
            _ => 1.0,
        })
        .collect();
    let mut is_sharp: Vec<bool> = cos_across.iter().map(|&c| c < cos_limit).collect();
    close_crease_gaps(nodes, &topo, &cos_across, angle, &mut is_sharp, delta);
    let mut sharp: Vec<(u32, u32, f64)> = Vec::new(); // (tri, tri, edge length)
    for (e, &is_sharp) in is_sharp.iter().enumerate() {
        if let [s, t] = topo.tris_of(e) {
            let [a, b] = topo.edges[e];
            if is_sharp {
                sharp.push((*s, *t, dist(nodes[a as usize], nodes[b as usize])));
            } else {
                let (rs, rt) = (find_root(&mut parent, *s), find_root(&mut parent, *t));
                if rs != rt {
                    parent[rs.max(rt) as usize] = rs.min(rt);
                }
            }
        }
    }
    let sharp_length: f64 = sharp.iter().map(|s| s.2).sum();
    let total_area: f64 = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| nodes[v as usize]);
            triangle_area(a, b, c)
        })
        .sum();
    if sharp_length * delta > max_cover * total_area {
        return None;
    }
    // merge small patches, smallest first, until none is left
    loop {
        let mut area = vec![0.0; n];
        for (t, tri) in tris.iter().enumerate() {
            let r = find_root(&mut parent, t as u32) as usize;
            let [a, b, c] = tri.map(|v| nodes[v as usize]);
            area[r] += triangle_area(a, b, c);
        }
        let mut shared: std::collections::HashMap<(u32, u32), f64> = Default::default();
        for &(s, t, l) in &sharp {
            let (rs, rt) = (find_root(&mut parent, s), find_root(&mut parent, t));
            if rs != rt {
                *shared.entry((rs, rt)).or_default() += l;
                *shared.entry((rt, rs)).or_default() += l;
            }
        }
        // every small patch, smallest first, into its best neighbour (by
        // shared sharp length); then recount, until no small patch has one
        let mut best: std::collections::HashMap<u32, (u32, f64)> = Default::default();
        for (&(r, x), &l) in &shared {
            let e = best.entry(r).or_insert((x, l));
            if l > e.1 || (l == e.1 && x < e.0) {
                *e = (x, l);
            }
        }
        let mut small: Vec<u32> = best
            .keys()
            .copied()
            .filter(|&r| area[r as usize] < min_area)
            .collect();
        if small.is_empty() {
            break;
        }
        small.sort_by(|&a, &b| {
            area[a as usize]
                .total_cmp(&area[b as usize])
                .then(a.cmp(&b))
        });
        for r in small {
            let (ra, rb) = (
                find_root(&mut parent, r),
                find_root(&mut parent, best[&r].0),
            );
            if ra != rb {
                parent[ra.max(rb) as usize] = ra.min(rb);
            }
        }
    }
    let mut label = vec![u32::MAX; n];
    let mut next = 0u32;
    let mut out = Vec::with_capacity(n);
    for t in 0..n as u32 {
        let r = find_root(&mut parent, t) as usize;
        if label[r] == u32::MAX {
            label[r] = next;
            next += 1;
        }
        out.push(label[r]);
    }
    Some(out)
}

/// Creases that fade out: a sharp chain whose two sides are one patch (a
/// groove cut into a sphere, sharp along its rims but not at its tips)
/// bounds nothing, so the remesh would cut across it, miss the input there,
/// and the remesh loop would refine every edge near it. Each end of such a chain (at least `MIN_CREASE` δ long) is
/// joined, by the shortest path along input edges (at most `CREASE_MAX_GAP` × the
/// chain's length; flat edges count double, so the path follows what is
/// left of the crease; its first step not back along the chain), to the
/// nearest end of such a chain (its own other end included); the path's
/// edges become sharp, so the patches part along it. Only end to end: a
/// path to the side of another crease can meet it at any angle, and on
/// t13's fillets that made slivers (κ 0).
fn close_crease_gaps(
    nodes: &[Point],
    topo: &EdgeTopology,
    cos_across: &[f64],
    angle: f64,
    is_sharp: &mut [bool],
    delta: f64,
) {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let n_tris = topo.tri_edges.len();
    let mut side: Vec<u32> = (0..n_tris as u32).collect();
    for (e, &sharp) in is_sharp.iter().enumerate() {
        if let ([s, t], false) = (topo.tris_of(e), sharp) {
            let (a, b) = (find_root(&mut side, *s), find_root(&mut side, *t));
            side[a.max(b) as usize] = a.min(b);
        }
    }
    let dangling: Vec<usize> = (0..topo.edges.len())
        .filter(|&e| {
            is_sharp[e] && {
                let [s, t] = [topo.tris_of(e)[0], topo.tris_of(e)[1]];
                find_root(&mut side, s) == find_root(&mut side, t)
            }
        })
        .collect();
    if dangling.is_empty() {
        return;
    }
    let n = nodes.len();
    let length = |e: usize| {
        let [a, b] = topo.edges[e];
        dist(nodes[a as usize], nodes[b as usize])
    };
    // chains: the dangling edges' components, by vertex
    let mut chain: Vec<u32> = (0..n as u32).collect();
    for &e in &dangling {
        let [a, b] = topo.edges[e];
        let (ra, rb) = (find_root(&mut chain, a), find_root(&mut chain, b));
        chain[ra.max(rb) as usize] = ra.min(rb);
    }
    let mut chain_length = vec![0.0; n];
    let mut on_chain = vec![false; n];
    for &e in &dangling {
        let [a, b] = topo.edges[e];
        chain_length[find_root(&mut chain, a) as usize] += length(e);
        on_chain[a as usize] = true;
        on_chain[b as usize] = true;
    }
    let mut degree = vec![0u32; n];
    let mut adjacent: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
    for (e, &[a, b]) in topo.edges.iter().enumerate() {
        if is_sharp[e] {
            degree[a as usize] += 1;
            degree[b as usize] += 1;
        }
        adjacent[a as usize].push((b, e as u32));
        adjacent[b as usize].push((a, e as u32));
    }
    let ends: Vec<u32> = (0..n as u32)
        .filter(|&v| on_chain[v as usize] && degree[v as usize] == 1)
        .collect();
    let mut best = vec![f64::INFINITY; n];
    let mut via = vec![u32::MAX; n];
    let mut touched: Vec<u32> = Vec::new();
    for &end in &ends {
        let own = find_root(&mut chain, end);
        let reach = CREASE_MAX_GAP * chain_length[own as usize];
        if degree[end as usize] != 1 || chain_length[own as usize] < MIN_CREASE * delta {
            continue; // closed from its other side already, or noise
        }
        for &v in &touched {
            best[v as usize] = f64::INFINITY;
            via[v as usize] = u32::MAX;
        }
        touched.clear();
        // the chain's direction at its end, from its last edge
        let last = adjacent[end as usize]
            .iter()
            .find(|&&(_, e)| is_sharp[e as usize])
            .map_or(end, |&(w, _)| w);
        let forward = sub(nodes[end as usize], nodes[last as usize]);
        let mut heap = BinaryHeap::new();
        best[end as usize] = 0.0;
        touched.push(end);
        heap.push((Reverse(OrdF64(0.0)), end));
        let mut reached = None;
        while let Some((Reverse(OrdF64(d)), v)) = heap.pop() {
            if d > best[v as usize] {
                continue;
            }
            // another end of a long dangling chain (its own other end too)
            let target = v != end && on_chain[v as usize] && degree[v as usize] == 1 && {
                let c = find_root(&mut chain, v);
                chain_length[c as usize] >= MIN_CREASE * delta
            };
            if target {
                reached = Some(v);
                break;
            }
            for &(w, e) in &adjacent[v as usize] {
                let e = e as usize;
                // not back along the chain it ends
                if v == end && dot(sub(nodes[w as usize], nodes[v as usize]), forward) < 0.0 {
                    continue;
                }
                // an edge costs its length, twice over where it is flat: the
                // path follows what is left of the crease
                let bend = cos_across[e].clamp(-1.0, 1.0).acos();
                let nd = d + length(e) * (2.0 - (bend / angle).min(1.0));
                if !is_sharp[e] && nd <= reach && nd < best[w as usize] {
                    if best[w as usize].is_infinite() {
                        touched.push(w);
                    }
                    best[w as usize] = nd;
                    via[w as usize] = e as u32;
                    heap.push((Reverse(OrdF64(nd)), w));
                }
            }
        }
        let Some(mut v) = reached else { continue };
        while v != end {
            let e = via[v as usize] as usize;
            is_sharp[e] = true;
            let [a, b] = topo.edges[e];
            degree[a as usize] += 1;
            degree[b as usize] += 1;
            v = if a == v { b } else { a };
        }
    }
}

/// f64 with a total order, for the path search's heap.
#[derive(Clone, Copy)]
struct OrdF64(f64);
impl PartialEq for OrdF64 {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::remesh::params::MAX_FEATURE_COVER;

    #[test]
    fn a_box_has_six_patches_and_a_sphere_one() {
        let (b, _) = shapes::box_surface([0.0; 3], [1.0; 3], 4);
        let p = feature_patches(
            &b.nodes,
            &b.triangles,
            40f64.to_radians(),
            0.1,
            MAX_FEATURE_COVER,
        )
        .unwrap();
        assert_eq!(p.iter().max().unwrap() + 1, 6);
        let s = shapes::icosphere(1.0, 3);
        let p = feature_patches(
            &s.nodes,
            &s.triangles,
            40f64.to_radians(),
            0.1,
            MAX_FEATURE_COVER,
        )
        .unwrap();
        assert!(p.iter().all(|&l| l == 0));
        // a staircase: at δ = 1 the cube's 12 edges (length 12) cover more than
        // a fifth of its area (6): noise at that scale
        assert!(feature_patches(
            &b.nodes,
            &b.triangles,
            40f64.to_radians(),
            1.0,
            MAX_FEATURE_COVER
        )
        .is_none());
    }

    /// An annulus (radii 0.3 to 1, 28 rings × 160 sectors) bent into a
    /// ridge along the ring of radius 0.65, sharp on most of it and rounded
    /// about θ = 0 (radius r(θ) = 0.06 ((1 + cos θ)/2)¹⁶): z = −√((ρ −
    /// 0.65)² + r²). The ridge's dihedral exceeds 60° for θ in [34°, 324°]
    /// only (a chain 3.4 long with a gap of 0.7); no other edge exceeds 20°.
    fn ring_with_a_fading_ridge() -> (Vec<Point>, Vec<[u32; 3]>) {
        let (nr, ns) = (28, 160);
        let mut nodes = Vec::new();
        for i in 0..=nr {
            for j in 0..ns {
                let rho = 0.3 + 0.7 * i as f64 / nr as f64;
                let th = std::f64::consts::TAU * j as f64 / ns as f64;
                let r = 0.06 * ((1.0 + th.cos()) / 2.0).powi(16);
                let z = -((rho - 0.65).powi(2) + r * r).sqrt();
                nodes.push([rho * th.cos(), rho * th.sin(), z]);
            }
        }
        let id = |i: usize, j: usize| (i * ns + j % ns) as u32;
        let mut tris = Vec::new();
        for i in 0..nr {
            for j in 0..ns {
                tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        (nodes, tris)
    }

    #[test]
    fn a_crease_that_fades_out_is_closed_across_its_gap() {
        let (nodes, tris) = ring_with_a_fading_ridge();
        let angle = 60f64.to_radians();
        // δ = 0.025: the ridge is 135 δ long
        let p = feature_patches(&nodes, &tris, angle, 0.025, f64::INFINITY).unwrap();
        assert_eq!(p.iter().max().unwrap() + 1, 2, "the ridge parts the ring");
        // the two patches are inside and outside the ridge
        for (t, tri) in tris.iter().enumerate() {
            let rho = tri
                .iter()
                .map(|&v| nodes[v as usize][0].hypot(nodes[v as usize][1]))
                .sum::<f64>()
                / 3.0;
            assert_eq!(p[t], p[0] ^ u32::from(rho > 0.65), "triangle {t}");
        }
        // a ridge under 20 δ long is left open: one patch
        let p = feature_patches(&nodes, &tris, angle, 0.2, f64::INFINITY).unwrap();
        assert!(p.iter().all(|&l| l == 0));
    }

    #[test]
    fn small_patches_are_merged_into_a_neighbour() {
        let (b, _) = shapes::box_surface([0.0; 3], [1.0, 1.0, 0.1], 4);
        // the four thin sides (area 0.1 each) fall below δ² = 0.2; the big
        // faces absorb them
        let p = feature_patches(
            &b.nodes,
            &b.triangles,
            40f64.to_radians(),
            0.2f64.sqrt(),
            f64::INFINITY,
        )
        .unwrap();
        let n = p.iter().max().unwrap() + 1;
        assert!(n <= 2, "{n} patches");
    }
}
