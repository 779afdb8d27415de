//! The triangle-mesh core: welding, adjacency and topology, quality measures,
//! a triangle grid, self-intersections.

pub(crate) mod around;
pub(crate) mod cap;
pub(crate) mod cells;
pub(crate) mod centerline;
pub(crate) mod clean;
pub(crate) mod decimate;
pub mod grid;
pub(crate) mod holes;
pub mod intersect;
pub(crate) mod nearest;
pub(crate) mod obb;
pub(crate) mod openings;
pub mod planar;
pub mod quality;
pub mod shapes;
pub mod stats;
pub mod topology;
pub mod vec3;
pub mod weld;
pub(crate) mod zip;
