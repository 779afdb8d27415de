//! Whether a compound needs the thickness bound of its size field
//! (`Mesh.RemeshThicknessFactor`, `adapted_size.rs`): the verdict on a mesh
//! made without it.
//!
//! Why a trial: the bound shrinks the triangles on every wall thinner than
//! δ. Some compounds need it: the large intestine's thin flap is bridged
//! without it. The tooth does not: bounded, only 81 % of its edges lie
//! within [0.7 δ, 1.4 δ] (the issue asks for 90 %) and its tetrahedra get
//! slivers under 5°; unbounded, 100 % do, with the same genus and within
//! the Hausdorff target. Their walls cannot be told apart by thickness (the
//! liver's flaps 0.4–0.6 δ, the tooth's plates 0.5–1 δ), only by what the
//! mesh without the bound does. So where some wall is thinner than δ, the
//! compound is meshed without the bound first, and the bound applies only
//! if that mesh changes the genus, the components or the boundary loops,
//! crosses itself, misses the input by more than the Hausdorff target, or
//! folds to a wedge sharper than `WEDGE_FLOOR_DEG` (the liver at δ = 1 %:
//! 2.8° in a slot one voxel wide, and a tetrahedron of γ 0.037 there).
//!
//! Where the mesh says where it failed (the faces that cross, the input
//! nodes it misses, the folded edges), the bound is tried first on the thin
//! walls there only (`AdaptedSize::thin_walls_near`: the connected thin
//! nodes within δ), and on every wall only if that mesh fails too. The
//! liver at δ = 1 % folds in a slot one voxel wide and is bounded on the 5
//! nodes there; with a chordal error of 0.25 δ (and the normals averaged as
//! at 4ebc225) it crossed itself at 8 faces on one wall: bounded on the 5
//! nodes there, it kept 97 % of its edges within [0.7 δ, 1.4 δ], where the
//! bound everywhere (1,328 nodes) left 84 %.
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

use super::adapted_size::AdaptedSize;
use super::fidelity_refine::{sharp_wedges, Refined, WEDGE_FLOOR_DEG};
use super::surface::Remeshed;
use crate::diag::Result;
use crate::mesh::topology::{component_topology, EdgeTopology};
use crate::mesh::vec3::Point;

/// What became of the thickness bound, for the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThicknessCap {
    /// No wall thinner than the size (or no bound asked for).
    NoThinWall,
    /// The mesh without it kept the topology and the fidelity.
    NotNeeded,
    /// The mesh was made with it on the walls where the mesh without it
    /// crossed itself or missed the input only (that many input nodes).
    OnWalls(usize),
    /// The mesh was made with it.
    Applied,
    /// Made with it everywhere, the mesh crossed itself where the mesh
    /// without it (then refined) did not, or at fewer faces: that one was kept.
    Withdrawn,
}

/// The walls bounded after a failure are those that come within this × δ
/// of where the mesh failed.
pub const WALL_REACH: f64 = 1.0;

impl ThicknessCap {
    pub fn as_str(self) -> &'static str {
        match self {
            ThicknessCap::NoThinWall => "no thin wall",
            ThicknessCap::NotNeeded => "not needed",
            ThicknessCap::OnWalls(_) => "applied on some walls",
            ThicknessCap::Applied => "applied",
            ThicknessCap::Withdrawn => "withdrawn: the bounded mesh crossed itself",
        }
    }
}

/// Why the mesh without the bound was not kept, and where, when that can be
/// told: the crossing faces, the input nodes it misses or its folded edges
/// (nowhere when it changed the topology).
pub struct Failure {
    /// In words: "the mesh …".
    pub why: String,
    pub at: Vec<Point>,
    /// The mesh, when it kept the input's topology and crossed itself
    /// nowhere (it missed the input or folded to a knife edge): fidelity
    /// passes may still make a usable mesh of it, as of one that crosses
    /// they cannot. None for the others.
    pub sound: Option<Box<Remeshed>>,
}

impl std::fmt::Debug for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Failure")
            .field("why", &self.why)
            .field("at", &self.at)
            .field("sound", &self.sound.is_some())
            .finish()
    }
}

/// Judge the mesh `first`, made from the input (`nodes`, `input`) without
/// the thickness bound: if it keeps the input's topology and does not cross
/// itself, `refine` it (measure it, or run fidelity passes on it, returning
/// the mesh kept and the seconds taken) and judge again, with its distance
/// to the input and its sharpest wedge. Ok: the refined mesh, to keep; Err:
/// what it got wrong.
pub fn judge(
    nodes: &[Point],
    input: &[[u32; 3]],
    first: Remeshed,
    refine: impl FnOnce(Remeshed) -> Result<(Refined, f64)>,
) -> Result<std::result::Result<(Refined, f64), Failure>> {
    let fail = |why: String, at: Vec<Point>, sound: Option<Box<Remeshed>>| {
        Ok(Err(Failure { why, at, sound }))
    };
    // the input's, once (the liver: 442,718 triangles)
    let wanted = signature(input);
    if signature(&first.tris) != wanted {
        return fail(
            "changes the input's genus, components or boundary loops".into(),
            Vec::new(),
            None,
        );
    }
    if first.report.crossing_faces() > 0 {
        let at = first.report.crossing_at.clone();
        return fail(
            format!(
                "crosses itself at {} face(s)",
                first.report.crossing_faces()
            ),
            at,
            None,
        );
    }
    let (refined, seconds) = refine(first)?;
    match refined.worst {
        _ if signature(&refined.mesh.tris) != wanted => fail(
            "changes the input's genus, components or boundary loops once refined".into(),
            Vec::new(),
            None,
        ),
        Some(w) if w <= 1.0 => {
            let sharp = sharp_wedges(&refined.mesh);
            match sharp.iter().map(|&(_, a)| a).reduce(f64::min) {
                None => Ok(Ok((refined, seconds))),
                Some(a) => fail(
                    format!(
                        "folds at {} edge(s) to a wedge sharper than {WEDGE_FLOOR_DEG} deg (the sharpest {a:.1} deg), which no tetrahedron can fill well",
                        sharp.len()
                    ),
                    sharp.into_iter().map(|(p, _)| p).collect(),
                    Some(Box::new(refined.mesh)),
                ),
            }
        }
        Some(w) => fail(
            format!("misses the input by up to {w:.2} x the Hausdorff target"),
            refined.missed.iter().map(|&v| nodes[v as usize]).collect(),
            Some(Box::new(refined.mesh)),
        ),
        None => fail(
            "could not be measured against the input".into(),
            Vec::new(),
            None,
        ),
    }
}

/// What the trial decided.
pub struct Decision {
    /// The mesh to keep; None: remesh with the bound everywhere.
    pub kept: Option<(Refined, f64)>,
    pub cap: ThicknessCap,
    /// Wall time of the meshes made and not kept.
    pub seconds_lost: f64,
    /// With `kept` None: the mesh without the bound, as first meshed, when
    /// it failed soundly (`Failure::sound`): the fallback if the mesh with
    /// the bound everywhere crosses itself.
    pub plain: Option<Box<Remeshed>>,
}

/// The whole trial: a mesh with `plain` (the size without the bound); if it
/// fails where it can say, again with the bound from `capped` on the thin
/// walls there (`plain` then keeps it); the bound everywhere (`kept` None)
/// if that fails too, or if the first failed nowhere in particular, on no
/// thin wall, or on all of them. `trial` meshes with a field and judges the
/// mesh (`judge`); `say` hears the verdicts in words, `progress` the stages.
pub fn decide(
    plain: &mut AdaptedSize,
    capped: &AdaptedSize,
    trial: impl Fn(&mut AdaptedSize) -> Result<std::result::Result<(Refined, f64), Failure>>,
    say: &dyn Fn(&str),
    progress: &dyn Fn(&str),
) -> Result<Decision> {
    let thin = capped.thickness_capped();
    let clock = std::time::Instant::now();
    progress("the mesh size without the thickness bound");
    let first = match trial(plain)? {
        Ok(k) => {
            say(&format!("{thin} input node(s) lie on walls thinner than the size; the mesh without the thickness bound keeps the input's genus and boundary loops, does not cross itself, and the input stays within the Hausdorff target of it: the bound is not needed"));
            return Ok(Decision {
                kept: Some(k),
                cap: ThicknessCap::NotNeeded,
                seconds_lost: 0.0,
                plain: None,
            });
        }
        Err(f) => f,
    };
    let plain_mesh = first.sound;
    let everywhere = |why: &str, plain: Option<Box<Remeshed>>| {
        say(why);
        Decision {
            kept: None,
            cap: ThicknessCap::Applied,
            seconds_lost: clock.elapsed().as_secs_f64(),
            plain,
        }
    };
    let walls = capped.thin_walls_near(&first.at, WALL_REACH);
    // on no thin wall, or on all of them (the slab's rims: both its faces)
    if walls.is_empty() || walls.len() == thin {
        return Ok(everywhere(
            &format!(
                "{thin} input node(s) lie on walls thinner than the size; without the thickness bound the mesh {}: the size is bounded by the thickness",
                first.why
            ),
            plain_mesh,
        ));
    }
    say(&format!(
        "{thin} input node(s) lie on walls thinner than the size; without the thickness bound the mesh {}: the size is bounded by the thickness on the walls there first ({} node(s))",
        first.why,
        walls.len()
    ));
    let seconds_first = clock.elapsed().as_secs_f64();
    progress("the thickness bound on the walls where the mesh failed");
    plain.shrink_at(&walls);
    Ok(match trial(plain)? {
        Ok(k) => Decision {
            kept: Some(k),
            cap: ThicknessCap::OnWalls(walls.len()),
            seconds_lost: seconds_first,
            plain: None,
        },
        Err(second) => everywhere(
            &format!(
                "with the thickness bound on those walls only the mesh {}: the size is bounded by the thickness everywhere",
                second.why
            ),
            plain_mesh,
        ),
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
            locked: Vec::new(),
            fixed_edges: Vec::new(),
        }
    }

    fn refined(s: &shapes::Shape, worst: Option<f64>) -> (Refined, f64) {
        let mesh = mesh_of(s);
        (
            Refined {
                mesh,
                passes: 1,
                worst,
                missed: vec![3, 5],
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
        let verdict = judge(&torus.nodes, &torus.triangles, mesh_of(&sphere), |_| {
            panic!("a mesh that lost the tunnel is not refined")
        })
        .unwrap();
        let failure = verdict.err().expect("not kept");
        assert!(failure.why.contains("genus"), "{}", failure.why);
        assert!(
            failure.sound.is_none(),
            "a mesh that lost a tunnel is no fallback"
        );
        // a tunnel lost is nowhere in particular
        assert!(failure.at.is_empty());
    }

    /// The liver at δ = 1 % with a chordal error of 0.25 δ (normals averaged
    /// as at 4ebc225): without the bound its triangles cut through a thin
    /// wall at 8 faces, with the topology kept and within the Hausdorff
    /// target.
    #[test]
    fn a_mesh_that_crosses_itself_needs_the_bound_and_is_not_refined() {
        let torus = shapes::torus(2.0, 0.5, 16, 8);
        let mut first = mesh_of(&torus);
        first.report.crossing_at = vec![[1.0, 2.0, 3.0]; 8];
        let verdict = judge(&torus.nodes, &torus.triangles, first, |_| {
            panic!("a mesh that crosses itself is not refined")
        })
        .unwrap();
        let failure = verdict.err().expect("not kept");
        assert!(
            failure.why.contains("crosses itself at 8 face(s)"),
            "{}",
            failure.why
        );
        // where: for the bound on that wall only
        assert_eq!(failure.at, vec![[1.0, 2.0, 3.0]; 8]);
        assert!(
            failure.sound.is_none(),
            "a mesh that crosses itself is no fallback"
        );
    }

    /// The liver at δ = 1 %: without the bound its mesh folded to a 2.8°
    /// wedge in a slot one voxel wide (a tetrahedron of γ 0.037 there);
    /// within the Hausdorff target and of the right topology, it is still
    /// not kept, and the failure is placed at the fold.
    #[test]
    fn a_mesh_folded_to_a_knife_edge_needs_the_bound_there() {
        let a = 3f64.to_radians();
        let razor = Remeshed {
            points: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.5, 1.0, 0.0],
                [0.5, a.cos(), a.sin()],
            ],
            tris: vec![[0, 1, 2], [1, 0, 3]],
            origin: vec![0, 0],
            report: RemeshReport::default(),
            locked: Vec::new(),
            fixed_edges: Vec::new(),
        };
        let input = razor.tris.clone();
        let nodes = razor.points.clone();
        let verdict = judge(&nodes, &input, razor, |m| {
            Ok((
                Refined {
                    mesh: m,
                    passes: 0,
                    worst: Some(0.5),
                    missed: Vec::new(),
                },
                0.1,
            ))
        })
        .unwrap();
        let failure = verdict.err().expect("not kept");
        assert!(
            failure.why.contains("wedge sharper than 10 deg"),
            "{}",
            failure.why
        );
        assert_eq!(failure.at, vec![[0.5, 0.0, 0.0]]);
        assert!(failure.sound.is_some(), "a knife edge is a fallback");
    }

    #[test]
    fn the_refined_mesh_is_kept_only_within_the_target_and_the_topology() {
        let torus = shapes::torus(2.0, 0.5, 16, 8);
        let sphere = shapes::icosphere(1.0, 2);
        let first = || mesh_of(&torus);
        // within the target: kept, with the refined mesh and its seconds
        let (kept, seconds) = judge(&torus.nodes, &torus.triangles, first(), |_| {
            Ok(refined(&torus, Some(0.9)))
        })
        .unwrap()
        .unwrap();
        assert_eq!((kept.passes, kept.worst, seconds), (1, Some(0.9), 0.5));
        // beyond it, unmeasured, or refined into another topology: not kept
        let failure = judge(&torus.nodes, &torus.triangles, first(), |_| {
            Ok(refined(&torus, Some(1.2)))
        })
        .unwrap()
        .err()
        .expect("not kept");
        assert!(
            failure.why.contains("1.20 x the Hausdorff target"),
            "{}",
            failure.why
        );
        // a miss the fidelity passes may still mend: the fallback when the
        // bounded mesh crosses itself
        assert!(failure.sound.is_some());
        // where: the input nodes missed
        assert_eq!(failure.at, vec![torus.nodes[3], torus.nodes[5]]);
        assert!(
            judge(&torus.nodes, &torus.triangles, first(), |_| Ok(refined(
                &torus, None
            )))
            .unwrap()
            .is_err()
        );
        let why = judge(&torus.nodes, &torus.triangles, first(), |_| {
            Ok(refined(&sphere, Some(0.5)))
        })
        .unwrap()
        .err()
        .expect("not kept")
        .why;
        assert!(why.contains("once refined"), "{why}");
    }

    /// Two 10 × 10 × 0.8 slabs 10 apart at δ = 2 (every node of their big
    /// faces is on a thin wall), and a trial that answers from a script.
    fn slabs() -> (Vec<Point>, Vec<[u32; 3]>, usize) {
        let (a, _) = shapes::box_surface([0.0; 3], [10.0, 10.0, 0.8], 10);
        let (b, _) = shapes::box_surface([20.0, 0.0, 0.0], [30.0, 10.0, 0.8], 10);
        let n = a.nodes.len();
        let nodes: Vec<Point> = a.nodes.iter().chain(&b.nodes).copied().collect();
        let mut tris = a.triangles.clone();
        tris.extend(b.triangles.iter().map(|t| t.map(|v| v + n as u32)));
        (nodes, tris, n)
    }

    #[test]
    fn the_bound_goes_on_the_failing_wall_first_then_everywhere() {
        use crate::remesh::size::{SizeField, Uniform};
        let (nodes, tris, n_first) = slabs();
        let torus = shapes::torus(2.0, 0.5, 16, 8);
        let base = Uniform(2.0);
        let capped = AdaptedSize::new(&nodes, &tris, &base, 0.0, 1.0, 0.0);
        let run = |answers: Vec<Option<Vec<Point>>>| {
            // each answer: None = kept, Some(at) = failed there
            let mut plain = AdaptedSize::new(&nodes, &tris, &base, 0.0, 0.0, 0.0);
            let calls = std::cell::Cell::new(0);
            let sizes = std::cell::RefCell::new(Vec::new());
            let d = decide(
                &mut plain,
                &capped,
                |field| {
                    sizes
                        .borrow_mut()
                        .push((field.size([5.0, 5.0, 0.8]), field.size([25.0, 5.0, 0.8])));
                    let answer = answers[calls.get()].clone();
                    calls.set(calls.get() + 1);
                    Ok(match answer {
                        None => Ok(refined(&torus, Some(0.5))),
                        Some(at) => Err(Failure {
                            why: "fails".into(),
                            at,
                            sound: Some(Box::new(mesh_of(&torus))),
                        }),
                    })
                },
                &|_| {},
                &|_| {},
            )
            .unwrap();
            // (a trial that failed here always failed soundly): the mesh
            // without the bound comes back whenever the bound goes everywhere
            assert_eq!(d.plain.is_some(), d.kept.is_none());
            (d.kept.is_some(), d.cap, calls.get(), sizes.into_inner())
        };
        // kept as it is: no bound
        assert_eq!(
            run(vec![None]),
            (true, ThicknessCap::NotNeeded, 1, vec![(2.0, 2.0)])
        );
        // failed on the first slab: bounded there only, then kept
        let on_first = capped.thin_walls_near(&[[5.0, 5.0, 0.8]], WALL_REACH).len();
        assert!(on_first > 0 && on_first < capped.thickness_capped());
        assert!(capped
            .thin_walls_near(&[[5.0, 5.0, 0.8]], WALL_REACH)
            .iter()
            .all(|&(v, _)| (v as usize) < n_first));
        let (kept, cap, calls, sizes) = run(vec![Some(vec![[5.0, 5.0, 0.8]]), None]);
        assert_eq!(
            (kept, cap, calls),
            (true, ThicknessCap::OnWalls(on_first), 2)
        );
        assert_eq!(sizes[1].1, 2.0);
        assert!((sizes[1].0 - 0.8).abs() < 1e-9, "{sizes:?}");
        // failing there too, nowhere in particular, or off every thin wall:
        // the bound everywhere
        let everywhere = (false, ThicknessCap::Applied);
        let r = run(vec![Some(vec![[5.0, 5.0, 0.8]]), Some(vec![])]);
        assert_eq!((r.0, r.1, r.2), (everywhere.0, everywhere.1, 2));
        let r = run(vec![Some(vec![])]);
        assert_eq!((r.0, r.1, r.2), (everywhere.0, everywhere.1, 1));
        let r = run(vec![Some(vec![[5.0, 5.0, 5.0]])]);
        assert_eq!((r.0, r.1, r.2), (everywhere.0, everywhere.1, 1));
        let r = run(vec![Some(vec![[5.0, 5.0, 0.8], [25.0, 5.0, 0.8]])]);
        assert_eq!((r.0, r.1, r.2), (everywhere.0, everywhere.1, 1));
    }
}
