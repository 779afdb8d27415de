//! The judge of one finished mesh of a compound: what it got wrong against
//! the input, and where.
//!
//! A mesh is good when it keeps the input's genus, components and boundary
//! loops, crosses itself nowhere, keeps the input within the Hausdorff
//! target (`fidelity::far_input`) and folds at no wedge sharper than
//! `WEDGE_FLOOR_DEG`: a finer mesh can follow a thin flap of the input to a
//! razor edge, which TetGen can fill only with a sliver. Not higher: a
//! groove of the input narrower than δ is followed with wedges near 20°.
//!
//! Meshes are ranked (`Verdict::rank`) so that the loop keeps the best it
//! made: first the topology, then the faces that cross, then a knife edge,
//! then κ below `RANK_KAPPA_FLOOR`, then how far the input is missed.
//!
//! Input: the input triangulation (its signature taken once), the size
//! field the mesh was made with, the mesh. Output: a `Verdict`.

use crate::mesh::topology::{component_topology, EdgeTopology};
use crate::mesh::vec3::{cross, sub, Point};
use crate::remesh::kernel::edit_mesh::normal_cos;
use crate::remesh::params::{RANK_KAPPA_FLOOR, WEDGE_FLOOR_DEG};
use crate::remesh::size::fidelity::{far_input, FarInput};
use crate::remesh::size::SizeField;
use crate::remesh::surface::Remeshed;

/// (components, genus, boundary loops) of a triangulation: two meshes of
/// the same surface have the same.
pub(crate) type Signature = (usize, f64, usize);

/// The signature of `tris`.
pub(crate) fn signature(tris: &[[u32; 3]]) -> Signature {
    signature_of(tris, &EdgeTopology::build(tris))
}

/// The signature of `tris`, whose edges `topo` are.
fn signature_of(tris: &[[u32; 3]], topo: &EdgeTopology) -> Signature {
    let comps = component_topology(tris, topo);
    let genus: f64 = comps.iter().map(|c| c.genus).sum();
    let loops: usize = comps.iter().map(|c| c.boundary_loops).sum();
    (comps.len(), genus, loops)
}

/// The input a compound is meshed from, as the judge needs it.
pub(crate) struct Input<'a> {
    pub nodes: &'a [Point],
    pub tris: &'a [[u32; 3]],
    /// δ as asked, before any refinement: the Hausdorff target's δ.
    pub requested: &'a dyn SizeField,
    /// The size whose half no distance should exceed (1 % of the diagonal).
    pub fidelity_size: f64,
    pub signature: Signature,
}

/// What the judge found on one mesh.
#[derive(Debug, Clone)]
pub(crate) struct Verdict {
    /// The mesh has the input's genus, components and boundary loops.
    pub topology_kept: bool,
    /// Centroids of its faces that cross another.
    pub crossing_at: Vec<Point>,
    /// The largest distance of the input over the Hausdorff target (> 1:
    /// missed); None where it was not measured (the size cannot go down).
    pub worst_miss: Option<f64>,
    /// The input nodes it misses and the size each asks for.
    pub far: FarInput,
    /// Midpoints of edges folded sharper than `WEDGE_FLOOR_DEG`, with the angle.
    pub sharp_wedges: Vec<(Point, f64)>,
    pub kappa_min: f64,
}

impl Verdict {
    /// Judge `mesh`, made with `used`; the input's distance is measured only
    /// when `measure` (where the size can still go down).
    pub(crate) fn of(input: &Input, used: &dyn SizeField, mesh: &Remeshed, measure: bool) -> Self {
        let far = if measure {
            far_input(
                input.nodes,
                input.tris,
                used,
                input.requested,
                input.fidelity_size,
                &mesh.points,
                &mesh.tris,
            )
        } else {
            FarInput::default()
        };
        let topo = EdgeTopology::build(&mesh.tris);
        Verdict {
            topology_kept: signature_of(&mesh.tris, &topo) == input.signature,
            crossing_at: mesh.report.crossing_at.clone(),
            worst_miss: measure.then_some(far.worst),
            far,
            sharp_wedges: sharp_wedges(mesh, &topo),
            kappa_min: crate::mesh::quality::triangle_kappas(&mesh.points, &mesh.tris)
                .into_iter()
                .fold(1.0, f64::min),
        }
    }

    /// Nothing to correct.
    pub(crate) fn ok(&self) -> bool {
        self.topology_kept
            && self.crossing_at.is_empty()
            && self.worst_miss.is_none_or(|w| w <= 1.0)
            && self.sharp_wedges.is_empty()
    }

    /// Where it failed, when that can be told: the crossing faces, the
    /// folded edges and the input nodes it misses (`nodes` the input's).
    /// Nowhere when it changed the topology: no place says where a tunnel
    /// was lost.
    pub(crate) fn places(&self, nodes: &[Point]) -> Vec<Point> {
        if !self.topology_kept {
            return Vec::new();
        }
        let missed = self.far.wanted.iter().map(|&(v, _)| nodes[v as usize]);
        let folded = self.sharp_wedges.iter().map(|&(p, _)| p);
        self.crossing_at
            .iter()
            .copied()
            .chain(folded)
            .chain(missed)
            .collect()
    }

    /// A key that orders meshes best first: topology, crossings, a knife
    /// edge, κ under `RANK_KAPPA_FLOOR`, then the miss (within the target all
    /// tie).
    pub(crate) fn rank(&self) -> (bool, usize, bool, bool, f64) {
        (
            !self.topology_kept,
            self.crossing_at.len(),
            !self.sharp_wedges.is_empty(),
            self.kappa_min < RANK_KAPPA_FLOOR,
            self.worst_miss.unwrap_or(0.0).max(1.0),
        )
    }

    /// How broken the mesh is, worst first: a changed topology, then the
    /// faces that cross. A correction that makes it more broken is undone.
    pub(crate) fn broken(&self) -> (bool, usize) {
        (!self.topology_kept, self.crossing_at.len())
    }

    /// Whether a mesh judged `self` is better than one judged `other`.
    pub(crate) fn better_than(&self, other: &Verdict) -> bool {
        self.rank().partial_cmp(&other.rank()) == Some(std::cmp::Ordering::Less)
    }

    /// In words, for the log: "keeps the topology, …".
    pub(crate) fn describe(&self) -> String {
        let mut parts = Vec::new();
        if !self.topology_kept {
            parts.push("changes the input's genus, components or boundary loops".to_string());
        }
        if !self.crossing_at.is_empty() {
            parts.push(format!(
                "crosses itself at {} face(s)",
                self.crossing_at.len()
            ));
        }
        if let Some(w) = self.worst_miss.filter(|&w| w > 1.0) {
            parts.push(format!(
                "misses the input by up to {w:.2} x the Hausdorff target"
            ));
        }
        if let Some(a) = self.sharp_wedges.iter().map(|&(_, a)| a).reduce(f64::min) {
            parts.push(format!(
                "folds at {} edge(s) to a wedge sharper than {WEDGE_FLOOR_DEG} deg (the sharpest {a:.1} deg)",
                self.sharp_wedges.len()
            ));
        }
        if parts.is_empty() {
            parts.push(match self.worst_miss {
                Some(_) => "keeps the topology, crosses nowhere, keeps the input within the Hausdorff target",
                None => "keeps the topology and crosses nowhere",
            }.to_string());
        }
        format!("{}; kappa min {:.3}", parts.join(", "), self.kappa_min)
    }
}

/// The midpoints of the edges of m whose faces meet at a wedge sharper than
/// `WEDGE_FLOOR_DEG`, with its angle (degrees).
fn sharp_wedges(m: &Remeshed, topo: &EdgeTopology) -> Vec<(Point, f64)> {
    wedges_deg(m, topo)
        .filter(|&(_, w)| w < WEDGE_FLOOR_DEG)
        .collect()
}

/// Every interior edge's midpoint and the wedge (degrees) its faces make:
/// 180 where they are coplanar, 0 where one folds back onto the other.
fn wedges_deg<'a>(
    m: &'a Remeshed,
    topo: &'a EdgeTopology,
) -> impl Iterator<Item = (Point, f64)> + 'a {
    let normal = |t: u32| {
        let [a, b, c] = m.tris[t as usize].map(|v| m.points[v as usize]);
        cross(sub(b, a), sub(c, a))
    };
    (0..topo.edges.len()).filter_map(move |e| match topo.tris_of(e) {
        &[s, t] => {
            let cos = normal_cos(normal(s), normal(t)).clamp(-1.0, 1.0);
            let [a, b] = topo.edges[e].map(|v| m.points[v as usize]);
            let mid = [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]));
            Some((mid, 180.0 - cos.acos().to_degrees()))
        }
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::remesh::size::Uniform;
    use crate::remesh::surface::RemeshReport;

    pub(crate) fn mesh_of(s: &shapes::Shape) -> Remeshed {
        Remeshed {
            points: s.nodes.clone(),
            tris: s.triangles.clone(),
            origin: vec![0; s.triangles.len()],
            report: RemeshReport::default(),
            locked: Vec::new(),
            fixed_edges: Vec::new(),
        }
    }

    fn input_of<'a>(s: &'a shapes::Shape, delta: &'a Uniform) -> Input<'a> {
        Input {
            nodes: &s.nodes,
            tris: &s.triangles,
            requested: delta,
            fidelity_size: f64::INFINITY,
            signature: signature(&s.triangles),
        }
    }

    /// Two faces on the edge (0,0,0)-(1,0,0): the first in z = 0 with its
    /// apex at y = 1, the second with its apex at `apex`.
    fn hinge(apex: Point) -> Remeshed {
        Remeshed {
            points: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0], apex],
            tris: vec![[0, 1, 2], [1, 0, 3]],
            origin: vec![0, 0],
            report: Default::default(),
            locked: Vec::new(),
            fixed_edges: Vec::new(),
        }
    }

    #[test]
    fn topology_compares_genus_components_and_loops() {
        let sphere = shapes::icosphere(1.0, 2);
        let other_sphere = shapes::uv_sphere(2.0, 8, 12);
        let torus = shapes::torus(2.0, 0.5, 16, 8);
        let disk = shapes::square_grid(1.0, 4);
        assert_eq!(
            signature(&sphere.triangles),
            signature(&other_sphere.triangles)
        );
        assert_ne!(signature(&sphere.triangles), signature(&torus.triangles));
        assert_ne!(signature(&sphere.triangles), signature(&disk.triangles));
        // two spheres are two components
        let two = shapes::union(&sphere, &sphere).triangles;
        assert_eq!(signature(&two), (2, 0.0, 0));
        assert_ne!(signature(&sphere.triangles), signature(&two));
    }

    #[test]
    fn the_sharpest_wedge_is_measured_between_faces_on_an_edge() {
        let sharpest = |m: &Remeshed| {
            wedges_deg(m, &EdgeTopology::build(&m.tris))
                .map(|(_, w)| w)
                .fold(180.0, f64::min)
        };
        let flat = sharpest(&hinge([0.5, -1.0, 0.0]));
        let square = sharpest(&hinge([0.5, 0.0, 1.0]));
        // folded back to 10° above the first face
        let a = 10f64.to_radians();
        let razor = sharpest(&hinge([0.5, a.cos(), a.sin()]));
        assert!((flat - 180.0).abs() < 1e-9, "{flat}");
        assert!((square - 90.0).abs() < 1e-9, "{square}");
        assert!((razor - 10.0).abs() < 1e-9, "{razor}");
    }

    #[test]
    fn a_lost_tunnel_fails_nowhere_in_particular() {
        let torus = shapes::torus(2.0, 0.5, 16, 8);
        let sphere = shapes::icosphere(1.0, 2);
        let delta = Uniform(0.5);
        let v = Verdict::of(&input_of(&torus, &delta), &delta, &mesh_of(&sphere), false);
        assert!(!v.ok() && !v.topology_kept);
        assert!(v.describe().contains("genus"), "{}", v.describe());
        assert!(v.places(&torus.nodes).is_empty());
        // the torus itself is a good mesh of the torus
        let same = Verdict::of(&input_of(&torus, &delta), &delta, &mesh_of(&torus), true);
        assert!(same.ok(), "{}", same.describe());
        assert!(same.better_than(&v) && !v.better_than(&same));
    }

    #[test]
    fn crossings_and_knife_edges_fail_where_they_are() {
        let torus = shapes::torus(2.0, 0.5, 16, 8);
        let delta = Uniform(0.5);
        let input = input_of(&torus, &delta);
        let mut crossing = mesh_of(&torus);
        crossing.report.crossing_at = vec![[1.0, 2.0, 3.0]; 8];
        let v = Verdict::of(&input, &delta, &crossing, false);
        assert!(!v.ok());
        assert!(v.describe().contains("crosses itself at 8 face(s)"));
        assert_eq!(v.places(&torus.nodes), vec![[1.0, 2.0, 3.0]; 8]);
        // a 3° fold on an open pair of faces: its own input
        let a = 3f64.to_radians();
        let razor = hinge([0.5, a.cos(), a.sin()]);
        let razor_input = Input {
            nodes: &razor.points,
            tris: &razor.tris,
            requested: &delta,
            fidelity_size: f64::INFINITY,
            signature: signature(&razor.tris),
        };
        let w = Verdict::of(&razor_input, &delta, &razor, true);
        assert!(!w.ok());
        assert!(
            w.describe().contains("wedge sharper than 10 deg"),
            "{}",
            w.describe()
        );
        assert_eq!(w.places(&razor.points), vec![[0.5, 0.0, 0.0]]);
        // fewer crossings rank first, whatever else
        assert!(w.better_than(&v));
    }

    #[test]
    fn a_mesh_that_stands_off_the_input_misses_it_at_its_nodes() {
        let sphere = shapes::icosphere(1.0, 3);
        let delta = Uniform(0.2);
        let input = input_of(&sphere, &delta);
        // the same sphere blown up by 0.3: 3 × the target δ/2 = 0.1
        let mut blown = mesh_of(&sphere);
        for p in &mut blown.points {
            *p = p.map(|x| 1.3 * x);
        }
        let v = Verdict::of(&input, &delta, &blown, true);
        let w = v.worst_miss.unwrap();
        assert!((w - 3.0).abs() < 0.05, "{w}");
        assert!(!v.ok() && v.describe().contains("misses the input"));
        assert_eq!(v.places(&sphere.nodes).len(), v.far.wanted.len());
        // a smaller blow-up misses less and ranks better
        let mut less = mesh_of(&sphere);
        for p in &mut less.points {
            *p = p.map(|x| 1.15 * x);
        }
        assert!(Verdict::of(&input, &delta, &less, true).better_than(&v));
    }
}
