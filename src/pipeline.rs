//! From a model to a mesh: curves (dimension 1), surfaces and compounds
//! (dimension 2, via `remesh`), volumes (dimension 3, via `volume`).

use crate::diag::Result;
use crate::femesh::{ElementBlock, ElementType, EntityInfo, FeMesh};
use crate::model::{CompoundStyle, Model, Tag};
use crate::{conformity, remesh, volume};

/// Mesh the model up to dimension `dim` (1, 2 or 3).
pub fn mesh_model(model: &Model, dim: u8) -> Result<FeMesh> {
    crate::preflight::check(model, dim)?;
    let mut fe = FeMesh {
        nodes: model.nodes.clone(),
        physicals: model.physicals.clone(),
        save_all: model.options.num("Mesh.SaveAll") != 0.0,
        ..FeMesh::default()
    };
    // each compound's boundary edges after the remesh: where its curves now lie
    let mut remeshed_boundary: std::collections::HashMap<Tag, Vec<[u32; 2]>> = Default::default();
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
        // compounds whose surfaces meet at junctions (solids sharing a
        // wall) are remeshed in manifold parts (`remesh/junctions.rs`)
        let junctions = remesh::junctions::split(model);
        let meshing = junctions.as_ref().map_or(model, |j| &j.model);
        // lines where compounds (or parts) meet each other or surfaces kept
        // as they are: discretised once, so that the meshes meet node to node
        let shared = if model.compounds.is_empty() {
            remesh::shared_lines::SharedLines::default()
        } else {
            let size = remesh::size::for_model(model)?;
            remesh::shared_lines::SharedLines::build(meshing, size.as_ref(), &mut fe.nodes)
        };
        conformity::warn_unshared_boundaries(meshing, &shared);
        conformity::warn_coincident_boundaries(model);
        for c in model.compounds.values() {
            let in_parts = junctions
                .as_ref()
                .and_then(|j| Some((j, j.parts.get(&c.tag)?)));
            let parts = match in_parts {
                None => {
                    let (parts, report) = remesh::remesh_compound(
                        meshing,
                        &meshing.compounds[&c.tag],
                        &mut fe.nodes,
                        &shared,
                    )?;
                    fe.remesh_reports.push(report);
                    parts
                }
                Some((j, part_tags)) => {
                    let mut by_member = std::collections::HashMap::new();
                    for p in part_tags {
                        let (parts, report) = remesh::remesh_compound(
                            meshing,
                            &meshing.compounds[p],
                            &mut fe.nodes,
                            &shared,
                        )?;
                        fe.remesh_reports.push(report);
                        by_member.extend(parts);
                    }
                    j.assemble(c, &by_member)
                }
            };
            if !model.curves.is_empty() {
                let all: Vec<[u32; 3]> =
                    parts.iter().flat_map(|(_, t)| t.iter().copied()).collect();
                remeshed_boundary.insert(c.tag, boundary_edges(&all));
            }
            for (tag, tris) in parts {
                let members = match c.style {
                    CompoundStyle::NewEntity => c.members.clone(),
                    CompoundStyle::InPlace => vec![tag],
                };
                push_surface(&mut fe, tag, &members, tris);
            }
        }
    }
    if dim >= 1 {
        push_curves(model, &mut fe, &remeshed_boundary);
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

/// Edges used by one triangle of `tris`.
fn boundary_edges(tris: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let topo = crate::mesh::topology::EdgeTopology::build(tris);
    topo.boundary_edges().map(|e| topo.edges[e]).collect()
}

/// The line elements of every curve, before the surfaces' blocks: a curve
/// that bounds a remeshed compound runs along the compound's new boundary
/// edges (`remesh::curves`), any other along its input nodes. A `Compound
/// Line` is the union of its curves' elements.
fn push_curves(
    model: &Model,
    fe: &mut FeMesh,
    remeshed_boundary: &std::collections::HashMap<Tag, Vec<[u32; 2]>>,
) {
    let diag = crate::mesh::weld::bbox_diagonal(model.nodes.iter());
    let mut entities = Vec::new();
    let mut blocks = Vec::new();
    let mut conns: std::collections::HashMap<Tag, Vec<u32>> = Default::default();
    for c in model.curves.values() {
        let remeshed: Vec<&Vec<[u32; 2]>> = c
            .surfaces
            .iter()
            .filter_map(|&s| model.compound_of(s))
            .filter_map(|k| remeshed_boundary.get(&k.tag))
            .collect();
        let conn: Vec<u32> = if remeshed.is_empty() {
            let n = c.nodes.len();
            let segs = if c.closed { n } else { n.saturating_sub(1) };
            (0..segs)
                .flat_map(|i| [c.nodes[i], c.nodes[(i + 1) % n]])
                .collect()
        } else {
            let poly: Vec<crate::model::Point> =
                c.nodes.iter().map(|&v| model.nodes[v as usize]).collect();
            let mut edges: Vec<[u32; 2]> = remeshed.into_iter().flatten().copied().collect();
            edges.sort_unstable_by_key(|e| [e[0].min(e[1]), e[0].max(e[1])]);
            edges.dedup_by_key(|e| [e[0].min(e[1]), e[0].max(e[1])]);
            remesh::curves::curve_on_mesh(&poly, c.closed, &fe.nodes, &edges, 1e-9 * diag)
                .into_iter()
                .flatten()
                .collect()
        };
        conns.insert(c.tag, conn.clone());
        entities.push(EntityInfo {
            dim: 1,
            tag: c.tag,
            boundary: Vec::new(),
        });
        blocks.push(ElementBlock {
            dim: 1,
            tag: c.tag,
            etype: ElementType::Line2,
            conn,
        });
    }
    for (&tag, members) in &model.compound_curves {
        let conn: Vec<u32> = members
            .iter()
            .filter_map(|m| conns.get(m))
            .flatten()
            .copied()
            .collect();
        entities.push(EntityInfo {
            dim: 1,
            tag,
            boundary: Vec::new(),
        });
        blocks.push(ElementBlock {
            dim: 1,
            tag,
            etype: ElementType::Line2,
            conn,
        });
    }
    fe.entities.splice(0..0, entities);
    fe.blocks.splice(0..0, blocks);
}
