//! One compound of the model, remeshed: it checks that its surfaces make a
//! manifold, fills its small holes, sets the size field (δ, refined by
//! curvature), remeshes until the mesh is judged good or the budget ends
//! (`control`: the thickness bound and smaller sizes where a mesh fails),
//! repairs the worst faces of the mesh it keeps (`surface::repair_worst`),
//! and hands the triangles back per output entity with a report.

use super::charts::atlas::{self, AtlasOptions};
use super::control::{self, Attempt, ThicknessBound};
use super::multi::shared_lines;
use super::size::{self, fidelity};
use super::surface::{self, RemeshOptions, Remeshed};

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
    /// remeshed in parts (`multi/junctions.rs`).
    pub part: Option<Vec<Tag>>,
    pub input_triangles: usize,
    /// The uniform mesh size, if the size field is uniform.
    pub size: Option<f64>,
    pub kappa_min: f64,
    pub kappa_mean: f64,
    /// Every mesh made of the compound, in order, with its verdict
    /// (`control/`).
    pub attempts: Vec<Attempt>,
    /// Which of them was kept.
    pub kept: usize,
    /// Holes of the input filled before remeshing (`mesh::holes`).
    pub holes_filled: Vec<crate::mesh::holes::FilledHole>,
    /// The stage times of the kept mesh.
    pub stages: surface::RemeshReport,
}

impl CompoundReport {
    /// Meshes made of the compound, the kept one included.
    pub fn remeshes(&self) -> usize {
        self.attempts.len()
    }

    /// Where the kept mesh's size was bounded by the wall thickness.
    pub fn thickness_bound(&self) -> ThicknessBound {
        self.attempts[self.kept].bound
    }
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
    let all: Vec<[u32; 3]> = compound
        .members
        .iter()
        .flat_map(|t| model.surfaces[t].triangles.iter().copied())
        .collect();
    check_manifold(model, compound, &all, nodes)?;
    let subset: Vec<u32> = (0..all.len() as u32).collect();
    let mut local = crate::timing::time("remesh: local copy", || {
        atlas::extract(nodes, &all, &subset)
    });
    let boundary = shared.for_local(&local.nodes, nodes, &local.tris);
    let holes_filled = match model.options.num("Mesh.RemeshFillHoles") {
        fill if fill != 0.0 && boundary.is_none() => fill_holes(&name, &mut local, fill < 0.0),
        _ => Vec::new(),
    };
    let member_of = members_of_local(model, compound, &local, all.len());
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
    let sizes = crate::timing::time("remesh: size field", || {
        size_fields(model, &name, &local, size.as_ref())
    });
    let opts = RemeshOptions {
        atlas: AtlasOptions {
            max_aspect_ratio: model.options.num("Mesh.RemeshMaxAspectRatio"),
            ..AtlasOptions::default()
        },
        // HARMESH_NO_OPTIMISE=1 shows the stitched charts as they come out of (u,v)
        optimise: std::env::var_os("HARMESH_NO_OPTIMISE").is_none(),
        feature_angle: feature_angle(model),
        boundary: boundary.as_ref(),
        requested: Some(size.as_ref()),
        // as the loop's corrections: not where the size may not go down
        fidelity_insert: matches!(&sizes, control::Sizes::Adapted { field, .. } if field.can_shrink()),
        ..RemeshOptions::default()
    };
    // a spinner on stderr, drawn only when stderr is a terminal
    let bar = indicatif::ProgressBar::new_spinner();
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let progress = |stage: &str| bar.set_message(format!("{name}: {stage}"));
    let remesh = |field: &dyn size::SizeField| {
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
    let input = control::verdict::Input {
        nodes: &local.points,
        tris: &local.tris,
        requested: size.as_ref(),
        fidelity_size: fidelity::fidelity_size(&local.points),
        signature: control::verdict::signature(&local.tris),
    };
    let corrections = model.options.num("Mesh.RemeshFidelityPasses").max(0.0) as usize;
    let say = |m: &str| {
        progress(m);
        log::info(&format!("{name}: {m}"));
    };
    let outcome = control::remesh_until_good(&input, sizes, corrections, &remesh, &say)?;
    let mut out = outcome.mesh;
    if opts.optimise {
        progress("a last repair of the worst faces");
        let repaired = surface::repair_worst(&local.points, &local.tris, size.as_ref(), &mut out);
        if repaired > 0 {
            log::info(&format!(
                "{name}: {repaired} local repair(s) of the faces under kappa {}",
                super::optimise::REPAIR_BELOW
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
    log_result(
        &name,
        (&local.points, &local.tris),
        &out,
        outcome.attempts.len(),
    );
    let kappas = crate::mesh::quality::triangle_kappas(&out.points, &out.tris);
    let report = CompoundReport {
        tag: compound.part_of.unwrap_or(compound.tag),
        part: compound.part_of.map(|_| compound.members.clone()),
        input_triangles: all.len(),
        size: size.uniform(),
        kappa_min: kappas.iter().copied().fold(1.0, f64::min),
        kappa_mean: kappas.iter().sum::<f64>() / kappas.len().max(1) as f64,
        attempts: outcome.attempts,
        kept: outcome.kept,
        holes_filled,
        stages: out.report.clone(),
    };
    let parts = into_entities(compound, &out, &member_of, nodes, shared);
    Ok((parts, report))
}

/// Refuse a compound whose surfaces (`all`: their triangles) are not one
/// manifold: a member with edges of three or more triangles that Merge
/// kept, or members that meet at such edges (solids sharing a face), with
/// the place and what to do.
fn check_manifold(
    model: &Model,
    compound: &Compound,
    all: &[[u32; 3]],
    nodes: &[Point],
) -> Result<()> {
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
    // members that are manifold each can still meet at edges of three or
    // more triangles (solids that share a face)
    let topo = crate::timing::time("remesh: manifold check", || {
        crate::mesh::topology::EdgeTopology::build(all)
    });
    let Some(e) = topo.non_manifold_edges().next() else {
        return Ok(());
    };
    if let Some((a, b, n)) = same_triangles(model, &compound.members) {
        return Err(Error::other(format!(
            "{}: surfaces {a} and {b} are the same {n} triangles (one wall given twice)",
            name
        ))
        .with_hint(format!("leave one of them out (e.g. Surface {b}): the volumes on both sides can share the other, as Surface Loop(1) = {{..., {a}}}; Surface Loop(2) = {{-{a}, ...}};")));
    }
    let [p, q] = topo.edges[e].map(|v| nodes[v as usize]);
    Err(Error::other(format!(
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
    .with_hint("make one compound per closed shell or per surface (e.g. Compound Surface{1}; Compound Surface{2};): the lines they share are meshed once, so their meshes meet node to node"))
}

/// The member surface of each triangle of the local copy: the members'
/// own triangles (the first `own` of them) in order, and a filled hole's
/// cap triangles the member of a triangle at its loop.
fn members_of_local(
    model: &Model,
    compound: &Compound,
    local: &atlas::LocalMesh,
    own: usize,
) -> Vec<Tag> {
    let mut member_of: Vec<Tag> = compound
        .members
        .iter()
        .flat_map(|t| std::iter::repeat_n(*t, model.surfaces[t].triangles.len()))
        .collect();
    if local.tris.len() > own {
        let mut member_at = vec![None; local.points.len()];
        for (t, tri) in local.tris[..own].iter().enumerate() {
            for &v in tri {
                member_at[v as usize].get_or_insert(member_of[t]);
            }
        }
        for t in own..local.tris.len() {
            let m = local.tris[t]
                .iter()
                .find_map(|&v| member_at[v as usize])
                .unwrap_or(compound.members[0]);
            member_of.push(m);
        }
    }
    member_of
}

/// The size fields of the loop: δ lowered by curvature
/// (`Mesh.RemeshChordalError`) and the same with the thickness bound
/// (`Mesh.RemeshThicknessFactor`); δ as it is when both are off.
fn size_fields<'a>(
    model: &Model,
    name: &str,
    local: &'a atlas::LocalMesh,
    size: &'a dyn size::SizeField,
) -> control::Sizes<'a> {
    let chordal = model.options.num("Mesh.RemeshChordalError");
    let thickness = model.options.num("Mesh.RemeshThicknessFactor");
    if chordal <= 0.0 && thickness <= 0.0 {
        return control::Sizes::Fixed(size);
    }
    let limits = size::SizeLimits::from_model(model);
    let adapted_with = |thickness: f64| {
        size::adapted::AdaptedSize::new(
            &local.points,
            &local.tris,
            size,
            chordal,
            thickness,
            limits.min * limits.factor,
        )
    };
    // with no wall thinner than the size, the bounded field is the field
    let (field, bounded) = match (thickness > 0.0).then(|| adapted_with(thickness)) {
        Some(b) if b.thickness_capped() > 0 => (adapted_with(0.0), Some(Box::new(b))),
        Some(b) => (b, None),
        None => (adapted_with(0.0), None),
    };
    let field = Box::new(field);
    log::info(&format!(
        "{}: curvature and thickness refine the size down to {:.6} (chordal error {chordal} x size, thickness factor {thickness}){}",
        name,
        bounded.as_ref().map_or(field.min(), |b| b.min()),
        match bounded.as_ref().map(|b| b.thickness_capped()) {
            Some(n) if n > 0 => format!("; {n} input node(s) lie on walls thinner than the size, meshed at the size first"),
            _ => String::new(),
        }
    ));
    control::Sizes::Adapted { field, bounded }
}

/// The warnings a kept mesh calls for (faces that cross, chart corners with
/// no shared point), and the one line that sums it up. Where the mesh
/// crosses itself, the input (`points`, `tris`) is checked there: if its
/// own faces cross, the mesh follows it and the warning says so.
fn log_result(name: &str, input: (&[Point], &[[u32; 3]]), out: &Remeshed, meshes: usize) {
    let r = &out.report;
    let input_triangles = input.1.len();
    if let Some(p) = r.crossing_at.first() {
        let radius = 2.0 * crate::mesh::stats::mean_edge(&out.points, &out.tris);
        let crossed = input_crossings_near(input.0, input.1, &r.crossing_at, radius);
        let why = if crossed > 0 {
            format!("the input itself crosses there ({crossed} pair(s) of its faces pass through each other: parts that overlap, or a fold), and the mesh follows it; join or part what overlaps in the input")
        } else {
            "a part of the input thinner than the mesh size; a smaller size there (Mesh.MeshSizeMin / a size field) resolves it".to_string()
        };
        log::warn(&format!(
            "{}: the remeshed surface crosses itself at {} face(s), the first near ({:.6}, {:.6}, {:.6}): {why}, and a volume mesh of it will fail",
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
        "{}: {} charts{}, {} triangles -> {} triangles ({} nodes); atlas {:.2} s, lines {:.2} s, points {:.2} s, planar {:.2} s, optimisation {:.2} s; {} input point(s) inserted; {} mesh(es) made",
        name,
        r.charts,
        if r.coarse_triangles > 0 {
            format!(" (on a coarse copy of {} triangles)", r.coarse_triangles)
        } else {
            String::new()
        },
        input_triangles,
        r.triangles,
        r.nodes,
        r.seconds_atlas,
        r.seconds_lines,
        r.seconds_sampling,
        r.seconds_planar,
        r.seconds_optimise,
        r.optimiser.inserted,
        meshes
    ));
}

/// The mesh's triangles as the compound's output entities, on the node
/// pool: points of shared lines are the nodes both sides use, the rest are
/// appended; in place, each triangle goes to the member its origin is on.
fn into_entities(
    compound: &Compound,
    out: &Remeshed,
    member_of: &[Tag],
    nodes: &mut Vec<Point>,
    shared: &shared_lines::SharedLines,
) -> Vec<(Tag, Vec<[u32; 3]>)> {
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
    match compound.style {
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
    }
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

/// How many pairs of the faces of `tris` cross each other within `radius`
/// of one of the first 64 points `at` (a face is near when its bounding box
/// is): whether a mesh crosses itself there because its input does.
fn input_crossings_near(points: &[Point], tris: &[[u32; 3]], at: &[Point], radius: f64) -> usize {
    let at = &at[..at.len().min(64)];
    let box_distance = |lo: Point, hi: Point, q: Point| {
        let d: Point = [0, 1, 2].map(|k| (lo[k] - q[k]).max(q[k] - hi[k]).max(0.0));
        crate::mesh::vec3::norm(d)
    };
    let near = |i: usize| {
        let (lo, hi) = crate::mesh::vec3::bounds(tris[i].map(|v| points[v as usize]));
        at.iter().any(|&q| box_distance(lo, hi, q) <= radius)
    };
    crate::mesh::intersect::crossing_pairs(points, tris, |i| !near(i)).len()
}
