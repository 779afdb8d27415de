//! harmesh: quality surface and tetrahedral meshes from the STL triangulations of
//! medical-image segmentation, driven by Gmsh-style `.geo` scripts.
//!
//! The pipeline, in module order: [`geo`] (language) → [`model`] (model graph)
//! → [`pipeline`] / [`remesh`] (surface remeshing) → [`volume`] (TetGen) →
//! [`io`] (MSH, VTK, STL). See ARCHITECTURE.md.

pub mod cleanup;
pub mod cli;
pub mod conformity;
pub mod diag;
pub mod femesh;
pub mod fields;
pub mod geo;
pub mod io;
pub mod log;
pub mod mesh;
pub mod model;
pub mod options;
pub mod pipeline;
pub mod preflight;
pub mod remesh;
pub mod render;
pub mod threads;
pub mod timing;
pub mod vessel;
pub mod volume;
