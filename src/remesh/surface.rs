//! The compound-remesh pipeline on one triangulated surface:
//! atlas → lines → interior samples → (u,v) triangulation per chart →
//! stitched mesh → optimisation on the input surface.
//!
//! Input: nodes and triangles (one manifold surface, possibly several
//! components), a size field. Output: the new nodes and triangles, every node
//! on the input surface, with the input's orientation, genus and boundary loops.

use std::time::Instant;

use crate::mesh::grid::cell_size;
use crate::mesh::vec3::Point;
use crate::remesh::initial::initial_mesh;
use crate::remesh::kernel::edit_mesh::EditMesh;
use crate::remesh::kernel::project::SurfaceProjector;
use crate::remesh::optimise::{Optimiser, REPAIR_BELOW};
use crate::remesh::params::PROJECTOR_CELL;
use crate::remesh::params::{SNAP_INPUT_BEYOND, UNTANGLE_ROUNDS};
use crate::remesh::size::SizeField;
pub use crate::remesh::stage_io::{RemeshOptions, RemeshReport};

pub struct Remeshed {
    pub points: Vec<Point>,
    pub tris: Vec<[u32; 3]>,
    /// For each output triangle, an input triangle under its centroid.
    pub origin: Vec<u32>,
    pub report: RemeshReport,
    /// The nodes the optimiser's moves keep (the input's boundary and
    /// feature lines) and the feature segments, as the optimiser left
    /// them: what [`repair_worst`] takes the mesh up again with.
    pub locked: Vec<bool>,
    pub fixed_edges: Vec<[u32; 2]>,
}

/// Remesh a surface at the size `size`. `progress` is told the name of each
/// stage as it starts (for a progress display).
pub fn remesh_surface(
    nodes: &[Point],
    tris: &[[u32; 3]],
    size: &dyn SizeField,
    opts: &RemeshOptions,
    progress: &dyn Fn(&str),
) -> Result<Remeshed, String> {
    let mut report = RemeshReport::default();
    let delta0 = size.size(nodes.first().copied().unwrap_or([0.0; 3]));
    let projector = crate::timing::time("remesh: closest-point index", || {
        SurfaceProjector::new(nodes, tris, cell_size(nodes, tris, delta0 * PROJECTOR_CELL))
    });
    progress("atlas, lines, points, (u,v) triangulations");
    let coarse = crate::timing::time("remesh: coarse copy", || {
        let requested = opts.requested.unwrap_or(size);
        opts.boundary
            .is_none()
            .then(|| {
                crate::remesh::charts::coarse::for_atlas(
                    nodes,
                    tris,
                    size,
                    requested,
                    opts.feature_angle,
                )
            })
            .flatten()
    });
    let initial = match &coarse {
        Some(copy) => {
            report.coarse_triangles = copy.tris.len();
            let on_copy = SurfaceProjector::new(
                &copy.points,
                &copy.tris,
                cell_size(&copy.points, &copy.tris, delta0 * PROJECTOR_CELL),
            );
            initial_mesh(&copy.points, &copy.tris, size, opts, &on_copy, &mut report).or_else(
                |e| {
                    crate::log::debug(&format!(
                        "the charts of the coarse copy did not mesh ({e}): charting the input"
                    ));
                    report.coarse_triangles = 0;
                    initial_mesh(nodes, tris, size, opts, &projector, &mut report)
                },
            )?
        }
        None => initial_mesh(nodes, tris, size, opts, &projector, &mut report)?,
    };
    progress("optimisation on the input surface");

    // optimisation on the input surface
    let clock = Instant::now();
    let mut mesh = EditMesh::new(initial.points, initial.tris, initial.locked);
    mesh.fixed_edges = initial
        .fixed_edges
        .iter()
        .map(|&[a, b]| [a.min(b), a.max(b)])
        .collect();
    let mut opt = Optimiser::new(mesh, &projector, size);
    opt.fidelity_size = crate::remesh::size::fidelity::fidelity_size(nodes);
    opt.requested = opts.requested;
    if opts.optimise {
        opt.run(opts.rounds);
        for _ in 0..3 {
            let snapped = opt.snap_to_far_input(nodes, SNAP_INPUT_BEYOND);
            let split = opt.split_deviating_faces();
            if snapped + split == 0 {
                break;
            }
            opt.improve_quality();
        }
        // what the snaps and splits could not reach becomes a node
        if opts.fidelity_insert {
            let requested = opts.requested.unwrap_or(size);
            let fidelity = opt.fidelity_size;
            opt.insert_far_input(nodes, tris, &|p| {
                crate::remesh::size::fidelity::hausdorff_target(requested.size(p), fidelity)
            });
        }
        // the caller warns, for the mesh it keeps (a trial mesh may cross)
        let crossing = opt.untangle(UNTANGLE_ROUNDS);
        report.crossing_at = crossing
            .iter()
            .map(|&f| {
                let [a, b, c] = opt.mesh.face_points(f);
                [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
            })
            .collect();
    }
    let (points, tris_out, old) = opt.mesh.compact();
    let (locked, fixed_edges) = constraints_after_compact(&opt.mesh, &old);
    report.optimiser = opt.stats.clone();
    report.seconds_optimise = clock.elapsed().as_secs_f64();
    let origin = origins(&projector, &points, &tris_out);
    report.triangles = tris_out.len();
    report.nodes = points.len();
    record_stage_times(&report);
    Ok(Remeshed {
        points,
        tris: tris_out,
        origin,
        report,
        locked,
        fixed_edges,
    })
}

/// For each triangle, the input triangle under its centroid.
fn origins(projector: &SurfaceProjector, points: &[Point], tris: &[[u32; 3]]) -> Vec<u32> {
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| points[v as usize]);
            let g = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
            projector.project(g, None).triangle
        })
        .collect()
}

/// The locked flags and feature segments of `mesh`, renumbered as
/// `compact` renumbered its nodes (`old`: the old index of each kept one).
fn constraints_after_compact(mesh: &EditMesh, old: &[u32]) -> (Vec<bool>, Vec<[u32; 2]>) {
    let mut new_id = vec![u32::MAX; mesh.points.len()];
    for (i, &v) in old.iter().enumerate() {
        new_id[v as usize] = i as u32;
    }
    let locked = old.iter().map(|&v| mesh.locked[v as usize]).collect();
    let mut fixed: Vec<[u32; 2]> = mesh
        .fixed_edges
        .iter()
        .map(|e| e.map(|v| new_id[v as usize]))
        .filter(|e| !e.contains(&u32::MAX))
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    fixed.sort_unstable();
    (locked, fixed)
}

/// The last step, on the mesh that is kept (after the remesh loop, whose
/// choice it must not change): the faces under
/// κ 0.7 get the guarded repair of `optimise/worst_repair.rs`; not on a
/// mesh that crosses itself (it fails the volume anyway). `nodes`/`tris`:
/// the input; `requested`: δ as asked. Returns how many faces were repaired.
pub fn repair_worst(
    nodes: &[Point],
    tris: &[[u32; 3]],
    requested: &dyn SizeField,
    m: &mut Remeshed,
) -> usize {
    let bad = crate::mesh::quality::triangle_kappas(&m.points, &m.tris)
        .into_iter()
        .any(|k| k < REPAIR_BELOW);
    if !bad || !m.report.crossing_at.is_empty() || tris.is_empty() {
        return 0;
    }
    let clock = Instant::now();
    let delta0 = requested.size(nodes[0]);
    let projector =
        SurfaceProjector::new(nodes, tris, cell_size(nodes, tris, delta0 * PROJECTOR_CELL));
    let mut locked = m.locked.clone();
    locked.resize(m.points.len(), false);
    let mut mesh = EditMesh::new(m.points.clone(), m.tris.clone(), locked);
    mesh.fixed_edges = m.fixed_edges.iter().copied().collect();
    let mut opt = Optimiser::new(mesh, &projector, requested);
    let fidelity = crate::remesh::size::fidelity::fidelity_size(nodes);
    opt.fidelity_size = fidelity;
    opt.requested = Some(requested);
    let target = |p| crate::remesh::size::fidelity::hausdorff_target(requested.size(p), fidelity);
    let repaired = opt.repair_worst_faces(&target);
    if repaired > 0 {
        let (points, tris_out, old) = opt.mesh.compact();
        (m.locked, m.fixed_edges) = constraints_after_compact(&opt.mesh, &old);
        m.origin = origins(&projector, &points, &tris_out);
        m.report.triangles = tris_out.len();
        m.report.nodes = points.len();
        (m.points, m.tris) = (points, tris_out);
        m.report.optimiser.worst_repaired += repaired;
    }
    crate::timing::record("remesh: worst-face repair", clock.elapsed().as_secs_f64());
    repaired
}

/// Add this surface's stage times to the process-wide list ([`crate::timing`]).
fn record_stage_times(r: &RemeshReport) {
    use crate::timing::record;
    record("remesh: feature lines", r.seconds_features);
    record("remesh: atlas (wall)", r.seconds_atlas);
    record(
        "remesh: atlas: topology, genus, boxes (cpu)",
        r.atlas_cpu.judge,
    );
    record(
        "remesh: atlas: dual graph + METIS (cpu)",
        r.atlas_cpu.partition,
    );
    record("remesh: atlas: harmonic maps (cpu)", r.atlas_cpu.map);
    record("remesh: line meshing", r.seconds_lines);
    record("remesh: interior points", r.seconds_sampling);
    record("remesh: planar meshing", r.seconds_planar);
    record("remesh: optimisation", r.seconds_optimise);
}

#[cfg(test)]
mod tests;
