//! Compound-surface remeshing (the paper's method): atlas of disk-like charts,
//! harmonic maps, conforming line meshes, parametric meshing, mapping back,
//! optimisation (`surface.rs` runs them in order). This file takes one
//! compound of the model: it checks that its surfaces make a manifold, sets
//! the size field (δ, refined by curvature and, where needed, wall
//! thickness: `thickness_trial.rs`), remeshes, refines where the mesh misses
//! the input (`fidelity_refine.rs`), repairs the worst faces of the mesh it
//! keeps (`surface::repair_worst`), and hands the triangles back per output
//! entity with a report.

pub mod adapted_size;
pub mod atlas;
mod coarse;
pub mod curves;
pub mod edit_mesh;
pub mod features;
mod fidelity;
pub mod fidelity_refine;
pub mod harmonic;
pub mod junctions;
pub mod lines;
pub mod linsolve;
pub mod partition;
pub mod project;
pub mod sampling;
pub mod shared_lines;
pub mod size;
pub mod surface;
pub mod surface_opt;
pub mod thickness;
pub mod thickness_trial;

use atlas::AtlasOptions;
use surface::{RemeshOptions, RemeshReport};
use thickness_trial::ThicknessCap;

use crate::diag::{Error, Result};
use crate::log;
use crate::model::{Compound, CompoundStyle, Model, Point, Tag};

/// The angle above which input edges are kept as feature lines: the first
/// argument of `ClassifySurfaces` (radians) when there is one, else
/// `Mesh.RemeshFeatureAngle` (degrees; 0 keeps none).
fn feature_angle(model: &Model) -> Option<f64> {
    let angle = match model.classify.as_ref().and_then(|c| c.first()) {
        Some(&a) => a,
        None => model.options.num("Mesh.RemeshFeatureAngle").to_radians(),
    };
    (angle > 0.0).then_some(angle)
}

/// What a compound became, for `--report`.
#[derive(Debug, Clone)]
pub struct CompoundReport {
    pub tag: Tag,
    /// The surfaces of the part this report is for, when the compound was
    /// remeshed in parts (`junctions.rs`).
    pub part: Option<Vec<Tag>>,
    pub input_triangles: usize,
    /// The uniform mesh size, if the size field is uniform.
    pub size: Option<f64>,
    pub kappa_min: f64,
    pub kappa_mean: f64,
    /// Remeshings after the first, with a smaller size where it missed the
    /// input (`fidelity_refine.rs`).
    pub fidelity_passes: usize,
    /// Meshes made of the compound, the kept one included: the thickness
    /// trial's, the fidelity passes' and the fallback's.
    pub remeshes: usize,
    /// Holes of the input filled before remeshing (`mesh::holes`).
    pub holes_filled: Vec<crate::mesh::holes::FilledHole>,
    /// Wall time of those remeshings and their measurements; the stage
    /// times in `stages` are the kept mesh's only.
    pub seconds_fidelity: f64,
    /// Whether the size was bounded by the wall thickness.
    pub thickness_cap: ThicknessCap,
    /// Wall time of the mesh made without the thickness bound and not
    /// kept (0 when it was kept or not tried).
    pub seconds_thickness_trial: f64,
    pub stages: RemeshReport,
}

/// Fill the compound's small holes (`Mesh.RemeshFillHoles`): those whose
/// cap stays within the Hausdorff target of its loop, and with
/// `all_or_none` only when every loop is such a hole. One warning says
/// how many, how deep the deepest, and where the first is.
fn fill_holes(
    name: &str,
    local: &mut atlas::LocalMesh,
    all_or_none: bool,
) -> Vec<crate::mesh::holes::FilledHole> {
    // the Hausdorff target of the whole: half a percent of the diagonal
    let reach = 0.5 * fidelity::fidelity_size(&local.points);
    let filled = crate::timing::time("remesh: small holes", || {
        crate::mesh::holes::fill_small_holes(&mut local.points, &mut local.tris, reach, all_or_none)
    });
    if let Some(first) = filled.first() {
        let deepest = filled.iter().map(|h| h.depth).fold(0.0, f64::max);
        let c = first.centre;
        log::warn(&format!(
            "{name}: {} small hole(s) of the input filled, each cap within {} of its loop (the Hausdorff target is {}); the first at ({:.6}, {:.6}, {:.6}), {} around (Mesh.RemeshFillHoles = 0 keeps them)",
            filled.len(),
            log::short(deepest),
            log::short(reach),
            c[0],
            c[1],
            c[2],
            log::short(first.perimeter)
        ));
    }
    filled
}

/// The output entities of a compound (tag, triangles) and its report.
pub type CompoundMesh = (Vec<(Tag, Vec<[u32; 3]>)>, CompoundReport);

/// Remesh a compound. Triangles index into `nodes`, which starts as the
/// model's node pool; new nodes are appended. Where its boundary lies on a
/// line of `shared`, it takes that line's points, and its triangles use
/// those nodes.
pub fn remesh_compound(
    model: &Model,
    compound: &Compound,
    nodes: &mut Vec<Point>,
    shared: &shared_lines::SharedLines,
) -> Result<CompoundMesh> {
    let name = compound.name();
    for m in &compound.members {
        let nm = &model.surfaces[m].clean_report.non_manifold_edges;
        if let Some(p) = nm.first() {
            return Err(Error::other(format!(
                "{}: Surface {m} has {} non-manifold edge(s) (shared by more than two triangles), the first at ({:.6}, {:.6}, {:.6}); a compound surface must be a manifold",
                name,
                nm.len(),
                p[0],
                p[1],
                p[2]
            ))
            .with_hint(if model.options.num("Mesh.RepairNonManifold") == 0.0 {
                "`Mesh.RepairNonManifold = 0;` keeps them: without it, Merge parts surfaces that touch there, or else keeps, at each such edge, the two triangles that best continue the surface"
            } else {
                "set `Mesh.RepairNonManifold` before the Merge (it repairs on Merge), or mend the input there"
            }));
        }
    }
    let mut member_of: Vec<Tag> = compound
        .members
        .iter()
        .flat_map(|t| std::iter::repeat_n(*t, model.surfaces[t].triangles.len()))
        .collect();
    let all: Vec<[u32; 3]> = compound
        .members
        .iter()
        .flat_map(|t| model.surfaces[t].triangles.iter().copied())
        .collect();
    // members that are manifold each can still meet at edges of three or
    // more triangles (solids that share a face)
    let topo = crate::timing::time("remesh: manifold check", || {
        crate::mesh::topology::EdgeTopology::build(&all)
    });
    if let Some(e) = topo.non_manifold_edges().next() {
        if let Some((a, b, n)) = same_triangles(model, &compound.members) {
            return Err(Error::other(format!(
                "{}: surfaces {a} and {b} are the same {n} triangles (one wall given twice)",
                name
            ))
            .with_hint(format!("leave one of them out (e.g. Surface {b}): the volumes on both sides can share the other, as Surface Loop(1) = {{..., {a}}}; Surface Loop(2) = {{-{a}, ...}};")));
        }
        let [p, q] = topo.edges[e].map(|v| nodes[v as usize]);
        return Err(Error::other(format!(
            "{}: its surfaces {:?} meet at {} edge(s) shared by more than two triangles (the first from ({:.6}, {:.6}, {:.6}) to ({:.6}, {:.6}, {:.6})): together they are not a manifold",
            name,
            compound.members,
            topo.non_manifold_edges().count(),
            p[0],
            p[1],
            p[2],
            q[0],
            q[1],
            q[2]
        ))
        .with_hint("make one compound per closed shell or per surface (e.g. Compound Surface{1}; Compound Surface{2};): the lines they share are meshed once, so their meshes meet node to node"));
    }
    let subset: Vec<u32> = (0..all.len() as u32).collect();
    let mut local = crate::timing::time("remesh: local copy", || {
        atlas::extract(nodes, &all, &subset)
    });
    let boundary = shared.for_local(&local.nodes, nodes, &local.tris);
    let holes_filled = match model.options.num("Mesh.RemeshFillHoles") {
        fill if fill != 0.0 && boundary.is_none() => fill_holes(&name, &mut local, fill < 0.0),
        _ => Vec::new(),
    };
    // a cap's triangles belong to the member of a triangle at its loop
    if local.tris.len() > all.len() {
        let mut member_at = vec![None; local.points.len()];
        for (t, tri) in local.tris[..all.len()].iter().enumerate() {
            for &v in tri {
                member_at[v as usize].get_or_insert(member_of[t]);
            }
        }
        for t in all.len()..local.tris.len() {
            let m = local.tris[t]
                .iter()
                .find_map(|&v| member_at[v as usize])
                .unwrap_or(compound.members[0]);
            member_of.push(m);
        }
    }
    if let Some(b) = &boundary {
        log::info(&format!(
            "{}: {} boundary edge(s) take the points of lines shared with surfaces remeshed apart",
            name,
            b.on_edge.len()
        ));
    }
    let entities: Vec<Tag> = std::iter::once(compound.tag)
        .chain(compound.part_of)
        .chain(compound.members.iter().copied())
        .collect();
    let size = size::for_surfaces(model, &entities)?;
    log::info(&format!(
        "{}: mesh size {}",
        name,
        size.uniform()
            .map(|d| format!("{d:.6}"))
            .unwrap_or_else(|| "from the background field".into())
    ));
    let mut opts = RemeshOptions {
        atlas: AtlasOptions {
            max_aspect_ratio: model.options.num("Mesh.RemeshMaxAspectRatio"),
            ..AtlasOptions::default()
        },
        // HARMESH_NO_OPTIMISE=1 shows the stitched charts as they come out of (u,v)
        optimise: std::env::var_os("HARMESH_NO_OPTIMISE").is_none(),
        feature_angle: feature_angle(model),
        boundary: boundary.as_ref(),
        requested: Some(size.as_ref()),
        ..RemeshOptions::default()
    };
    let chordal = model.options.num("Mesh.RemeshChordalError");
    let thickness = model.options.num("Mesh.RemeshThicknessFactor");
    let limits = size::SizeLimits::from_model(model);
    let adapted_with = |thickness: f64| {
        adapted_size::AdaptedSize::new(
            &local.points,
            &local.tris,
            size.as_ref(),
            chordal,
            thickness,
            limits.min * limits.factor,
        )
    };
    let mut adapted = (chordal > 0.0 || thickness > 0.0).then(|| {
        let adapted = adapted_with(thickness);
        log::info(&format!(
            "{}: curvature and thickness refine the size down to {:.6} (chordal error {chordal} x size, thickness factor {thickness})",
            name,
            adapted.min()
        ));
        adapted
    });
    // as the fidelity passes: not where the size may not go down
    opts.fidelity_insert = adapted.as_ref().is_some_and(|a| a.can_shrink());
    // a spinner on stderr, drawn only when stderr is a terminal
    let bar = indicatif::ProgressBar::new_spinner();
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let tag = name.clone();
    let progress = |stage: &str| bar.set_message(format!("{tag}: {stage}"));
    // every mesh made of the compound, kept or not (the report's `remeshes`)
    let remeshes = std::sync::atomic::AtomicUsize::new(0);
    let remesh = |field: &dyn size::SizeField| {
        remeshes.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        surface::remesh_surface(&local.points, &local.tris, field, &opts, &progress)
            .map_err(|e| {
                let err = Error::other(format!("{}: {e}", name));
                if e.starts_with("chart ") {
                    err.with_hint("a chart's map to the disk failed there: where the input folds over or crosses itself (a scan's thin part whose sides cross) no chart can be mapped; look at it with `harmesh view`, and mend the input there or mesh at another size (-clscale)")
                } else {
                    err
                }
            })
    };
    let input = fidelity_refine::Input {
        nodes: &local.points,
        tris: &local.tris,
        requested: size.as_ref(),
        fidelity_size: fidelity::fidelity_size(&local.points),
        passes: model.options.num("Mesh.RemeshFidelityPasses").max(0.0) as usize,
    };
    let say = |far: &fidelity_refine::FarInput| {
        progress("a smaller size where the mesh misses the input");
        log::info(&format!(
            "{}: the input stands off the remeshed surface by up to {:.2} x the Hausdorff target: remeshing with a smaller size at {} point(s)",
            name,
            far.worst,
            far.wanted.len(),
        ));
    };
    // smaller sizes where the mesh misses the input (`fidelity_refine.rs`);
    // (what was kept, seconds of the passes)
    let refined_from =
        |field: &mut adapted_size::AdaptedSize, first, input: &fidelity_refine::Input| {
            let clock = std::time::Instant::now();
            let r = fidelity_refine::refine(input, field, first, &remesh, &say)?;
            Ok::<_, Error>((r, clock.elapsed().as_secs_f64()))
        };
    let mut seconds_thickness_trial = 0.0;
    let mut thickness_cap = ThicknessCap::NoThinWall;
    let mut kept = None;
    let mut plain_first = None;
    if let Some(capped) = adapted.as_ref().filter(|a| a.thickness_capped() > 0) {
        // the cap is a repair: first the size without it, which the mesh
        // then honours on thin walls too; the cap, on the walls where that
        // mesh fails or everywhere, only if it loses a tunnel or a loop,
        // crosses itself, misses the input as it is (before any fidelity
        // pass) or folds to a knife edge (`thickness_trial.rs`)
        let mut plain = adapted_with(0.0);
        let measured_only = fidelity_refine::Input { passes: 0, ..input };
        let trial = |field: &mut adapted_size::AdaptedSize| {
            let first = remesh(&*field)?;
            thickness_trial::judge(&local.points, &local.tris, first, |first| {
                refined_from(field, first, &measured_only)
            })
        };
        let say = |m: &str| log::info(&format!("{}: {m}", name));
        let d = thickness_trial::decide(&mut plain, capped, trial, &say, &progress)?;
        (kept, thickness_cap, seconds_thickness_trial) = (d.kept, d.cap, d.seconds_lost);
        plain_first = d.plain;
    }
    let (kept, seconds_fidelity) = match (kept, adapted.as_mut()) {
        (Some(k), _) => k,
        (None, Some(adapted)) => {
            let first = remesh(adapted)?;
            let bounded = refined_from(adapted, first, &input)?;
            let crossing = bounded.0.mesh.report.crossing_faces();
            match plain_first {
                Some(first) if crossing > 0 => {
                    // the bound made a mesh that crosses itself where the mesh
                    // without it did not: that one (the trial's), refined, is
                    // the better (a scanned squirrel's claw, bounded to slivers
                    // 0.001 long); kept if it crosses at fewer faces
                    let mut plain = adapted_with(0.0);
                    let unbounded = refined_from(&mut plain, *first, &input)?;
                    let now = unbounded.0.mesh.report.crossing_faces();
                    log::info(&format!(
                    "{name}: with the thickness bound the mesh crosses itself at {crossing} face(s), without it (refined) at {now}: {}",
                    if now < crossing { "the bound is not applied" } else { "the bound is applied" }
                ));
                    if now < crossing {
                        thickness_cap = ThicknessCap::Withdrawn;
                        (unbounded.0, bounded.1 + unbounded.1)
                    } else {
                        (bounded.0, bounded.1 + unbounded.1)
                    }
                }
                _ => bounded,
            }
        }
        (None, None) => (
            fidelity_refine::Refined {
                mesh: remesh(size.as_ref())?,
                passes: 0,
                worst: None,
                missed: Vec::new(),
            },
            0.0,
        ),
    };
    let (mut out, fidelity_passes) = (kept.mesh, kept.passes);
    if opts.optimise {
        progress("a last repair of the worst faces");
        let repaired = surface::repair_worst(&local.points, &local.tris, size.as_ref(), &mut out);
        if repaired > 0 {
            log::info(&format!(
                "{name}: {repaired} local repair(s) of the faces under kappa {}",
                surface_opt::REPAIR_BELOW
            ));
        }
    }
    bar.finish_and_clear();
    if out.tris.is_empty() && !all.is_empty() {
        return Err(Error::other(format!(
            "{}: remeshing produced no triangles",
            name
        )));
    }
    let r = &out.report;
    if let Some(p) = r.crossing_at.first() {
        log::warn(&format!(
            "{}: the remeshed surface crosses itself at {} face(s), the first near ({:.6}, {:.6}, {:.6}): a part of the input thinner than the mesh size; a smaller size there (Mesh.MeshSizeMin / a size field) resolves it, and a volume mesh of it will fail",
            name,
            r.crossing_faces(),
            p[0],
            p[1],
            p[2]
        ));
    }
    if let Some(p) = r.unshared_corners.first() {
        log::warn(&format!(
            "{}: {} chart corner(s) on lines shared with surfaces remeshed apart found no point of those lines near them to take, the first at ({:.6}, {:.6}, {:.6}): the meshes are not conforming there (a smaller mesh size puts more points on the lines)",
            name,
            r.unshared_corners.len(),
            p[0],
            p[1],
            p[2]
        ));
    }
    if r.features_ignored {
        log::info(&format!(
            "{}: sharp edges are everywhere at this size (a staircase, not creases): no feature lines kept",
            name
        ));
    }
    log::info(&format!(
        "{}: {} charts{}, {} triangles -> {} triangles ({} nodes); atlas {:.2} s, lines {:.2} s, points {:.2} s, planar {:.2} s, optimisation {:.2} s; {} input point(s) inserted; fidelity passes {} ({:.2} s); {} mesh(es) made",
        name,
        r.charts,
        if r.coarse_triangles > 0 {
            format!(" (on a coarse copy of {} triangles)", r.coarse_triangles)
        } else {
            String::new()
        },
        all.len(),
        r.triangles,
        r.nodes,
        r.seconds_atlas,
        r.seconds_lines,
        r.seconds_sampling,
        r.seconds_planar,
        r.seconds_optimise,
        r.optimiser.inserted,
        fidelity_passes,
        seconds_fidelity,
        remeshes.load(std::sync::atomic::Ordering::Relaxed)
    ));
    let kappas = crate::mesh::quality::triangle_kappas(&out.points, &out.tris);
    let report = CompoundReport {
        tag: compound.part_of.unwrap_or(compound.tag),
        part: compound.part_of.map(|_| compound.members.clone()),
        input_triangles: all.len(),
        size: size.uniform(),
        kappa_min: kappas.iter().copied().fold(1.0, f64::min),
        kappa_mean: kappas.iter().sum::<f64>() / kappas.len().max(1) as f64,
        fidelity_passes,
        remeshes: remeshes.load(std::sync::atomic::Ordering::Relaxed),
        holes_filled,
        seconds_fidelity,
        thickness_cap,
        seconds_thickness_trial,
        stages: out.report.clone(),
    };
    // points of shared lines are the nodes both sides use; the rest are new
    let id: Vec<u32> = out
        .points
        .iter()
        .map(|&p| {
            shared.node_at(p).unwrap_or_else(|| {
                nodes.push(p);
                (nodes.len() - 1) as u32
            })
        })
        .collect();
    let shifted = out.tris.iter().map(|t| t.map(|v| id[v as usize]));
    let parts = match compound.style {
        CompoundStyle::NewEntity => vec![(compound.tag, shifted.collect())],
        CompoundStyle::InPlace => {
            let mut parts: Vec<(Tag, Vec<[u32; 3]>)> =
                compound.members.iter().map(|t| (*t, Vec::new())).collect();
            for (t, origin) in shifted.zip(&out.origin) {
                let m = member_of[*origin as usize];
                let i = compound
                    .members
                    .iter()
                    .position(|x| *x == m)
                    .expect("member");
                parts[i].1.push(t);
            }
            parts
        }
    };
    Ok((parts, report))
}

/// Two members made of the same triangles (whatever their corner order and
/// orientation), and how many: (first, second, count).
fn same_triangles(model: &Model, members: &[Tag]) -> Option<(Tag, Tag, usize)> {
    let key = |t: Tag| {
        let mut tris: Vec<[u32; 3]> = model.surfaces[&t]
            .triangles
            .iter()
            .map(|t| {
                let mut s = *t;
                s.sort_unstable();
                s
            })
            .collect();
        tris.sort_unstable();
        tris
    };
    let keys: Vec<(Tag, Vec<[u32; 3]>)> = members.iter().map(|&t| (t, key(t))).collect();
    for (i, (a, ka)) in keys.iter().enumerate() {
        for (b, kb) in &keys[i + 1..] {
            if !ka.is_empty() && ka == kb {
                return Some((*a, *b, ka.len()));
            }
        }
    }
    None
}
