//! Splitting a set of triangles with METIS (multilevel graph partitioning) on
//! the triangle dual graph: two triangles are adjacent when they share a
//! manifold edge, and the edge weight is the shared edge's length, so cuts
//! follow short paths. METIS's seed is fixed: the same input gives the same parts.

use crate::mesh::topology::EdgeTopology;
use crate::model::Point;

/// METIS keeps its random state in globals: concurrent calls would make each
/// other's results depend on timing, so calls are serialised (each is seeded).
static METIS_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Partition `tris` into `nparts` parts; returns the part of every triangle.
pub fn split(nodes: &[Point], tris: &[[u32; 3]], nparts: usize) -> Result<Vec<usize>, String> {
    let n = tris.len();
    if nparts <= 1 || n <= 1 {
        return Ok(vec![0; n]);
    }
    let nparts = nparts.min(n);
    let topo = EdgeTopology::build(tris);
    // a triangle has at most three manifold neighbours: fixed slots, no
    // per-triangle allocation (a 1.8M-triangle input has 1.8M of them)
    let mut adj: Vec<[(i32, f64); 3]> = vec![[(0, 0.0); 3]; n];
    let mut degree = vec![0u8; n];
    for e in 0..topo.edges.len() {
        let ts = topo.tris_of(e);
        if ts.len() != 2 {
            continue;
        }
        let [a, b] = topo.edges[e].map(|i| nodes[i as usize]);
        let len = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        for (x, y) in [(ts[0], ts[1]), (ts[1], ts[0])] {
            let d = &mut degree[x as usize];
            if (*d as usize) < 3 {
                adj[x as usize][*d as usize] = (y as i32, len);
                *d += 1;
            }
        }
    }
    let neighbours = |t: usize| &adj[t][..degree[t] as usize];
    // integer weights: edge lengths scaled so the mean is about 1000
    let total: f64 = (0..n).flat_map(neighbours).map(|x| x.1).sum();
    let count = degree.iter().map(|&d| d as usize).sum::<usize>().max(1);
    let scale = 1000.0 / (total / count as f64).max(f64::MIN_POSITIVE);
    let mut xadj = Vec::with_capacity(n + 1);
    xadj.push(0i32);
    let mut adjncy = Vec::with_capacity(count);
    let mut adjwgt = Vec::with_capacity(count);
    for t in 0..n {
        for &(j, w) in neighbours(t) {
            adjncy.push(j);
            adjwgt.push(((w * scale).round() as i32).clamp(1, 1_000_000));
        }
        xadj.push(adjncy.len() as i32);
    }
    let mut part = vec![0i32; n];
    if adjncy.is_empty() {
        // no adjacency at all: deal triangles round-robin
        return Ok((0..n).map(|i| i % nparts).collect());
    }
    let _guard = METIS_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let graph = metis::Graph::new(1, nparts as i32, &xadj, &adjncy)
        .map_err(|e| format!("METIS rejected the dual graph: {e}"))?
        .set_adjwgt(&adjwgt)
        .set_option(metis::option::Seed(1));
    let result = if nparts == 2 {
        graph.part_recursive(&mut part)
    } else {
        graph
            .set_option(metis::option::Contig(true))
            .part_kway(&mut part)
    };
    result.map_err(|e| format!("METIS failed: {e}"))?;
    Ok(part.into_iter().map(|p| p as usize).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn a_cylinder_splits_into_balanced_deterministic_parts() {
        let s = shapes::open_cylinder(1.0, 10.0, 16, 40);
        let p = split(&s.nodes, &s.triangles, 4).unwrap();
        let mut count = [0usize; 4];
        for &x in &p {
            count[x] += 1;
        }
        assert!(
            count.iter().all(|&c| c > s.triangles.len() / 6),
            "{count:?}"
        );
        assert_eq!(p, split(&s.nodes, &s.triangles, 4).unwrap());
    }
}
