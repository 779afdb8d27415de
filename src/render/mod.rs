//! Pictures for people on headless servers: quality histograms and shaded
//! views of a mesh, as PNG, with no system fonts or GPU.

pub(crate) mod atlas;
pub mod canvas;
pub(crate) mod cut;
pub(crate) mod font;
pub(crate) mod histogram;
mod raster;
pub(crate) mod view;
