//! Non-manifold vertices split: a vertex whose triangles form several fans
//! (connected through edges at the vertex, as where two surfaces touch at
//! one point) gets one copy per extra fan, so that every vertex has one.
//!
//! Input: points, triangles and their edges. Output: the new copies
//! appended to the points, the triangles of each extra fan renumbered.

use rayon::prelude::*;

use super::CleanReport;
use crate::mesh::topology::EdgeTopology;
use crate::mesh::vec3::Point;

/// A vertex whose triangles form several fans (connected through edges at the
/// vertex) gets one copy per extra fan. `topo` holds the edges of `tris`
/// (in any corner order); returns whether a vertex was split.
pub(super) fn split_non_manifold_vertices(
    nodes: &mut Vec<Point>,
    tris: &mut [[u32; 3]],
    topo: &EdgeTopology,
    report: &mut CleanReport,
) -> bool {
    let mut split = false;
    // the triangles of every vertex, as CSR (vertex-number order, as before)
    let n = nodes.len();
    let mut start = vec![0usize; n + 1];
    for tri in tris.iter() {
        for &v in tri {
            start[v as usize + 1] += 1;
        }
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut corner_tris = vec![0usize; start[n]];
    for (t, tri) in tris.iter().enumerate() {
        for &v in tri {
            corner_tris[fill[v as usize]] = t;
            fill[v as usize] += 1;
        }
    }
    let tris_at = |v: u32| &corner_tris[start[v as usize]..start[v as usize + 1]];
    // a vertex has several fans when some triangle's root is not the
    // first's; each vertex is judged on the input alone, so in parallel
    let several: Vec<u32> = (0..n as u32)
        .into_par_iter()
        .map_init(Vec::new, |parent, v| {
            let ts = tris_at(v);
            union_fans(v, ts, topo, parent);
            (ts.len() >= 2 && (1..ts.len()).any(|i| find(parent, i) != 0)).then_some(v)
        })
        .flatten()
        .collect();
    let mut parent: Vec<usize> = Vec::new();
    let mut fan_of: Vec<(usize, u32)> = Vec::new();
    for v in several {
        let ts = tris_at(v);
        union_fans(v, ts, topo, &mut parent);
        fan_of.clear();
        for i in 0..ts.len() {
            let r = find(&mut parent, i);
            if !fan_of.iter().any(|&(x, _)| x == r) {
                let id = if fan_of.is_empty() {
                    v
                } else {
                    nodes.push(nodes[v as usize]);
                    report.non_manifold_vertices_split += usize::from(fan_of.len() == 1);
                    (nodes.len() - 1) as u32
                };
                fan_of.push((r, id));
            }
        }
        if fan_of.len() > 1 {
            split = true;
            for (i, &t) in ts.iter().enumerate() {
                let r = find(&mut parent, i);
                let nv = fan_of.iter().find(|&&(x, _)| x == r).expect("fan").1;
                for c in tris[t].iter_mut() {
                    if *c == v {
                        *c = nv;
                    }
                }
            }
        }
    }
    split
}

/// The root of `x` in the union-find `p` (halving the path on the way).
fn find(p: &mut [usize], mut x: usize) -> usize {
    while p[x] != x {
        p[x] = p[p[x]];
        x = p[x];
    }
    x
}

/// Union the triangles `ts` of `v` that share an edge incident to `v`, in
/// `parent`: each fan's root is its smallest index (a vertex has a handful
/// of triangles: a linear search beats a map).
fn union_fans(v: u32, ts: &[usize], topo: &EdgeTopology, parent: &mut Vec<usize>) {
    parent.clear();
    parent.extend(0..ts.len());
    for (i, &t) in ts.iter().enumerate() {
        for k in 0..3 {
            let e = topo.tri_edges[t][k] as usize;
            if !topo.edges[e].contains(&v) {
                continue;
            }
            for &o in topo.tris_of(e) {
                if let Some(j) = ts.iter().position(|&x| x == o as usize) {
                    let (a, b) = (find(parent, i), find(parent, j));
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
}
