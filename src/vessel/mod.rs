//! Vessels for blood-flow simulation, the workflow of Gmsh 2.x's Centerline
//! field (Marchandise, Crosetto, Geuzaine, Remacle, Sauvage 2013): the
//! vessel's centerlines give the mesh size (`fields::centerline`), every open
//! end gets a cap, the caps and the wall become physical groups (inlet,
//! outlets, wall), and the wall may get layers of prisms.
//!
//! - `centerline`: reading centerline files, radii, nearest-point queries.
//! - `setup`: what `Field[n].run;` adds to the model (caps, groups, layers).
//! - `layers`: prism layers grown from the meshed wall.
//! - `skeleton`: centerlines computed from the surface when no file is given.
//! - `extend`: flow extensions, straight tubes added at the open ends.

pub(crate) mod extend;
pub mod layers;
pub(crate) mod setup;
pub(crate) mod skeleton;

use std::sync::Arc;

use crate::diag::{Error, Result};
use crate::mesh::centerline::{CenterlineIndex, Centerlines};
use crate::model::{Model, Tag};

/// The centerline index of Centerline field `tag`, with the radius at every
/// point (the file's, or measured on the model's surfaces).
pub fn index_for(model: &Model, tag: Tag) -> Result<CenterlineIndex> {
    let lines: Arc<Centerlines> = model.centerlines.get(&tag).cloned().ok_or_else(|| {
        Error::other(format!("Field[{tag}] (Centerline) has no centerlines"))
            .with_hint(format!("set Field[{tag}].FileName = \"centerlines.vtk\";"))
    })?;
    let tris: Vec<[u32; 3]> = model
        .surfaces
        .values()
        .flat_map(|s| s.triangles.iter().copied())
        .collect();
    let radius = lines.radii(&model.nodes, &tris);
    Ok(CenterlineIndex::new((*lines).clone(), radius))
}
