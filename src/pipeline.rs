//! From a model to a mesh: curves (dimension 1), surfaces and compounds
//! (dimension 2, via `remesh`), volumes (dimension 3, via `volume`).

use crate::diag::Result;
use crate::femesh::{ElementBlock, ElementType, EntityInfo, FeMesh};
use crate::model::{CompoundStyle, Model, Tag};
use crate::{conformity, remesh, volume};

/// Mesh the model up to dimension `dim` (1, 2 or 3).
pub fn mesh_model(model: &Model, dim: u8) -> Result<FeMesh> {
    mesh_model_reported(model, dim).map(|(mesh, _)| mesh)
}

/// [`mesh_model`], with how each compound was remeshed (for `--report`).
pub(crate) fn mesh_model_reported(
    model: &Model,
    dim: u8,
) -> Result<(FeMesh, Vec<remesh::CompoundReport>)> {
    crate::preflight::check(model, dim)?;
    let mut reports = Vec::new();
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
        // wall) are remeshed in manifold parts (`remesh/multi/junctions.rs`)
        let junctions = remesh::multi::junctions::split(model);
        let meshing = junctions.as_ref().map_or(model, |j| &j.model);
        // lines where compounds (or parts) meet each other or surfaces kept
        // as they are: discretised once, so that the meshes meet node to node
        let shared = if model.compounds.is_empty() {
            remesh::multi::shared_lines::SharedLines::default()
        } else {
            let size_on = |surfaces: &[crate::model::Tag]| {
                let context = crate::fields::Context::BoundaryOf(surfaces.to_vec());
                remesh::size::for_context(model, &context)
            };
            remesh::multi::shared_lines::SharedLines::build(meshing, &size_on, &mut fe.nodes)?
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
                    reports.push(report);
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
                        reports.push(report);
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
    // prism layers grow from the meshed wall; the caps of a lumen with an
    // inward layer close its inner wall, over the nodes the rim moved to
    let mut inner_rim: std::collections::HashMap<u32, u32> = Default::default();
    if dim >= 2 {
        for spec in &model.prism_layers {
            let (rim, report) = crate::timing::time("prism layers", || {
                crate::vessel::layers::grow(model, spec, &mut fe, dim >= 3)
            })?;
            crate::log::info(&format!(
                "Volume {}: {} layer(s) of prisms {} from surface(s) {:?}{}, {:.3} to {:.3} x radius in all{}",
                spec.volume,
                report.layers,
                if spec.outward { "outward" } else { "inward" },
                spec.wall,
                if dim >= 3 { format!(" ({} prisms)", report.prisms) } else { String::new() },
                report.fraction.0,
                report.fraction.1,
                if report.thinned > 0 {
                    format!("; thinner at {} node(s) where a prism would fold", report.thinned)
                } else {
                    String::new()
                }
            ));
            if !spec.outward {
                inner_rim.extend(rim);
            }
        }
    }
    if dim >= 2 && !model.plane_surfaces.is_empty() {
        crate::timing::time("caps", || mesh_plane_surfaces(model, &mut fe, &inner_rim))?;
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
    Ok((fe, reports))
}

/// Every `Plane Surface`: a cap over the line elements of its curve loop
/// (`mesh::cap`), sharing their nodes, at the size of the model's size field.
fn mesh_plane_surfaces(
    model: &Model,
    fe: &mut FeMesh,
    moved_rim: &std::collections::HashMap<u32, u32>,
) -> Result<()> {
    for ps in model.plane_surfaces.values() {
        let size = remesh::size::for_surfaces(model, &[ps.tag])?;
        let curves = &model.curve_loops[&ps.curve_loop];
        let rim = loop_nodes(fe, curves)
            .map_err(|why| crate::diag::Error::other(format!("Plane Surface {}: {why}", ps.tag)))?;
        // over the inner wall of a boundary layer where the loop has one
        let rim: Vec<u32> = rim.iter().map(|v| *moved_rim.get(v).unwrap_or(v)).collect();
        let points: Vec<crate::model::Point> = rim.iter().map(|&v| fe.nodes[v as usize]).collect();
        let cap = crate::mesh::cap::mesh_cap(&points, &|p| size.size(p))
            .map_err(|why| crate::diag::Error::other(format!("Plane Surface {}: {why}", ps.tag)))?;
        if cap.planar {
            for (&v, &p) in rim.iter().zip(&cap.rim) {
                fe.nodes[v as usize] = p;
            }
        }
        let base = fe.nodes.len() as u32;
        fe.nodes.extend_from_slice(&cap.interior);
        let n = rim.len() as u32;
        let conn: Vec<u32> = cap
            .triangles
            .iter()
            .flatten()
            .map(|&i| if i < n { rim[i as usize] } else { base + i - n })
            .collect();
        crate::log::info(&format!(
            "Plane Surface {}: {} triangles over a loop of {} nodes{}",
            ps.tag,
            conn.len() / 3,
            rim.len(),
            if cap.planar {
                String::new()
            } else {
                format!(
                    " (not planar: {:.3e} off its plane, meshed as a film)",
                    cap.flatness
                )
            }
        ));
        fe.entities.push(EntityInfo {
            dim: 2,
            tag: ps.tag,
            boundary: curves.clone(),
        });
        fe.blocks.push(ElementBlock {
            dim: 2,
            tag: ps.tag,
            etype: ElementType::Triangle3,
            conn,
        });
    }
    Ok(())
}

/// The nodes of a curve loop in order, from its curves' line elements (a
/// negative tag runs the curve backwards).
fn loop_nodes(fe: &FeMesh, curves: &[Tag]) -> std::result::Result<Vec<u32>, String> {
    let mut out: Vec<u32> = Vec::new();
    for &c in curves {
        let block = fe
            .blocks
            .iter()
            .find(|b| b.dim == 1 && b.tag == c.abs())
            .ok_or_else(|| format!("Curve {} has no mesh", c.abs()))?;
        let mut nodes: Vec<u32> = Vec::new();
        for e in block.elements() {
            if nodes.last() != Some(&e[0]) {
                nodes.push(e[0]);
            }
            nodes.push(e[1]);
        }
        if c < 0 {
            nodes.reverse();
        }
        if out.last() == nodes.first() {
            nodes.remove(0);
        }
        out.extend(nodes);
    }
    if out.len() > 1 && out.first() == out.last() {
        out.pop();
    } else {
        return Err("its curve loop is not closed".into());
    }
    if out.len() < 3 {
        return Err(format!("its curve loop has {} nodes", out.len()));
    }
    Ok(out)
}

/// Edges used by one triangle of `tris`.
fn boundary_edges(tris: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let topo = crate::mesh::topology::EdgeTopology::build(tris);
    topo.boundary_edges().map(|e| topo.edges[e]).collect()
}

/// The line elements of every curve, before the surfaces' blocks: a curve
/// that bounds a remeshed compound runs along the compound's new boundary
/// edges (`remesh::multi::curves`), any other along its input nodes. A `Compound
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
            remesh::multi::curves::curve_on_mesh(&poly, c.closed, &fe.nodes, &edges, 1e-9 * diag)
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
