//! Splitting a set of triangles with METIS (multilevel graph partitioning) on
//! the triangle dual graph: two triangles are adjacent when they share a
//! manifold edge, and the edge weight is the shared edge's length, so cuts
//! follow short paths. METIS's seed is fixed: the same input gives the same parts.

use crate::mesh::topology::EdgeTopology;
use crate::mesh::vec3::Point;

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
    // not METIS's own Contig option: on the cerebral tree it makes parts
    // contiguous by trading boundary length, and the 4-way cut grew from
    // 49 to 1,509 (fractal, interleaved parts whose maps crowd to nothing)
    graph
        .part_kway(&mut part)
        .map_err(|e| format!("METIS failed: {e}"))?;
    let mut labels: Vec<usize> = part.into_iter().map(|p| p as usize).collect();
    make_contiguous(&mut labels, nparts, |t| {
        neighbours(t).iter().map(|&(j, w)| (j as usize, w))
    });
    Ok(labels)
}

/// Give every part one edge-connected piece: a part's smaller pieces join
/// the neighbouring part they share the longest border with. Pieces with
/// no neighbour in another part (a separate component of the input) stay.
fn make_contiguous<I: Iterator<Item = (usize, f64)>>(
    labels: &mut [usize],
    nparts: usize,
    neighbours: impl Fn(usize) -> I,
) {
    let n = labels.len();
    // pieces move together, so a part can come apart again: repeat
    for _ in 0..nparts.max(2) {
        let mut piece = vec![usize::MAX; n];
        let mut pieces: Vec<(usize, Vec<usize>)> = Vec::new();
        for seed in 0..n {
            if piece[seed] != usize::MAX {
                continue;
            }
            let id = pieces.len();
            let mut members = vec![seed];
            piece[seed] = id;
            let mut i = 0;
            while i < members.len() {
                let t = members[i];
                i += 1;
                for (j, _) in neighbours(t) {
                    if piece[j] == usize::MAX && labels[j] == labels[seed] {
                        piece[j] = id;
                        members.push(j);
                    }
                }
            }
            pieces.push((labels[seed], members));
        }
        let mut largest = vec![usize::MAX; nparts];
        for (id, (label, members)) in pieces.iter().enumerate() {
            let best = largest[*label];
            if best == usize::MAX || members.len() > pieces[best].1.len() {
                largest[*label] = id;
            }
        }
        // moves are decided on this pass's labels, so the order of the
        // pieces does not matter
        let before = labels.to_vec();
        let mut moved = false;
        for (id, (label, members)) in pieces.iter().enumerate() {
            if largest[*label] == id {
                continue;
            }
            let mut border = vec![0.0f64; nparts];
            for &t in members {
                for (j, w) in neighbours(t) {
                    if before[j] != *label {
                        border[before[j]] += w;
                    }
                }
            }
            let (to, &len) = border
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .expect("nparts > 0");
            if len > 0.0 {
                for &t in members {
                    labels[t] = to;
                }
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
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

    /// Dual graph of a strip of `n` cells in a row (unit borders).
    fn row(n: usize) -> impl Fn(usize) -> std::vec::IntoIter<(usize, f64)> {
        move |t| {
            let mut v = Vec::new();
            if t > 0 {
                v.push((t - 1, 1.0));
            }
            if t + 1 < n {
                v.push((t + 1, 1.0));
            }
            v.into_iter()
        }
    }

    #[test]
    fn stray_pieces_join_the_part_around_them() {
        // part 0 has a stray cell inside part 1, part 1 a smaller piece
        // beside part 0's main one
        let mut labels = vec![0, 0, 0, 1, 1, 0, 1, 1, 1, 1];
        make_contiguous(&mut labels, 2, row(10));
        assert_eq!(labels, vec![0, 0, 0, 0, 0, 1, 1, 1, 1, 1]);
        let mut labels = vec![0, 0, 1, 0, 0, 0, 1, 1, 1, 1];
        make_contiguous(&mut labels, 2, row(10));
        assert_eq!(labels, vec![0, 0, 0, 0, 0, 0, 1, 1, 1, 1]);
    }

    #[test]
    fn contiguous_parts_are_left_alone() {
        let mut labels = vec![0, 0, 1, 1, 1, 2, 2];
        make_contiguous(&mut labels, 3, row(7));
        assert_eq!(labels, vec![0, 0, 1, 1, 1, 2, 2]);
    }

    #[test]
    fn a_long_cylinder_splits_into_contiguous_parts_with_short_cuts() {
        // 4 parts of a tube of circumference 2π: 3 ring cuts of length 2π
        // at best; a fractal border would be many times longer
        let s = shapes::open_cylinder(1.0, 20.0, 24, 120);
        let p = split(&s.nodes, &s.triangles, 4).unwrap();
        let topo = EdgeTopology::build(&s.triangles);
        let mut cut = 0.0;
        for e in 0..topo.edges.len() {
            let ts = topo.tris_of(e);
            if ts.len() == 2 && p[ts[0] as usize] != p[ts[1] as usize] {
                let [a, b] = topo.edges[e].map(|i| s.nodes[i as usize]);
                cut +=
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            }
        }
        assert!(cut < 2.0 * 3.0 * std::f64::consts::TAU, "cut length {cut}");
        for part in 0..4 {
            let subset: Vec<u32> = (0..p.len() as u32)
                .filter(|&t| p[t as usize] == part)
                .collect();
            let local: Vec<[u32; 3]> = subset.iter().map(|&t| s.triangles[t as usize]).collect();
            let (_, n) =
                crate::mesh::topology::components(local.len(), &EdgeTopology::build(&local));
            assert_eq!(n, 1, "part {part} in {n} pieces");
        }
    }
}
