//! The nearest point of a set of primitives (points, segments, triangles) to
//! a query point, exact at any distance: a bounding-box tree over the
//! primitives, searched nearest box first and pruned by the best distance
//! found, so a query costs about log n near the set and stays bounded far
//! from it (a size field evaluated anywhere in a model).
//!
//! Input: node coordinates and primitives indexing them. Output per query:
//! the nearest point, its distance, the primitive and, on a segment, where
//! along it.

use crate::mesh::vec3::Point;
use crate::mesh::vec3::{add, dot, norm, scale, sub};

/// Primitives per leaf of the tree.
const LEAF: usize = 4;

/// One primitive: a point, a segment or a triangle of node indices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    Point(u32),
    Segment([u32; 2]),
    Triangle([u32; 3]),
}

/// The nearest point of the set to a query.
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    pub point: Point,
    pub distance: f64,
    /// Index into the primitives the tree was built from.
    pub primitive: u32,
    /// On a segment, where: 0 at its first end, 1 at its second (0 otherwise).
    pub t: f64,
}

struct Node {
    lo: Point,
    hi: Point,
    /// Leaf: the range `first..first + count` of `order`; inner node
    /// (`count == 0`): children `first` and `first + 1`.
    first: u32,
    count: u32,
}

pub struct NearestTree {
    pub nodes: Vec<Point>,
    pub primitives: Vec<Primitive>,
    order: Vec<u32>,
    tree: Vec<Node>,
}

impl NearestTree {
    pub fn new(nodes: Vec<Point>, primitives: Vec<Primitive>) -> Self {
        let mut t = NearestTree {
            order: (0..primitives.len() as u32).collect(),
            nodes,
            primitives,
            tree: Vec::new(),
        };
        if !t.primitives.is_empty() {
            let boxes: Vec<(Point, Point)> = t.primitives.iter().map(|&p| t.bounds(p)).collect();
            t.tree.push(Node {
                lo: [0.0; 3],
                hi: [0.0; 3],
                first: 0,
                count: 0,
            });
            let mut order = std::mem::take(&mut t.order);
            t.build(0, &mut order, 0, &boxes);
            t.order = order;
        }
        t
    }

    /// Segments of a polyline set (centerlines, curves).
    pub fn segments(nodes: Vec<Point>, segments: &[[u32; 2]]) -> Self {
        let prims = segments.iter().map(|&s| Primitive::Segment(s)).collect();
        NearestTree::new(nodes, prims)
    }

    fn corners(&self, p: Primitive) -> ([Point; 3], usize) {
        let at = |v: u32| self.nodes[v as usize];
        match p {
            Primitive::Point(a) => ([at(a); 3], 1),
            Primitive::Segment([a, b]) => ([at(a), at(b), at(b)], 2),
            Primitive::Triangle([a, b, c]) => ([at(a), at(b), at(c)], 3),
        }
    }

    fn bounds(&self, p: Primitive) -> (Point, Point) {
        let (c, _) = self.corners(p);
        let lo = [0, 1, 2].map(|k| c[0][k].min(c[1][k]).min(c[2][k]));
        let hi = [0, 1, 2].map(|k| c[0][k].max(c[1][k]).max(c[2][k]));
        (lo, hi)
    }

    fn build(&mut self, at: usize, order: &mut [u32], first: usize, boxes: &[(Point, Point)]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &i in order.iter() {
            let (a, b) = boxes[i as usize];
            for k in 0..3 {
                lo[k] = lo[k].min(a[k]);
                hi[k] = hi[k].max(b[k]);
            }
        }
        self.tree[at].lo = lo;
        self.tree[at].hi = hi;
        if order.len() <= LEAF {
            self.tree[at].first = first as u32;
            self.tree[at].count = order.len() as u32;
            return;
        }
        let axis = (0..3)
            .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
            .unwrap_or(0);
        let centre = |i: u32| boxes[i as usize].0[axis] + boxes[i as usize].1[axis];
        let half = order.len() / 2;
        order.select_nth_unstable_by(half, |&a, &b| centre(a).total_cmp(&centre(b)));
        let child = self.tree.len();
        for _ in 0..2 {
            self.tree.push(Node {
                lo,
                hi,
                first: 0,
                count: 0,
            });
        }
        self.tree[at].first = child as u32;
        self.tree[at].count = 0;
        let (left, right) = order.split_at_mut(half);
        self.build(child, left, first, boxes);
        self.build(child + 1, right, first + half, boxes);
    }

    /// The point of primitive `i` nearest to `p`.
    pub fn on_primitive(&self, p: Point, i: u32) -> Hit {
        let (c, n) = self.corners(self.primitives[i as usize]);
        let (point, t) = match n {
            1 => (c[0], 0.0),
            2 => {
                let ab = sub(c[1], c[0]);
                let l2 = dot(ab, ab);
                let t = if l2 > 0.0 {
                    (dot(sub(p, c[0]), ab) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (add(c[0], scale(ab, t)), t)
            }
            _ => (closest_on_triangle(p, c[0], c[1], c[2]), 0.0),
        };
        Hit {
            point,
            distance: norm(sub(p, point)),
            primitive: i,
            t,
        }
    }

    /// The nearest point of the set to `p` (`None` for an empty set).
    pub fn nearest(&self, p: Point) -> Option<Hit> {
        if self.tree.is_empty() {
            return None;
        }
        let box_distance2 = |n: &Node| {
            (0..3)
                .map(|k| {
                    let d = (n.lo[k] - p[k]).max(p[k] - n.hi[k]).max(0.0);
                    d * d
                })
                .sum::<f64>()
        };
        let mut best: Option<Hit> = None;
        let mut best2 = f64::INFINITY;
        let mut stack: Vec<(f64, u32)> = vec![(box_distance2(&self.tree[0]), 0)];
        while let Some((d2, at)) = stack.pop() {
            if d2 >= best2 {
                continue;
            }
            let node = &self.tree[at as usize];
            if node.count > 0 {
                let range = node.first as usize..(node.first + node.count) as usize;
                for &i in &self.order[range] {
                    let h = self.on_primitive(p, i);
                    if h.distance * h.distance < best2 || best.is_none() {
                        best2 = h.distance * h.distance;
                        best = Some(h);
                    }
                }
            } else {
                let (a, b) = (node.first, node.first + 1);
                let (da, db) = (
                    box_distance2(&self.tree[a as usize]),
                    box_distance2(&self.tree[b as usize]),
                );
                // the nearer child is searched first (popped last)
                if da < db {
                    stack.push((db, b));
                    stack.push((da, a));
                } else {
                    stack.push((da, a));
                    stack.push((db, b));
                }
            }
        }
        best
    }
}

/// The point of triangle abc closest to p (Ericson's region tests).
pub fn closest_on_triangle(p: Point, a: Point, b: Point, c: Point) -> Point {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return [0, 1, 2].map(|k| a[k] + v * ab[k]);
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return [0, 1, 2].map(|k| a[k] + w * ac[k]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return [0, 1, 2].map(|k| b[k] + w * (c[k] - b[k]));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    [0, 1, 2].map(|k| a[k] + ab[k] * v + ac[k] * w)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The nearest distance by trying every primitive.
    fn brute(t: &NearestTree, p: Point) -> f64 {
        (0..t.primitives.len() as u32)
            .map(|i| t.on_primitive(p, i).distance)
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn the_nearest_point_of_a_polyline_near_and_far() {
        let points: Vec<Point> = (0..11).map(|i| [i as f64, 0.0, 0.0]).collect();
        let segments: Vec<[u32; 2]> = (0..10).map(|i| [i, i + 1]).collect();
        let g = NearestTree::segments(points, &segments);
        let n = g.nearest([3.5, 2.0, 0.0]).unwrap();
        assert!((n.distance - 2.0).abs() < 1e-12 && (n.t - 0.5).abs() < 1e-12);
        assert_eq!(n.primitive, 3);
        let n = g.nearest([-500.0, 0.0, 0.0]).unwrap();
        assert!((n.distance - 500.0).abs() < 1e-9);
        assert!(NearestTree::new(Vec::new(), Vec::new())
            .nearest([0.0; 3])
            .is_none());
    }

    #[test]
    fn the_tree_finds_what_trying_every_triangle_finds() {
        let s = crate::mesh::shapes::torus(2.0, 0.7, 40, 16);
        let prims = s
            .triangles
            .iter()
            .map(|&t| Primitive::Triangle(t))
            .collect();
        let t = NearestTree::new(s.nodes.clone(), prims);
        let mut x = 0.37f64;
        for _ in 0..300 {
            let mut q = [0.0; 3];
            for c in q.iter_mut() {
                x = (x * 3.9 * (1.0 - x)).clamp(1e-6, 1.0 - 1e-6);
                *c = (x - 0.5) * 12.0;
            }
            let hit = t.nearest(q).unwrap();
            assert!((hit.distance - brute(&t, q)).abs() < 1e-12);
        }
        // a point set: the distance to the nearest point
        let pts = NearestTree::new(
            vec![[0.0; 3], [3.0, 4.0, 0.0]],
            vec![Primitive::Point(0), Primitive::Point(1)],
        );
        assert!((pts.nearest([3.0, 4.0, 1.0]).unwrap().distance - 1.0).abs() < 1e-15);
    }
}
