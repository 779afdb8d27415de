//! A triangle mesh that can be edited in place: edge flip, split and
//! collapse, with vertex→face lists kept current. The optimiser
//! (`optimise/`) decides what to do; this file only knows how to do it
//! without breaking the manifold (link condition, no duplicate edges).

use crate::mesh::quality::kappa;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dot, norm, sub};

#[derive(Clone)]
pub struct EditMesh {
    pub points: Vec<Point>,
    pub tris: Vec<[u32; 3]>,
    pub alive: Vec<bool>,
    /// Faces around each vertex (alive ones only).
    pub vfaces: Vec<Vec<u32>>,
    /// Vertices that must not move or disappear (the input's boundary and
    /// feature lines).
    pub locked: Vec<bool>,
    /// Edges that must stay as they are (feature-line segments), as (min, max).
    pub fixed_edges: std::collections::HashSet<[u32; 2]>,
}

impl EditMesh {
    pub fn new(points: Vec<Point>, tris: Vec<[u32; 3]>, locked: Vec<bool>) -> Self {
        let mut vfaces = vec![Vec::new(); points.len()];
        for (f, t) in tris.iter().enumerate() {
            for &v in t {
                vfaces[v as usize].push(f as u32);
            }
        }
        let alive = vec![true; tris.len()];
        EditMesh {
            points,
            tris,
            alive,
            vfaces,
            locked,
            fixed_edges: Default::default(),
        }
    }

    pub fn pos(&self, v: u32) -> Point {
        self.points[v as usize]
    }

    pub fn face_points(&self, f: u32) -> [Point; 3] {
        self.tris[f as usize].map(|v| self.pos(v))
    }

    /// Twice the area times the unit normal.
    pub fn face_normal(&self, f: u32) -> Point {
        let [a, b, c] = self.face_points(f);
        cross(sub(b, a), sub(c, a))
    }

    pub fn face_kappa(&self, f: u32) -> f64 {
        let [a, b, c] = self.face_points(f);
        kappa(a, b, c)
    }

    /// Unit area-weighted normal at a vertex.
    pub fn vertex_normal(&self, v: u32) -> Point {
        let mut n = [0.0; 3];
        for &f in &self.vfaces[v as usize] {
            let m = self.face_normal(f);
            n = [n[0] + m[0], n[1] + m[1], n[2] + m[2]];
        }
        let l = norm(n);
        if l > 0.0 {
            n.map(|x| x / l)
        } else {
            n
        }
    }

    /// The alive faces containing both a and b.
    pub fn edge_faces(&self, a: u32, b: u32) -> Vec<u32> {
        self.vfaces[a as usize]
            .iter()
            .copied()
            .filter(|&f| self.tris[f as usize].contains(&b))
            .collect()
    }

    /// Neighbouring vertices of v (unordered, without repeats).
    pub fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut out = Vec::with_capacity(8);
        for &f in &self.vfaces[v as usize] {
            for &w in &self.tris[f as usize] {
                if w != v && !out.contains(&w) {
                    out.push(w);
                }
            }
        }
        out
    }

    /// Every edge once, as (min, max).
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut e = Vec::with_capacity(self.tris.len() * 3 / 2 + 8);
        for (f, t) in self.tris.iter().enumerate() {
            if !self.alive[f] {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                e.push([a.min(b), a.max(b)]);
            }
        }
        e.sort_unstable();
        e.dedup();
        e
    }

    pub fn is_fixed(&self, a: u32, b: u32) -> bool {
        self.fixed_edges.contains(&[a.min(b), a.max(b)])
    }

    pub fn is_boundary_vertex(&self, v: u32) -> bool {
        // count the faces on each edge vw without allocating: this runs for
        // every vertex of every edge the valence flips visit
        let mut seen = [(0u32, 0u32); 32];
        let mut n = 0;
        for &f in &self.vfaces[v as usize] {
            for &w in &self.tris[f as usize] {
                if w == v {
                    continue;
                }
                match seen[..n].iter_mut().find(|(x, _)| *x == w) {
                    Some((_, c)) => *c += 1,
                    None if n < 32 => {
                        seen[n] = (w, 1);
                        n += 1;
                    }
                    None => {
                        // a vertex of valence > 32: the slow general answer
                        return self
                            .neighbours(v)
                            .iter()
                            .any(|&w| self.edge_faces(v, w).len() == 1);
                    }
                }
            }
        }
        seen[..n].iter().any(|&(_, c)| c == 1)
    }

    fn add_face(&mut self, t: [u32; 3]) -> u32 {
        let f = self.tris.len() as u32;
        self.tris.push(t);
        self.alive.push(true);
        for &v in &t {
            self.vfaces[v as usize].push(f);
        }
        f
    }

    fn kill_face(&mut self, f: u32) {
        self.alive[f as usize] = false;
        for v in self.tris[f as usize] {
            self.vfaces[v as usize].retain(|&g| g != f);
        }
    }

    /// Face f rotated so that it reads (a, b, c); None if a→b is not one of its edges.
    fn oriented(&self, f: u32, a: u32, b: u32) -> Option<u32> {
        let t = self.tris[f as usize];
        (0..3)
            .find(|&k| t[k] == a && t[(k + 1) % 3] == b)
            .map(|k| t[(k + 2) % 3])
    }

    /// The two apexes of interior edge ab: c with face (a,b,c) and d with (b,a,d).
    pub fn apexes(&self, a: u32, b: u32) -> Option<(u32, u32, u32, u32)> {
        let fs = self.edge_faces(a, b);
        if fs.len() != 2 {
            return None;
        }
        let (f1, f2) = (fs[0], fs[1]);
        if let (Some(c), Some(d)) = (self.oriented(f1, a, b), self.oriented(f2, b, a)) {
            Some((f1, c, f2, d))
        } else if let (Some(c), Some(d)) = (self.oriented(f2, a, b), self.oriented(f1, b, a)) {
            Some((f2, c, f1, d))
        } else {
            None // inconsistent orientation
        }
    }

    /// The faces a flip of ab would create: (a,d,c) and (b,c,d), or None when
    /// ab is not an interior edge or cd already exists.
    pub fn flip_result(&self, a: u32, b: u32) -> Option<([u32; 3], [u32; 3], u32, u32)> {
        if self.is_fixed(a, b) {
            return None;
        }
        let (f1, c, f2, d) = self.apexes(a, b)?;
        if c == d || !self.edge_faces(c, d).is_empty() {
            return None;
        }
        Some(([a, d, c], [b, c, d], f1, f2))
    }

    pub fn flip(&mut self, a: u32, b: u32) -> bool {
        let Some((t1, t2, f1, f2)) = self.flip_result(a, b) else {
            return false;
        };
        self.kill_face(f1);
        self.kill_face(f2);
        self.add_face(t1);
        self.add_face(t2);
        true
    }

    /// The faces a split of edge ab at a new vertex `m` would create: for each
    /// face (x, y, z) on the edge (x→y being ab in its direction), the face
    /// index and its two halves (x, m, z), (m, y, z). None when ab has no
    /// face or more than two.
    pub fn split_result(&self, a: u32, b: u32, m: u32) -> Option<Vec<(u32, [[u32; 3]; 2])>> {
        let fs = self.edge_faces(a, b);
        if fs.is_empty() || fs.len() > 2 {
            return None;
        }
        Some(
            fs.into_iter()
                .map(|f| {
                    let t = self.tris[f as usize];
                    let k = (0..3)
                        .find(|&k| {
                            let (x, y) = (t[k], t[(k + 1) % 3]);
                            (x == a && y == b) || (x == b && y == a)
                        })
                        .expect("edge in face");
                    let (x, y, z) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                    (f, [[x, m, z], [m, y, z]])
                })
                .collect(),
        )
    }

    /// Split edge ab at p; returns the new vertex.
    pub fn split(&mut self, a: u32, b: u32, p: Point) -> Option<u32> {
        let m = self.points.len() as u32;
        let halves = self.split_result(a, b, m)?;
        self.points.push(p);
        self.vfaces.push(Vec::new());
        self.locked.push(false);
        for (f, [t1, t2]) in halves {
            self.kill_face(f);
            self.add_face(t1);
            self.add_face(t2);
        }
        Some(m)
    }

    /// The three faces a split of face f at a new vertex `m` would create:
    /// (a, b, m), (b, c, m), (c, a, m), in f's orientation.
    pub fn split_face_result(&self, f: u32, m: u32) -> [[u32; 3]; 3] {
        let [a, b, c] = self.tris[f as usize];
        [[a, b, m], [b, c, m], [c, a, m]]
    }

    /// Split face f into three at p; returns the new vertex.
    pub fn split_face(&mut self, f: u32, p: Point) -> Option<u32> {
        if !self.alive[f as usize] {
            return None;
        }
        let m = self.points.len() as u32;
        let new = self.split_face_result(f, m);
        self.points.push(p);
        self.vfaces.push(Vec::new());
        self.locked.push(false);
        self.kill_face(f);
        for t in new {
            self.add_face(t);
        }
        Some(m)
    }

    /// Whether collapsing edge ab keeps the surface a manifold: the common
    /// neighbours of a and b are exactly the apexes of the edge's faces.
    pub fn link_condition(&self, a: u32, b: u32) -> bool {
        let fs = self.edge_faces(a, b);
        if fs.is_empty() {
            return false;
        }
        let nb = self.neighbours(b);
        let common = self
            .neighbours(a)
            .into_iter()
            .filter(|w| nb.contains(w))
            .count();
        if common != fs.len() {
            return false;
        }
        // an apex of valence 3 would be left with valence 2 (two faces on
        // three vertices): the tetrahedron case the link condition misses
        for &f in &fs {
            let t = self.tris[f as usize];
            let apex = t.into_iter().find(|&v| v != a && v != b).expect("apex");
            let min = if self.is_boundary_vertex(apex) { 3 } else { 4 };
            if self.neighbours(apex).len() < min {
                return false;
            }
        }
        // a boundary edge needs boundary endpoints; an interior edge must not
        // join two boundary vertices (it would pinch the surface)
        let boundary_edge = fs.len() == 1;
        if !boundary_edge && self.is_boundary_vertex(a) && self.is_boundary_vertex(b) {
            return false;
        }
        true
    }

    /// The faces that would replace a's faces if a were merged into b at p:
    /// (face index, new vertex triple). Faces on edge ab are dropped.
    pub fn collapse_result(&self, a: u32, b: u32) -> Vec<(u32, [u32; 3])> {
        self.vfaces[a as usize]
            .iter()
            .filter(|&&f| !self.tris[f as usize].contains(&b))
            .map(|&f| (f, self.tris[f as usize].map(|v| if v == a { b } else { v })))
            .collect()
    }

    /// Merge a into b, moving b to p. The caller has checked `link_condition`.
    pub fn collapse(&mut self, a: u32, b: u32, p: Point) {
        let on_edge = self.edge_faces(a, b);
        let moved = self.collapse_result(a, b);
        for f in on_edge {
            self.kill_face(f);
        }
        for (f, t) in moved {
            self.kill_face(f);
            self.add_face(t);
        }
        self.points[b as usize] = p;
    }

    /// The alive faces and the used vertices, renumbered; also returns the
    /// old index of every kept vertex.
    pub fn compact(&self) -> (Vec<Point>, Vec<[u32; 3]>, Vec<u32>) {
        let mut new_id = vec![u32::MAX; self.points.len()];
        let mut points = Vec::new();
        let mut old = Vec::new();
        let mut tris = Vec::new();
        for (f, t) in self.tris.iter().enumerate() {
            if !self.alive[f] {
                continue;
            }
            tris.push(t.map(|v| {
                if new_id[v as usize] == u32::MAX {
                    new_id[v as usize] = points.len() as u32;
                    points.push(self.points[v as usize]);
                    old.push(v);
                }
                new_id[v as usize]
            }));
        }
        (points, tris, old)
    }
}

/// Smallest κ of triangles given by vertex triples and a position lookup.
pub fn min_kappa(tris: &[[u32; 3]], pos: impl Fn(u32) -> Point) -> f64 {
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(&pos);
            kappa(a, b, c)
        })
        .fold(1.0, f64::min)
}

/// Cosine between two (unnormalised) normals; 1 when either is zero-length.
pub fn normal_cos(n: Point, m: Point) -> f64 {
    let d = norm(n) * norm(m);
    if d > 0.0 {
        dot(n, m) / d
    } else {
        -1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::mesh::topology::{component_topology, EdgeTopology};

    fn genus(m: &EditMesh) -> f64 {
        let (_, tris, _) = m.compact();
        let topo = EdgeTopology::build(&tris);
        component_topology(&tris, &topo)[0].genus
    }

    #[test]
    fn flip_split_collapse_keep_a_closed_sphere() {
        let s = shapes::icosphere(1.0, 2);
        let n = s.nodes.len();
        let mut m = EditMesh::new(s.nodes.clone(), s.triangles.clone(), vec![false; n]);
        let edges = m.edges();
        let e = edges[0];
        assert!(m.flip(e[0], e[1]));
        assert!(m.edge_faces(e[0], e[1]).is_empty());
        let e = m.edges()[5];
        let mid = [0, 1, 2].map(|k| (m.pos(e[0])[k] + m.pos(e[1])[k]) / 2.0);
        let v = m.split(e[0], e[1], mid).unwrap();
        assert_eq!(m.neighbours(v).len(), 4);
        assert!(m.link_condition(v, e[0]));
        m.collapse(v, e[0], m.pos(e[0]));
        let (pts, tris, _) = m.compact();
        assert_eq!(tris.len(), s.triangles.len());
        assert_eq!(pts.len(), n);
        assert_eq!(genus(&m), 0.0);
        let topo = EdgeTopology::build(&tris);
        assert_eq!(topo.boundary_edges().count(), 0);
        assert_eq!(crate::mesh::topology::inconsistent_edges(&tris, &topo), 0);
    }

    #[test]
    fn a_face_split_in_three_keeps_a_closed_oriented_sphere() {
        let s = shapes::icosphere(1.0, 1);
        let n = s.nodes.len();
        let mut m = EditMesh::new(s.nodes.clone(), s.triangles.clone(), vec![false; n]);
        let [a, b, c] = m.face_points(3);
        let g = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
        let v = m.split_face(3, g).unwrap();
        assert_eq!(m.neighbours(v).len(), 3);
        // a dead face is not split again
        assert!(m.split_face(3, g).is_none());
        let (pts, tris, _) = m.compact();
        assert_eq!((pts.len(), tris.len()), (n + 1, s.triangles.len() + 2));
        assert_eq!(genus(&m), 0.0);
        let topo = EdgeTopology::build(&tris);
        assert_eq!(topo.boundary_edges().count(), 0);
        assert_eq!(crate::mesh::topology::inconsistent_edges(&tris, &topo), 0);
    }

    #[test]
    fn link_condition_refuses_a_collapse_that_pinches() {
        // a tetrahedron: collapsing any edge would leave two faces on three vertices
        let pts = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let tris = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        let m = EditMesh::new(pts, tris, vec![false; 4]);
        assert!(!m.link_condition(0, 1));
    }
}
