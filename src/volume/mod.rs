//! Tetrahedral meshing of `Volume`s (TetGen as a subprocess; issue "Volumes").

use crate::diag::{Error, Result};
use crate::femesh::FeMesh;
use crate::model::Model;

/// Fill every volume of the model with tetrahedra, appending to `mesh`.
pub fn mesh_volumes(model: &Model, _mesh: &mut FeMesh) -> Result<()> {
    if model.volumes.is_empty() {
        return Ok(());
    }
    Err(
        Error::other("volume meshing not available yet: the TetGen backend is not built")
            .with_hint("use -2 to write the surface mesh"),
    )
}
