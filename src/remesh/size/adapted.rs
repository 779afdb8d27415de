//! The size field adapted to the input: δ(x) reduced where the surface is
//! curved, so the remeshed surface stays within a chordal error of the input
//! (the Hausdorff target: ≤ δ/2), and where a wall is thinner than δ
//! (`thickness.rs`), so triangles follow both of its faces.
//!
//! A chord of length h on a curve of curvature k deviates from it by about
//! k h²/8. With the allowed error ε = c·δ (`Mesh.RemeshChordalError` = c),
//! the size is h = √(8ε/k), clamped to [δ/4, δ], then graded so it grows by
//! at most 30 % of the distance between neighbouring input nodes.
//!
//! Curvature is measured at the scale of the mesh, not of the input's noise:
//! vertex normals are averaged over about δ/2 (repeated one-ring averaging)
//! before k = |n_v − n_w| / |v − w| is taken over the one-ring. Staircase
//! artefacts of marching cubes, finer than δ, are thus not seen as curvature.
//!
//! Thickness: h ≤ f·t, with t the distance inward along the normal to the
//! wall's other face and f = `Mesh.RemeshThicknessFactor`, also down to δ/4.

use rustc_hash::FxHashMap;

use crate::mesh::grid::{cell_key, PointBins};
use crate::mesh::topology::EdgeTopology;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{area_weighted_normals, dist, norm, sub};
use crate::remesh::params::{CURVATURE_FLOOR, REFINE_FLOOR};
use crate::remesh::params::{SHRINK_AT_LEAST, SIZE_GRADATION};
use crate::remesh::size::thickness::local_thickness;
use crate::remesh::size::SizeField;

#[derive(Clone)]
pub struct AdaptedSize<'a> {
    base: &'a dyn SizeField,
    nodes: &'a [Point],
    nbrs: Vec<Vec<u32>>,
    /// Per input node: the size (the curvature and thickness bounds stop
    /// at `CURVATURE_FLOOR` × δ, not below `Mesh.MeshSizeMin`).
    h: Vec<f64>,
    /// The least `shrink_at` may make it (`REFINE_FLOOR` × δ, not below
    /// `Mesh.MeshSizeMin`).
    refine_floor: Vec<f64>,
    /// Nodes whose size the thickness bound lowered (below
    /// `SHRINK_AT_LEAST` × the size without it).
    thickness_capped: usize,
    /// Per node: whether it is one of those (on a wall thinner than δ).
    thin: Vec<bool>,
    cell: f64,
    /// The smallest node size in each grid cell: one lookup per query, which
    /// matters since the optimiser asks for a size at every edge it visits.
    /// Within a cell (≤ δ_min/2 wide) the graded field varies by at most
    /// 0.3 × its diagonal, and the minimum keeps the chordal bound.
    grid: FxHashMap<[i32; 3], f64>,
}

impl<'a> AdaptedSize<'a> {
    /// `chordal`: the allowed deviation as a fraction of δ (0: no curvature
    /// bound). `thickness`: the size as a multiple of the local thickness (0:
    /// no thickness bound). `min_size`: no size below it (Gmsh's
    /// `Mesh.MeshSizeMin` bounds every size source; 0 for none).
    pub fn new(
        nodes: &'a [Point],
        tris: &[[u32; 3]],
        base: &'a dyn SizeField,
        chordal: f64,
        thickness: f64,
        min_size: f64,
    ) -> Self {
        let n = nodes.len();
        let topo = EdgeTopology::build(tris);
        let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut mean_edge = 0.0;
        for &[a, b] in &topo.edges {
            nbrs[a as usize].push(b);
            nbrs[b as usize].push(a);
            mean_edge += dist(nodes[a as usize], nodes[b as usize]);
        }
        mean_edge /= topo.edges.len().max(1) as f64;
        let delta: Vec<f64> = nodes.iter().map(|&p| base.size(p)).collect();
        let delta_min = delta.iter().copied().fold(f64::INFINITY, f64::min);
        // every bound stops at δ/4, and never goes below Mesh.MeshSizeMin
        let floor_at = |part: f64| -> Vec<f64> {
            delta
                .iter()
                .map(|&d| (d * part).max(min_size.min(d)))
                .collect()
        };
        let (floor, refine_floor) = (floor_at(CURVATURE_FLOOR), floor_at(REFINE_FLOOR));
        let mut h = if chordal > 0.0 {
            curvature_sizes(nodes, tris, &nbrs, &delta, &floor, mean_edge, chordal)
        } else {
            delta.clone()
        };
        let mut thin = vec![false; n];
        if thickness > 0.0 {
            // where Mesh.MeshSizeMin ≥ δ the cap cannot bind: no ray there
            // (the benchmark's MeshSizeMin = MeshSizeMax = δ)
            let range: Vec<f64> = delta
                .iter()
                .map(|&d| if min_size >= d { 0.0 } else { d / thickness })
                .collect();
            let t = local_thickness(nodes, tris, &range);
            for v in 0..n {
                let cap = (thickness * t[v]).max(floor[v]);
                thin[v] = cap < SHRINK_AT_LEAST * h[v];
                h[v] = h[v].min(cap);
            }
        }
        let thickness_capped = thin.iter().filter(|&&t| t).count();
        let mut field = AdaptedSize {
            base,
            nodes,
            nbrs,
            h,
            refine_floor,
            thickness_capped,
            thin,
            cell: (delta_min / 2.0).max(mean_edge),
            grid: FxHashMap::default(),
        };
        field.grade_and_bin();
        field
    }

    /// Gradation (h_v ≤ h_w + g |vw|, relaxed until stable), then the grid
    /// of per-cell minima that `size` reads.
    fn grade_and_bin(&mut self) {
        let (nodes, h) = (self.nodes, &mut self.h);
        for _ in 0..100 {
            let mut changed = false;
            for v in 0..nodes.len() {
                for &w in &self.nbrs[v] {
                    let bound = h[w as usize] + SIZE_GRADATION * dist(nodes[v], nodes[w as usize]);
                    if bound < h[v] {
                        h[v] = bound;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        self.grid.clear();
        for (p, &hv) in nodes.iter().zip(h.iter()) {
            let e = self
                .grid
                .entry(cell_key(*p, self.cell))
                .or_insert(f64::INFINITY);
            *e = e.min(hv);
        }
    }

    /// How many input nodes the thickness bound made smaller (0: no wall
    /// thinner than the size, or no thickness bound).
    pub fn thickness_capped(&self) -> usize {
        self.thickness_capped
    }

    /// This field's sizes on the thin walls that come within `reach` × δ of
    /// one of `points`: every node the thickness bound lowered that is
    /// connected, through such nodes, to one that near. For `shrink_at` of
    /// the field without the bound, so that it bounds only the walls where
    /// the mesh without it failed (`control/`).
    pub fn thin_walls_near(&self, points: &[Point], reach: f64) -> Vec<(u32, f64)> {
        let cell = reach * self.base.size(points.first().copied().unwrap_or([0.0; 3]));
        if points.is_empty() || cell <= 0.0 {
            return Vec::new();
        }
        let bins = PointBins::new(points, cell);
        let near = |v: usize| {
            let p = self.nodes[v];
            bins.any_within(p, reach * self.base.size(p))
        };
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<usize> = (0..self.nodes.len())
            .filter(|&v| self.thin[v] && near(v))
            .collect();
        for &v in &stack {
            seen[v] = true;
        }
        let mut wall = Vec::new();
        while let Some(v) = stack.pop() {
            wall.push((v as u32, self.h[v]));
            for &w in &self.nbrs[v] {
                let w = w as usize;
                if self.thin[w] && !seen[w] {
                    seen[w] = true;
                    stack.push(w);
                }
            }
        }
        wall.sort_unstable_by_key(|&(v, _)| v);
        wall
    }

    /// This field's sizes on every thin wall: the nodes the thickness bound
    /// lowered. For `shrink_at` of the field without the bound, which then
    /// has the bound everywhere.
    pub fn thin_walls(&self) -> Vec<(u32, f64)> {
        (0..self.nodes.len())
            .filter(|&v| self.thin[v])
            .map(|v| (v as u32, self.h[v]))
            .collect()
    }

    /// Of `wanted` (input node, size), those farther than `reach` × δ from
    /// every node of `walls`: the misses a thickness bound on those walls
    /// does not answer.
    pub fn away_from(
        &self,
        wanted: &[(u32, f64)],
        walls: &[(u32, f64)],
        reach: f64,
    ) -> Vec<(u32, f64)> {
        let Some(&(first, _)) = walls.first() else {
            return wanted.to_vec();
        };
        let cell = reach * self.base.size(self.nodes[first as usize]);
        if cell <= 0.0 {
            return wanted.to_vec();
        }
        let at: Vec<Point> = walls.iter().map(|&(v, _)| self.nodes[v as usize]).collect();
        let bins = PointBins::new(&at, cell);
        wanted
            .iter()
            .copied()
            .filter(|&(v, _)| {
                let p = self.nodes[v as usize];
                !bins.any_within(p, reach * self.base.size(p))
            })
            .collect()
    }

    /// Whether some node's size can still go down.
    pub fn can_shrink(&self) -> bool {
        self.h.iter().zip(&self.refine_floor).any(|(h, f)| f < h)
    }

    /// Lower the size at input nodes to the wanted values (not below
    /// `refine_floor`), then grade again. Returns how many nodes got smaller.
    pub fn shrink_at(&mut self, wanted: &[(u32, f64)]) -> usize {
        let mut changed = 0;
        for &(v, w) in wanted {
            let v = v as usize;
            let w = w.max(self.refine_floor[v]);
            if w < SHRINK_AT_LEAST * self.h[v] {
                self.h[v] = w;
                changed += 1;
            }
        }
        if changed > 0 {
            self.grade_and_bin();
        }
        changed
    }

    /// The smallest size, for reports.
    pub fn min(&self) -> f64 {
        self.h.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// One-ring averaging passes that spread a normal over `reach` on a mesh
/// of edges `edge` long: √passes × edge = reach, at least 1, at most 100.
fn averaging_passes(reach: f64, edge: f64) -> usize {
    let r = reach / edge.max(1e-300);
    ((r * r).ceil() as usize).clamp(1, 100)
}

/// Per node, the size at which chords of the input stay within `chordal` × δ
/// (floor ≤ h ≤ δ), from normals averaged over ≈ δ/2.
fn curvature_sizes(
    nodes: &[Point],
    tris: &[[u32; 3]],
    nbrs: &[Vec<u32>],
    delta: &[f64],
    floor: &[f64],
    mean_edge: f64,
    chordal: f64,
) -> Vec<f64> {
    let n = nodes.len();
    let delta_min = delta.iter().copied().fold(f64::INFINITY, f64::min);
    let normal = area_weighted_normals(nodes, tris);
    let unit = |v: Point| {
        let l = norm(v);
        if l > 0.0 {
            v.map(|x| x / l)
        } else {
            v
        }
    };
    let mut normal: Vec<Point> = normal.into_iter().map(unit).collect();
    // averaging over ≈ δ/2, so that a voxel staircase finer than that does
    // not read as curvature: repeated one-ring averaging spreads like
    // diffusion, √passes edges, so (δ/2 / edge)² passes (at most 100: ten
    // edges); one pass per edge would reach only about half as far.
    let passes = averaging_passes(0.5 * delta_min, mean_edge);
    for _ in 0..passes {
        normal = (0..n)
            .map(|v| {
                let mut s = normal[v];
                for &w in &nbrs[v] {
                    for k in 0..3 {
                        s[k] += normal[w as usize][k];
                    }
                }
                unit(s)
            })
            .collect();
    }
    (0..n)
        .map(|v| {
            let d = delta[v];
            // the short edges of slivers would turn noise into curvature
            let k = nbrs[v]
                .iter()
                .map(|&w| {
                    norm(sub(normal[v], normal[w as usize]))
                        / dist(nodes[v], nodes[w as usize]).max(mean_edge)
                })
                .fold(0.0, f64::max);
            if k > 0.0 {
                (8.0 * chordal * d / k).sqrt().clamp(floor[v], d)
            } else {
                d
            }
        })
        .collect()
}

impl SizeField for AdaptedSize<'_> {
    fn size(&self, p: Point) -> f64 {
        let key = cell_key(p, self.cell);
        let mut best = self.grid.get(&key).copied();
        // off the input's cells (a point between far-apart nodes): the rings around
        let mut ring = 1i32;
        while best.is_none() && ring < 4 {
            for i in -ring..=ring {
                for j in -ring..=ring {
                    for k in -ring..=ring {
                        if i.abs() < ring && j.abs() < ring && k.abs() < ring {
                            continue;
                        }
                        if let Some(&h) = self.grid.get(&[key[0] + i, key[1] + j, key[2] + k]) {
                            best = Some(best.map_or(h, |b: f64| b.min(h)));
                        }
                    }
                }
            }
            ring += 1;
        }
        match best {
            Some(h) => h.min(self.base.size(p)),
            None => self.base.size(p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::remesh::size::Uniform;

    #[test]
    fn normals_are_averaged_as_far_as_diffusion_reaches() {
        // δ/2 = 1.54 over edges of 0.82: (1.54 / 0.82)² → 4 passes
        assert_eq!(averaging_passes(1.543, 0.82), 4);
        assert_eq!(averaging_passes(1.0, 0.1), 100);
        assert_eq!(averaging_passes(5.0, 0.1), 100);
        // coarser input than δ/2: one pass
        assert_eq!(averaging_passes(0.5, 2.0), 1);
        // one-ring averaging spreads as √passes edges: the 16 passes for a
        // reach of 4 on a row of unit edges spread a spike to an rms reach
        // of 4.6 over both directions (4 passes, one per edge, gave 2.3)
        let n = 41;
        let mut w = vec![0.0f64; n];
        w[n / 2] = 1.0;
        for _ in 0..averaging_passes(4.0, 1.0) {
            w = (0..n)
                .map(|i| {
                    let l = if i > 0 { w[i - 1] } else { 0.0 };
                    let r = if i + 1 < n { w[i + 1] } else { 0.0 };
                    (l + w[i] + r) / 3.0
                })
                .collect();
        }
        let var: f64 = (0..n).map(|i| w[i] * (i as f64 - 20.0).powi(2)).sum();
        // one pass of (l + c + r)/3 adds 2/3 to the variance: 16 passes 10.7,
        // an rms reach of 3.3 edges in one direction, 4.6 over two
        assert!(
            (2.0 * var).sqrt() > 4.0 * 0.97 * 1.0 && (2.0 * var).sqrt() < 4.8,
            "{var}"
        );
    }

    #[test]
    fn a_small_sphere_gets_the_chordal_size_and_a_plane_keeps_delta() {
        // radius 1, δ = 1, error 0.1 δ: h = √(8 · 0.1 / 1) ≈ 0.894
        let s = shapes::icosphere(1.0, 4);
        let base = Uniform(1.0);
        let f = AdaptedSize::new(&s.nodes, &s.triangles, &base, 0.1, 0.0, 0.0);
        let h = f.size([0.0, 0.0, 1.0]);
        assert!((h - 0.8944).abs() < 0.05, "{h}");
        // Mesh.MeshSizeMin bounds it from below
        let f = AdaptedSize::new(&s.nodes, &s.triangles, &base, 0.1, 0.0, 0.95);
        assert_eq!(f.size([0.0, 0.0, 1.0]), 0.95);
        // a large radius is flat at this δ
        let big = shapes::icosphere(100.0, 4);
        let f = AdaptedSize::new(&big.nodes, &big.triangles, &base, 0.1, 0.0, 0.0);
        assert_eq!(f.size([0.0, 0.0, 100.0]), 1.0);
    }

    #[test]
    fn shrinking_at_a_node_grades_around_it_and_stops_at_an_eighth_of_delta() {
        let big = shapes::icosphere(100.0, 4);
        let base = Uniform(8.0);
        let mut f = AdaptedSize::new(&big.nodes, &big.triangles, &base, 0.0, 0.0, 0.0);
        assert!(f.can_shrink());
        let top = (0..big.nodes.len())
            .max_by(|&a, &b| big.nodes[a][2].total_cmp(&big.nodes[b][2]))
            .unwrap();
        // 0.5 asked, 1 = δ/8 given; the far side keeps δ
        assert_eq!(f.shrink_at(&[(top as u32, 0.5)]), 1);
        assert_eq!(f.size(big.nodes[top]), 1.0);
        assert_eq!(f.size([0.0, 0.0, -100.0]), 8.0);
        // graded: 10 away (a few input edges) at most 1 + 0.3 × 10
        let near = (0..big.nodes.len())
            .filter(|&v| (dist(big.nodes[v], big.nodes[top]) - 10.0).abs() < 3.0)
            .map(|v| f.h[v])
            .fold(0.0, f64::max);
        assert!(near > 1.0 && near <= 1.0 + 0.3 * 13.0, "{near}");
        // at its floor, or asked for a size no smaller, nothing changes
        assert_eq!(f.shrink_at(&[(top as u32, 0.5)]), 0);
        assert_eq!(f.shrink_at(&[(0, 8.0)]), 0);
        // Mesh.MeshSizeMin = 2 bounds it too
        let mut f = AdaptedSize::new(&big.nodes, &big.triangles, &base, 0.0, 0.0, 2.0);
        assert_eq!(f.shrink_at(&[(top as u32, 0.5)]), 1);
        assert_eq!(f.size(big.nodes[top]), 2.0);
        // Mesh.MeshSizeMin = δ: nothing can shrink
        let f = AdaptedSize::new(&big.nodes, &big.triangles, &base, 0.0, 0.0, 8.0);
        assert!(!f.can_shrink());
    }

    #[test]
    fn a_wall_thinner_than_delta_caps_the_size_at_its_thickness() {
        // a 10 × 10 × 0.8 slab at δ = 2: 0.8 on its big faces with the
        // thickness bound (above δ/4 = 0.5), δ without it
        let (s, _) = shapes::box_surface([0.0; 3], [10.0, 10.0, 0.8], 20);
        let base = Uniform(2.0);
        let centre = [5.0, 5.0, 0.8];
        let f = AdaptedSize::new(&s.nodes, &s.triangles, &base, 0.0, 1.0, 0.0);
        assert!((f.size(centre) - 0.8).abs() < 1e-9, "{}", f.size(centre));
        // the nodes of both big faces (21 × 21 each), not those on the rim
        // (their normal leans out of the wall), are counted as capped
        let capped = f.thickness_capped();
        assert!((2 * 19 * 19..=2 * 21 * 21).contains(&capped), "{capped}");
        let f = AdaptedSize::new(&s.nodes, &s.triangles, &base, 0.0, 0.0, 0.0);
        assert_eq!(f.size(centre), 2.0);
        assert_eq!(f.thickness_capped(), 0);
        // a wall as thick as δ: nothing to cap
        let (thick, _) = shapes::box_surface([0.0; 3], [10.0, 10.0, 2.5], 20);
        let f = AdaptedSize::new(&thick.nodes, &thick.triangles, &base, 0.0, 1.0, 0.0);
        assert_eq!(f.thickness_capped(), 0);
        // a thinner wall stops at δ/4
        let (s, _) = shapes::box_surface([0.0; 3], [10.0, 10.0, 0.2], 20);
        let f = AdaptedSize::new(&s.nodes, &s.triangles, &base, 0.0, 1.0, 0.0);
        assert_eq!(f.size([5.0, 5.0, 0.2]), 0.5);
    }

    #[test]
    fn the_walls_near_a_point_are_the_thin_walls_it_touches_whole() {
        // two 10 × 10 × 0.8 slabs 10 apart at δ = 2; a point on the first's
        // top face reaches (within δ) both of its big faces, whose nodes are
        // all thin and connected through thin nodes, but not the second slab
        let (a, _) = shapes::box_surface([0.0; 3], [10.0, 10.0, 0.8], 20);
        let (b, _) = shapes::box_surface([20.0, 0.0, 0.0], [30.0, 10.0, 0.8], 20);
        let n = a.nodes.len() as u32;
        let both = shapes::union(&a, &b);
        let (nodes, tris) = (both.nodes, both.triangles);
        let base = Uniform(2.0);
        let f = AdaptedSize::new(&nodes, &tris, &base, 0.0, 1.0, 0.0);
        let alone = AdaptedSize::new(&a.nodes, &a.triangles, &base, 0.0, 1.0, 0.0);
        let wall = f.thin_walls_near(&[[5.0, 5.0, 0.8]], 1.0);
        assert_eq!(wall.len(), alone.thickness_capped());
        // the first slab's nodes, with this field's (capped) sizes
        assert!(wall
            .iter()
            .all(|&(v, h)| v < n && h == f.h[v as usize] && h < 1.9));
        // the field without the bound takes them: capped on the first slab only
        let mut plain = AdaptedSize::new(&nodes, &tris, &base, 0.0, 0.0, 0.0);
        assert_eq!(plain.shrink_at(&wall), wall.len());
        assert!((plain.size([5.0, 5.0, 0.8]) - 0.8).abs() < 1e-9);
        assert_eq!(plain.size([25.0, 5.0, 0.8]), 2.0);
        // nowhere near a thin wall, or nowhere at all: nothing
        assert!(f.thin_walls_near(&[[5.0, 5.0, 5.0]], 1.0).is_empty());
        assert!(f.thin_walls_near(&[], 1.0).is_empty());
        // every thin wall: both slabs, which the bound everywhere lowers
        let all = f.thin_walls();
        assert_eq!(all.len(), f.thickness_capped());
        assert!(all.iter().any(|&(v, _)| v < n) && all.iter().any(|&(v, _)| v >= n));
    }

    #[test]
    fn misses_near_a_bounded_wall_are_left_to_the_bound() {
        // a 10 × 10 × 0.8 slab and, 10 away, a 10 × 10 × 10 box, at δ = 2
        let (a, _) = shapes::box_surface([0.0; 3], [10.0, 10.0, 0.8], 20);
        let (b, _) = shapes::box_surface([20.0, 0.0, 0.0], [30.0, 10.0, 10.0], 20);
        let n = a.nodes.len() as u32;
        let both = shapes::union(&a, &b);
        let (nodes, tris) = (both.nodes, both.triangles);
        let base = Uniform(2.0);
        let f = AdaptedSize::new(&nodes, &tris, &base, 0.0, 1.0, 0.0);
        let walls = f.thin_walls();
        assert!(!walls.is_empty() && walls.iter().all(|&(v, _)| v < n));
        // a miss on the slab and one on the box, 10 from any slab node
        let on_slab = (0..n)
            .find(|&v| nodes[v as usize] == [5.0, 5.0, 0.8])
            .unwrap();
        let on_box = (n..nodes.len() as u32)
            .find(|&v| nodes[v as usize] == [25.0, 5.0, 10.0])
            .unwrap();
        let wanted = [(on_slab, 0.5), (on_box, 0.5)];
        assert_eq!(f.away_from(&wanted, &walls, 1.0), vec![(on_box, 0.5)]);
        // with no wall bounded, every miss asks for its size
        assert_eq!(f.away_from(&wanted, &[], 1.0), wanted.to_vec());
    }
}
