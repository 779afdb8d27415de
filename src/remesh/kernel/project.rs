//! Closest-point projection onto the input triangulation.
//!
//! The optimiser moves nodes in 3-D and must keep them on the input surface
//! (the rule: never move a node off it). A uniform hash grid holds
//! every input triangle in the cells its bounding box overlaps; a query looks
//! at the 27 cells around the point, so it finds every triangle within one
//! cell size. A normal hint keeps a node on its own side of a thin wall (the
//! two faces of a skull bone can be closer than δ).

use rustc_hash::FxHashMap;

use crate::mesh::grid::{bin_triangles, cell_key};
pub use crate::mesh::nearest::closest_on_triangle;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dot, norm, sub};

pub struct SurfaceProjector<'a> {
    nodes: &'a [Point],
    tris: &'a [[u32; 3]],
    normals: Vec<Point>,
    /// Centroid and circumradius bound of every triangle: a triangle whose
    /// sphere is farther than the best foot so far cannot beat it, which
    /// skips most exact tests on a fine input (many triangles per cell).
    spheres: Vec<(Point, f64)>,
    cell: f64,
    grid: FxHashMap<[i32; 3], Vec<u32>>,
}

/// Where a projection landed.
#[derive(Debug, Clone, Copy)]
pub struct Foot {
    pub point: Point,
    pub triangle: u32,
    pub distance: f64,
}

impl<'a> SurfaceProjector<'a> {
    /// Index `tris` with grid cells of size `cell` (use about the mesh size δ).
    pub fn new(nodes: &'a [Point], tris: &'a [[u32; 3]], cell: f64) -> Self {
        let grid = bin_triangles(nodes, tris, cell);
        let mut normals = Vec::with_capacity(tris.len());
        let mut spheres = Vec::with_capacity(tris.len());
        for tri in tris {
            let [a, b, c] = tri.map(|i| nodes[i as usize]);
            let g = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
            let radius = [a, b, c]
                .iter()
                .map(|&x| norm(sub(x, g)))
                .fold(0.0, f64::max);
            spheres.push((g, radius));
            let n = cross(sub(b, a), sub(c, a));
            let l = norm(n);
            normals.push(if l > 0.0 { n.map(|x| x / l) } else { n });
        }
        SurfaceProjector {
            nodes,
            tris,
            normals,
            spheres,
            cell,
            grid,
        }
    }

    /// The node indices of input triangle `t`.
    pub fn triangle_nodes(&self, t: u32) -> [u32; 3] {
        self.tris[t as usize]
    }

    /// The corners of input triangle `t`.
    pub fn triangle_points(&self, t: u32) -> [Point; 3] {
        self.tris[t as usize].map(|v| self.nodes[v as usize])
    }

    /// The input triangles listed in the grid cells that the box [lo, hi]
    /// overlaps (every triangle that reaches into the box among them), each
    /// once.
    pub fn triangles_in_box(&self, lo: Point, hi: Point) -> Vec<u32> {
        let (lo, hi) = (cell_key(lo, self.cell), cell_key(hi, self.cell));
        let cells = (0..3)
            .map(|k| (hi[k] - lo[k] + 1).max(0) as usize)
            .product::<usize>();
        let mut found: Vec<u32> = if cells > self.tris.len() {
            // a box of more cells than triangles: every triangle is cheaper
            (0..self.tris.len() as u32).collect()
        } else {
            let mut found = Vec::new();
            for i in lo[0]..=hi[0] {
                for j in lo[1]..=hi[1] {
                    for k in lo[2]..=hi[2] {
                        if let Some(list) = self.grid.get(&[i, j, k]) {
                            found.extend_from_slice(list);
                        }
                    }
                }
            }
            found
        };
        found.sort_unstable();
        found.dedup();
        found
    }

    /// Unit normal of input triangle `t`.
    pub fn normal(&self, t: u32) -> Point {
        self.normals[t as usize]
    }

    /// Whether some triangle lies within `r` of `p`. Stops at the first one
    /// found, starting in p's own cell and going outward ring by ring, so on
    /// a point near the surface it costs a few triangle tests instead of a
    /// full projection, and far from it at most the cells within `r`.
    pub fn within(&self, p: Point, r: f64) -> bool {
        if self.tris.is_empty() {
            return false;
        }
        let centre = cell_key(p, self.cell);
        let near = |key: [i32; 3]| {
            self.grid.get(&key).is_some_and(|list| {
                list.iter().any(|&t| {
                    // the bounding sphere rules most triangles out cheaply
                    let (g, radius) = self.spheres[t as usize];
                    if norm(sub(p, g)) - radius > r {
                        return false;
                    }
                    let [a, b, c] = self.tris[t as usize].map(|v| self.nodes[v as usize]);
                    norm(sub(p, closest_on_triangle(p, a, b, c))) <= r
                })
            })
        };
        // every triangle within r overlaps a cell within `rings` of p's;
        // nearer rings first, so a point near the surface stops early
        let rings = (r / self.cell).ceil().min(64.0) as i32;
        (0..=rings.max(1)).any(|ring| {
            (-ring..=ring).any(|i| {
                (-ring..=ring).any(|j| {
                    let shell = i.abs() == ring || j.abs() == ring;
                    (-ring..=ring).any(|k| {
                        (shell || k.abs() == ring)
                            && near([centre[0] + i, centre[1] + j, centre[2] + k])
                    })
                })
            })
        })
    }

    /// The closest point of the input surface to `p`; with a `hint` normal,
    /// the closest among triangles facing the same way (dot > 0), if any.
    /// Searches outward ring by ring until something is found.
    pub fn project(&self, p: Point, hint: Option<Point>) -> Foot {
        if self.tris.is_empty() {
            return Foot {
                point: p,
                triangle: 0,
                distance: 0.0,
            };
        }
        let centre = cell_key(p, self.cell);
        // distance from p to the walls of its own cell
        let wall = (0..3)
            .map(|k| {
                let lo = centre[k] as f64 * self.cell;
                (p[k] - lo).min(lo + self.cell - p[k])
            })
            .fold(f64::INFINITY, f64::min)
            .max(0.0);
        let mut best: Option<Foot> = None;
        let mut best_any: Option<Foot> = None;
        for r in 0..64i32 {
            for i in -r..=r {
                for j in -r..=r {
                    // only the shell of the (2r+1)^3 block is new
                    let full = i.abs() == r || j.abs() == r;
                    let ks: &mut dyn Iterator<Item = i32> = if full {
                        &mut (-r..=r)
                    } else {
                        &mut [-r, r].into_iter()
                    };
                    for k in ks {
                        let key = [centre[0] + i, centre[1] + j, centre[2] + k];
                        let Some(list) = self.grid.get(&key) else {
                            continue;
                        };
                        for &t in list {
                            let facing =
                                hint.is_none_or(|h| dot(h, self.normals[t as usize]) > 0.0);
                            // a lower bound on the distance to t; best_any is
                            // never farther than best, so a facing triangle
                            // that cannot beat best cannot beat best_any
                            let (g, radius) = self.spheres[t as usize];
                            let bound = norm(sub(p, g)) - radius;
                            let to_beat = if facing { best } else { best_any };
                            if to_beat.is_some_and(|f| bound >= f.distance) {
                                continue;
                            }
                            let [a, b, c] = self.tris[t as usize].map(|v| self.nodes[v as usize]);
                            let q = closest_on_triangle(p, a, b, c);
                            let d = norm(sub(p, q));
                            let foot = Foot {
                                point: q,
                                triangle: t,
                                distance: d,
                            };
                            if best_any.is_none_or(|f| d < f.distance) {
                                best_any = Some(foot);
                            }
                            if facing && best.is_none_or(|f| d < f.distance) {
                                best = Some(foot);
                            }
                        }
                    }
                }
            }
            // every triangle within this distance of p has been seen
            let covered = r as f64 * self.cell + wall;
            if let Some(f) = best {
                if f.distance <= covered {
                    return f;
                }
            }
            // a hint that nothing nearby satisfies: take the closest anyway
            if hint.is_some() && r >= 2 {
                if let Some(f) = best.or(best_any) {
                    return f;
                }
            }
        }
        best.or(best_any).unwrap_or(Foot {
            point: p,
            triangle: 0,
            distance: 0.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::mesh::vec3::dist;

    #[test]
    fn closest_point_regions() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert!(
            dist(
                closest_on_triangle([0.2, 0.2, 5.0], a, b, c),
                [0.2, 0.2, 0.0]
            ) < 1e-12
        );
        assert_eq!(closest_on_triangle([-1.0, -1.0, 0.0], a, b, c), a);
        assert_eq!(closest_on_triangle([2.0, -0.5, 0.0], a, b, c), b);
        let q = closest_on_triangle([1.0, 1.0, 0.0], a, b, c);
        assert!((q[0] - 0.5).abs() < 1e-12 && (q[1] - 0.5).abs() < 1e-12);
        let q = closest_on_triangle([0.5, -2.0, 1.0], a, b, c);
        assert!(dist(q, [0.5, 0.0, 0.0]) < 1e-12, "{q:?}");
    }

    #[test]
    fn within_agrees_with_the_projected_distance() {
        let s = shapes::icosphere(1.0, 3);
        let proj = SurfaceProjector::new(&s.nodes, &s.triangles, 0.2);
        let mut checked = [0, 0];
        for i in 0..400 {
            // points on rays through the sphere at radii 0.75 .. 1.25
            let t = i as f64 * 0.61803;
            let dir = [
                t.cos() * (3.0 * t).sin(),
                t.sin() * (3.0 * t).sin(),
                (3.0 * t).cos(),
            ];
            let radius = 0.75 + 0.5 * ((i * 37) % 100) as f64 / 100.0;
            let p = dir.map(|x| x * radius);
            for r in [0.02, 0.1, 0.2, 0.5] {
                let d = proj.project(p, None).distance;
                assert_eq!(proj.within(p, r), d <= r, "p {p:?} r {r} distance {d}");
                checked[(d <= r) as usize] += 1;
            }
        }
        assert!(checked[0] > 100 && checked[1] > 100, "{checked:?}");
    }

    #[test]
    fn within_reaches_past_one_cell_and_an_empty_set_holds_nothing() {
        let s = shapes::icosphere(1.0, 3);
        let proj = SurfaceProjector::new(&s.nodes, &s.triangles, 0.05);
        // 0.5 off the sphere: within 0.6 (twelve cells), not within 0.4
        assert!(proj.within([0.0, 0.0, 1.5], 0.6));
        assert!(!proj.within([0.0, 0.0, 1.5], 0.4));
        let none = SurfaceProjector::new(&s.nodes, &[], 0.05);
        assert!(!none.within([0.0; 3], 10.0));
    }

    #[test]
    fn projection_onto_a_sphere_lands_on_it() {
        let s = shapes::icosphere(1.0, 4);
        let proj = SurfaceProjector::new(&s.nodes, &s.triangles, 0.1);
        for p in [[0.3, 0.4, 1.2], [0.0, 0.0, 0.5], [-2.0, 0.1, 0.0]] {
            let f = proj.project(p, None);
            let r = norm(f.point);
            assert!(r > 0.99 && r <= 1.0 + 1e-12, "{r}");
            // the foot is in the direction of p
            let dir = dot(f.point, p) / (r * norm(p));
            assert!(dir > 0.99, "{dir}");
        }
    }

    #[test]
    fn normal_hint_keeps_the_side_of_a_thin_wall() {
        // two parallel squares 0.01 apart, facing away from each other
        let nodes = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 0.01],
            [1.0, 0.0, 0.01],
            [1.0, 1.0, 0.01],
            [0.0, 1.0, 0.01],
        ];
        let tris = vec![[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7]];
        let proj = SurfaceProjector::new(&nodes, &tris, 0.2);
        let p = [0.5, 0.5, 0.006]; // nearer the upper face
        assert!((proj.project(p, None).point[2] - 0.01).abs() < 1e-12);
        let down = proj.project(p, Some([0.0, 0.0, -1.0]));
        assert!(down.point[2].abs() < 1e-12);
    }
}
