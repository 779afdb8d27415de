//! Edge flips of the optimiser: towards valence 6 in the sizing rounds,
//! and towards a better worst κ of the two faces in the quality rounds;
//! a flip never folds the faces, cuts through the input or lifts them off
//! it (`flip_is_geometric`, `flip_keeps_to_input`).
//!
//! Input: the optimiser's mesh. Output: the number of flips made.

use super::*;

impl Optimiser<'_> {
    /// Flip when it brings the four valences closer to their targets and the
    /// new faces neither fold nor lose much quality.
    pub fn flip_valence(&mut self) -> usize {
        let mut n = 0;
        // flips never change which vertices are on the boundary
        let target: Vec<i64> = (0..self.mesh.points.len() as u32)
            .map(|v| {
                if self.mesh.is_boundary_vertex(v) {
                    4
                } else {
                    6
                }
            })
            .collect();
        for [a, b] in self.mesh.edges() {
            let Some((t1, t2, f1, f2)) = self.mesh.flip_result(a, b) else {
                continue;
            };
            let (c, d) = (t1[2], t1[1]);
            let val = |v: u32| self.mesh.vfaces[v as usize].len() as i64;
            let dev = |x: i64, v: u32| (x - target[v as usize]).pow(2);
            let before = dev(val(a), a) + dev(val(b), b) + dev(val(c), c) + dev(val(d), d);
            let after =
                dev(val(a) - 1, a) + dev(val(b) - 1, b) + dev(val(c) + 1, c) + dev(val(d) + 1, d);
            if after >= before || !self.flip_is_geometric(t1, t2, f1, f2) {
                continue;
            }
            let q_old = self.mesh.face_kappa(f1).min(self.mesh.face_kappa(f2));
            let q_new = min_kappa(&[t1, t2], |v| self.mesh.pos(v));
            if q_new < 0.5 * q_old {
                continue;
            }
            if self.mesh.flip(a, b) {
                n += 1;
            }
        }
        self.stats.flips += n;
        n
    }

    /// The flipped pair does not fold: each new face agrees with the old
    /// normals, and the dihedral between the new faces is no sharper than
    /// between the old ones (or is mild).
    pub(super) fn flip_is_geometric(&self, t1: [u32; 3], t2: [u32; 3], f1: u32, f2: u32) -> bool {
        let normal = |t: [u32; 3]| {
            let [x, y, z] = t.map(|v| self.mesh.pos(v));
            cross(sub(y, x), sub(z, x))
        };
        let (n1, n2) = (self.mesh.face_normal(f1), self.mesh.face_normal(f2));
        let (m1, m2) = (normal(t1), normal(t2));
        let avg = [n1[0] + n2[0], n1[1] + n2[1], n1[2] + n2[2]];
        let floor = self.input_floor([f1, f2].map(|f| self.mesh.tris[f as usize]));
        if normal_cos(m1, avg) < MIN_NORMAL_COS
            || normal_cos(m2, avg) < MIN_NORMAL_COS
            || self.input_cos(t1, None) < floor
            || self.input_cos(t2, None) < floor
        {
            return false;
        }
        normal_cos(m1, m2) >= normal_cos(n1, n2).min(FLIP_NORMAL_COS)
            && self.flip_keeps_to_input(t1, t2)
    }

    /// The flip of `flip_result`'s pair (t1 = [a, d, c], t2 = [b, c, d])
    /// does not make an edge cd that stands off the input, at its midpoint,
    /// by more than `FLIP_STANDOFF` × δ as asked, or by more than ab did.
    ///
    /// Why: around a bar of the input thinner than δ (a skull's zygomatic
    /// arch, a fold of an intestine) the chord between nodes on opposite
    /// sides is shorter than the way around, so a flip for κ would choose
    /// it, and the edge would cut through the bar half a δ off the surface.
    /// Relative to δ as asked, not to the refined size: where the size field
    /// refines to δ/4, a bound relative to the local size refuses the flips
    /// that the κ mean needs.
    pub(super) fn flip_keeps_to_input(&self, t1: [u32; 3], t2: [u32; 3]) -> bool {
        let standoff = |x: u32, y: u32| {
            let m = mid(self.mesh.pos(x), self.mesh.pos(y));
            (self.projector.project(m, None).distance, m)
        };
        let (new, m) = standoff(t1[2], t1[1]);
        let asked = self.requested.unwrap_or(self.size).size(m);
        new <= FLIP_STANDOFF * asked || new <= standoff(t1[0], t2[0]).0
    }

    /// Flip when the smaller κ of the pair increases.
    pub fn flip_quality(&mut self) -> usize {
        let mut n = 0;
        for [a, b] in self.mesh.edges() {
            if self.try_flip_quality(a, b) {
                n += 1;
            }
        }
        self.stats.flips += n;
        n
    }

    /// Flip edge ab when that raises the smaller κ of its two faces (and
    /// neither end is a corner of valence 3, which `remove_valence_three`
    /// takes away). Whether it flipped.
    pub(super) fn try_flip_quality(&mut self, a: u32, b: u32) -> bool {
        let Some((t1, t2, f1, f2)) = self.mesh.flip_result(a, b) else {
            return false;
        };
        let corner =
            |v: u32| self.mesh.vfaces[v as usize].len() <= 4 && !self.mesh.is_boundary_vertex(v);
        if corner(a) || corner(b) {
            return false;
        }
        let q_old = self.mesh.face_kappa(f1).min(self.mesh.face_kappa(f2));
        let q_new = min_kappa(&[t1, t2], |v| self.mesh.pos(v));
        q_new > q_old + FLIP_GAIN && self.flip_is_geometric(t1, t2, f1, f2) && self.mesh.flip(a, b)
    }
}
