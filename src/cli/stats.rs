//! `harmesh stats FILE` (counts, topology, quality; JSON; histogram PNG; side by
//! side with another file) and `harmesh view FILE -o picture.png`.

use std::path::PathBuf;

use clap::Args;

use crate::diag::{Error, Result};
use crate::io;
use crate::mesh::stats::MeshStats;
use crate::render::{histogram, view};

#[derive(Args, Debug)]
pub struct StatsArgs {
    /// The mesh file (.stl or .msh)
    pub file: PathBuf,
    /// Print JSON instead of a table
    #[arg(long)]
    pub json: bool,
    /// Also draw the quality histograms (κ, and γ when there are tetrahedra) into this PNG
    #[arg(long, value_name = "PNG")]
    pub png: Option<PathBuf>,
    /// Another mesh to put side by side (e.g. the input STL and the remeshed output)
    #[arg(long, value_name = "OTHER")]
    pub compare: Option<PathBuf>,
    /// A target mesh size δ: report the fraction of edges in [0.7 δ, 1.4 δ] and the
    /// triangle count against area / (√3/4 δ²)
    #[arg(long, value_name = "DELTA", allow_negative_numbers = true)]
    pub size: Option<f64>,
}

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// The mesh file (.stl or .msh)
    pub file: PathBuf,
    /// The picture to write
    #[arg(short = 'o', value_name = "PNG")]
    pub output: PathBuf,
    /// Colour: quality (triangle κ, red = bad), entity or chart (one colour per surface
    /// entity), or group (one colour per physical surface group, with a legend)
    #[arg(long, default_value = "quality", value_parser = ["quality", "entity", "chart", "group"])]
    pub color: String,
    /// Camera: iso, front, back, left, right, top, bottom, or all (four views)
    #[arg(long, default_value = "iso")]
    pub view: String,
    /// Picture size in pixels, WIDTHxHEIGHT
    #[arg(long, default_value = "1200x900")]
    pub size: String,
    /// Show the tetrahedra cut by a plane, coloured by gamma: x, y or z (through the
    /// middle), x=VALUE, or NX,NY,NZ[,OFFSET] (the kept side is n . p <= offset)
    #[arg(long, value_name = "PLANE")]
    pub cut: Option<String>,
}

/// A cut plane (normal, offset) from `--cut`, the offset through the
/// middle of the points when none is given.
fn cut_plane(text: &str, nodes: &[crate::mesh::vec3::Point]) -> Result<([f64; 3], f64)> {
    let bad = || {
        Error::other(format!(
            "--cut {text}: expected x, y, z, x=VALUE or NX,NY,NZ[,OFFSET]"
        ))
    };
    let (normal, offset): ([f64; 3], Option<f64>) = match text.split_once('=') {
        Some((axis, v)) => {
            let n = match axis.trim() {
                "x" => [1.0, 0.0, 0.0],
                "y" => [0.0, 1.0, 0.0],
                "z" => [0.0, 0.0, 1.0],
                _ => return Err(bad()),
            };
            (n, Some(v.trim().parse().map_err(|_| bad())?))
        }
        None => match text.trim() {
            "x" => ([1.0, 0.0, 0.0], None),
            "y" => ([0.0, 1.0, 0.0], None),
            "z" => ([0.0, 0.0, 1.0], None),
            other => {
                let v: Vec<f64> = other
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<std::result::Result<_, _>>()
                    .map_err(|_| bad())?;
                match v.as_slice() {
                    [a, b, c] => ([*a, *b, *c], None),
                    [a, b, c, d] => ([*a, *b, *c], Some(*d)),
                    _ => return Err(bad()),
                }
            }
        },
    };
    let len = crate::mesh::vec3::norm(normal);
    if !(len.is_finite() && len > 0.0) || offset.is_some_and(|d| !d.is_finite()) {
        return Err(bad());
    }
    let n = normal.map(|x| x / len);
    let offset = offset.map(|d| d / len).unwrap_or_else(|| {
        let (lo, hi) = nodes
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let d = crate::mesh::vec3::dot(*p, n);
                (lo.min(d), hi.max(d))
            });
        0.5 * (lo + hi)
    });
    Ok((n, offset))
}

fn file_name(p: &std::path::Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default()
}

pub fn run(a: &StatsArgs) -> Result<()> {
    if let Some(d) = a.size {
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::other(format!(
                "--size {d}: a mesh size must be a positive number"
            )));
        }
    }
    let mut files = vec![a.file.clone()];
    files.extend(a.compare.clone());
    if let Some(png) = &a.png {
        io::check_output(png, &files, "--png")?;
    }
    let mut all = Vec::new();
    for f in &files {
        let m = io::read_mesh(f)?;
        let s = MeshStats::compute(&m.nodes, &m.triangles, &m.tetrahedra);
        all.push((f.clone(), m, s));
    }
    if a.json {
        let mut out = Vec::new();
        for (f, m, s) in &all {
            let mut v = s.to_json();
            v["file"] = serde_json::Value::String(f.display().to_string());
            if let Some(n) = m.near_duplicate_nodes {
                v["near_duplicate_nodes"] = n.into();
            }
            if let Some(d) = a.size {
                v["size"] =
                    s.size_report(&crate::mesh::stats::edge_lengths(&m.nodes, &m.triangles), d);
            }
            out.push(v);
        }
        let v = if out.len() == 1 {
            out.pop().unwrap()
        } else {
            serde_json::Value::Array(out)
        };
        println!(
            "{}",
            serde_json::to_string_pretty(&v).map_err(|e| Error::other(e.to_string()))?
        );
    } else if all.len() == 1 {
        let (f, m, s) = &all[0];
        println!("{}", f.display());
        print!("{}", s.to_text());
        if let Some(n) = m.near_duplicate_nodes.filter(|&n| n > 0) {
            println!(
                "near duplicates     {n} nodes within 1e-8 of the diagonal (Merge welds them)"
            );
        }
        if let Some(d) = a.size {
            let r = s.size_report(&crate::mesh::stats::edge_lengths(&m.nodes, &m.triangles), d);
            println!(
                "size {d}: {:.1}% of edges in [0.7, 1.4] x size, triangles / ideal count {:.3}",
                100.0 * r["edges_within_0.7_1.4"].as_f64().unwrap_or(0.0),
                r["triangles_over_ideal"].as_f64().unwrap_or(0.0)
            );
        }
    } else {
        print!(
            "{}",
            side_by_side(
                &all.iter()
                    .map(|(f, _, s)| (file_name(f), s))
                    .collect::<Vec<_>>()
            )
        );
    }
    if let Some(png) = &a.png {
        let labels: Vec<String> = all
            .iter()
            .map(|(f, _, _)| file_name(f).to_uppercase())
            .collect();
        let series = |pick: fn(&MeshStats) -> &Option<crate::mesh::quality::QualityStats>| -> Vec<histogram::Series<'_>> {
            all.iter()
                .zip(&labels)
                .enumerate()
                .filter_map(|(i, ((_, _, s), l))| {
                    pick(s).as_ref().map(|q| histogram::Series { label: l, stats: q, colour: i })
                })
                .collect()
        };
        let kappa = series(|s| &s.kappa);
        let gamma = series(|s| &s.gamma);
        histogram::render(&[
            ("TRIANGLE QUALITY KAPPA", kappa),
            ("TETRAHEDRON QUALITY GAMMA", gamma),
        ])
        .save_png(png)?;
    }
    Ok(())
}

/// Two or more files in one table, one column each.
fn side_by_side(items: &[(String, &MeshStats)]) -> String {
    let mut rows: Vec<(String, Vec<String>)> = Vec::new();
    let mut row = |name: &str, f: &dyn Fn(&MeshStats) -> String| {
        rows.push((name.to_string(), items.iter().map(|(_, s)| f(s)).collect()));
    };
    row("vertices", &|s| s.vertices.to_string());
    row("triangles", &|s| s.triangles.to_string());
    row("tetrahedra", &|s| s.tetrahedra.to_string());
    row("components", &|s| s.components.len().to_string());
    row("genus", &|s| s.genus().to_string());
    row("boundary loops", &|s| s.boundary_loops.to_string());
    row("non-manifold edges", &|s| s.non_manifold_edges.to_string());
    let q = |st: &Option<crate::mesh::quality::QualityStats>,
             f: fn(&crate::mesh::quality::QualityStats) -> f64| {
        st.as_ref()
            .map(|x| format!("{:.4}", f(x)))
            .unwrap_or_else(|| "-".into())
    };
    row("kappa min", &|s| q(&s.kappa, |x| x.min));
    row("kappa p1", &|s| q(&s.kappa, |x| x.p1));
    row("kappa mean", &|s| q(&s.kappa, |x| x.mean));
    row("gamma min", &|s| q(&s.gamma, |x| x.min));
    row("gamma mean", &|s| q(&s.gamma, |x| x.mean));
    let w0 = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let widths: Vec<usize> = (0..items.len())
        .map(|i| {
            rows.iter()
                .map(|r| r.1[i].len())
                .chain([items[i].0.len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = format!("{:w0$}", "");
    for (i, (name, _)) in items.iter().enumerate() {
        out += &format!("  {:>w$}", name, w = widths[i]);
    }
    out.push('\n');
    for (name, vals) in rows {
        out += &format!("{name:w0$}");
        for (i, v) in vals.iter().enumerate() {
            out += &format!("  {:>w$}", v, w = widths[i]);
        }
        out.push('\n');
    }
    out
}

pub fn run_view(a: &ViewArgs) -> Result<()> {
    io::check_output(&a.output, std::slice::from_ref(&a.file), "-o")?;
    let m = io::read_mesh(&a.file)?;
    if m.triangles.is_empty() {
        return Err(Error::input(&a.file, None, "no triangles to draw"));
    }
    let cameras: Vec<view::Camera> = match a.view.as_str() {
        "all" => view::principal_views(&m.nodes),
        v => vec![view::Camera::from_name(v).ok_or_else(|| {
            Error::other(format!("unknown view '{v}'"))
                .with_hint("views: iso, front, back, left, right, top, bottom, all")
        })?],
    };
    let size = a
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<usize>().ok()?, h.parse::<usize>().ok()?)))
        .filter(|(w, h)| (200..=8000).contains(w) && (200..=8000).contains(h))
        .ok_or_else(|| {
            Error::other(format!(
                "--size {}: expected WIDTHxHEIGHT between 200 and 8000",
                a.size
            ))
        })?;
    if let Some(text) = &a.cut {
        if m.tetrahedra.is_empty() {
            return Err(Error::input(
                &a.file,
                None,
                "--cut shows tetrahedra, and the file has none",
            ));
        }
        let (normal, offset) = cut_plane(text, &m.nodes)?;
        let (faces, gammas) =
            crate::render::cut::cut_faces(&m.nodes, &m.tetrahedra, normal, offset);
        if faces.is_empty() {
            return Err(Error::other(format!(
                "--cut {text}: no tetrahedron lies on the kept side (n . p <= {offset})"
            )));
        }
        let colours: Vec<_> = gammas
            .iter()
            .map(|&g| crate::render::canvas::quality_colour(g))
            .collect();
        let (marks, below) = view::worst_percent(&gammas, 1);
        let s = MeshStats::compute(&m.nodes, &[], &m.tetrahedra);
        let title =
            format!(
            "{}  {} TETRAHEDRA  GAMMA MIN {:.3} MEAN {:.3}  CUT N=({:.2}, {:.2}, {:.2}) AT {:.4}",
            file_name(&a.file).to_uppercase(),
            m.tetrahedra.len(),
            s.gamma.as_ref().map(|g| g.min).unwrap_or(0.0),
            s.gamma.as_ref().map(|g| g.mean).unwrap_or(0.0),
            normal[0], normal[1], normal[2], offset
        );
        let note = format!("RINGS: THE WORST 1% OF THE FACES SHOWN (GAMMA <= {below:.3})");
        return view::picture_of(
            &title,
            &m.nodes,
            &faces,
            &colours,
            &marks,
            Some(("TETRAHEDRON GAMMA", &note)),
            &[view::facing(normal)],
            size,
        )
        .save_png(&a.output);
    }
    if a.color == "group" {
        return group_picture(a, &m, &cameras, size);
    }
    let how = if a.color == "quality" {
        view::Colouring::Quality
    } else {
        view::Colouring::Entity
    };
    let s = MeshStats::compute(&m.nodes, &m.triangles, &[]);
    let title = format!(
        "{}  {} TRIANGLES  KAPPA MIN {:.3} MEAN {:.3}",
        file_name(&a.file).to_uppercase(),
        m.triangles.len(),
        s.kappa.as_ref().map(|k| k.min).unwrap_or(0.0),
        s.kappa.as_ref().map(|k| k.mean).unwrap_or(0.0)
    );
    view::picture(
        &title,
        &m.nodes,
        &m.triangles,
        &m.triangle_entity,
        how,
        &cameras,
        size,
    )
    .save_png(&a.output)
}

/// `view --color group`: each triangle in the colour of its physical
/// surface group (grey outside every group), and a legend of the groups'
/// names, tags and triangle counts.
fn group_picture(
    a: &ViewArgs,
    m: &crate::io::msh_read::ReadMesh,
    cameras: &[view::Camera],
    size: (usize, usize),
) -> Result<()> {
    use crate::render::canvas::{palette, BLACK};
    let groups: Vec<&crate::model::PhysicalGroup> =
        m.physicals.iter().filter(|g| g.dim == 2).collect();
    if groups.is_empty() {
        return Err(Error::input(
            &a.file,
            None,
            "the file has no physical surface groups to colour",
        )
        .with_hint("--color entity colours by elementary entity"));
    }
    let group_of = |e: i32| {
        groups
            .iter()
            .position(|g| g.entities.iter().any(|x| x.abs() == e))
    };
    let which: Vec<Option<usize>> = m.triangle_entity.iter().map(|&e| group_of(e)).collect();
    let colours: Vec<_> = which
        .iter()
        .map(|g| g.map_or([190, 190, 190], palette))
        .collect();
    let title = format!(
        "{}  {} TRIANGLES  {} PHYSICAL SURFACE GROUP(S)",
        file_name(&a.file).to_uppercase(),
        m.triangles.len(),
        groups.len()
    );
    let marks = vec![false; m.triangles.len()];
    let (w, h) = size;
    let rows = groups.len().min(8) as i64;
    let mut c = view::picture_of(
        &title,
        &m.nodes,
        &m.triangles,
        &colours,
        &marks,
        None,
        cameras,
        (w, h),
    );
    // the legend, over the bottom left corner
    for (i, g) in groups.iter().take(8).enumerate() {
        let y = h as i64 - 20 * (rows - i as i64) - 6;
        c.fill_rect(12, y, 26, y + 14, palette(i));
        let count = which.iter().filter(|x| **x == Some(i)).count();
        let label = format!(
            "{} (PHYSICAL SURFACE {}): {count} TRIANGLES",
            g.name.as_deref().unwrap_or("UNNAMED").to_uppercase(),
            g.tag
        );
        c.text(34, y, &label, 2, BLACK);
    }
    c.save_png(&a.output)
}
