//! The triangle-mesh core: welding, adjacency and topology, quality measures,
//! a triangle grid, self-intersections.

pub mod cap;
pub mod centerline;
pub mod clean;
pub mod decimate;
pub mod grid;
pub mod holes;
pub mod intersect;
pub mod nearest;
pub mod obb;
pub mod openings;
pub mod planar;
pub mod quality;
pub mod shapes;
pub mod stats;
pub mod topology;
pub mod vec3;
pub mod weld;
pub mod zip;
