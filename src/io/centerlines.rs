//! Vessel centerlines read from the files VMTK and Gmsh write: legacy VTK
//! (POLYDATA `LINES`, or an UNSTRUCTURED_GRID of line cells, ASCII or
//! binary) with a point array whose name contains "Radius", and MSH line
//! elements (radius then measured from the surface).
//!
//! Input: a path. Output: [`Centerlines`], or an error located in the file.

use std::path::Path;

use crate::diag::{Error, Result};
use crate::mesh::centerline::Centerlines;

/// Read a centerline file (VTK or MSH, told apart by their content).
pub fn read_centerlines(path: &Path) -> Result<Centerlines> {
    use super::{msh_read, vtk_read};
    let head = std::fs::read(path)
        .map(|b| b.into_iter().take(64).collect::<Vec<u8>>())
        .map_err(|e| Error::input(path, None, format!("cannot read the centerline file: {e}")))?;
    let located = |e: Error| match e {
        Error::Input { .. } => e,
        other => Error::input(path, None, other.to_string()),
    };
    if vtk_read::looks_like_vtk(&head) {
        let d = vtk_read::read_vtk(path)?;
        let lines: Vec<Vec<u32>> = d
            .cells
            .iter()
            .filter(|(t, _)| *t == vtk_read::cell::LINE || *t == vtk_read::cell::POLY_LINE)
            .map(|(_, c)| c.clone())
            .collect();
        if lines.is_empty() {
            return Err(Error::input(
                path,
                None,
                "no line cells: not a centerline file",
            ));
        }
        let radius = d
            .point_data
            .iter()
            .filter(|(name, (comps, v))| {
                name.to_ascii_lowercase().contains("radius")
                    && *comps == 1
                    && v.len() == d.points.len()
            })
            .min_by_key(|(name, _)| name.len())
            .map(|(_, (_, v))| v.clone());
        if let Some(r) = &radius {
            if let Some(bad) = r.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                return Err(Error::input(
                    path,
                    None,
                    format!("a radius of {bad} in the radius array"),
                ));
            }
        }
        return Centerlines::from_lines(d.points, &lines, radius).map_err(located);
    }
    if msh_read::looks_like_msh(path) {
        let m = msh_read::read_msh(path)?;
        if m.lines.is_empty() {
            return Err(Error::input(
                path,
                None,
                "no line elements: not a centerline file",
            ));
        }
        let lines: Vec<Vec<u32>> = m.lines.iter().map(|l| l.to_vec()).collect();
        return Centerlines::from_lines(m.nodes, &lines, None).map_err(located);
    }
    Err(Error::input(
        path,
        None,
        "not a centerline file harmesh reads (legacy VTK lines, or MSH line elements)",
    ))
}
