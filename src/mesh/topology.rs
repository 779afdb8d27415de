//! Edge adjacency, boundary loops, connected components and genus of a
//! triangle mesh.
//!
//! Input: triangles as vertex indices. Output: an `EdgeTopology` built by
//! sorting half-edges (a counting sort on the smaller vertex, O(n)), from
//! which boundary loops (ordered vertex cycles), edge-connected components
//! and G = (2 − V + E − F − N_B)/2 per component follow.

/// Undirected edges of a triangle mesh and the triangles around each.
#[derive(Debug, Clone)]
pub struct EdgeTopology {
    /// Edge endpoints, smaller index first.
    pub edges: Vec<[u32; 2]>,
    /// CSR: triangles of edge `e` are `edge_tris[edge_offsets[e]..edge_offsets[e+1]]`.
    pub edge_offsets: Vec<u32>,
    pub edge_tris: Vec<u32>,
    /// `tri_edges[t][k]` is the edge from corner k to corner k+1 of triangle t.
    pub tri_edges: Vec<[u32; 3]>,
}

impl EdgeTopology {
    pub fn build(tris: &[[u32; 3]]) -> Self {
        let half = sorted_half_edges(tris);
        let mut edges = Vec::with_capacity(tris.len() * 3 / 2 + 1);
        let mut edge_offsets = Vec::with_capacity(edges.capacity() + 1);
        let mut edge_tris = Vec::with_capacity(half.len());
        let mut tri_edges = vec![[u32::MAX; 3]; tris.len()];
        let mut i = 0;
        while i < half.len() {
            let (a, b, _) = half[i];
            let e = edges.len() as u32;
            edges.push([a, b]);
            edge_offsets.push(edge_tris.len() as u32);
            while i < half.len() && half[i].0 == a && half[i].1 == b {
                let (t, k) = (half[i].2 / 3, half[i].2 % 3);
                tri_edges[t as usize][k as usize] = e;
                let start = *edge_offsets.last().unwrap() as usize;
                if !edge_tris[start..].contains(&t) {
                    edge_tris.push(t);
                }
                i += 1;
            }
        }
        edge_offsets.push(edge_tris.len() as u32);
        EdgeTopology {
            edges,
            edge_offsets,
            edge_tris,
            tri_edges,
        }
    }

    pub fn tris_of(&self, e: usize) -> &[u32] {
        &self.edge_tris[self.edge_offsets[e] as usize..self.edge_offsets[e + 1] as usize]
    }

    pub fn valence(&self, e: usize) -> usize {
        (self.edge_offsets[e + 1] - self.edge_offsets[e]) as usize
    }

    pub fn boundary_edges(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.edges.len()).filter(|&e| self.valence(e) == 1)
    }

    pub fn non_manifold_edges(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.edges.len()).filter(|&e| self.valence(e) > 2)
    }
}

/// Every half-edge as (smaller vertex, larger vertex, 3 × triangle + corner),
/// in increasing order. A counting sort on the smaller vertex, then a tiny
/// sort per vertex: linear, where `sort_unstable` of the 5.3M half-edges of
/// a 1.8M-triangle input was a fifth of the whole remesh. Subsets with
/// sparse vertex numbers (far more vertices than half-edges) sort directly.
fn sorted_half_edges(tris: &[[u32; 3]]) -> Vec<(u32, u32, u32)> {
    let n_half = tris.len() * 3;
    let n_vertices = tris
        .iter()
        .flat_map(|t| t.iter())
        .max()
        .map_or(0, |&m| m as usize + 1);
    let half_edge = |h: usize| {
        let (tri, k) = (tris[h / 3], h % 3);
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        (a.min(b), a.max(b), h as u32)
    };
    if n_vertices > 2 * n_half {
        let mut half: Vec<(u32, u32, u32)> = (0..n_half).map(half_edge).collect();
        half.sort_unstable();
        return half;
    }
    let mut start = vec![0u32; n_vertices + 1];
    for h in 0..n_half {
        start[half_edge(h).0 as usize + 1] += 1;
    }
    for v in 0..n_vertices {
        start[v + 1] += start[v];
    }
    let mut next = start.clone();
    let mut half = vec![(0u32, 0u32, 0u32); n_half];
    for h in 0..n_half {
        let e = half_edge(h);
        let slot = &mut next[e.0 as usize];
        half[*slot as usize] = e;
        *slot += 1;
    }
    for v in 0..n_vertices {
        half[start[v] as usize..start[v + 1] as usize].sort_unstable();
    }
    half
}

/// Boundary loops as ordered vertex cycles, each following the orientation of
/// its triangles where they agree. Deterministic: loops start at their
/// lowest-numbered boundary edge, in edge order.
pub fn boundary_loops(tris: &[[u32; 3]], topo: &EdgeTopology) -> Vec<Vec<u32>> {
    // directed boundary half-edges a -> b as they appear in their triangle
    let mut out_edges: std::collections::HashMap<u32, Vec<(u32, usize)>> = Default::default();
    let mut directed = Vec::new();
    for e in topo.boundary_edges() {
        let t = topo.tris_of(e)[0] as usize;
        let k = topo.tri_edges[t]
            .iter()
            .position(|&x| x as usize == e)
            .unwrap();
        let (a, b) = (tris[t][k], tris[t][(k + 1) % 3]);
        directed.push((e, a, b));
        out_edges.entry(a).or_default().push((b, e));
        out_edges.entry(b).or_default().push((a, e)); // reverse direction, used if orientation disagrees
    }
    let mut used = std::collections::HashSet::new();
    let mut loops = Vec::new();
    for &(e0, a0, b0) in &directed {
        if used.contains(&e0) {
            continue;
        }
        used.insert(e0);
        let mut cycle = vec![a0];
        let mut cur = b0;
        let mut guard = 0usize;
        while cur != a0 && guard <= directed.len() {
            guard += 1;
            cycle.push(cur);
            // prefer an unused edge leaving `cur` in the triangle orientation
            let next = out_edges
                .get(&cur)
                .and_then(|c| c.iter().find(|(_, e)| !used.contains(e)).copied());
            match next {
                Some((n, e)) => {
                    used.insert(e);
                    cur = n;
                }
                None => break, // an open chain (non-manifold boundary): keep what we have
            }
        }
        loops.push(cycle);
    }
    loops
}

/// The root of `x` in a union-find forest stored as parent links, halving
/// the path on the way.
pub fn find_root(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

/// Edge-connected components: a component id per triangle (ids in order of first triangle).
pub fn components(n_tris: usize, topo: &EdgeTopology) -> (Vec<u32>, usize) {
    connected(n_tris, topo, |_| true)
}

/// Sheets: the components joined across edges of exactly two triangles
/// only (an edge of three or more bounds every sheet there); a sheet id
/// per triangle, in order of first triangle, and the count.
pub fn sheets(n_tris: usize, topo: &EdgeTopology) -> (Vec<u32>, usize) {
    connected(n_tris, topo, |e| topo.valence(e) == 2)
}

/// Triangles joined across the edges `joins` accepts: an id per triangle
/// (in order of first triangle) and the count.
fn connected(
    n_tris: usize,
    topo: &EdgeTopology,
    joins: impl Fn(usize) -> bool,
) -> (Vec<u32>, usize) {
    let mut parent: Vec<u32> = (0..n_tris as u32).collect();
    for e in (0..topo.edges.len()).filter(|&e| joins(e)) {
        let ts = topo.tris_of(e);
        for w in ts.windows(2) {
            let (a, b) = (find_root(&mut parent, w[0]), find_root(&mut parent, w[1]));
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    let mut label = std::collections::HashMap::new();
    let id: Vec<u32> = (0..n_tris as u32)
        .map(|t| {
            let r = find_root(&mut parent, t);
            let n = label.len() as u32;
            *label.entry(r).or_insert(n)
        })
        .collect();
    (id, label.len())
}

/// Topological summary of one edge-connected component.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentTopology {
    pub triangles: usize,
    pub vertices: usize,
    pub edges: usize,
    pub boundary_loops: usize,
    /// Euler characteristic V − E + F.
    pub euler: i64,
    /// (2 − χ − N_B)/2; not an integer for non-manifold components.
    pub genus: f64,
}

/// Per-component V, E, F, boundary loops and genus.
pub fn component_topology(tris: &[[u32; 3]], topo: &EdgeTopology) -> Vec<ComponentTopology> {
    let (comp, n) = components(tris.len(), topo);
    let mut f = vec![0usize; n];
    for &c in &comp {
        f[c as usize] += 1;
    }
    let mut e = vec![0usize; n];
    for ei in 0..topo.edges.len() {
        e[comp[topo.tris_of(ei)[0] as usize] as usize] += 1;
    }
    let mut v = vec![0usize; n];
    let mut seen = std::collections::HashSet::new();
    for (t, tri) in tris.iter().enumerate() {
        for &x in tri {
            if seen.insert((comp[t], x)) {
                v[comp[t] as usize] += 1;
            }
        }
    }
    let mut b = vec![0usize; n];
    let mut vert_comp = std::collections::HashMap::new();
    for ei in topo.boundary_edges() {
        let c = comp[topo.tris_of(ei)[0] as usize];
        vert_comp.insert(topo.edges[ei][0], c);
        vert_comp.insert(topo.edges[ei][1], c);
    }
    for lp in boundary_loops(tris, topo) {
        if let Some(&c) = vert_comp.get(&lp[0]) {
            b[c as usize] += 1;
        }
    }
    (0..n)
        .map(|c| {
            let euler = v[c] as i64 - e[c] as i64 + f[c] as i64;
            ComponentTopology {
                triangles: f[c],
                vertices: v[c],
                edges: e[c],
                boundary_loops: b[c],
                euler,
                genus: (2 - euler - b[c] as i64) as f64 / 2.0,
            }
        })
        .collect()
}

/// Manifold edges whose two triangles traverse them in the same direction
/// (inconsistent orientation).
pub fn inconsistent_edges(tris: &[[u32; 3]], topo: &EdgeTopology) -> usize {
    (0..topo.edges.len())
        .filter(|&e| topo.valence(e) == 2)
        .filter(|&e| {
            let dir = |t: u32| {
                let t = tris[t as usize];
                let [a, _] = topo.edges[e];
                (0..3).any(|k| t[k] == a && topo.edges[e].contains(&t[(k + 1) % 3]))
            };
            let ts = topo.tris_of(e);
            dir(ts[0]) == dir(ts[1])
        })
        .count()
}

/// Vertices whose triangles form more than one fan (joined through edges at the vertex).
pub fn non_manifold_vertices(tris: &[[u32; 3]], topo: &EdgeTopology) -> usize {
    let n = tris
        .iter()
        .flatten()
        .map(|&v| v as usize + 1)
        .max()
        .unwrap_or(0);
    // union-find over corners (triangle, vertex): corners of the same vertex joined across edges
    let mut parent: Vec<usize> = (0..tris.len() * 3).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    let corner = |t: usize, v: u32| t * 3 + tris[t].iter().position(|&x| x == v).unwrap();
    for e in 0..topo.edges.len() {
        let ts = topo.tris_of(e);
        for w in ts.windows(2) {
            for &v in &topo.edges[e] {
                let (a, b) = (
                    find(&mut parent, corner(w[0] as usize, v)),
                    find(&mut parent, corner(w[1] as usize, v)),
                );
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut fans = vec![std::collections::HashSet::new(); n];
    for t in 0..tris.len() {
        for k in 0..3 {
            let r = find(&mut parent, t * 3 + k);
            fans[tris[t][k] as usize].insert(r);
        }
    }
    fans.iter().filter(|f| f.len() > 1).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counting_sort_of_half_edges_matches_a_plain_sort() {
        // a grid with some vertex numbers unused, and a subset with sparse numbers
        let mut tris = Vec::new();
        for i in 0..20u32 {
            for j in 0..20u32 {
                let v = |a: u32, b: u32| 3 * (a * 21 + b);
                tris.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                tris.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
            }
        }
        for subset in [&tris[..], &tris[100..110]] {
            let mut plain: Vec<(u32, u32, u32)> = subset
                .iter()
                .enumerate()
                .flat_map(|(t, tri)| {
                    (0..3).map(move |k| {
                        let (a, b) = (tri[k], tri[(k + 1) % 3]);
                        (a.min(b), a.max(b), 3 * t as u32 + k as u32)
                    })
                })
                .collect();
            plain.sort_unstable();
            assert_eq!(sorted_half_edges(subset), plain);
        }
    }

    #[test]
    fn bowtie_vertex_and_flipped_triangle_are_counted() {
        let tris = vec![[0, 1, 2], [0, 3, 4]];
        let topo = EdgeTopology::build(&tris);
        assert_eq!(non_manifold_vertices(&tris, &topo), 1);
        let s = crate::mesh::shapes::icosphere(1.0, 1);
        let mut t = s.triangles.clone();
        assert_eq!(inconsistent_edges(&t, &EdgeTopology::build(&t)), 0);
        assert_eq!(non_manifold_vertices(&t, &EdgeTopology::build(&t)), 0);
        t[0].swap(1, 2);
        assert_eq!(inconsistent_edges(&t, &EdgeTopology::build(&t)), 3);
    }
}
