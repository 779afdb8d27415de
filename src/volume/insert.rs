//! Sliver removal by inserting a node, for the slivers that no flip, node
//! move or edge split mends: a flat tetrahedron whose four nodes lie on the
//! (fixed) surface, standing on one surface face with its fourth node on
//! the surface a little way off, so that every edge split leaves a flat
//! half.
//!
//! A new node `p` goes where the sliver's worst part wants it: above each
//! face of the sliver on the surface, at the height that makes a regular
//! tetrahedron on it or lower, or at the sliver's circumcentre. The tetrahedra whose
//! circumsphere holds `p`, reached from the sliver across shared faces
//! (the Bowyer–Watson cavity, at most `MAX_CAVITY` of them), trimmed or
//! grown until `p` sees each of its boundary faces from inside, are
//! replaced by the star of `p` over that boundary. The surface is never
//! crossed: the cavity only grows across faces two tetrahedra share, so
//! surface faces stay faces of the star. The star is kept only when every
//! new tetrahedron is positive and the worst γ of the cavity rises; `p`
//! then moves towards the positions that make its tetrahedra regular while
//! the worst γ keeps rising.
//!
//! Input: nodes, positively oriented tetrahedra. Output: the new tetrahedra
//! (still positive, filling the same volume), with the new nodes appended
//! to `nodes`.

use super::flips::{quality, volume};
use super::star::{place_new_node, worst_quality, StarMesh};
use super::tet::ideal_apex;
use crate::mesh::vec3::{cross, dot, sub, Point};

/// The worst γ of a cavity must rise by at least this for the star to stay.
const MIN_GAIN: f64 = 1e-6;
/// A cavity of more tetrahedra stops growing: the change stays local.
const MAX_CAVITY: usize = 64;
/// Where the new node is tried above a surface face of the sliver, as
/// fractions of the height of the regular tetrahedron on it: lower where
/// the solid is thinner than that.
const HEIGHTS: [f64; 5] = [1.0, 0.75, 0.5, 0.35, 0.25];

/// The face of a tetrahedron opposite its vertex `i`.
fn face_opposite(t: [u32; 4], i: usize) -> [u32; 3] {
    let mut f = [0; 3];
    let mut n = 0;
    for (k, &v) in t.iter().enumerate() {
        if k != i {
            f[n] = v;
            n += 1;
        }
    }
    f
}

/// The tetrahedron across the face of `t` opposite its vertex `i`, if any.
fn neighbour(tets: &[[u32; 4]], ball: &[Vec<u32>], t: u32, i: usize) -> Option<u32> {
    let f = face_opposite(tets[t as usize], i);
    ball[f[0] as usize]
        .iter()
        .copied()
        .find(|&u| u != t && f.iter().all(|v| tets[u as usize].contains(v)))
}

/// Centre of the sphere through the four nodes of `t` (None when flat).
fn circumcentre(nodes: &[Point], t: [u32; 4]) -> Option<Point> {
    let p = t.map(|v| nodes[v as usize]);
    let (a, b, c) = (sub(p[1], p[0]), sub(p[2], p[0]), sub(p[3], p[0]));
    let det = 2.0 * dot(a, cross(b, c));
    if det.abs() <= f64::EPSILON * dot(a, a).powf(1.5) {
        return None;
    }
    let (aa, bb, cc) = (dot(a, a), dot(b, b), dot(c, c));
    let (bc, ca, ab) = (cross(b, c), cross(c, a), cross(a, b));
    Some([0, 1, 2].map(|k| p[0][k] + (aa * bc[k] + bb * ca[k] + cc * ab[k]) / det))
}

/// Whether `p` lies inside the circumsphere of `t` (a flat `t`: never).
fn in_sphere(nodes: &[Point], t: [u32; 4], p: Point) -> bool {
    let Some(c) = circumcentre(nodes, t) else {
        return false;
    };
    let r = sub(nodes[t[0] as usize], c);
    let d = sub(p, c);
    dot(d, d) < dot(r, r)
}

/// A star that could replace a cavity: the tetrahedra it removes, those it
/// makes around the new node `m`, and their worst γ.
struct Star {
    old: Vec<u32>,
    new: Vec<[u32; 4]>,
    worst: f64,
}

/// The cavity of `p` grown from `seed`, and the star of `m` (placed at `p`,
/// the last node of `nodes`) over its boundary. The cavity grows over the
/// tetrahedra whose circumsphere holds `p`; then, for every boundary face
/// `p` does not see from inside, it grows across the face or, where the
/// face is on the surface or the cavity is full, drops the tetrahedron
/// behind it, so that each new tetrahedron is positive. None when the
/// sliver itself would have to go.
fn star_at(
    nodes: &[Point],
    tets: &[[u32; 4]],
    alive: &[bool],
    ball: &[Vec<u32>],
    seed: u32,
    p: Point,
    delaunay: bool,
) -> Option<Star> {
    let m = (nodes.len() - 1) as u32;
    let mut cavity = vec![seed];
    let mut k = 0;
    while delaunay && k < cavity.len() && cavity.len() < MAX_CAVITY {
        let t = cavity[k];
        k += 1;
        for i in 0..4 {
            if let Some(u) = neighbour(tets, ball, t, i) {
                if alive[u as usize]
                    && !cavity.contains(&u)
                    && cavity.len() < MAX_CAVITY
                    && in_sphere(nodes, tets[u as usize], p)
                {
                    cavity.push(u);
                }
            }
        }
    }
    // then, until `p` sees every boundary face from inside: across such a
    // face, or where it is on the surface, without the tetrahedron behind it
    let mut dropped: Vec<u32> = Vec::new();
    'grow: loop {
        let mut new = Vec::new();
        for (k, &t) in cavity.iter().enumerate() {
            for i in 0..4 {
                let across = neighbour(tets, ball, t, i);
                if across.is_some_and(|u| cavity.contains(&u)) {
                    continue;
                }
                let mut x = tets[t as usize];
                x[i] = m;
                if quality(nodes, x) > 0.0 {
                    new.push(x);
                    continue;
                }
                match across {
                    Some(u)
                        if alive[u as usize]
                            && !dropped.contains(&u)
                            && cavity.len() < MAX_CAVITY =>
                    {
                        cavity.push(u);
                    }
                    _ if t != seed => {
                        dropped.push(cavity.swap_remove(k));
                    }
                    _ => return None,
                }
                continue 'grow;
            }
        }
        // a star whose tetrahedra are all positive fills the cavity exactly
        // once; the volumes say so too
        let before: f64 = cavity
            .iter()
            .map(|&t| volume(nodes, tets[t as usize]))
            .sum();
        let after: f64 = new.iter().map(|&x| volume(nodes, x)).sum();
        if (before - after).abs() > 1e-9 * before.abs() {
            return None;
        }
        let worst = worst_quality(nodes, &new);
        return Some(Star {
            old: cavity,
            new,
            worst,
        });
    }
}

/// Insert a node at every tetrahedron below `threshold` where that raises
/// the local worst γ. Returns the new tetrahedra and the number of nodes
/// inserted.
pub(crate) fn insert_at_slivers(
    nodes: &mut Vec<Point>,
    tets: Vec<[u32; 4]>,
    threshold: f64,
) -> (Vec<[u32; 4]>, usize) {
    let mut mesh = StarMesh::new(tets, nodes.len());
    let mut inserted = 0;
    for t in mesh.worst_first(nodes, threshold) {
        if !mesh.alive[t as usize] {
            continue;
        }
        let tet = mesh.tets[t as usize];
        let mut candidates: Vec<Point> = Vec::new();
        for i in (0..4).filter(|&i| neighbour(&mesh.tets, &mesh.ball, t, i).is_none()) {
            let Some(apex) = ideal_apex(nodes, tet, tet[i]) else {
                continue;
            };
            let f = face_opposite(tet, i).map(|v| nodes[v as usize]);
            let centre = [0, 1, 2].map(|k| (f[0][k] + f[1][k] + f[2][k]) / 3.0);
            for h in HEIGHTS {
                candidates.push([0, 1, 2].map(|k| centre[k] + h * (apex[k] - centre[k])));
            }
        }
        candidates.extend(circumcentre(nodes, tet));
        let mut best: Option<(Star, Point)> = None;
        for (p, delaunay) in candidates.into_iter().flat_map(|p| [(p, true), (p, false)]) {
            nodes.push(p);
            if let Some(star) = star_at(nodes, &mesh.tets, &mesh.alive, &mesh.ball, t, p, delaunay)
            {
                let worst_old = mesh.worst_of(nodes, &star.old);
                let worst = place_new_node(nodes, &star.new, star.worst);
                let at = nodes[nodes.len() - 1];
                if worst > worst_old + MIN_GAIN && best.as_ref().is_none_or(|b| worst > b.0.worst) {
                    best = Some((Star { worst, ..star }, at));
                }
            }
            nodes.pop();
        }
        let Some((star, position)) = best else {
            continue;
        };
        mesh.replace(nodes, position, star.old, star.new);
        inserted += 1;
    }
    (mesh.into_tets(), inserted)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Orient every tetrahedron positively.
    fn positive(nodes: &[Point], tets: &mut [[u32; 4]]) {
        for t in tets.iter_mut() {
            if volume(nodes, *t) < 0.0 {
                t.swap(0, 1);
            }
        }
    }

    #[test]
    fn the_circumcentre_is_equidistant_from_the_four_nodes() {
        let nodes: Vec<Point> = vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.1, 0.0],
            [0.3, 1.7, 0.2],
            [0.1, 0.4, 1.3],
        ];
        let c = circumcentre(&nodes, [0, 1, 2, 3]).unwrap();
        let r: Vec<f64> = nodes.iter().map(|&p| dot(sub(p, c), sub(p, c))).collect();
        assert!(r.iter().all(|x| (x - r[0]).abs() < 1e-12), "{r:?}");
        assert!(circumcentre(
            &[[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [0, 1, 2, 3]
        )
        .is_none());
    }

    /// A flat tetrahedron with its four nodes on the boundary: the floor is
    /// triangles a-b-c and b-d-c, d a little above and beyond edge b-c, and
    /// the solid is closed by a node e high above (tetrahedra a-b-d-e and
    /// a-c-d-e over the sliver a-b-c-d). No node is free to move.
    #[test]
    fn a_flat_sliver_on_the_surface_gets_a_node_and_becomes_good() {
        let mut nodes: Vec<Point> = vec![
            [0.0, 0.0, 0.0],  // a
            [1.0, 0.0, 0.0],  // b
            [0.5, 0.9, 0.0],  // c
            [1.2, 0.8, 0.06], // d
            [0.5, 0.4, 1.0],  // e
        ];
        let mut tets = vec![[0u32, 1, 2, 3], [0, 1, 3, 4], [0, 2, 3, 4]];
        positive(&nodes, &mut tets);
        let total: f64 = tets.iter().map(|&t| volume(&nodes, t)).sum();
        let before = tets.iter().map(|&t| quality(&nodes, t)).fold(1.0, f64::min);
        assert!(before < 0.1, "{before}");
        let (out, inserted) = insert_at_slivers(&mut nodes, tets, 0.3);
        assert_eq!(inserted, 1);
        assert_eq!(nodes.len(), 6);
        let after = out.iter().map(|&t| quality(&nodes, t)).fold(1.0, f64::min);
        assert!(after > before + 0.05, "{before} -> {after}");
        assert!(out.iter().all(|&t| volume(&nodes, t) > 0.0));
        let total_after: f64 = out.iter().map(|&t| volume(&nodes, t)).sum();
        assert!(
            (total - total_after).abs() < 1e-12,
            "{total} -> {total_after}"
        );
    }

    #[test]
    fn good_tetrahedra_are_left_alone() {
        let mut nodes: Vec<Point> = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 0.866, 0.0],
            [0.5, 0.289, 0.816],
        ];
        let mut tets = vec![[0u32, 1, 2, 3]];
        positive(&nodes, &mut tets);
        let (out, inserted) = insert_at_slivers(&mut nodes, tets.clone(), 0.3);
        assert_eq!((out, inserted, nodes.len()), (tets, 0, 4));
    }
}
