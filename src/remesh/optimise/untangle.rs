//! Faces that cross another, taken apart: their nodes relaxed along the
//! surface, pocket tips removed, short edges collapsed, and as the last
//! resort the crossing faces dissolved into their neighbours.
//!
//! Input: the optimiser's mesh. Output: the faces still crossing.

use super::*;

impl Optimiser<'_> {
    /// Faces that cross another face of the mesh (a thin fin or spike of the
    /// input, narrower than the chords across it).
    pub fn crossing_faces(&self) -> Vec<u32> {
        let pairs = crossing_pairs(&self.mesh.points, &self.mesh.tris, |f| !self.mesh.alive[f]);
        let mut faces: Vec<u32> = pairs.into_iter().flat_map(|(f, g)| [f, g]).collect();
        faces.sort_unstable();
        faces.dedup();
        faces
    }

    /// Take crossing faces apart (they come from a pit or fin of the input
    /// narrower than the mesh size, where a snapped node reached into it):
    /// release the snaps of their nodes and relax them along the surface;
    /// where faces still cross, collapse their shortest edge. At most
    /// `rounds` times, then the last resort, `dissolve_crossings`; returns
    /// the faces still crossing.
    pub fn untangle(&mut self, rounds: usize) -> Vec<u32> {
        let mut crossing = self.crossing_faces();
        for _ in 0..rounds {
            if crossing.is_empty() {
                break;
            }
            let mut nodes: Vec<u32> = crossing
                .iter()
                .flat_map(|&f| self.mesh.tris[f as usize])
                .collect();
            nodes.sort_unstable();
            nodes.dedup();
            for &v in &nodes {
                self.anchors[v as usize] = None;
            }
            for &v in &nodes {
                if self.relax(v, false) {
                    self.stats.moves += 1;
                }
            }
            crossing = self.crossing_faces();
            // a node of valence 3 in a tangle is a pocket's tip: its ring's
            // one face replaces it
            for &f in &crossing {
                for v in self.mesh.tris[f as usize] {
                    // (f dies with the first of its corners removed)
                    if !self.mesh.alive[f as usize]
                        || self.mesh.vfaces[v as usize].len() != 3
                        || self.mesh.locked[v as usize]
                        || self.mesh.is_boundary_vertex(v)
                    {
                        continue;
                    }
                    let ring = self.mesh.neighbours(v);
                    if let Some(&w) = ring.iter().find(|&&w| self.mesh.link_condition(v, w)) {
                        self.mesh.collapse(v, w, self.mesh.pos(w));
                        self.stats.collapses += 1;
                    }
                }
            }
            crossing = self.crossing_faces();
            for &f in &crossing {
                if !self.mesh.alive[f as usize] {
                    continue;
                }
                let [a, b] = self.edges_by_length(self.mesh.tris[f as usize])[0];
                if let Some((from, to, p)) = self.collapse_target(a, b) {
                    if self.try_collapse(from, to, p, 0.0, false) {
                        self.stats.collapses += 1;
                    }
                }
            }
            crossing = self.crossing_faces();
        }
        if !crossing.is_empty() {
            crossing = self.remove_pocket_tips(crossing);
        }
        if !crossing.is_empty() {
            let before = self.stats.collapses;
            crossing = self.dissolve_crossings(crossing);
            if self.stats.collapses > before {
                // the merged nodes' stars are only ≥ DISSOLVE_MIN_KAPPA
                self.improve_quality();
                crossing = self.crossing_faces();
            }
        }
        crossing
    }

    /// After the rounds of `untangle`: remove the nodes of valence 3 at and
    /// next to the crossing faces, again as long as their removal leaves
    /// new ones (each node's three faces give way to its ring's one). A
    /// thin plate of the input bridged by the mesh can leave a pocket of two
    /// nodes: one of valence 3 on a feature line,
    /// next to the crossing faces but on none of them, and one of valence 4
    /// on them, of valence 3 once the first is gone. Kept only when the
    /// surface then crosses at fewer faces.
    pub(super) fn remove_pocket_tips(&mut self, crossing: Vec<u32>) -> Vec<u32> {
        let saved = (
            self.mesh.clone(),
            self.anchors.clone(),
            self.input_normals.clone(),
        );
        let mut removed = 0;
        let mut now_crossing = crossing.clone();
        for _ in 0..4 {
            let mut near: Vec<u32> = now_crossing
                .iter()
                .flat_map(|&f| self.mesh.tris[f as usize])
                .flat_map(|v| std::iter::once(v).chain(self.mesh.neighbours(v)))
                .collect();
            near.sort_unstable();
            near.dedup();
            let mut now = 0;
            for v in near {
                if self.mesh.vfaces[v as usize].len() != 3 || self.mesh.is_boundary_vertex(v) {
                    continue;
                }
                let ring = self.mesh.neighbours(v);
                if let Some(&w) = ring.iter().find(|&&w| self.mesh.link_condition(v, w)) {
                    // a feature line through v runs on along the ring's face
                    let fixed: Vec<u32> = ring
                        .iter()
                        .copied()
                        .filter(|&u| self.mesh.is_fixed(v, u))
                        .collect();
                    if let [a, b] = fixed[..] {
                        self.mesh.fixed_edges.insert([a.min(b), a.max(b)]);
                    }
                    self.mesh.collapse(v, w, self.mesh.pos(w));
                    now += 1;
                }
            }
            removed += now;
            if now == 0 {
                break;
            }
            now_crossing = self.crossing_faces();
        }
        if removed > 0 && now_crossing.len() < crossing.len() {
            self.stats.collapses += removed;
            return now_crossing;
        }
        (self.mesh, self.anchors, self.input_normals) = saved;
        crossing
    }

    /// The last resort of `untangle`: collapse an edge of a face that still
    /// crosses, whatever the orientation checks say (in a fold they judge
    /// against the folded faces themselves), and keep the collapse only
    /// when the surface then crosses at fewer faces and the merged node's
    /// faces keep κ ≥ `DISSOLVE_MIN_KAPPA`; otherwise the mesh is restored.
    /// At most `DISSOLVE_ATTEMPTS` collapses are tried (each tries the
    /// whole mesh for crossings).
    pub(super) fn dissolve_crossings(&mut self, mut crossing: Vec<u32>) -> Vec<u32> {
        let mut attempts = 0;
        let mut given_up: Vec<u32> = Vec::new();
        'faces: while attempts < DISSOLVE_ATTEMPTS {
            let Some(&f) = crossing
                .iter()
                .find(|&&f| self.mesh.alive[f as usize] && !given_up.contains(&f))
            else {
                break;
            };
            for [a, b] in self.edges_by_length(self.mesh.tris[f as usize]) {
                for (from, to) in [(a, b), (b, a)] {
                    if self.mesh.locked[from as usize]
                        || self.mesh.is_boundary_vertex(from)
                        || !self.mesh.link_condition(from, to)
                        || attempts >= DISSOLVE_ATTEMPTS
                    {
                        continue;
                    }
                    attempts += 1;
                    let saved = (
                        self.mesh.clone(),
                        self.anchors.clone(),
                        self.input_normals.clone(),
                    );
                    self.mesh.collapse(from, to, self.mesh.pos(to));
                    for w in self.mesh.neighbours(to) {
                        self.anchors[w as usize] = None;
                        self.relax(w, false);
                    }
                    let now = self.crossing_faces();
                    let star: Vec<[u32; 3]> = self.mesh.vfaces[to as usize]
                        .iter()
                        .map(|&g| self.mesh.tris[g as usize])
                        .collect();
                    if now.len() < crossing.len()
                        && min_kappa(&star, |v| self.mesh.pos(v)) >= DISSOLVE_MIN_KAPPA
                    {
                        self.stats.collapses += 1;
                        crossing = now;
                        // held near where they are now: the quality moves
                        // after this would slide them back into the fold
                        for v in std::iter::once(to).chain(self.mesh.neighbours(to)) {
                            let p = self.mesh.pos(v);
                            self.anchors[v as usize] =
                                Some((p, DISSOLVE_TETHER * self.size.size(p)));
                        }
                        continue 'faces;
                    }
                    (self.mesh, self.anchors, self.input_normals) = saved;
                }
            }
            given_up.push(f);
        }
        crossing
    }
}
