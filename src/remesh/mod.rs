//! Compound-surface remeshing (the paper's method): atlas of disk-like charts,
//! harmonic maps, conforming line meshes, parametric meshing, mapping back,
//! optimisation.
//!
//! Status: the stages are being built (issues "Atlas" and "Compound Surface
//! remeshing"); until they land, a compound's input triangulation is passed
//! through unchanged, which keeps the rest of the pipeline complete.

pub mod atlas;
pub mod harmonic;
pub mod lines;
pub mod linsolve;
pub mod partition;
pub mod size;

use crate::diag::{Error, Result};
use crate::log;
use crate::model::{Compound, CompoundStyle, Model, Point, Tag};

/// The triangles of each output entity of a compound. Triangles index into
/// `nodes`, which starts as the model's node pool; new nodes are appended.
pub fn remesh_compound(
    model: &Model,
    compound: &Compound,
    _nodes: &mut Vec<Point>,
) -> Result<Vec<(Tag, Vec<[u32; 3]>)>> {
    for m in &compound.members {
        let nm = &model.surfaces[m].clean_report.non_manifold_edges;
        if let Some(p) = nm.first() {
            return Err(Error::other(format!(
                "Compound Surface {}: Surface {m} has {} non-manifold edge(s) (shared by more than two triangles), the first at ({:.6}, {:.6}, {:.6}); a compound surface must be a manifold",
                compound.tag,
                nm.len(),
                p[0],
                p[1],
                p[2]
            ))
            .with_hint("add `Mesh.RepairNonManifold = 1;` before the Merge to keep, at each such edge, the two triangles that best continue the surface"));
        }
    }
    log::warn(&format!(
        "Compound Surface {}: remeshing is not implemented yet; its input triangulation is passed through unchanged",
        compound.tag
    ));
    let member_tris = |t: &Tag| model.surfaces[t].triangles.clone();
    Ok(match compound.style {
        CompoundStyle::NewEntity => vec![(
            compound.tag,
            compound.members.iter().flat_map(member_tris).collect(),
        )],
        CompoundStyle::InPlace => compound
            .members
            .iter()
            .map(|t| (*t, member_tris(t)))
            .collect(),
    })
}
