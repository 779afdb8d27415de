//! The remesh loop of one compound: mesh with the size field, judge the
//! mesh (`verdict.rs`), and while it fails and the budget lasts, lower the
//! size where it failed and mesh again; keep the best mesh made.
//!
//! ```text
//! loop { mesh = remesh(field); verdict = judge(mesh);
//!        if verdict.ok() || budget == 0 { break }
//!        field.shrink_where(verdict) }
//! ```
//!
//! The size field is decided before the first mesh: δ lowered where the
//! surface curves (`size/adapted.rs`). Two corrections follow from a
//! verdict, both applied at once:
//!
//! - **The thickness bound** (`Mesh.RemeshThicknessFactor`): where some wall
//!   is thinner than δ, the first mesh is made without it, since a bound
//!   wall gets triangles as small as its thickness and slivers in its
//!   tetrahedra, and many thin walls mesh well at δ (a tooth's plates 0.5–1
//!   δ thick). Where a mesh fails, the bound applies on the thin walls
//!   within `WALL_REACH` δ of where it failed (the crossing faces, the folded
//!   edges, the input it misses); on every thin wall when it failed nowhere
//!   in particular (a lost tunnel), off every thin wall, or where the walls
//!   there are bounded already.
//! - **Fidelity** (`size/fidelity.rs`): every input point the mesh misses asks
//!   for a smaller size at the nodes of its input element.
//!
//! The budget is `Mesh.RemeshFidelityPasses` meshes after the first. Each
//! mesh's verdict goes to the report.
//!
//! Input: the input as the judge needs it, the size fields, the budget, a
//! function that meshes with a field. Output: the best mesh and every
//! attempt's verdict.

pub(crate) mod verdict;

use crate::diag::Result;
use crate::mesh::vec3::Point;
use crate::remesh::params::WALL_REACH;
use crate::remesh::size::adapted::AdaptedSize;
use crate::remesh::size::SizeField;
use crate::remesh::surface::Remeshed;
use verdict::{Input, Verdict};

/// Where the size is bounded by the wall thickness, for the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThicknessBound {
    /// No wall thinner than the size (or no bound asked for).
    NoThinWall,
    /// Some wall is thinner than the size; the mesh did not need the bound.
    NotNeeded,
    /// On the walls where an earlier mesh failed (that many input nodes).
    OnWalls(usize),
    /// On every wall thinner than the size.
    Applied,
}

impl ThicknessBound {
    pub fn as_str(self) -> &'static str {
        match self {
            ThicknessBound::NoThinWall => "no thin wall",
            ThicknessBound::NotNeeded => "not needed",
            ThicknessBound::OnWalls(_) => "applied on some walls",
            ThicknessBound::Applied => "applied",
        }
    }
}

/// The size fields a compound may be meshed with.
pub(crate) enum Sizes<'a> {
    /// δ as it is: one mesh, nothing to lower.
    Fixed(&'a dyn SizeField),
    Adapted {
        /// δ lowered by curvature (and, where no wall is thinner than δ,
        /// by the thickness bound, which then changes no size by more than
        /// 5 %): the first mesh's field, lowered further by each correction.
        field: Box<AdaptedSize<'a>>,
        /// The same with the thickness bound, where a wall is thinner than δ.
        bounded: Option<Box<AdaptedSize<'a>>>,
    },
}

/// One mesh the loop made, as the report gives it.
#[derive(Debug, Clone)]
pub struct Attempt {
    /// It has the input's genus, components and boundary loops.
    pub topology_kept: bool,
    pub crossing_faces: usize,
    /// The input's largest distance over the Hausdorff target (> 1:
    /// missed); None where it was not measured.
    pub worst_miss: Option<f64>,
    /// Edges folded sharper than `params::WEDGE_FLOOR_DEG`.
    pub sharp_wedges: usize,
    pub kappa_min: f64,
    pub bound: ThicknessBound,
    /// Wall time of the mesh and its verdict.
    pub seconds: f64,
}

impl Attempt {
    fn new(v: &Verdict, bound: ThicknessBound, seconds: f64) -> Self {
        Attempt {
            topology_kept: v.topology_kept,
            crossing_faces: v.crossing_at.len(),
            worst_miss: v.worst_miss,
            sharp_wedges: v.sharp_wedges.len(),
            kappa_min: v.kappa_min,
            bound,
            seconds,
        }
    }
}

/// What the loop kept.
pub(crate) struct Outcome {
    pub mesh: Remeshed,
    /// Which attempt it is.
    pub kept: usize,
    pub attempts: Vec<Attempt>,
}

/// Mesh with `sizes`, judge, correct and mesh again until a mesh is good
/// or `corrections` more meshes were made (module doc). `remesh` meshes
/// with a field; `say` hears each verdict and correction in words.
pub(crate) fn remesh_until_good(
    input: &Input,
    sizes: Sizes,
    corrections: usize,
    remesh: &dyn Fn(&dyn SizeField) -> Result<Remeshed>,
    say: &dyn Fn(&str),
) -> Result<Outcome> {
    let (mut field, bounded) = match sizes {
        Sizes::Fixed(size) => {
            let clock = std::time::Instant::now();
            let mesh = remesh(size)?;
            let verdict =
                crate::timing::time("remesh: judge", || Verdict::of(input, size, &mesh, false));
            let seconds = clock.elapsed().as_secs_f64();
            let attempt = Attempt::new(&verdict, ThicknessBound::NoThinWall, seconds);
            return Ok(Outcome {
                mesh,
                kept: 0,
                attempts: vec![attempt],
            });
        }
        Sizes::Adapted { field, bounded } => (*field, bounded),
    };
    let bounded = bounded.filter(|b| b.thickness_capped() > 0);
    let mut bound = match bounded {
        Some(_) => ThicknessBound::NotNeeded,
        None => ThicknessBound::NoThinWall,
    };
    let mut attempts: Vec<Attempt> = Vec::new();
    let mut best: Option<Best> = None;
    let total = corrections + 1;
    // the latest correction bounded more walls; the bound made a mesh
    // cross itself or lose the topology where the best mesh did not
    let (mut bound_stepped, mut bound_refused) = (false, false);
    loop {
        let clock = std::time::Instant::now();
        let mesh = remesh(&field)?;
        let verdict = crate::timing::time("remesh: judge", || {
            Verdict::of(input, &field, &mesh, field.can_shrink())
        });
        let n = attempts.len();
        say(&format!(
            "mesh {} of at most {total}: {}",
            n + 1,
            verdict.describe()
        ));
        let better = best
            .as_ref()
            .is_none_or(|b| verdict.better_than(&b.verdict));
        let regressed = bound_stepped
            && best
                .as_ref()
                .is_some_and(|b| verdict.broken() > b.verdict.broken());
        let seconds = clock.elapsed().as_secs_f64();
        attempts.push(Attempt::new(&verdict, bound, seconds));
        let done = verdict.ok() || n + 1 == total;
        let snapshot = (better && !done).then(|| field.clone());
        let step = match (&best, done) {
            (_, true) => None,
            (Some(b), false) if regressed => {
                let f = b
                    .field
                    .as_ref()
                    .expect("a best mesh keeps its field while the loop goes on");
                // undo the step: from the best mesh's field again, with
                // the sizes its misses ask for and no more bound
                say("the thickness bound made it cross itself or lose the topology: the bound is withdrawn");
                (field, bound, bound_refused) = (f.clone(), b.bound, true);
                Some(correct(
                    &mut field,
                    None,
                    &mut bound,
                    &b.verdict,
                    input.nodes,
                ))
            }
            _ => {
                let walls = bounded.as_deref().filter(|_| !bound_refused);
                Some(correct(
                    &mut field,
                    walls,
                    &mut bound,
                    &verdict,
                    input.nodes,
                ))
            }
        };
        if better {
            best = Some(Best {
                mesh,
                verdict,
                field: snapshot,
                bound: attempts[n].bound,
                index: n,
            });
        }
        match step {
            None => break,
            Some(Correction { changed: 0, .. }) => {
                say("no size left to lower there");
                break;
            }
            Some(c) => {
                bound_stepped = c.bound_stepped;
                say(&format!("{}: meshing again", c.what));
            }
        }
    }
    let Best {
        mesh, index: kept, ..
    } = best.expect("one mesh made");
    if kept + 1 < attempts.len() {
        say(&format!(
            "mesh {} kept, the best of {}",
            kept + 1,
            attempts.len()
        ));
    }
    Ok(Outcome {
        mesh,
        kept,
        attempts,
    })
}

/// The best mesh so far, its verdict, and the field (None once the loop
/// ends with it) and bound it was made with.
struct Best<'a> {
    mesh: Remeshed,
    verdict: Verdict,
    field: Option<AdaptedSize<'a>>,
    bound: ThicknessBound,
    index: usize,
}

/// What a correction did.
struct Correction {
    /// Input nodes whose size went down.
    changed: usize,
    /// In words.
    what: String,
    /// It bounded more walls by their thickness.
    bound_stepped: bool,
}

/// Lower `field` after a mesh judged `verdict` (module doc): the bound of
/// `bounded` on the thin walls near where it failed, or on all of them,
/// as `bound` allows (and advanced), and the sizes the input it missed
/// asks for, away from the walls bounded now (the bound answers a miss on
/// a thin wall; both at once make triangles smaller than either asks).
fn correct(
    field: &mut AdaptedSize,
    bounded: Option<&AdaptedSize>,
    bound: &mut ThicknessBound,
    verdict: &Verdict,
    nodes: &[Point],
) -> Correction {
    let mut walls = Vec::new();
    let mut what = Vec::new();
    let bounded = bounded.filter(|_| *bound != ThicknessBound::Applied);
    if let Some(b) = bounded {
        let thin = b.thickness_capped();
        // walls bounded already (on some walls) go on to every wall
        let near = match *bound {
            ThicknessBound::NotNeeded => b.thin_walls_near(&verdict.places(nodes), WALL_REACH),
            _ => Vec::new(),
        };
        if !near.is_empty() && near.len() < thin {
            what.push(format!(
                "the size bounded by the wall thickness on the {} input node(s) of the thin walls there",
                near.len()
            ));
            *bound = ThicknessBound::OnWalls(near.len());
            walls = near;
        } else {
            what.push(format!(
                "the size bounded by the wall thickness on every wall thinner than it ({thin} input node(s))"
            ));
            *bound = ThicknessBound::Applied;
            walls = b.thin_walls();
        }
    }
    let mut wanted = field.away_from(&verdict.far.wanted, &walls, WALL_REACH);
    if !wanted.is_empty() {
        what.push(format!(
            "a smaller size at the {} input point(s) it misses{}",
            wanted.len(),
            if walls.is_empty() {
                ""
            } else {
                " away from them"
            }
        ));
    }
    wanted.extend(walls);
    Correction {
        changed: crate::timing::time("remesh: size correction", || field.shrink_at(&wanted)),
        what: what.join(", and "),
        bound_stepped: bounded.is_some(),
    }
}

#[cfg(test)]
mod tests {
    use super::verdict::signature;
    use super::*;
    use crate::mesh::shapes;
    use crate::remesh::size::Uniform;
    use crate::remesh::surface::{remesh_surface, RemeshOptions, RemeshReport};
    use std::cell::RefCell;

    fn input_of<'a>(nodes: &'a [Point], tris: &'a [[u32; 3]], delta: &'a Uniform) -> Input<'a> {
        Input {
            nodes,
            tris,
            requested: delta,
            fidelity_size: f64::INFINITY,
            signature: signature(tris),
        }
    }

    /// Remeshed without the optimiser's last insertions, which would
    /// follow a groove by themselves.
    fn remesh_shape(s: &shapes::Shape, f: &dyn SizeField) -> Result<Remeshed> {
        let opts = RemeshOptions {
            fidelity_insert: false,
            ..RemeshOptions::default()
        };
        Ok(remesh_surface(&s.nodes, &s.triangles, f, &opts, &|_| {}).unwrap())
    }

    /// δ with no curvature or thickness bound, not below `floor`.
    fn plain<'a>(s: &'a shapes::Shape, delta: &'a Uniform, floor: f64) -> Sizes<'a> {
        Sizes::Adapted {
            field: Box::new(AdaptedSize::new(
                &s.nodes,
                &s.triangles,
                delta,
                0.0,
                0.0,
                floor,
            )),
            bounded: None,
        }
    }

    /// A groove 0.35 deep and about 2.4 σ wide (σ = 0.05) is narrower than
    /// δ = 0.4 by far: the first mesh bridges it, and the sizes its misses
    /// ask for make a mesh that follows it.
    #[test]
    fn a_groove_narrower_than_delta_is_followed_after_correction() {
        let s = shapes::grooved_sphere(0.35, 0.05);
        let delta = Uniform(0.4);
        let input = input_of(&s.nodes, &s.triangles, &delta);
        let heard = RefCell::new(Vec::new());
        let say = |m: &str| heard.borrow_mut().push(m.to_string());
        let remesh = |f: &dyn SizeField| remesh_shape(&s, f);
        let out = remesh_until_good(&input, plain(&s, &delta, 0.0), 3, &remesh, &say).unwrap();
        let first = out.attempts[0].worst_miss.unwrap();
        assert!(first > 1.0, "the first mesh follows the groove: {first}");
        let kept = &out.attempts[out.kept];
        assert!(
            out.kept >= 1 && kept.worst_miss.unwrap() <= 1.0,
            "{:?}",
            out.attempts
        );
        assert!(kept.kappa_min >= 0.6, "{}", kept.kappa_min);
        // a good mesh ends the loop
        assert_eq!(out.kept + 1, out.attempts.len());
        assert!(heard.borrow().iter().any(|m| m.contains("smaller size")));
    }

    #[test]
    fn nothing_is_meshed_again_when_the_size_cannot_go_down() {
        // Mesh.MeshSizeMin = δ: the field is at its floor everywhere
        let s = shapes::grooved_sphere(0.35, 0.05);
        let delta = Uniform(0.4);
        let input = input_of(&s.nodes, &s.triangles, &delta);
        let remesh = |f: &dyn SizeField| remesh_shape(&s, f);
        let out = remesh_until_good(&input, plain(&s, &delta, 0.4), 3, &remesh, &|_| {}).unwrap();
        assert_eq!(out.attempts.len(), 1);
        assert_eq!(out.attempts[0].worst_miss, None);
        // nor with δ as it is, or with no budget
        let out = remesh_until_good(&input, Sizes::Fixed(&delta), 3, &remesh, &|_| {}).unwrap();
        assert_eq!(out.attempts.len(), 1);
        let out = remesh_until_good(&input, plain(&s, &delta, 0.0), 0, &remesh, &|_| {}).unwrap();
        assert_eq!(out.attempts.len(), 1);
    }

    #[test]
    fn the_best_mesh_is_kept_not_the_last() {
        let s = shapes::grooved_sphere(0.35, 0.05);
        let delta = Uniform(0.4);
        let input = input_of(&s.nodes, &s.triangles, &delta);
        // the second mesh comes out blown up by 30 %: it misses everywhere,
        // and the budget ends with it
        let calls = std::cell::Cell::new(0);
        let remesh = |f: &dyn SizeField| {
            calls.set(calls.get() + 1);
            let mut m = remesh_shape(&s, f)?;
            if calls.get() == 2 {
                for p in &mut m.points {
                    *p = p.map(|x| 1.3 * x);
                }
            }
            Ok(m)
        };
        let out = remesh_until_good(&input, plain(&s, &delta, 0.0), 1, &remesh, &|_| {}).unwrap();
        assert_eq!((out.attempts.len(), out.kept), (2, 0));
        let r = out
            .mesh
            .points
            .iter()
            .map(|p| crate::mesh::vec3::dist(*p, [0.0; 3]))
            .fold(0.0, f64::max);
        assert!(r < 1.0 + 1e-9, "largest radius {r}");
    }

    /// Two 10 × 10 × 0.8 slabs 10 apart at δ = 2 (every node of their big
    /// faces is on a thin wall).
    fn slabs() -> shapes::Shape {
        let (a, _) = shapes::box_surface([0.0; 3], [10.0, 10.0, 0.8], 10);
        let (b, _) = shapes::box_surface([20.0, 0.0, 0.0], [30.0, 10.0, 0.8], 10);
        shapes::union(&a, &b)
    }

    /// The loop on the slabs, with meshes that are the input itself and
    /// cross at the places `answers` gives, one list per mesh: (the sizes
    /// at the two slabs' centres for each mesh, the outcome).
    fn scripted(answers: &[Vec<Point>], budget: usize) -> (Vec<(f64, f64)>, Outcome) {
        let shapes::Shape {
            nodes,
            triangles: tris,
        } = slabs();
        let delta = Uniform(2.0);
        let input = input_of(&nodes, &tris, &delta);
        let sizes = Sizes::Adapted {
            field: Box::new(AdaptedSize::new(&nodes, &tris, &delta, 0.0, 0.0, 0.0)),
            bounded: Some(Box::new(AdaptedSize::new(
                &nodes, &tris, &delta, 0.0, 1.0, 0.0,
            ))),
        };
        let seen = RefCell::new(Vec::new());
        let remesh = |f: &dyn SizeField| {
            let k = seen.borrow().len();
            seen.borrow_mut()
                .push((f.size([5.0, 5.0, 0.8]), f.size([25.0, 5.0, 0.8])));
            let report = RemeshReport {
                crossing_at: answers[k].clone(),
                ..RemeshReport::default()
            };
            Ok(Remeshed {
                points: nodes.clone(),
                tris: tris.clone(),
                origin: vec![0; tris.len()],
                report,
                locked: Vec::new(),
                fixed_edges: Vec::new(),
            })
        };
        let out = remesh_until_good(&input, sizes, budget, &remesh, &|_| {}).unwrap();
        (seen.into_inner(), out)
    }

    #[test]
    fn the_bound_goes_on_the_failing_wall_first_then_everywhere() {
        let on_first = vec![[5.0, 5.0, 0.8]];
        // good at once: no bound
        let (sizes, out) = scripted(&[vec![]], 3);
        assert_eq!(sizes, vec![(2.0, 2.0)]);
        assert_eq!(out.attempts[0].bound, ThicknessBound::NotNeeded);
        // crossing on the first slab: bounded there only, then good
        let (sizes, out) = scripted(&[on_first.clone(), vec![]], 3);
        assert_eq!(sizes.len(), 2);
        assert!(
            (sizes[1].0 - 0.8).abs() < 1e-9 && sizes[1].1 == 2.0,
            "{sizes:?}"
        );
        let bound = out.attempts[out.kept].bound;
        assert!(
            matches!(bound, ThicknessBound::OnWalls(n) if n > 0),
            "{bound:?}"
        );
        // crossing there again (no worse): every wall
        let (sizes, out) = scripted(&[on_first.clone(), on_first.clone(), vec![]], 3);
        assert!((sizes[2].1 - 0.8).abs() < 1e-9, "{sizes:?}");
        assert_eq!(out.attempts[2].bound, ThicknessBound::Applied);
        // failing off every thin wall: every wall at once
        let (sizes, _) = scripted(&[vec![[15.0, 5.0, 5.0]], vec![]], 3);
        assert!((sizes[1].0 - 0.8).abs() < 1e-9 && (sizes[1].1 - 0.8).abs() < 1e-9);
    }

    #[test]
    fn a_bound_that_makes_the_mesh_cross_more_is_withdrawn() {
        let on_first = vec![[5.0, 5.0, 0.8]];
        // bounded on the first slab, the mesh crosses at more faces: the
        // bound is withdrawn, and with no miss to lower the loop ends on
        // the first mesh
        let worse = vec![[5.0, 5.0, 0.8]; 4];
        let (sizes, out) = scripted(&[on_first.clone(), worse, vec![]], 3);
        assert_eq!(sizes.len(), 2, "{sizes:?}");
        assert_eq!(out.kept, 0);
        assert_eq!(out.attempts[out.kept].bound, ThicknessBound::NotNeeded);
    }
}
