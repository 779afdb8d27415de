//! How close the remeshed surface must keep to the input: the Hausdorff
//! target at a point, shared by the optimiser, the worst-face repair, the
//! hole filling and the fidelity passes.
//!
//! Where δ is at most 1 % of the diagonal the target is δ/2; where δ is
//! larger, the mesh keeps to the input as it would at 1 % (half of it), but
//! never aims closer than δ/5.

use crate::mesh::vec3::Point;

/// The mesh keeps to the input as it would at δ = this × the input's
/// bounding-box diagonal where δ is larger (`surface_opt::Optimiser::fidelity_size`).
const FIDELITY_DIAGONAL_FRACTION: f64 = 0.01;

/// The size whose fidelity the mesh keeps where δ is larger: 1 % of the
/// input's bounding-box diagonal (the Hausdorff target is half of it).
pub(crate) fn fidelity_size(nodes: &[Point]) -> f64 {
    FIDELITY_DIAGONAL_FRACTION * crate::mesh::weld::bbox_diagonal(nodes.iter())
}

/// The passes never aim closer than this × δ: at a size far above 1 % of
/// the diagonal (Gmsh's default, 10 %), half a percent of the diagonal
/// would be δ/20, and every curve would be meshed at δ/4 (the seed
/// script's sphere: 1,368 triangles instead of 240).
const CLOSEST_TARGET: f64 = 0.2;

/// The distance the input may stand off the mesh where δ is `delta`: the
/// Hausdorff target min(δ/2, half the fidelity size), not below `CLOSEST_TARGET` δ.
pub(crate) fn hausdorff_target(delta: f64, fidelity_size: f64) -> f64 {
    (0.5 * delta.min(fidelity_size)).max(CLOSEST_TARGET * delta)
}
