//! Centerlines computed from the vessel surface itself, so that no VMTK run
//! is needed: the level sets of the distance from the inlet, walked along
//! the surface, are rings around the vessel; each ring's centroid is a
//! centerline point and rings that touch from one level to the next are
//! joined (a level-set diagram of the geodesic distance, after Lazarus and
//! Verroust, 1999).
//!
//! Input: the open vessel surface (triangles over nodes) with its boundary
//! loops. The inlet is the loop of the largest opening. Output: centerlines
//! from the inlet's centre, through the ring centroids, to each outlet's
//! centre, as one line per outlet (VMTK's layout).
//!
//! The distance is Dijkstra's over the mesh edges from the inlet's nodes
//! (a few percent longer than the true geodesic, which shifts the levels a
//! little and not the rings' centres). The levels are `LEVEL_SPACING` median
//! edges apart, so that each band's nodes join up into rings.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use crate::diag::{Error, Result};
use crate::mesh::topology::{boundary_loops, EdgeTopology};
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{add, cross, norm, scale, sub};

use crate::mesh::centerline::Centerlines;

/// Levels of the distance this many median edge lengths apart.
const LEVEL_SPACING: f64 = 3.0;
/// Levels at most this fraction of the narrowest opening's radius apart
/// (a coarser surface is split in four first, up to `MAX_SPLITS` times).
const LEVELS_PER_RADIUS_SPACING: f64 = 0.3;
const MAX_SPLITS: usize = 3;

/// Each triangle into four at its edges' midpoints (the surface's shape and
/// orientation unchanged).
fn split_in_four(nodes: &mut Vec<Point>, tris: &[[u32; 3]], topo: &EdgeTopology) -> Vec<[u32; 3]> {
    let first = nodes.len() as u32;
    for e in &topo.edges {
        nodes.push(scale(add(nodes[e[0] as usize], nodes[e[1] as usize]), 0.5));
    }
    let mut out = Vec::with_capacity(4 * tris.len());
    for (t, tri) in tris.iter().enumerate() {
        let m = topo.tri_edges[t].map(|e| first + e);
        // tri_edges[t][k] is the edge from corner k to corner k+1
        let [a, b, c] = *tri;
        out.push([a, m[0], m[2]]);
        out.push([m[0], b, m[1]]);
        out.push([m[2], m[1], c]);
        out.push([m[0], m[1], m[2]]);
    }
    out
}

#[derive(PartialEq)]
struct Item(f64, u32);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0)
    }
}

fn centroid(nodes: &[Point], ids: &[u32]) -> Point {
    let s = ids.iter().fold([0.0; 3], |a, &v| add(a, nodes[v as usize]));
    scale(s, 1.0 / ids.len().max(1) as f64)
}

fn opening_area(nodes: &[Point], lp: &[u32]) -> f64 {
    let mut a = [0.0; 3];
    for i in 0..lp.len() {
        a = add(
            a,
            scale(
                cross(
                    nodes[lp[i] as usize],
                    nodes[lp[(i + 1) % lp.len()] as usize],
                ),
                0.5,
            ),
        );
    }
    norm(a)
}

/// Centerlines of the vessel surface `tris` over `nodes`.
pub fn centerlines(nodes: &[Point], tris: &[[u32; 3]]) -> Result<Centerlines> {
    // a coarse surface is split until its levels are fine against the
    // narrowest opening (each split halves the edges)
    let mut nodes = nodes.to_vec();
    let mut tris = tris.to_vec();
    for _ in 0..MAX_SPLITS {
        let topo = EdgeTopology::build(&tris);
        let loops = boundary_loops(&tris, &topo);
        let narrowest = loops
            .iter()
            .map(|lp| (opening_area(&nodes, lp) / std::f64::consts::PI).sqrt())
            .fold(f64::INFINITY, f64::min);
        let mut lengths: Vec<f64> = topo
            .edges
            .iter()
            .map(|e| norm(sub(nodes[e[0] as usize], nodes[e[1] as usize])))
            .collect();
        if lengths.is_empty() {
            break;
        }
        let mid = lengths.len() / 2;
        let (_, median, _) = lengths.select_nth_unstable_by(mid, f64::total_cmp);
        if LEVEL_SPACING * *median <= LEVELS_PER_RADIUS_SPACING * narrowest {
            break;
        }
        tris = split_in_four(&mut nodes, &tris, &topo);
    }
    let nodes = &nodes[..];
    let tris = &tris[..];
    let topo = EdgeTopology::build(tris);
    let loops = boundary_loops(tris, &topo);
    if loops.len() < 2 {
        return Err(Error::other(format!(
            "the vessel surface has {} open end(s): centerlines are computed between an inlet and at least one outlet",
            loops.len()
        ))
        .with_hint("cut the vessel open at its ends, or give Field[n].FileName (VMTK's centerlines)"));
    }
    let inlet = (0..loops.len())
        .max_by(|&a, &b| opening_area(nodes, &loops[a]).total_cmp(&opening_area(nodes, &loops[b])))
        .expect("loops");
    let mut adjacency: Vec<Vec<(u32, f64)>> = vec![Vec::new(); nodes.len()];
    let mut lengths = Vec::with_capacity(topo.edges.len());
    for e in &topo.edges {
        let l = norm(sub(nodes[e[0] as usize], nodes[e[1] as usize]));
        adjacency[e[0] as usize].push((e[1], l));
        adjacency[e[1] as usize].push((e[0], l));
        lengths.push(l);
    }
    lengths.sort_by(f64::total_cmp);
    let median = lengths[lengths.len() / 2];
    // bands wider than the edges, so that each band's nodes join up into rings
    let spacing = (LEVEL_SPACING * median).max(f64::MIN_POSITIVE);
    // Dijkstra from the inlet's nodes
    let mut dist = vec![f64::INFINITY; nodes.len()];
    let mut heap = BinaryHeap::new();
    for &v in &loops[inlet] {
        dist[v as usize] = 0.0;
        heap.push(Item(0.0, v));
    }
    while let Some(Item(d, v)) = heap.pop() {
        if d > dist[v as usize] {
            continue;
        }
        for &(w, l) in &adjacency[v as usize] {
            let nd = d + l;
            if nd < dist[w as usize] {
                dist[w as usize] = nd;
                heap.push(Item(nd, w));
            }
        }
    }
    // rings: connected pieces of each level band
    let used: Vec<bool> = {
        let mut u = vec![false; nodes.len()];
        for t in tris {
            for &v in t {
                u[v as usize] = true;
            }
        }
        u
    };
    let level = |v: u32| (dist[v as usize] / spacing).floor() as i64;
    let mut ring_of = vec![u32::MAX; nodes.len()];
    let mut rings: Vec<(i64, Vec<u32>)> = Vec::new();
    for start in 0..nodes.len() as u32 {
        if !used[start as usize]
            || ring_of[start as usize] != u32::MAX
            || !dist[start as usize].is_finite()
        {
            continue;
        }
        let l = level(start);
        let id = rings.len() as u32;
        let mut members = vec![start];
        ring_of[start as usize] = id;
        let mut i = 0;
        while i < members.len() {
            let v = members[i];
            i += 1;
            for &(w, _) in &adjacency[v as usize] {
                if ring_of[w as usize] == u32::MAX && dist[w as usize].is_finite() && level(w) == l
                {
                    ring_of[w as usize] = id;
                    members.push(w);
                }
            }
        }
        rings.push((l, members));
    }
    if rings.iter().all(|r| r.0 == 0) {
        return Err(Error::other(
            "the vessel surface is not connected to its inlet",
        ));
    }
    // rings touching from one level to the next
    let mut next: HashMap<u32, Vec<u32>> = HashMap::new();
    for e in &topo.edges {
        let (a, b) = (ring_of[e[0] as usize], ring_of[e[1] as usize]);
        if a == u32::MAX || b == u32::MAX || a == b {
            continue;
        }
        let (la, lb) = (rings[a as usize].0, rings[b as usize].0);
        let (lo, hi) = match la.cmp(&lb) {
            Ordering::Less => (a, b),
            Ordering::Greater => (b, a),
            Ordering::Equal => continue,
        };
        let list = next.entry(lo).or_default();
        if !list.contains(&hi) {
            list.push(hi);
        }
    }
    let centres: Vec<Point> = rings.iter().map(|(_, m)| centroid(nodes, m)).collect();
    // walk from the inlet ring(s) to every leaf; a ring at an outlet ends at
    // the outlet's centre
    let mut points: Vec<Point> = vec![centroid(nodes, &loops[inlet])];
    let mut lines: Vec<Vec<u32>> = Vec::new();
    let outlet_of: HashMap<u32, usize> = loops
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != inlet)
        .flat_map(|(i, lp)| lp.iter().map(move |&v| (v, i)))
        .collect();
    let starts: Vec<u32> = (0..rings.len() as u32)
        .filter(|&r| rings[r as usize].0 == 0)
        .collect();
    let mut point_of_ring: HashMap<u32, u32> = HashMap::new();
    let mut stack: Vec<(u32, Vec<u32>)> = starts.iter().map(|&r| (r, vec![0u32])).collect();
    let mut visited = vec![false; rings.len()];
    let mut reached = std::collections::HashSet::new();
    while let Some((r, mut path)) = stack.pop() {
        if visited[r as usize] {
            continue;
        }
        visited[r as usize] = true;
        let p = *point_of_ring.entry(r).or_insert_with(|| {
            points.push(centres[r as usize]);
            (points.len() - 1) as u32
        });
        path.push(p);
        let children: Vec<u32> = next
            .get(&r)
            .map(|c| {
                c.iter()
                    .copied()
                    .filter(|&c| !visited[c as usize])
                    .collect()
            })
            .unwrap_or_default();
        // a ring at an outlet ends a line at the outlet's centre; a leaf
        // elsewhere (a ring cut off where the levels turn, at a junction)
        // is a spur, not a line
        let mut outlets: Vec<usize> = rings[r as usize]
            .1
            .iter()
            .filter_map(|v| outlet_of.get(v).copied())
            .collect();
        outlets.sort_unstable();
        outlets.dedup();
        for o in outlets {
            if reached.insert(o) {
                let mut line = path.clone();
                points.push(centroid(nodes, &loops[o]));
                line.push((points.len() - 1) as u32);
                lines.push(line);
            }
        }
        for c in children {
            stack.push((c, path.clone()));
        }
    }
    if reached.len() + 1 < loops.len() {
        let missed = (0..loops.len())
            .find(|o| *o != inlet && !reached.contains(o))
            .expect("one missed");
        let c = centroid(nodes, &loops[missed]);
        return Err(Error::other(format!(
            "no centerline reaches the open end at ({:.6}, {:.6}, {:.6}) from the inlet",
            c[0], c[1], c[2]
        ))
        .with_hint("give Field[n].FileName (VMTK's centerlines) for this vessel"));
    }
    // longest first, so the first line starts at the inlet like VMTK's
    lines.sort_by_key(|l| std::cmp::Reverse(l.len()));
    Centerlines::from_lines(points, &lines, None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::centerline::CenterlineIndex;

    #[test]
    fn the_centerline_of_a_straight_tube_is_its_axis() {
        let tube = crate::mesh::shapes::open_cylinder(1.0, 10.0, 32, 50);
        let c = centerlines(&tube.nodes, &tube.triangles).unwrap();
        // every point within a few percent of the radius of the axis
        for p in &c.points {
            assert!((p[0] * p[0] + p[1] * p[1]).sqrt() < 0.05, "{p:?}");
        }
        assert!((c.length() - 10.0).abs() < 0.5, "{}", c.length());
        let r = c.radii(&tube.nodes, &tube.triangles);
        let index = CenterlineIndex::new(c, r);
        assert!((index.nearest([0.98, 0.0, 5.0]).radius - 0.995).abs() < 0.02);
    }

    #[test]
    fn a_y_tube_gets_one_line_per_outlet_from_the_wider_inlet() {
        let y = crate::mesh::shapes::y_tube(40);
        let c = centerlines(&y.nodes, &y.triangles).unwrap();
        let topo = EdgeTopology::build(&y.triangles);
        assert_eq!(boundary_loops(&y.triangles, &topo).len(), 3);
        let ends: Vec<_> = c.segments.iter().flat_map(|s| *s).collect();
        let mut degree: HashMap<u32, usize> = HashMap::new();
        for v in ends {
            *degree.entry(v).or_default() += 1;
        }
        // the tree has a root, two leaves and at least one junction of degree 3
        assert_eq!(
            degree.values().filter(|&&d| d == 1).count(),
            3,
            "{degree:?}"
        );
        assert!(degree.values().any(|&d| d >= 3));
    }

    #[test]
    fn a_closed_surface_has_no_centerlines_to_compute() {
        let s = crate::mesh::shapes::icosphere(1.0, 2);
        assert!(centerlines(&s.nodes, &s.triangles).is_err());
    }
}
