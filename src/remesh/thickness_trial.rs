//! Whether a compound needs the thickness bound of its size field
//! (`Mesh.RemeshThicknessFactor`, `adapted_size.rs`): the verdict on a mesh
//! made without it.
//!
//! Why a trial: the bound shrinks the triangles on every wall thinner than
//! δ. Some compounds need it: the large intestine's thin flap is bridged
//! without it. The tooth does not: bounded, only 81 % of its edges lie
//! within [0.7 δ, 1.4 δ] (the issue asks for 90 %) and its tetrahedra get
//! slivers under 5°; unbounded, 100 % do, with the same genus and within the Hausdorff target. Their
//! walls cannot be told apart by thickness (the liver's flaps 0.4–0.6 δ, the
//! tooth's plates 0.5–1 δ), only by what the mesh without the bound does.
//! So where some wall is thinner than δ, the compound is meshed without the
//! bound first, and the bound applies only if that mesh changes the genus,
//! the components or the boundary loops, or misses the input by more than
//! the Hausdorff target.
//!
//! As first meshed, with no fidelity pass: where a mesh without the bound
//! misses, it has bridged a thin wall, and the passes then follow the wall
//! to a knife edge. The large intestine at δ = 1 %: unbounded, two passes
//! reach the target (0.44 % of the diagonal) with a 15° wedge, κ min 0.668
//! and tetrahedra down to γ 0.147 in its thin flap; bounded, two passes
//! reach it (0.46 %) with κ min 0.700 and γ 0.331.
//!
//! Input: the input triangles, the first mesh without the bound, and how to
//! measure it (`fidelity_refine::refine` with no pass). Output: the mesh to
//! keep, or why the bound is needed.

use super::fidelity_refine::Refined;
use super::surface::Remeshed;
use crate::diag::Result;
use crate::mesh::topology::{component_topology, EdgeTopology};

/// What became of the thickness bound, for the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThicknessCap {
    /// No wall thinner than the size (or no bound asked for).
    NoThinWall,
    /// The mesh without it kept the topology and the fidelity.
    NotNeeded,
    /// The mesh was made with it.
    Applied,
}

impl ThicknessCap {
    pub fn as_str(self) -> &'static str {
        match self {
            ThicknessCap::NoThinWall => "no thin wall",
            ThicknessCap::NotNeeded => "not needed",
            ThicknessCap::Applied => "applied",
        }
    }
}

/// Judge the mesh `first`, made from `input` without the thickness bound:
/// if it keeps the input's topology, `refine` it (measure it, or run
/// fidelity passes on it, returning the mesh kept and the seconds taken)
/// and judge again, with its distance to the input. Ok: the refined mesh,
/// to keep; Err: what it got wrong, in words ("the mesh …").
#[allow(clippy::type_complexity)]
pub fn judge(
    input: &[[u32; 3]],
    first: Remeshed,
    refine: impl FnOnce(Remeshed) -> Result<(Refined, f64)>,
) -> Result<std::result::Result<(Refined, f64), String>> {
    // the input's, once (the liver: 442,718 triangles)
    let wanted = signature(input);
    if signature(&first.tris) != wanted {
        return Ok(Err(
            "changes the input's genus, components or boundary loops".into(),
        ));
    }
    let (refined, seconds) = refine(first)?;
    Ok(match refined.worst {
        _ if signature(&refined.mesh.tris) != wanted => {
            Err("changes the input's genus, components or boundary loops once refined".into())
        }
        Some(w) if w <= 1.0 => Ok((refined, seconds)),
        Some(w) => Err(format!(
            "misses the input by up to {w:.2} x the Hausdorff target"
        )),
        None => Err("could not be measured against the input".into()),
    })
}

/// (components, genus, boundary loops) of a triangulation: two meshes of
/// the same surface have the same.
fn signature(tris: &[[u32; 3]]) -> (usize, f64, usize) {
    let comps = component_topology(tris, &EdgeTopology::build(tris));
    let genus: f64 = comps.iter().map(|c| c.genus).sum();
    let loops: usize = comps.iter().map(|c| c.boundary_loops).sum();
    (comps.len(), genus, loops)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::remesh::surface::RemeshReport;

    fn mesh_of(s: &shapes::Shape) -> Remeshed {
        Remeshed {
            points: s.nodes.clone(),
            tris: s.triangles.clone(),
            origin: vec![0; s.triangles.len()],
            report: RemeshReport::default(),
        }
    }

    fn refined(s: &shapes::Shape, worst: Option<f64>) -> (Refined, f64) {
        let mesh = mesh_of(s);
        (
            Refined {
                mesh,
                passes: 1,
                worst,
            },
            0.5,
        )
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
        let n = sphere.nodes.len() as u32;
        let mut two = sphere.triangles.clone();
        two.extend(sphere.triangles.iter().map(|t| t.map(|v| v + n)));
        assert_ne!(signature(&sphere.triangles), signature(&two));
    }

    #[test]
    fn a_lost_tunnel_needs_the_bound_and_is_not_refined() {
        let torus = shapes::torus(2.0, 0.5, 16, 8);
        let sphere = shapes::icosphere(1.0, 2);
        let verdict = judge(&torus.triangles, mesh_of(&sphere), |_| {
            panic!("a mesh that lost the tunnel is not refined")
        })
        .unwrap();
        assert!(verdict.err().expect("not kept").contains("genus"));
    }

    #[test]
    fn the_refined_mesh_is_kept_only_within_the_target_and_the_topology() {
        let torus = shapes::torus(2.0, 0.5, 16, 8);
        let sphere = shapes::icosphere(1.0, 2);
        let first = || mesh_of(&torus);
        // within the target: kept, with the refined mesh and its seconds
        let (kept, seconds) = judge(&torus.triangles, first(), |_| {
            Ok(refined(&torus, Some(0.9)))
        })
        .unwrap()
        .unwrap();
        assert_eq!((kept.passes, kept.worst, seconds), (1, Some(0.9), 0.5));
        // beyond it, unmeasured, or refined into another topology: not kept
        let why = judge(&torus.triangles, first(), |_| {
            Ok(refined(&torus, Some(1.2)))
        })
        .unwrap()
        .err()
        .expect("not kept");
        assert!(why.contains("1.20 x the Hausdorff target"), "{why}");
        assert!(
            judge(&torus.triangles, first(), |_| Ok(refined(&torus, None)))
                .unwrap()
                .is_err()
        );
        let why = judge(&torus.triangles, first(), |_| {
            Ok(refined(&sphere, Some(0.5)))
        })
        .unwrap()
        .err()
        .expect("not kept");
        assert!(why.contains("once refined"), "{why}");
    }
}
