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
use crate::mesh::topology::EdgeTopology;
use crate::mesh::vec3::{cross, dist, dot, norm, sub};
use crate::model::Point;

/// Sharp edges whose length × δ covers more than this share of the area are
/// not creases but noise at a finer scale than δ (the staircase of marching
/// cubes has a 90° edge on every voxel step).
pub const MAX_FEATURE_COVER: f64 = 0.2;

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
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    let mut sharp: Vec<(u32, u32, f64)> = Vec::new(); // (tri, tri, edge length)
    for e in 0..topo.edges.len() {
        if let [s, t] = topo.tris_of(e) {
            let [a, b] = topo.edges[e];
            if dot(normals[*s as usize], normals[*t as usize]) < cos_limit {
                sharp.push((*s, *t, dist(nodes[a as usize], nodes[b as usize])));
            } else {
                let (rs, rt) = (find(&mut parent, *s), find(&mut parent, *t));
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
            let r = find(&mut parent, t as u32) as usize;
            let [a, b, c] = tri.map(|v| nodes[v as usize]);
            area[r] += triangle_area(a, b, c);
        }
        let mut shared: std::collections::HashMap<(u32, u32), f64> = Default::default();
        for &(s, t, l) in &sharp {
            let (rs, rt) = (find(&mut parent, s), find(&mut parent, t));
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
            let (ra, rb) = (find(&mut parent, r), find(&mut parent, best[&r].0));
            if ra != rb {
                parent[ra.max(rb) as usize] = ra.min(rb);
            }
        }
    }
    let mut label = vec![u32::MAX; n];
    let mut next = 0u32;
    let mut out = Vec::with_capacity(n);
    for t in 0..n as u32 {
        let r = find(&mut parent, t) as usize;
        if label[r] == u32::MAX {
            label[r] = next;
            next += 1;
        }
        out.push(label[r]);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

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
