//! `harmesh atlas FILE.stl`: the charts of the compound-surface method, each
//! with its map onto the unit disk, as files a person or a script can check.

use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use crate::diag::{Error, Result};
use crate::femesh::{ElementBlock, ElementType, EntityInfo, FeMesh};
use crate::geo::{EvalSettings, Evaluator};
use crate::io::{self, Format};
use crate::remesh::charts::atlas::{build_atlas, AtlasOptions};
use crate::remesh::charts::harmonic::Weights;
use crate::render::atlas::{self as atlas_picture, DiskMap};

#[derive(Args, Debug)]
pub struct AtlasArgs {
    /// The STL file (cleaned as Merge does)
    pub file: PathBuf,
    /// Write the input triangulation with one surface entity per chart (MSH 4.1)
    #[arg(short = 'o', value_name = "MSH")]
    pub output: Option<PathBuf>,
    /// Draw the charts in distinct colours, and each chart's disk map, into this PNG
    #[arg(long, value_name = "PNG")]
    pub png: Option<PathBuf>,
    /// Write the (u, v) image of every chart as DIR/chart_N.msh (z = 0)
    #[arg(long, value_name = "DIR")]
    pub param_dir: Option<PathBuf>,
    /// Print the list of charts as JSON
    #[arg(long)]
    pub json: bool,
    /// Largest chart aspect ratio H/D (Mesh.RemeshMaxAspectRatio)
    #[arg(long, default_value_t = 4.0)]
    pub max_aspect_ratio: f64,
    /// Number of threads (0: all cores)
    #[arg(long = "nt", value_name = "N", default_value_t = 0)]
    pub threads: usize,
}

pub fn run(a: &AtlasArgs) -> Result<()> {
    let mut outputs: Vec<(&std::path::Path, &str)> = Vec::new();
    if let Some(o) = &a.output {
        outputs.push((o, "-o"));
    }
    if let Some(p) = &a.png {
        outputs.push((p, "--png"));
    }
    io::check_outputs(&outputs, std::slice::from_ref(&a.file))?;
    crate::threads::with_threads(Some(a.threads), || atlas(a))
}

fn atlas(a: &AtlasArgs) -> Result<()> {
    let t0 = std::time::Instant::now();
    let mut ev = Evaluator::new(&EvalSettings::default());
    ev.merge_file(&a.file)?;
    let read_seconds = t0.elapsed().as_secs_f64();
    let model = &ev.model;
    let opts = AtlasOptions {
        max_aspect_ratio: a.max_aspect_ratio,
        ..AtlasOptions::default()
    };
    let mut mesh = FeMesh {
        nodes: model.nodes.clone(),
        ..FeMesh::default()
    };
    let mut rows = Vec::new();
    let mut param = Vec::new();
    let t1 = std::time::Instant::now();
    let mut stage = crate::remesh::charts::atlas::Timings::default();
    for s in model.surfaces.values() {
        if let Some(p) = s.clean_report.non_manifold_edges.first() {
            return Err(Error::other(format!(
                "{}: surface {} has {} non-manifold edge(s), the first at ({:.6}, {:.6}, {:.6}): it cannot be split into disk-like charts",
                a.file.display(),
                s.tag,
                s.clean_report.non_manifold_edges.len(),
                p[0],
                p[1],
                p[2]
            ))
            .with_hint("the repair on Merge left them: mend the STL there"));
        }
        let atlas = build_atlas(&model.nodes, &s.triangles, opts)
            .map_err(|m| Error::other(format!("{}: surface {}: {m}", a.file.display(), s.tag)))?;
        stage.judge += atlas.timings.judge;
        stage.partition += atlas.timings.partition;
        stage.map += atlas.timings.map;
        for c in atlas.charts {
            let tag = rows.len() as i32 + 1;
            let conn: Vec<u32> = c
                .triangles
                .iter()
                .flat_map(|&t| s.triangles[t as usize])
                .collect();
            mesh.entities.push(EntityInfo {
                dim: 2,
                tag,
                boundary: Vec::new(),
            });
            mesh.blocks.push(ElementBlock {
                dim: 2,
                tag,
                etype: ElementType::Triangle3,
                conn,
            });
            rows.push(json!({
                "chart": tag,
                "surface": s.tag,
                "triangles": c.triangles.len(),
                "genus": c.genus,
                "boundary_loops": c.boundary_loops,
                "aspect_ratio": c.aspect_ratio,
                "weights": match c.map.weights { Weights::Harmonic => "harmonic", Weights::MeanValue => "mean-value" },
                "flipped": c.map.flipped,
                "crowded": c.map.crowded,
                "min_mapped_area": c.map.min_area,
                "solve_seconds": c.solve_seconds,
            }));
            param.push((tag, c.local.tris.clone(), c.map.uv.clone()));
        }
    }
    let atlas_seconds = t1.elapsed().as_secs_f64();
    if let Some(out) = &a.output {
        io::write_mesh(&mesh, out, Format::Msh41)?;
    }
    if let Some(dir) = &a.param_dir {
        std::fs::create_dir_all(dir).map_err(|e| Error::Output {
            path: dir.clone(),
            message: e.to_string(),
        })?;
        for (tag, tris, uv) in &param {
            let flat = FeMesh {
                nodes: uv.iter().map(|p| [p[0], p[1], 0.0]).collect(),
                entities: vec![EntityInfo {
                    dim: 2,
                    tag: *tag,
                    boundary: Vec::new(),
                }],
                blocks: vec![ElementBlock {
                    dim: 2,
                    tag: *tag,
                    etype: ElementType::Triangle3,
                    conn: tris.iter().flatten().copied().collect(),
                }],
                ..FeMesh::default()
            };
            io::write_mesh(&flat, &dir.join(format!("chart_{tag}.msh")), Format::Msh41)?;
        }
    }
    if let Some(png) = &a.png {
        let tris: Vec<[u32; 3]> = mesh.triangles().collect();
        let entity: Vec<i32> = mesh
            .blocks
            .iter()
            .flat_map(|b| std::iter::repeat_n(b.tag, b.len()))
            .collect();
        let title = format!(
            "{}  {} CHARTS",
            a.file
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .to_uppercase(),
            rows.len()
        );
        let disks: Vec<DiskMap> = param
            .iter()
            .map(|(tag, tris, uv)| DiskMap {
                tag: *tag,
                tris,
                uv,
            })
            .collect();
        atlas_picture::picture(&title, &mesh.nodes, &tris, &entity, &disks, (1600, 900))
            .save_png(png)?;
    }
    if a.json {
        let v = json!({
            "file": a.file.display().to_string(),
            "charts": rows,
            "cleaning": model.surfaces.values().map(|s| json!({
                "surface": s.tag,
                "degenerate_removed": s.clean_report.degenerate_removed,
                "duplicates_removed": s.clean_report.duplicates_removed,
                "zero_area_collapsed": s.clean_report.zero_area_collapsed,
                "zero_area_flipped": s.clean_report.zero_area_flipped,
                "reoriented": s.clean_report.reoriented,
                "components_turned_outward": s.clean_report.components_turned_outward,
                "non_manifold_vertices_split": s.clean_report.non_manifold_vertices_split,
                "non_manifold_edges_repaired": s.clean_report.non_manifold_edges_repaired,
                "small_components_dropped": s.clean_report.small_components_dropped,
            })).collect::<Vec<_>>(),
            "seconds": {
                "read_and_clean": read_seconds,
                "atlas": atlas_seconds,
                "judge_topology_obb": stage.judge,
                "partition_metis": stage.partition,
                "disk_maps": stage.map,
            },
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&v).map_err(|e| Error::other(e.to_string()))?
        );
    } else {
        println!(
            "{}: {} charts ({:.2} s)",
            a.file.display(),
            rows.len(),
            atlas_seconds
        );
        println!(
            "{:>6} {:>8} {:>10} {:>6} {:>6} {:>11} {:>8} {:>8}",
            "chart", "surface", "triangles", "loops", "eta", "map", "flipped", "crowded"
        );
        for r in &rows {
            println!(
                "{:>6} {:>8} {:>10} {:>6} {:>6.2} {:>11} {:>8} {:>8}",
                r["chart"].to_string(),
                r["surface"].to_string(),
                r["triangles"].to_string(),
                r["boundary_loops"].to_string(),
                r["aspect_ratio"].as_f64().unwrap_or(0.0),
                r["weights"].as_str().unwrap_or(""),
                r["flipped"].to_string(),
                r["crowded"].to_string()
            );
        }
    }
    Ok(())
}
