//! The surface the atlas is built on: for an input much finer than the mesh
//! asked for (a marching-cubes scan of a million triangles meshed at 1 % of
//! its diagonal), a coarse copy of it (`mesh::decimate`), so that the
//! partition and the harmonic maps cost what the output needs, not what the
//! scan has. The charts, lines and samples then lie on the copy; the
//! optimiser moves every node onto the full input and measures the
//! Hausdorff target against it, as it does for any first mesh.
//!
//! The copy keeps the input's topology and its boundary loops point for
//! point (their points are locked), keeps feature edges when feature lines
//! are asked for, has no edge longer than `COARSE_EDGE` δ and stands within
//! `COARSE_ERROR` × the Hausdorff target of the input's planes.
//!
//! Input: one manifold surface, the size field it is meshed with, δ as
//! asked (for the Hausdorff target) and the feature angle. Output: the
//! copy, or None where it is not worth making (a small input, or one that
//! hardly coarsens). A surface whose boundary takes points shared with a
//! surface remeshed apart (which name the input's nodes) is charted on
//! itself: the caller does not ask for a copy.

use crate::mesh::decimate::{decimate, DecimateParams, Decimated};
use crate::mesh::topology::EdgeTopology;
use crate::mesh::vec3::{cross, dot, norm, sub, Point};
use crate::remesh::params::{COARSE_EDGE, COARSE_ERROR, COARSE_MAX_KEPT, COARSE_MIN_TRIANGLES};
use crate::remesh::size::fidelity::{fidelity_size, hausdorff_target};
use crate::remesh::size::SizeField;

/// The coarse copy of `nodes`/`tris` to build the atlas on (module doc).
pub(crate) fn for_atlas(
    nodes: &[Point],
    tris: &[[u32; 3]],
    size: &dyn SizeField,
    requested: &dyn SizeField,
    feature_angle: Option<f64>,
) -> Option<Decimated> {
    if tris.len() < COARSE_MIN_TRIANGLES {
        return None;
    }
    let locked = locked_points(nodes, tris, feature_angle);
    let fidelity = fidelity_size(nodes);
    let copy = decimate(
        nodes,
        tris,
        &locked,
        &|p| COARSE_EDGE * size.size(p),
        &|p| COARSE_ERROR * hausdorff_target(requested.size(p), fidelity),
        &DecimateParams::default(),
    );
    (copy.tris.len() as f64 <= COARSE_MAX_KEPT * tris.len() as f64).then_some(copy)
}

/// The points a copy must keep where they are: those of boundary edges,
/// and of feature edges (dihedral angle above `feature_angle`) when feature
/// lines are asked for.
fn locked_points(nodes: &[Point], tris: &[[u32; 3]], feature_angle: Option<f64>) -> Vec<bool> {
    let topo = EdgeTopology::build(tris);
    let mut locked = vec![false; nodes.len()];
    let normal = |t: u32| {
        let [a, b, c] = tris[t as usize].map(|v| nodes[v as usize]);
        cross(sub(b, a), sub(c, a))
    };
    let cos_feature = feature_angle.map(f64::cos);
    for (e, ends) in topo.edges.iter().enumerate() {
        let faces = topo.tris_of(e);
        let keep = match (faces, cos_feature) {
            ([_, _], None) => false,
            ([f, g], Some(cos)) => {
                let (n, m) = (normal(*f), normal(*g));
                dot(n, m) < cos * norm(n) * norm(m)
            }
            _ => true,
        };
        if keep {
            for &v in ends {
                locked[v as usize] = true;
            }
        }
    }
    locked
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::{box_surface, icosphere};
    use crate::remesh::size::Uniform;

    #[test]
    fn a_fine_input_gets_a_copy_and_a_coarse_one_does_not() {
        let fine = icosphere(1.0, 6); // 81,920 triangles, edges ≈ 0.017
        let copy = |nodes: &[Point], tris: &[[u32; 3]], delta: f64| {
            for_atlas(nodes, tris, &Uniform(delta), &Uniform(delta), None)
        };
        let copy_fine = copy(&fine.nodes, &fine.triangles, 0.2).unwrap();
        assert!(
            copy_fine.tris.len() * 5 < fine.triangles.len(),
            "{}",
            copy_fine.tris.len()
        );
        // at a size near the input's own edges nothing is worth copying
        assert!(copy(&fine.nodes, &fine.triangles, 0.02).is_none());
        let small = icosphere(1.0, 4);
        assert!(copy(&small.nodes, &small.triangles, 0.2).is_none());
    }

    #[test]
    fn the_two_sides_of_a_slot_a_voxel_wide_stay_apart() {
        // a slab with a slot 1.6 cells wide cut into it, by marching tetrahedra
        let (w, h) = (0.04, 0.025);
        let slab = |p: Point| {
            let outer = ((p[0].abs() - 1.0).max(p[1].abs() - 1.0)).max(p[2].abs() - 0.5);
            // slanted, so that its walls are staircases of the grid
            let across = (p[1] - 0.3 * p[0] - 0.2 * p[2]) / (1.0f64 + 0.09 + 0.04).sqrt();
            let slot = (across.abs() - w / 2.0).max(-0.5 - p[0]);
            outer.max(-slot)
        };
        let s = crate::mesh::shapes::implicit(slab, [-1.1; 3], [1.1, 1.1, 0.6], [88, 88, 34]);
        let s = crate::mesh::shapes::as_merged(&s);
        assert!(s.triangles.len() > COARSE_MIN_TRIANGLES);
        let copy = for_atlas(&s.nodes, &s.triangles, &Uniform(2.0), &Uniform(2.0), None).unwrap();
        assert!(
            copy.tris.len() * 3 < s.triangles.len(),
            "{} of {}",
            copy.tris.len(),
            s.triangles.len()
        );
        let topo = EdgeTopology::build(&copy.tris);
        let comps = crate::mesh::topology::component_topology(&copy.tris, &topo);
        assert_eq!(
            (comps.len(), comps[0].genus, comps[0].boundary_loops),
            (1, 0.0, 0)
        );
        let crossing = crate::mesh::intersect::crossing_pairs(&copy.points, &copy.tris, |_| false);
        assert!(
            crossing.is_empty(),
            "{} crossing pairs (h = {h})",
            crossing.len()
        );
    }

    #[test]
    fn feature_edges_are_kept_when_feature_lines_are_asked_for() {
        let (cube, _) = box_surface([0.0; 3], [1.0; 3], 60); // 43,200 triangles
        let delta = Uniform(0.3);
        let feature_angle = Some(40f64.to_radians());
        let copy = for_atlas(&cube.nodes, &cube.triangles, &delta, &delta, feature_angle).unwrap();
        let on_edge = |p: &Point| p.iter().filter(|&&x| x == 0.0 || x == 1.0).count() >= 2;
        let before = cube.nodes.iter().filter(|p| on_edge(p)).count();
        let after = copy.points.iter().filter(|p| on_edge(p)).count();
        assert_eq!(before, after, "every point of the cube's edges is kept");
        assert!(
            copy.tris.len() * 3 < cube.triangles.len(),
            "{}",
            copy.tris.len()
        );
    }
}
