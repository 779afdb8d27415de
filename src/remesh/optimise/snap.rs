//! The optimiser's fidelity moves: nodes snapped onto input points the
//! mesh cuts off, and faces that stand off the input split.
//!
//! Input: the optimiser's mesh and the input's nodes. Output: the nodes
//! moved or the faces split.

use super::*;

impl Optimiser<'_> {
    /// Fidelity: input nodes farther than `fraction` × δ from the mesh (a
    /// bump or crest that the chords cut off) pull the nearest free node of
    /// the face above them onto themselves, when its star stays unfolded
    /// with κ ≥ SNAP_MIN_KAPPA; that node is then tethered to the point
    /// (it may move up to TETHER × δ from it). Returns the nodes moved.
    pub fn snap_to_far_input(&mut self, input: &[Point], fraction: f64) -> usize {
        let (pts, tris, old) = self.mesh.compact();
        if tris.is_empty() {
            return 0;
        }
        let cell = crate::mesh::grid::cell_size(&pts, &tris, 0.0);
        let proj = SurfaceProjector::new(&pts, &tris, cell);
        // most input nodes are close: a cheap yes/no first, in parallel
        let mut far: Vec<(f64, Point, u32)> = input
            .par_iter()
            .filter_map(|&p| {
                let h = self.size.size(p);
                if proj.within(p, fraction * h) {
                    return None;
                }
                let f = proj.project(p, None);
                let excess = f.distance / h;
                (excess > fraction).then_some((excess, p, f.triangle))
            })
            .collect();
        far.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut n = 0;
        // a budget, farthest first: splits everywhere the chords cut a corner
        // off (every voxel corner of a staircase) cost κ more than they gain
        let max_splits = (FAR_SPLITS_PER_FACE * tris.len() as f64).ceil() as usize;
        let mut far_splits = 0;
        for (excess, p, t) in far {
            let corners = tris[t as usize].map(|v| old[v as usize]);
            let mut candidates: Vec<u32> = corners.to_vec();
            candidates
                .sort_by(|&a, &b| dist(self.mesh.pos(a), p).total_cmp(&dist(self.mesh.pos(b), p)));
            let mut snapped = false;
            for v in candidates {
                if self.pinned(v) || self.mesh.vfaces[v as usize].is_empty() {
                    continue;
                }
                let input_foot = self
                    .projector
                    .project(p, Some(self.input_normals[v as usize]));
                let n_in = self.projector.normal(input_foot.triangle);
                if self
                    .star_quality(v, p, n_in)
                    .is_some_and(|q| q >= SNAP_MIN_KAPPA)
                {
                    self.place(v, p, input_foot.triangle);
                    self.anchors[v as usize] = Some((p, TETHER * self.size.size(p)));
                    n += 1;
                    snapped = true;
                    break;
                }
            }
            // beyond the Hausdorff budget and no node could come: split the
            // face's longest edge, so the next round has a node closer by
            if !snapped
                && excess > SPLIT_FOR_FAR_INPUT
                && far_splits < max_splits
                && self.split_longest_interior_edge(corners, FAR_SPLIT_MIN_KAPPA)
            {
                self.stats.splits += 1;
                far_splits += 1;
                n += 1;
            }
        }
        self.stats.moves += n;
        n
    }

    /// Where δ exceeds `fidelity_size`, split the longest interior edge of
    /// faces that stand off the input by more than `SPLIT_FOR_DEVIATION` ×
    /// `fidelity_size` at their centroid or an edge midpoint: the other half
    /// of the Hausdorff distance (`snap_to_far_input` brings the mesh to the
    /// input's nodes; this brings it to the input's creases and bulges
    /// between them, where a coarse faceted input has no node to snap to).
    /// Farthest first, within a budget per round; the new node lies on the
    /// input. Not where δ ≤ `fidelity_size`: there the splits at 0.45 δ
    /// chase voxel-scale folds, and the wedges they make leave flat
    /// tetrahedra in the volume mesh.
    pub fn split_deviating_faces(&mut self) -> usize {
        let mesh = &self.mesh;
        let mut far: Vec<(f64, u32)> = (0..mesh.tris.len() as u32)
            .into_par_iter()
            .filter(|&f| mesh.alive[f as usize])
            .filter_map(|f| {
                let [a, b, c] = mesh.face_points(f);
                let g = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
                // at δ ≤ the fidelity size the δ-relative passes suffice
                // (with a margin: `-clscale 0.1` gives δ = 1 % of the
                // model's diagonal, equal to the fidelity size but for rounding)
                if self.size.size(g) <= FIDELITY_MARGIN * self.fidelity_size {
                    return None;
                }
                let h = self.fidelity_size;
                let off = [g, mid(a, b), mid(b, c), mid(c, a)]
                    .into_iter()
                    .map(|p| self.projector.project(p, None).distance)
                    .fold(0.0, f64::max);
                (off > SPLIT_FOR_DEVIATION * h).then_some((off / h, f))
            })
            .collect();
        far.sort_by(|a, b| b.0.total_cmp(&a.0));
        let alive = self.mesh.alive.iter().filter(|&&x| x).count();
        let budget = (DEVIATION_SPLITS_PER_FACE * alive as f64).ceil() as usize;
        let mut n = 0;
        for (_, f) in far {
            if n >= budget {
                break;
            }
            if !self.mesh.alive[f as usize] {
                continue;
            }
            if self
                .split_longest_interior_edge(self.mesh.tris[f as usize], DEVIATION_SPLIT_MIN_KAPPA)
            {
                n += 1;
            }
        }
        self.stats.splits += n;
        n
    }

    /// Split the longest edge of triangle t that has a face on both sides
    /// (`try_split_keeping` with `min_kappa`), for the passes that bring a
    /// node nearer to the input under a face.
    pub(super) fn split_longest_interior_edge(&mut self, t: [u32; 3], min_kappa: f64) -> bool {
        let longest = self
            .edges_by_length(t)
            .into_iter()
            .rfind(|&[a, b]| self.mesh.edge_faces(a, b).len() == 2);
        longest.is_some_and(|[a, b]| self.try_split_keeping(a, b, min_kappa))
    }
}
