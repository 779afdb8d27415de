//! Compound-surface remeshing (the paper's method), one stage per folder, in
//! the order a surface goes through them:
//!
//! - `compound` takes one compound of the model (checks, holes, size
//!   fields, output entities, report); `control` is the one remesh loop
//!   (mesh, judge, correct the size, keep the best);
//! - `surface` runs one surface's pipeline: `initial` (the first mesh:
//!   lines, samples, (u,v) triangulations, stitching) on the `charts`
//!   (features, partition, harmonic disk maps, the coarse copy), then
//!   `optimise` on the input;
//! - `size` holds the size fields (δ, adapted, wall thickness, the
//!   Hausdorff target); `kernel` the mesh under edit and the projection
//!   onto the input; `multi` what several compounds share (junctions of
//!   solids, shared lines, curves on a mesh).

pub mod charts;
mod compound;
mod control;
pub(crate) mod initial;
pub mod kernel;
pub(crate) mod multi;
pub(crate) mod optimise;
pub(crate) mod params;
pub(crate) mod size;
mod stage_io;
pub(crate) mod surface;

pub use compound::{remesh_compound, CompoundMesh, CompoundReport};
pub use control::{Attempt, ThicknessBound};
