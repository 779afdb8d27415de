//! The command line: Gmsh-compatible flags (`-2`, `-o`, `-setnumber`, `-clmax`, ...)
//! for running scripts, plus subcommands for what Gmsh lacks (`stats` and
//! `view` in `stats.rs`, `atlas` in `atlas.rs`, `centerlines` in
//! `centerlines.rs`).

mod atlas;
mod centerlines;
mod stats;

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use crate::diag::{Error, Result};
use crate::geo::{EvalSettings, Evaluator};
use crate::io::{self, Format};
use crate::threads::{thread_count, with_threads};
use crate::{log, pipeline};

const AFTER_HELP: &str = "\
Examples:
  harmesh skull.geo -2 -o skull.msh            remesh the surfaces of a script
  harmesh skull.geo -3                         ... and fill the volumes (writes skull.msh)
  harmesh study.geo -2 -setnumber lc 0.01      set a script parameter (DefineConstant)
  harmesh femur.stl -2 -clmax 2 -format vtk    a bare STL works like Merge \"femur.stl\";
  harmesh old.msh -2 -o old.stl                so does a bare ASCII MSH (a conversion)
  harmesh stats out.msh --json                 mesh statistics and quality
  harmesh stats in.stl --compare out.msh --png q.png   before/after table and histograms
  harmesh view out.msh -o out.png --view all   a picture, coloured by triangle quality
  harmesh atlas skull.stl --png charts.png     the charts of the remesher and their disk maps
  harmesh centerlines vessel.stl -o cl.vtk     the centerlines of a vessel (VTK, with radii)

Gmsh's single-dash long flags are accepted (-setnumber, -clmax, -format, -nt);
so are the double-dash forms. Command-line sizes (-clmax, -clmin, -clscale)
override the script's Mesh.MeshSize* options.";

#[derive(Parser, Debug)]
#[command(name = "harmesh", version, about = "Quality meshes from medical-image STL triangulations, driven by Gmsh-style .geo scripts", after_help = AFTER_HELP, args_conflicts_with_subcommands = true, args_override_self = true)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub run: RunArgs,
}

#[derive(Args, Debug, Default)]
pub(crate) struct RunArgs {
    /// A .geo script, or an .stl file (treated as `Merge "file";`)
    pub file: Option<PathBuf>,
    /// Mesh up to this dimension (-1 curves, -2 surfaces, -3 volumes); -0 only runs the script
    #[arg(long = "dim", value_name = "N", value_parser = clap::value_parser!(u8).range(0..=3))]
    pub dim: Option<u8>,
    /// Output file (default: the input name with .msh, next to the input)
    #[arg(short = 'o', value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Output format: msh41 (default), msh22, stl, vtk (default from the -o extension)
    #[arg(long = "format", value_name = "FORMAT")]
    pub format: Option<String>,
    /// Set a script variable before the script runs (overrides DefineConstant), e.g. -setnumber lc 0.01
    #[arg(long = "setnumber", num_args = 2, value_names = ["NAME", "VALUE"], action = clap::ArgAction::Append, allow_negative_numbers = true)]
    pub setnumber: Vec<String>,
    /// Set a string variable before the script runs, e.g. -setstring patient p01
    #[arg(long = "setstring", num_args = 2, value_names = ["NAME", "VALUE"], action = clap::ArgAction::Append)]
    pub setstring: Vec<String>,
    /// Maximum mesh size (Mesh.MeshSizeMax)
    #[arg(long = "clmax", value_name = "X", allow_negative_numbers = true)]
    pub clmax: Option<f64>,
    /// Minimum mesh size (Mesh.MeshSizeMin)
    #[arg(long = "clmin", value_name = "X", allow_negative_numbers = true)]
    pub clmin: Option<f64>,
    /// Factor applied to all mesh sizes (Mesh.MeshSizeFactor)
    #[arg(long = "clscale", value_name = "X", allow_negative_numbers = true)]
    pub clscale: Option<f64>,
    /// Verbosity: 0 silent, 1 errors, 2 warnings, 4 information, 5 normal, 99 debug
    #[arg(short = 'v', value_name = "N")]
    pub verbosity: Option<u32>,
    /// Number of threads (0: all cores)
    #[arg(long = "nt", value_name = "N")]
    pub threads: Option<usize>,
    /// Write a JSON report: per compound, the time of each stage, charts, triangles, kappa
    #[arg(long = "report", value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// List the options harmesh knows (Mesh.*, Geometry.*, General.*) and exit
    #[arg(long = "list-options")]
    pub list_options: bool,
}

#[derive(Subcommand, Debug)]
pub(crate) enum Command {
    /// Statistics of a mesh file (.stl, .msh): counts, topology, quality; --png draws histograms
    Stats(stats::StatsArgs),
    /// Draw a mesh into a PNG (shaded, coloured by quality or entity)
    View(stats::ViewArgs),
    /// Split an STL into disk-like charts with one-to-one maps onto the unit disk
    Atlas(atlas::AtlasArgs),
    /// Compute the centerlines of a vessel surface with open ends (VTK polylines with radii)
    Centerlines(centerlines::CenterlinesArgs),
}

/// Rewrite Gmsh's single-dash flags into the forms clap parses (arguments
/// that are not UTF-8, file names, pass through untouched).
fn normalise_args(args: Vec<OsString>) -> Vec<OsString> {
    // flag name -> how many values follow it (those are never rewritten)
    const LONG: &[(&str, usize)] = &[
        ("setnumber", 2),
        ("setstring", 2),
        ("clmax", 1),
        ("clmin", 1),
        ("clscale", 1),
        ("format", 1),
        ("nt", 1),
        ("report", 1),
    ];
    // subcommands take ordinary flags only
    if args
        .get(1)
        .and_then(|a| a.to_str())
        .is_some_and(|a| matches!(a, "stats" | "view" | "atlas" | "centerlines" | "help"))
    {
        return args;
    }
    let mut out = Vec::with_capacity(args.len());
    let mut skip = 0usize;
    for (i, arg) in args.into_iter().enumerate() {
        let text = arg.to_str().unwrap_or("");
        if i == 0 || skip > 0 {
            skip = skip.saturating_sub(1);
            out.push(arg);
            continue;
        }
        let name = text
            .strip_prefix("--")
            .or_else(|| text.strip_prefix('-'))
            .unwrap_or("");
        if let Some((_, n)) = LONG.iter().find(|(f, _)| *f == name) {
            skip = *n;
            out.push(format!("--{name}").into());
        } else if matches!(text, "-0" | "-1" | "-2" | "-3") {
            out.push(format!("--dim={}", &text[1..]).into());
        } else {
            if matches!(text, "-o" | "-v") {
                skip = 1;
            }
            out.push(arg);
        }
    }
    out
}

/// Run the command line; returns the process exit code.
pub fn run(args: Vec<OsString>) -> i32 {
    let cli = match Cli::try_parse_from(normalise_args(args)) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    let result = match cli.command {
        Some(Command::Stats(a)) => stats::run(&a),
        Some(Command::View(a)) => stats::run_view(&a),
        Some(Command::Atlas(a)) => atlas::run(&a),
        Some(Command::Centerlines(a)) => centerlines::run(&a),
        None => run_script(&cli.run),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("Error   : {e}");
            1
        }
    }
}

fn run_script(a: &RunArgs) -> Result<()> {
    if let Some(v) = a.verbosity {
        log::set_verbosity(v);
    }
    if a.list_options {
        print!("{}", crate::options::Options::describe_all());
        print!("{}", crate::fields::describe_all());
        return Ok(());
    }
    let file = a.file.as_ref().ok_or_else(|| {
        Error::other("no input file").with_hint(
            "give a .geo script or an .stl file, e.g. `harmesh skull.geo -2`; see --help",
        )
    })?;
    let mut settings = EvalSettings {
        mesher: Some(crate::pipeline::mesh_model),
        ..EvalSettings::default()
    };
    for pair in a.setnumber.chunks(2) {
        let v: f64 = pair[1].parse().map_err(|_| {
            Error::other(format!(
                "-setnumber {} {}: '{}' is not a number",
                pair[0], pair[1], pair[1]
            ))
        })?;
        settings.numbers.push((pair[0].clone(), v));
    }
    for pair in a.setstring.chunks(2) {
        settings.strings.push((pair[0].clone(), pair[1].clone()));
    }
    for (flag, opt, v) in [
        ("-clmax", "Mesh.MeshSizeMax", a.clmax),
        ("-clmin", "Mesh.MeshSizeMin", a.clmin),
        ("-clscale", "Mesh.MeshSizeFactor", a.clscale),
    ] {
        if let Some(x) = v {
            let allowed = x.is_finite() && (x > 0.0 || (opt == "Mesh.MeshSizeMin" && x == 0.0));
            if !allowed {
                return Err(Error::other(format!(
                    "{flag} {x}: a mesh size must be a positive number"
                )));
            }
            settings.option_overrides.push((opt.to_string(), x));
        }
    }
    if let Some(n) = a.threads {
        settings
            .option_overrides
            .push(("General.NumThreads".into(), n as f64));
    }
    check_sizes(a.clmin, a.clmax)?;
    let format = match &a.format {
        Some(f) => Some(Format::from_name(f).ok_or_else(|| {
            Error::other(format!("unknown format '{f}'"))
                .with_hint("formats: msh41, msh22, stl, vtk")
        })?),
        None => None,
    };

    let started = std::time::Instant::now();
    let mut ev = Evaluator::new(&settings);
    // a bare STL or MSH file acts as `Merge "file";`
    let extension = file
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    let is_mesh = extension == "stl" || extension == "msh";
    // an MSH or VTK file with -0 is converted element for element: every
    // element type, its entities and physical groups (Gmsh's `-0 -o out.vtk`)
    let converts_as_is = a.dim == Some(0)
        && (extension == "msh" || extension == "vtk" || io::msh_read::looks_like_msh(file));
    // outputs named on the command line are checked before any work
    let out = a.output.clone().unwrap_or_else(|| default_output(file));
    let mut inputs = vec![file.clone()];
    check_run_outputs(a, &out, &inputs)?;
    if converts_as_is {
        if a.report.is_some() {
            log::warn("--report has no effect on a conversion (-0): nothing is meshed");
        }
        let read = io::read_mesh(file)?;
        let mesh = crate::femesh::FeMesh::from_read(&read);
        let format = match format {
            Some(f) => f,
            None => output_format(&out, 4.1)?,
        };
        crate::timing::time("write", || io::write_mesh(&mesh, &out, format))?;
        log::info(&format!(
            "Wrote '{}': {} nodes, {} triangles, {} tetrahedra, {} physical group(s), converted as they are ({:.2} s)",
            out.display(),
            mesh.used_node_count(),
            mesh.count(crate::femesh::ElementType::Triangle3),
            mesh.count(crate::femesh::ElementType::Tetrahedron4),
            mesh.physicals.len(),
            started.elapsed().as_secs_f64()
        ));
        return Ok(());
    }
    with_threads(a.threads, || {
        if is_mesh {
            ev.merge_file(file)?;
            if matches!(a.dim, Some(2 | 3)) {
                let raw = ev.remesh_every_surface(a.clmax.is_some() || a.clmin.is_some());
                let size = crate::remesh::size::SizeLimits::from_model(&ev.model).apply(raw);
                let why = if ev.model.default_size.is_none() {
                    "the size given".to_string()
                } else if (size - raw).abs() <= 1e-12 * raw {
                    format!(
                        "about {} triangles, or the input's own edges where coarser",
                        crate::remesh::params::BARE_FILE_TRIANGLES
                    )
                } else {
                    format!(
                        "{} from the input, then the size options",
                        crate::remesh::size::short(raw)
                    )
                };
                log::info(&format!(
                    "{}: remeshed as one compound per surface at size {} ({why}; -clmax/-clmin/-clscale change it, -0 converts without remeshing)",
                    file.display(),
                    crate::remesh::size::short(size),
                ));
            }
            if a.dim == Some(3) {
                // a bare mesh file with -3: fill each merged surface as its own volume
                ev.add_volume_per_surface();
            }
        } else {
            ev.run_file(file)?;
        }
        Ok(())
    })?;
    // a bare mesh file with -0 is converted as it is (Gmsh's `-0 -o out.vtk`)
    let dim = if is_mesh && a.dim == Some(0) {
        Some(2)
    } else {
        a.dim
    };
    let dim = match dim {
        Some(0) | None => {
            if ev.saved.is_empty() && a.dim.is_none() {
                log::info("nothing meshed: give -1, -2 or -3 to mesh and write the result");
            }
            return Ok(());
        }
        Some(d) => d,
    };
    // the script may have read more files (Include, Merge) and saved some
    inputs.extend(ev.read_files.iter().cloned());
    check_run_outputs(a, &out, &inputs)?;
    if let Some(saved) = ev.saved.iter().find(|s| io::same_file(&out, s)) {
        return Err(Error::other(format!(
            "the output {} is a file the script saves too ({})",
            out.display(),
            saved.display()
        ))
        .with_hint("choose another name with -o"));
    }
    let format = match format {
        Some(f) => f,
        None => output_format(&out, ev.model.options.num("Mesh.MshFileVersion"))?,
    };
    let threads = thread_count(a.threads, ev.model.options.num("General.NumThreads"));
    let ((mesh, reports), threads) = with_threads(Some(threads), || {
        Ok((
            pipeline::mesh_model_reported(&ev.model, dim)?,
            rayon::current_num_threads(),
        ))
    })?;
    log::debug(&format!("meshed with {threads} thread(s)"));
    crate::timing::time("write", || io::write_mesh(&mesh, &out, format))?;
    if let Some(path) = &a.report {
        let mut json = report_json(file, &out, &mesh, &reports, started.elapsed().as_secs_f64());
        json["threads"] = threads.into();
        io::write_atomic(path, |w| {
            serde_json::to_writer_pretty(&mut *w, &json)?;
            writeln!(w)
        })?;
    }
    log::info(&format!(
        "Wrote '{}': {} nodes, {} triangles, {} tetrahedra ({:.2} s)",
        out.display(),
        mesh.used_node_count(),
        mesh.count(crate::femesh::ElementType::Triangle3),
        mesh.count(crate::femesh::ElementType::Tetrahedron4),
        started.elapsed().as_secs_f64()
    ));
    Ok(())
}

/// `-o` and `--report`: each a writable new name, neither an input, not the same file.
fn check_run_outputs(a: &RunArgs, out: &Path, inputs: &[PathBuf]) -> Result<()> {
    let mut outputs: Vec<(&Path, &str)> = vec![(out, "the output")];
    if let Some(r) = &a.report {
        outputs.push((r, "the --report file"));
    }
    io::check_outputs(&outputs, inputs)?;
    if a.format.is_none() {
        output_format(out, 4.1)?;
    }
    Ok(())
}

/// The format an output name implies: MSH without an extension (Gmsh's
/// default), else its extension, which must be one harmesh writes.
fn output_format(out: &Path, msh_version: f64) -> Result<Format> {
    if out.extension().is_none() {
        return Ok(Format::from_path(Path::new("x.msh"), msh_version).unwrap_or(Format::Msh41));
    }
    Format::from_path(out, msh_version).ok_or_else(|| {
        Error::other(format!(
            "cannot tell the output format of {} from its extension",
            out.display()
        ))
        .with_hint("name it .msh, .stl or .vtk, or give -format msh41|msh22|stl|vtk")
    })
}

/// The `--report` document.
fn report_json(
    input: &Path,
    output: &Path,
    mesh: &crate::femesh::FeMesh,
    reports: &[crate::remesh::CompoundReport],
    seconds: f64,
) -> serde_json::Value {
    use serde_json::json;
    let compounds: Vec<serde_json::Value> = reports
        .iter()
        .map(|r| {
            let s = &r.stages;
            json!({
                "tag": r.tag,
                "part": r.part,
                "size": r.size,
                "input_triangles": r.input_triangles,
                "patches": s.patches,
                "feature_lines": s.feature_lines,
                "charts": s.charts,
                "model_edges": s.model_edges,
                "line_points": s.line_points,
                "samples": s.samples,
                "unfold_samples": s.unfold_samples,
                "initial_triangles": s.initial_triangles,
                "coarse_triangles": s.coarse_triangles,
                "triangles": s.triangles,
                "nodes": s.nodes,
                "crossing_faces": s.crossing_faces(),
                "remeshes": r.remeshes(),
                "kept_mesh": r.kept + 1,
                "meshes": r.attempts.iter().map(|a| json!({
                    "topology_kept": a.topology_kept,
                    "crossing_faces": a.crossing_faces,
                    "worst_miss": a.worst_miss,
                    "sharp_wedges": a.sharp_wedges,
                    "kappa_min": a.kappa_min,
                    "thickness_bound": a.bound.as_str(),
                    "seconds": a.seconds,
                })).collect::<Vec<_>>(),
                "holes_filled": r.holes_filled.iter().map(|h| serde_json::json!({
                    "centre": h.centre,
                    "perimeter": h.perimeter,
                    "depth": h.depth,
                    "triangles": h.triangles,
                })).collect::<Vec<_>>(),
                "thickness_cap": r.thickness_bound().as_str(),
                "kappa": {"min": r.kappa_min, "mean": r.kappa_mean},
                "optimiser": {
                    "splits": s.optimiser.splits,
                    "collapses": s.optimiser.collapses,
                    "flips": s.optimiser.flips,
                    "moves": s.optimiser.moves,
                    "inserted": s.optimiser.inserted,
                    "inserted_repaired": s.optimiser.inserted_repaired,
                    "worst_repaired": s.optimiser.worst_repaired,
                },
                "seconds": {
                    "features": s.seconds_features,
                    "atlas": s.seconds_atlas,
                    "lines": s.seconds_lines,
                    "sampling": s.seconds_sampling,
                    "planar": s.seconds_planar,
                    "optimise": s.seconds_optimise,
                },
            })
        })
        .collect();
    json!({
        "input": input.display().to_string(),
        "output": output.display().to_string(),
        "nodes": mesh.nodes.len(),
        "triangles": mesh.count(crate::femesh::ElementType::Triangle3),
        "tetrahedra": mesh.count(crate::femesh::ElementType::Tetrahedron4),
        "compounds": compounds,
        "stages": crate::timing::stages()
            .into_iter()
            .map(|(stage, seconds)| json!({"stage": stage, "seconds": seconds}))
            .collect::<Vec<_>>(),
        "seconds": seconds,
    })
}

/// `-clmin` above `-clmax` leaves no size between them.
fn check_sizes(min: Option<f64>, max: Option<f64>) -> Result<()> {
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            return Err(Error::other(format!(
                "-clmin {lo} is larger than -clmax {hi}: no mesh size is between them"
            )));
        }
    }
    Ok(())
}

/// Gmsh's default output name: the input with the extension `.msh`, in the same directory.
fn default_output(input: &Path) -> PathBuf {
    input.with_extension("msh")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gmsh_flags_are_normalised() {
        let v = normalise_args(
            [
                "harmesh",
                "a.geo",
                "-2",
                "-setnumber",
                "lc",
                "-1",
                "-clmax",
                "3",
                "-o",
                "x.msh",
            ]
            .iter()
            .map(OsString::from)
            .collect(),
        );
        assert_eq!(v[2], "--dim=2");
        assert_eq!(v[3], "--setnumber");
        assert_eq!(v[5], "-1");
        assert_eq!(v[6], "--clmax");
        let cli = Cli::try_parse_from(v).unwrap();
        assert_eq!(cli.run.dim, Some(2));
        assert_eq!(cli.run.setnumber, vec!["lc", "-1"]);
        assert_eq!(cli.run.clmax, Some(3.0));
    }
}
