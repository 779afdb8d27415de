//! harmesh: quality surface and tetrahedral meshes from the STL triangulations of
//! medical-image segmentation, driven by Gmsh-style `.geo` scripts.
//!
//! The library's API runs a script and saves its mesh, as the command line does:
//!
//! ```no_run
//! use std::path::Path;
//! use harmesh::geo::{EvalSettings, Evaluator};
//! use harmesh::io::{write_mesh, Format};
//!
//! let settings = EvalSettings {
//!     mesher: Some(harmesh::pipeline::mesh_model),
//!     ..EvalSettings::default()
//! };
//! let mut script = Evaluator::new(&settings);
//! script.run_file(Path::new("skull.geo"))?;
//! let mesh = harmesh::pipeline::mesh_model(&script.model, 3)?;
//! write_mesh(&mesh, Path::new("skull.msh"), Format::Msh41)?;
//! # Ok::<(), harmesh::diag::Error>(())
//! ```
//!
//! The pipeline, in module order: [`geo`] (language) → [`model`] (model graph)
//! → [`pipeline`] (surface remeshing, then TetGen) → [`femesh`] → [`io`]
//! (MSH, VTK, STL). See ARCHITECTURE.md for the code map.
//!
//! The modules marked `#[doc(hidden)]` are not part of the API: they are
//! public for the command-line binary, the integration tests and the benches,
//! and may change at any time.

#![warn(missing_docs)]

#[doc(hidden)]
pub mod cleanup;
#[doc(hidden)]
pub mod cli;
pub(crate) mod conformity;
pub mod diag;
pub mod femesh;
#[doc(hidden)]
pub mod fields;
pub mod geo;
pub mod io;
pub mod log;
#[doc(hidden)]
pub mod mesh;
pub mod model;
pub(crate) mod options;
pub mod pipeline;
pub(crate) mod preflight;
#[doc(hidden)]
pub mod remesh;
#[doc(hidden)]
pub mod render;
pub mod threads;
pub(crate) mod timing;
#[doc(hidden)]
pub mod vessel;
pub(crate) mod volume;
