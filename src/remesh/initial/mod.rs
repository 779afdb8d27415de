//! The first mesh of a surface (stages 1–5 of the pipeline): the atlas of
//! charts and their disk maps, the lines (chart boundaries, feature lines,
//! shared boundaries) discretised once, samples in each chart, one (u,v)
//! triangulation per chart, stitched into one mesh on the surface.
//!
//! When a chart's line chords cross in (u,v), the model edges of that chart
//! are discretised more finely and the charts triangulated again; when
//! charts still do not mesh or stitch, the surface is cut into charts again
//! (`atlas_ladder`). A (u,v) triangle that comes out reversed in 3-D gets a
//! sample at its centroid (`unfold_samples`).
//!
//! Input: the surface the charts are built on (the input or its coarse
//! copy), the size field, the options, a closest-point index of it.
//! Output: an `InitialMesh` on it, or why no chart layout meshed.

pub(crate) mod lines;
pub(crate) mod sampling;

use std::collections::HashMap;
use std::time::Instant;

use rayon::prelude::*;

use crate::mesh::planar::{has_topology, triangulate, ChartPoints, PlanarError};
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dist, dot, sub};
use crate::remesh::charts::atlas::{build_atlas_in_patches, Atlas, AtlasOptions};
use crate::remesh::charts::features::feature_patches;
use crate::remesh::charts::harmonic::uv_area;
use crate::remesh::initial::lines::{
    discretise_at_least, discretise_exact, model_edges_ending_at, Discretisation, ModelEdge,
};
use crate::remesh::initial::sampling::{poisson_disk, Sample};
use crate::remesh::kernel::project::SurfaceProjector;
use crate::remesh::multi::shared_lines::BoundaryPoints;
use crate::remesh::params::SAMPLE_SPACING;
use crate::remesh::params::{MAX_FEATURE_COVER, MAX_UNFOLD_ROUNDS};
use crate::remesh::size::SizeField;
use crate::remesh::stage_io::{RemeshOptions, RemeshReport};

/// The stitched mesh before optimisation: points (line points first, then
/// samples), triangles of every chart, and which points must not move.
pub struct InitialMesh {
    pub points: Vec<Point>,
    pub tris: Vec<[u32; 3]>,
    pub locked: Vec<bool>,
    /// Segments of the feature lines, which the optimiser keeps.
    pub fixed_edges: Vec<[u32; 2]>,
}

/// Stages 1–5: atlas, lines, samples, one (u,v) triangulation per chart.
/// When a chart's line chords cross in (u,v), the model edges of that chart
/// are discretised more finely (×2, ×4, then every input node) and the
/// charts are triangulated again; when charts still do not mesh or stitch,
/// the surface is cut into charts again ([`atlas_ladder`]), with a warning
/// that says which chart failed, where, and why.
pub fn initial_mesh(
    nodes: &[Point],
    tris: &[[u32; 3]],
    size: &dyn SizeField,
    opts: &RemeshOptions,
    projector: &SurfaceProjector,
    report: &mut RemeshReport,
) -> Result<InitialMesh, String> {
    let mut first_error = None;
    let ladder = atlas_ladder(opts.atlas);
    for (k, atlas) in ladder.iter().enumerate() {
        let o = RemeshOptions {
            atlas: *atlas,
            ..*opts
        };
        let mut r = report.clone();
        match initial_mesh_with(nodes, tris, size, &o, projector, &mut r) {
            Ok(m) => {
                if let Some(e) = &first_error {
                    crate::log::warn(&format!(
                        "{e}: the surface was cut into {} instead",
                        ATLAS_STEPS[k]
                    ));
                }
                r.atlas_recuts = k;
                *report = r;
                return Ok(m);
            }
            Err(e) => {
                crate::log::debug(&format!("surface cut into {}: {e}", ATLAS_STEPS[k]));
                first_error.get_or_insert(e);
            }
        }
    }
    Err(format!(
        "{} (and again with the surface cut into {} and into {})",
        first_error.unwrap_or_default(),
        ATLAS_STEPS[1],
        ATLAS_STEPS[2]
    ))
}

/// What each step of [`atlas_ladder`] cuts the surface into.
const ATLAS_STEPS: [&str; 3] = ["charts", "disk charts", "smaller disk charts"];

/// The atlases `initial_mesh` tries in turn, until the charts mesh and
/// stitch: the one asked for; then every chart a disk (a hole that a
/// chart's outer chords cut off is the common failure of charts with
/// holes); then disks of an eighth of the triangles (a chart that folds
/// in its map is smaller, and smaller charts fold less).
fn atlas_ladder(first: AtlasOptions) -> [AtlasOptions; 3] {
    let disks = AtlasOptions {
        max_boundary_loops: 1,
        ..first
    };
    let small = AtlasOptions {
        max_chart_triangles: (first.max_chart_triangles / 8).max(64),
        ..disks
    };
    [first, disks, small]
}

/// [`initial_mesh`] with one atlas.
fn initial_mesh_with(
    nodes: &[Point],
    tris: &[[u32; 3]],
    size: &dyn SizeField,
    opts: &RemeshOptions,
    projector: &SurfaceProjector,
    report: &mut RemeshReport,
) -> Result<InitialMesh, String> {
    let clock = Instant::now();
    let patch = patches(nodes, tris, size, opts.feature_angle, report);
    report.patches = patch.iter().copied().max().map_or(0, |m| m as usize + 1);
    report.seconds_features = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let atlas = build_atlas_in_patches(nodes, tris, &patch, opts.atlas)?;
    report.seconds_atlas = clock.elapsed().as_secs_f64();
    report.atlas_cpu = atlas.timings.clone();
    report.charts = atlas.charts.len();

    let clock = Instant::now();
    let shared_end = |v: u32| opts.boundary.is_some_and(|b| b.ends.contains(&v));
    let edges = model_edges_ending_at(tris, &atlas.chart_of, &shared_end);
    report.model_edges = edges.len();
    let chart_patch = |c: u32| patch[atlas.charts[c as usize].triangles[0] as usize];
    let is_feature: Vec<bool> = edges
        .iter()
        .map(|e| {
            e.charts
                .1
                .is_some_and(|b| chart_patch(b) != chart_patch(e.charts.0))
        })
        .collect();
    report.feature_lines = is_feature.iter().filter(|&&f| f).count();
    let mut refine = vec![1u32; edges.len()];
    let first = build_lines(&edges, &is_feature, nodes, size, &refine, opts.boundary);
    report.seconds_lines = clock.elapsed().as_secs_f64();

    let clock = Instant::now();
    let mut samples = poisson_disk(nodes, tris, projector, size, &first.points, SAMPLE_SPACING);
    report.samples = samples.len();
    report.seconds_sampling = clock.elapsed().as_secs_f64();

    let clock = Instant::now();
    let local_index = local_indices(&atlas);
    let signs = orientations(&atlas);
    let mut lines = first;
    let mut unfold_rounds = 0;
    for attempt in 0.. {
        const MAX_REFINEMENTS: usize = 6;
        let first_sample = lines.points.len() as u32;
        let per_chart = chart_points(
            &atlas,
            &edges,
            &lines,
            &local_index,
            &samples,
            tris,
            first_sample,
        );
        let results = triangulate_charts(&atlas, &per_chart, &signs);
        let crossing: Vec<usize> = results
            .iter()
            .enumerate()
            .filter(|(_, r)| {
                matches!(
                    r,
                    Err(PlanarError::Crossing(_) | PlanarError::Topology { .. })
                )
            })
            .map(|(c, _)| c)
            .collect();
        if !crossing.is_empty() && attempt < MAX_REFINEMENTS {
            refine_lines_of(&edges, &crossing, &mut refine);
            lines = build_lines(&edges, &is_feature, nodes, size, &refine, opts.boundary);
            continue;
        }
        let (mut out_tris, tri_chart) = join_charts(&atlas, results, opts.boundary.is_some())?;
        // A (u,v) triangle that spans a region where the surface turns a lot
        // can come out reversed in 3-D; a point at its (u,v) centroid, lifted
        // onto the input, splits it, and the charts are triangulated again.
        if unfold_rounds < MAX_UNFOLD_ROUNDS {
            let extra = unfold_samples(
                &atlas,
                &per_chart,
                &out_tris,
                &tri_chart,
                &lines.points,
                &samples,
                nodes,
                tris,
                &local_index,
                projector,
            );
            if !extra.is_empty() {
                report.unfold_samples += extra.len();
                samples.extend(extra);
                unfold_rounds += 1;
                continue;
            }
        }
        // Two small charts can meet at two separate corners and both choose
        // the chord between them as a diagonal: that edge then has four faces.
        // Flipping the diagonal inside one of the charts resolves it.
        let point_of = |v: u32| {
            let v = v as usize;
            lines
                .points
                .get(v)
                .copied()
                .unwrap_or_else(|| samples[v - lines.points.len()].point)
        };
        resolve_shared_diagonals(&mut out_tris, &tri_chart).map_err(|(e, [a, b])| {
            let (p, q) = (point_of(a), point_of(b));
            format!(
                "charts overlap after stitching: {e} between ({:.6}, {:.6}, {:.6}) and ({:.6}, {:.6}, {:.6})",
                p[0], p[1], p[2], q[0], q[1], q[2]
            )
        })?;
        report.line_points = lines.points.len();
        report.unshared_corners = lines.unshared_corners.clone();
        report.initial_triangles = out_tris.len();
        report.seconds_planar = clock.elapsed().as_secs_f64();
        return Ok(assemble(lines, &samples, &edges, &is_feature, out_tris));
    }
    unreachable!("the loop returns")
}

/// The feature patch of each input triangle (`features::feature_patches`
/// at `feature_angle`); one patch when no feature lines are asked for, or
/// when sharp edges are everywhere (then `report.features_ignored`).
fn patches(
    nodes: &[Point],
    tris: &[[u32; 3]],
    size: &dyn SizeField,
    feature_angle: Option<f64>,
    report: &mut RemeshReport,
) -> Vec<u32> {
    match feature_angle {
        Some(angle) if angle > 0.0 => {
            let d0 = size
                .uniform()
                .unwrap_or_else(|| size.size(nodes.first().copied().unwrap_or([0.0; 3])));
            feature_patches(nodes, tris, angle, d0, MAX_FEATURE_COVER).unwrap_or_else(|| {
                report.features_ignored = true;
                vec![0; tris.len()]
            })
        }
        _ => vec![0; tris.len()],
    }
}

/// Per chart: input node → its index in the chart's local mesh.
fn local_indices(atlas: &Atlas) -> Vec<HashMap<u32, u32>> {
    atlas
        .charts
        .iter()
        .map(|c| {
            c.local
                .nodes
                .iter()
                .enumerate()
                .map(|(i, &g)| (g, i as u32))
                .collect()
        })
        .collect()
}

/// Per chart: the sign of its map's (u,v) area (+1 where the disk keeps
/// the surface's orientation, −1 where it mirrors it).
fn orientations(atlas: &Atlas) -> Vec<f64> {
    atlas
        .charts
        .iter()
        .map(|chart| {
            let signed: f64 = chart
                .local
                .tris
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|v| chart.map.uv[v as usize]);
                    uv_area(a, b, c)
                })
                .sum();
            signed.signum()
        })
        .collect()
}

/// Each chart's (u,v) triangulation, checked to have the chart's genus and
/// boundary loops.
fn triangulate_charts(
    atlas: &Atlas,
    per_chart: &[ChartPoints],
    signs: &[f64],
) -> Vec<Result<Vec<[u32; 3]>, PlanarError>> {
    per_chart
        .par_iter()
        .enumerate()
        .map(|(c, cp)| {
            let (t, _) = triangulate(cp, signs[c])?;
            let chart = &atlas.charts[c];
            has_topology(&t, chart.genus, chart.boundary_loops)?;
            Ok(t)
        })
        .collect()
}

/// Discretise the model edges of the charts in `failed` more finely: ×2,
/// ×4, then at every input node (`refine` 0).
fn refine_lines_of(edges: &[ModelEdge], failed: &[usize], refine: &mut [u32]) {
    for (e, edge) in edges.iter().enumerate() {
        let touches = failed
            .iter()
            .any(|&c| edge.charts.0 as usize == c || edge.charts.1 == Some(c as u32));
        if touches {
            refine[e] = if refine[e] >= 4 { 0 } else { refine[e] * 2 };
        }
    }
}

/// The charts' triangles in one list, with the chart of each; the first
/// chart that did not triangulate is the error, with where it is.
/// `shared_boundary`: the surface's boundary takes points of a shared line.
fn join_charts(
    atlas: &Atlas,
    results: Vec<Result<Vec<[u32; 3]>, PlanarError>>,
    shared_boundary: bool,
) -> Result<(Vec<[u32; 3]>, Vec<usize>), String> {
    let mut out_tris = Vec::new();
    let mut tri_chart = Vec::new();
    for (c, r) in results.into_iter().enumerate() {
        let t = r.map_err(|e| {
            let shared = if shared_boundary && matches!(e, PlanarError::Crossing(_)) {
                " (its boundary takes the points of a line shared with a surface remeshed apart, which cannot be refined on one side only; a smaller mesh size puts more points on it)"
            } else {
                ""
            };
            // where it is: the middle of its input nodes
            let pts = &atlas.charts[c].local.points;
            let mid = pts.iter().fold([0.0; 3], |m, p| [m[0] + p[0], m[1] + p[1], m[2] + p[2]]);
            let n = pts.len().max(1) as f64;
            format!(
                "chart {c} (around ({:.6}, {:.6}, {:.6})): {e}{shared}",
                mid[0] / n,
                mid[1] / n,
                mid[2] / n
            )
        })?;
        tri_chart.extend(std::iter::repeat_n(c, t.len()));
        out_tris.extend(t);
    }
    Ok((out_tris, tri_chart))
}

/// The stitched mesh: the lines' points (locked where on the input's
/// boundary) then the samples, the charts' triangles, and the feature
/// lines' segments (which the optimiser keeps).
fn assemble(
    lines: Lines,
    samples: &[Sample],
    edges: &[ModelEdge],
    is_feature: &[bool],
    tris: Vec<[u32; 3]>,
) -> InitialMesh {
    let mut points = lines.points;
    let mut locked = lines.locked;
    for s in samples {
        points.push(s.point);
        locked.push(false);
    }
    let fixed_edges = lines
        .ids
        .iter()
        .zip(is_feature)
        .zip(edges)
        .filter(|((_, &f), _)| f)
        .flat_map(|((ids, _), e)| {
            let mut segs: Vec<[u32; 2]> = ids.windows(2).map(|w| [w[0], w[1]]).collect();
            if e.closed {
                segs.push([ids[ids.len() - 1], ids[0]]);
            }
            segs
        })
        .collect();
    InitialMesh {
        points,
        tris,
        locked,
        fixed_edges,
    }
}

/// See the call site: for every edge with four faces from two charts, flip
/// it within the second chart.
fn resolve_shared_diagonals(
    tris: &mut [[u32; 3]],
    tri_chart: &[usize],
) -> Result<(), (String, [u32; 2])> {
    use crate::mesh::topology::EdgeTopology;
    let topo = EdgeTopology::build(tris);
    let bad: Vec<usize> = topo.non_manifold_edges().collect();
    if bad.is_empty() {
        return Ok(());
    }
    let mut existing: std::collections::HashSet<[u32; 2]> = topo.edges.iter().copied().collect();
    for e in bad {
        let [a, b] = topo.edges[e];
        let faces = topo.tris_of(e);
        let last_chart = faces
            .iter()
            .map(|&t| tri_chart[t as usize])
            .max()
            .expect("faces");
        let pair: Vec<u32> = faces
            .iter()
            .copied()
            .filter(|&t| tri_chart[t as usize] == last_chart)
            .collect();
        if faces.len() != 4 || pair.len() != 2 {
            let mut charts: Vec<usize> = faces.iter().map(|&t| tri_chart[t as usize]).collect();
            charts.dedup();
            return Err((
                format!("an edge of {} faces (charts {charts:?})", faces.len()),
                [a, b],
            ));
        }
        let apex = |t: u32| {
            tris[t as usize]
                .into_iter()
                .find(|&v| v != a && v != b)
                .expect("apex")
        };
        let (f1, f2) = (pair[0] as usize, pair[1] as usize);
        let (c, d) = (apex(f1 as u32), apex(f2 as u32));
        if existing.contains(&[c.min(d), c.max(d)]) {
            return Err(("an edge of 4 faces whose flip exists too".into(), [a, b]));
        }
        // f1 = (x, y, c) with x→y one direction of the edge; f2 runs y→x
        let t1 = tris[f1];
        let k = (0..3)
            .find(|&k| t1[(k + 2) % 3] == c)
            .expect("apex in face");
        let (x, y) = (t1[k], t1[(k + 1) % 3]);
        tris[f1] = [x, d, c];
        tris[f2] = [y, c, d];
        existing.insert([c.min(d), c.max(d)]);
    }
    Ok(())
}

/// The discretised model edges: points (corners shared), which are locked
/// (on the input boundary), and each edge's point ids and locations.
#[derive(Clone)]
struct Lines {
    points: Vec<Point>,
    locked: Vec<bool>,
    ids: Vec<Vec<u32>>,
    disc: Vec<Discretisation>,
    /// See `RemeshReport::unshared_corners`.
    unshared_corners: Vec<Point>,
}

/// `refine[e]`: 1, 2, 4 = that many times N segments; 0 = every input node.
/// Boundary edges on a shared line take its points instead (`boundary`).
fn build_lines(
    edges: &[ModelEdge],
    is_feature: &[bool],
    nodes: &[Point],
    size: &dyn SizeField,
    refine: &[u32],
    boundary: Option<&BoundaryPoints>,
) -> Lines {
    let mut lines = Lines {
        points: Vec::new(),
        locked: Vec::new(),
        ids: Vec::with_capacity(edges.len()),
        disc: Vec::with_capacity(edges.len()),
        unshared_corners: Vec::new(),
    };
    let ends = |e: &ModelEdge| {
        let (a, b) = (e.vertices[0], *e.vertices.last().expect("edge vertices"));
        (a.min(b), a.max(b))
    };
    let mut same_ends: HashMap<(u32, u32), usize> = HashMap::new();
    for e in edges.iter().filter(|e| !e.closed) {
        *same_ends.entry(ends(e)).or_default() += 1;
    }
    let mut prescribed = vec![false; edges.len()];
    let mut discs: Vec<Discretisation> = Vec::with_capacity(edges.len());
    for (e, edge) in edges.iter().enumerate() {
        let shared = boundary
            .filter(|_| edge.charts.1.is_none())
            .and_then(|b| b.discretisation(edge, nodes));
        if let Some(d) = shared {
            prescribed[e] = true;
            discs.push(d);
            continue;
        }
        let min_segments = if edge.closed || ends(edge).0 == ends(edge).1 {
            3
        } else if same_ends[&ends(edge)] > 1 {
            2
        } else {
            1
        };
        discs.push(match refine[e] {
            0 => discretise_exact(edge, nodes),
            k => discretise_at_least(edge, nodes, &Scaled(size, 1.0 / k as f64), min_segments),
        });
    }
    let (corner_at, unshared) = boundary.map_or_else(Default::default, |b| {
        shared_corners(edges, &prescribed, &mut discs, b, nodes)
    });
    lines.unshared_corners = unshared;
    let mut corner: HashMap<u32, u32> = HashMap::new();
    for ((e, edge), d) in edges.iter().enumerate().zip(discs) {
        let on_boundary = edge.charts.1.is_none() || is_feature[e];
        let n = d.points.len();
        let mut ids = Vec::with_capacity(n);
        for (k, &p) in d.points.iter().enumerate() {
            let end_vertex = if edge.closed {
                None
            } else if k == 0 {
                Some(edge.vertices[0])
            } else if k + 1 == n {
                Some(*edge.vertices.last().expect("edge vertices"))
            } else {
                None
            };
            let push = |lines: &mut Lines| {
                lines.points.push(p);
                lines.locked.push(false);
                (lines.points.len() - 1) as u32
            };
            let id = match end_vertex {
                Some(v) => match corner.get(&v) {
                    Some(&id) => id,
                    None => {
                        let id = push(&mut lines);
                        corner.insert(v, id);
                        id
                    }
                },
                None => push(&mut lines),
            };
            if on_boundary {
                lines.locked[id as usize] = true;
            }
            ids.push(id);
        }
        lines.ids.push(ids);
        lines.disc.push(d);
    }
    for (v, p) in corner_at {
        if let Some(&id) = corner.get(&v) {
            lines.points[id as usize] = p;
        }
    }
    lines
}

/// Where the corners of shared boundary pieces go. A corner that is a point
/// of the shared line stays at its input node, exactly (the other side has
/// the same node). A corner inside the line (where two charts' interface
/// meets it) takes the place of the nearest point of a piece it ends, which
/// that piece then drops: both sides keep the same points, the interface
/// ends a fraction of δ along the boundary from its input node, and in
/// (u,v) the corner stays where it was, so the chart's polygon keeps its
/// order.
fn shared_corners(
    edges: &[ModelEdge],
    prescribed: &[bool],
    discs: &mut [Discretisation],
    boundary: &BoundaryPoints,
    nodes: &[Point],
) -> (HashMap<u32, Point>, Vec<Point>) {
    // the open shared pieces by their end nodes: (piece, index of the inner
    // point next to that end)
    // (and the corners in the order the pieces name them)
    let mut ending_at: HashMap<u32, Vec<(usize, bool)>> = HashMap::new();
    let mut corners: Vec<u32> = Vec::new();
    for (e, edge) in edges.iter().enumerate() {
        if prescribed[e] && !edge.closed {
            let ends = [
                edge.vertices[0],
                *edge.vertices.last().expect("edge vertices"),
            ];
            for (v, at_start) in ends.into_iter().zip([true, false]) {
                let pieces = ending_at.entry(v).or_default();
                if pieces.is_empty() {
                    corners.push(v);
                }
                pieces.push((e, at_start));
            }
        }
    }
    let mut at: HashMap<u32, Point> = HashMap::new();
    let mut unshared = Vec::new();
    for v in corners {
        if boundary.at_node.contains(&v) {
            at.insert(v, nodes[v as usize]);
            continue;
        }
        // the nearest inner point of a shared piece ending at v
        let mut best: Option<(f64, usize, usize)> = None;
        for &(f, at_start) in &ending_at[&v] {
            let n = discs[f].points.len();
            if n < 3 {
                continue;
            }
            let k = if at_start { 1 } else { n - 2 };
            let d = dist(discs[f].points[k], nodes[v as usize]);
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, f, k));
            }
        }
        match best {
            Some((_, f, k)) => {
                let d = &mut discs[f];
                at.insert(v, d.points.remove(k));
                d.location.remove(k);
                d.segments -= 1;
            }
            None => unshared.push(nodes[v as usize]),
        }
    }
    (at, unshared)
}

/// A size field scaled by a constant.
struct Scaled<'a>(&'a dyn SizeField, f64);

impl SizeField for Scaled<'_> {
    fn size(&self, p: Point) -> f64 {
        self.0.size(p) * self.1
    }
}

/// For every output triangle whose 3-D normal opposes the input normals at
/// its corners, a sample at its (u,v) centroid lifted onto the input.
#[allow(clippy::too_many_arguments)]
fn unfold_samples(
    atlas: &Atlas,
    per_chart: &[ChartPoints],
    out_tris: &[[u32; 3]],
    tri_chart: &[usize],
    line_points: &[Point],
    samples: &[Sample],
    nodes: &[Point],
    tris: &[[u32; 3]],
    local_index: &[HashMap<u32, u32>],
    projector: &SurfaceProjector,
) -> Vec<Sample> {
    let first_sample = line_points.len();
    let position = |id: u32| {
        let i = id as usize;
        if i < first_sample {
            line_points[i]
        } else {
            samples[i - first_sample].point
        }
    };
    let corner_normal = |id: u32| {
        let i = id as usize;
        let t = if i < first_sample {
            projector.project(line_points[i], None).triangle
        } else {
            samples[i - first_sample].triangle
        };
        projector.normal(t)
    };
    let flipped: Vec<usize> = (0..out_tris.len())
        .into_par_iter()
        .filter(|&f| {
            let t = out_tris[f];
            let [a, b, c] = t.map(position);
            let n = cross(sub(b, a), sub(c, a));
            let reference = t
                .map(corner_normal)
                .into_iter()
                .fold([0.0; 3], |s, m| [s[0] + m[0], s[1] + m[1], s[2] + m[2]]);
            dot(n, reference) < 0.0
        })
        .collect();
    let mut extra = Vec::new();
    for f in flipped {
        let c = tri_chart[f];
        let cp = &per_chart[c];
        let uv_of = |id: u32| cp.ids.iter().position(|&x| x == id).map(|k| cp.uv[k]);
        let Some(corners) = out_tris[f]
            .map(uv_of)
            .into_iter()
            .collect::<Option<Vec<_>>>()
        else {
            continue;
        };
        let centre = [0, 1].map(|j| (corners[0][j] + corners[1][j] + corners[2][j]) / 3.0);
        let chart = &atlas.charts[c];
        let uv = &chart.map.uv;
        for &t in &chart.triangles {
            let tri = tris[t as usize];
            let [p, q, r] = tri.map(|v| uv[local_index[c][&v] as usize]);
            let area = uv_area(p, q, r);
            if area == 0.0 {
                continue;
            }
            let bary = [
                uv_area(centre, q, r) / area,
                uv_area(p, centre, r) / area,
                uv_area(p, q, centre) / area,
            ];
            if bary.iter().all(|&w| w >= -1e-12) {
                let [x, y, z] = tri.map(|v| nodes[v as usize]);
                let point = [0, 1, 2].map(|k| bary[0] * x[k] + bary[1] * y[k] + bary[2] * z[k]);
                extra.push(Sample {
                    point,
                    triangle: t,
                    bary,
                });
                break;
            }
        }
    }
    extra
}

/// Each chart's points in its (u,v) plane: its lines' points (located on the
/// mapped polyline) with the line segments as constraints, and its samples.
fn chart_points(
    atlas: &Atlas,
    edges: &[ModelEdge],
    lines: &Lines,
    local_index: &[HashMap<u32, u32>],
    samples: &[Sample],
    tris: &[[u32; 3]],
    first_sample: u32,
) -> Vec<ChartPoints> {
    let mut per_chart: Vec<ChartPoints> = vec![ChartPoints::default(); atlas.charts.len()];
    let mut slot: Vec<HashMap<u32, usize>> = vec![HashMap::new(); atlas.charts.len()];
    for (ei, e) in edges.iter().enumerate() {
        let ids = &lines.ids[ei];
        let d = &lines.disc[ei];
        for chart in std::iter::once(e.charts.0).chain(e.charts.1) {
            let c = chart as usize;
            let uv = &atlas.charts[c].map.uv;
            let local = &local_index[c];
            let cp = &mut per_chart[c];
            let mut idx = Vec::with_capacity(ids.len());
            for (k, &id) in ids.iter().enumerate() {
                let (seg, t) = d.location[k];
                let v0 = e.vertices[seg];
                let v1 = e.vertices[(seg + 1) % e.vertices.len()];
                let (a, b) = (uv[local[&v0] as usize], uv[local[&v1] as usize]);
                let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                let i = *slot[c].entry(id).or_insert_with(|| {
                    cp.ids.push(id);
                    cp.uv.push(p);
                    cp.ids.len() - 1
                });
                idx.push(i);
            }
            for w in idx.windows(2) {
                cp.segments.push([w[0], w[1]]);
            }
            if e.closed {
                cp.segments.push([idx[idx.len() - 1], idx[0]]);
            }
        }
    }
    for (k, s) in samples.iter().enumerate() {
        let c = atlas.chart_of[s.triangle as usize] as usize;
        let uv = &atlas.charts[c].map.uv;
        let tri = tris[s.triangle as usize].map(|v| uv[local_index[c][&v] as usize]);
        let p = [0, 1].map(|j| (0..3).map(|i| s.bary[i] * tri[i][j]).sum::<f64>());
        per_chart[c].ids.push(first_sample + k as u32);
        per_chart[c].uv.push(p);
    }
    per_chart
}
