//! The kernels every stage edits through: the mesh under edit with its
//! adjacency and guarded moves (`edit_mesh`), and the closest point on the
//! input surface (`project`).

pub(crate) mod edit_mesh;
pub mod project;
