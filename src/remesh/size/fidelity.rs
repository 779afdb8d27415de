//! How close the remeshed surface must keep to the input, and where it
//! does not: the Hausdorff target at a point (shared by the optimiser, the
//! worst-face repair, the hole filling and the remesh loop), and the input
//! points a finished mesh misses, with the size each asks for.
//!
//! Where δ is at most 1 % of the diagonal the target is δ/2; where δ is
//! larger, the mesh keeps to the input as it would at 1 % (half of it), but
//! never aims closer than δ/5 (`FIDELITY_CLOSEST`).
//!
//! Why measure the finished mesh: the size field is set before meshing,
//! from curvature and wall thickness measured at the scale of δ. A crevice
//! narrower than δ (between two folds of an intestine), a crest between
//! mesh nodes, or the corner of a voxel staircase is invisible at that
//! scale: the mesh bridges it, and the input stands off the mesh by most of
//! δ. Only the finished mesh shows where that happens. A point at distance
//! d > t = `FIDELITY_TOLERANCE` × the target asks for the size h·t/d at the nodes of
//! its input element (linear, not the chordal √: a crevice closes only once
//! the triangles are about as small as its width).
//!
//! One way only, input to mesh: at δ ≤ 1 % of the diagonal the other way
//! (faces standing off the input) stays within the target wherever the
//! optimiser has projected every node onto the input, and measuring it too
//! drives the size down where nothing is missed.

use rayon::prelude::*;

use crate::mesh::grid::cell_size;
use crate::mesh::vec3::{dist, Point};
use crate::remesh::kernel::project::SurfaceProjector;
use crate::remesh::params::{
    FIDELITY_CLOSEST, FIDELITY_DIAGONAL_FRACTION, FIDELITY_MAX_LATTICE, FIDELITY_TOLERANCE,
    SURELY_CLOSE_MARGIN,
};
use crate::remesh::size::SizeField;

/// The size whose fidelity the mesh keeps where δ is larger: 1 % of the
/// input's bounding-box diagonal (the Hausdorff target is half of it).
pub(crate) fn fidelity_size(nodes: &[Point]) -> f64 {
    FIDELITY_DIAGONAL_FRACTION * crate::mesh::weld::bbox_diagonal(nodes.iter())
}

/// The distance the input may stand off the mesh where δ is `delta`: the
/// Hausdorff target min(δ/2, half the fidelity size), not below `FIDELITY_CLOSEST` δ.
pub(crate) fn hausdorff_target(delta: f64, fidelity_size: f64) -> f64 {
    (0.5 * delta.min(fidelity_size)).max(FIDELITY_CLOSEST * delta)
}

/// For each input node, whether every point of every input triangle around
/// it lies within `tolerance` of the mesh `proj`, known from the node
/// alone. A point of a triangle lies within L/√3 of one of its corners (L
/// its longest edge), and the distance to the mesh grows no faster than
/// one moves; so a node within `SURELY_CLOSE_MARGIN` × `tolerance` − L/√3
/// of the mesh, L the longest edge around it, vouches for its triangles.
/// A triangle whose three corners vouch for it needs no lattice, and a node
/// that vouches is no miss: on an input much finer than the target this
/// leaves one query per node instead of one per lattice point.
pub(crate) fn surely_close(
    input: &[Point],
    input_tris: &[[u32; 3]],
    proj: &SurfaceProjector,
    tolerance: &(dyn Fn(Point) -> f64 + Sync),
) -> Vec<bool> {
    let mut reach = vec![0.0f64; input.len()];
    for t in input_tris {
        let [a, b, c] = t.map(|v| input[v as usize]);
        let l = dist(a, b).max(dist(b, c)).max(dist(c, a)) / 3f64.sqrt();
        for &v in t {
            reach[v as usize] = reach[v as usize].max(l);
        }
    }
    input
        .par_iter()
        .zip(reach.par_iter())
        .map(|(&p, &r)| {
            let radius = SURELY_CLOSE_MARGIN * tolerance(p) - r;
            radius > 0.0 && proj.within(p, radius)
        })
        .collect()
}

/// Input nodes the remeshed surface misses, and the worst miss.
#[derive(Debug, Clone, Default)]
pub struct FarInput {
    /// (input node, the size it asks for).
    pub wanted: Vec<(u32, f64)>,
    /// The largest distance over the Hausdorff target (> 1: missed).
    pub worst: f64,
}

/// Measure how far the input lies from the remeshed surface (`points`,
/// `tris`), at its nodes and on a lattice over each input triangle, its
/// points about the target apart (a crest between two input nodes is
/// missed between them). `used`: the size field the mesh was made with;
/// `requested`: δ before refinement;
/// `fidelity_size`: the size whose half no distance should exceed (1 % of
/// the diagonal). A miss asks for the smaller size at the nodes of the
/// input element it lies on.
pub fn far_input(
    input: &[Point],
    input_tris: &[[u32; 3]],
    used: &dyn SizeField,
    requested: &dyn SizeField,
    fidelity_size: f64,
    points: &[Point],
    tris: &[[u32; 3]],
) -> FarInput {
    if tris.is_empty() {
        return FarInput::default();
    }
    let proj = SurfaceProjector::new(points, tris, cell_size(points, tris, 0.0));
    // (d over the target, the size asked for) at p, or None when p is close
    let miss = |p: Point| {
        let target = hausdorff_target(requested.size(p), fidelity_size);
        let t = FIDELITY_TOLERANCE * target;
        // most points are close: a cheap yes/no first
        if proj.within(p, t) {
            return None;
        }
        let d = proj.project(p, None).distance;
        (d > t).then(|| (d / target, used.size(p) * t / d))
    };
    let tolerance =
        |p: Point| FIDELITY_TOLERANCE * hausdorff_target(requested.size(p), fidelity_size);
    let close = surely_close(input, input_tris, &proj, &tolerance);
    let at_nodes = input.par_iter().enumerate().filter_map(|(v, &p)| {
        if close[v] {
            return None;
        }
        miss(p).map(|(r, h)| (r, vec![(v as u32, h)]))
    });
    let between = input_tris.par_iter().filter_map(|t| {
        if t.iter().all(|&v| close[v as usize]) {
            return None;
        }
        let [a, b, c] = t.map(|v| input[v as usize]);
        let spacing = hausdorff_target(requested.size(a), fidelity_size);
        let mut worst: Option<(f64, Vec<(u32, f64)>)> = None;
        lattice(a, b, c, spacing, |p| {
            if let Some((r, h)) = miss(p) {
                let w = worst.get_or_insert_with(|| (0.0, Vec::new()));
                w.0 = w.0.max(r);
                w.1.extend(t.iter().map(|&v| (v, h)));
            }
        });
        worst
    });
    let misses: Vec<(f64, Vec<(u32, f64)>)> = at_nodes.chain(between).collect();
    FarInput {
        worst: misses.iter().map(|m| m.0).fold(0.0, f64::max),
        wanted: misses.into_iter().flat_map(|m| m.1).collect(),
    }
}

/// Visit points of the input triangle (a, b, c) about `spacing` apart: its
/// centroid and a lattice of k steps per edge (2 ≤ k ≤ `FIDELITY_MAX_LATTICE`, so at
/// least the edge midpoints), not its corners (those are the input's nodes,
/// measured apart). A large input triangle has room for a crest.
pub(crate) fn lattice(a: Point, b: Point, c: Point, spacing: f64, mut visit: impl FnMut(Point)) {
    let longest = dist(a, b).max(dist(b, c)).max(dist(c, a));
    let k = ((longest / spacing).ceil() as usize).clamp(2, FIDELITY_MAX_LATTICE);
    visit([0, 1, 2].map(|i| (a[i] + b[i] + c[i]) / 3.0));
    for i in 0..=k {
        for j in 0..=k - i {
            if i == k || j == k || i + j == 0 {
                continue;
            }
            let (u, w) = (i as f64 / k as f64, j as f64 / k as f64);
            visit([0, 1, 2].map(|x| a[x] + u * (b[x] - a[x]) + w * (c[x] - a[x])));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::remesh::size::Uniform;
    use crate::remesh::surface::{remesh_surface, RemeshOptions, Remeshed};

    /// A groove 0.35 deep and about 2.4 σ wide: at σ ≤ 0.05, narrower than
    /// δ = 0.4 by far, so a mesh at δ bridges it. (At σ = 0.07 the mesh now
    /// follows the groove by itself: no flip may bridge it.)
    fn grooved_sphere(sigma: f64) -> shapes::Shape {
        shapes::grooved_sphere(0.35, sigma)
    }

    /// Remeshed without the optimiser's last insertions, which would
    /// follow the groove by themselves (`insertion_alone_follows_the_groove`).
    fn remesh_shape(s: &shapes::Shape, f: &dyn SizeField) -> Remeshed {
        let opts = RemeshOptions {
            fidelity_insert: false,
            ..RemeshOptions::default()
        };
        remesh_surface(&s.nodes, &s.triangles, f, &opts, &|_| {}).unwrap()
    }

    /// (triangles vouched for, lattice points beyond `tolerance`) of `input`
    /// against `mesh`; panics where a vouched triangle has a point beyond.
    fn vouching(input: &shapes::Shape, mesh: &shapes::Shape, tolerance: f64) -> (usize, usize) {
        let proj = SurfaceProjector::new(&mesh.nodes, &mesh.triangles, 0.2);
        let close = surely_close(&input.nodes, &input.triangles, &proj, &|_| tolerance);
        let (mut vouched, mut beyond) = (0, 0);
        for t in &input.triangles {
            let [a, b, c] = t.map(|v| input.nodes[v as usize]);
            let all = t.iter().all(|&v| close[v as usize]);
            vouched += all as usize;
            let k = 6;
            for i in 0..=k {
                for j in 0..=k - i {
                    let (u, w) = (i as f64 / k as f64, j as f64 / k as f64);
                    let p = [0, 1, 2].map(|x| a[x] + u * (b[x] - a[x]) + w * (c[x] - a[x]));
                    let d = proj.project(p, None).distance;
                    assert!(!all || d <= tolerance, "{d} at {p:?}");
                    beyond += (d > tolerance) as usize;
                }
            }
        }
        (vouched, beyond)
    }

    /// A fine sphere (edges ≈ 0.033) against a coarse one (its flat faces
    /// stand up to about 0.065 inside): triangles whose corners vouch for
    /// them have no point beyond the tolerance 0.06, though some of the
    /// input has. A coarse sphere against a fine one: its corners lie on
    /// the mesh but its faces' middles lie more than 0.008 off, so no
    /// corner may vouch for a face at that tolerance.
    #[test]
    fn a_triangle_whose_corners_vouch_has_no_point_beyond_the_tolerance() {
        let (fine, coarse) = (shapes::icosphere(1.0, 5), shapes::icosphere(1.0, 1));
        let (vouched, beyond) = vouching(&fine, &coarse, 0.06);
        assert!(
            beyond > 0 && vouched > fine.triangles.len() / 10,
            "{vouched} {beyond}"
        );
        let (fine, coarse) = (shapes::icosphere(1.0, 5), shapes::icosphere(1.0, 2));
        let (_, beyond) = vouching(&coarse, &fine, 0.008);
        assert!(beyond > 0, "the coarse faces' middles must lie beyond");
    }

    #[test]
    fn insertion_alone_follows_the_groove() {
        let s = grooved_sphere(0.03);
        let delta = Uniform(0.4);
        let with = remesh_surface(
            &s.nodes,
            &s.triangles,
            &delta,
            &RemeshOptions::default(),
            &|_| {},
        )
        .unwrap();
        let without = remesh_shape(&s, &delta);
        let miss = |m: &Remeshed| {
            far_input(
                &s.nodes,
                &s.triangles,
                &delta,
                &delta,
                f64::INFINITY,
                &m.points,
                &m.tris,
            )
            .worst
        };
        let (before, after) = (miss(&without), miss(&with));
        assert!(before > 1.0, "the mesh follows the groove anyway: {before}");
        assert!(after <= 1.0, "still {after} x the target");
        let kmin = crate::mesh::quality::triangle_kappas(&with.points, &with.tris)
            .into_iter()
            .fold(1.0, f64::min);
        assert!(kmin >= 0.65, "kappa min {kmin}");
    }

    #[test]
    fn a_crest_between_input_nodes_is_found_on_the_lattice() {
        // a quad with one corner raised by 1: the input folds along the
        // diagonal 0-2, the mesh along 1-3; every input node is on the mesh
        // but the input's crest (0.5, 0.5, 0.5) stands above the mesh's valley
        let quad = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 0.0],
        ];
        let input_tris = [[0, 1, 2], [0, 2, 3]];
        let mesh_tris = [[0, 1, 3], [1, 2, 3]];
        let delta = Uniform(0.5);
        // target δ/2 = 0.25
        let nodes_only = far_input(&quad, &[], &delta, &delta, 1.0, &quad, &mesh_tris);
        assert!(nodes_only.wanted.is_empty());
        let r = far_input(&quad, &input_tris, &delta, &delta, 1.0, &quad, &mesh_tris);
        assert!(r.worst > 1.0, "{r:?}");
        // the sizes are asked at the nodes of the input triangles the misses lie on
        let asked: std::collections::BTreeSet<u32> = r.wanted.iter().map(|w| w.0).collect();
        assert!(asked.contains(&0) && asked.contains(&2), "{asked:?}");
    }

    #[test]
    fn a_node_off_the_mesh_asks_for_a_size_in_proportion_to_its_miss() {
        // the mesh: a unit square in z = 0; input nodes 0.3, 0 and 0.05
        // above it (only the input's nodes are measured)
        let input = [[0.5, 0.5, 0.3], [0.0, 0.0, 0.0], [0.2, 0.2, 0.05]];
        let square = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let tris = [[0, 1, 2], [0, 2, 3]];
        let delta = Uniform(1.0);
        // target 0.5 × min(1, 1) = 0.5, tolerance 0.4: all three are within
        let r = far_input(&input, &[], &delta, &delta, 1.0, &square, &tris);
        assert!(r.wanted.is_empty(), "{r:?}");
        assert_eq!(r.worst, 0.0);
        // at a fidelity size of 0.5 the target is 0.25 and the tolerance
        // 0.2: the first is 1.2× the target and asks for 2/3 of the size
        let r = far_input(&input, &[], &delta, &delta, 0.5, &square, &tris);
        assert_eq!(r.wanted.len(), 1, "{r:?}");
        let (v, h) = r.wanted[0];
        assert_eq!(v, 0);
        assert!((r.worst - 1.2).abs() < 1e-9, "{}", r.worst);
        assert!((h - 2.0 / 3.0).abs() < 1e-9, "{h}");
        // a smaller fidelity size does not take the target below δ/5
        let r = far_input(&input, &[], &delta, &delta, 0.01, &square, &tris);
        assert!((r.worst - 1.5).abs() < 1e-9, "{}", r.worst);
    }
}
