//! From a model to a mesh: curves (dimension 1), surfaces and compounds
//! (dimension 2, via `remesh`), volumes (dimension 3, via `volume`).

use crate::diag::Result;
use crate::femesh::{ElementBlock, ElementType, EntityInfo, FeMesh};
use crate::model::{CompoundStyle, Model, Tag};
use crate::{remesh, volume};

/// Mesh the model up to dimension `dim` (1, 2 or 3).
pub fn mesh_model(model: &Model, dim: u8) -> Result<FeMesh> {
    let mut fe = FeMesh {
        nodes: model.nodes.clone(),
        physicals: model.physicals.clone(),
        save_all: model.options.num("Mesh.SaveAll") != 0.0,
        ..FeMesh::default()
    };
    if dim >= 1 {
        for c in model.curves.values() {
            let mut conn = Vec::with_capacity(2 * c.nodes.len());
            let n = c.nodes.len();
            let segs = if c.closed { n } else { n.saturating_sub(1) };
            for i in 0..segs {
                conn.push(c.nodes[i]);
                conn.push(c.nodes[(i + 1) % n]);
            }
            fe.entities.push(EntityInfo {
                dim: 1,
                tag: c.tag,
                boundary: Vec::new(),
            });
            fe.blocks.push(ElementBlock {
                dim: 1,
                tag: c.tag,
                etype: ElementType::Line2,
                conn,
            });
        }
    }
    if dim >= 2 {
        let bounding_curves = |members: &[Tag]| -> Vec<Tag> {
            model
                .curves
                .values()
                .filter(|c| c.surfaces.iter().any(|s| members.contains(s)))
                .map(|c| c.tag)
                .collect()
        };
        let push_surface = |fe: &mut FeMesh, tag: Tag, members: &[Tag], tris: Vec<[u32; 3]>| {
            fe.entities.push(EntityInfo {
                dim: 2,
                tag,
                boundary: bounding_curves(members),
            });
            fe.blocks.push(ElementBlock {
                dim: 2,
                tag,
                etype: ElementType::Triangle3,
                conn: tris.into_iter().flatten().collect(),
            });
        };
        for s in model.surfaces.values() {
            if model.compound_of(s.tag).is_none() {
                push_surface(&mut fe, s.tag, &[s.tag], s.triangles.clone());
            }
        }
        for c in model.compounds.values() {
            let (parts, report) = remesh::remesh_compound(model, c, &mut fe.nodes)?;
            fe.remesh_reports.push(report);
            for (tag, tris) in parts {
                let members = match c.style {
                    CompoundStyle::NewEntity => c.members.clone(),
                    CompoundStyle::InPlace => vec![tag],
                };
                push_surface(&mut fe, tag, &members, tris);
            }
        }
    }
    if dim >= 3 {
        volume::mesh_volumes(model, &mut fe)?;
    }
    let scale = model.options.num("Mesh.ScalingFactor");
    if scale != 1.0 {
        for p in fe.nodes.iter_mut() {
            *p = p.map(|x| x * scale);
        }
    }
    Ok(fe)
}
