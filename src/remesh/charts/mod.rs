//! The charts a surface is cut into and their maps to the unit disk: feature
//! lines (`features`), the partition into disk-like charts of bounded
//! aspect ratio (`partition`, `atlas`), the harmonic maps (`harmonic`,
//! solved by `linsolve`), and the decimated copy of a fine input the atlas
//! is built on (`coarse`).

pub(crate) mod atlas;
pub(crate) mod coarse;
pub(crate) mod features;
pub mod harmonic;
pub mod linsolve;
pub mod partition;
