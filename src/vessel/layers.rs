//! Layers of prisms grown from a meshed vessel wall: outward (Gmsh's
//! `extrudeWall`, a wall of some thickness around the lumen) or inward
//! (harmesh's lumen boundary layer, thin cells along the wall for the
//! velocity gradient there, with tetrahedra in the core).
//!
//! Each wall node moves along its direction: the area-weighted normal,
//! turned away from (outward) or towards (inward) the centerlines, smoothed
//! over its neighbours, and at an open end kept in the plane of the end's
//! loop, so that the layers' sides there continue the cap. A node's total
//! thickness is the layer fraction × the vessel radius at its nearest
//! centerline point, split into layers that grow by the growth ratio from the
//! wall. Every prism is checked as three tetrahedra; where one would be
//! inverted or flat, the thickness at its nodes shrinks (by 0.7, up to 12
//! times) until none is, so no prism is inverted by construction.
//!
//! Output, into the mesh: the prisms (a volume), the far side's triangles
//! (the outer wall, or the lumen's inner wall) and, per open end, a ring of
//! quadrangles; and, for inward layers, where each rim node of the wall went
//! (the caps are meshed over those).

use std::collections::HashMap;

use crate::diag::{Error, Result};
use crate::femesh::{ElementBlock, ElementType, EntityInfo, FeMesh};
use crate::mesh::quality::tet_volume;
use crate::mesh::topology::{boundary_loops, EdgeTopology};
use crate::mesh::vec3::{add, area_weighted_normals, cross, dot, norm, scale, sub, unit};
use crate::model::{Model, Point, PrismLayers, Tag};

/// Thickness at the nodes of a bad prism is multiplied by this, then retried.
const SHRINK: f64 = 0.7;
const SHRINK_ROUNDS: usize = 12;
/// Rounds of smoothing the directions over neighbours.
const DIRECTION_SMOOTHING: usize = 10;
/// Rounds of smoothing the far side along itself.
const FAR_SIDE_SMOOTHING: usize = 5;
/// Rounds of smoothing the radius over neighbours (the thickness follows it).
const RADIUS_SMOOTHING: usize = 60;
/// A prism's tetrahedra must have at least this fraction of the volume of
/// the prism's own size (layer height × triangle area / 3).
const MIN_RELATIVE_VOLUME: f64 = 0.05;

/// What growing the layers did, for the log.
#[derive(Debug, Default)]
pub struct LayerReport {
    pub prisms: usize,
    pub layers: usize,
    /// Wall nodes whose thickness was reduced so that no prism inverts.
    pub thinned: usize,
    /// The thinnest and thickest total thickness as a fraction of the radius.
    pub fraction: (f64, f64),
}

/// Grow `spec` from the wall meshed in `fe`. Prisms are added only when
/// `volumes` is set (-3); the far side and rings always. Returns, for each
/// rim node of the wall, the node it became on the far side.
pub fn grow(
    model: &Model,
    spec: &PrismLayers,
    fe: &mut FeMesh,
    volumes: bool,
) -> Result<(HashMap<u32, u32>, LayerReport)> {
    let index = super::index_for(model, spec.field)?;
    let wall: Vec<[u32; 3]> = fe
        .blocks
        .iter()
        .filter(|b| b.dim == 2 && b.etype == ElementType::Triangle3 && spec.wall.contains(&b.tag))
        .flat_map(|b| b.elements().map(|e| [e[0], e[1], e[2]]))
        .collect();
    if wall.is_empty() {
        return Err(Error::other(format!(
            "the wall {:?} has no triangles to grow layers from",
            spec.wall
        )));
    }
    // local numbering of the wall's nodes
    let mut local: HashMap<u32, u32> = HashMap::new();
    let mut global: Vec<u32> = Vec::new();
    let tris: Vec<[u32; 3]> = wall
        .iter()
        .map(|t| {
            t.map(|v| {
                *local.entry(v).or_insert_with(|| {
                    global.push(v);
                    (global.len() - 1) as u32
                })
            })
        })
        .collect();
    let points: Vec<Point> = global.iter().map(|&v| fe.nodes[v as usize]).collect();
    let n = points.len();
    let topo = EdgeTopology::build(&tris);
    let loops = boundary_loops(&tris, &topo);
    // directions: normals turned to the side asked for
    let normals: Vec<Point> = area_weighted_normals(&points, &tris)
        .into_iter()
        .map(unit)
        .collect();
    let nearest: Vec<_> = points.iter().map(|&p| index.nearest(p)).collect();
    let away: f64 = (0..n)
        .map(|v| dot(normals[v], sub(points[v], nearest[v].point)))
        .sum();
    let sign = if (away >= 0.0) == spec.outward {
        1.0
    } else {
        -1.0
    };
    let mut dir: Vec<Point> = normals.iter().map(|&d| scale(d, sign)).collect();
    // at an open end, the direction stays in the plane of the end's loop
    let mut loop_normal: Vec<Option<Point>> = vec![None; n];
    for lp in &loops {
        let m = loop_plane_normal(&points, lp);
        for &v in lp {
            loop_normal[v as usize] = Some(m);
        }
    }
    let in_plane = |d: Point, m: Option<Point>| match m {
        Some(m) => unit(sub(d, scale(m, dot(d, m)))),
        None => d,
    };
    for v in 0..n {
        dir[v] = in_plane(dir[v], loop_normal[v]);
    }
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for e in &topo.edges {
        neighbours[e[0] as usize].push(e[1]);
        neighbours[e[1] as usize].push(e[0]);
    }
    for _ in 0..DIRECTION_SMOOTHING {
        let next: Vec<Point> = (0..n)
            .map(|v| {
                let s = neighbours[v]
                    .iter()
                    .fold(scale(dir[v], 2.0), |a, &w| add(a, dir[w as usize]));
                in_plane(unit(s), loop_normal[v])
            })
            .collect();
        dir = next;
    }
    // the radius per node, smoothed over the wall: where the nearest
    // centerline jumps from a trunk to a branch, the thickness must not
    let mut radius: Vec<f64> = nearest.iter().map(|q| q.radius).collect();
    for _ in 0..RADIUS_SMOOTHING {
        radius = (0..n)
            .map(|v| {
                let s: f64 = neighbours[v].iter().map(|&w| radius[w as usize]).sum();
                (2.0 * radius[v] + s) / (2.0 + neighbours[v].len() as f64)
            })
            .collect();
    }
    // thickness: fraction of the radius per stack
    let layers: usize = spec.stacks.iter().map(|s| s.0).sum();
    let heights = |v: usize, scale_by: f64| -> Vec<f64> {
        // cumulative heights of the layer tops at node v
        let r = radius[v];
        let mut out = Vec::with_capacity(layers);
        let mut base = 0.0;
        let mut reach = r;
        for &(count, frac) in &spec.stacks {
            let total = frac * reach * scale_by;
            let g = spec.growth;
            let first = if (g - 1.0).abs() < 1e-12 {
                total / count as f64
            } else {
                total * (g - 1.0) / (g.powi(count as i32) - 1.0)
            };
            let mut h = first;
            let mut acc = 0.0;
            for _ in 0..count {
                acc += h;
                out.push(base + acc);
                h *= g;
            }
            base += total;
            reach += frac * reach;
        }
        out
    };
    let mut factor = vec![1.0f64; n];
    let mut thinned = vec![false; n];
    let position = |v: usize, k: usize, factor: &[f64]| -> Point {
        if k == 0 {
            points[v]
        } else {
            add(points[v], scale(dir[v], heights(v, factor[v])[k - 1]))
        }
    };
    // orientation of each wall triangle: does its normal point along the growth?
    let along: Vec<bool> = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| points[v as usize]);
            let nt = cross(sub(b, a), sub(c, a));
            let d = add(
                add(dir[t[0] as usize], dir[t[1] as usize]),
                dir[t[2] as usize],
            );
            dot(nt, d) > 0.0
        })
        .collect();
    for round in 0..=SHRINK_ROUNDS {
        let mut bad: Vec<u32> = Vec::new();
        for (ti, t) in tris.iter().enumerate() {
            let t = if along[ti] { *t } else { [t[0], t[2], t[1]] };
            for k in 0..layers {
                let lo = t.map(|v| position(v as usize, k, &factor));
                let hi = t.map(|v| position(v as usize, k + 1, &factor));
                if !prism_is_valid(lo, hi) {
                    bad.extend_from_slice(&t);
                    break;
                }
            }
        }
        if bad.is_empty() {
            break;
        }
        if round == SHRINK_ROUNDS {
            let p = points[bad[0] as usize];
            return Err(Error::other(format!(
                "the prism layers fold near ({:.6}, {:.6}, {:.6}) however thin they are made",
                p[0], p[1], p[2]
            ))
            .with_hint("a smaller layer thickness, or a finer wall mesh there, keeps them valid"));
        }
        bad.sort_unstable();
        bad.dedup();
        for v in bad {
            factor[v as usize] *= SHRINK;
            thinned[v as usize] = true;
        }
    }
    // the far side is smoothed along itself (its nodes move across their
    // columns, never along them), each move kept only if every prism
    // around the node stays valid: an offset surface is distorted where the
    // wall curves the other way, and this evens it out
    let mut top: Vec<Point> = (0..n)
        .map(|v| sub(position(v, layers, &factor), points[v]))
        .collect();
    let fraction: Vec<Vec<f64>> = (0..n)
        .map(|v| {
            let h = heights(v, factor[v]);
            let total = h.last().copied().unwrap_or(1.0);
            h.iter().map(|x| x / total).collect()
        })
        .collect();
    let level = |v: usize, k: usize, top: &[Point]| -> Point {
        if k == 0 {
            points[v]
        } else {
            add(points[v], scale(top[v], fraction[v][k - 1]))
        }
    };
    let mut star: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (ti, t) in tris.iter().enumerate() {
        for &v in t {
            star[v as usize].push(ti);
        }
    }
    let star_valid = |v: usize, top: &[Point]| {
        star[v].iter().all(|&ti| {
            let t = tris[ti];
            let t = if along[ti] { t } else { [t[0], t[2], t[1]] };
            (0..layers).all(|k| {
                prism_is_valid(
                    t.map(|w| level(w as usize, k, top)),
                    t.map(|w| level(w as usize, k + 1, top)),
                )
            })
        })
    };
    let far_kappa = |v: usize, top: &[Point]| {
        star[v]
            .iter()
            .map(|&ti| {
                let [a, b, c] = tris[ti].map(|w| add(points[w as usize], top[w as usize]));
                crate::mesh::quality::kappa(a, b, c)
            })
            .fold(1.0, f64::min)
    };
    for _ in 0..FAR_SIDE_SMOOTHING {
        for v in 0..n {
            if neighbours[v].is_empty() {
                continue;
            }
            let here = add(points[v], top[v]);
            let centre = scale(
                neighbours[v].iter().fold([0.0; 3], |a, &w| {
                    add(a, add(points[w as usize], top[w as usize]))
                }),
                1.0 / neighbours[v].len() as f64,
            );
            // the apex of the equilateral triangle over each opposite edge
            let far = |w: u32| add(points[w as usize], top[w as usize]);
            let apexes: Vec<Point> = star[v]
                .iter()
                .map(|&ti| {
                    let t = tris[ti];
                    let k = t
                        .iter()
                        .position(|&x| x as usize == v)
                        .expect("in its star");
                    let (b, c) = (far(t[(k + 1) % 3]), far(t[(k + 2) % 3]));
                    let normal = unit(cross(sub(b, here), sub(c, here)));
                    let mid = scale(add(b, c), 0.5);
                    add(
                        mid,
                        scale(
                            unit(cross(normal, sub(c, b))),
                            0.866_025_403_784_438_6 * norm(sub(c, b)),
                        ),
                    )
                })
                .collect();
            let apex_mean = scale(
                apexes.iter().fold([0.0; 3], |a, &p| add(a, p)),
                1.0 / apexes.len() as f64,
            );
            let d = unit(top[v]);
            let old = top[v];
            let before = far_kappa(v, &top);
            let mut best = (before, old);
            for target in [centre, apex_mean] {
                let step = sub(target, here);
                let mut across = sub(step, scale(d, dot(step, d)));
                // a rim node stays in the plane of its loop
                if let Some(m) = loop_normal[v] {
                    across = sub(across, scale(m, dot(across, m)));
                }
                for f in [1.0, 0.5, 0.25] {
                    top[v] = add(old, scale(across, f));
                    let k = far_kappa(v, &top);
                    if k > best.0 && star_valid(v, &top) {
                        best = (k, top[v]);
                    }
                }
            }
            top[v] = best.1;
        }
    }
    // new nodes: level k of wall node v
    let base = fe.nodes.len() as u32;
    for k in 1..=layers {
        for v in 0..n {
            fe.nodes.push(level(v, k, &top));
        }
    }
    let at = |v: u32, k: usize| -> u32 {
        if k == 0 {
            global[v as usize]
        } else {
            base + ((k - 1) * n) as u32 + v
        }
    };
    if volumes {
        let mut conn = Vec::with_capacity(tris.len() * layers * 6);
        for (ti, t) in tris.iter().enumerate() {
            let t = if along[ti] { *t } else { [t[0], t[2], t[1]] };
            for k in 0..layers {
                conn.extend(t.map(|v| at(v, k)));
                conn.extend(t.map(|v| at(v, k + 1)));
            }
        }
        fe.entities.push(EntityInfo {
            dim: 3,
            tag: spec.volume,
            boundary: Vec::new(),
        });
        fe.blocks.push(ElementBlock {
            dim: 3,
            tag: spec.volume,
            etype: ElementType::Prism6,
            conn,
        });
    }
    fe.entities.push(EntityInfo {
        dim: 2,
        tag: spec.far_surface,
        boundary: Vec::new(),
    });
    fe.blocks.push(ElementBlock {
        dim: 2,
        tag: spec.far_surface,
        etype: ElementType::Triangle3,
        conn: tris.iter().flat_map(|t| t.map(|v| at(v, layers))).collect(),
    });
    // rings: the sides of the layers along each boundary curve
    for &(curve, ring) in &spec.rings {
        let on_curve: std::collections::HashSet<u32> = fe
            .blocks
            .iter()
            .filter(|b| b.dim == 1 && b.tag == curve)
            .flat_map(|b| b.conn.iter().copied())
            .collect();
        let Some(lp) = loops.iter().max_by_key(|lp| {
            lp.iter()
                .filter(|&&v| on_curve.contains(&global[v as usize]))
                .count()
        }) else {
            continue;
        };
        let m = lp.len();
        let mut conn = Vec::with_capacity(4 * m * layers);
        for i in 0..m {
            let (a, b) = (lp[i], lp[(i + 1) % m]);
            for k in 0..layers {
                conn.extend([at(a, k), at(b, k), at(b, k + 1), at(a, k + 1)]);
            }
        }
        fe.entities.push(EntityInfo {
            dim: 2,
            tag: ring,
            boundary: vec![curve],
        });
        fe.blocks.push(ElementBlock {
            dim: 2,
            tag: ring,
            etype: ElementType::Quadrangle4,
            conn,
        });
    }
    let rim_map: HashMap<u32, u32> = loops
        .iter()
        .flatten()
        .map(|&v| (global[v as usize], at(v, layers)))
        .collect();
    let fractions: Vec<f64> = (0..n)
        .map(|v| {
            heights(v, factor[v]).last().copied().unwrap_or(0.0) / radius[v].max(f64::MIN_POSITIVE)
        })
        .collect();
    let report = LayerReport {
        prisms: if volumes { tris.len() * layers } else { 0 },
        layers,
        thinned: thinned.iter().filter(|&&t| t).count(),
        fraction: (
            fractions.iter().cloned().fold(f64::INFINITY, f64::min),
            fractions.iter().cloned().fold(0.0, f64::max),
        ),
    };
    Ok((rim_map, report))
}

/// The unit normal of the plane a loop best fits (Newell's method).
fn loop_plane_normal(points: &[Point], lp: &[u32]) -> Point {
    let mut a = [0.0; 3];
    for i in 0..lp.len() {
        let (p, q) = (
            points[lp[i] as usize],
            points[lp[(i + 1) % lp.len()] as usize],
        );
        a = add(a, cross(p, q));
    }
    unit(a)
}

/// A prism with `lo` below and `hi` above (lo's normal pointing at hi) is
/// valid when its three tetrahedra have positive volume, none flat.
pub fn prism_is_valid(lo: [Point; 3], hi: [Point; 3]) -> bool {
    let [a, b, c] = lo;
    let [d, e, f] = hi;
    let height = (norm(sub(d, a)) + norm(sub(e, b)) + norm(sub(f, c))) / 3.0;
    let area = 0.5 * norm(cross(sub(b, a), sub(c, a)));
    let floor = MIN_RELATIVE_VOLUME * height * area / 3.0;
    // the three tetrahedra of the split a-b-c-d, b-c-d-e, c-d-e-f, each of
    // which must turn the right way (positive for a-b-c under its apex)
    [
        tet_volume(a, b, c, d),
        tet_volume(b, c, a, e),
        tet_volume(c, a, b, f),
        tet_volume(d, f, e, a),
        tet_volume(e, d, f, b),
        tet_volume(f, e, d, c),
    ]
    .iter()
    .all(|&v| v > floor)
}

/// The prisms of a mesh, each checked (`prism_is_valid`): the count of
/// inverted or flat ones.
pub fn inverted_prisms(nodes: &[Point], conn: &[u32]) -> usize {
    conn.chunks_exact(6)
        .filter(|p| {
            let lo = [p[0], p[1], p[2]].map(|v| nodes[v as usize]);
            let hi = [p[3], p[4], p[5]].map(|v| nodes[v as usize]);
            !prism_is_valid(lo, hi)
        })
        .count()
}

/// The curve tags that inward layers start from, with their layers' spec index.
pub fn inward_rims(model: &Model) -> Vec<Tag> {
    model
        .prism_layers
        .iter()
        .filter(|l| !l.outward)
        .flat_map(|l| l.rings.iter().map(|r| r.0))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri_prism(h: f64, shift: f64) -> ([Point; 3], [Point; 3]) {
        let lo = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let hi = lo.map(|p| [p[0] + shift, p[1], p[2] + h]);
        (lo, hi)
    }

    #[test]
    fn an_upright_prism_is_valid_and_an_inverted_or_sheared_one_is_not() {
        let (lo, hi) = tri_prism(0.2, 0.0);
        assert!(prism_is_valid(lo, hi));
        let (lo, hi) = tri_prism(-0.2, 0.0);
        assert!(!prism_is_valid(lo, hi));
        // a sheared prism is still a prism
        let (lo, hi) = tri_prism(0.2, 1.5);
        assert!(prism_is_valid(lo, hi));
        // a top turned over (two of its nodes crossed): some tetrahedra invert
        let (lo, hi) = tri_prism(0.2, 0.0);
        assert!(!prism_is_valid(lo, [hi[0], hi[2], hi[1]]));
        // a top pulled across the bottom's edge: one corner folds
        let (lo, mut hi) = tri_prism(0.2, 0.0);
        hi[2] = [0.0, -0.5, 0.2];
        assert!(!prism_is_valid(lo, hi));
        let (lo, hi) = tri_prism(1e-9, 0.0);
        assert!(prism_is_valid(lo, hi), "thin is fine when it is upright");
    }
}
