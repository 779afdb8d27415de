//! Generated test surfaces with known topology: spheres, tori, open cylinders,
//! and any implicit surface f(x) = 0 through marching tetrahedra (which gives
//! the staircase-like, badly shaped triangles of segmented medical images).
//!
//! All outputs are consistently oriented with outward normals (towards f > 0
//! for implicit surfaces).

use std::collections::HashMap;

use crate::model::Point;

/// A plain indexed triangle mesh.
#[derive(Debug, Clone, Default)]
pub struct Shape {
    pub nodes: Vec<Point>,
    pub triangles: Vec<[u32; 3]>,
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

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: Point, b: Point) -> Point {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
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

/// Write a shape as binary STL bytes.
pub fn to_stl_bytes(s: &Shape) -> Vec<u8> {
    let mut out = Vec::new();
    crate::io::stl::write_binary_stl(&mut out, &s.nodes, s.triangles.iter().copied())
        .expect("writing to memory");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::topology::{component_topology, EdgeTopology};

    fn topo(s: &Shape) -> Vec<crate::mesh::topology::ComponentTopology> {
        component_topology(&s.triangles, &EdgeTopology::build(&s.triangles))
    }

    #[test]
    fn sphere_is_genus_0_closed() {
        let t = topo(&uv_sphere(1.0, 12, 24));
        assert_eq!(t.len(), 1);
        assert_eq!((t[0].genus, t[0].boundary_loops), (0.0, 0));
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
    fn marching_tets_sphere_is_outward() {
        let s = implicit(
            |p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0,
            [-1.3; 3],
            [1.3; 3],
            [10; 3],
        );
        // enclosed volume by the divergence theorem is positive and close to 4/3 pi
        let vol: f64 = s
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| s.nodes[i as usize]);
                dot(a, cross(b, c)) / 6.0
            })
            .sum();
        assert!(
            (vol - 4.0 / 3.0 * std::f64::consts::PI).abs() < 0.2,
            "{vol}"
        );
    }
}
