//! Defects injected into clean closed surfaces, and the judge of what the
//! remesher makes of them: the tests of `tests/defects.rs` take kinds of
//! input, not files.
//!
//! Each defect is one a segmentation or CAD export makes: a fin (an edge
//! of three triangles), repeated faces, a patch turned inside out, a
//! missing triangle, a zero-area cap (a vertex on an edge), a crack (the
//! two sides of a seam one f32 step apart), a flap folded over its
//! neighbours and crossing them. Whole inputs that are defects by their
//! arrangement (two components touching or a gap narrower than the mesh
//! size apart, a wall thinner than it) are built by [`touching_spheres`]
//! and [`thin_plate`]. The judge checks what the issue asks of every output:
//! closed, manifold, oriented outward, the input's genus per component,
//! κ min ≥ 0.65, no face crossing another, within the Hausdorff target of
//! the clean surface.

#![allow(dead_code)]

use std::path::Path;

use harmesh::mesh::intersect::crossing_pairs;
use harmesh::mesh::quality::kappa;
use harmesh::mesh::shapes::{self, Shape};
use harmesh::mesh::topology::{component_topology, inconsistent_edges, EdgeTopology};
use harmesh::mesh::vec3::{dist, unit};
use harmesh::model::Point;

/// How many kinds [`Defect::all`] gives.
pub const KINDS: usize = 7;

/// One kind of defect, at the triangle `at` (taken modulo the count).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Defect {
    /// A triangle standing on an edge: the edge has three triangles.
    Fin(usize),
    /// A triangle written twice, the second time reversed.
    Repeated(usize),
    /// A triangle and its neighbours turned inside out.
    FlippedPatch(usize),
    /// A triangle left out: a small hole.
    MissingTriangle(usize),
    /// An edge split by a vertex on one side only, closed by a zero-area
    /// triangle over it.
    ZeroAreaCap(usize),
    /// The triangles around one vertex written with that vertex one f32
    /// step away: a crack the weld tolerance does not close.
    Crack(usize),
    /// A corner of a triangle moved to its mirror image across the
    /// opposite edge: the triangles around it fold over their neighbours
    /// and cross them (a folded, self-crossing flap).
    Fold(usize),
}

impl Defect {
    /// Every kind, at `at`.
    pub fn all(at: usize) -> [Defect; KINDS] {
        [
            Defect::Fin(at),
            Defect::Repeated(at),
            Defect::FlippedPatch(at),
            Defect::MissingTriangle(at),
            Defect::ZeroAreaCap(at),
            Defect::Crack(at),
            Defect::Fold(at),
        ]
    }

    /// The kind's name, for tables.
    pub fn name(&self) -> &'static str {
        match self {
            Defect::Fin(_) => "fin (edge of 3 triangles)",
            Defect::Repeated(_) => "repeated face",
            Defect::FlippedPatch(_) => "flipped patch",
            Defect::MissingTriangle(_) => "missing triangle (small hole)",
            Defect::ZeroAreaCap(_) => "zero-area cap",
            Defect::Crack(_) => "crack (one f32 step)",
            Defect::Fold(_) => "folded, self-crossing flap",
        }
    }
}

/// A clean surface with defects, as STL triangles (corner coordinates),
/// each corner rounded to f32 as an STL stores it.
pub struct Injected {
    pub corners: Vec<[Point; 3]>,
}

/// The triangles around `t` that share an edge with it, and `t`.
fn patch(s: &Shape, t: usize) -> Vec<usize> {
    let tri = s.triangles[t];
    let mut out = vec![t];
    for (u, other) in s.triangles.iter().enumerate() {
        let shared = other.iter().filter(|v| tri.contains(v)).count();
        if u != t && shared == 2 {
            out.push(u);
        }
    }
    out
}

/// Inject `defects` into the closed surface `s` (outward, manifold).
pub fn inject(s: &Shape, defects: &[Defect]) -> Injected {
    let n = s.triangles.len();
    let mut nodes = s.nodes.clone();
    let mut tris: Vec<[u32; 3]> = s.triangles.clone();
    let mut extra: Vec<[u32; 3]> = Vec::new();
    let mut removed = vec![false; n];
    // corners moved one f32 step: (triangle, corner) → position
    let mut moved: Vec<(usize, u32, Point)> = Vec::new();
    for d in defects {
        match *d {
            Defect::Fin(at) => {
                let [a, b, _] = tris[at % n];
                let (pa, pb) = (nodes[a as usize], nodes[b as usize]);
                let mid: Point = [0, 1, 2].map(|k| 0.5 * (pa[k] + pb[k]));
                let len = dist(pa, pb);
                let out = unit(mid);
                nodes.push([0, 1, 2].map(|k| mid[k] + 0.5 * len * out[k]));
                extra.push([a, b, (nodes.len() - 1) as u32]);
            }
            Defect::Repeated(at) => {
                let [a, b, c] = tris[at % n];
                extra.push([a, c, b]);
            }
            Defect::FlippedPatch(at) => {
                for t in patch(s, at % n) {
                    tris[t].swap(1, 2);
                }
            }
            Defect::MissingTriangle(at) => removed[at % n] = true,
            Defect::ZeroAreaCap(at) => {
                let t = at % n;
                let [a, b, c] = tris[t];
                let (pa, pb) = (nodes[a as usize], nodes[b as usize]);
                nodes.push([0, 1, 2].map(|k| 0.5 * (pa[k] + pb[k])));
                let m = (nodes.len() - 1) as u32;
                tris[t] = [a, m, c];
                extra.push([m, b, c]);
                extra.push([a, b, m]);
            }
            Defect::Fold(at) => {
                let [a, b, c] = tris[at % n].map(|v| v as usize);
                nodes[c] = [0, 1, 2].map(|k| nodes[a][k] + nodes[b][k] - nodes[c][k]);
            }
            Defect::Crack(at) => {
                let v = s.triangles[at % n][0];
                let p = nodes[v as usize].map(|x| next_f32(x as f32) as f64);
                for (t, tri) in s.triangles.iter().enumerate() {
                    if tri.contains(&v) && t % 2 == 0 {
                        moved.push((t, v, p));
                    }
                }
            }
        }
    }
    let mut corners = Vec::new();
    for (t, tri) in tris.iter().enumerate() {
        if removed[t] {
            continue;
        }
        corners.push(tri.map(|v| {
            moved
                .iter()
                .find(|m| m.0 == t && m.1 == v)
                .map_or(nodes[v as usize], |m| m.2)
        }));
    }
    corners.extend(extra.iter().map(|t| t.map(|v| nodes[v as usize])));
    for c in &mut corners {
        *c = c.map(|p| p.map(|x| x as f32 as f64));
    }
    Injected { corners }
}

/// The distance of a point to a surface.
pub type Distance = Box<dyn Fn(Point) -> f64>;

/// Two unit spheres on the x axis, `gap` apart (0: touching at the
/// origin), as one input; and the distance of a point to the nearer.
pub fn touching_spheres(gap: f64) -> (Shape, Distance) {
    let c = 1.0 + 0.5 * gap;
    let at = |x: f64| {
        let mut s = shapes::icosphere(1.0, 4);
        for p in &mut s.nodes {
            p[0] += x;
        }
        s
    };
    let distance = move |p: Point| {
        let d = |x: f64| (dist(p, [x, 0.0, 0.0]) - 1.0).abs();
        d(c).min(d(-c))
    };
    (shapes::union(&at(c), &at(-c)), Box::new(distance))
}

/// A square plate 2 × 2 and `2 h` thick, each face split into 20 × 20
/// squares (so its sides are slivers), and the exact distance of a point
/// to it.
pub fn thin_plate(h: f64) -> (Shape, Distance) {
    let half = [1.0, 1.0, h];
    let lo = half.map(|x| -x);
    let (s, _) = shapes::box_surface(lo, half, 20);
    (s, Box::new(move |p: Point| box_distance(lo, half, p)))
}

/// The distance of `p` to the surface of the box [lo, hi] (exact, inside
/// and out).
pub fn box_distance(lo: Point, hi: Point, p: Point) -> f64 {
    let q: Point = [0, 1, 2].map(|k| (p[k] - 0.5 * (lo[k] + hi[k])).abs() - 0.5 * (hi[k] - lo[k]));
    let outside = q.map(|x| x.max(0.0));
    let inside = q[0].max(q[1]).max(q[2]).min(0.0);
    (dist(outside, [0.0; 3]) + inside).abs()
}

/// The next f32 above `x` (its bits plus one, away from zero).
fn next_f32(x: f32) -> f32 {
    f32::from_bits(x.to_bits() + 1)
}

/// Write `inj` as a binary STL.
pub fn write_stl(path: &Path, inj: &Injected) {
    let mut bytes = vec![0u8; 80];
    bytes.extend((inj.corners.len() as u32).to_le_bytes());
    for t in &inj.corners {
        bytes.extend([0u8; 12]);
        for p in t {
            for x in p {
                bytes.extend((*x as f32).to_le_bytes());
            }
        }
        bytes.extend([0u8; 2]);
    }
    std::fs::write(path, bytes).unwrap();
}

/// What the output must be: `components` closed components of `genus`,
/// every node within `target` of the clean surface (`distance`: the
/// distance of a point to it).
pub struct Expected<'a> {
    pub components: usize,
    pub genus: f64,
    pub target: f64,
    pub distance: &'a dyn Fn(Point) -> f64,
}

/// Every target the output (`nodes`, `tris`) misses, in words; empty when
/// it meets them all.
pub fn judge(nodes: &[Point], tris: &[[u32; 3]], want: &Expected) -> Vec<String> {
    let mut misses = Vec::new();
    if tris.is_empty() {
        return vec!["no triangles".into()];
    }
    let topo = EdgeTopology::build(tris);
    let open = (0..topo.edges.len())
        .filter(|&e| topo.valence(e) == 1)
        .count();
    let fins = (0..topo.edges.len())
        .filter(|&e| topo.valence(e) > 2)
        .count();
    if open > 0 || fins > 0 {
        misses.push(format!("{open} boundary and {fins} non-manifold edge(s)"));
    }
    let inconsistent = inconsistent_edges(tris, &topo);
    if inconsistent > 0 {
        misses.push(format!("{inconsistent} inconsistently oriented edge(s)"));
    }
    let comps = component_topology(tris, &topo);
    if comps.len() != want.components || comps.iter().any(|c| c.genus != want.genus) {
        let genera: Vec<f64> = comps.iter().map(|c| c.genus).collect();
        misses.push(format!(
            "{} component(s) of genus {genera:?}, not {} of genus {}",
            comps.len(),
            want.components,
            want.genus
        ));
    }
    let volume: f64 = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| nodes[v as usize]);
            (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0]))
                / 6.0
        })
        .sum();
    if volume <= 0.0 {
        misses.push(format!("inward (volume {volume:.3})"));
    }
    misses.extend(judge_faces(nodes, tris, want.target, want.distance));
    misses
}

/// What every output must be face by face, the misses in words: κ min ≥
/// 0.65, no face crossing another, every node within `target` of the clean
/// surface (`distance`).
pub fn judge_faces(
    nodes: &[Point],
    tris: &[[u32; 3]],
    target: f64,
    distance: &dyn Fn(Point) -> f64,
) -> Vec<String> {
    let mut misses = Vec::new();
    let kmin = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| nodes[v as usize]);
            kappa(a, b, c)
        })
        .fold(f64::INFINITY, f64::min);
    if kmin < 0.65 {
        misses.push(format!("κ min {kmin:.3}"));
    }
    let crossing = crossing_pairs(nodes, tris, |_| false).len();
    if crossing > 0 {
        misses.push(format!("{crossing} crossing pair(s)"));
    }
    let far = tris
        .iter()
        .flat_map(|t| t.iter())
        .map(|&v| distance(nodes[v as usize]))
        .fold(0.0, f64::max);
    if far > target {
        misses.push(format!(
            "a node {far:.4} off the surface (target {})",
            target
        ));
    }
    misses
}
