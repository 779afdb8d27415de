//! Local wall thickness of the input: how far, inward along the normal at
//! each node, the other face of the wall lies.
//!
//! Why: triangles of size δ over a wall thinner than δ cannot follow both of
//! its faces; they meet at a knife edge, and no tetrahedron inside such a
//! ridge can be good. The size field (`adapted.rs`) caps the size by the
//! thickness.
//!
//! Only walls, not gaps between two parts of the surface (outward): capping
//! by the gap as well refines every fold of a folded organ far below δ, for
//! no gain in volume quality.
//!
//! Method: a ray from every node against its area-weighted outward normal,
//! walked through a uniform grid (Amanatides–Woo) up to a range. A hit counts
//! only on a triangle whose normal points back at the node (cos < −0.5), so
//! the risers of a marching-cubes staircase, crossed at a grazing angle, are
//! not taken for the far face of the wall.
//!
//! Input: the triangulation (oriented outward) and, per node, the range to
//! search. Output: per node, the thickness (∞ when nothing is in range).

use rayon::prelude::*;
use rustc_hash::FxHashMap;

use crate::mesh::grid::{bin_triangles, cell_key};
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{area_weighted_normals, cross, dot, norm, sub};
use crate::remesh::params::WALL_FACING_BACK_COS;

/// Per node, the distance inward along its normal to the nearest sheet
/// facing back at it, searched up to `range[v]`; `f64::INFINITY` if none.
pub fn local_thickness(nodes: &[Point], tris: &[[u32; 3]], range: &[f64]) -> Vec<f64> {
    let n = nodes.len();
    let normal = area_weighted_normals(nodes, tris);
    let mut face_normal = Vec::with_capacity(tris.len());
    let mut edge_sum = 0.0;
    for t in tris {
        let [a, b, c] = t.map(|v| nodes[v as usize]);
        let m = cross(sub(b, a), sub(c, a));
        let l = norm(m);
        face_normal.push(if l > 0.0 { m.map(|x| x / l) } else { m });
        edge_sum += norm(sub(b, a)) + norm(sub(c, b)) + norm(sub(a, c));
    }
    if tris.is_empty() {
        return vec![f64::INFINITY; n];
    }
    let cell = 2.0 * edge_sum / (3 * tris.len()) as f64;
    let grid = Grid::new(nodes, tris, cell);
    // no wall is thicker than the surface is wide: a ray walks no farther
    let widest =
        crate::mesh::weld::bbox_diagonal(tris.iter().flatten().map(|&v| &nodes[v as usize]));
    (0..n)
        .into_par_iter()
        .map(|v| {
            let l = norm(normal[v]);
            if l == 0.0 || range[v] <= 0.0 {
                return f64::INFINITY;
            }
            let nv = normal[v].map(|x| x / l);
            let p = nodes[v];
            let facing_back = |t: u32| {
                !tris[t as usize].contains(&(v as u32))
                    && dot(face_normal[t as usize], nv) < WALL_FACING_BACK_COS
            };
            grid.first_hit(p, nv.map(|x| -x), range[v].min(widest), &facing_back)
        })
        .collect()
}

/// Triangles listed in the grid cells their bounding boxes overlap.
struct Grid<'a> {
    nodes: &'a [Point],
    tris: &'a [[u32; 3]],
    cell: f64,
    cells: FxHashMap<[i32; 3], Vec<u32>>,
}

impl<'a> Grid<'a> {
    fn new(nodes: &'a [Point], tris: &'a [[u32; 3]], cell: f64) -> Self {
        Grid {
            nodes,
            tris,
            cell,
            cells: bin_triangles(nodes, tris, cell),
        }
    }

    /// Distance to the first triangle accepted by `accept` that the ray
    /// p + s·dir (unit dir, 0 < s ≤ range) crosses; ∞ if none.
    fn first_hit(&self, p: Point, dir: Point, range: f64, accept: &dyn Fn(u32) -> bool) -> f64 {
        let mut key = cell_key(p, self.cell);
        let step = dir.map(|d| if d > 0.0 { 1 } else { -1 });
        // ray parameter at which the next cell wall is crossed, per axis
        let mut next = [0.0; 3];
        let mut delta = [f64::INFINITY; 3];
        for k in 0..3 {
            if dir[k] != 0.0 {
                let wall = (key[k] + i32::from(dir[k] > 0.0)) as f64 * self.cell;
                next[k] = (wall - p[k]) / dir[k];
                delta[k] = self.cell / dir[k].abs();
            } else {
                next[k] = f64::INFINITY;
            }
        }
        let mut best = f64::INFINITY;
        let mut entered = 0.0;
        loop {
            if let Some(list) = self.cells.get(&key) {
                for &t in list {
                    let [a, b, c] = self.tris[t as usize].map(|i| self.nodes[i as usize]);
                    if let Some(s) = ray_triangle(p, dir, a, b, c) {
                        if s > 0.0 && s <= range && s < best && accept(t) {
                            best = s;
                        }
                    }
                }
            }
            // a hit inside this cell is nearer than anything in later cells
            let k = (0..3)
                .min_by(|&i, &j| next[i].total_cmp(&next[j]))
                .unwrap_or(0);
            if best <= next[k] || entered > range {
                return best;
            }
            entered = next[k];
            key[k] += step[k];
            next[k] += delta[k];
        }
    }
}

/// Parameter s of the crossing of ray p + s·dir with triangle abc
/// (Möller–Trumbore); None if it misses or runs parallel.
fn ray_triangle(p: Point, dir: Point, a: Point, b: Point, c: Point) -> Option<f64> {
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let h = cross(dir, e2);
    let det = dot(e1, h);
    let scale = norm(e1) * norm(e2);
    if det.abs() <= 1e-12 * scale {
        return None;
    }
    let inv = 1.0 / det;
    let s = sub(p, a);
    // a little slack: a ray through a vertex or an edge (the antipode of an
    // icosphere node) must not slip between the triangles that share it
    const SLACK: f64 = 1e-9;
    let u = dot(s, h) * inv;
    if !(-SLACK..=1.0 + SLACK).contains(&u) {
        return None;
    }
    let q = cross(s, e1);
    let w = dot(dir, q) * inv;
    if w < -SLACK || u + w > 1.0 + SLACK {
        return None;
    }
    Some(dot(e2, q) * inv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn a_thin_box_measures_its_thickness_on_both_faces() {
        // a 10 × 10 × 0.5 slab: the nodes of its big faces see the other face
        // 0.5 away; a range below 0.5 sees nothing
        let (s, _) = shapes::box_surface([0.0; 3], [10.0, 10.0, 0.5], 20);
        let t = local_thickness(&s.nodes, &s.triangles, &vec![2.0; s.nodes.len()]);
        let mut face_nodes = 0;
        for (p, &h) in s.nodes.iter().zip(&t) {
            let inner = (1.0..9.0).contains(&p[0]) && (1.0..9.0).contains(&p[1]);
            if inner && (p[2] == 0.0 || p[2] == 0.5) {
                assert!((h - 0.5).abs() < 1e-9, "{p:?}: {h}");
                face_nodes += 1;
            }
        }
        assert!(face_nodes > 100, "{face_nodes}");
        let t = local_thickness(&s.nodes, &s.triangles, &vec![0.4; s.nodes.len()]);
        assert!(t.iter().all(|h| h.is_infinite()));
    }

    #[test]
    fn a_sphere_is_as_thick_as_its_diameter_and_a_gap_is_no_wall() {
        let s = shapes::icosphere(1.0, 3);
        let t = local_thickness(&s.nodes, &s.triangles, &vec![3.0; s.nodes.len()]);
        for &h in &t {
            assert!((h - 2.0).abs() < 0.02, "{h}");
        }
        // a second sphere 0.3 beyond the first along x: the facing poles
        // still see the diameter, not the gap
        let mut nodes = s.nodes.clone();
        let mut tris = s.triangles.clone();
        let base = nodes.len() as u32;
        nodes.extend(s.nodes.iter().map(|p| [p[0] + 2.3, p[1], p[2]]));
        tris.extend(s.triangles.iter().map(|t| t.map(|v| v + base)));
        let t = local_thickness(&nodes, &tris, &vec![3.0; nodes.len()]);
        let pole = nodes
            .iter()
            .position(|p| (p[0] - 1.0).abs() < 1e-9)
            .unwrap();
        assert!((t[pole] - 2.0).abs() < 1e-6, "{}", t[pole]);
        let far = nodes
            .iter()
            .position(|p| (p[0] + 1.0).abs() < 1e-9)
            .unwrap();
        assert!((t[far] - 2.0).abs() < 0.02, "{}", t[far]);
    }

    #[test]
    fn rays_cross_cell_walls_in_every_direction() {
        // a big triangle far from the origin, hit along an oblique ray that
        // walks through many cells of a fine grid
        let nodes = vec![
            [-50.0, -50.0, 7.0],
            [50.0, -50.0, 7.0],
            [0.0, 50.0, 7.0],
            [0.0, 0.0, 0.0],
        ];
        let tris = vec![[0, 1, 2]];
        let grid = Grid::new(&nodes, &tris, 0.25);
        let d = [0.3, -0.2, 1.0];
        let l = norm(d);
        let dir = d.map(|x| x / l);
        let s = grid.first_hit([0.1, 0.1, 0.0], dir, 100.0, &|_| true);
        assert!((s - 7.0 * l).abs() < 1e-9, "{s}");
        let s = grid.first_hit([0.1, 0.1, 0.0], dir.map(|x| -x), 100.0, &|_| true);
        assert!(s.is_infinite());
    }
}
