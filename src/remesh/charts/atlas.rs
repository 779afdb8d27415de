//! The atlas (steps 1–4 of the paper): split a surface recursively with METIS
//! until every part is a chart — edge-connected, genus 0, at least one boundary
//! loop, aspect ratio η = H/D below the limit (H: largest extent of the chart's
//! oriented bounding box, D: that of its largest boundary loop) — and has a
//! one-to-one map onto the unit disk (harmonic first, mean-value weights as
//! the fallback).
//!
//! Input: nodes and triangles of one surface. Output: the charts, each with its
//! triangles (indices into the input), topology, η and map.

use crate::mesh::obb::obb;
use crate::mesh::topology::{boundary_loops, component_topology, components, EdgeTopology};
use crate::mesh::vec3::Point;
use crate::remesh::charts::harmonic::{map_to_disk, DiskMap, Weights};
use crate::remesh::charts::partition;

#[derive(Debug, Clone, Copy)]
pub struct AtlasOptions {
    /// Largest accepted η = H/D (`Mesh.RemeshMaxAspectRatio`, default 4).
    pub max_aspect_ratio: f64,
    /// Stop splitting beyond this many charts (a safety net).
    pub max_charts: usize,
    /// Larger parts are split even when they qualify: the sparse Cholesky of
    /// a disk map costs about n^1.7 (65k triangles 0.12 s, 590k 3.8–7.6 s),
    /// so bounded charts keep the atlas linear in the input size, and they
    /// give the threads more than one chart to share.
    pub max_chart_triangles: usize,
    /// Parts with more boundary loops than this are split (1: every chart
    /// is a disk). Charts with holes map well as a rule; a disk chart is
    /// what `surface::initial_mesh` falls back to where one does not.
    pub max_boundary_loops: usize,
}

impl Default for AtlasOptions {
    fn default() -> Self {
        AtlasOptions {
            max_aspect_ratio: 4.0,
            max_charts: 100_000,
            max_chart_triangles: 100_000,
            max_boundary_loops: usize::MAX,
        }
    }
}

/// A chart's triangles in local numbering.
#[derive(Debug, Clone)]
pub struct LocalMesh {
    /// Local node → node of the input.
    pub nodes: Vec<u32>,
    pub points: Vec<Point>,
    pub tris: Vec<[u32; 3]>,
}

pub fn extract(nodes: &[Point], tris: &[[u32; 3]], subset: &[u32]) -> LocalMesh {
    let mut map: rustc_hash::FxHashMap<u32, u32> = Default::default();
    map.reserve(subset.len() / 2 + 3);
    let mut local_nodes = Vec::new();
    let mut local_tris = Vec::with_capacity(subset.len());
    for &t in subset {
        local_tris.push(tris[t as usize].map(|v| {
            *map.entry(v).or_insert_with(|| {
                local_nodes.push(v);
                (local_nodes.len() - 1) as u32
            })
        }));
    }
    let points = local_nodes.iter().map(|&v| nodes[v as usize]).collect();
    LocalMesh {
        nodes: local_nodes,
        points,
        tris: local_tris,
    }
}

#[derive(Debug, Clone)]
pub struct Chart {
    /// Triangles of the chart, as indices into the input triangles.
    pub triangles: Vec<u32>,
    pub local: LocalMesh,
    pub genus: f64,
    pub boundary_loops: usize,
    pub aspect_ratio: f64,
    pub map: DiskMap,
    pub solve_seconds: f64,
}

#[derive(Debug, Clone)]
pub struct Atlas {
    pub charts: Vec<Chart>,
    /// Chart of every input triangle.
    pub chart_of: Vec<u32>,
    pub timings: Timings,
}

/// Seconds spent in each stage of `build_atlas`.
#[derive(Debug, Clone, Default)]
pub struct Timings {
    /// Topology, genus, oriented bounding boxes of the candidates.
    pub judge: f64,
    /// Dual graphs and METIS.
    pub partition: f64,
    /// Assembly and solution of the disk maps (including rejected attempts).
    pub map: f64,
}

/// Why a candidate part is not (yet) a chart.
#[derive(Debug, Clone, PartialEq)]
enum Verdict {
    Accept,
    /// Split into this many parts.
    Split(usize),
}

/// η = H / D from oriented bounding boxes.
pub fn aspect_ratio(local: &LocalMesh, loops: &[Vec<u32>]) -> f64 {
    let h = obb(&local.points).map(|b| b.max_extent()).unwrap_or(0.0);
    let d = loops
        .iter()
        .filter_map(|l| {
            obb(&l
                .iter()
                .map(|&i| local.points[i as usize])
                .collect::<Vec<_>>())
            .map(|b| b.max_extent())
        })
        .fold(0.0, f64::max);
    if d <= 0.0 {
        f64::INFINITY
    } else {
        h / d
    }
}

fn judge(local: &LocalMesh, opts: &AtlasOptions) -> (Verdict, f64, usize, f64) {
    let topo = EdgeTopology::build(&local.tris);
    let comps = component_topology(&local.tris, &topo);
    let manifold = topo.non_manifold_edges().next().is_none();
    let genus: f64 = comps.iter().map(|c| c.genus).sum();
    let n_loops: usize = comps.iter().map(|c| c.boundary_loops).sum();
    if comps.len() != 1 || !manifold {
        return (Verdict::Split(2), genus, n_loops, f64::INFINITY);
    }
    if genus != 0.0 || n_loops == 0 {
        return (
            Verdict::Split((genus.max(0.0) as usize + 2).max(2)),
            genus,
            n_loops,
            f64::INFINITY,
        );
    }
    let n = local.tris.len();
    if n > opts.max_chart_triangles {
        let parts = n.div_ceil(opts.max_chart_triangles.max(1)).max(2);
        return (Verdict::Split(parts), genus, n_loops, f64::INFINITY);
    }
    if n_loops > opts.max_boundary_loops {
        let parts = n_loops.div_ceil(opts.max_boundary_loops.max(1)).max(2);
        return (Verdict::Split(parts), genus, n_loops, f64::INFINITY);
    }
    let max_eta = opts.max_aspect_ratio;
    let loops = boundary_loops(&local.tris, &topo);
    let eta = aspect_ratio(local, &loops);
    if eta >= max_eta {
        let parts = ((eta / max_eta).ceil() as usize + 1).max(2);
        return (Verdict::Split(parts), genus, n_loops, eta);
    }
    (Verdict::Accept, genus, n_loops, eta)
}

/// Edge-connected components of a subset of triangles.
fn connected_parts(tris: &[[u32; 3]], subset: &[u32]) -> Vec<Vec<u32>> {
    let local: Vec<[u32; 3]> = subset.iter().map(|&t| tris[t as usize]).collect();
    let topo = EdgeTopology::build(&local);
    let (comp, n) = components(local.len(), &topo);
    let mut parts = vec![Vec::new(); n];
    for (i, &c) in comp.iter().enumerate() {
        parts[c as usize].push(subset[i]);
    }
    parts
}

/// Outcome of examining one candidate part.
enum Examined {
    Chart(Box<Chart>),
    Split(Vec<u32>, LocalMesh, usize),
}

/// Judge a candidate and, when it qualifies, map it (harmonic, then mean-value).
fn examine(
    nodes: &[Point],
    tris: &[[u32; 3]],
    part: Vec<u32>,
    opts: &AtlasOptions,
    timings: &mut Timings,
) -> Examined {
    let clock = std::time::Instant::now();
    let local = extract(nodes, tris, &part);
    let (verdict, genus, n_loops, eta) = judge(&local, opts);
    timings.judge += clock.elapsed().as_secs_f64();
    if let Verdict::Split(n) = verdict {
        return Examined::Split(part, local, n);
    }
    let started = std::time::Instant::now();
    let mut mapped = None;
    for w in [Weights::Harmonic, Weights::MeanValue] {
        if let Ok(m) = map_to_disk(&local.points, &local.tris, w) {
            if m.is_one_to_one() {
                mapped = Some(m);
                break;
            }
        }
    }
    let solve_seconds = started.elapsed().as_secs_f64();
    timings.map += solve_seconds;
    match mapped {
        Some(map) => Examined::Chart(Box::new(Chart {
            triangles: part,
            local,
            genus,
            boundary_loops: n_loops,
            aspect_ratio: eta,
            map,
            solve_seconds,
        })),
        None => Examined::Split(part, local, 2),
    }
}

/// Build the atlas of a surface. Candidates are examined in waves, in
/// parallel (rayon; `RAYON_NUM_THREADS` or the CLI's `-nt`), and the results are
/// taken in queue order, so the atlas does not depend on the thread count.
pub fn build_atlas(
    nodes: &[Point],
    tris: &[[u32; 3]],
    opts: AtlasOptions,
) -> Result<Atlas, String> {
    build_atlas_in_patches(nodes, tris, &vec![0; tris.len()], opts)
}

/// `build_atlas` with every chart inside one patch (`patch[t]`: the patch of
/// triangle t, e.g. from feature lines), so patch borders are chart borders.
pub fn build_atlas_in_patches(
    nodes: &[Point],
    tris: &[[u32; 3]],
    patch: &[u32],
    opts: AtlasOptions,
) -> Result<Atlas, String> {
    use rayon::prelude::*;
    let n_patches = patch.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut groups: Vec<Vec<u32>> = vec![Vec::new(); n_patches];
    for (t, &p) in patch.iter().enumerate() {
        groups[p as usize].push(t as u32);
    }
    let mut wave: Vec<Vec<u32>> = groups
        .iter()
        .filter(|g| !g.is_empty())
        .flat_map(|g| connected_parts(tris, g))
        .collect();
    let mut charts = Vec::new();
    let mut timings = Timings::default();
    while !wave.is_empty() {
        if charts.len() + wave.len() > opts.max_charts {
            return Err(format!(
                "more than {} charts needed; giving up",
                opts.max_charts
            ));
        }
        let results: Vec<(Examined, Timings)> = std::mem::take(&mut wave)
            .into_par_iter()
            .map(|part| {
                let mut t = Timings::default();
                let e = examine(nodes, tris, part, &opts, &mut t);
                (e, t)
            })
            .collect();
        for (examined, t) in results {
            timings.judge += t.judge;
            timings.map += t.map;
            match examined {
                Examined::Chart(c) => charts.push(*c),
                Examined::Split(part, local, nparts) => {
                    if part.len() < 2 {
                        return Err(
                            "a single triangle cannot be mapped one-to-one (is it degenerate?)"
                                .into(),
                        );
                    }
                    let clock = std::time::Instant::now();
                    let labels = partition::split(&local.points, &local.tris, nparts)?;
                    timings.partition += clock.elapsed().as_secs_f64();
                    let mut groups: Vec<Vec<u32>> = vec![Vec::new(); nparts];
                    for (i, &l) in labels.iter().enumerate() {
                        groups[l].push(part[i]);
                    }
                    let pieces: Vec<Vec<u32>> = groups
                        .into_iter()
                        .filter(|g| !g.is_empty())
                        .flat_map(|g| connected_parts(tris, &g))
                        .collect();
                    if pieces.len() == 1 {
                        return Err("METIS could not split a part any further".into());
                    }
                    wave.extend(pieces);
                }
            }
        }
    }
    let mut chart_of = vec![u32::MAX; tris.len()];
    for (ci, c) in charts.iter().enumerate() {
        for &t in &c.triangles {
            chart_of[t as usize] = ci as u32;
        }
    }
    Ok(Atlas {
        charts,
        chart_of,
        timings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    fn check(atlas: &Atlas, n_tris: usize) {
        assert!(atlas.chart_of.iter().all(|&c| c != u32::MAX));
        assert_eq!(
            atlas
                .charts
                .iter()
                .map(|c| c.triangles.len())
                .sum::<usize>(),
            n_tris
        );
        for c in &atlas.charts {
            assert_eq!(c.genus, 0.0);
            assert!(c.boundary_loops >= 1);
            assert!(c.aspect_ratio < 4.0);
            assert!(c.map.is_one_to_one());
        }
    }

    #[test]
    fn a_sphere_becomes_two_or_more_charts() {
        let s = shapes::icosphere(1.0, 3);
        let a = build_atlas(&s.nodes, &s.triangles, AtlasOptions::default()).unwrap();
        check(&a, s.triangles.len());
        assert!((2..=4).contains(&a.charts.len()), "{}", a.charts.len());
    }

    #[test]
    fn a_torus_splits_into_charts_that_all_pass() {
        let s = shapes::torus(2.0, 0.6, 48, 16);
        let a = build_atlas(&s.nodes, &s.triangles, AtlasOptions::default()).unwrap();
        check(&a, s.triangles.len());
        assert!(a.charts.len() <= 8, "{}", a.charts.len());
    }

    #[test]
    fn a_double_torus_splits_into_charts_that_all_pass() {
        // marching tetrahedra leave needles of 1e-16: weld and clean as Merge does
        let merged = shapes::as_merged(&shapes::double_torus(12));
        let (nodes, tris) = (merged.nodes, merged.triangles);
        let a = build_atlas(&nodes, &tris, AtlasOptions::default()).unwrap();
        check(&a, tris.len());
        assert!(a.charts.len() <= 16, "{} charts", a.charts.len());
    }

    #[test]
    fn a_long_cylinder_splits_into_about_eta_over_4_charts() {
        // radius 1, length 40: η ≈ 40/2 = 20
        let s = shapes::open_cylinder(1.0, 40.0, 24, 160);
        let local = extract(
            &s.nodes,
            &s.triangles,
            &(0..s.triangles.len() as u32).collect::<Vec<_>>(),
        );
        let topo = EdgeTopology::build(&local.tris);
        let eta = aspect_ratio(&local, &boundary_loops(&local.tris, &topo));
        assert!((eta - 20.0).abs() < 0.5, "{eta}");
        let a = build_atlas(&s.nodes, &s.triangles, AtlasOptions::default()).unwrap();
        check(&a, s.triangles.len());
        assert!(
            (5..=10).contains(&a.charts.len()),
            "{} charts",
            a.charts.len()
        );
    }

    #[test]
    fn charts_above_the_triangle_bound_are_split() {
        let s = shapes::icosphere(1.0, 4); // 5120 triangles
        let opts = AtlasOptions {
            max_chart_triangles: 1000,
            ..AtlasOptions::default()
        };
        let a = build_atlas(&s.nodes, &s.triangles, opts).unwrap();
        check(&a, s.triangles.len());
        assert!(a.charts.len() >= 6, "{} charts", a.charts.len());
        for c in &a.charts {
            assert!(c.triangles.len() <= 1000, "{}", c.triangles.len());
        }
    }

    #[test]
    fn with_one_boundary_loop_at_most_every_chart_is_a_disk() {
        // a tube has two loops: by default one chart may hold both
        let s = shapes::open_cylinder(1.0, 2.0, 24, 8);
        let opts = AtlasOptions {
            max_boundary_loops: 1,
            ..AtlasOptions::default()
        };
        let a = build_atlas(&s.nodes, &s.triangles, opts).unwrap();
        check(&a, s.triangles.len());
        assert!(a.charts.len() >= 2, "{} charts", a.charts.len());
        assert!(a.charts.iter().all(|c| c.boundary_loops == 1));
        let any = build_atlas(&s.nodes, &s.triangles, AtlasOptions::default()).unwrap();
        assert!(
            any.charts.iter().any(|c| c.boundary_loops == 2),
            "the default keeps an annulus chart ({} charts)",
            any.charts.len()
        );
    }

    #[test]
    fn the_atlas_is_deterministic_whatever_the_thread_count() {
        let s = shapes::torus(2.0, 0.6, 32, 12);
        let a = build_atlas(&s.nodes, &s.triangles, AtlasOptions::default()).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b =
            one.install(|| build_atlas(&s.nodes, &s.triangles, AtlasOptions::default()).unwrap());
        assert_eq!(a.chart_of, b.chart_of);
    }
}
