//! Generated test surfaces with known topology: spheres, tori, open cylinders,
//! and any implicit surface f(x) = 0 through marching tetrahedra (which gives
//! the staircase-like, badly shaped triangles of segmented medical images).
//!
//! All outputs are consistently oriented with outward normals (towards f > 0
//! for implicit surfaces).

use crate::mesh::vec3::{cross, dot, sub};
use std::collections::HashMap;

use crate::mesh::vec3::Point;

/// A plain indexed triangle mesh.
#[derive(Debug, Clone, Default)]
pub struct Shape {
    pub nodes: Vec<Point>,
    pub triangles: Vec<[u32; 3]>,
}

/// Two shapes as one, `b`'s nodes after `a`'s (its triangles renumbered):
/// the components of a multi-component input.
pub fn union(a: &Shape, b: &Shape) -> Shape {
    let n = a.nodes.len() as u32;
    Shape {
        nodes: a.nodes.iter().chain(&b.nodes).copied().collect(),
        triangles: a
            .triangles
            .iter()
            .copied()
            .chain(b.triangles.iter().map(|t| t.map(|v| v + n)))
            .collect(),
    }
}

/// Latitude-longitude sphere: closed, genus 0.
pub fn uv_sphere(radius: f64, n_lat: usize, n_lon: usize) -> Shape {
    let mut s = Shape::default();
    s.nodes.push([0.0, 0.0, radius]);
    for i in 1..n_lat {
        let th = std::f64::consts::PI * i as f64 / n_lat as f64;
        for j in 0..n_lon {
            let ph = 2.0 * std::f64::consts::PI * j as f64 / n_lon as f64;
            s.nodes.push([
                radius * th.sin() * ph.cos(),
                radius * th.sin() * ph.sin(),
                radius * th.cos(),
            ]);
        }
    }
    s.nodes.push([0.0, 0.0, -radius]);
    let south = (s.nodes.len() - 1) as u32;
    let ring = |i: usize, j: usize| (1 + (i - 1) * n_lon + j % n_lon) as u32;
    for j in 0..n_lon {
        s.triangles.push([0, ring(1, j), ring(1, j + 1)]);
        s.triangles
            .push([south, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)]);
    }
    for i in 1..n_lat - 1 {
        for j in 0..n_lon {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            s.triangles.push([a, c, d]);
            s.triangles.push([a, d, b]);
        }
    }
    s
}

/// Subdivided icosahedron projected on a sphere: closed, genus 0, nearly equilateral
/// triangles (κ min about 0.9), 20·4^levels triangles.
pub fn icosphere(radius: f64, levels: usize) -> Shape {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut s = Shape {
        nodes: vec![
            [-1.0, t, 0.0],
            [1.0, t, 0.0],
            [-1.0, -t, 0.0],
            [1.0, -t, 0.0],
            [0.0, -1.0, t],
            [0.0, 1.0, t],
            [0.0, -1.0, -t],
            [0.0, 1.0, -t],
            [t, 0.0, -1.0],
            [t, 0.0, 1.0],
            [-t, 0.0, -1.0],
            [-t, 0.0, 1.0],
        ],
        triangles: vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ],
    };
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut tris = Vec::with_capacity(s.triangles.len() * 4);
        for t in s.triangles.clone() {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
                m[k] = *mid.entry((a, b)).or_insert_with(|| {
                    let (p, q) = (s.nodes[a as usize], s.nodes[b as usize]);
                    s.nodes.push([
                        (p[0] + q[0]) / 2.0,
                        (p[1] + q[1]) / 2.0,
                        (p[2] + q[2]) / 2.0,
                    ]);
                    (s.nodes.len() - 1) as u32
                });
            }
            tris.extend([
                [t[0], m[0], m[2]],
                [t[1], m[1], m[0]],
                [t[2], m[2], m[1]],
                [m[0], m[1], m[2]],
            ]);
        }
        s.triangles = tris;
    }
    for p in s.nodes.iter_mut() {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        *p = p.map(|x| radius * x / l);
    }
    s
}

/// The surface of an axis-aligned box, each face split into n×n squares (2
/// triangles each), oriented outward. Returns the shape and, for each of the 6
/// faces (-x, +x, -y, +y, -z, +z), the range of its triangles in `triangles`.
pub fn box_surface(lo: Point, hi: Point, n: usize) -> (Shape, [std::ops::Range<usize>; 6]) {
    let mut s = Shape::default();
    let mut index: HashMap<[usize; 3], u32> = HashMap::new();
    let mut node = |g: [usize; 3], s: &mut Shape| {
        *index.entry(g).or_insert_with(|| {
            s.nodes
                .push([0, 1, 2].map(|k| lo[k] + (hi[k] - lo[k]) * g[k] as f64 / n as f64));
            (s.nodes.len() - 1) as u32
        })
    };
    let mut ranges: Vec<std::ops::Range<usize>> = Vec::new();
    for axis in 0..3 {
        for side in 0..2 {
            let start = s.triangles.len();
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..n {
                for j in 0..n {
                    let g = |a: usize, b: usize| {
                        let mut g = [0; 3];
                        g[axis] = side * n;
                        g[u] = a;
                        g[v] = b;
                        g
                    };
                    let q = [g(i, j), g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)]
                        .map(|x| node(x, &mut s));
                    // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis
                    if side == 1 {
                        s.triangles.push([q[0], q[1], q[2]]);
                        s.triangles.push([q[0], q[2], q[3]]);
                    } else {
                        s.triangles.push([q[0], q[2], q[1]]);
                        s.triangles.push([q[0], q[3], q[2]]);
                    }
                }
            }
            ranges.push(start..s.triangles.len());
        }
    }
    let ranges: [std::ops::Range<usize>; 6] = ranges.try_into().expect("six faces");
    (s, ranges)
}

/// Write several triangle lists over one node set as an ASCII multi-solid STL
/// (one solid per list, named solid1, solid2, ...).
pub fn to_multi_solid_ascii(nodes: &[Point], solids: &[Vec<[u32; 3]>]) -> String {
    let mut out = String::new();
    for (i, tris) in solids.iter().enumerate() {
        out += &format!("solid solid{}\n", i + 1);
        for t in tris {
            out += " facet normal 0 0 0\n  outer loop\n";
            for &v in t {
                let p = nodes[v as usize];
                out += &format!("   vertex {:?} {:?} {:?}\n", p[0], p[1], p[2]);
            }
            out += "  endloop\n endfacet\n";
        }
        out += &format!("endsolid solid{}\n", i + 1);
    }
    out
}

/// A unit sphere with a groove around its equator: the radius is
/// 1 − depth·exp(−(z/σ)²). Closed, genus 0. With depth 0.35 and σ = 0.07
/// the groove is about 0.17 wide: a mesh coarser than that bridges it.
pub fn grooved_sphere(depth: f64, sigma: f64) -> Shape {
    let mut s = uv_sphere(1.0, 120, 60);
    for p in &mut s.nodes {
        let r = 1.0 - depth * (-(p[2] / sigma).powi(2)).exp();
        *p = p.map(|x| x * r);
    }
    s
}

/// Torus around the z axis: closed, genus 1.
pub fn torus(major: f64, minor: f64, n_major: usize, n_minor: usize) -> Shape {
    let mut s = Shape::default();
    for i in 0..n_major {
        let u = 2.0 * std::f64::consts::PI * i as f64 / n_major as f64;
        for j in 0..n_minor {
            let v = 2.0 * std::f64::consts::PI * j as f64 / n_minor as f64;
            let r = major + minor * v.cos();
            s.nodes.push([r * u.cos(), r * u.sin(), minor * v.sin()]);
        }
    }
    let id = |i: usize, j: usize| ((i % n_major) * n_minor + j % n_minor) as u32;
    for i in 0..n_major {
        for j in 0..n_minor {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
            s.triangles.push([a, b, d]);
            s.triangles.push([a, d, c]);
        }
    }
    s
}

/// The square [0, side]² in z = 0 as an n × n grid, each cell in two
/// triangles, counter-clockwise (normal +z): genus 0, one boundary loop.
pub fn square_grid(side: f64, n: usize) -> Shape {
    let mut s = Shape::default();
    for j in 0..=n {
        for i in 0..=n {
            s.nodes
                .push([side * i as f64 / n as f64, side * j as f64 / n as f64, 0.0]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            s.triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            s.triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    s
}

/// Open cylinder of radius r along z from 0 to `length`: genus 0, two boundary loops.
pub fn open_cylinder(radius: f64, length: f64, n_around: usize, n_along: usize) -> Shape {
    let mut s = Shape::default();
    for i in 0..=n_along {
        let z = length * i as f64 / n_along as f64;
        for j in 0..n_around {
            let a = 2.0 * std::f64::consts::PI * j as f64 / n_around as f64;
            s.nodes.push([radius * a.cos(), radius * a.sin(), z]);
        }
    }
    let id = |i: usize, j: usize| (i * n_around + j % n_around) as u32;
    for i in 0..n_along {
        for j in 0..n_around {
            let (a, b, c, d) = (id(i, j), id(i, j + 1), id(i + 1, j), id(i + 1, j + 1));
            s.triangles.push([a, b, d]);
            s.triangles.push([a, d, c]);
        }
    }
    s
}

/// `s` as `Merge` leaves it: welded within Gmsh's default tolerance (1e-8
/// of the diagonal) and cleaned (marching tetrahedra's near-coincident
/// vertices merged, the faces they flatten removed).
pub fn as_merged(s: &Shape) -> Shape {
    let corners: Vec<Point> = s
        .triangles
        .iter()
        .flat_map(|t| t.map(|v| s.nodes[v as usize]))
        .collect();
    let welded = super::weld::weld(&corners, super::weld::soup_tolerance(&corners, 1e-8));
    let mut nodes = welded.nodes;
    let tris: Vec<[u32; 3]> = welded
        .corner_to_node
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let opts = super::clean::CleanOptions {
        repair_non_manifold: false,
        min_component_triangles: 0,
    };
    let (triangles, _) = super::clean::clean(&mut nodes, tris, opts);
    Shape { nodes, triangles }
}

/// The zero level set of `f` (negative inside) on a regular grid of `n` cells per
/// axis over the box [lo, hi], by marching tetrahedra (6 tetrahedra per cell).
/// Vertices on a grid edge are shared, so the result is watertight where the
/// surface does not touch the box.
pub fn implicit(f: impl Fn(Point) -> f64, lo: Point, hi: Point, n: [usize; 3]) -> Shape {
    let h = [0, 1, 2].map(|k| (hi[k] - lo[k]) / n[k] as f64);
    let gp = |i: usize, j: usize, k: usize| {
        [
            lo[0] + i as f64 * h[0],
            lo[1] + j as f64 * h[1],
            lo[2] + k as f64 * h[2],
        ]
    };
    let idx = |i: usize, j: usize, k: usize| (i * (n[1] + 1) + j) * (n[2] + 1) + k;
    let mut vals = vec![0.0; (n[0] + 1) * (n[1] + 1) * (n[2] + 1)];
    for i in 0..=n[0] {
        for j in 0..=n[1] {
            for k in 0..=n[2] {
                let v = f(gp(i, j, k));
                // keep the surface off grid points so no vertex is degenerate
                vals[idx(i, j, k)] = if v == 0.0 { 1e-12 } else { v };
            }
        }
    }
    let mut s = Shape::default();
    let mut edge_vertex: HashMap<(usize, usize), u32> = HashMap::new();
    // the 6 tetrahedra of a cube sharing the diagonal 0-7 (corner bits: x=1, y=2, z=4)
    const TETS: [[usize; 4]; 6] = [
        [0, 1, 3, 7],
        [0, 3, 2, 7],
        [0, 2, 6, 7],
        [0, 6, 4, 7],
        [0, 4, 5, 7],
        [0, 5, 1, 7],
    ];
    let grad = |p: Point| {
        let e = 1e-6 * (h[0] + h[1] + h[2]);
        [0, 1, 2].map(|k| {
            let mut a = p;
            let mut b = p;
            a[k] += e;
            b[k] -= e;
            f(a) - f(b)
        })
    };
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let corner = |c: usize| (i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
                for tet in TETS {
                    let ids: Vec<usize> = tet
                        .iter()
                        .map(|&c| {
                            let (a, b, cc) = corner(c);
                            idx(a, b, cc)
                        })
                        .collect();
                    let pts: Vec<Point> = tet
                        .iter()
                        .map(|&c| {
                            let (a, b, cc) = corner(c);
                            gp(a, b, cc)
                        })
                        .collect();
                    let inside: Vec<usize> = (0..4).filter(|&q| vals[ids[q]] < 0.0).collect();
                    let outside: Vec<usize> = (0..4).filter(|&q| vals[ids[q]] >= 0.0).collect();
                    let mut vert = |a: usize, b: usize, s: &mut Shape| {
                        let key = (ids[a].min(ids[b]), ids[a].max(ids[b]));
                        *edge_vertex.entry(key).or_insert_with(|| {
                            let (fa, fb) = (vals[ids[a]], vals[ids[b]]);
                            let t = fa / (fa - fb);
                            let p = [0, 1, 2].map(|c| pts[a][c] + t * (pts[b][c] - pts[a][c]));
                            s.nodes.push(p);
                            (s.nodes.len() - 1) as u32
                        })
                    };
                    let polys: Vec<Vec<u32>> = match inside.len() {
                        1 | 3 => {
                            let (lone, others) = if inside.len() == 1 {
                                (inside[0], &outside)
                            } else {
                                (outside[0], &inside)
                            };
                            vec![others.iter().map(|&o| vert(lone, o, &mut s)).collect()]
                        }
                        2 => {
                            let (a, b) = (inside[0], inside[1]);
                            let (c, d) = (outside[0], outside[1]);
                            let q = [
                                vert(a, c, &mut s),
                                vert(a, d, &mut s),
                                vert(b, d, &mut s),
                                vert(b, c, &mut s),
                            ];
                            vec![vec![q[0], q[1], q[2]], vec![q[0], q[2], q[3]]]
                        }
                        _ => Vec::new(),
                    };
                    for p in polys {
                        let mut t = [p[0], p[1], p[2]];
                        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                            continue;
                        }
                        let [a, b, c] = t.map(|x| s.nodes[x as usize]);
                        let nrm = cross(sub(b, a), sub(c, a));
                        let centre = [0, 1, 2].map(|q| (a[q] + b[q] + c[q]) / 3.0);
                        if dot(nrm, grad(centre)) < 0.0 {
                            t.swap(1, 2);
                        }
                        s.triangles.push(t);
                    }
                }
            }
        }
    }
    s
}

/// Signed distance-like function of a torus in the plane z = 0 centred at `c`.
pub fn torus_fn(p: Point, c: Point, major: f64, minor: f64) -> f64 {
    let (x, y, z) = (p[0] - c[0], p[1] - c[1], p[2] - c[2]);
    let q = (x * x + y * y).sqrt() - major;
    (q * q + z * z).sqrt() - minor
}

/// A closed genus-2 surface: two tori fused side by side.
pub fn double_torus(n: usize) -> Shape {
    let f = |p: Point| {
        torus_fn(p, [-1.0, 0.0, 0.0], 1.0, 0.4).min(torus_fn(p, [1.0, 0.0, 0.0], 1.0, 0.4))
    };
    implicit(
        f,
        [-2.6, -1.6, -0.6],
        [2.6, 1.6, 0.6],
        [n * 52 / 12, n * 32 / 12, n * 12 / 12],
    )
}

/// An open Y-shaped tube (three branches in the xy plane, cut by the grid box):
/// genus 0 with 3 boundary loops, like a vessel bifurcation.
pub fn y_tube(n: usize) -> Shape {
    let branch = |p: Point, angle: f64| {
        let (dx, dy) = (angle.cos(), angle.sin());
        let t = (p[0] * dx + p[1] * dy).max(0.0);
        let q = [p[0] - t * dx, p[1] - t * dy, p[2]];
        (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt() - 0.3
    };
    let f = |p: Point| {
        [
            0.0f64,
            2.0 * std::f64::consts::PI / 3.0,
            4.0 * std::f64::consts::PI / 3.0,
        ]
        .iter()
        .map(|&a| branch(p, a))
        .fold(f64::INFINITY, f64::min)
    };
    implicit(f, [-1.0, -1.0, -0.5], [1.0, 1.0, 0.5], [2 * n, 2 * n, n])
}

/// A vessel bifurcation: a trunk of radius 0.5 along y from y = -2.5 to the
/// junction at the origin, then two branches of radius 0.35 at ±30° from the
/// y axis, their junction rounded (a smooth minimum). Its three ends are cut
/// flat by the planes y = -2.5 (the trunk, the widest opening) and y = 2.4.
/// `n` grid cells per unit length (marching tetrahedra).
pub fn bifurcation(n: usize) -> Shape {
    let segment = |p: Point, a: Point, b: Point| {
        let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
        let t = ((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2])
            / (ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]))
            .clamp(0.0, 1.0);
        let q = [ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]];
        (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt()
    };
    let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
    let f = move |p: Point| {
        let trunk = segment(p, [0.0, -4.0, 0.0], [0.0, 0.0, 0.0]) - 0.5;
        let left = segment(p, [0.0, 0.0, 0.0], [-4.0 * s, 4.0 * c, 0.0]) - 0.35;
        let right = segment(p, [0.0, 0.0, 0.0], [4.0 * s, 4.0 * c, 0.0]) - 0.35;
        // polynomial smooth minimum, radius k: rounds the junction
        let smin = |a: f64, b: f64, k: f64| {
            let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
            b + (a - b) * h - k * h * (1.0 - h)
        };
        smin(smin(left, right, 0.15), trunk, 0.25)
    };
    let (lo, hi) = ([-2.2, -2.5, -0.8], [2.2, 2.4, 0.8]);
    let cells = |k: usize| ((hi[k] - lo[k]) * n as f64).ceil() as usize;
    implicit(f, lo, hi, [cells(0), cells(1), cells(2)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::topology::{component_topology, EdgeTopology};

    /// Volume enclosed by a closed, outward-oriented shape (divergence theorem).
    fn enclosed_volume(s: &Shape) -> f64 {
        s.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| s.nodes[i as usize]);
                dot(a, cross(b, c)) / 6.0
            })
            .sum()
    }

    fn topo(s: &Shape) -> Vec<crate::mesh::topology::ComponentTopology> {
        component_topology(&s.triangles, &EdgeTopology::build(&s.triangles))
    }

    #[test]
    fn a_bifurcation_is_one_open_surface_of_three_ends() {
        let b = bifurcation(12);
        let topo = EdgeTopology::build(&b.triangles);
        assert_eq!(
            crate::mesh::topology::boundary_loops(&b.triangles, &topo).len(),
            3
        );
        assert_eq!(topo.non_manifold_edges().count(), 0);
    }

    #[test]
    fn sphere_is_genus_0_closed() {
        let t = topo(&uv_sphere(1.0, 12, 24));
        assert_eq!(t.len(), 1);
        assert_eq!((t[0].genus, t[0].boundary_loops), (0.0, 0));
    }

    #[test]
    fn icosphere_is_closed_outward_and_well_shaped() {
        let s = icosphere(2.0, 3);
        assert_eq!(s.triangles.len(), 20 * 64);
        let t = topo(&s);
        assert_eq!((t.len(), t[0].genus, t[0].boundary_loops), (1, 0.0, 0));
        let vol = enclosed_volume(&s);
        assert!(vol > 0.95 * 4.0 / 3.0 * std::f64::consts::PI * 8.0, "{vol}");
        let kmin = s
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| s.nodes[i as usize]);
                crate::mesh::quality::kappa(a, b, c)
            })
            .fold(1.0, f64::min);
        assert!(kmin > 0.85, "{kmin}");
    }

    #[test]
    fn box_surface_is_closed_and_outward() {
        let (s, faces) = box_surface([0.0; 3], [1.0, 2.0, 3.0], 3);
        assert_eq!(faces.iter().map(|r| r.len()).sum::<usize>(), 6 * 18);
        let t = topo(&s);
        assert_eq!((t.len(), t[0].genus, t[0].boundary_loops), (1, 0.0, 0));
        let vol = enclosed_volume(&s);
        assert!((vol - 6.0).abs() < 1e-12, "{vol}");
    }

    #[test]
    fn torus_is_genus_1() {
        let t = topo(&torus(2.0, 0.5, 32, 12));
        assert_eq!((t.len(), t[0].genus, t[0].boundary_loops), (1, 1.0, 0));
    }

    #[test]
    fn open_cylinder_has_two_loops() {
        let t = topo(&open_cylinder(1.0, 3.0, 16, 6));
        assert_eq!((t[0].genus, t[0].boundary_loops), (0.0, 2));
    }

    #[test]
    fn marching_tets_double_torus_is_genus_2() {
        let s = double_torus(12);
        let t = topo(&s);
        assert_eq!(t.len(), 1, "{t:?}");
        assert_eq!((t[0].genus, t[0].boundary_loops), (2.0, 0));
        let e = EdgeTopology::build(&s.triangles);
        assert_eq!(e.non_manifold_edges().count(), 0);
    }

    #[test]
    fn y_tube_has_three_loops() {
        let t = topo(&y_tube(16));
        assert_eq!(t.len(), 1);
        assert_eq!((t[0].genus, t[0].boundary_loops), (0.0, 3));
    }

    #[test]
    fn one_triangle_has_one_loop() {
        let s = Shape {
            nodes: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            triangles: vec![[0, 1, 2]],
        };
        let t = topo(&s);
        assert_eq!((t[0].genus, t[0].boundary_loops, t[0].euler), (0.0, 1, 1));
    }

    #[test]
    fn marching_tets_sphere_is_outward() {
        let s = implicit(
            |p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0,
            [-1.3; 3],
            [1.3; 3],
            [10; 3],
        );
        // enclosed volume by the divergence theorem is positive and close to 4/3 pi
        let vol = enclosed_volume(&s);
        assert!(
            (vol - 4.0 / 3.0 * std::f64::consts::PI).abs() < 0.2,
            "{vol}"
        );
    }
}
