//! `harmesh centerlines vessel.stl -o centerlines.vtk`: the centerlines
//! harmesh computes for a vessel surface with open ends (`vessel::skeleton`),
//! with the radius at each point, as the legacy VTK polylines VMTK writes
//! (readable back as a Centerline field's FileName).

use std::path::PathBuf;

use clap::Args;

use crate::diag::Result;
use crate::geo::{EvalSettings, Evaluator};
use crate::io;

#[derive(Args, Debug)]
pub struct CenterlinesArgs {
    /// The vessel surface (.stl or .msh, open at its ends)
    pub file: PathBuf,
    /// The centerline file to write (legacy VTK)
    #[arg(short = 'o', value_name = "VTK")]
    pub output: PathBuf,
}

pub fn run(a: &CenterlinesArgs) -> Result<()> {
    io::check_output(&a.output, std::slice::from_ref(&a.file), "-o")?;
    let mut ev = Evaluator::new(&EvalSettings::default());
    ev.merge_file(&a.file)?;
    let model = &ev.model;
    let tris: Vec<[u32; 3]> = model
        .surfaces
        .values()
        .flat_map(|s| s.triangles.iter().copied())
        .collect();
    let lines = crate::vessel::skeleton::centerlines(&model.nodes, &tris)?;
    let radius = lines.radii(&model.nodes, &tris);
    io::write_atomic(&a.output, |w| lines.write_vtk(w, &radius))?;
    crate::log::info(&format!(
        "Wrote '{}': {} centerline points, {} segments, {:.4} long",
        a.output.display(),
        lines.points.len(),
        lines.segments.len(),
        lines.length()
    ));
    Ok(())
}
