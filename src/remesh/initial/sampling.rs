//! Interior points of the new mesh: a Poisson-disk sampling of the input
//! surface at spacing ~δ measured in 3-D.
//!
//! Spacing in 3-D is what the paper's metric-driven planar mesher achieves: the
//! points are placed on the surface, where the metric is the identity, and the
//! (u,v) map is only used afterwards to connect them (`planar.rs`). Candidates
//! are taken triangle by triangle, in input order, from a low-discrepancy
//! pattern, and accepted when no accepted point (or fixed line point) is
//! within `spacing × δ`; so the result is deterministic. A point on the other
//! face of a thin wall (opposite normal) does not block a candidate.

use rustc_hash::FxHashMap;

use crate::mesh::grid::cell_key;
use crate::mesh::quality::triangle_area;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{dist, dot};
use crate::remesh::kernel::project::SurfaceProjector;
use crate::remesh::params::SAMPLE_CANDIDATE_DENSITY;
use crate::remesh::size::SizeField;

/// An accepted interior point: its position, the input triangle it lies in and
/// its barycentric coordinates there.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub point: Point,
    pub triangle: u32,
    pub bary: [f64; 3],
}

/// Sample the surface. `fixed` points (the discretised lines) block
/// candidates whatever their side.
pub fn poisson_disk(
    nodes: &[Point],
    tris: &[[u32; 3]],
    projector: &SurfaceProjector,
    size: &dyn SizeField,
    fixed: &[Point],
    spacing: f64,
) -> Vec<Sample> {
    let cell = fixed
        .first()
        .or(nodes.first())
        .map(|&p| size.size(p) * spacing)
        .unwrap_or(1.0);
    let key = |p: Point| cell_key(p, cell);
    // accepted points: position and normal (None for fixed points)
    let mut grid: FxHashMap<[i32; 3], Vec<(Point, Option<Point>)>> = FxHashMap::default();
    for &p in fixed {
        grid.entry(key(p)).or_default().push((p, None));
    }
    let mut out = Vec::new();
    const A1: f64 = 0.754_877_666_246_692_7;
    const A2: f64 = 0.569_840_290_998_053_2;
    for (t, tri) in tris.iter().enumerate() {
        let [a, b, c] = tri.map(|i| nodes[i as usize]);
        let centroid = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
        let delta = size.size(centroid);
        let n_cand =
            (triangle_area(a, b, c) * SAMPLE_CANDIDATE_DENSITY / (delta * delta)).ceil() as usize;
        let normal = projector.normal(t as u32);
        // a per-triangle phase so neighbouring triangles do not repeat a pattern
        let phase = (t as f64 * 0.618_033_988_749_895) % 1.0;
        for k in 0..n_cand {
            let mut x = (phase + (k as f64 + 0.5) * A1) % 1.0;
            let mut y = (0.5 * phase + (k as f64 + 0.5) * A2) % 1.0;
            if x + y > 1.0 {
                (x, y) = (1.0 - x, 1.0 - y);
            }
            let bary = [1.0 - x - y, x, y];
            let p = [0, 1, 2].map(|k| bary[0] * a[k] + bary[1] * b[k] + bary[2] * c[k]);
            let r = spacing * size.size(p);
            let reach = (r / cell).ceil() as i32;
            let kp = key(p);
            let mut blocked = false;
            'search: for i in -reach..=reach {
                for j in -reach..=reach {
                    for l in -reach..=reach {
                        if let Some(list) = grid.get(&[kp[0] + i, kp[1] + j, kp[2] + l]) {
                            for &(q, n) in list {
                                if dist(p, q) < r && n.is_none_or(|n| dot(n, normal) > 0.0) {
                                    blocked = true;
                                    break 'search;
                                }
                            }
                        }
                    }
                }
            }
            if !blocked {
                grid.entry(kp).or_default().push((p, Some(normal)));
                out.push(Sample {
                    point: p,
                    triangle: t as u32,
                    bary,
                });
            }
        }
    }
    out
}
