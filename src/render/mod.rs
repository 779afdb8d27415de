//! Pictures for people on headless servers: quality histograms and shaded
//! views of a mesh, as PNG, with no system fonts or GPU.

pub mod atlas;
pub mod canvas;
pub mod cut;
pub mod font;
pub mod histogram;
mod raster;
pub mod view;
